# Google Benchmark executables, one folder per module (bench/<module>/).
# Their main(), with the allocator tuning of the rfeps executable (core/allocator.h).
add_library(rfeps_bench_main STATIC bench_main.cpp)
add_library(rfeps::bench_main ALIAS rfeps_bench_main)
target_link_libraries(rfeps_bench_main PUBLIC rfeps::core benchmark::benchmark)
add_subdirectory(batch)
add_subdirectory(core)
add_subdirectory(eval)
add_subdirectory(pipeline)
add_subdirectory(render)
add_subdirectory(acquisition)
