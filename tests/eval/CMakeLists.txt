rfeps_add_test(test_eval
  SOURCES test_closest_point.cpp test_failure_gate.cpp test_metrics.cpp test_mesh_health.cpp test_report.cpp
  LIBS rfeps::eval nlohmann_json::nlohmann_json)

# End-to-end run of `rfeps eval` (the CLI target is defined before tests/ in the top level).
if(TARGET rfeps)
  add_test(NAME cli.eval COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_eval.sh $<TARGET_FILE:rfeps>)
  set_tests_properties(cli.eval PROPERTIES LABELS unit)
endif()
