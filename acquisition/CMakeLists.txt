# rfeps::acquisition: realistic acquisition of a ground truth (issue 23): virtual range scans
# (Embree, only in scan_raycast.cpp), outliers, uneven density, missing regions.
add_library(rfeps_acquisition acquisition.cpp scan_raycast.cpp)
add_library(rfeps::acquisition ALIAS rfeps_acquisition)
target_link_libraries(rfeps_acquisition
  PUBLIC rfeps::core nlohmann_json::nlohmann_json
  PRIVATE rfeps::gt embree OpenMP::OpenMP_CXX)
