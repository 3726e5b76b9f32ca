add_executable(rfeps
  main.cpp
  cmd_shapes.cpp
  cmd_sample.cpp
  cmd_eval.cpp
  cmd_batch.cpp
  cmd_report.cpp
  cmd_consolidate.cpp
  cmd_reconstruct.cpp
  batch_executor.cpp
  pipeline_run.cpp
  cmd_run.cpp
  cmd_render.cpp
  cmd_slurm.cpp
  gate.cpp
)
target_link_libraries(rfeps PRIVATE rfeps::render rfeps::batch rfeps::external rfeps::acquisition rfeps::baselines_registry rfeps::eval rfeps::config rfeps::pipeline rfeps::gt rfeps::core CLI11::CLI11 nlohmann_json::nlohmann_json)
