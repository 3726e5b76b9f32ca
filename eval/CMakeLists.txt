add_library(rfeps_eval
  closest_point.cpp
  failure_gate.cpp
  metrics.cpp
  mesh_health.cpp
  report.cpp
  stage_figures.cpp
)
add_library(rfeps::eval ALIAS rfeps_eval)
target_link_libraries(rfeps_eval
  PUBLIC rfeps::gt rfeps::core
  PRIVATE embree CGAL::CGAL nlohmann_json::nlohmann_json)
