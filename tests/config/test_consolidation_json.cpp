#include "config/consolidation_json.h"
#include "core/errors.h"

#include <gtest/gtest.h>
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
  EXPECT_EQ(d.denoise.filter_source, pipeline::FilterSource::Denoised);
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
  const auto q = consolidation_from_json(json::parse(
      R"({"refine_points": {"solver": "gauss_newton", "rings": 2, "free_normals": true, "cg_tolerance": 1e-4},
          "edge_points": {"solve": "truncated", "truncation": 0.1}})"));
  EXPECT_EQ(q.refine_points.solver, pipeline::RefineSolver::GaussNewton);
  EXPECT_EQ(q.refine_points.rings, 2);
  EXPECT_TRUE(q.refine_points.free_normals);
  EXPECT_EQ(q.refine_points.cg_tolerance, 1e-4);
  EXPECT_EQ(q.edge_points.solve, pipeline::EdgePointSolve::Truncated);
  EXPECT_EQ(q.edge_points.truncation, 0.1);
  EXPECT_EQ(consolidation_to_json(q)["refine_points"]["solver"], "gauss_newton");
  EXPECT_EQ(consolidation_to_json(q)["edge_points"]["solve"], "truncated");
  const auto o = consolidation_from_json(json::parse(
      R"({"denoise": {"orientation": "mst", "patch_orientation": {"patch_angle_deg": 25, "min_crease_patch_points": 7}}})"));
  EXPECT_EQ(o.denoise.orientation, pipeline::NormalOrientation::Mst);
  EXPECT_EQ(o.denoise.patch_orientation.patch_angle_deg, 25.0);
  EXPECT_EQ(o.denoise.patch_orientation.min_crease_patch_points, 7);
  EXPECT_EQ(o.denoise.patch_orientation.smooth_angle_deg, pipeline::PatchOrientationParams().smooth_angle_deg);
  EXPECT_EQ(consolidation_to_json(o)["denoise"]["patch_orientation"]["patch_angle_deg"], 25.0);
  const auto f = consolidation_from_json(json::parse(R"({"denoise": {"filter_angle_deg": 20, "filter_source": "input"}})"));
  EXPECT_EQ(f.denoise.filter_angle_deg, 20.0);
  EXPECT_EQ(f.denoise.filter_source, pipeline::FilterSource::Input);
  EXPECT_EQ(consolidation_to_json(f)["denoise"]["filter_source"], "input");
  EXPECT_NE(error_of(json::parse(R"({"denoise": {"filter_source": "gt"}})")).find("filter_source"), std::string::npos);
  EXPECT_EQ(consolidation_from_json(json::parse(R"({"denoise": {"orientation": "patches"}})")).denoise.orientation,
            pipeline::NormalOrientation::Patches);
}

TEST(ConsolidationJson, ErrorsNameTheKeyPath) {
  EXPECT_EQ(error_of(json::parse(R"({"denoise": {"xi": "big"}})")), "consolidation.denoise.xi: expected a number");
  EXPECT_EQ(error_of(json::parse(R"({"denoise": {"zeta": 1}})")), "consolidation.denoise.zeta: unknown key");
  EXPECT_EQ(error_of(json::parse(R"({"bogus": 1})")), "consolidation.bogus: unknown key");
  EXPECT_EQ(error_of(json::parse(R"({"edge_zone": 3})")), "consolidation.edge_zone: expected an object");
  EXPECT_NE(error_of(json::parse(R"({"edge_zone": {"method": "fuzzy"}})")).find("consolidation.edge_zone.method"),
            std::string::npos);
  EXPECT_EQ(error_of(json::parse(R"({"refine_points": {"max_iterations": 2.5}})")),
            "consolidation.refine_points.max_iterations: expected an integer");
  EXPECT_NE(error_of(json::parse(R"({"refine_points": {"solver": "newton"}})")).find("consolidation.refine_points.solver"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"refine_points": {"rings": 0}})")).find("consolidation.refine_points"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"edge_points": {"solve": "svd"}})")).find("consolidation.edge_points.solve"),
            std::string::npos);
  EXPECT_EQ(error_of(json::parse(R"({"normalize": 1})")), "consolidation.normalize: expected true or false");
  EXPECT_NE(error_of(json::parse(R"({"edge_points": {"mu": -1}})")).find("consolidation.edge_points"),
            std::string::npos);
  EXPECT_EQ(error_of(json::parse("[1]")), "consolidation: expected an object");
  EXPECT_EQ(error_of(json::parse(R"({"denoise": {"patch_orientation": {"angle": 1}}})")),
            "consolidation.denoise.patch_orientation.angle: unknown key");
  EXPECT_NE(error_of(json::parse(R"({"denoise": {"patch_orientation": {"patch_angle_deg": 95}}})"))
                .find("consolidation.denoise"),
            std::string::npos);
}

}  // namespace
}  // namespace rfeps::config
