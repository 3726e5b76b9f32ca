# `rfeps_bench_render`: headless pictures (issue 21's target: 800x600 of a 100K-face mesh <= 0.3 s).
add_executable(rfeps_bench_render bench_render.cpp)
target_link_libraries(rfeps_bench_render PRIVATE rfeps::render rfeps::gt benchmark::benchmark rfeps::bench_main)
