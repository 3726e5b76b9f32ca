add_executable(bench_consolidation bench_consolidation.cpp)
target_link_libraries(bench_consolidation PRIVATE rfeps::pipeline rfeps::gt benchmark::benchmark rfeps::bench_main)

# Accuracy/timing table of the consolidation on analytic shapes (not a benchmark harness).
add_executable(consolidation_figures consolidation_figures.cpp)
target_link_libraries(consolidation_figures PRIVATE rfeps::config rfeps::pipeline rfeps::gt)

add_executable(bench_reconstruction bench_reconstruction.cpp)
target_link_libraries(bench_reconstruction PRIVATE rfeps::pipeline rfeps::gt rfeps::core benchmark::benchmark rfeps::bench_main)

# Paper Table tab:time: one family per stage + the whole pipeline over #V (scripts/bench_paper_table.sh).
add_executable(rfeps_bench_paper_table bench_paper_table.cpp)
target_link_libraries(rfeps_bench_paper_table PRIVATE rfeps::config rfeps::pipeline rfeps::gt rfeps::core benchmark::benchmark)

# Where the inaccurate edge points and the coverage gaps of steps 3-5 come from (diagnostics).
add_executable(edge_diagnostics edge_diagnostics.cpp)
target_link_libraries(edge_diagnostics PRIVATE rfeps::config rfeps::pipeline rfeps::gt)
# Issue 24: the per-stage memory benchmark (its counters and scripts/bench_memory.py); the script
# lives with the other CLI tests.
if(RFEPS_BUILD_TESTS)
  add_test(NAME bench.memory COMMAND bash ${PROJECT_SOURCE_DIR}/tests/app/bench_memory.sh
           $<TARGET_FILE:rfeps_bench_paper_table> ${PROJECT_SOURCE_DIR}/scripts)
  set_tests_properties(bench.memory PROPERTIES LABELS unit)
endif()
