#include "core/errors.h"
#include "core/io.h"
#include "gt/features.h"
#include "gt/shapes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace rfeps::gt {
namespace {

namespace fs = std::filesystem;

class GroundTruthFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rfeps_gt_load_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(GroundTruthFiles, DihedralFeaturesWhenNoYmlSitsBeside) {
  const ShapeModel cube = make_shape("cube");
  const std::string path = (dir_ / "cube.off").string();
  write_mesh(path, cube.mesh);
  GroundTruth gt = load_ground_truth(path);
  EXPECT_EQ(gt.feature_source, "dihedral:30");
  EXPECT_EQ(gt.mesh.V.rows(), 8);
  EXPECT_EQ(gt.mesh.F.rows(), 12);
  ASSERT_EQ(gt.features.size(), 12u);
  EXPECT_NEAR(gt.features.total_length(), 12.0, 1e-12);
  gt = load_ground_truth(path, 95.0);
  EXPECT_EQ(gt.feature_source, "dihedral:95");
  EXPECT_EQ(gt.features.size(), 0u);
  // The block through a binary PLY: the same curves as built.
  const ShapeModel block = make_shape("block");
  const std::string bp = (dir_ / "block.ply").string();
  write_mesh(bp, block.mesh);
  gt = load_ground_truth(bp);
  EXPECT_EQ(gt.features.size(), block.features.size());
  EXPECT_NEAR(gt.features.total_length(), block.features.total_length(), 1e-9);
}

TEST_F(GroundTruthFiles, AbcYmlBesideTheMeshWins) {
  const ShapeModel cube = make_shape("cube");
  const std::string obj = (dir_ / "00000007_abc_trimesh_000.obj").string();
  write_mesh(obj, cube.mesh);
  const std::string yml = (dir_ / "00000007_abc_features_000.yml").string();
  std::ofstream(yml) << "curves:\n- sharp: true\n  type: Line\n  vert_indices: [0, 1]\n"
                        "- sharp: false\n  type: Line\n  vert_indices: [1, 2]\n";
  GroundTruth gt = load_ground_truth(obj);
  EXPECT_EQ(gt.feature_source, "abc_yml:" + yml);
  ASSERT_EQ(gt.features.size(), 1u);
  EXPECT_EQ(gt.features.curves[0].row(0), gt.mesh.V.row(0));
  EXPECT_EQ(gt.features.curves[0].row(1), gt.mesh.V.row(1));
  // Same-stem .yml comes first.
  const std::string same = (dir_ / "00000007_abc_trimesh_000.yml").string();
  std::ofstream(same) << "curves: []\n";
  gt = load_ground_truth(obj);
  EXPECT_EQ(gt.feature_source, "abc_yml:" + same);
  EXPECT_EQ(gt.features.size(), 0u);
  // A broken yml is an error, not a silent fall-back.
  std::ofstream(same) << "curves:\n- sharp: true\n  vert_indices: [0, 8]\n";
  EXPECT_THROW(load_ground_truth(obj), InvalidInputError);
}

TEST_F(GroundTruthFiles, Errors) {
  EXPECT_THROW(load_ground_truth((dir_ / "missing.off").string()), std::exception);
  const std::string path = (dir_ / "cube.off").string();
  write_mesh(path, make_shape("cube").mesh);
  EXPECT_THROW(load_ground_truth(path, -5), InvalidInputError);
  EXPECT_THROW(load_ground_truth(path, 180), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::gt
