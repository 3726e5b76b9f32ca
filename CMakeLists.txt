cmake_minimum_required(VERSION 3.22)
project(rfeps VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Options
option(RFEPS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RFEPS_BUILD_BENCH "Build the Google Benchmark executables" ON)
option(RFEPS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RFEPS_WERROR "Treat compiler warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(RFEPS_CCACHE ccache)
if(RFEPS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RFEPS_CCACHE})
endif()

set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ---------------------------------------------------------------------------
# Dependencies (all from Debian packages; see scripts/setup.sh)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CGAL REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Open3D REQUIRED)
if(RFEPS_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(RFEPS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Common compile settings, applied per target through this interface library
# (no global flag strings).
add_library(rfeps_options INTERFACE)
add_library(rfeps::options ALIAS rfeps_options)
target_compile_features(rfeps_options INTERFACE cxx_std_17)
target_compile_options(rfeps_options INTERFACE -Wall -Wextra -Wpedantic
  $<$<CONFIG:Release>:-O3> $<$<BOOL:${RFEPS_WERROR}>:-Werror>)
target_compile_definitions(rfeps_options INTERFACE EIGEN_MPL2_ONLY)
if(RFEPS_SANITIZE)
  target_compile_options(rfeps_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(rfeps_options INTERFACE -fsanitize=address,undefined)
endif()
target_include_directories(rfeps_options INTERFACE ${PROJECT_SOURCE_DIR})

# ---------------------------------------------------------------------------
# Modules
add_subdirectory(core)      # rfeps::core      types, kd-tree, spacing, normalization, I/O
add_subdirectory(gt)        # rfeps::gt        built-in CAD shapes, feature curves, sampling, noise
add_subdirectory(eval)      # rfeps::eval      closest points (Embree), metrics, mesh health, reports
add_subdirectory(render)    # rfeps::render    headless pictures: Embree ray casting, PNG (libstb)
add_subdirectory(acquisition) # rfeps::acquisition virtual scans, outliers, uneven density, holes (issue 23)
add_subdirectory(pipeline)  # rfeps::pipeline  the paper's steps: consolidation (1-5), reconstruction (6-7)
add_subdirectory(baselines) # rfeps::baselines competitor methods (EAR, RIMLS, greedy Delaunay)
add_subdirectory(config)    # rfeps::config    JSON <-> Params (one place)
add_subdirectory(batch)     # rfeps::batch     manifests, experiments, resumable batch runner, reports
add_subdirectory(app)       # rfeps            the command-line front end

if(RFEPS_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(RFEPS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
