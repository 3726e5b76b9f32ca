rfeps_add_test(test_batch
  SOURCES test_hash.cpp test_manifest.cpp test_experiment.cpp test_runner.cpp test_report.cpp test_report_html.cpp test_shipped_configs.cpp test_slurm.cpp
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

# `rfeps slurm` on a one-node SLURM cluster that the scripts start and stop themselves
# (slurm_cluster.sh; Debian's slurm-wlm and munge, installed by scripts/setup.sh). They need root
# for slurmd: without it they are skipped (exit 77), unless RFEPS_REQUIRE_SLURM=1 (.ci/run).
if(TARGET rfeps)
  foreach(t sweep cancel)
    add_test(NAME slurm.${t}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_${t}.sh $<TARGET_FILE:rfeps> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/slurm_${t})
    set_tests_properties(slurm.${t} PROPERTIES LABELS slurm TIMEOUT 1500 SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm_cluster)
  endforeach()
endif()

# External programs as methods (baselines/external.h), with the shipped MeshLab / Open3D examples.
if(TARGET rfeps)
  add_test(NAME batch_cli_external
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_external.sh $<TARGET_FILE:rfeps> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/cli_external)
  set_tests_properties(batch_cli_external PROPERTIES LABELS unit TIMEOUT 900)
endif()
