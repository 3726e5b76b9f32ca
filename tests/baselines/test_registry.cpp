#include "baselines/registry.h"

#include "baselines_test_util.h"
#include "config/baselines_json.h"
#include "core/errors.h"
#include "gt/mesh_checks.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace rfeps::baselines {
namespace {

using nlohmann::json;
using testing::sampled;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, Names) {
  const MethodRegistry r = MethodRegistry::with_baselines();
  EXPECT_EQ(r.consolidation_names(), (std::vector<std::string>{"ear", "none", "rimls"}));
  EXPECT_EQ(r.reconstruction_names(), (std::vector<std::string>{"gd", "rimls"}));
}

TEST(Registry, UnknownNameListsValidOnes) {
  const MethodRegistry r = MethodRegistry::with_baselines();
  const std::string m = message_of([&] { r.consolidation("ecnet", json::object()); });
  EXPECT_NE(m.find("consolidation.method: unknown consolidation method 'ecnet'"), std::string::npos) << m;
  EXPECT_NE(m.find("valid: ear, none, rimls"), std::string::npos) << m;
  const std::string m2 = message_of([&] { r.reconstruction("p2s", json::object()); });
  EXPECT_NE(m2.find("valid: gd, rimls"), std::string::npos) << m2;
}

TEST(Registry, OwnMethodsCanBeAdded) {
  MethodRegistry r = MethodRegistry::with_baselines();
  r.add_reconstruction("spr", [](const json&, const std::string&) -> ReconstructionFn {
    return [](const PointCloud&) { return ReconstructionOutput{}; };
  });
  EXPECT_EQ(r.reconstruction_names().size(), 3u);
  EXPECT_THROW(r.add_reconstruction("gd", [](const json&, const std::string&) {
    return ReconstructionFn{};
  }), InvalidInputError);
}

TEST(Registry, RunsMethods) {
  const MethodRegistry r = MethodRegistry::with_baselines();
  const PointCloud in = sampled("sphere", 3000, 0.0, 41);
  const ConsolidationOutput none = r.consolidation("none", json())(in);
  EXPECT_EQ(none.cloud.P, in.P);
  const ConsolidationOutput rim =
      r.consolidation("rimls", json{{"use_input_normals", true}, {"h", 3.0}})(in);
  EXPECT_EQ(rim.cloud.size(), in.size());
  EXPECT_GT(rim.seconds, 0);
  const ReconstructionOutput gd = r.reconstruction("gd", json::object())(in);
  EXPECT_GT(gt::check_mesh(gd.mesh).signed_volume, 0);
  const ReconstructionOutput rm = r.reconstruction("rimls", json{{"cell", 1.5}})(in);
  EXPECT_TRUE(gt::check_mesh(rm.mesh).closed_manifold());
}

TEST(Registry, ParamErrorsNameTheKeyPath) {
  const MethodRegistry r = MethodRegistry::with_baselines();
  std::string m = message_of([&] { r.consolidation("ear", json{{"sharpnes_angle", 20}}); });
  EXPECT_NE(m.find("consolidation.params.sharpnes_angle: unknown key"), std::string::npos) << m;
  m = message_of([&] { r.consolidation("ear", json{{"sharpness_angle", "sharp"}}); });
  EXPECT_EQ(m, "consolidation.params.sharpness_angle: expected a number");
  m = message_of([&] { r.consolidation("rimls", json{{"normals", {{"k", 2.5}}}}); });
  EXPECT_EQ(m, "consolidation.params.normals.k: expected an integer");
  m = message_of([&] { r.consolidation("rimls", json{{"normals", {{"estimator", "svd"}}}}); });
  EXPECT_NE(m.find("consolidation.params.normals.estimator: "), std::string::npos) << m;
  m = message_of([&] { r.reconstruction("gd", json{{"beta", -1}}); });
  EXPECT_NE(m.find("reconstruction.params: gd.beta"), std::string::npos) << m;
  m = message_of([&] { r.reconstruction("rimls", json{{"use_input_normals", false}}); });
  EXPECT_NE(m.find("reconstruction.params.use_input_normals: unknown key"), std::string::npos) << m;
  m = message_of([&] { r.consolidation("none", json{{"x", 1}}); });
  EXPECT_NE(m.find("consolidation.params.x: unknown key"), std::string::npos) << m;
  m = message_of([&] { r.consolidation("none", json::array()); });
  EXPECT_EQ(m, "consolidation.params: expected an object");
}

TEST(BaselinesJson, RoundTrip) {
  EarParams e;
  e.sharpness_angle = 17;
  e.normals.estimator = NormalEstimator::Pca;
  e.upsample_ratio = 3;
  const EarParams e2 = config::ear_params_from_json(config::to_json(e), "ear");
  EXPECT_EQ(config::to_json(e2), config::to_json(e));
  EXPECT_EQ(e2.normals.estimator, NormalEstimator::Pca);
  RimlsParams rp;
  rp.sigma_r = 1;
  rp.h = 5;
  EXPECT_EQ(config::to_json(config::rimls_params_from_json(config::to_json(rp), "r")),
            config::to_json(rp));
  RimlsMeshParams mp;
  mp.cell = 0.75;
  mp.margin = 4;
  const RimlsMeshParams mp2 = config::rimls_mesh_params_from_json(config::to_json(mp), "m");
  EXPECT_EQ(mp2.cell, 0.75);
  EXPECT_EQ(mp2.margin, 4);
  EXPECT_TRUE(mp2.rimls.use_input_normals);
  AdvancingFrontParams ap;
  ap.beta = 0.4;
  EXPECT_EQ(config::advancing_front_params_from_json(config::to_json(ap), "g").beta, 0.4);
  // Defaults from null.
  EXPECT_EQ(config::to_json(config::ear_params_from_json(json(), "ear")), config::to_json(EarParams{}));
}

}  // namespace
}  // namespace rfeps::baselines
