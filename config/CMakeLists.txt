# rfeps::config: JSON <-> Params of every stage (one <area>_json.{h,cpp} per area).
add_library(rfeps_config
  baselines_json.cpp
)
add_library(rfeps::config ALIAS rfeps_config)
target_link_libraries(rfeps_config PUBLIC rfeps::baselines nlohmann_json::nlohmann_json)
