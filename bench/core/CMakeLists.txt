# `rfeps_bench_io`: binary and ASCII PLY point-cloud write and read at 100K points (normals and
# labels), the speed the I/O tests used to assert. Wall time; run under the build lock.
add_executable(rfeps_bench_io bench_io.cpp)
target_link_libraries(rfeps_bench_io PRIVATE rfeps::core benchmark::benchmark rfeps::bench_main)
