# The batch executor lives in the rfeps executable; its source is compiled into the test.
rfeps_add_test(test_app_batch_executor
  SOURCES test_batch_executor.cpp ${PROJECT_SOURCE_DIR}/app/batch_executor.cpp ${PROJECT_SOURCE_DIR}/app/pipeline_run.cpp
  LIBS rfeps::render rfeps::batch rfeps::external rfeps::acquisition rfeps::baselines_registry rfeps::eval rfeps::config rfeps::pipeline rfeps::gt rfeps::core
       OpenMP::OpenMP_CXX)

# End-to-end run of `rfeps consolidate` (the CLI target is defined before tests/ in the top level).
if(TARGET rfeps)
  add_test(NAME cli.consolidate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_consolidate.sh $<TARGET_FILE:rfeps>)
  set_tests_properties(cli.consolidate PROPERTIES LABELS unit)
endif()
if(TARGET rfeps)
  add_test(NAME cli.reconstruct COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_reconstruct.sh $<TARGET_FILE:rfeps>)
  set_tests_properties(cli.reconstruct PROPERTIES LABELS unit)
endif()
if(TARGET rfeps)
  add_test(NAME cli.run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_run.sh $<TARGET_FILE:rfeps>)
  set_tests_properties(cli.run PROPERTIES LABELS unit)
endif()
# Issue 24: a million points under the memory target (minutes: label long).
if(TARGET rfeps)
  add_test(NAME cli.run_1m COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_1m.sh $<TARGET_FILE:rfeps>)
  set_tests_properties(cli.run_1m PROPERTIES LABELS long TIMEOUT 1800)
endif()
