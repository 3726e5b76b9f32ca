rfeps_add_test(test_eval
  SOURCES test_closest_point.cpp test_metrics.cpp test_mesh_health.cpp test_report.cpp
  LIBS rfeps::eval nlohmann_json::nlohmann_json)
