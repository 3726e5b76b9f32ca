#include "baselines/ear.h"

#include "baselines_test_util.h"
#include "core/errors.h"

#include <gtest/gtest.h>

namespace rfeps::baselines {
namespace {

using testing::mean_sq_distance;
using testing::sampled;

// CGAL's bilateral kernel radius is the largest k-NN distance over the set, so CGAL's k = 120
// (tuned for dense scans) smooths an 8K-point test shape over a tenth of its size; k = 30 gives
// these sparse samples the neighbourhood that k = 120 gives the paper's 50K-point inputs.
EarParams fast_params() {
  EarParams p;
  p.smooth_k = 30;
  p.upsample_ratio = 2;
  return p;
}

class EarOnShape : public ::testing::TestWithParam<std::string> {};

// 0.5% noise: the smoothed + upsampled set is closer to the true surface (mean squared exact
// distance) than the input, and has ratio x input points with unit normals.
TEST_P(EarOnShape, NoisyInputMovesCloser) {
  const std::string shape = GetParam();
  const PointCloud in = sampled(shape, 8000, 0.005, 11);
  const EarResult r = ear_consolidate(in, fast_params());
  EXPECT_EQ(r.cloud.size(), 16000);
  ASSERT_EQ(r.cloud.N.rows(), r.cloud.P.rows());
  EXPECT_TRUE(r.cloud.labels.empty());
  for (Eigen::Index i = 0; i < r.cloud.size(); ++i) ASSERT_NEAR(r.cloud.N.row(i).norm(), 1.0, 1e-6);
  const double before = mean_sq_distance(in.P, shape), after = mean_sq_distance(r.cloud.P, shape);
  EXPECT_LT(after, 0.7 * before) << shape << ": " << before << " -> " << after;
  EXPECT_GT(r.seconds, 0);
}

INSTANTIATE_TEST_SUITE_P(Shapes, EarOnShape, ::testing::Values("cube", "sphere", "cylinder"));

// Clean cube: bilateral projection onto neighbours' tangent planes is exact on the flat faces;
// near the edges the inserted points stay within a fraction of the spacing delta, so the RMS
// distance is bounded by delta / 4. (On curved shapes the projection is biased outward by
// E_w[d^2] / (2R) per pass, so no such bound holds there; the noisy tests cover them.)
TEST(Ear, CleanCubeStaysOnSurface) {
  const PointCloud in = sampled("cube", 8000, 0.0, 13);
  const EarResult r = ear_consolidate(in, fast_params());
  EXPECT_LT(std::sqrt(mean_sq_distance(r.cloud.P, "cube")), 0.25 * r.delta);
}

TEST(Ear, SeededRunsAreIdentical) {
  const PointCloud in = sampled("cube", 3000, 0.005, 5);
  const EarResult a = ear_consolidate(in, fast_params()), b = ear_consolidate(in, fast_params());
  EXPECT_EQ(a.cloud.P, b.cloud.P);
}

TEST(Ear, Errors) {
  const PointCloud few = sampled("cube", 50, 0.0, 1);
  EXPECT_THROW(ear_consolidate(few), InvalidInputError);  // smooth_k = 120 neighbours
  PointCloud no_normals = sampled("cube", 2000, 0.0, 1);
  no_normals.N.resize(0, 3);
  EarParams p = fast_params();
  p.use_input_normals = true;
  EXPECT_THROW(ear_consolidate(no_normals, p), InvalidInputError);
  auto bad = [](auto mutate) {
    EarParams q;
    mutate(q);
    EXPECT_THROW(q.validate(), InvalidInputError);
  };
  bad([](EarParams& q) { q.sharpness_angle = 91; });
  bad([](EarParams& q) { q.smooth_sharpness_angle = -1; });
  bad([](EarParams& q) { q.edge_sensitivity = 1.5; });
  bad([](EarParams& q) { q.neighbor_radius = 0; });
  bad([](EarParams& q) { q.upsample_ratio = 1; });
  bad([](EarParams& q) { q.smooth_k = 1; });
  bad([](EarParams& q) { q.smooth_iterations = -1; });
  bad([](EarParams& q) { q.normals.k = 0; });
}

}  // namespace
}  // namespace rfeps::baselines
