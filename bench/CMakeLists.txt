# Google Benchmark executables (built with RFEPS_BUILD_BENCH). Run them under the shared build
# lock; they report wall time (UseRealTime) since the work is multi-threaded.
add_executable(rfeps_bench_eval bench_eval.cpp)
target_link_libraries(rfeps_bench_eval PRIVATE rfeps::eval benchmark::benchmark)
