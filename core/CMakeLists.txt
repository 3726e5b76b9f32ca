add_library(rfeps_core
  types.cpp
  mesh_topology.cpp
  spatial_order.cpp
  allocator.cpp
  knn.cpp
  spacing.cpp
  normalize.cpp
  atomic_file.cpp
  log.cpp
  io.cpp
  io_ply.cpp
  io_mesh_formats.cpp
  io_cgal.cpp
  subprocess.cpp
)
add_library(rfeps::core ALIAS rfeps_core)
target_link_libraries(rfeps_core
  PUBLIC rfeps::options Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE nanoflann::nanoflann CGAL::CGAL)
