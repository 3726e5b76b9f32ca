find_package(OpenMP REQUIRED)
rfeps_add_test(test_acquisition
  SOURCES test_acquisition.cpp
  LIBS rfeps::acquisition rfeps::gt OpenMP::OpenMP_CXX)
if(TARGET rfeps)
  add_test(NAME cli.sample_acquisition COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_sample.sh $<TARGET_FILE:rfeps>
           ${CMAKE_CURRENT_BINARY_DIR}/cli_sample)
  set_tests_properties(cli.sample_acquisition PROPERTIES LABELS unit)
endif()
