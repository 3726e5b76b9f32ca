#include "eval/metrics.h"

#include "core/errors.h"
#include "core/knn.h"
#include "eval/closest_point.h"
#include "fixtures.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>

namespace rfeps::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A planar grid with spacing h, M x M points at height z, all normals n.
gt::SurfaceSamples grid(int M, double h, double z, const Eigen::Vector3d& n) {
  gt::SurfaceSamples s;
  s.P.resize(M * M, 3);
  s.N.resize(M * M, 3);
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j) {
      s.P.row(i * M + j) << i * h, j * h, z;
      s.N.row(i * M + j) = n.normalized().transpose();
    }
  return s;
}

// METRICS.md analytic test 1: every nearest distance is delta.
TEST(PlanarGrids, ChamferIsTwoDeltaSquaredAndNormalsAgree) {
  EvalParams p;
  for (double delta : {0.0005, 0.002, 0.0035, 0.008}) {
    const auto a = grid(40, 0.01, 0.0, {0, 0, 1});
    const auto b = grid(40, 0.01, delta, {0, 0, 1});
    const ReconstructionMetrics m = compare_samples(a, b, p);
    EXPECT_NEAR(m.cd, 2 * delta * delta, 1e-12 * delta * delta) << delta;
    EXPECT_NEAR(m.cd_gt_to_rec, delta * delta, 1e-12 * delta * delta);
    EXPECT_DOUBLE_EQ(m.nc, 1.0);
    EXPECT_EQ(m.f1, delta < 0.003 ? 1.0 : 0.0) << delta;
    EXPECT_EQ(m.precision, m.recall);
    // No creases: the published special case (ECD = 0, EF1 = 1), flagged.
    EXPECT_TRUE(m.no_gt_edge_samples);
    EXPECT_TRUE(m.no_rec_edge_samples);
    EXPECT_EQ(m.ecd, 0.0);
    EXPECT_EQ(m.ef1, 1.0);
  }
}

TEST(PlanarGrids, F1ThresholdIsStrict) {
  // delta = 2^-8 is exact in binary, so the distance equals the threshold exactly.
  const double t = 0.00390625;
  EvalParams p;
  p.f1_threshold = t;
  const ReconstructionMetrics m = compare_samples(grid(20, 0.01, 0, {0, 0, 1}), grid(20, 0.01, t, {0, 0, 1}), p);
  EXPECT_EQ(m.cd_gt_to_rec, t * t);
  EXPECT_EQ(m.f1, 0.0);
  p.f1_threshold = std::nextafter(t, 1.0);
  EXPECT_EQ(compare_samples(grid(20, 0.01, 0, {0, 0, 1}), grid(20, 0.01, t, {0, 0, 1}), p).f1, 1.0);
}

TEST(PlanarGrids, TiltedNormalsGiveAbsCosine) {
  EvalParams p;
  for (double deg : {10.0, 45.0, 80.0, 120.0, 180.0}) {
    const double th = deg * kPi / 180;
    const auto a = grid(30, 0.01, 0.0, {0, 0, 1});
    const auto b = grid(30, 0.01, 0.001, {std::sin(th), 0, std::cos(th)});
    const ReconstructionMetrics m = compare_samples(a, b, p);
    EXPECT_NEAR(m.nc, std::abs(std::cos(th)), 1e-14) << deg;
    EXPECT_NEAR(m.nc_gt_to_rec, std::abs(std::cos(th)), 1e-14);
  }
}

// METRICS.md analytic test 2: two half-planes meeting along the z axis at `angle_deg`, sampled
// on a grid of spacing h = 0.001: face A (i h, 0, k h), face B (i h cos a, i h sin a, k h),
// i = 1..I, k = 0..K-1.
gt::SurfaceSamples crease(double angle_deg, int I, int K, double h = 0.001) {
  const double a = angle_deg * kPi / 180;
  const Eigen::Vector3d dir_b(std::cos(a), std::sin(a), 0);
  const Eigen::Vector3d n_a(0, 1, 0), n_b(-std::sin(a), std::cos(a), 0);
  gt::SurfaceSamples s;
  s.P.resize(2 * I * K, 3);
  s.N.resize(2 * I * K, 3);
  int r = 0;
  for (int face = 0; face < 2; ++face)
    for (int i = 1; i <= I; ++i)
      for (int k = 0; k < K; ++k, ++r) {
        if (face == 0) {
          s.P.row(r) << i * h, 0, k * h;
          s.N.row(r) = n_a.transpose();
        } else if (angle_deg == 90) {  // exact coordinates (0, i h, k h)
          s.P.row(r) << 0, i * h, k * h;
          s.N.row(r) << 1, 0, 0;
        } else {
          s.P.row(r) = (i * h * dir_b + Eigen::Vector3d(0, 0, k * h)).transpose();
          s.N.row(r) = n_b.transpose();
        }
      }
  return s;
}

TEST(EdgeRule, NinetyDegreesFlagsExactlyThreeRowsPerFacePerZRow) {
  const int I = 12, K = 25;
  const auto s = crease(90, I, K);
  const std::vector<int> e = edge_samples(s.P, s.N, 0.004, 0.2);
  // Cross-face distance^2 = h^2 (i^2 + j^2 + dk^2): i <= 3 has j = 1, dk = 0 within 16 h^2;
  // i = 4 needs 17 h^2 > 16 h^2 (sqrt(17) h = 0.00412 > 0.004).
  ASSERT_EQ(e.size(), std::size_t(2 * 3 * K));
  for (int idx : e) {
    const int i = 1 + (idx % (I * K)) / K;
    EXPECT_LE(i, 3) << "sample " << idx;
  }
  // A radius just above sqrt(17) h adds the fourth row on each face.
  EXPECT_EQ(edge_samples(s.P, s.N, 0.00413, 0.2).size(), std::size_t(2 * 4 * K));
}

TEST(EdgeRule, NoEdgeSamplesAt120Or45Degrees) {
  for (double deg : {120.0, 45.0}) {
    const auto s = crease(deg, 12, 25);
    EXPECT_TRUE(edge_samples(s.P, s.N, 0.004, 0.2).empty()) << deg;
    // With a looser dot threshold (|cos 60| = 0.5, |cos 135| = 0.707) the crease is found.
    EXPECT_FALSE(edge_samples(s.P, s.N, 0.004, 0.75).empty()) << deg;
  }
}

// METRICS.md analytic test 3: two parallel lines of edge points delta apart (spacing 0.02 > 2
// delta, so every nearest point is straight across).
TEST(EdgeMetrics, ParallelLines) {
  for (double delta : {0.001, 0.004, 0.0049, 0.0051, 0.008}) {
    Points a(50, 3), b(50, 3);
    for (int i = 0; i < 50; ++i) {
      a.row(i) << 0.02 * i, 0, 0;
      b.row(i) << 0.02 * i, delta, 0;
    }
    const EdgeMetrics e = edge_metrics(a, b, 0.005);
    EXPECT_NEAR(e.ecd, 2 * delta * delta, 1e-12 * delta * delta) << delta;
    EXPECT_EQ(e.ef1, delta < 0.005 ? 1.0 : 0.0) << delta;
    EXPECT_FALSE(e.no_gt_edge_samples);
    EXPECT_FALSE(e.no_rec_edge_samples);
  }
}

TEST(EdgeMetrics, SpecialCases) {
  Points gt_edges(3, 3);
  gt_edges << 0.1, 0, 0, 0, 0.2, 0, 0.3, 0.4, 0;
  const Points none(0, 3);
  // No GT edge samples: ECD = 0, EF1 = 1 whatever the reconstruction has.
  for (const Points& rec : {none, gt_edges}) {
    const EdgeMetrics e = edge_metrics(none, rec, 0.005);
    EXPECT_TRUE(e.no_gt_edge_samples);
    EXPECT_EQ(e.ecd, 0.0);
    EXPECT_EQ(e.ef1, 1.0);
  }
  // No reconstructed edge samples: the set is the origin alone.
  const EdgeMetrics e = edge_metrics(gt_edges, none, 0.005);
  EXPECT_TRUE(e.no_rec_edge_samples);
  EXPECT_FALSE(e.no_gt_edge_samples);
  EXPECT_NEAR(e.ecd_gt_to_rec, (0.01 + 0.04 + 0.25) / 3, 1e-15);
  EXPECT_NEAR(e.ecd_rec_to_gt, 0.01, 1e-15);
  EXPECT_EQ(e.ef1, 0.0);
  // A GT edge point at the origin makes the origin a perfect precision hit.
  Points with_origin = gt_edges;
  with_origin.row(0).setZero();
  const EdgeMetrics o = edge_metrics(with_origin, none, 0.005);
  EXPECT_EQ(o.precision, 1.0);
  EXPECT_NEAR(o.recall, 1.0 / 3, 1e-15);
  EXPECT_NEAR(o.ef1, 2 * (1.0 / 3) / (1 + 1.0 / 3), 1e-15);
}

TEST(CompareSamples, SpecialCasesAreFlagged) {
  EvalParams p;
  const auto flat = grid(30, 0.001, 0, {0, 0, 1});
  const auto edgy = crease(90, 12, 25);
  // GT without edge samples.
  ReconstructionMetrics m = compare_samples(flat, edgy, p);
  EXPECT_TRUE(m.no_gt_edge_samples);
  EXPECT_FALSE(m.no_rec_edge_samples);
  EXPECT_EQ(m.n_edge_samples_rec, std::size_t(150));
  EXPECT_EQ(m.ecd, 0.0);
  EXPECT_EQ(m.ef1, 1.0);
  // Reconstruction without edge samples: its edge set is the origin; (0.001, 0, 0) is the
  // nearest GT edge sample to it.
  m = compare_samples(edgy, flat, p);
  EXPECT_FALSE(m.no_gt_edge_samples);
  EXPECT_TRUE(m.no_rec_edge_samples);
  EXPECT_NEAR(m.ecd_rec_to_gt, 1e-6, 1e-18);
  EXPECT_EQ(m.edge_precision, 1.0);
}

// Cube of side L against the same cube scaled by s about its centre, exact surface distances:
// with e = (s - 1) L / 2, every GT point is exactly e inside the scaled cube (mean e^2); a point of
// the scaled cube's face lies e off the GT face plus, on the fraction e / (s L / 2) of each of
// the two in-face coordinates beyond the GT's edge, an offset uniform in [0, e] (mean e^2/3):
//   CD = 2 e^2 + 4 e^3 / (3 s L)      (L = 1, s = 1.01: 5.0165e-5, METRICS.md 5.017e-5)
double scaled_cube_cd(double L, double s) {
  const double e = (s - 1) * L / 2;
  return 2 * e * e + 4 * e * e * e / (3 * s * L);
}

TEST(CubeScaled, SurfaceModeMatchesClosedForm) {
  EXPECT_NEAR(scaled_cube_cd(1.0, 1.01), 5.017e-5, 0.0005e-5);
  const TriangleMesh G = test::make_cube(1.0), R = test::make_cube(1.01);
  EvalParams p;
  p.normalization = Normalization::None;
  p.mode = DistanceMode::Surface;
  p.ceiling = false;
  EvalInputs in;
  in.gt = &G;
  in.reconstruction = &R;
  const EvalResult r = evaluate(in, p);
  ASSERT_TRUE(r.reconstruction);
  const ReconstructionMetrics& m = *r.reconstruction;
  EXPECT_NEAR(m.cd, scaled_cube_cd(1.0, 1.01), 0.01 * scaled_cube_cd(1.0, 1.01));
  EXPECT_NEAR(m.cd_gt_to_rec, 0.005 * 0.005, 1e-15);  // every GT sample is exactly 0.005 inside
  EXPECT_EQ(m.f1, 0.0);                                // all distances >= 0.005 > 0.003
  EXPECT_EQ(m.mode, DistanceMode::Surface);
  // Surface-mode NC uses the closest face best aligned with the sample where the closest point
  // is on a crease, so the axis-aligned pair agrees perfectly, whatever the face order.
  EXPECT_EQ(m.nc, 1.0);
  TriangleMesh R2 = R;
  R2.F = R.F.colwise().reverse().eval();
  in.reconstruction = &R2;
  EXPECT_EQ(evaluate(in, p).reconstruction->cd, m.cd);
  EXPECT_EQ(evaluate(in, p).reconstruction->nc, 1.0);
  in.reconstruction = &R;
  // Unit-diagonal normalization scales lengths by 1/sqrt(3): CD by 1/3.
  p.normalization = Normalization::UnitDiagonal;
  EXPECT_NEAR(evaluate(in, p).reconstruction->cd, scaled_cube_cd(1.0, 1.01) / 3, 0.01 * scaled_cube_cd(1.0, 1.01) / 3);
}

// Monte Carlo figures at N = 100k. Seed-to-seed standard deviations measured over 10 seeds
// (100..1000): CD of the cube vs itself 0.26%, F1 0.41% (side 1) / 0.16% (diagonal 1), CD of
// the scaled pair 0.15%, edge-sample count 3.9% (mean 1460 against the formula's 1479).
// Tolerances are about 3-4 standard deviations.
//
// The scaled pair's figure 8.87e-5 of METRICS.md is the planar estimate
// sum over directions of e^2 + 1/(pi rho) (+ the edge term); the GT -> R half matches it
// (4.447e-5 vs 4.448e-5) but R -> GT is 1% higher (4.471e-5 vs 4.426e-5) because the scaled
// cube's samples beyond the GT's edges see only a half-plane of GT samples. The measured mean is
// 8.913e-5 (sd 0.013e-5), 0.5% above the quoted figure; the tolerance is 1%.
TEST(CubeScaled, SamplesModeMatchesMetricsFigure) {
  const TriangleMesh G = test::make_cube(1.0), R = test::make_cube(1.01);
  EvalParams p;
  p.normalization = Normalization::None;
  p.ceiling = false;
  EvalInputs in;
  in.gt = &G;
  in.reconstruction = &R;
  const ReconstructionMetrics m = *evaluate(in, p).reconstruction;
  EXPECT_NEAR(m.cd, 8.87e-5, 0.01 * 8.87e-5);
  EXPECT_EQ(m.f1, 0.0);
  // samples mode = surface-mode CD + the sampling error of the target side.
  EXPECT_GT(m.cd, scaled_cube_cd(1.0, 1.01));
}

TEST(Ceiling, CubeAgainstItselfMatchesMetricsFigures) {
  const TriangleMesh G = test::make_cube(1.0);
  EvalParams p;  // unit_diagonal, 100k, samples
  EvalInputs in;
  in.gt = &G;
  const EvalResult a = evaluate(in, p);
  ASSERT_TRUE(a.ceiling);
  EXPECT_FALSE(a.reconstruction);
  EXPECT_NEAR(a.ceiling->cd, 1.27e-5, 0.01 * 1.27e-5);
  EXPECT_NEAR(a.ceiling->f1, 0.757, 0.006 * 0.757);
  // Planar Poisson prediction of F1 = 1 - exp(-pi rho t^2), rho = N / area.
  EXPECT_NEAR(a.ceiling->f1, 1 - std::exp(-kPi * (1e5 / 2.0) * 9e-6), 0.005);
  // Expected edge samples (METRICS.md formula, about 1479).
  EXPECT_NEAR(static_cast<double>(a.ceiling->n_edge_samples_gt), 1479, 0.12 * 1479);
  EXPECT_NEAR(static_cast<double>(a.ceiling->n_edge_samples_rec), 1479, 0.12 * 1479);
  // NC loses the samples whose nearest sample lies across a crease (|dot| = 0 on a cube):
  // measured 0.9936 (sd 0.00025).
  EXPECT_GT(a.ceiling->nc, 0.99);
  EXPECT_LT(a.ceiling->nc, 0.997);
  EXPECT_GT(a.ceiling->ef1, 0.5);

  p.normalization = Normalization::None;  // the cube [-0.5,0.5]^3 as it is
  const EvalResult b = evaluate(in, p);
  EXPECT_NEAR(b.ceiling->cd, 3.82e-5, 0.01 * 3.82e-5);
  EXPECT_NEAR(b.ceiling->f1, 0.376, 0.015 * 0.376);
}

TEST(Evaluate, GtAgainstItselfInSurfaceModeIsPerfect) {
  const TriangleMesh G = test::make_cube(2.0, 2);
  EvalParams p;
  p.mode = DistanceMode::Surface;
  p.n_samples = 20000;
  EvalInputs in;
  in.gt = &G;
  in.reconstruction = &G;
  const EvalResult r = evaluate(in, p);
  EXPECT_LT(r.reconstruction->cd, 1e-28);
  EXPECT_EQ(r.reconstruction->f1, 1.0);
  EXPECT_NEAR(r.reconstruction->nc, 1.0, 1e-12);
  EXPECT_LT(r.ceiling->cd, 1e-28);
}

TEST(Evaluate, SeedsAreRecordedAndReproducible) {
  const TriangleMesh G = test::make_cube(1.0), R = test::make_cube(1.01, 2);
  EvalParams p;
  p.n_samples = 20000;
  p.seed = 42;
  EXPECT_EQ(p.gt_seed(), 42u);
  EXPECT_EQ(p.reconstruction_seed(), 43u);
  EXPECT_EQ(p.ceiling_seed(), 44u);
  EvalInputs in;
  in.gt = &G;
  in.reconstruction = &R;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const EvalResult a = evaluate(in, p);
  omp_set_num_threads(2);
  const EvalResult b = evaluate(in, p);
  omp_set_num_threads(saved);
  EXPECT_EQ(a.reconstruction->cd, b.reconstruction->cd);
  EXPECT_EQ(a.reconstruction->ecd, b.reconstruction->ecd);
  EXPECT_EQ(a.ceiling->f1, b.ceiling->f1);
  p.seed = 43;
  EXPECT_NE(evaluate(in, p).reconstruction->cd, a.reconstruction->cd);
}

TEST(Evaluate, NormalizationIsFittedToTheGt) {
  // A cube of side 10 centred at (5, -3, 2) against its 1.01 scaling: the same CD as the
  // unit-diagonal case after normalization.
  const Eigen::Vector3d c(5, -3, 2);
  const TriangleMesh G = test::make_cube(10.0, 1, c), R = test::make_cube(10.1, 1, c);
  EvalParams p;
  p.mode = DistanceMode::Surface;
  p.ceiling = false;
  EvalInputs in;
  in.gt = &G;
  in.reconstruction = &R;
  const EvalResult r = evaluate(in, p);
  EXPECT_TRUE(r.transform.center.isApprox(c));
  EXPECT_NEAR(r.transform.scale, 10 * std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(r.reconstruction->cd, scaled_cube_cd(1 / std::sqrt(3.0), 1.01), 0.01 * scaled_cube_cd(1 / std::sqrt(3.0), 1.01));
}

TEST(DistancesToCurves, ExactAgainstBruteForce) {
  SplitMix64 rng(3);
  FeatureCurves curves;
  for (int c = 0; c < 5; ++c) {
    Points P(7, 3);
    for (int k = 0; k < 7; ++k) P.row(k) << rng.uniform(), rng.uniform(), 0.1 * rng.uniform();
    curves.curves.push_back(P);
  }
  curves.curves.push_back(Points(Eigen::RowVector3d(0.5, 0.5, 0.5)));  // a one-point curve
  curves.curves.push_back(Points(0, 3));                             // ignored
  Points Q(3000, 3);
  for (Eigen::Index i = 0; i < Q.rows(); ++i) Q.row(i) << rng.uniform(), rng.uniform(), 0.1 * rng.uniform();
  const double t = 0.02;
  for (double spacing : {0.001, 0.05}) {  // the filter spacing does not change the answer
    const std::vector<double> d = distances_to_curves(Q, curves, t, spacing);
    std::size_t near = 0;
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      const double ref = distance_to_curves_brute_force(Q.row(i).transpose(), curves);
      if (ref < t) {
        ++near;
        ASSERT_NEAR(d[static_cast<std::size_t>(i)], ref, 1e-15) << i;
      } else {
        ASSERT_TRUE(std::isinf(d[static_cast<std::size_t>(i)])) << i;
      }
    }
    EXPECT_GT(near, std::size_t(100));
  }
}

// OCD / OECD: points pushed off the cube along the face normals by known offsets eps_i, so that
// d(p_i, G) = eps_i exactly (convex cube, outward offsets).
TEST(Consolidation, OcdAndOecdMatchKnownDistances) {
  const TriangleMesh G = test::make_cube(1.0, 2);
  const FeatureCurves edges = test::cube_edges(1.0);
  const gt::SurfaceSamples s = gt::sample_surface(G, 20000, 11);
  Points P = s.P;
  std::vector<double> eps(static_cast<std::size_t>(P.rows()));
  SplitMix64 rng(12);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    eps[static_cast<std::size_t>(i)] = 0.004 * rng.uniform();
    P.row(i) += eps[static_cast<std::size_t>(i)] * s.N.row(i);
  }
  double ocd2 = 0, ocd1 = 0, oecd2 = 0, oecd1 = 0;
  std::size_t n_near = 0;
  for (std::size_t i = 0; i < eps.size(); ++i) {
    ocd2 += eps[i] * eps[i];
    ocd1 += eps[i];
    if (distance_to_curves_brute_force(P.row(static_cast<Eigen::Index>(i)).transpose(), edges) < 0.005) {
      oecd2 += eps[i] * eps[i];
      oecd1 += eps[i];
      ++n_near;
    }
  }
  ASSERT_GT(n_near, std::size_t(50));
  const ClosestPointIndex idx(G);
  EvalParams p;
  ConsolidationMetrics m = consolidation_metrics(P, idx, &edges, p);
  EXPECT_NEAR(m.ocd, ocd2 / eps.size(), 1e-15);
  ASSERT_TRUE(m.oecd);
  EXPECT_EQ(m.n_oecd_points, n_near);
  EXPECT_NEAR(*m.oecd, oecd2 / n_near, 1e-15);
  p.ocd_squared = false;
  m = consolidation_metrics(P, idx, &edges, p);
  EXPECT_FALSE(m.squared);
  EXPECT_NEAR(m.ocd, ocd1 / eps.size(), 1e-14);
  EXPECT_NEAR(*m.oecd, oecd1 / n_near, 1e-14);
  // Without curves there is no OECD; with curves far from every point it is flagged empty.
  m = consolidation_metrics(P, idx, nullptr, p);
  EXPECT_FALSE(m.features_given);
  EXPECT_FALSE(m.oecd);
  FeatureCurves far;
  far.curves.push_back(Points(Eigen::RowVector3d(10, 10, 10)));
  m = consolidation_metrics(P, idx, &far, p);
  EXPECT_TRUE(m.features_given);
  EXPECT_FALSE(m.oecd);
  EXPECT_EQ(m.n_oecd_points, 0u);
}

TEST(Consolidation, EvaluateNormalizesPointsAndCurvesWithTheGt) {
  // Side-10 cube: offsets of 0.01 become 0.01 / (10 sqrt 3) after normalization.
  const TriangleMesh G = test::make_cube(10.0, 1);
  const FeatureCurves edges = test::cube_edges(10.0);
  gt::SurfaceSamples s = gt::sample_surface(G, 5000, 3);
  Points P = s.P + 0.01 * s.N;
  EvalParams p;
  p.ceiling = false;
  EvalInputs in;
  in.gt = &G;
  in.points = &P;
  in.gt_features = &edges;
  const EvalResult r = evaluate(in, p);
  ASSERT_TRUE(r.consolidation);
  const double e = 0.01 / (10 * std::sqrt(3.0));
  EXPECT_NEAR(r.consolidation->ocd, e * e, 1e-12 * e * e);
  ASSERT_TRUE(r.consolidation->oecd);
  EXPECT_NEAR(*r.consolidation->oecd, e * e, 1e-12 * e * e);
  // Points within 0.005 (normalized) of an edge: about 8 x 0.005 per unit edge length of a face
  // strip (two faces per edge): 12 edges x 0.577 x 2 x 0.005 / area 2 = 3.5% of the points.
  EXPECT_NEAR(static_cast<double>(r.consolidation->n_oecd_points) / 5000, 12 * (1 / std::sqrt(3.0)) * 2 * 0.005 / 2.0, 0.01);
}

TEST(EvalParamsCheck, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(EvalParams{}.validate());
  auto bad = [](auto set) {
    EvalParams p;
    set(p);
    EXPECT_THROW(p.validate(), InvalidInputError);
  };
  bad([](EvalParams& p) { p.n_samples = 0; });
  bad([](EvalParams& p) { p.f1_threshold = 0; });
  bad([](EvalParams& p) { p.f1_threshold = std::numeric_limits<double>::quiet_NaN(); });
  bad([](EvalParams& p) { p.edge_radius = -1; });
  bad([](EvalParams& p) { p.edge_max_abs_dot = 1.5; });
  bad([](EvalParams& p) { p.edge_max_abs_dot = 0; });
  bad([](EvalParams& p) { p.ef1_threshold = std::numeric_limits<double>::infinity(); });
  bad([](EvalParams& p) { p.oecd_feature_distance = 0; });
  bad([](EvalParams& p) { p.curve_filter_spacing = -0.1; });
  bad([](EvalParams& p) { p.health_params.degenerate_relative_area = -1; });
  EXPECT_EQ(parse_distance_mode("surface"), DistanceMode::Surface);
  EXPECT_EQ(to_string(parse_distance_mode("samples")), "samples");
  EXPECT_THROW(parse_distance_mode("exact"), InvalidInputError);
}

TEST(Evaluate, ErrorPaths) {
  const TriangleMesh cube = test::make_cube(1.0);
  EvalParams p;
  p.n_samples = 1000;
  auto run = [&](const TriangleMesh* gt, const TriangleMesh* rec, const Points* pts) {
    EvalInputs in;
    in.gt = gt;
    in.reconstruction = rec;
    in.points = pts;
    return evaluate(in, p);
  };
  auto expect_message = [&](const TriangleMesh* gt, const TriangleMesh* rec, const Points* pts, const char* word) {
    try {
      run(gt, rec, pts);
      ADD_FAILURE() << "no exception, expected one mentioning " << word;
    } catch (const InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  const TriangleMesh empty;
  TriangleMesh no_faces = cube;
  no_faces.F.resize(0, 3);
  TriangleMesh nan = cube;
  nan.V(0, 0) = std::numeric_limits<double>::quiet_NaN();
  TriangleMesh zero_area = cube;
  zero_area.V.setZero();
  expect_message(nullptr, &cube, nullptr, "GT");
  expect_message(&empty, nullptr, nullptr, "GT mesh");
  expect_message(&no_faces, nullptr, nullptr, "no faces");
  expect_message(&nan, nullptr, nullptr, "NaN");
  expect_message(&zero_area, nullptr, nullptr, "GT mesh");  // zero extent
  TriangleMesh flat = cube;
  flat.V.col(2).setZero();            // flatten onto z = 0 ...
  flat.F = flat.F.topRows(4).eval();  // ... and keep the two x = +-0.5 sides: segments, zero area
  expect_message(&flat, nullptr, nullptr, "GT mesh");
  expect_message(&cube, &empty, nullptr, "reconstruction");
  expect_message(&cube, &no_faces, nullptr, "reconstruction");
  expect_message(&cube, &nan, nullptr, "reconstruction");
  expect_message(&cube, &zero_area, nullptr, "reconstruction");
  const Points none(0, 3);
  Points bad_pts = Points::Zero(4, 3);
  bad_pts(2, 1) = std::numeric_limits<double>::infinity();
  expect_message(&cube, nullptr, &none, "points");
  expect_message(&cube, nullptr, &bad_pts, "points");
  p.n_samples = 0;
  EXPECT_THROW(run(&cube, &cube, nullptr), InvalidInputError);

  // Sample-level API: empty sets, missing normals, NaN, surface mode without meshes.
  EvalParams q;
  gt::SurfaceSamples ok = gt::sample_surface(cube, 100, 1), no_n = ok, empty_s, nan_s = ok;
  no_n.N.resize(0, 3);
  nan_s.P(5, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(compare_samples(ok, empty_s, q), InvalidInputError);
  EXPECT_THROW(compare_samples(no_n, ok, q), InvalidInputError);
  EXPECT_THROW(compare_samples(ok, nan_s, q), InvalidInputError);
  q.mode = DistanceMode::Surface;
  EXPECT_THROW(compare_samples(ok, ok, q), InvalidInputError);
  EXPECT_THROW(chamfer_f1({}, {1.0}, 0.003), InvalidInputError);
  EXPECT_THROW(edge_samples(ok.P, no_n.N, 0.004, 0.2), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::eval
