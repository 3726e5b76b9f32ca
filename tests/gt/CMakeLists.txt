rfeps_add_test(test_gt
  SOURCES test_shapes.cpp test_features.cpp test_sampling.cpp test_mesh_checks.cpp
  LIBS rfeps::gt)
