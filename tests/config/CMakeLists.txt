rfeps_add_test(test_config
  SOURCES test_consolidation_json.cpp test_reconstruction_json.cpp
  LIBS rfeps::config)
