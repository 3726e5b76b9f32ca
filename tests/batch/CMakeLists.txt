rfeps_add_test(test_batch
  SOURCES test_hash.cpp test_manifest.cpp test_experiment.cpp test_runner.cpp test_report.cpp test_report_html.cpp test_shipped_configs.cpp
  LIBS rfeps::batch rfeps::config OpenMP::OpenMP_CXX)

# End-to-end CLI check, once the rfeps executable is part of the build.
if(TARGET rfeps)
  add_test(NAME batch_cli_smoke
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.sh $<TARGET_FILE:rfeps> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/cli_smoke)
  set_tests_properties(batch_cli_smoke PROPERTIES LABELS unit TIMEOUT 300)
endif()

# The HTML report in headless Chromium (Debian's chromium, installed by scripts/setup.sh).
if(TARGET rfeps)
  add_test(NAME browser.report
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_report.sh $<TARGET_FILE:rfeps> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/browser_report)
  set_tests_properties(browser.report PROPERTIES LABELS browser TIMEOUT 300)
endif()
