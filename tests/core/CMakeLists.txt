rfeps_add_test(test_core
  SOURCES test_knn.cpp test_spacing.cpp test_normalize.cpp test_atomic_file.cpp test_io.cpp test_io_errors.cpp test_mesh_topology.cpp test_spatial_order.cpp test_allocator.cpp test_subprocess.cpp
  LIBS rfeps::core)
