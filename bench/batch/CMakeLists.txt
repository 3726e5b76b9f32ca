add_executable(bench_batch_threads bench_batch_threads.cpp)
target_link_libraries(bench_batch_threads PRIVATE rfeps::batch rfeps::core OpenMP::OpenMP_CXX benchmark::benchmark rfeps::bench_main)
