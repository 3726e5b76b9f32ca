add_library(rfeps_config
  consolidation_json.cpp
  reconstruction_json.cpp
)
add_library(rfeps::config ALIAS rfeps_config)
target_link_libraries(rfeps_config PUBLIC rfeps::pipeline rfeps::core nlohmann_json::nlohmann_json)
