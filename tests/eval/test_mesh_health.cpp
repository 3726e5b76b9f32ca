#include "eval/mesh_health.h"

#include "core/errors.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <limits>

namespace rfeps::eval {
namespace {

TEST(MeshHealth, ClosedCube) {
  const TriangleMesh cube = test::make_cube(1.0, 3);
  const MeshHealth h = mesh_health(cube);
  EXPECT_EQ(h.n_vertices, std::size_t(6 * 9 + 2));
  EXPECT_EQ(h.n_faces, std::size_t(108));
  EXPECT_EQ(h.n_edges, std::size_t(162));  // 3F / 2
  EXPECT_EQ(h.n_boundary_edges, 0u);
  EXPECT_EQ(h.n_nonmanifold_edges, 0u);
  EXPECT_EQ(h.n_nonmanifold_vertices, 0u);
  EXPECT_EQ(h.n_components, 1u);
  EXPECT_EQ(h.euler_characteristic, 2);
  EXPECT_TRUE(h.closed);
  EXPECT_TRUE(h.manifold);
  EXPECT_TRUE(h.consistently_oriented);
  ASSERT_TRUE(h.genus);
  EXPECT_EQ(*h.genus, 0);
  EXPECT_EQ(h.n_degenerate_faces, 0u);
  EXPECT_FALSE(h.self_intersections_checked);
  EXPECT_FALSE(h.n_self_intersecting_pairs);
}

TEST(MeshHealth, CubeWithOneFaceRemovedHasBoundary) {
  TriangleMesh m = test::make_cube(1.0, 1);
  TriangleMesh open = m;
  open.F = m.F.bottomRows(11);  // drop triangle 0: its three edges become boundary edges
  const MeshHealth h = mesh_health(open);
  EXPECT_EQ(h.n_boundary_edges, 3u);
  EXPECT_FALSE(h.closed);
  EXPECT_TRUE(h.manifold);
  EXPECT_TRUE(h.consistently_oriented);
  EXPECT_FALSE(h.genus);
  EXPECT_EQ(h.euler_characteristic, 1);  // a disk
  // Removing a whole square side (two triangles) leaves a square hole of 4 boundary edges.
  open.F = m.F.bottomRows(10);
  EXPECT_EQ(mesh_health(open).n_boundary_edges, 4u);
}

TEST(MeshHealth, TwoDisjointCubesAreTwoComponents) {
  const TriangleMesh m = test::merge(test::make_cube(1.0, 2), test::make_cube(1.0, 1, Eigen::Vector3d(3, 0, 0)));
  const MeshHealth h = mesh_health(m);
  EXPECT_EQ(h.n_components, 2u);
  EXPECT_EQ(h.euler_characteristic, 4);
  ASSERT_TRUE(h.genus);
  EXPECT_EQ(*h.genus, 0);
}

TEST(MeshHealth, FlippedFaceIsNotConsistentlyOriented) {
  TriangleMesh m = test::make_cube(1.0, 2);
  std::swap(m.F(5, 1), m.F(5, 2));
  const MeshHealth h = mesh_health(m);
  EXPECT_FALSE(h.consistently_oriented);
  EXPECT_EQ(h.n_inconsistent_edges, 3u);
  EXPECT_TRUE(h.closed);
  EXPECT_TRUE(h.manifold);
  EXPECT_FALSE(h.genus);
}

TEST(MeshHealth, NonManifoldEdgeAndVertex) {
  // Three triangles sharing the edge (0, 1).
  TriangleMesh fin;
  fin.V.resize(5, 3);
  fin.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1;
  fin.F.resize(3, 3);
  fin.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  MeshHealth h = mesh_health(fin);
  EXPECT_EQ(h.n_nonmanifold_edges, 1u);
  EXPECT_EQ(h.n_nonmanifold_vertices, 2u);  // the two ends of the fin edge
  EXPECT_FALSE(h.manifold);
  EXPECT_EQ(h.n_boundary_edges, 6u);

  // A bow-tie: two triangles sharing only vertex 0.
  TriangleMesh bow;
  bow.V.resize(5, 3);
  bow.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  bow.F.resize(2, 3);
  bow.F << 0, 1, 2, 0, 3, 4;
  h = mesh_health(bow);
  EXPECT_EQ(h.n_nonmanifold_edges, 0u);
  EXPECT_EQ(h.n_nonmanifold_vertices, 1u);
  EXPECT_EQ(h.n_components, 1u);
  EXPECT_FALSE(h.manifold);
}

TEST(MeshHealth, DegenerateFacesAndIsolatedVertices) {
  TriangleMesh m = test::make_cube(1.0, 1);
  m.V.conservativeResize(10, 3);
  m.V.row(8) << 0.5, 0.5, 0.5;  // isolated
  m.V.row(9) << 0, 0, 0;        // isolated ... until used by a zero-area face below
  m.F.conservativeResize(14, 3);
  m.F.row(12) << 0, 1, 1;  // repeated index
  m.F.row(13) << 9, 9, 9;
  MeshHealth h = mesh_health(m);
  EXPECT_EQ(h.n_degenerate_faces, 2u);
  EXPECT_EQ(h.n_isolated_vertices, 2u);  // index-degenerate faces do not use their vertices
  EXPECT_EQ(h.euler_characteristic, 2);
  // A zero-area face with distinct indices: collinear vertices.
  TriangleMesh c = test::make_cube(1.0, 1);
  c.V.conservativeResize(11, 3);
  c.V.row(8) << 2, 0, 0;
  c.V.row(9) << 3, 0, 0;
  c.V.row(10) << 4, 0, 0;
  c.F.conservativeResize(13, 3);
  c.F.row(12) << 8, 9, 10;
  h = mesh_health(c);
  EXPECT_EQ(h.n_degenerate_faces, 1u);
  EXPECT_EQ(h.n_components, 2u);
}

TEST(MeshHealth, TorusHasGenusOne) {
  // A 4 x 3 quad torus grid (no geometry needed for the combinatorics).
  const int a = 4, b = 3;
  TriangleMesh t;
  t.V.resize(a * b, 3);
  for (int i = 0; i < a; ++i)
    for (int j = 0; j < b; ++j) {
      const double u = 2 * 3.14159265358979 * i / a, v = 2 * 3.14159265358979 * j / b;
      t.V.row(i * b + j) << (2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v);
    }
  t.F.resize(2 * a * b, 3);
  for (int i = 0; i < a; ++i)
    for (int j = 0; j < b; ++j) {
      const int p = i * b + j, q = ((i + 1) % a) * b + j, r = ((i + 1) % a) * b + (j + 1) % b, s = i * b + (j + 1) % b;
      t.F.row(2 * (i * b + j)) << p, q, r;
      t.F.row(2 * (i * b + j) + 1) << p, r, s;
    }
  const MeshHealth h = mesh_health(t);
  EXPECT_EQ(h.euler_characteristic, 0);
  ASSERT_TRUE(h.genus);
  EXPECT_EQ(*h.genus, 1);
}

TEST(MeshHealth, SelfIntersectionsThroughCgal) {
  MeshHealthParams p;
  p.self_intersections = true;
  const MeshHealth clean = mesh_health(test::make_cube(1.0, 2), p);
  EXPECT_TRUE(clean.self_intersections_checked);
  ASSERT_TRUE(clean.n_self_intersecting_pairs);
  EXPECT_EQ(*clean.n_self_intersecting_pairs, 0u);
  // Two overlapping cubes: their surfaces cross.
  const TriangleMesh two = test::merge(test::make_cube(1.0, 1), test::make_cube(1.0, 1, Eigen::Vector3d(0.5, 0.3, 0.2)));
  const MeshHealth crossed = mesh_health(two, p);
  ASSERT_TRUE(crossed.n_self_intersecting_pairs);
  EXPECT_GT(*crossed.n_self_intersecting_pairs, 0u);
  // Not run on a non-manifold mesh.
  TriangleMesh fin;
  fin.V.resize(5, 3);
  fin.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1;
  fin.F.resize(3, 3);
  fin.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  EXPECT_FALSE(mesh_health(fin, p).self_intersections_checked);
}

TEST(MeshHealth, EmptyAndInvalidMeshes) {
  const MeshHealth h = mesh_health(TriangleMesh{});
  EXPECT_EQ(h.n_vertices, 0u);
  EXPECT_EQ(h.n_components, 0u);
  EXPECT_FALSE(h.genus);
  TriangleMesh nan = test::make_cube(1.0);
  nan.V(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(mesh_health(nan), InvalidInputError);
  TriangleMesh bad = test::make_cube(1.0);
  bad.F(0, 0) = -1;
  EXPECT_THROW(mesh_health(bad), InvalidInputError);
  MeshHealthParams p;
  p.degenerate_relative_area = -1;
  EXPECT_THROW(mesh_health(test::make_cube(1.0), p), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::eval
