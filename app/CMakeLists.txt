add_executable(rfeps
  main.cpp
  cmd_shapes.cpp
  cmd_sample.cpp
  cmd_eval.cpp
  cmd_batch.cpp
  cmd_report.cpp
  cmd_reconstruct.cpp
  batch_executor.cpp
)
target_link_libraries(rfeps PRIVATE rfeps::batch rfeps::eval rfeps::config rfeps::pipeline rfeps::gt rfeps::core CLI11::CLI11 nlohmann_json::nlohmann_json)
