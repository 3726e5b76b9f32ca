rfeps_add_test(test_gt
  SOURCES test_shapes.cpp test_features.cpp test_sampling.cpp test_mesh_checks.cpp
          test_ground_truth.cpp
  LIBS rfeps::gt)

# Opt-in: needs scripts/get_cgal_meshes.sh (ctest -L long).
rfeps_add_test(test_gt_cgal_meshes
  SOURCES test_cgal_meshes.cpp
  LIBS rfeps::gt nlohmann_json::nlohmann_json
  LABELS long)
