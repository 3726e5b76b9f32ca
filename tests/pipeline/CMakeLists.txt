rfeps_add_test(test_reconstruct
  SOURCES test_mesh_check.cpp test_reconstruct.cpp
  LIBS rfeps::pipeline rfeps::gt rfeps::core)
rfeps_add_test(test_reconstruct_long
  SOURCES test_reconstruct_long.cpp
  LIBS rfeps::pipeline rfeps::gt rfeps::core
  LABELS long)
