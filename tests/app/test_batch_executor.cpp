// The batch executor's input stage: ground truth of each model kind, seeded sampling and noise,
// input.ply, and the errors that make a case fail.
#include "app/batch_executor.h"
#include "batch/cases.h"
#include "core/errors.h"
#include "core/io.h"
#include "gt/sampling.h"
#include "gt/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace rfeps::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Executor : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rfeps_app_exec_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "case");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& rel) const { return (dir_ / rel).string(); }
  void write(const std::string& rel, const std::string& text) const { std::ofstream(path(rel)) << text; }
  std::vector<batch::Case> cases(const std::string& manifest, const std::string& experiment) const {
    write("m.json", manifest);
    return batch::expand_cases(batch::load_manifest(path("m.json"), check_builtin_shape),
                               batch::parse_experiment(json::parse(experiment), "e.json"));
  }
  fs::path dir_;
};

TEST_F(Executor, BuiltinShapeSamplesWithTheSeedsOfRfepsSample) {
  const auto cs = cases(R"({"models": [{"name": "cube", "shape": "cube"}]})",
                        R"({"n_points": 2000, "noise_levels": [0.005], "seeds": [7]})");
  ASSERT_EQ(cs.size(), 1u);
  const json r = execute_case(cs[0], path("case"));
  const PointCloud in = read_point_cloud(path("case/input.ply"));
  // The same cloud as `rfeps sample --n 2000 --noise 0.005 --seed 7` on the cube.
  const gt::ShapeModel cube = gt::make_shape("cube");
  gt::SurfaceSamples s = gt::sample_surface(cube.mesh, 2000, 7);
  const double sigma = gt::noise_sigma(0.005, cube.mesh.V);
  EXPECT_NEAR(sigma, 0.005 * std::sqrt(3.0), 1e-15);  // unit cube: diagonal sqrt(3)
  gt::add_gaussian_noise(s.P, sigma, 7 ^ 0x6e6f697365ULL);
  ASSERT_EQ(in.P.rows(), 2000);
  EXPECT_EQ((in.P - s.P).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((in.N - s.N).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r["input"]["points"], 2000);
  EXPECT_DOUBLE_EQ(r["input"]["noise_sigma"].get<double>(), sigma);
  EXPECT_EQ(r["ground_truth"]["feature_source"], "builtin");
  EXPECT_EQ(r["ground_truth"]["feature_curves"], 12);
  EXPECT_DOUBLE_EQ(r["ground_truth"]["feature_length"].get<double>(), 12.0);
  EXPECT_EQ(r["seeds"]["sample"], 7);
  EXPECT_EQ(r["seeds"]["noise"], 7 ^ 0x6e6f697365ULL);
  EXPECT_FALSE(r.contains("metrics"));  // no evaluation wired in yet: no numbers made up
  const batch::Executor ex = make_case_executor();
  EXPECT_EQ(ex.version, kExecutorVersion);
}

TEST_F(Executor, MeshFileWithAbcFeaturesOrDihedralFallback) {
  write_mesh(path("cube.off"), gt::make_shape("cube").mesh);
  write("cube_edges.yml", "curves:\n- sharp: true\n  vert_indices: [0, 1]\n- sharp: false\n  vert_indices: [1, 2]\n");
  const auto cs = cases(R"({"models": [{"name": "abc", "mesh": "cube.off", "features": "cube_edges.yml"},
                                       {"name": "dih", "mesh": "cube.off"}]})",
                        R"({"n_points": 500, "noise_levels": [0]})");
  ASSERT_EQ(cs.size(), 2u);
  const json a = execute_case(cs[0], path("case"));
  EXPECT_EQ(a["ground_truth"]["feature_curves"], 1);
  EXPECT_EQ(a["ground_truth"]["feature_source"], "abc_yml:" + path("cube_edges.yml"));
  EXPECT_EQ(a["input"]["noise_sigma"], 0.0);
  const json d = execute_case(cs[1], path("case"));
  EXPECT_EQ(d["ground_truth"]["feature_source"].get<std::string>().rfind("dihedral:", 0), 0u);
  EXPECT_EQ(d["ground_truth"]["feature_length"], 12.0);  // the cube's 12 unit edges
  EXPECT_EQ(read_point_cloud(path("case/input.ply")).P.rows(), 500);
}

TEST_F(Executor, RawCloudIsUsedAsIsWithNoiseRelativeToItsBox) {
  PointCloud c;
  c.P.resize(4, 3);
  c.P << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  write_point_cloud(path("scan.ply"), c);
  const auto cs = cases(R"({"models": [{"name": "scan", "cloud": "scan.ply"}]})",
                        R"({"n_points": 100, "noise_levels": [0, 0.01]})");
  const json clean = execute_case(cs[0], path("case"));
  EXPECT_EQ(clean["input"]["points"], 4);
  EXPECT_FALSE(clean["ground_truth"]["available"].get<bool>());
  EXPECT_EQ((read_point_cloud(path("case/input.ply")).P - c.P).cwiseAbs().maxCoeff(), 0.0);
  const json noisy = execute_case(cs[1], path("case"));
  EXPECT_DOUBLE_EQ(noisy["input"]["noise_sigma"].get<double>(), 0.01 * std::sqrt(3.0));
  EXPECT_GT((read_point_cloud(path("case/input.ply")).P - c.P).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(Executor, BadInputsThrowSoTheCaseFails) {
  EXPECT_THROW(check_builtin_shape("torus"), InvalidInputError);
  EXPECT_NO_THROW(check_builtin_shape("wedge45"));
  write("broken.off", "OFF\n3 1 0\n0 0 0\n");
  const auto cs = cases(R"({"models": [{"name": "b", "mesh": "broken.off"}]})", R"({"noise_levels": [0]})");
  EXPECT_THROW(execute_case(cs[0], path("case")), std::exception);
  EXPECT_FALSE(fs::exists(path("case/input.ply")));
}

}  // namespace
}  // namespace rfeps::app
