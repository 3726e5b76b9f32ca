// Steps 3 and 4, the noise estimate and the normal perturbations (step 5: test_edge_points.cpp).
#include "core/errors.h"
#include "core/knn.h"
#include "core/random.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/normal_regularization.h"
#include "pipeline/perturb_normals.h"
#include "pipeline/refine_points.h"
#include "tests/pipeline/analytic_shapes.h"

#include <Eigen/Dense>
#include "pipeline/lbfgs_minimize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

namespace rfeps::pipeline {
namespace {

// A unit square sampled uniformly, with Gaussian noise of `sigma` along its normal (Box-Muller).
Points noisy_plane(std::size_t n, double sigma, std::uint64_t seed) {
  SplitMix64 rng(seed);
  Points P(static_cast<Eigen::Index>(n), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
    P.row(i) << rng.uniform(), rng.uniform(), sigma * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  return P;
}

// estimate_noise_sigma on a plane: 0 when clean, about 0.84 sigma below sigma ~ r/6 (measured
// 0.844 at 0.1 delta and 0.842 at 0.3 delta, 20K points; the fitted plane absorbs part of the
// spread of ~12 points a ball).
TEST(NoiseEstimate, PlaneWithKnownNoise) {
  const NeighbourhoodResult clean = build_neighbourhoods(noisy_plane(20000, 0.0, 1), NeighbourhoodParams());
  EXPECT_LT(estimate_noise_sigma(noisy_plane(20000, 0.0, 1), clean.nb), 1e-12);
  for (double f : {0.1, 0.3}) {
    const double sigma = f * clean.delta;
    const Points P = noisy_plane(20000, sigma, 2);
    const NeighbourhoodResult nbr = build_neighbourhoods(P, NeighbourhoodParams());
    const double ratio = estimate_noise_sigma(P, nbr.nb) / sigma;
    std::printf("plane, sigma %.1f delta: estimate / sigma %.3f\n", f, ratio);
    EXPECT_GT(ratio, 0.75);
    EXPECT_LT(ratio, 1.0);
  }
}

// The noise-adaptive radius (default noisy_radius 3): a clean cube keeps r = 2 delta and a noisy
// one (1% of the diagonal at 20K points: sigma ~ 1 delta; estimate 0.52 delta) switches to 3
// delta; noisy_radius 0 (the paper) keeps 2 delta and estimates nothing.
TEST(NoiseEstimate, NoisyRadiusSwitchesOnlyOnNoisyInput) {
  const NeighbourhoodParams adaptive;
  EXPECT_EQ(adaptive.noisy_radius, 3.0);
  NeighbourhoodParams fixed;
  fixed.noisy_radius = 0.0;
  const test::SampledShape clean = test::sample(test::cube(), 20000, 0.0, 3);
  const test::SampledShape noisy = test::sample(test::cube(), 20000, 0.01, 3);
  const NeighbourhoodResult d = build_neighbourhoods(noisy.cloud.P, fixed);
  EXPECT_EQ(d.radius, 2.0);
  EXPECT_EQ(d.noise_sigma, -1.0);
  const NeighbourhoodResult c = build_neighbourhoods(clean.cloud.P, adaptive);
  const NeighbourhoodResult m = build_neighbourhoods(noisy.cloud.P, adaptive);
  std::printf("cube 20K: estimated sigma / delta clean %.3f, 1%% noise %.3f\n", c.noise_sigma / c.delta,
              m.noise_sigma / m.delta);
  EXPECT_EQ(c.radius, 2.0);
  EXPECT_NEAR(c.r, 2.0 * c.delta, 1e-15);
  EXPECT_EQ(m.radius, 3.0);
  EXPECT_NEAR(m.r, 3.0 * m.delta, 1e-15);
  EXPECT_GT(m.nb.index.size(), 2 * d.nb.index.size());  // balls of 3 vs 2 delta: ~2.25x the entries
  NeighbourhoodParams bad;
  bad.noisy_radius = -1;
  EXPECT_THROW(bad.validate(), InvalidInputError);
  bad = NeighbourhoodParams();
  bad.noise_threshold = std::nan("");
  EXPECT_THROW(bad.validate(), InvalidInputError);
}

TEST(NormalRegularization, MostSignificantOfThreeIsTheLargestCluster) {
  const Eigen::Vector3d a(0, 0, 1), b(1, 0, 0), c(0, 1, 0);
  std::vector<Eigen::Vector3d> n;
  std::vector<double> w;
  for (int j = 0; j < 7; ++j) n.push_back(b);
  for (int j = 0; j < 5; ++j) n.push_back(a);
  for (int j = 0; j < 3; ++j) n.push_back(c);
  w.assign(n.size(), 1.0);
  Eigen::Vector3d out;
  ASSERT_TRUE(most_significant_of_three(n, w, 50, out));
  EXPECT_NEAR((out - b).norm(), 0.0, 1e-12);
  // Excluded entries (weight 0, the edge-zone neighbours) do not count.
  for (int j = 0; j < 7; ++j) w[static_cast<std::size_t>(j)] = 0;
  ASSERT_TRUE(most_significant_of_three(n, w, 50, out));
  EXPECT_NEAR((out - a).norm(), 0.0, 1e-12);
  std::fill(w.begin(), w.end(), 0.0);
  EXPECT_FALSE(most_significant_of_three(n, w, 50, out));
}

TEST(NormalRegularization, EdgeZonePointTakesTheDominantFaceNormal) {
  // One zone point (index 0, with a blended normal) among 6 off-edge points on face A and 3 on B,
  // plus 4 zone neighbours with a misleading normal, which must be ignored.
  Points P = Points::Zero(14, 3), N(14, 3);
  N.row(0) = Eigen::RowVector3d(1, 0, 1).normalized();
  for (int j = 1; j <= 6; ++j) N.row(j) << 0, 0, 1;
  for (int j = 7; j <= 9; ++j) N.row(j) << 1, 0, 0;
  for (int j = 10; j <= 13; ++j) N.row(j) << 0, 1, 0;
  for (int j = 0; j < 14; ++j) P.row(j) << 0.001 * j, 0, 0;
  Neighbourhoods nb;
  nb.offset = {0};
  for (int i = 0; i < 14; ++i) {
    for (int j = 0; j < 14; ++j) {
      nb.index.push_back((i + j) % 14);
      nb.dist2.push_back(0);
    }
    nb.offset.push_back(nb.index.size());
  }
  std::vector<std::uint8_t> zone(14, 0);
  zone[0] = 1;
  for (int j = 10; j <= 13; ++j) zone[static_cast<std::size_t>(j)] = 1;
  NormalRegularizationParams p;
  p.pick = TargetPick::Count;  // the paper's rule (TargetPick::Plane: see the next test)
  const NormalRegularizationResult r = regularize_normals(P, N, nb, zone, p);
  EXPECT_NEAR((r.N.row(0) - Eigen::RowVector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.N.row(1), N.row(1));  // off-edge points are unchanged
  // k-means variant: all 14 neighbours count, the 6 A normals still win.
  p.method = RegularizationMethod::KMeans;
  const NormalRegularizationResult k = regularize_normals(P, N, nb, zone, p);
  EXPECT_NEAR((k.N.row(0) - Eigen::RowVector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  p = NormalRegularizationParams();
  p.epsilon = -1;
  EXPECT_THROW(regularize_normals(P, N, nb, zone, p), InvalidInputError);
}

// support_radius: a zone point whose r-ball (r = 1) holds only zone points gets no target from
// it (normal kept, counted in no_support), but one from the off-zone points 1.2-1.4 away when the
// candidates come from a ball of 1.5 r; without r the rows of nb are used whatever the factor.
TEST(NormalRegularization, SupportRadiusReachesOffZonePointsBeyondTheBall) {
  const int n = 1 + 4 + 6;
  Points P(n, 3), N(n, 3);
  P.row(0) << 0, 0, 0;
  N.row(0) = Eigen::RowVector3d(1, 0, 1).normalized();
  for (int j = 0; j < 4; ++j) {  // zone neighbours inside the ball
    const double t = 1.5707963267948966 * j;
    P.row(1 + j) << 0.5 * std::cos(t), 0.5 * std::sin(t), 0;
    N.row(1 + j) << 0, 1, 0;
  }
  for (int j = 0; j < 6; ++j) {  // off-zone points between r and 1.5 r
    const double t = 1.0471975511965976 * j;
    P.row(5 + j) << (1.2 + 0.04 * j) * std::cos(t), (1.2 + 0.04 * j) * std::sin(t), 0;
    N.row(5 + j) << 0, 0, 1;
  }
  Neighbourhoods nb;
  nb.offset = {0};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      if ((P.row(i) - P.row(j)).norm() <= 1.0) {
        nb.index.push_back(j);
        nb.dist2.push_back((P.row(i) - P.row(j)).squaredNorm());
      }
    nb.offset.push_back(nb.index.size());
  }
  std::vector<std::uint8_t> zone(static_cast<std::size_t>(n), 0);
  for (int j = 0; j <= 4; ++j) zone[static_cast<std::size_t>(j)] = 1;
  NormalRegularizationParams p;
  p.support_radius = 1.0;
  const NormalRegularizationResult a = regularize_normals(P, N, nb, zone, p, 1.0);
  EXPECT_EQ(a.N.row(0), N.row(0));
  EXPECT_EQ(a.no_support, 1u);  // point 0; the other zone points reach some off-zone point
  p.support_radius = 1.5;
  const NormalRegularizationResult b = regularize_normals(P, N, nb, zone, p, 1.0);
  EXPECT_NEAR((b.N.row(0) - Eigen::RowVector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_EQ(b.no_support, 0u);
  const NormalRegularizationResult c = regularize_normals(P, N, nb, zone, p);  // no r: the rows of nb
  EXPECT_EQ(c.N.row(0), N.row(0));
  EXPECT_EQ(NormalRegularizationParams().support_radius, 1.5);  // the default
  for (double bad : {0.9, std::nan(""), std::numeric_limits<double>::infinity()}) {
    p.support_radius = bad;
    EXPECT_THROW(regularize_normals(P, N, nb, zone, p, 1.0), InvalidInputError) << bad;
  }
}

// A zone point on face A (z = 0, x >= 0) at 0.3 from the edge x = z = 0, whose ball holds 4
// off-edge points of A and 7 of face B (x = 0, z <= 0): the paper's count gives it B's normal,
// whose plane misses it by 0.3; TargetPick::Plane keeps A's, the plane it lies on.
TEST(NormalRegularization, PlanePickTakesTheFaceThePointLiesOn) {
  const int nA = 4, nB = 7, n = 1 + nA + nB;
  Points P(n, 3), N(n, 3);
  P.row(0) << 0.3, 0, 0;
  N.row(0) = Eigen::RowVector3d(1, 0, 1).normalized();  // blended
  for (int j = 0; j < nA; ++j) {
    P.row(1 + j) << 1.2 + 0.1 * j, 0.2 * (j - 1.5), 0;
    N.row(1 + j) << 0, 0, 1;
  }
  for (int j = 0; j < nB; ++j) {
    P.row(1 + nA + j) << 0, 0.2 * (j - 3), -1.0 - 0.1 * (j % 3);
    N.row(1 + nA + j) << 1, 0, 0;
  }
  Neighbourhoods nb;
  nb.offset = {0};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      nb.index.push_back(j);
      nb.dist2.push_back((P.row(i) - P.row(j)).squaredNorm());
    }
    nb.offset.push_back(nb.index.size());
  }
  std::vector<std::uint8_t> zone(static_cast<std::size_t>(n), 0);
  zone[0] = 1;
  NormalRegularizationParams p;
  p.pick = TargetPick::Count;
  EXPECT_NEAR((regularize_normals(P, N, nb, zone, p).N.row(0) - Eigen::RowVector3d(1, 0, 0)).norm(), 0.0, 1e-12);
  p.pick = TargetPick::Plane;
  EXPECT_NEAR((regularize_normals(P, N, nb, zone, p).N.row(0) - Eigen::RowVector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_EQ(NormalRegularizationParams().pick, TargetPick::Plane);  // the default
  // (A target holding fewer than kPlaneMinFraction = 0.15 of the eligible neighbours is no
  // candidate; A's 4 of 11 are above it.)
  EXPECT_GT(4.0 / 11.0, kPlaneMinFraction);
}

// Median and largest angle (degrees) between the rows `idx` of A and B.
std::pair<double, double> median_max_angle(const Points& A, const Points& B, const std::vector<int>& idx) {
  std::vector<double> a;
  for (const int i : idx) a.push_back(std::acos(std::clamp(A.row(i).dot(B.row(i)), -1.0, 1.0)) * 180 / M_PI);
  std::sort(a.begin(), a.end());
  return {a[a.size() / 2], a.back()};
}

// curvature_f (our deviation): the zone points along the rim of a capped cylinder (radius 12 h,
// h the sample spacing), blended normals, off-zone points with exact ones. A target is a mean of
// normals taken up to 1.5 r away round the wall, so it misses the wall normal at p_i; the
// quadric of the wall's off-zone points does not. Cap points (a plane) get the exact cap normal
// either way, and on a cube (planes only) the outputs are identical with and without.
TEST(NormalRegularization, CurvedTargetsFollowACylinderWall) {
  const double h = 1.0, R = 12 * h, H = 6 * h;
  const double cap_area = M_PI * R * R, wall_area = 2 * M_PI * R * H;
  const auto n = static_cast<Eigen::Index>(cap_area + wall_area);
  SplitMix64 rng(5);
  Points P(n, 3), G(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (rng.uniform() * (cap_area + wall_area) < cap_area) {
      const double rho = R * std::sqrt(rng.uniform()), t = 2 * M_PI * rng.uniform();
      P.row(i) << rho * std::cos(t), rho * std::sin(t), 0;
      G.row(i) << 0, 0, 1;
    } else {
      const double t = 2 * M_PI * rng.uniform();
      P.row(i) << R * std::cos(t), R * std::sin(t), -H * rng.uniform();
      G.row(i) << std::cos(t), std::sin(t), 0;
    }
  }
  const NeighbourhoodResult nbr = build_neighbourhoods(P, NeighbourhoodParams());
  std::vector<std::uint8_t> zone(static_cast<std::size_t>(n), 0);
  std::vector<int> wall, cap;
  Points N = G;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double rim = std::hypot(std::hypot(P(i, 0), P(i, 1)) - R, P(i, 2));
    if (rim > 0.75 * nbr.r) continue;
    zone[static_cast<std::size_t>(i)] = 1;
    N.row(i) = (G.row(i).normalized() + Eigen::RowVector3d(0, 0, 1) +
                Eigen::RowVector3d(P(i, 0), P(i, 1), 0).normalized()).normalized();
    (P(i, 2) < 0 ? wall : cap).push_back(static_cast<int>(i));
  }
  ASSERT_GT(wall.size(), 60u);
  ASSERT_GT(cap.size(), 60u);
  NormalRegularizationParams off;
  off.curvature_f = 0;
  const NormalRegularizationParams on;
  EXPECT_EQ(on.curvature_f, 100.0);  // the defaults
  EXPECT_EQ(kCurvatureRadius, 2.5);
  const Points Noff = regularize_normals(P, N, nbr.nb, zone, off, nbr.r).N;
  const Points Non = regularize_normals(P, N, nbr.nb, zone, on, nbr.r).N;
  const auto wall_off = median_max_angle(Noff, G, wall), wall_on = median_max_angle(Non, G, wall);
  const auto cap_off = median_max_angle(Noff, G, cap), cap_on = median_max_angle(Non, G, cap);
  std::printf("rim zone, wall normals: median / max error off %.3f / %.3f, on %.3f / %.3f deg; cap max %.2e / %.2e\n",
              wall_off.first, wall_off.second, wall_on.first, wall_on.second, cap_off.second, cap_on.second);
  // Measured 3.03 / 7.10 off, 0.25 / 0.82 on: the quadric is a parabola, the wall a circle of
  // radius R, which part over the 2.5 r support by ~0.1 h.
  EXPECT_GT(wall_off.first, 1.5);
  EXPECT_LT(wall_on.first, 0.5);
  EXPECT_LT(wall_on.second, wall_off.second);
  EXPECT_LT(cap_off.second, 1e-6);
  EXPECT_LT(cap_on.second, 1e-6);
  // Planes only: bit-identical.
  const test::SampledShape cube = test::sample(test::cube(), 6000, 0.0, 2);
  const NeighbourhoodResult cn = build_neighbourhoods(cube.cloud.P, NeighbourhoodParams());
  std::vector<std::uint8_t> cz(static_cast<std::size_t>(cube.cloud.P.rows()), 0);
  Points CN = cube.cloud.N;
  std::size_t zone_count = 0;
  for (Eigen::Index i = 0; i < cube.cloud.P.rows(); ++i)
    if (test::distance_to_edges(cube.shape, cube.cloud.P.row(i).transpose()) < 0.75 * cn.r) {
      cz[static_cast<std::size_t>(i)] = 1;
      CN.row(i) = (CN.row(i) + Eigen::RowVector3d(0.3, 0.2, 0.1)).normalized();
      ++zone_count;
    }
  ASSERT_GT(zone_count, 100u);
  EXPECT_EQ(regularize_normals(cube.cloud.P, CN, cn.nb, cz, off, cn.r).N,
            regularize_normals(cube.cloud.P, CN, cn.nb, cz, on, cn.r).N);
  for (double bad : {-1.0, std::nan("")}) {
    NormalRegularizationParams p;
    p.curvature_f = bad;
    EXPECT_THROW(regularize_normals(P, N, nbr.nb, zone, p, nbr.r), InvalidInputError) << bad;
  }
}

TEST(RefinePoints, GradientMatchesFiniteDifferences) {
  const test::SampledShape s = test::sample(test::cube(), 800, 0.01, 9);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  RefineObjective obj(s.cloud.P, s.cloud.N, nbr.nb, nbr.delta, 30.0);
  SplitMix64 rng(3);
  Eigen::VectorXd x(s.cloud.P.rows());
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = rng.uniform() - 0.5;
  Eigen::VectorXd g;
  obj(x, &g);
  const double gmax = g.cwiseAbs().maxCoeff();
  double worst = 0;
  for (Eigen::Index i = 0; i < x.size(); i += 5) {
    const double h = 1e-6;
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    worst = std::max(worst, std::abs((obj(xp, nullptr) - obj(xm, nullptr)) / (2 * h) - g(i)));
  }
  EXPECT_LT(worst, 1e-6 * gmax);
}

TEST(RefinePoints, FlattensNoisyPlanesWithExactNormalsAndKeepsFixedPointsInPlace) {
  const test::SampledShape s = test::sample(test::cube(), 6000, 0.003, 10);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  std::vector<std::uint8_t> zone(static_cast<std::size_t>(s.cloud.P.rows()), 0);
  for (std::size_t i = 0; i < zone.size(); i += 3) zone[i] = 1;
  RefinePointsParams p;
  p.scope = RefineScope::EdgeZone;
  const RefinePointsResult r = refine_points(s.cloud.P, s.cloud.N, nbr.nb, nbr.delta, zone, p);
  EXPECT_LT(r.objective_final, 0.5 * r.objective_initial);
  double moved_msd = 0, in_msd = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < zone.size(); ++i) {
    const auto e = static_cast<Eigen::Index>(i);
    if (!zone[i]) {
      ASSERT_EQ(r.eps[i], 0.0);
      continue;
    }
    moved_msd += std::pow(test::distance_to_mesh(s.shape, r.P.row(e).transpose()), 2);
    in_msd += std::pow(test::distance_to_mesh(s.shape, s.cloud.P.row(e).transpose()), 2);
    ++m;
  }
  EXPECT_LT(moved_msd, 0.6 * in_msd);
  p.angle_deg = 0;
  EXPECT_THROW(p.validate(), InvalidInputError);
}

// Step 4's 30 L-BFGS iterations (kRefineIterations) against the same solver run to convergence
// (the brute-force reference): within 1% of its minimum on a noisy cube with exact normals and
// every third point fixed (no rigid null space), and never above the start.
TEST(RefinePoints, ThirtyIterationsComeWithinOnePercentOfTheMinimum) {
  const test::SampledShape s = test::sample(test::cube(), 1500, 0.004, 21);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  const auto n = static_cast<std::size_t>(s.cloud.P.rows());
  std::vector<std::uint8_t> active(n, 1);
  for (std::size_t i = 0; i < n; i += 3) active[i] = 0;
  RefinePointsParams p;
  p.scope = RefineScope::EdgeZone;  // exactly the `active` points are variables
  const RefinePointsResult r = refine_points(s.cloud.P, s.cloud.N, nbr.nb, nbr.delta, active, p);
  RefineObjective obj(s.cloud.P, s.cloud.N, nbr.nb, nbr.delta, p.angle_deg, active);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  const double f0 = obj(x, nullptr);
  const detail::LbfgsOutcome best = detail::lbfgs_minimize(obj, x, f0, 3000, "test");
  std::printf("eq:refinement: start %.4e, 30 iterations %.4e, 3000 iterations %.4e\n", f0, r.objective_final,
              best.objective_final);
  EXPECT_NEAR(r.objective_initial, f0, 1e-12 * f0);
  EXPECT_LT(r.objective_final, 0.5 * f0);
  EXPECT_LE(r.objective_final, 1.01 * best.objective_final);
  for (std::size_t i = 0; i < n; ++i)
    if (!active[i]) ASSERT_EQ(r.P.row(static_cast<Eigen::Index>(i)), s.cloud.P.row(static_cast<Eigen::Index>(i)));
}

TEST(PerturbNormals, FlipFractionAndTauBound) {
  Points N(20000, 3);
  for (Eigen::Index i = 0; i < N.rows(); ++i) N.row(i) << 0, 0, 1;
  NormalPerturbationParams p;
  p.flip_fraction = 0.1;
  p.seed = 5;
  Points F = N;
  const std::size_t flipped = perturb_normals(F, p);
  EXPECT_NEAR(static_cast<double>(flipped) / 20000.0, 0.1, 0.01);
  std::size_t neg = 0;
  for (Eigen::Index i = 0; i < F.rows(); ++i) neg += F(i, 2) < 0;
  EXPECT_EQ(neg, flipped);
  Points F2 = N;
  EXPECT_EQ(perturb_normals(F2, p), flipped);  // seeded
  p.flip_fraction = 0;
  p.tau = 0.2;
  Points T = N;
  perturb_normals(T, p);
  double worst = 0;
  for (Eigen::Index i = 0; i < T.rows(); ++i) {
    ASSERT_NEAR(T.row(i).norm(), 1.0, 1e-12);
    worst = std::max(worst, std::acos(T(i, 2)));
  }
  EXPECT_LE(worst, std::asin(0.2) + 1e-9);  // |n + tau r| tilts n by at most asin(tau)
  EXPECT_GT(worst, 0.9 * std::asin(0.2));
  p.tau = -1;
  EXPECT_THROW(perturb_normals(T, p), InvalidInputError);
  p = NormalPerturbationParams();
  p.flip_fraction = 1.5;
  EXPECT_THROW(p.validate(), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::pipeline
