find_package(OpenMP REQUIRED)
rfeps_add_test(test_render
  SOURCES test_render.cpp
  LIBS rfeps::render rfeps::gt OpenMP::OpenMP_CXX)

# End-to-end run of `rfeps render` (the CLI target is defined before tests/ in the top level).
if(TARGET rfeps)
  add_test(NAME cli.render COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_render.sh $<TARGET_FILE:rfeps>)
  set_tests_properties(cli.render PROPERTIES LABELS unit)
endif()
