// The batch executor's input stage: ground truth of each model kind, seeded sampling and noise,
// input.ply, and the errors that make a case fail.
#include "app/batch_executor.h"
#include "batch/cases.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io.h"
#include "gt/sampling.h"
#include "gt/shapes.h"

#include <gtest/gtest.h>
#include <omp.h>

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
  // The pipeline ran and was evaluated against the cube: outputs exist, metrics are plausible
  // (2000 points on a unit cube: spacing ~0.012 in the unit-diagonal frame, so CD is far below
  // 1e-3 and above 0), and the mesh is closed.
  for (const char* f : {"consolidated.ply", "mesh.ply", "feature_lines.obj"})
    EXPECT_TRUE(fs::exists(path(std::string("case/") + f))) << f;
  ASSERT_TRUE(r.contains("metrics"));
  EXPECT_GT(r["metrics"]["cd"].get<double>(), 0.0);
  EXPECT_LT(r["metrics"]["cd"].get<double>(), 1e-3);
  EXPECT_GT(r["metrics"]["f1"].get<double>(), 0.0);
  EXPECT_TRUE(r["mesh_health"]["closed"].get<bool>());
  EXPECT_TRUE(r.contains("ceiling"));
  EXPECT_GT(r["times"]["t1"].get<double>(), 0.0);
  const batch::Executor ex = make_case_executor();
  EXPECT_EQ(ex.version, kExecutorVersion);
  // rfeps consolidation cases carry the version of its defaults, rpd/rvd cases that of the dual's
  // repair; the other methods neither.
  batch::Case c = cs[0];
  c.method.reconstruction = "spr";
  EXPECT_EQ(ex.version_of(c), std::string(kExecutorVersion) + "/" + kRfepsConsolidationVersion);
  c.method.reconstruction = "rpd";
  EXPECT_EQ(ex.version_of(c), std::string(kExecutorVersion) + "/" + kRfepsConsolidationVersion + "/" + kDualRepairVersion);
  c.method.consolidation = "ear";
  c.method.reconstruction = "rvd";
  EXPECT_EQ(ex.version_of(c), std::string(kExecutorVersion) + "/" + kDualRepairVersion);
  c.method.reconstruction = "gd";
  EXPECT_EQ(ex.version_of(c), kExecutorVersion);
}

// Every case draws its preview sheet unless the experiment says "render": false; the key does not
// change the case's hash.
TEST_F(Executor, CasesWritePreviewsUnlessTheExperimentTurnsThemOff) {
  const std::string manifest = R"({"models": [{"name": "cube", "shape": "cube"}]})";
  const auto on = cases(manifest, R"({"n_points": 2000, "noise_levels": [0]})");
  const auto off = cases(manifest, R"({"n_points": 2000, "noise_levels": [0], "render": false})");
  ASSERT_EQ(on.size(), 1u);
  ASSERT_EQ(off.size(), 1u);
  EXPECT_EQ(on[0].hash, off[0].hash);
  EXPECT_TRUE(on[0].render);
  EXPECT_FALSE(off[0].render);
  const json r = execute_case(on[0], path("case"));
  EXPECT_EQ(r.value("preview", ""), "preview.png");
  EXPECT_FALSE(r.contains("preview_error"));
  std::ifstream png(path("case/preview.png"), std::ios::binary);
  char sig[4] = {};
  png.read(sig, 4);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  fs::create_directories(path("case_off"));
  const json r_off = execute_case(off[0], path("case_off"));
  EXPECT_FALSE(r_off.contains("preview"));
  EXPECT_FALSE(fs::exists(path("case_off/preview.png")));
  EXPECT_THROW(cases(manifest, R"({"render": "yes"})"), InvalidInputError);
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
  // A raw scan: positions only (no normals, no ground truth), all of its points used.
  PointCloud c;
  c.P = gt::sample_surface(gt::make_shape("cube").mesh, 3000, 3).P;
  write_point_cloud(path("scan.ply"), c);
  const auto cs = cases(R"({"models": [{"name": "scan", "cloud": "scan.ply"}]})",
                        R"({"n_points": 100, "noise_levels": [0, 0.01]})");
  const json clean = execute_case(cs[0], path("case"));
  EXPECT_EQ(clean["input"]["points"], 3000);
  EXPECT_FALSE(clean["ground_truth"]["available"].get<bool>());
  EXPECT_EQ((read_point_cloud(path("case/input.ply")).P - c.P).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(fs::exists(path("case/mesh.ply")));
  EXPECT_FALSE(clean.contains("metrics"));  // no ground truth: no numbers
  const json noisy = execute_case(cs[1], path("case"));
  EXPECT_DOUBLE_EQ(noisy["input"]["noise_sigma"].get<double>(), gt::noise_sigma(0.01, c.P));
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


/// A record without what differs between two runs of the same case (timings, run details) and
/// without the reuse note.
json comparable(json r) {
  for (const char* k : {"wall_time_s", "started_at", "threads", "times", "consolidation_reuse", "schema_version"})
    r.erase(k);
  for (const char* k : {"mesh", "points"})
    if (r.contains("inputs")) r["inputs"].erase(k);
  return r;
}

TEST_F(Executor, ConsolidationIsComputedOnceAndReusedWithTheSameNumbers) {
  // 2 consolidations (none, rimls) x 2 reconstructions (rimls, spr) of one input: the memo
  // computes each consolidation once; the metrics equal those of independent runs. (Not gd: two
  // runs of CGAL's advancing front on the same cloud gave the same face count but slightly
  // different metrics here, so gd is not bit-reproducible and cannot show equality.)
  const auto cs = cases(R"({"models": [{"name": "cube", "shape": "cube"}]})",
                        R"({"n_points": 3000, "noise_levels": [0.005], "seeds": [3],
                            "methods": [{"consolidation": "none", "reconstruction": "rimls"},
                                        {"consolidation": "rimls", "reconstruction": "rimls"},
                                        {"consolidation": "none", "reconstruction": "spr"},
                                        {"consolidation": "rimls", "reconstruction": "spr"}]})");
  ASSERT_EQ(cs.size(), 4u);
  EXPECT_EQ(consolidation_key(cs[0]), consolidation_key(cs[2]));
  EXPECT_EQ(consolidation_key(cs[1]), consolidation_key(cs[3]));
  EXPECT_NE(consolidation_key(cs[0]), consolidation_key(cs[1]));
  auto memo = std::make_shared<ConsolidationMemo>();
  batch::RunOptions opt;
  opt.jobs = 2;
  opt.omp_threads = 1;
  const batch::BatchResult br = batch::run_batch(cs, path("grouped"), opt, make_case_executor(memo));
  for (const auto& o : br.cases) EXPECT_TRUE(o.error.empty()) << o.id << ": " << o.error;
  ASSERT_TRUE(br.all_ok());
  EXPECT_EQ(memo->computations(), 2u);
  EXPECT_EQ(memo->hits(), 2u);
  const auto record = [&](const batch::Case& c) {
    return json::parse(read_text_file(path("grouped/" + c.id + "/case.json")));
  };
  for (std::size_t first : {0u, 1u}) {
    const json a = record(cs[first]), b = record(cs[first + 2]);
    EXPECT_FALSE(a["consolidation_reuse"]["reused"].get<bool>());
    EXPECT_TRUE(b["consolidation_reuse"]["reused"].get<bool>());
    EXPECT_EQ(a["consolidation_reuse"]["computed_in"], cs[first].id);
    EXPECT_EQ(b["consolidation_reuse"]["computed_in"], cs[first].id);
    EXPECT_EQ(a["consolidation_reuse"]["key"], b["consolidation_reuse"]["key"]);
    // The reused case carries the measured time of the consolidation that produced its cloud.
    EXPECT_EQ(a["times"]["consolidation"], b["times"]["consolidation"]);
    // "none" gets PCA normals (timed); RIMLS returns its own normals.
    EXPECT_EQ(a["times"].contains("normals"), first == 0u);
    EXPECT_EQ(a["times"].value("normals", -1.0), b["times"].value("normals", -1.0));
    EXPECT_GT(a["times"]["consolidation"].get<double>() + a["times"].value("normals", 0.0), 0.0);
    EXPECT_EQ(a["consolidation"], b["consolidation"]);
    // The clouds written by both cases are identical.
    const PointCloud pa = read_point_cloud(path("grouped/" + cs[first].id + "/consolidated.ply"));
    const PointCloud pb = read_point_cloud(path("grouped/" + cs[first + 2].id + "/consolidated.ply"));
    ASSERT_EQ(pa.P.rows(), pb.P.rows());
    EXPECT_EQ((pa.P - pb.P).cwiseAbs().maxCoeff(), 0.0);
  }
  // Without reuse: each case on its own gives the same records (metrics, health, counts).
  const int caller_threads = omp_get_max_threads();
  omp_set_num_threads(1);
  for (const batch::Case& c : cs) {
    fs::create_directories(path("plain/" + c.id));
    const json alone = execute_case(c, path("plain/" + c.id));
    EXPECT_FALSE(alone.contains("consolidation_reuse"));
    json grouped = record(c);
    for (const char* k : {"schema_version", "id", "hash", "status", "dataset", "experiment", "parameters", "executor",
                          "version", "host", "seeds"})
      grouped.erase(k);
    json plain = alone;
    plain.erase("seeds");
    ASSERT_TRUE(plain.contains("metrics")) << c.id;
    EXPECT_EQ(comparable(grouped), comparable(plain)) << c.id;
  }
  omp_set_num_threads(caller_threads);
  // A resumed batch: lose the computing case of "none"; the rerun computes that consolidation
  // once more (its other case is finished and not rerun) and gives the same numbers.
  const json before = record(cs[0]);
  fs::remove(path("grouped/" + cs[0].id + "/case.json"));
  auto memo2 = std::make_shared<ConsolidationMemo>();
  const batch::BatchResult br2 = batch::run_batch(cs, path("grouped"), opt, make_case_executor(memo2));
  EXPECT_EQ(br2.ran, 1u);
  EXPECT_EQ(memo2->computations(), 1u);
  EXPECT_EQ(comparable(record(cs[0])), comparable(before));
}

}  // namespace
}  // namespace rfeps::app
