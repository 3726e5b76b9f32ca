// End-to-end consolidation at 50K samples (LABELS long).
#include "tests/pipeline/consolidation_checks.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace rfeps::pipeline {
namespace {

// The figures (clean cube and block, 50K, default config): >= 99% of the generated edge
// points within 0.1 delta of a GT edge, and no gap > 3 delta. Neither is met; measured (seed 7):
// within 0.1 delta cube 0.938, block 0.941; edge length covered without a gap > 3 delta cube
// 0.883, block 0.863. Before step 1's feature filter (denoise.filter_angle_deg = 0, the paper's
// eq:denoise_init) they were 0.617 / 0.667 and 0.866 / 0.858: the minimizer bends the faces of a
// clean edge towards each other. What is left is mostly near corners (three faces) and gaps where
// step 2 finds no zone. Floors: measured minus sampling margin.
void print(const char* what, const test::ConsolidationFigures& f) {
  std::printf("%s: within 0.1 delta %.3f, covered %.3f, precision %.3f, recall %.3f\n", what, f.within_01_delta,
              f.covered, f.precision, f.recall);
}

TEST(ConsolidateLong, CleanCube50K) {
  const test::ConsolidationFigures f = test::run_consolidation("cube", 50000, 0.0);
  print("cube", f);
  EXPECT_GE(f.within_01_delta, 0.9);
  EXPECT_GE(f.covered, 0.85);  // measured 0.883
  EXPECT_GE(f.precision, 0.99);
  EXPECT_GE(f.recall, 0.5);
}

TEST(ConsolidateLong, CleanBlock50K) {
  const test::ConsolidationFigures f = test::run_consolidation("block", 50000, 0.0);
  print("block", f);
  EXPECT_GE(f.within_01_delta, 0.9);
  EXPECT_GE(f.covered, 0.83);  // measured 0.863
  EXPECT_GE(f.precision, 0.99);
}

// The truncated solve of equa:6 (EdgePointSolve::Truncated) stops the edge points sliding along
// the lines (EdgePoints.TruncatedSolveDoesNotSlideAlongTheLine), so it covers at least as much of
// the edge length as the exact solve. The margin shrank as the normals improved: covered 0.915 vs
// 0.883 (rfeps-consolidation-4), 0.938 vs 0.924 (6), 0.942 vs 0.939 (7).
TEST(ConsolidateLong, TruncatedEdgeSolveCoversAtLeastAsMuch50K) {
  ConsolidationParams p;
  p.edge_points.solve = EdgePointSolve::Truncated;
  const test::ConsolidationFigures e = test::run_consolidation("cube", 50000, 0.0);
  const test::ConsolidationFigures t = test::run_consolidation("cube", 50000, 0.0, p);
  print("cube exact", e);
  print("cube truncated", t);
  EXPECT_GE(t.covered, e.covered);
  EXPECT_GE(e.within_01_delta, 0.98);  // measured 0.991
  EXPECT_GE(t.within_01_delta, 0.98);  // measured 0.990
}

// At 0.5% noise and 50K samples sigma is ~0.65 delta. The orientation target: >= 99.5% of
// the step-1 normals agree in sign with the GT normals, counted over the points farther than r
// from the GT edges (nearer ones may carry the other face's normal, see orientation_checks.h).
// With MST (rfeps-consolidation-2) this was 0.9865 (cube) and 0.9797 (block); with the Patches
// orientation 0.9998 and 0.9994 (seed 7).
TEST(ConsolidateLong, NoisyCubeAndBlock50K) {
  for (const char* shape : {"cube", "block"}) {
    const test::ConsolidationFigures f = test::run_consolidation(shape, 50000, 0.005);
    std::printf("%s 50K 0.5%%: orientation beyond r %.4f, msd %.3g -> %.3g\n", shape, f.orientation, f.msd_in,
                f.msd_out);
    EXPECT_LT(f.msd_out, 0.8 * f.msd_in) << shape;
    EXPECT_GE(f.orientation, 0.995) << shape;
  }
}

}  // namespace
}  // namespace rfeps::pipeline
