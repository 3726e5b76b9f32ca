// Step 2: the exact alternating solver of eq:edge_zone against a generic bound-constrained
// solver, analytic neighbourhoods, and the three situations.
#include "core/errors.h"
#include "core/random.h"
#include "pipeline/edge_zone.h"

#include <LBFGSB.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rfeps::pipeline {
namespace {

Eigen::Vector3d random_unit(SplitMix64& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

// Generic solver: L-BFGS-B over (lambda in [0,1]^k, m1, m2 in R^3) with n_d = m_d/|m_d| and the
// equality sum lambda = k/2 as a quadratic penalty; the result is then projected onto the
// feasible set and its targets re-optimized, and the exact objective is returned.
double generic_solve(const std::vector<Eigen::Vector3d>& n, const std::vector<double>& w, const TwoTargetFit& start) {
  const int k = static_cast<int>(n.size());
  const double half = 0.5 * k, penalty = 1e3 * *std::max_element(w.begin(), w.end());
  auto f = [&](const Eigen::VectorXd& y, Eigen::VectorXd& g) {
    const Eigen::Vector3d m1 = y.segment<3>(k), m2 = y.segment<3>(k + 3);
    const double l1 = m1.norm(), l2 = m2.norm();
    const Eigen::Vector3d t1 = m1 / l1, t2 = m2 / l2;
    double val = 0, sum = 0;
    Eigen::Vector3d g1 = Eigen::Vector3d::Zero(), g2 = Eigen::Vector3d::Zero();
    g.setZero(y.size());
    for (int j = 0; j < k; ++j) {
      const double r1 = (n[j] - t1).squaredNorm(), r2 = (n[j] - t2).squaredNorm();
      val += w[j] * (y(j) * r1 + (1 - y(j)) * r2);
      g(j) = w[j] * (r1 - r2);
      g1 += -2 * w[j] * y(j) * (n[j] - t1);
      g2 += -2 * w[j] * (1 - y(j)) * (n[j] - t2);
      sum += y(j);
    }
    val += penalty * (sum - half) * (sum - half);
    for (int j = 0; j < k; ++j) g(j) += 2 * penalty * (sum - half);
    g.segment<3>(k) = (Eigen::Matrix3d::Identity() - t1 * t1.transpose()) * g1 / l1;
    g.segment<3>(k + 3) = (Eigen::Matrix3d::Identity() - t2 * t2.transpose()) * g2 / l2;
    return val;
  };
  Eigen::VectorXd y(k + 6), lb(k + 6), ub(k + 6);
  for (int j = 0; j < k; ++j) {
    y(j) = 0.5;
    lb(j) = 0;
    ub(j) = 1;
  }
  y.segment<3>(k) = start.n1;
  y.segment<3>(k + 3) = start.n2;
  lb.tail<6>().setConstant(-1e10);
  ub.tail<6>().setConstant(1e10);
  LBFGSpp::LBFGSBParam<double> p;
  p.max_iterations = 500;
  p.epsilon = 1e-10;
  LBFGSpp::LBFGSBSolver<double> solver(p);
  double fx = 0;
  try {
    solver.minimize(f, y, fx, lb, ub);
  } catch (const std::exception&) {
    // keep the last iterate
  }
  // Project lambda onto {0 <= lambda <= 1, sum = k/2} (bisection on a shift).
  std::vector<double> lam(static_cast<std::size_t>(k));
  double lo = -2, hi = 2;
  for (int it = 0; it < 200; ++it) {
    const double tau = 0.5 * (lo + hi);
    double s = 0;
    for (int j = 0; j < k; ++j) s += std::clamp(y(j) - tau, 0.0, 1.0);
    (s > half ? lo : hi) = tau;
  }
  for (int j = 0; j < k; ++j) lam[static_cast<std::size_t>(j)] = std::clamp(y(j) - 0.5 * (lo + hi), 0.0, 1.0);
  Eigen::Vector3d m1 = Eigen::Vector3d::Zero(), m2 = Eigen::Vector3d::Zero();
  for (int j = 0; j < k; ++j) {
    m1 += w[j] * lam[j] * n[j];
    m2 += w[j] * (1 - lam[j]) * n[j];
  }
  return two_target_objective(n, w, lam, m1.normalized(), m2.normalized());
}

TEST(EdgeZone, ExactSolverIsNoWorseThanGenericBoundConstrainedSolver) {
  SplitMix64 rng(42);
  int strictly_better = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int k = 8 + static_cast<int>(rng() % 25);
    const Eigen::Vector3d a = random_unit(rng), b = random_unit(rng), c = random_unit(rng);
    const double spread = 0.05 + 0.3 * rng.uniform();
    std::vector<Eigen::Vector3d> n;
    std::vector<double> w;
    for (int j = 0; j < k; ++j) {
      const double u = rng.uniform();
      const Eigen::Vector3d base = u < 0.45 ? a : (u < 0.9 ? b : c);
      n.push_back((base + spread * random_unit(rng)).normalized());
      w.push_back(5000 + 5000 * rng.uniform());
    }
    const TwoTargetFit fit = fit_two_targets(n, w, 100);
    double s = 0;
    for (double l : fit.lambda) {
      ASSERT_GE(l, 0.0);
      ASSERT_LE(l, 1.0);
      s += l;
    }
    ASSERT_NEAR(s, 0.5 * k, 1e-12);
    ASSERT_NEAR(fit.n1.norm(), 1.0, 1e-12);
    ASSERT_NEAR(fit.objective, two_target_objective(n, w, fit.lambda, fit.n1, fit.n2), 1e-9 * fit.objective + 1e-12);
    const double generic = generic_solve(n, w, fit);
    EXPECT_LE(fit.objective, generic * (1 + 1e-9) + 1e-9) << "trial " << trial;
    strictly_better += fit.objective < generic * (1 - 1e-6);
  }
  // Report-only information: the generic solver often stalls above the exact block optimum.
  RecordProperty("exact_strictly_better", strictly_better);
}

TEST(EdgeZone, BalancedTwoClusterEdgeHasZeroCostAndTheDihedralAngle) {
  const Eigen::Vector3d a(0, 0, 1), b(1, 0, 0);
  std::vector<Eigen::Vector3d> n;
  std::vector<double> w;
  for (int j = 0; j < 10; ++j) {
    n.push_back(j % 2 ? a : b);
    w.push_back(1.0 + j);
  }
  const TwoTargetFit fit = fit_two_targets(n, w, 50);
  EXPECT_NEAR(fit.objective, 0.0, 1e-12);
  EXPECT_NEAR(fit.angle_deg, 90.0, 1e-9);
}

TEST(EdgeZone, FlatNeighbourhoodHasZeroAngle) {
  std::vector<Eigen::Vector3d> n(12, Eigen::Vector3d(0, 1, 0));
  std::vector<double> w(12, 1.0);
  const TwoTargetFit fit = fit_two_targets(n, w, 50);
  EXPECT_NEAR(fit.angle_deg, 0.0, 1e-6);
  EXPECT_NEAR(fit.objective, 0.0, 1e-12);
}

// Three separate neighbourhoods of k points each (group c at x = 10 c), every point's ball its
// whole group; normal(c, j) gives the normal of point j of group c.
struct ThreeGroups {
  Points P, N;
  Neighbourhoods nb;
  template <class Fn>
  ThreeGroups(int k, Fn&& normal) : P(3 * k, 3), N(3 * k, 3) {
    nb.offset = {0};
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j < k; ++j) {
        const Eigen::Index i = c * k + j;
        P.row(i) << c * 10.0 + 0.001 * j, 0, 0;
        N.row(i) = normal(c, j);
      }
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j < k; ++j) {
        for (int t = 0; t < k; ++t) {
          nb.index.push_back(c * k + (j + t) % k);
          nb.dist2.push_back(0);
        }
        nb.offset.push_back(nb.index.size());
      }
  }
};

TEST(EdgeZone, ThreeSituations) {
  // 4 points: p0 flat, p1 an edge (two tight clusters), p2 a "thin tube" (normals around a circle).
  const int k = 24;
  const ThreeGroups g(k, [&](int c, int j) -> Eigen::RowVector3d {
    const double phi = 2 * M_PI * j / k;
    if (c == 0) return {0, 0, 1};
    if (c == 1) return j % 2 ? Eigen::RowVector3d(0, 0, 1) : Eigen::RowVector3d(0, 1, 0);
    return {std::cos(phi), std::sin(phi), 0};
  });
  const Points& P = g.P;
  const Points& N = g.N;
  const Neighbourhoods& nb = g.nb;
  EdgeZoneParams p;
  const EdgeZoneResult r = edge_zone(P, N, nb, p);
  EXPECT_EQ(r.in_zone[0], 0);
  EXPECT_LT(r.angle_deg[0], 1e-6);
  EXPECT_EQ(r.in_zone[k], 1);
  EXPECT_NEAR(r.angle_deg[k], 90, 1e-6);
  EXPECT_LT(r.cost[k], 1e-12);
  EXPECT_EQ(r.in_zone[2 * k], 0);  // situation 3: angle large, cost large
  EXPECT_GT(r.angle_deg[2 * k], 30);
  EXPECT_GT(r.cost[2 * k], 0.25);
  // The tube's two targets (the means of two half circles) are opposite: their planes never meet
  // (faces_meet, the default), so it is counted with the sheets; the paper's rule calls it thin.
  EXPECT_EQ(r.thin + r.sheets, static_cast<std::size_t>(k));
  EdgeZoneParams paper_rule;
  paper_rule.faces_meet = false;
  const EdgeZoneResult pr = edge_zone(P, N, nb, paper_rule);
  EXPECT_EQ(pr.thin, static_cast<std::size_t>(k));
  EXPECT_EQ(pr.sheets, 0u);
  EXPECT_EQ(pr.in_zone, r.in_zone);
  // The k-means variant sees the same edge.
  p.method = EdgeZoneMethod::KMeans;
  const EdgeZoneResult km = edge_zone(P, N, nb, p);
  EXPECT_EQ(km.in_zone[k], 1);
  EXPECT_EQ(km.in_zone[0], 0);
  // The raw sum cost (weights ~1e4) rejects the edge as "thin".
  p.method = EdgeZoneMethod::Transport;
  p.cost = EdgeZoneCost::Sum;
  const EdgeZoneResult sum = edge_zone(P, N, nb, p);
  EXPECT_EQ(sum.in_zone[k], 1);  // cost exactly 0 there
  EXPECT_GT(sum.cost[2 * k], r.cost[2 * k]);
}

// corner_targets (our deviation): three orthogonal normal groups in equal parts, a cube corner's
// ball. Two targets leave a third unexplained (Cost > 0.25): the paper's situation 3 calls it
// off-edge; the corner rule admits it (3-target Cost 0, targets 90 degrees apart). It rejects a
// thin sheet's nearly opposite sides with an edge (+z, -z, +x: two targets 180 degrees apart) and
// a thin tube (normals round a circle: 3-target Cost ~0.3).
// faces_meet (our deviation): a ball holding the two sheets of a thin wall (z = 0 facing +z and
// z = 1.5 facing -z, 2 x 50 points on a 0.3-spaced grid) is explained by two opposite targets at
// no cost, the paper's situation 2; their planes never meet, so it is not an edge. Two faces that
// meet at 90 degrees, or at 15 degrees (a thin crease), inside the ball stay in the zone.
TEST(EdgeZone, FacesThatDoNotMeetInTheBallAreSheets) {
  auto ball = [](const std::vector<Eigen::Vector3d>& pos, const std::vector<Eigen::Vector3d>& nor) {
    ThreeGroups g(static_cast<int>(pos.size()), [&](int, int j) -> Eigen::RowVector3d { return nor[static_cast<std::size_t>(j)].transpose(); });
    for (int c = 0; c < 3; ++c)
      for (std::size_t j = 0; j < pos.size(); ++j)
        g.P.row(static_cast<Eigen::Index>(c * pos.size() + j)) = (pos[j] + Eigen::Vector3d(10.0 * c, 0, 0)).transpose();
    return g;
  };
  std::vector<Eigen::Vector3d> pos, nor;
  auto face = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& n) {
    for (int a = -2; a <= 2; ++a)
      for (int b = -4; b <= 5; ++b) {
        pos.push_back(o + 0.3 * a * u + 0.3 * b * v);
        nor.push_back(n);
      }
  };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  face(Eigen::Vector3d::Zero(), X, Y, Z);
  face(1.5 * Z, X, Y, -Z);
  const ThreeGroups wall = ball(pos, nor);
  EdgeZoneParams ours, paper;
  paper.faces_meet = false;
  const EdgeZoneResult a = edge_zone(wall.P, wall.N, wall.nb, ours), b = edge_zone(wall.P, wall.N, wall.nb, paper);
  EXPECT_NEAR(a.angle_deg[0], 180.0, 1e-6);
  EXPECT_EQ(a.count, 0u);
  EXPECT_EQ(a.sheets, wall.P.rows() + 0u);
  EXPECT_EQ(b.count, wall.P.rows() + 0u);  // the paper: all in the zone
  EXPECT_EQ(b.sheets, 0u);
  // Two faces meeting along the y axis: at 90 degrees (z = 0 facing +z and x = 0 facing +x), and
  // at 15 degrees (the second face tilted 15 degrees from the first, facing away from it).
  for (const double deg : {90.0, 15.0}) {
    pos.clear();
    nor.clear();
    const double t = deg * M_PI / 180;
    const Eigen::Vector3d u(std::cos(t), 0, std::sin(t)), n2(std::sin(t), 0, -std::cos(t));
    for (int a = 1; a <= 5; ++a)
      for (int b = -4; b <= 5; ++b) {
        pos.push_back(0.3 * a * X + 0.3 * b * Y);
        nor.push_back(Z);
        pos.push_back(0.3 * a * u + 0.3 * b * Y);
        nor.push_back(n2);
      }
    const ThreeGroups edge = ball(pos, nor);
    const EdgeZoneResult e = edge_zone(edge.P, edge.N, edge.nb, ours);
    EXPECT_EQ(e.sheets, 0u) << deg;
    EXPECT_EQ(e.count, edge.P.rows() + 0u) << deg;
    EXPECT_NEAR(e.angle_deg[0], 180.0 - deg, 1e-6) << deg;
  }
}

TEST(EdgeZone, CornerTargetsAdmitCornersButNotSheetsOrTubes) {
  const int k = 24;
  const Eigen::RowVector3d axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const Eigen::RowVector3d sheet[3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}};
  const ThreeGroups g(k, [&](int c, int j) -> Eigen::RowVector3d {
    const double phi = 2 * M_PI * j / k;
    if (c == 0) return axes[j % 3];
    if (c == 1) return sheet[j % 3];
    return {std::cos(phi), std::sin(phi), 0};
  });
  const Points& P = g.P;
  const Points& N = g.N;
  const Neighbourhoods& nb = g.nb;
  EdgeZoneParams paper;
  paper.corner_targets = false;
  paper.faces_meet = false;
  const EdgeZoneResult a = edge_zone(P, N, nb, paper);
  EXPECT_GT(a.angle_deg[0], 30);
  EXPECT_GT(a.cost[0], 0.25);  // situation 3
  EXPECT_EQ(a.in_zone[0], 0);
  EXPECT_EQ(a.thin, static_cast<std::size_t>(3 * k));
  EXPECT_EQ(a.corner, 0u);
  const EdgeZoneParams ours;
  EXPECT_TRUE(ours.corner_targets);  // the default
  const EdgeZoneResult b = edge_zone(P, N, nb, ours);
  for (int j = 0; j < k; ++j) {
    EXPECT_EQ(b.in_zone[static_cast<std::size_t>(j)], 1) << j;
    EXPECT_EQ(b.in_zone[static_cast<std::size_t>(k + j)], 0) << j;
    EXPECT_EQ(b.in_zone[static_cast<std::size_t>(2 * k + j)], 0) << j;
  }
  EXPECT_EQ(b.corner, static_cast<std::size_t>(k));
  EXPECT_EQ(b.count, static_cast<std::size_t>(k));
  EXPECT_EQ(b.thin + b.sheets, static_cast<std::size_t>(2 * k));
  EXPECT_EQ(b.cost[0], a.cost[0]);  // Cost and Angle stay the two-target ones
  // A corner whose targets must lie more than 100 degrees apart is none.
  EdgeZoneParams wide;
  wide.angle_deg = 100;
  EXPECT_EQ(edge_zone(P, N, nb, wide).corner, 0u);
}

TEST(EdgeZone, InvalidParametersThrow) {
  EdgeZoneParams p;
  p.epsilon = 0;
  EXPECT_THROW(p.validate(), InvalidInputError);
  p = EdgeZoneParams();
  p.angle_deg = 180;
  EXPECT_THROW(p.validate(), InvalidInputError);
  p = EdgeZoneParams();
  p.cost_threshold = -0.1;
  EXPECT_THROW(p.validate(), InvalidInputError);
  p = EdgeZoneParams();
  p.angle_deg = 150;  // no corner could have its three targets between 150 and 150 degrees apart
  EXPECT_THROW(p.validate(), InvalidInputError);
  Points P(2, 3), N(3, 3);
  Neighbourhoods nb;
  EXPECT_THROW(edge_zone(P, N, nb, EdgeZoneParams()), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::pipeline
