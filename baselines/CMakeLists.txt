# rfeps::baselines: competitor consolidation / reconstruction methods (paper Tables
# tab:quantitative and tab:quantitative_noisefree). CGAL stays in the .cpp files.
add_library(rfeps_baselines
  normals.cpp
  ear.cpp
  rimls.cpp
  advancing_front.cpp
)
add_library(rfeps::baselines ALIAS rfeps_baselines)
target_link_libraries(rfeps_baselines PUBLIC rfeps::core PRIVATE CGAL::CGAL)

# The name -> callable table needs the JSON readers of rfeps::config (which itself depends on
# rfeps::baselines), so it is a target of its own.
add_library(rfeps_baselines_registry registry.cpp)
add_library(rfeps::baselines_registry ALIAS rfeps_baselines_registry)
target_link_libraries(rfeps_baselines_registry
  PUBLIC rfeps::baselines nlohmann_json::nlohmann_json PRIVATE rfeps::config)

# Any program as a method (baselines/external.h): no CGAL, no pipeline; the batch library parses
# its parameters when it reads an experiment.
add_library(rfeps_external external.cpp)
add_library(rfeps::external ALIAS rfeps_external)
target_link_libraries(rfeps_external PUBLIC rfeps::core nlohmann_json::nlohmann_json)
