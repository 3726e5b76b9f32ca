rfeps_add_test(test_batch
  SOURCES test_hash.cpp test_manifest.cpp test_experiment.cpp test_runner.cpp test_report.cpp test_shipped_configs.cpp
  LIBS rfeps::batch OpenMP::OpenMP_CXX)
