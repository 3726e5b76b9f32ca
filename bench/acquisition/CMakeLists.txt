# `rfeps_bench_acquisition`: issue 23's speed target, a 12-view scan giving 50K points of a 100K-face mesh <= 0.2 s.
add_executable(rfeps_bench_acquisition bench_acquisition.cpp)
target_link_libraries(rfeps_bench_acquisition PRIVATE rfeps::acquisition rfeps::gt benchmark::benchmark rfeps::bench_main)
