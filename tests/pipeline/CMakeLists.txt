rfeps_add_test(test_pipeline
  SOURCES test_denoise.cpp test_edge_zone.cpp test_stages.cpp test_edge_points.cpp test_consolidate.cpp
  LIBS rfeps::pipeline rfeps::gt)
rfeps_add_test(test_orientation
  SOURCES test_orientation.cpp test_ray_parity.cpp
  LIBS rfeps::pipeline rfeps::gt)
rfeps_add_test(test_orientation_long
  SOURCES test_orientation_long.cpp
  LIBS rfeps::pipeline rfeps::gt
  LABELS long)
rfeps_add_test(test_pipeline_long
  SOURCES test_consolidate_long.cpp
  LIBS rfeps::pipeline rfeps::gt
  LABELS long)
rfeps_add_test(test_reconstruct
  SOURCES test_mesh_check.cpp test_reconstruct.cpp
  LIBS rfeps::pipeline rfeps::gt rfeps::core)
rfeps_add_test(test_reconstruct_long
  SOURCES test_reconstruct_long.cpp
  LIBS rfeps::pipeline rfeps::gt rfeps::core
  LABELS long)
rfeps_add_test(test_resolution
  SOURCES test_resolution.cpp
  LIBS rfeps::pipeline rfeps::gt rfeps::core OpenMP::OpenMP_CXX)
rfeps_add_test(test_outlier_removal
  SOURCES test_outlier_removal.cpp
  LIBS rfeps::pipeline rfeps::acquisition rfeps::eval rfeps::gt OpenMP::OpenMP_CXX)
