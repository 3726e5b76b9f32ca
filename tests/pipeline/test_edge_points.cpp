// Step 5: the closed-form solve of equa:6, the ball bound and the gap filling.
#include "core/errors.h"
#include "core/knn.h"
#include "core/random.h"
#include "pipeline/edge_points.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace rfeps::pipeline {
namespace {

// equa:6 at a corner: three orthogonal planes through the origin pull the point onto it (the
// paper's remark), whatever the source's position within the ball.
TEST(EdgePoints, ExactSolvePullsToACorner) {
  std::vector<Eigen::Vector3d> Pj, Nj;
  for (int j = 0; j < 6; ++j) {
    Pj.emplace_back(0.0, 0.1 + 0.01 * j, 0.2);
    Nj.emplace_back(1, 0, 0);
    Pj.emplace_back(0.1, 0.0, 0.1 + 0.02 * j);
    Nj.emplace_back(0, 1, 0);
    Pj.emplace_back(0.2 - 0.01 * j, 0.1, 0.0);
    Nj.emplace_back(0, 0, 1);
  }
  const Eigen::Vector3d q(0.03, 0.07, 0.02);
  EXPECT_LT(solve_edge_point(q, Pj, Nj, 0.01).norm(), 1e-3);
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

// Gap filling (EdgePointsParams::fill_gap_length) on the edge x-axis of two grid-sampled faces
// (z = 0, y >= 0, normal +z; y = 0, z > 0, normal +y), spacing h: edge points every h/2 on the
// axis except in a gap.
struct GapFixture {
  double h = 0.01;
  Points P, N;
  Neighbourhoods nb;
  // Faces over x in [0, 40h), leaving out x in (cut_lo, cut_hi) (no surface there when cut_lo < cut_hi).
  GapFixture(double cut_lo, double cut_hi) {
    std::vector<Eigen::Vector3d> p, n;
    for (int i = 0; i < 40; ++i) {
      const double x = i * h;
      if (x > cut_lo && x < cut_hi) continue;
      for (int j = 0; j <= 5; ++j) {
        p.emplace_back(x, j * h, 0.0);
        n.emplace_back(0, 0, 1);
        if (j > 0) {
          p.emplace_back(x, 0.0, j * h);
          n.emplace_back(0, 1, 0);
        }
      }
    }
    P.resize(static_cast<Eigen::Index>(p.size()), 3);
    N.resize(P.rows(), 3);
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      P.row(i) = p[static_cast<std::size_t>(i)].transpose();
      N.row(i) = n[static_cast<std::size_t>(i)].transpose();
    }
    nb = KdTree(P).radius_all(2 * h, true);
  }
  // Edge points every h/2 on [2h, 38h], none in (gap_lo, gap_hi); each with the nearest face point as source.
  EdgePointsResult edge_points(double gap_lo, double gap_hi) const {
    std::vector<double> xs;
    for (int k = 4; k <= 76; ++k)
      if (k * h / 2 <= gap_lo || k * h / 2 >= gap_hi) xs.push_back(k * h / 2);
    EdgePointsResult ep;
    ep.P.resize(static_cast<Eigen::Index>(xs.size()), 3);
    ep.N.resize(ep.P.rows(), 3);
    const KdTree tree(P);
    std::vector<int> idx;
    std::vector<double> d2;
    for (std::size_t t = 0; t < xs.size(); ++t) {
      ep.P.row(static_cast<Eigen::Index>(t)) << xs[t], 0, 0;
      tree.knn(ep.P.row(static_cast<Eigen::Index>(t)).transpose(), 1, idx, d2);
      ep.source.push_back(idx[0]);
      ep.N.row(static_cast<Eigen::Index>(t)) = N.row(idx[0]);
    }
    return ep;
  }
};

// Gap filling at a cube corner: the faces z = 0,
// y = 0 and x = 0 grid-sampled (spacing h) in the positive octant, the x-axis edge 40 h long.
TEST(EdgePoints, GapFillingInsertsPointsOnTheLineOnlyWhereTheSurfaceIs) {
  EdgePointsParams p;
  p.fill_gap_length = 12;  // units of delta = h
  const GapFixture full(1, 0);  // the whole surface
  const double h = full.h;
  // A 6h gap between x = 10h and 16h: ceil(6 / 1.4) - 1 = 4 points, 1.2 h apart, on the axis.
  EdgePointsResult ep = full.edge_points(10 * h, 16 * h);
  const Eigen::Index before = ep.P.rows();
  fill_edge_gaps(ep, full.P, full.N, full.nb, h, 2 * h, p);
  ASSERT_EQ(ep.filled, 4u);
  ASSERT_EQ(ep.P.rows(), before + 4);
  ASSERT_EQ(ep.source.size(), static_cast<std::size_t>(before + 4));
  std::vector<double> xs;
  for (Eigen::Index t = before; t < ep.P.rows(); ++t) {
    EXPECT_LT(std::hypot(ep.P(t, 1), ep.P(t, 2)), 1e-12);
    EXPECT_NEAR(ep.N.row(t).norm(), 1.0, 1e-12);
    xs.push_back(ep.P(t, 0));
  }
  std::sort(xs.begin(), xs.end());
  for (std::size_t k = 0; k < xs.size(); ++k) EXPECT_NEAR(xs[k], (10.0 + 1.2 * static_cast<double>(k + 1)) * h, 1e-12);
  EXPECT_EQ(kFillSpacing, 1.4);
  // The default length (10 delta) holds the same gap.
  EXPECT_EQ(EdgePointsParams().fill_gap_length, 10.0);
  EdgePointsResult def = full.edge_points(10 * h, 16 * h);
  fill_edge_gaps(def, full.P, full.N, full.nb, h, 2 * h, EdgePointsParams());
  EXPECT_EQ(def.filled, 4u);
  // A gap of at most 2 kFillSpacing (2.5 h < 2.8 h) is left as it is.
  EdgePointsResult short_gap = full.edge_points(10 * h, 12.5 * h);
  fill_edge_gaps(short_gap, full.P, full.N, full.nb, h, 2 * h, EdgePointsParams());
  EXPECT_EQ(short_gap.filled, 0u);
  // Off (the paper): nothing inserted.
  EdgePointsParams paper;
  paper.fill_gap_length = 0;
  EdgePointsResult off = full.edge_points(10 * h, 16 * h);
  fill_edge_gaps(off, full.P, full.N, full.nb, h, 2 * h, paper);
  EXPECT_EQ(off.filled, 0u);
  EXPECT_EQ(off.P.rows(), before);
  // A gap longer than fill_gap_length stays.
  EdgePointsResult longer = full.edge_points(10 * h, 23 * h);
  fill_edge_gaps(longer, full.P, full.N, full.nb, h, 2 * h, p);
  EXPECT_EQ(longer.filled, 0u);
  // Two edge points 6 h apart and 0.3 h off the edge, off the planes of their sources' neighbours
  // (RMS residual ~0.2 h, against a median of 0 over the on-line points at 30-38 h, farther than
  // fill_gap_length, and a floor of 0.05 h): untrusted (kFillResidualFactor), so neither starts a
  // link and the gap stays; the same two points on the edge are trusted and the gap gets 4 points.
  for (const double off_line : {0.3, 0.0}) {
    EdgePointsResult ep2 = full.edge_points(0, 30 * h);  // on the axis over [30 h, 38 h]
    const Eigen::Index k0 = ep2.P.rows();
    ep2.P.conservativeResize(k0 + 2, 3);
    ep2.N.conservativeResize(k0 + 2, 3);
    const KdTree tree(full.P);
    std::vector<int> idx;
    std::vector<double> d2;
    for (int e2 = 0; e2 < 2; ++e2) {
      ep2.P.row(k0 + e2) << (10 + 6 * e2) * h, off_line * h, 0;
      tree.knn(Eigen::Vector3d((10 + 6 * e2) * h, 0, 0), 1, idx, d2);
      ep2.source.push_back(idx[0]);
      ep2.N.row(k0 + e2) = full.N.row(idx[0]);
    }
    fill_edge_gaps(ep2, full.P, full.N, full.nb, h, 2 * h, p);
    EXPECT_EQ(ep2.filled, off_line > 0 ? 0u : 4u) << off_line;
  }
  // No surface within r of the gap's middle (a groove across the edge): nothing inserted.
  const GapFixture groove(8.5 * h, 17.5 * h);
  EdgePointsResult g = groove.edge_points(8 * h, 18 * h);
  fill_edge_gaps(g, groove.P, groove.N, groove.nb, h, 2 * h, p);
  EXPECT_EQ(g.filled, 0u);
  // Invalid parameters.
  EdgePointsParams bad = p;
  bad.fill_gap_length = -1;
  EXPECT_THROW(fill_edge_gaps(ep, full.P, full.N, full.nb, h, 2 * h, bad), InvalidInputError);
  bad = p;
  bad.max_shift = -1;
  EXPECT_THROW(bad.validate(), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::pipeline
