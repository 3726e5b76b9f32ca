# Google Benchmark executables (real time; the machine is shared, run them under the build lock).
add_executable(bench_reconstruction bench_reconstruction.cpp)
target_link_libraries(bench_reconstruction PRIVATE rfeps::pipeline rfeps::gt rfeps::core benchmark::benchmark benchmark::benchmark_main)
