add_library(rfeps_gt
  sampling.cpp
)
add_library(rfeps::gt ALIAS rfeps_gt)
target_link_libraries(rfeps_gt PUBLIC rfeps::core)
