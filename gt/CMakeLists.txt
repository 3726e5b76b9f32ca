find_package(yaml-cpp REQUIRED)  # ABC feature files (.yml)

add_library(rfeps_gt
  sampling.cpp
  shapes.cpp
  extrusion.cpp
  features.cpp
  mesh_checks.cpp
  ground_truth.cpp
)
add_library(rfeps::gt ALIAS rfeps_gt)
target_link_libraries(rfeps_gt PUBLIC rfeps::core PRIVATE CGAL::CGAL yaml-cpp)
