# libstb (stb_image_write, stb_truetype) has no CMake package in Debian: found with pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(rfeps_render
  image.cpp
  raycast.cpp
  preview.cpp
  render.cpp
)
add_library(rfeps::render ALIAS rfeps_render)
target_link_libraries(rfeps_render
  PUBLIC rfeps::core
  PRIVATE rfeps::eval embree PkgConfig::STB)
