find_package(Threads REQUIRED)
add_library(rfeps_batch
  hash.cpp
  json_check.cpp
  manifest.cpp
  experiment.cpp
  cases.cpp
  runner.cpp
  slurm.cpp
  report.cpp
  report_html.cpp
  report_util.cpp
  report_failures.cpp
  report_sections.cpp
)
add_library(rfeps::batch ALIAS rfeps_batch)
target_link_libraries(rfeps_batch PUBLIC rfeps::core nlohmann_json::nlohmann_json PRIVATE rfeps::external rfeps::acquisition rfeps::eval OpenMP::OpenMP_CXX Threads::Threads)
target_compile_definitions(rfeps_batch PRIVATE RFEPS_VERSION="${PROJECT_VERSION}"
  RFEPS_BUILD_TYPE="$<CONFIG>")
