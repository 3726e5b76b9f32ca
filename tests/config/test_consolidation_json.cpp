#include "config/consolidation_json.h"
#include "core/errors.h"

#include <gtest/gtest.h>
#include <functional>
#include <nlohmann/json.hpp>

namespace rfeps::config {
namespace {

using nlohmann::json;

std::string error_of(const json& j) {
  try {
    consolidation_from_json(j);
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}

TEST(ConsolidationJson, DefaultsRoundTripAndOverrides) {
  const pipeline::ConsolidationParams d = consolidation_from_json(json::object());
  EXPECT_EQ(d.denoise.xi, 0.01);
  EXPECT_EQ(d.denoise.filter_angle_deg, 30.0);
  EXPECT_EQ(d.edge_points.mu, 0.01);
  const json full = consolidation_to_json(d);
  EXPECT_EQ(consolidation_to_json(consolidation_from_json(full)), full);
  const auto p = consolidation_from_json(json::parse(
      R"({"denoise": {"xi": 0.01, "scaling": "normalized"}, "edge_zone": {"method": "kmeans"},
          "refine_points": {"scope": "all"}, "perturbation": {"stage": "before_edge_points", "tau": 0.1, "seed": 9},
          "neighbourhood": {"radius": 3}})"));
  EXPECT_EQ(p.denoise.xi, 0.01);
  EXPECT_EQ(p.denoise.scaling, pipeline::DenoiseScaling::Normalized);
  EXPECT_EQ(p.edge_zone.method, pipeline::EdgeZoneMethod::KMeans);
  EXPECT_EQ(p.refine_points.scope, pipeline::RefineScope::All);
  EXPECT_EQ(p.perturbation.stage, pipeline::PerturbationStage::BeforeEdgePoints);
  EXPECT_EQ(p.perturbation.seed, 9u);
  EXPECT_EQ(p.neighbourhood.radius, 3.0);
  EXPECT_EQ(consolidation_to_json(p)["denoise"]["scaling"], "normalized");
  const auto o = consolidation_from_json(json::parse(
      R"({"denoise": {"orientation": "mst", "side_aware": false,
                      "patch_orientation": {"parity": {"enabled": false, "thin_sheets": false}}},
          "edge_zone": {"faces_meet": false}, "edge_points": {"max_shift": 0}})"));
  EXPECT_EQ(o.denoise.orientation, pipeline::NormalOrientation::Mst);
  EXPECT_FALSE(o.denoise.side_aware);
  EXPECT_FALSE(o.denoise.patch_orientation.parity.enabled);
  EXPECT_FALSE(o.denoise.patch_orientation.parity.thin_sheets);
  EXPECT_FALSE(o.edge_zone.faces_meet);
  EXPECT_EQ(o.edge_points.max_shift, 0.0);
  EXPECT_EQ(consolidation_to_json(o)["denoise"]["patch_orientation"]["parity"]["thin_sheets"], false);
  EXPECT_EQ(consolidation_from_json(json::parse(R"({"denoise": {"orientation": "patches"}})")).denoise.orientation,
            pipeline::NormalOrientation::Patches);
  // The whole section has the 39 keys of configs/paper_defaults.json (the settings removed in
  // rfeps-consolidation-11 are constants now; rfeps-consolidation-12 added outliers.mode,
  // rfeps-consolidation-13 neighbourhood.max_noise_ratio).
  std::function<int(const json&)> count = [&](const json& j) {
    int c = 0;
    for (const auto& [k, v] : j.items()) c += v.is_object() ? count(v) : 1;
    return c;
  };
  EXPECT_EQ(count(full), 39);
}

TEST(ConsolidationJson, ErrorsNameTheKeyPath) {
  EXPECT_EQ(error_of(json::parse(R"({"denoise": {"xi": "big"}})")), "consolidation.denoise.xi: expected a number");
  EXPECT_EQ(error_of(json::parse(R"({"denoise": {"zeta": 1}})")), "consolidation.denoise.zeta: unknown key");
  EXPECT_EQ(error_of(json::parse(R"({"bogus": 1})")), "consolidation.bogus: unknown key");
  EXPECT_EQ(error_of(json::parse(R"({"edge_zone": 3})")), "consolidation.edge_zone: expected an object");
  EXPECT_NE(error_of(json::parse(R"({"edge_zone": {"method": "fuzzy"}})")).find("consolidation.edge_zone.method"),
            std::string::npos);
  EXPECT_EQ(error_of(json::parse(R"({"denoise": {"max_iterations": 2.5}})")),
            "consolidation.denoise.max_iterations: expected an integer");
  EXPECT_NE(error_of(json::parse(R"({"refine_points": {"scope": "some"}})")).find("consolidation.refine_points.scope"),
            std::string::npos);
  EXPECT_EQ(error_of(json::parse(R"({"renormalize_after_refinement": 1})")),
            "consolidation.renormalize_after_refinement: expected true or false");
  EXPECT_NE(error_of(json::parse(R"({"edge_points": {"mu": -1}})")).find("consolidation.edge_points"),
            std::string::npos);
  EXPECT_EQ(error_of(json::parse("[1]")), "consolidation: expected an object");
  EXPECT_EQ(error_of(json::parse(R"({"denoise": {"patch_orientation": {"angle": 1}}})")),
            "consolidation.denoise.patch_orientation.angle: unknown key");
  // A setting removed in rfeps-consolidation-11 is an unknown key, not silently ignored.
  for (const char* removed : {R"({"refine_points": {"solver": "gauss_newton"}})", R"({"edge_points": {"fill_spacing": 1}})",
                              R"({"denoise": {"patch_orientation": {"min_support": 1}}})", R"({"normalize": true})",
                              R"({"denoise": {"patch_orientation": {"parity": {"gap": 2}}}})"})
    EXPECT_NE(error_of(json::parse(removed)).find("unknown key"), std::string::npos) << removed;
}

}  // namespace
}  // namespace rfeps::config
