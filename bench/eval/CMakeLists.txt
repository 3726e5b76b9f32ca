# `rfeps_bench_eval`: one full evaluation (METRICS.md conventions) and the Embree closest-point
# queries. Wall time (UseRealTime) since the work is multi-threaded; run under the build lock.
add_executable(rfeps_bench_eval bench_eval.cpp)
target_link_libraries(rfeps_bench_eval PRIVATE rfeps::eval benchmark::benchmark rfeps::bench_main)
