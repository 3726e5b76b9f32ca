#include "core/errors.h"
#include "core/random.h"
#include "core/spacing.h"
#include "gt/sampling.h"
#include "gt/shapes.h"
#include "pipeline/consolidate.h"
#include "pipeline/resolution.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

namespace rfeps::pipeline {
namespace {

// n points uniform on the unit square z = 0 with Gaussian noise sigma along z.
Points noisy_plane(std::size_t n, double sigma, std::uint64_t seed) {
  Points P(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i) {
    SplitMix64 g(derive_seed(seed, 0, i));
    const double u = g.uniform(), v = g.uniform();
    // Box-Muller
    const double a = std::max(g.uniform(), 1e-300), b = g.uniform();
    P.row(static_cast<Eigen::Index>(i)) << u, v, sigma * std::sqrt(-2 * std::log(a)) * std::cos(2 * M_PI * b);
  }
  return P;
}

TEST(Resolution, NoiseEstimateOfANoisyPlaneIsItsSigma) {
  // 20K points on the unit square: delta ~ 0.55 / sqrt(n); sigma 0.2 delta is well inside the
  // 2-delta balls, where the estimator gives about 0.84 sigma (neighbourhood.h).
  const std::size_t n = 20000;
  const double delta = average_spacing(noisy_plane(n, 0, 1));
  for (double ratio : {0.1, 0.2, 0.3}) {
    const NoiseEstimate e = estimate_noise_calibrated(noisy_plane(n, ratio * delta, 2));
    EXPECT_EQ(e.sample, n);
    EXPECT_NEAR(e.sigma / (ratio * delta), 0.84, 0.12) << ratio;
  }
}

TEST(Resolution, LargeCloudsAreEstimatedOnTheCalibratedSize) {
  // 200K points, sigma 0.3 of the spacing of 50K: the subset of ~50K sees the same sigma as a
  // 50K sample, the spacing is that of all the points.
  const Points small = noisy_plane(kCalibratedPoints, 0, 3);
  const double delta50 = average_spacing(small);
  const Points P = noisy_plane(200000, 0.3 * delta50, 4);
  const NoiseEstimate e = estimate_noise_calibrated(P);
  EXPECT_NEAR(static_cast<double>(e.sample), 50000.0, 5 * std::sqrt(50000.0));  // binomial
  EXPECT_NEAR(e.sigma / (0.3 * delta50), 0.84, 0.12);
  EXPECT_NEAR(e.delta / average_spacing(P), 1.0, 0.01);  // over every 2nd point above 100K
}

TEST(Resolution, CleanAndModeratelyNoisyInputKeepsEveryPoint) {
  for (double ratio : {0.0, 0.3}) {
    const Points P = noisy_plane(120000, 0, 5);
    const double delta = average_spacing(P);
    const ResolutionResult r = working_resolution(noisy_plane(120000, ratio * delta, 6), 0.7);
    EXPECT_TRUE(r.rows.empty()) << ratio;
    EXPECT_EQ(r.fraction, 1.0);
    EXPECT_LT(r.ratio, 0.7);
  }
  // 0 = off: nothing estimated.
  const ResolutionResult off = working_resolution(noisy_plane(1000, 0.01, 7), 0.0);
  EXPECT_TRUE(off.rows.empty());
  EXPECT_EQ(off.noise.sample, 0u);
}

TEST(Resolution, DenseNoisyInputIsSubsampledToHoldTheRatio) {
  // 300K points with sigma 0.7 spacings of 50K: about 0.78 spacings of all 300K by the estimate
  // (the 50K estimate saturates and the noise spreads the points in 3D), above the bound 0.5.
  const double delta50 = average_spacing(noisy_plane(kCalibratedPoints, 0, 3));
  const Points P = noisy_plane(300000, 0.7 * delta50, 8);
  const double bound = 0.5;
  const ResolutionResult r = working_resolution(P, bound);
  ASSERT_FALSE(r.rows.empty());
  EXPECT_GT(r.ratio, 0.7);
  EXPECT_LT(r.fraction, 0.6);
  EXPECT_NEAR(static_cast<double>(r.rows.size()), r.fraction * 300000.0, 5 * std::sqrt(300000.0));
  EXPECT_TRUE(std::is_sorted(r.rows.begin(), r.rows.end()));
  EXPECT_TRUE(std::adjacent_find(r.rows.begin(), r.rows.end()) == r.rows.end());
  // The kept points hold the ratio: their spacing against the same sigma.
  Points S(static_cast<Eigen::Index>(r.rows.size()), 3);
  for (std::size_t k = 0; k < r.rows.size(); ++k) S.row(static_cast<Eigen::Index>(k)) = P.row(r.rows[k]);
  const double kept_ratio = r.noise.sigma / average_spacing(S);
  EXPECT_LE(kept_ratio, bound * 1.06);  // 1.05 on the strided spacing the bound is checked with
  EXPECT_GT(kept_ratio, 0.8 * bound);
  // A function of the data only: the same rows on 1 and 2 threads.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const ResolutionResult one = working_resolution(P, bound);
  omp_set_num_threads(std::max(2, threads));
  const ResolutionResult two = working_resolution(P, bound);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.rows, r.rows);
  EXPECT_EQ(two.rows, r.rows);
  // A higher bound keeps more: the subsets are nested.
  const ResolutionResult more = working_resolution(P, 0.6);
  ASSERT_GT(more.rows.size(), r.rows.size());
  EXPECT_TRUE(std::includes(more.rows.begin(), more.rows.end(), r.rows.begin(), r.rows.end()));
}

TEST(Resolution, RejectsABadRatio) {
  const Points P = noisy_plane(100, 0.01, 9);
  EXPECT_THROW(working_resolution(P, -0.1), InvalidInputError);
  EXPECT_THROW(working_resolution(P, std::nan("")), InvalidInputError);
  ConsolidationParams p;
  p.neighbourhood.max_noise_ratio = -1;
  EXPECT_THROW(p.validate(), InvalidInputError);
  EXPECT_THROW(estimate_noise_calibrated(noisy_plane(6, 0, 1)), InvalidInputError);
}

TEST(Resolution, ConsolidationRunsOnTheKeptRows) {
  // A dense noisy cube: the consolidated input points are the kept rows, moved by the steps.
  const TriangleMesh mesh = gt::make_shape("cube").mesh;
  gt::SurfaceSamples s = gt::sample_surface(mesh, 150000, 11);
  gt::add_gaussian_noise(s.P, gt::noise_sigma(0.005, mesh.V), 12);
  PointCloud in;
  in.P = s.P;
  const ConsolidationResult r = consolidate(in, ConsolidationParams{});
  ASSERT_LT(r.resolution_fraction, 1.0);
  EXPECT_GT(r.resolution_noise_ratio, ConsolidationParams{}.neighbourhood.max_noise_ratio);
  EXPECT_EQ(r.input_points, 150000u);
  ASSERT_FALSE(r.kept_rows.empty());
  EXPECT_EQ(r.kept_rows.size(), r.resolution_kept - r.outliers_removed);
  EXPECT_TRUE(std::is_sorted(r.kept_rows.begin(), r.kept_rows.end()));
  const auto n_in = static_cast<Eigen::Index>(r.kept_rows.size());
  EXPECT_EQ(r.cloud.P.rows(), n_in + static_cast<Eigen::Index>(r.edge_points));
  // Each consolidated point stays near its input row (step 1 moves it by about the noise).
  const double sigma = gt::noise_sigma(0.005, mesh.V);
  double far = 0;
  for (Eigen::Index i = 0; i < n_in; ++i)
    far += (r.cloud.P.row(i) - in.P.row(r.kept_rows[static_cast<std::size_t>(i)])).norm() > 6 * sigma;
  EXPECT_LT(far / static_cast<double>(n_in), 0.01);
  // Off: every point.
  ConsolidationParams off;
  off.neighbourhood.max_noise_ratio = 0;
  off.outliers.mode = OutlierMode::Off;
  PointCloud small;
  small.P = in.P.topRows(3000);
  const ConsolidationResult all = consolidate(small, off);
  EXPECT_TRUE(all.kept_rows.empty());
  EXPECT_EQ(all.resolution_noise_ratio, -1.0);
}

}  // namespace
}  // namespace rfeps::pipeline
