rfeps_add_test(test_baselines
  SOURCES test_normals.cpp test_ear.cpp test_rimls.cpp test_advancing_front.cpp test_registry.cpp
  LIBS rfeps::baselines rfeps::baselines_registry rfeps::config rfeps::gt)
rfeps_add_test(test_baselines_long
  SOURCES test_timing_block.cpp
  LIBS rfeps::baselines rfeps::gt
  LABELS long)
