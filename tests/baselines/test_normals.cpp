#include "baselines/normals.h"

#include "baselines_test_util.h"
#include "core/errors.h"

#include <gtest/gtest.h>

namespace rfeps::baselines {
namespace {

using testing::sampled;

double sign_agreement(const Points& N, const Points& gt) {
  int agree = 0;
  for (Eigen::Index i = 0; i < N.rows(); ++i) agree += N.row(i).dot(gt.row(i)) > 0;
  return double(agree) / double(N.rows());
}

class NormalsOnShape : public ::testing::TestWithParam<std::tuple<std::string, NormalEstimator>> {};

// Clean samples: PCA/jet normals + MST + outward check agree in sign with the exact normals
// at >= 99% of the points (only points within a few spacings of a sharp edge have ambiguous fits).
TEST_P(NormalsOnShape, OutwardAndConsistent) {
  const auto [shape, est] = GetParam();
  const PointCloud pc = sampled(shape, 8000, 0.0, 7);
  NormalParams p;
  p.estimator = est;
  const NormalResult r = estimate_oriented_normals(pc.P, p);
  ASSERT_EQ(r.N.rows(), pc.P.rows());
  EXPECT_EQ(r.unoriented, 0u);
  EXPECT_GE(sign_agreement(r.N, pc.N), 0.99);
  for (Eigen::Index i = 0; i < r.N.rows(); ++i) ASSERT_NEAR(r.N.row(i).norm(), 1.0, 1e-9);
  // On the sphere every fit is good: the angle to the exact normal is small everywhere.
  if (shape == "sphere") {
    double worst = 1;
    for (Eigen::Index i = 0; i < r.N.rows(); ++i) worst = std::min(worst, r.N.row(i).dot(pc.N.row(i)));
    EXPECT_GT(worst, std::cos(10.0 * M_PI / 180));
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, NormalsOnShape,
                         ::testing::Combine(::testing::Values("cube", "sphere"),
                                            ::testing::Values(NormalEstimator::Pca,
                                                              NormalEstimator::Jet)));

// 0.5% noise on the sphere: the orientation is still outward everywhere.
TEST(Normals, NoisySphereStaysOutward) {
  const PointCloud pc = sampled("sphere", 8000, 0.005, 9);
  const NormalResult r = estimate_oriented_normals(pc.P);
  EXPECT_GE(sign_agreement(r.N, pc.N), 0.99);
}

// The outward check flips an inward-oriented result: mirror test via a reflected point set keeps
// outward orientation too (the check depends only on geometry).
TEST(Normals, OutwardCheckIsGeometric) {
  PointCloud pc = sampled("cube", 6000, 0.0, 3);
  pc.P.col(0) = -pc.P.col(0);
  pc.N.col(0) = -pc.N.col(0);
  const NormalResult r = estimate_oriented_normals(pc.P);
  EXPECT_GE(sign_agreement(r.N, pc.N), 0.99);
  NormalParams off;
  off.make_outward = false;
  const NormalResult raw = estimate_oriented_normals(pc.P, off);
  EXPECT_FALSE(raw.flipped);
  // Either the raw orientation was already outward, or the check flipped it.
  EXPECT_EQ(r.flipped, sign_agreement(raw.N, pc.N) < 0.5);
}

TEST(Normals, Errors) {
  Points few(10, 3);
  few.setRandom();
  EXPECT_THROW(estimate_oriented_normals(few), InvalidInputError);
  NormalParams bad;
  bad.k = 2;
  EXPECT_THROW(bad.validate(), InvalidInputError);
  bad = NormalParams{};
  bad.orient_k = 0;
  EXPECT_THROW(bad.validate(), InvalidInputError);
  Points nan = sampled("cube", 100, 0, 1).P;
  nan(5, 1) = std::nan("");
  EXPECT_THROW(estimate_oriented_normals(nan), InvalidInputError);
  EXPECT_THROW(normal_estimator_from_string("svd"), InvalidInputError);
  EXPECT_EQ(normal_estimator_from_string("jet"), NormalEstimator::Jet);
}

}  // namespace
}  // namespace rfeps::baselines
