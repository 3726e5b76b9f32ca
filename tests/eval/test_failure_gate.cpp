// The failure gate (eval/failure_gate.h), the ground truth's topology it compares with
// (eval::gt_topology) and the stage figures of the reports (eval/stage_figures.h).
#include "eval/failure_gate.h"
#include "eval/metrics.h"
#include "eval/stage_figures.h"
#include "gt/sampling.h"
#include "tests/eval/fixtures.h"

#include <gtest/gtest.h>

namespace rfeps::eval {
namespace {

GateInput passing() {
  GateInput in;
  in.cd = 1.0e-5;
  in.f1 = 0.80;
  in.genus = 0;
  in.components = 1;
  in.ref_cd = 4.0e-5;
  in.ref_f1 = 0.40;
  in.ceiling_cd = 0.8e-5;
  in.ceiling_f1 = 0.85;
  in.gt_genus = 0;
  in.gt_components = 1;
  return in;
}

TEST(FailureGate, PassesAGoodCaseAndChecksEveryCriterion) {
  const GateVerdict v = failure_gate(passing());
  EXPECT_FALSE(v.failed);
  EXPECT_TRUE(v.reasons.empty());
  EXPECT_TRUE(v.cd_checked && v.f1_checked && v.topology_checked);
}

TEST(FailureGate, CdFailsOnlyAboveBothTheFloorAndTheCeilingFactors) {
  GateInput in = passing();
  in.cd = 8.01e-5;  // > 2 x 4e-5 and > 1.5 x 0.8e-5
  GateVerdict v = failure_gate(in);
  ASSERT_TRUE(v.failed);
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0].rfind("cd:", 0), 0u);
  in.cd = 7.99e-5;  // under 2 x the floor
  EXPECT_FALSE(failure_gate(in).failed);
  // A floor below the ceiling (a clean input GD interpolates exactly): 2 x floor is not enough.
  in.ref_cd = 0.5e-5;
  in.ceiling_cd = 1.0e-5;
  in.cd = 1.4e-5;  // > 2 x 0.5e-5, < 1.5 x 1e-5
  EXPECT_FALSE(failure_gate(in).failed);
  in.cd = 1.51e-5;
  EXPECT_TRUE(failure_gate(in).failed);
}

TEST(FailureGate, F1FailsMoreThanTheMarginBelowTheReference) {
  GateInput in = passing();
  in.ref_f1 = 0.90;
  in.f1 = 0.851;  // 0.049 below
  EXPECT_FALSE(failure_gate(in).failed);
  in.f1 = 0.849;  // 0.051 below
  const GateVerdict v = failure_gate(in);
  ASSERT_TRUE(v.failed);
  EXPECT_EQ(v.reasons[0].rfind("f1:", 0), 0u);
}

TEST(FailureGate, TopologyIsCheckedOnlyWhereTheCeilingResolvesTheGroundTruth) {
  GateInput in = passing();
  in.genus = 3;
  GateVerdict v = failure_gate(in);
  ASSERT_TRUE(v.failed);
  EXPECT_EQ(v.reasons[0].rfind("genus:", 0), 0u);
  in.genus = 0;
  in.components = 2;
  v = failure_gate(in);
  ASSERT_TRUE(v.failed);
  EXPECT_EQ(v.reasons[0].rfind("components:", 0), 0u);
  in.genus.reset();  // not a closed 2-manifold: undefined genus fails too
  in.components = 1;
  EXPECT_TRUE(failure_gate(in).failed);
  in.genus = 5;
  in.ceiling_f1 = 0.79;  // under 0.8: the ground truth is not well sampled, no topology check
  v = failure_gate(in);
  EXPECT_FALSE(v.failed);
  EXPECT_FALSE(v.topology_checked);
  in.ceiling_f1 = 0.9;
  in.gt_genus.reset();  // a GT that is not a closed 2-manifold has no genus to compare with
  EXPECT_FALSE(failure_gate(in).topology_checked);
}

TEST(FailureGate, WithoutAReferenceOnlyTheTopologyApplies) {
  GateInput in = passing();
  in.ref_cd.reset();
  in.ref_f1.reset();
  in.cd = 1.0;
  in.f1 = 0.0;
  GateVerdict v = failure_gate(in);
  EXPECT_FALSE(v.failed);
  EXPECT_FALSE(v.cd_checked);
  EXPECT_FALSE(v.f1_checked);
  in.components = 4;
  v = failure_gate(in);
  EXPECT_TRUE(v.failed);
  EXPECT_EQ(v.reasons.size(), 1u);
}

TEST(GtTopology, ComponentsCloserThanTheMergeDistanceCountAsOne) {
  // Two unit cubes side by side with a gap g along x, normalized as the evaluation does it
  // (the union's bounding-box diagonal is then sqrt((2 + g)^2 + 2)).
  for (const double gap : {0.001, 0.2}) {
    TriangleMesh m = test::merge(test::make_cube(1.0, 4), test::make_cube(1.0, 4, Eigen::Vector3d(1.0 + gap, 0, 0)));
    const double diag = std::sqrt((2 + gap) * (2 + gap) + 2);
    m.V /= diag;
    const gt::SurfaceSamples s = gt::sample_surface(m, 100000, 1);
    const GtTopology t = gt_topology(m, s, 0.003);
    EXPECT_TRUE(t.closed_manifold);
    ASSERT_TRUE(t.genus.has_value());
    EXPECT_EQ(*t.genus, 0);
    EXPECT_EQ(t.components, 2u);
    // 0.001 / diag = 0.0004 < 0.003: merged; 0.2 / diag = 0.08: apart.
    EXPECT_EQ(t.resolved_components, gap < 0.01 ? 1u : 2u) << "gap " << gap;
    EXPECT_EQ(t.merge_distance, 0.003);
  }
}

TEST(GtTopology, AnOpenMeshHasNoGenus) {
  TriangleMesh m = test::make_cube(1.0, 2);
  m.F.conservativeResize(m.F.rows() - 1, 3);
  const GtTopology t = gt_topology(m, gt::sample_surface(m, 1000, 1), 0.003);
  EXPECT_FALSE(t.closed_manifold);
  EXPECT_FALSE(t.genus.has_value());
  EXPECT_EQ(t.resolved_components, 1u);
}

TEST(StageFigures, DistancesAndFlipsOfPointsAgainstAnAnalyticSurface) {
  // Unit cube (diagonal sqrt 3): points 0.01 off the +z face, in the cube's own frame; the
  // figures are in the unit-diagonal frame, so the distance is 0.01 / sqrt 3.
  const TriangleMesh cube = test::make_cube(1.0, 2);
  const StageFigures sf(cube);
  Points P(4, 3), N(4, 3);
  P << 0.1, 0.1, 0.51, -0.2, 0.3, 0.51, 0.0, 0.0, 0.49, 0.2, -0.1, 0.49;
  N << 0, 0, 1, 0, 0, 1, 0, 0, -1, 0, 0, 1;
  const nlohmann::json j = sf.points(P, &N);
  const double d = 0.01 / std::sqrt(3.0);
  EXPECT_NEAR(j["msd"].get<double>(), d * d, 1e-12);
  EXPECT_NEAR(j["rms"].get<double>(), d, 1e-9);
  EXPECT_EQ(j["points"].get<int>(), 4);
  EXPECT_DOUBLE_EQ(j["flipped"].get<double>(), 0.25);  // the third normal points into the cube
  // A surface equal to the GT is at distance 0; one scaled by 1.01 about the centre is not.
  const nlohmann::json same = sf.surface(cube, 20000);
  EXPECT_LT(same["cd"].get<double>(), 1e-20);
  EXPECT_EQ(same["far_fraction"].get<double>(), 0.0);
  TriangleMesh big = cube;
  big.V *= 1.01;
  const nlohmann::json off = sf.surface(big, 20000);
  // Every point of either surface is 0.005 / sqrt 3 from the other at most; the side faces'
  // points are that far exactly, the corner regions a little more.
  const double e = 0.005 / std::sqrt(3.0);
  EXPECT_GT(off["cd"].get<double>(), 1.5 * e * e);
  EXPECT_LT(off["cd"].get<double>(), 2.5 * e * e);
}

}  // namespace
}  // namespace rfeps::eval
