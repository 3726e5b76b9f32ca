#include "core/errors.h"
#include "core/mesh_topology.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace rfeps {
namespace {

Faces faces(const std::vector<std::array<int, 3>>& f) {
  Faces F(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) F.row(static_cast<Eigen::Index>(i)) << f[i][0], f[i][1], f[i][2];
  return F;
}

// Outward tetrahedron on vertices o, o+1, o+2, o+3.
std::vector<std::array<int, 3>> tetra(int o) {
  return {{o, o + 2, o + 1}, {o, o + 1, o + 3}, {o, o + 3, o + 2}, {o + 1, o + 2, o + 3}};
}

// n x m quad grid on a torus, two triangles per quad: V = nm, E = 3nm, F = 2nm, chi = 0.
Faces torus(int n, int m) {
  std::vector<std::array<int, 3>> f;
  auto id = [&](int i, int j) { return (i % n) * m + (j % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return faces(f);
}

TEST(MeshTopology, TetrahedronIsAClosedSphere) {
  const MeshTopology t = analyze_topology(faces(tetra(0)), 4);
  EXPECT_EQ(t.faces, 4u);
  EXPECT_EQ(t.referenced_vertices, 4u);
  EXPECT_EQ(t.edges, 6u);
  EXPECT_EQ(t.euler, 2);
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.manifold());
  EXPECT_TRUE(t.consistently_oriented());
  EXPECT_EQ(t.edge_components, 1u);
  EXPECT_EQ(t.vertex_components, 1u);
  ASSERT_TRUE(t.genus().has_value());
  EXPECT_EQ(*t.genus(), 0);
}

TEST(MeshTopology, TorusHasGenusOneAndTwoToriTwo) {
  const MeshTopology t = analyze_topology(torus(5, 7), 35);
  EXPECT_EQ(t.edges, 105u);
  EXPECT_EQ(t.euler, 0);
  EXPECT_EQ(*t.genus(), 1);
  Faces two(140, 3);
  two.topRows(70) = torus(5, 7);
  two.bottomRows(70) = torus(5, 7).array() + 35;
  const MeshTopology u = analyze_topology(two, 70);
  EXPECT_EQ(u.edge_components, 2u);
  EXPECT_EQ(*u.genus(), 2);
}

TEST(MeshTopology, EachDefectIsCountedOnce) {
  {  // bow-tie: two tetrahedra sharing vertex 0 -> one non-manifold vertex
    auto f = tetra(0);
    for (auto t : tetra(4)) {
      for (int& v : t) v = v == 4 ? 0 : v;
      f.push_back(t);
    }
    const MeshTopology t = analyze_topology(faces(f), 8);
    EXPECT_EQ(t.nonmanifold_vertices, 1u);
    EXPECT_EQ(t.nonmanifold_edges, 0u);
    EXPECT_EQ(t.edge_components, 2u);
    EXPECT_EQ(t.vertex_components, 1u);
    EXPECT_EQ(t.unreferenced_vertices, 1u);  // vertex 4
    EXPECT_FALSE(t.genus().has_value());
  }
  {  // three triangles on edge (0,1): one non-manifold edge, its two vertices non-manifold
    const MeshTopology t = analyze_topology(faces({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}), 5);
    EXPECT_EQ(t.nonmanifold_edges, 1u);
    EXPECT_EQ(t.nonmanifold_vertices, 2u);
    EXPECT_EQ(t.boundary_edges, 6u);
    EXPECT_EQ(t.edge_components, 1u);
  }
  {  // one face flipped: its three edges are traversed twice the same way
    auto f = tetra(0);
    std::swap(f[3][0], f[3][1]);
    const MeshTopology t = analyze_topology(faces(f), 4);
    EXPECT_EQ(t.inconsistent_edges, 3u);
    EXPECT_TRUE(t.closed());
    EXPECT_FALSE(t.genus().has_value());
  }
  {  // a duplicate face (its edges become non-manifold) and a face repeating an index
    auto f = tetra(0);
    f.push_back({1, 2, 3});
    f.push_back({2, 2, 0});
    const MeshTopology t = analyze_topology(faces(f), 4);
    EXPECT_EQ(t.duplicate_faces, 1u);
    EXPECT_EQ(t.index_degenerate_faces, 1u);
    EXPECT_EQ(t.valid_faces, 5u);
    EXPECT_EQ(t.nonmanifold_edges, 3u);
    EXPECT_EQ(t.euler, 4 - 6 + 5);
  }
  {  // an open square: 4 boundary edges, disk (chi = 1), no genus
    const MeshTopology t = analyze_topology(faces({{0, 1, 2}, {0, 2, 3}}), 4);
    EXPECT_EQ(t.boundary_edges, 4u);
    EXPECT_EQ(t.euler, 1);
    EXPECT_FALSE(t.closed());
    EXPECT_FALSE(t.genus().has_value());
  }
}

TEST(MeshTopology, EmptyMeshAndBadIndices) {
  const MeshTopology t = analyze_topology(Faces(0, 3), 3);
  EXPECT_EQ(t.unreferenced_vertices, 3u);
  EXPECT_FALSE(t.closed());
  EXPECT_THROW(analyze_topology(faces({{0, 1, 3}}), 3), InvalidInputError);
  EXPECT_THROW(analyze_topology(faces({{0, -1, 2}}), 3), InvalidInputError);
}

TEST(MeshTopology, EdgeCountsMatchABruteForceOracleOnRandomFaceSets) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const int nv = 12;
    std::uniform_int_distribution<int> vert(0, nv - 1);
    std::vector<std::array<int, 3>> f;
    for (int k = 0; k < 25; ++k) f.push_back({vert(rng), vert(rng), vert(rng)});
    std::map<std::pair<int, int>, std::vector<bool>> oracle;  // undirected edge -> directions
    std::set<int> used;
    std::size_t index_degenerate = 0;
    for (const auto& t : f) {
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        ++index_degenerate;
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        const int a = t[static_cast<std::size_t>(c)], b = t[static_cast<std::size_t>((c + 1) % 3)];
        oracle[{std::min(a, b), std::max(a, b)}].push_back(a < b);
        used.insert(a);
      }
    }
    std::size_t boundary = 0, nonmanifold = 0, inconsistent = 0;
    for (const auto& [e, dirs] : oracle) {
      boundary += dirs.size() == 1;
      nonmanifold += dirs.size() > 2;
      inconsistent += dirs.size() == 2 && dirs[0] == dirs[1];
    }
    const MeshTopology t = analyze_topology(faces(f), nv);
    EXPECT_EQ(t.index_degenerate_faces, index_degenerate);
    EXPECT_EQ(t.edges, oracle.size());
    EXPECT_EQ(t.boundary_edges, boundary);
    EXPECT_EQ(t.nonmanifold_edges, nonmanifold);
    EXPECT_EQ(t.inconsistent_edges, inconsistent);
    EXPECT_EQ(t.referenced_vertices, used.size());
  }
}

TEST(MeshTopology, FaceComponentIdsFollowFirstAppearance) {
  auto f = tetra(4);
  for (auto t : tetra(0)) f.push_back(t);
  f.push_back({1, 1, 2});
  std::vector<int> comp;
  const MeshTopology t = analyze_topology(faces(f), 8, &comp);
  ASSERT_EQ(comp.size(), 9u);
  EXPECT_EQ(t.edge_components, 2u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(comp[static_cast<std::size_t>(i)], 0);
  for (int i = 4; i < 8; ++i) EXPECT_EQ(comp[static_cast<std::size_t>(i)], 1);
  EXPECT_EQ(comp[8], -1);
}

TEST(UnionFind, RootsAreTheSmallestIndex) {
  UnionFind u(6);
  EXPECT_TRUE(u.unite(5, 3));
  EXPECT_TRUE(u.unite(3, 1));
  EXPECT_FALSE(u.unite(1, 5));
  EXPECT_EQ(u.find(5), 1u);
  EXPECT_EQ(u.find(0), 0u);
}

}  // namespace
}  // namespace rfeps
