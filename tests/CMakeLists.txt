# rfeps_add_test(NAME SOURCES ... LIBS ... [LABELS ...])
# One GoogleTest executable per module; tests are discovered by ctest. Tests labelled `long` are
# excluded from the default suite (scripts/test.sh) and run with `ctest -L long`.
function(rfeps_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE RFEPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(labels unit)
  if(T_LABELS)
    set(labels ${T_LABELS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(gt)
add_subdirectory(baselines)
