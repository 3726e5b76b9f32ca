# rfeps::acquisition: realistic acquisition of a ground truth (issue 23): virtual range scans
# (rays cast with rfeps::render's Embree ray caster), outliers, uneven density, missing regions.
add_library(rfeps_acquisition acquisition.cpp)
add_library(rfeps::acquisition ALIAS rfeps_acquisition)
target_link_libraries(rfeps_acquisition
  PUBLIC rfeps::core nlohmann_json::nlohmann_json
  PRIVATE rfeps::render rfeps::gt OpenMP::OpenMP_CXX)
