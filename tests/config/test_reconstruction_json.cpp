// JSON <-> ReconstructionParams: round trip, partial sections, and every error path names its key.
#include "config/reconstruction_json.h"

#include "core/errors.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace rfeps;
using nlohmann::json;

namespace {
std::string error_of(const json& j) {
  try {
    config::reconstruction_params_from_json(j);
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ReconstructionJson, EmptyObjectGivesDefaults) {
  const auto p = config::reconstruction_params_from_json(json::object());
  const pipeline::ReconstructionParams d;
  EXPECT_EQ(p.base.depth, d.base.depth);
  EXPECT_EQ(p.power.edge_weight, 8.0);
  EXPECT_EQ(p.power.other_weight, 0.0);
  EXPECT_EQ(config::reconstruction_params_to_json(p), config::reconstruction_params_to_json(d));
}

TEST(ReconstructionJson, RoundTripAndPartialOverride) {
  pipeline::ReconstructionParams p;
  p.base.backend = pipeline::PoissonBackend::CgalDelaunay;
  p.base.depth = 8;
  p.power.edge_weight = 0;
  p.repair.fill_holes = false;
  p.features.dihedral_min_deg = 25;
  p.delta = 0.01;
  const json j = config::reconstruction_params_to_json(p);
  const auto q = config::reconstruction_params_from_json(j);
  EXPECT_EQ(config::reconstruction_params_to_json(q), j);
  EXPECT_EQ(q.base.backend, pipeline::PoissonBackend::CgalDelaunay);
  const auto r = config::reconstruction_params_from_json(json::parse(R"({"base_surface": {"depth": 7}})"));
  EXPECT_EQ(r.base.depth, 7);
  EXPECT_EQ(r.base.scale, 1.1);
}

TEST(ReconstructionJson, ErrorsNameTheKeyPath) {
  EXPECT_EQ(error_of(json::parse(R"({"power_diagram": {"edge_weight": "8"}})")),
            "reconstruction.power_diagram.edge_weight: expected a number");
  EXPECT_NE(error_of(json::parse(R"({"base_surface": {"dept": 7}})")).find("reconstruction.base_surface.dept: unknown key"),
            std::string::npos);
  EXPECT_EQ(error_of(json::parse(R"({"base_surface": {"depth": 7.5}})")),
            "reconstruction.base_surface.depth: expected an integer");
  EXPECT_EQ(error_of(json::parse(R"({"repair": {"fill_holes": 1}})")),
            "reconstruction.repair.fill_holes: expected true or false");
  EXPECT_EQ(error_of(json::parse(R"({"repair": []})")), "reconstruction.repair: expected an object");
  EXPECT_EQ(error_of(json::parse("[]")), "reconstruction: expected an object");
  EXPECT_EQ(error_of(json::parse(R"({"base_surface": {"backend": "meshlab"}})")),
            "reconstruction.base_surface.backend: unknown value \"meshlab\" (expected one of \"open3d\", \"cgal\")");
  const std::string range = error_of(json::parse(R"({"base_surface": {"depth": 30}})"));
  EXPECT_NE(range.find("reconstruction: "), std::string::npos);
  EXPECT_NE(range.find("depth"), std::string::npos);
}
