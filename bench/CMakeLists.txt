# Google Benchmark executables, one folder per module (bench/<module>/).
add_subdirectory(batch)
add_subdirectory(core)
add_subdirectory(eval)
add_subdirectory(pipeline)
