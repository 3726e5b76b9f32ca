// Steps 3, 4, 5 and the normal perturbations.
#include "core/errors.h"
#include "core/random.h"
#include "pipeline/edge_points.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/normal_regularization.h"
#include "pipeline/perturb_normals.h"
#include "pipeline/refine_points.h"
#include "tests/pipeline/analytic_shapes.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>

namespace rfeps::pipeline {
namespace {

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

TEST(EdgePoints, ClosedFormMatchesADenseSolveAndFindsTheEdgeLine) {
  SplitMix64 rng(4);
  std::vector<Eigen::Vector3d> Pj, Nj;
  for (int j = 0; j < 20; ++j) {
    Pj.emplace_back(rng.uniform(), rng.uniform(), rng.uniform());
    Nj.push_back(Eigen::Vector3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5).normalized());
  }
  const Eigen::Vector3d p(0.3, 0.2, 0.1);
  Eigen::Matrix3d A = 0.01 * Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = 0.01 * p;
  for (int j = 0; j < 20; ++j) {
    A += Nj[j] * Nj[j].transpose();
    b += Nj[j] * Nj[j].dot(Pj[j]);
  }
  const Eigen::Vector3d dense = A.ldlt().solve(b);
  EXPECT_LT((solve_edge_point(p, Pj, Nj, 0.01) - dense).norm(), 1e-12);

  // Two exact planes x = 0 (normal +x) and z = 0 (normal +z): z lies on the line x = z = 0 up to
  // the mu pull, and keeps p's y coordinate.
  Pj.clear();
  Nj.clear();
  for (int j = 0; j < 8; ++j) {
    Pj.emplace_back(0.0, 0.1 * j, -0.2 - 0.01 * j);
    Nj.emplace_back(1, 0, 0);
    Pj.emplace_back(0.2 + 0.01 * j, 0.1 * j, 0.0);
    Nj.emplace_back(0, 0, 1);
  }
  const Eigen::Vector3d q(0.03, 0.37, 0.02);
  const Eigen::Vector3d z = solve_edge_point(q, Pj, Nj, 0.01);
  EXPECT_NEAR(z.y(), 0.37, 1e-12);
  // Along each normal: (8 + mu) z_x = mu q_x.
  EXPECT_NEAR(z.x(), 0.01 * 0.03 / 8.01, 1e-12);
  EXPECT_NEAR(z.z(), 0.01 * 0.02 / 8.01, 1e-12);
  EXPECT_THROW(solve_edge_point(q, Pj, Nj, 0.0), InvalidInputError);
  EdgePointsParams ep;
  ep.mu = -1;
  EXPECT_THROW(ep.validate(), InvalidInputError);
  ep = EdgePointsParams();
  ep.min_other_side = -1;
  EXPECT_THROW(ep.validate(), InvalidInputError);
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
