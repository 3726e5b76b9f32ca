add_executable(rfeps
  main.cpp
  cmd_shapes.cpp
  cmd_sample.cpp
  cmd_consolidate.cpp
)
target_link_libraries(rfeps PRIVATE rfeps::config rfeps::pipeline rfeps::gt rfeps::core CLI11::CLI11 nlohmann_json::nlohmann_json)
