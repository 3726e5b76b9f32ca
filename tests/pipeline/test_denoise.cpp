// Step 1: PCA normals, orientation, the eq:denoise_init objective and its gradient.
#include "core/errors.h"
#include "core/random.h"
#include "pipeline/denoise.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/orient_normals.h"
#include "pipeline/pca_normals.h"
#include "tests/pipeline/analytic_shapes.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

namespace rfeps::pipeline {
namespace {

// Mean distance / delta to the shape of the points P (rows as in s.cloud) whose input sample lies
// within delta of a sharp edge; their number in `count`.
double near_edge_offset(const test::SampledShape& s, double delta, const Points& P, std::size_t& count) {
  double sum = 0;
  count = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (test::distance_to_edges(s.shape, s.cloud.P.row(i).transpose()) > delta) continue;
    sum += test::distance_to_mesh(s.shape, P.row(i).transpose()) / delta;
    ++count;
  }
  return sum / static_cast<double>(count);
}

// Central finite differences against the analytic gradient at a random point.
void check_gradient(DenoiseScaling scaling, double filter_angle_deg = 0) {
  const test::SampledShape s = test::sample(test::cube(), 600, 0.01, 3);
  NeighbourhoodParams np;
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, np);
  DenoiseParams dp;
  dp.scaling = scaling;
  dp.filter_angle_deg = filter_angle_deg;
  DenoiseObjective obj(s.cloud.P, nbr.nb, nbr.delta, dp);
  Points N = pca_normals(s.cloud.P, nbr.nb);
  Eigen::VectorXd x = obj.initial_x(N);
  SplitMix64 rng(11);
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) += (i % 3 == 0 ? 0.5 : 0.2) * (rng.uniform() - 0.5);
  Eigen::VectorXd g;
  const double f = obj(x, &g);
  ASSERT_GT(f, 0);
  double worst = 0, gmax = g.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < x.size(); i += 7) {
    const double h = 1e-6;
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (obj(xp, nullptr) - obj(xm, nullptr)) / (2 * h);
    worst = std::max(worst, std::abs(fd - g(i)));
  }
  // Relative to the largest gradient entry; central differences are accurate to ~h^2.
  EXPECT_LT(worst, 1e-6 * gmax) << "worst abs error " << worst << ", max |g| " << gmax;
}

TEST(Denoise, GradientMatchesFiniteDifferencesPaperScaling) { check_gradient(DenoiseScaling::Paper); }
TEST(Denoise, GradientMatchesFiniteDifferencesNormalizedScaling) { check_gradient(DenoiseScaling::Normalized); }
TEST(Denoise, GradientMatchesFiniteDifferencesWithTheFeatureFilter) {
  check_gradient(DenoiseScaling::Normalized, 30);
  check_gradient(DenoiseScaling::Paper, 30);
}

// The feature-preserving neighbourhoods (filter_angle_deg): a clean cube is a minimizer, so
// step 1 leaves the points near its edges on their faces; eq:denoise_init as written moves them.
TEST(Denoise, FeatureFilterKeepsCleanEdgesSharp) {
  const test::SampledShape s = test::sample(test::cube(), 12000, 0.0, 6);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  auto offset_after = [&](DenoiseParams dp) {  // mean distance / delta to the cube, within delta of an edge
    std::size_t cnt = 0;
    const double o = near_edge_offset(s, nbr.delta, denoise(s.cloud.P, nbr.nb, nbr.delta, dp).P, cnt);
    EXPECT_GT(cnt, 200u);
    return o;
  };
  DenoiseParams paper;  // eq:denoise_init as written, with the paper's xi (configs/paper_step1.json)
  paper.max_offset_noise = 0;
  paper.filter_angle_deg = 0;
  paper.xi = 0.1;
  paper.max_iterations = 10;
  paper.orientation = NormalOrientation::Mst;
  const double p = offset_after(paper), d = offset_after(DenoiseParams());
  // Measured (12K points, seed 6): 0.152 without the filter, 0.034 with the defaults (filter on
  // the first solve's normals, xi 0.01, 30 iterations).
  EXPECT_GT(p, 0.05);
  EXPECT_LT(d, 0.3 * p);
}

// It still denoises: on a noisy cube the points come closer to the surface, about as much as
// without the filter.
TEST(Denoise, FeatureFilterStillDenoises) {
  const test::SampledShape s = test::sample(test::cube(), 10000, 0.005, 8);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  DenoiseParams dp;
  const double off = test::mean_squared_distance(s.shape, denoise(s.cloud.P, nbr.nb, nbr.delta, dp).P);
  dp.filter_angle_deg = 30;
  const DenoiseResult r = denoise(s.cloud.P, nbr.nb, nbr.delta, dp);
  const double on = test::mean_squared_distance(s.shape, r.P);
  EXPECT_LT(on, 0.8 * test::mean_squared_distance(s.shape, s.cloud.P));
  EXPECT_LT(on, 1.2 * off);
  EXPECT_LT(r.objective_final, 0.9 * r.objective_initial);
}

// max_offset_noise: on a clean cube no point leaves its face (the estimated noise is ~0); on a
// noisy cube the cap almost never binds and the points denoise as without it.
TEST(Denoise, OffsetCapKeepsCleanPointsInPlaceAndLeavesNoisyOnesAlone) {
  const test::SampledShape s = test::sample(test::cube(), 12000, 0.0, 6);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  DenoiseParams dp;
  dp.max_offset_noise = 0;  // (the default is 6)
  const DenoiseResult free = denoise(s.cloud.P, nbr.nb, nbr.delta, dp);
  EXPECT_EQ(free.noise_sigma, -1.0);
  EXPECT_EQ(free.offsets_capped, 0u);
  dp.max_offset_noise = 6;
  const DenoiseResult capped = denoise(s.cloud.P, nbr.nb, nbr.delta, dp);
  ASSERT_GE(capped.noise_sigma, 0.0);
  EXPECT_LT(capped.noise_sigma, 0.02 * nbr.delta);
  for (double e : capped.eps) ASSERT_LE(std::abs(e), 6 * capped.noise_sigma * (1 + 1e-12));
  EXPECT_GT(capped.offsets_capped, 0u);
  // Measured (12K points, seed 6): 0.0338 delta without the cap, below 1e-5 with it (the balls of
  // a clean cube are exactly planar, so the estimate is ~0 and 11994 of the 12000 offsets are cut).
  std::size_t cnt = 0;
  const double f = near_edge_offset(s, nbr.delta, free.P, cnt), c = near_edge_offset(s, nbr.delta, capped.P, cnt);
  EXPECT_GT(f, 0.01);
  EXPECT_LT(c, 1e-4);
  // A given estimate is used as is.
  const DenoiseResult given = denoise(s.cloud.P, nbr.nb, nbr.delta, dp, Points(), 0.5 * nbr.delta);
  EXPECT_EQ(given.noise_sigma, 0.5 * nbr.delta);

  const test::SampledShape noisy = test::sample(test::cube(), 10000, 0.005, 8);
  const NeighbourhoodResult nn = build_neighbourhoods(noisy.cloud.P, NeighbourhoodParams());
  DenoiseParams off;
  off.max_offset_noise = 0;
  const DenoiseResult nf = denoise(noisy.cloud.P, nn.nb, nn.delta, off);
  const DenoiseResult nc = denoise(noisy.cloud.P, nn.nb, nn.delta, dp);
  EXPECT_GT(nc.noise_sigma, 0.2 * nn.delta);  // measured 0.29 delta (sigma itself is 0.32 delta)
  // Measured (10K points, 0.5% noise, seed 8): no offset cut, the same mean squared distance.
  EXPECT_LT(static_cast<double>(nc.offsets_capped), 0.01 * static_cast<double>(noisy.cloud.P.rows()));
  const double mf = test::mean_squared_distance(noisy.shape, nf.P), mc = test::mean_squared_distance(noisy.shape, nc.P);
  EXPECT_NEAR(mc, mf, 0.02 * mf);

  DenoiseParams bad;
  bad.max_offset_noise = -1;
  EXPECT_THROW(bad.validate(), InvalidInputError);
  bad.max_offset_noise = std::nan("");
  EXPECT_THROW(bad.validate(), InvalidInputError);
}

TEST(Denoise, PcaNormalsOfAPlaneAreExact) {
  Points P(400, 3);
  SplitMix64 rng(5);
  for (Eigen::Index i = 0; i < P.rows(); ++i) P.row(i) << rng.uniform(), rng.uniform(), 0.25;
  const NeighbourhoodResult nbr = build_neighbourhoods(P, NeighbourhoodParams());
  Points N = pca_normals(P, nbr.nb);
  orient_normals_mst(P, nbr.nb, N);
  for (Eigen::Index i = 0; i < P.rows(); ++i) EXPECT_NEAR(std::abs(N(i, 2)), 1.0, 1e-9);
}

TEST(Denoise, MstOrientationIsOutwardOnANoisyCube) {
  const test::SampledShape s = test::sample(test::cube(), 8000, 0.005, 4);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  Points N = pca_normals(s.cloud.P, nbr.nb);
  EXPECT_EQ(orient_normals_mst(s.cloud.P, nbr.nb, N), 1);
  std::size_t agree = 0, counted = 0;
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    if (test::distance_to_edges(s.shape, s.cloud.P.row(i).transpose()) < nbr.r) continue;  // GT ambiguous
    ++counted;
    agree += N.row(i).dot(s.cloud.N.row(i)) > 0;
  }
  EXPECT_GT(static_cast<double>(agree) / static_cast<double>(counted), 0.995);
}

TEST(Denoise, SharpNormalsAreFaceNormalsNearEdges) {
  const test::SampledShape s = test::sample(test::cube(), 12000, 0.0, 6);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  const Points N = sharp_pca_normals(s.cloud.P, nbr.nb);
  const Points B = pca_normals(s.cloud.P, nbr.nb);
  // In the band delta..r from an edge plain PCA blends the two face normals; the best-ball normal
  // is (up to rounding) the normal of one of the cube's faces.
  std::size_t band = 0, sharp_exact = 0, pca_exact = 0;
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double t = test::distance_to_edges(s.shape, s.cloud.P.row(i).transpose());
    if (t < nbr.delta || t > nbr.r) continue;
    ++band;
    sharp_exact += N.row(i).cwiseAbs().maxCoeff() > 1 - 1e-9;
    pca_exact += B.row(i).cwiseAbs().maxCoeff() > 1 - 1e-9;
  }
  ASSERT_GT(band, 500u);
  EXPECT_GT(static_cast<double>(sharp_exact) / static_cast<double>(band), 0.97);
  EXPECT_LT(static_cast<double>(pca_exact) / static_cast<double>(band), 0.5);
}

// The curvature correction of sharp_pca_normals (curvature_f): on a clean cylinder wall
// (radius 12 delta) every ball fits about equally well, the best ball of a point is often a
// neighbour's and its plane normal is the wall's normal up to r away; the quadric evaluated at
// the point is not. On the clean cube (planes) only a few normals next to the edges change.
TEST(Denoise, CurvatureCorrectedSharpNormalsFollowACylinderAndKeepPlanes) {
  const double R = 0.05, H = 0.4;
  const Eigen::Index n = 8000;
  Points P(n, 3), G(n, 3);
  SplitMix64 rng(11);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = 6.283185307179586 * rng.uniform(), z = H * rng.uniform();
    P.row(i) << R * std::cos(t), R * std::sin(t), z;
    G.row(i) << std::cos(t), std::sin(t), 0;
  }
  const NeighbourhoodResult nbr = build_neighbourhoods(P, NeighbourhoodParams());
  auto errors = [&](const Points& N) {
    std::vector<double> e;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double z = P(i, 2);
      if (z < 2 * nbr.r || z > H - 2 * nbr.r) continue;  // away from the open ends
      e.push_back(std::acos(std::min(1.0, std::abs(N.row(i).dot(G.row(i))))) * 180 / M_PI);
    }
    std::sort(e.begin(), e.end());
    return e;
  };
  const std::vector<double> plain = errors(sharp_pca_normals(P, nbr.nb, 0.0));
  const std::vector<double> corrected = errors(sharp_pca_normals(P, nbr.nb, DenoiseParams().sharp_curvature_f));
  ASSERT_GT(plain.size(), 6000u);
  const auto q = [](const std::vector<double>& e, double f) { return e[static_cast<std::size_t>(f * (e.size() - 1))]; };
  std::printf("cylinder R = %.1f delta: normal error deg, plain median %.3f p95 %.3f max %.3f | corrected %.4f %.4f %.4f\n",
              R / nbr.delta, q(plain, 0.5), q(plain, 0.95), plain.back(), q(corrected, 0.5), q(corrected, 0.95),
              corrected.back());
  // Measured: plain median 3.06, p95 5.94 degrees; corrected 0.003 / 1.95 (balls of fewer than 8
  // points keep the plane).
  EXPECT_GT(q(plain, 0.5), 2.0);
  EXPECT_LT(q(corrected, 0.5), 0.01 * q(plain, 0.5));
  EXPECT_LT(q(corrected, 0.95), 0.5 * q(plain, 0.95));

  const test::SampledShape s = test::sample(test::cube(), 12000, 0.0, 6);
  const NeighbourhoodResult cb = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  {
    const Points a = sharp_pca_normals(s.cloud.P, cb.nb, DenoiseParams().sharp_curvature_f), b = sharp_pca_normals(s.cloud.P, cb.nb, 0.0);
    std::size_t diff = 0;
    double far = 0;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (a.row(i) != b.row(i)) {
        ++diff;
        far = std::max(far, test::distance_to_edges(s.shape, s.cloud.P.row(i).transpose()) / cb.delta);
      }
    std::printf("cube: %zu of %ld normals differ, the farthest %.2f delta from an edge\n", diff, static_cast<long>(a.rows()), far);
    // Measured: 2 of 12000, within 0.46 delta of an edge (best balls that straddle one).
    EXPECT_LT(diff, a.rows() / 100);
    EXPECT_LT(far, 2.0);
  }

  for (double bad : {-0.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(sharp_pca_normals(P, nbr.nb, bad), InvalidInputError) << bad;
    DenoiseParams dp;
    dp.sharp_curvature_f = bad;
    EXPECT_THROW(dp.validate(), InvalidInputError) << bad;
  }
}

TEST(Denoise, LowersTheObjectiveAndTheNoise) {
  const test::SampledShape s = test::sample(test::cube(), 10000, 0.005, 8);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  for (DenoiseScaling sc : {DenoiseScaling::Paper, DenoiseScaling::Normalized}) {
    DenoiseParams dp;
    dp.scaling = sc;
    const DenoiseResult r = denoise(s.cloud.P, nbr.nb, nbr.delta, dp);
    EXPECT_LT(r.objective_final, 0.9 * r.objective_initial);
    EXPECT_GT(r.iterations, 0);
    EXPECT_LT(test::mean_squared_distance(s.shape, r.P), 0.8 * test::mean_squared_distance(s.shape, s.cloud.P));
    for (Eigen::Index i = 0; i < r.N.rows(); ++i) ASSERT_NEAR(r.N.row(i).norm(), 1.0, 1e-12);
  }
}

TEST(Denoise, InputNormalOrientationNeedsInputNormals) {
  const test::SampledShape s = test::sample(test::cube(), 500, 0.0, 1);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  DenoiseParams dp;
  dp.orientation = NormalOrientation::InputNormals;
  dp.max_iterations = 0;
  dp.sharp_normals = false;
  dp.filter_angle_deg = 0;  // the PCA normals themselves, oriented like the input's
  EXPECT_THROW(denoise(s.cloud.P, nbr.nb, nbr.delta, dp), InvalidInputError);
  const DenoiseResult r = denoise(s.cloud.P, nbr.nb, nbr.delta, dp, s.cloud.N);
  for (Eigen::Index i = 0; i < r.N.rows(); ++i) EXPECT_GE(r.N.row(i).dot(s.cloud.N.row(i)), 0.0);
}

TEST(Denoise, InvalidParametersThrow) {
  DenoiseParams p;
  p.xi = -1;
  EXPECT_THROW(p.validate(), InvalidInputError);
  p = DenoiseParams();
  p.max_iterations = -1;
  EXPECT_THROW(p.validate(), InvalidInputError);
  for (double a : {-1.0, 90.0, std::nan("")}) {
    p = DenoiseParams();
    p.filter_angle_deg = a;
    EXPECT_THROW(p.validate(), InvalidInputError) << a;
  }
  NeighbourhoodParams np;
  np.radius = 0;
  EXPECT_THROW(np.validate(), InvalidInputError);
  Points tiny(3, 3);
  tiny.setRandom();
  EXPECT_THROW(build_neighbourhoods(tiny, NeighbourhoodParams()), InvalidInputError);
}

TEST(Neighbourhoods, SelfFirstSymmetricAndFallback) {
  const test::SampledShape s = test::sample(test::cube(), 3000, 0.0, 2);
  Points P = s.cloud.P;
  P.conservativeResize(P.rows() + 1, 3);
  P.row(P.rows() - 1) << 3.0, 3.0, 3.0;  // isolated: gets the kNN fallback
  const NeighbourhoodResult r = build_neighbourhoods(P, NeighbourhoodParams());
  EXPECT_GE(r.fallback_count, 1u);
  const std::size_t last = static_cast<std::size_t>(P.rows() - 1);
  EXPECT_EQ(r.nb.count(last), 6u);
  // The plain r-balls: only itself in the isolated point's; the fallback points are those with
  // fewer than kMinBallPoints.
  const Neighbourhoods plain = KdTree(P).radius_all(r.r, true);
  EXPECT_EQ(plain.count(last), 1u);
  std::size_t sparse = 0;
  for (std::size_t i = 0; i < plain.size(); ++i) sparse += plain.count(i) < static_cast<std::size_t>(kMinBallPoints);
  EXPECT_EQ(sparse, r.fallback_count);
  for (std::size_t i = 0; i < r.nb.size(); ++i) ASSERT_EQ(r.nb.begin(i)[0], static_cast<int>(i));
  const ReverseEntries rev = transpose_neighbourhoods(r.nb);
  EXPECT_EQ(rev.entry.size(), r.nb.index.size());
  for (std::size_t j = 0; j < r.nb.size(); ++j)
    for (std::size_t t = rev.offset[j]; t < rev.offset[j + 1]; ++t)
      ASSERT_EQ(r.nb.index[rev.entry[t]], static_cast<int>(j));
  // entry_rows: the owner of every entry; filter_reverse_entries: the kept entries, in order.
  const std::vector<int> rows = entry_rows(r.nb);
  ASSERT_EQ(rows.size(), r.nb.index.size());
  for (std::size_t i = 0; i < r.nb.size(); ++i)
    for (std::size_t e = r.nb.offset[i]; e < r.nb.offset[i + 1]; ++e) ASSERT_EQ(rows[e], static_cast<int>(i));
  auto odd_owner = [&](std::size_t e) { return rows[e] % 2 == 1; };
  const ReverseEntries kept = filter_reverse_entries(rev, odd_owner);
  ASSERT_EQ(kept.offset.size(), rev.offset.size());
  for (std::size_t j = 0; j < r.nb.size(); ++j) {
    std::vector<std::size_t> want;
    for (std::size_t t = rev.offset[j]; t < rev.offset[j + 1]; ++t)
      if (odd_owner(rev.entry[t])) want.push_back(rev.entry[t]);
    const std::vector<std::size_t> got(kept.entry.begin() + static_cast<std::ptrdiff_t>(kept.offset[j]),
                                       kept.entry.begin() + static_cast<std::ptrdiff_t>(kept.offset[j + 1]));
    ASSERT_EQ(got, want) << j;
  }
}

// transpose_neighbourhoods sorts by target in chunks, one per thread: every list sorted by entry
// and complete (against a serial brute force), and the same with 1, 2 and 3 threads (here
// 16000 points, about 217K entries: up to three chunks), and from inside a parallel region.
TEST(Neighbourhoods, TransposeIsSortedCompleteAndThreadIndependent) {
  const test::SampledShape s = test::sample(test::cube(), 16000, 0.002, 5);
  const NeighbourhoodResult r = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  ASSERT_GT(r.nb.index.size(), 2u * 65536u);  // 3 chunks with 3 threads
  std::vector<std::vector<std::size_t>> want(r.nb.size());
  for (std::size_t e = 0; e < r.nb.index.size(); ++e) want[static_cast<std::size_t>(r.nb.index[e])].push_back(e);
  const int before = omp_get_max_threads();
  for (int t : {1, 2, 3}) {
    omp_set_num_threads(t);
    const ReverseEntries rev = transpose_neighbourhoods(r.nb);
    ASSERT_EQ(rev.offset.size(), r.nb.size() + 1);
    for (std::size_t j = 0; j < r.nb.size(); ++j) {
      const std::vector<std::size_t> got(rev.entry.begin() + static_cast<std::ptrdiff_t>(rev.offset[j]),
                                         rev.entry.begin() + static_cast<std::ptrdiff_t>(rev.offset[j + 1]));
      ASSERT_EQ(got, want[j]) << "threads " << t << ", point " << j;
    }
  }
  omp_set_num_threads(before);
  // Called from inside a parallel region (nested regions off: a team of one), still complete.
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  std::vector<ReverseEntries> nested(2);
#pragma omp parallel for num_threads(2)
  for (int k = 0; k < 2; ++k) nested[static_cast<std::size_t>(k)] = transpose_neighbourhoods(r.nb);
  omp_set_max_active_levels(levels);
  for (const ReverseEntries& rev : nested)
    for (std::size_t j = 0; j < r.nb.size(); ++j)
      ASSERT_EQ(rev.offset[j + 1] - rev.offset[j], want[j].size()) << "nested, point " << j;
}

}  // namespace
}  // namespace rfeps::pipeline
