#include "eval/closest_point.h"

#include "core/errors.h"
#include "fixtures.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>

namespace rfeps::eval {
namespace {

TEST(ClosestPointOnTriangle, VoronoiRegions) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Eigen::Vector3d bary;
  // Face interior: straight down.
  EXPECT_TRUE(closest_point_on_triangle({0.2, 0.3, 0.7}, a, b, c, bary).isApprox(Eigen::Vector3d(0.2, 0.3, 0)));
  EXPECT_TRUE(bary.isApprox(Eigen::Vector3d(0.5, 0.2, 0.3)));
  // Vertex regions.
  EXPECT_EQ(closest_point_on_triangle({-1, -1, 0.5}, a, b, c, bary), a);
  EXPECT_EQ(bary, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(closest_point_on_triangle({2, -0.5, 0}, a, b, c, bary), b);
  EXPECT_EQ(closest_point_on_triangle({-0.5, 3, 0}, a, b, c, bary), c);
  EXPECT_EQ(bary, Eigen::Vector3d(0, 0, 1));
  // Edge regions.
  EXPECT_TRUE(closest_point_on_triangle({0.4, -2, 1}, a, b, c, bary).isApprox(Eigen::Vector3d(0.4, 0, 0)));
  EXPECT_TRUE(bary.isApprox(Eigen::Vector3d(0.6, 0.4, 0)));
  EXPECT_TRUE(closest_point_on_triangle({1, 1, 0}, a, b, c, bary).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  EXPECT_TRUE(bary.isApprox(Eigen::Vector3d(0, 0.5, 0.5)));
  // Degenerate (collinear) triangle: the closest point of the segment it spans.
  const Eigen::Vector3d p = closest_point_on_triangle({0.5, 1, 0}, a, b, Eigen::Vector3d(2, 0, 0), bary);
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_NEAR(bary.sum(), 1.0, 1e-15);
}

// Embree (float BVH, double refinement) agrees with the O(#F) brute force on random meshes.
TEST(ClosestPointIndex, MatchesBruteForceOnRandomSoups) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TriangleMesh m = test::random_soup(300, seed);
    const ClosestPointIndex idx(m);
    SplitMix64 rng(seed + 100);
    Points Q(2000, 3);
    for (Eigen::Index i = 0; i < Q.rows(); ++i)
      Q.row(i) << 2 * rng.uniform() - 0.5, 2 * rng.uniform() - 0.5, 2 * rng.uniform() - 0.5;
    const ClosestPoints cp = idx.query_all(Q);
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      const ClosestPoint ref = closest_point_brute_force(m, Q.row(i).transpose());
      const auto s = static_cast<std::size_t>(i);
      ASSERT_NEAR(cp.distance[s], ref.distance, 1e-14) << "query " << i;
      // The returned point is on the returned face, at the returned distance.
      const Eigen::Vector3d on = cp.bary(i, 0) * m.V.row(m.F(cp.face[s], 0)).transpose() +
                                 cp.bary(i, 1) * m.V.row(m.F(cp.face[s], 1)).transpose() +
                                 cp.bary(i, 2) * m.V.row(m.F(cp.face[s], 2)).transpose();
      ASSERT_LT((on - cp.point.row(i).transpose()).norm(), 1e-12);
      ASSERT_NEAR((Q.row(i) - cp.point.row(i)).norm(), cp.distance[s], 1e-14);
      ASSERT_NEAR(cp.bary.row(i).sum(), 1.0, 1e-12);
      ASSERT_GE(cp.bary.row(i).minCoeff(), -1e-12);
    }
  }
}

// Far from the origin the float BVH is coarse (ulp ~ 6e-5 at 1000); the answers stay exact.
TEST(ClosestPointIndex, ExactFarFromTheOrigin) {
  TriangleMesh m = test::random_soup(200, 9);
  m.V.array() *= 0.01;
  m.V.rowwise() += Eigen::RowVector3d(1000, -1000, 1000);
  const ClosestPointIndex idx(m);
  SplitMix64 rng(10);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d q = Eigen::Vector3d(1000, -1000, 1000) +
                              0.02 * Eigen::Vector3d(rng.uniform() - 0.25, rng.uniform() - 0.25, rng.uniform() - 0.25);
    const ClosestPoint a = idx.query(q);
    const ClosestPoint b = closest_point_brute_force(m, q);
    ASSERT_NEAR(a.distance, b.distance, 1e-12) << i;
  }
}

TEST(ClosestPointIndex, CubeDistancesAreAnalytic) {
  const TriangleMesh cube = test::make_cube(1.0, 3);
  const ClosestPointIndex idx(cube);
  // Outside a face, outside an edge, outside a corner, inside.
  EXPECT_NEAR(idx.query({0.8, 0.1, -0.2}).distance, 0.3, 1e-15);
  EXPECT_NEAR(idx.query({0.8, 0.9, 0.0}).distance, std::hypot(0.3, 0.4), 1e-15);
  EXPECT_NEAR(idx.query({0.6, 0.6, -0.6}).distance, std::sqrt(3 * 0.01), 1e-15);
  EXPECT_NEAR(idx.query({0.1, 0.2, 0.45}).distance, 0.05, 1e-15);
  const ClosestPoint c = idx.query({0.1, 0.2, 0.9});
  EXPECT_TRUE(c.point.isApprox(Eigen::Vector3d(0.1, 0.2, 0.5)));
  EXPECT_TRUE(idx.face_normals().row(c.face).isApprox(Eigen::RowVector3d(0, 0, 1)));
}

// On a crease the closest point belongs to several faces; a reference normal picks the
// best-aligned one whatever the face order, and the distance stays the exact minimum.
TEST(ClosestPointIndex, ReferenceNormalBreaksTiesOnCreases) {
  TriangleMesh cube = test::make_cube(1.0, 2);
  const Eigen::Vector3d q(0.6, 0.6, 0.1), nx(1, 0, 0), ny(0, -1, 0);
  for (int flip = 0; flip < 2; ++flip) {
    const ClosestPointIndex idx(cube);
    const ClosestPoint a = idx.query(q, &nx), b = idx.query(q, &ny);
    EXPECT_NEAR(a.distance, std::hypot(0.1, 0.1), 1e-15);
    EXPECT_EQ(a.distance, b.distance);
    EXPECT_TRUE(idx.face_normals().row(a.face).isApprox(Eigen::RowVector3d(1, 0, 0))) << flip;
    EXPECT_TRUE(idx.face_normals().row(b.face).isApprox(Eigen::RowVector3d(0, 1, 0))) << flip;
    // No tie: the strictly closer face wins whatever the normal.
    const ClosestPoint c = idx.query({0.6, 0.45, 0.1}, &ny);
    EXPECT_NEAR(c.distance, 0.1, 1e-15);
    EXPECT_TRUE(idx.face_normals().row(c.face).isApprox(Eigen::RowVector3d(1, 0, 0)));
    cube.F = cube.F.colwise().reverse().eval();  // reverse the face order and try again
  }
  // Normals are checked against the queries.
  const ClosestPointIndex idx(cube);
  const Points Q = Points::Zero(4, 3), N = Points::Zero(3, 3);
  EXPECT_THROW(idx.query_all(Q, &N), InvalidInputError);
}

TEST(ClosestPointIndex, ResultsIndependentOfThreadCount) {
  const TriangleMesh m = test::random_soup(500, 4);
  const ClosestPointIndex idx(m);
  SplitMix64 rng(5);
  Points Q(5000, 3);
  for (Eigen::Index i = 0; i < Q.rows(); ++i) Q.row(i) << rng.uniform(), rng.uniform(), rng.uniform();
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const ClosestPoints a = idx.query_all(Q);
  omp_set_num_threads(2);
  const ClosestPoints b = idx.query_all(Q);
  omp_set_num_threads(saved);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.face, b.face);
  EXPECT_EQ(idx.distances(Q), a.distance);
}

TEST(ClosestPointIndex, ErrorPaths) {
  TriangleMesh empty;
  EXPECT_THROW(ClosestPointIndex idx(empty), InvalidInputError);
  TriangleMesh no_faces = test::make_cube(1.0);
  no_faces.F.resize(0, 3);
  EXPECT_THROW(ClosestPointIndex idx(no_faces), InvalidInputError);
  TriangleMesh nan = test::make_cube(1.0);
  nan.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ClosestPointIndex idx(nan), InvalidInputError);
  TriangleMesh bad_index = test::make_cube(1.0);
  bad_index.F(2, 2) = 8;
  EXPECT_THROW(ClosestPointIndex idx(bad_index), InvalidInputError);
  const ClosestPointIndex idx(test::make_cube(1.0));
  EXPECT_THROW(idx.query({0, std::numeric_limits<double>::infinity(), 0}), InvalidInputError);
  Points Q = Points::Zero(3, 3);
  Q(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(idx.query_all(Q), InvalidInputError);
  EXPECT_THROW(idx.distances(Q), InvalidInputError);
  try {
    ClosestPointIndex bad(empty, "reconstruction");
    FAIL();
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("reconstruction"), std::string::npos);
  }
}

}  // namespace
}  // namespace rfeps::eval
