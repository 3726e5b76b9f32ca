# rfeps::config: JSON <-> Params of every stage (one <area>_json.{h,cpp} per area).
add_library(rfeps_config
  consolidation_json.cpp
  reconstruction_json.cpp
  baselines_json.cpp
)
add_library(rfeps::config ALIAS rfeps_config)
target_link_libraries(rfeps_config PUBLIC rfeps::pipeline rfeps::baselines rfeps::core nlohmann_json::nlohmann_json)
