// Combinatorial checker and repair on small hand-made meshes with known answers.
#include "pipeline/mesh_check.h"
#include "pipeline/mesh_repair.h"
#include "recon_fixtures.h"

#include "core/errors.h"
#include "gt/shapes.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

using namespace rfeps;
using namespace rfeps::pipeline;

namespace {

TriangleMesh tetra() {
  TriangleMesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

}  // namespace

TEST(MeshCheck, TetrahedronIsValidGenusZero) {
  const MeshCheck c = check_mesh(tetra());
  EXPECT_TRUE(c.valid());
  EXPECT_EQ(c.edges, 6);
  EXPECT_EQ(c.genus, 0);
  EXPECT_EQ(c.components, 1);
  EXPECT_NEAR(c.volume, 1.0 / 6.0, 1e-15);
}

TEST(MeshCheck, BoxIsValidAndVolumeOne) {
  const MeshCheck c = check_mesh(test::box_mesh());
  EXPECT_TRUE(c.valid());
  EXPECT_EQ(c.genus, 0);
  EXPECT_NEAR(c.volume, 1.0, 1e-14);
}

TEST(MeshCheck, DetectsEachViolation) {
  {  // hole
    TriangleMesh m = tetra();
    m.F.conservativeResize(3, 3);
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.boundary_edges, 3);
    EXPECT_FALSE(c.closed());
    EXPECT_FALSE(c.valid());
  }
  {  // one face flipped
    TriangleMesh m = tetra();
    std::swap(m.F(3, 1), m.F(3, 2));
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.inconsistent_edges, 3);
    EXPECT_FALSE(c.valid());
  }
  {  // all flipped: consistent but inward
    TriangleMesh m = tetra();
    m.F.col(1).swap(m.F.col(2));
    const MeshCheck c = check_mesh(m);
    EXPECT_TRUE(c.closed() && c.manifold() && c.oriented());
    EXPECT_LT(c.volume, 0);
    EXPECT_FALSE(c.valid());
  }
  {  // two tetrahedra sharing one vertex: non-manifold vertex, 2 components
    TriangleMesh a = tetra(), m;
    m.V.resize(7, 3);
    m.V.topRows(4) = a.V;
    m.V.bottomRows(3) << -1, 0, 0, 0, -1, 0, 0, 0, -1;
    m.F.resize(8, 3);
    m.F.topRows(4) = a.F;
    m.F.bottomRows(4) << 0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5;
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.nonmanifold_vertices, 1);
    EXPECT_EQ(c.components, 2);
    EXPECT_EQ(c.nonmanifold_edges, 0);
    EXPECT_FALSE(c.valid());
  }
  {  // a fin: a third face on an edge
    TriangleMesh m = tetra();
    m.V.conservativeResize(5, 3);
    m.V.row(4) << 1, 1, -1;
    m.F.conservativeResize(5, 3);
    m.F.row(4) << 0, 1, 4;
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.nonmanifold_edges, 1);
    EXPECT_EQ(c.boundary_edges, 2);
    EXPECT_EQ(c.genus, -1);
  }
  {  // exactly collinear face and a duplicate
    TriangleMesh m = tetra();
    m.V.conservativeResize(5, 3);
    m.V.row(4) << 0.5, 0, 0;
    m.F.conservativeResize(6, 3);
    m.F.row(4) << 0, 4, 1;
    m.F.row(5) << 0, 1, 3;
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.degenerate_faces, 1);
    EXPECT_EQ(c.duplicate_faces, 1);
  }
}

TEST(MeshRepair, FillsAHoleWithoutNewVertices) {
  TriangleMesh m = test::box_mesh();
  Faces F(10, 3);
  F << m.F.topRows(4), m.F.bottomRows(6);  // drop the two y = -h faces
  m.F = F;
  ASSERT_EQ(check_mesh(m).boundary_edges, 4);
  const RepairStats st = repair_mesh(m, RepairParams{});
  const MeshCheck c = check_mesh(m);
  EXPECT_TRUE(c.valid());
  EXPECT_EQ(m.V.rows(), 8);
  EXPECT_EQ(m.F.rows(), 12);
  EXPECT_EQ(st.holes_filled, 1);
  EXPECT_EQ(st.hole_faces_added, 2);
}

namespace {

/// The unit box [0,1]^3 with 100 x 100 quads a face, without the faces whose centroid `cut`
/// selects; returns the removed faces' area in `removed_area`.
template <class Cut>
TriangleMesh box_with_hole(Cut cut, double& removed_area, int& loop_edges) {
  TriangleMesh m = gt::make_box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), 100).mesh;
  std::vector<Eigen::Index> keep;
  removed_area = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    if (cut((a + b + c) / 3.0)) removed_area += 0.5 * (b - a).cross(c - a).norm();
    else keep.push_back(f);
  }
  Faces F(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = m.F.row(keep[i]);
  m.F = F;
  loop_edges = check_mesh(m).boundary_edges;
  return m;
}

}  // namespace

TEST(MeshRepair, EarClipsALongPlanarLoopExactly) {
  // A disc of radius 0.4 cut out of the top face: one loop of ~400 edges, over the cubic limit.
  double removed = 0;
  int loop = 0;
  TriangleMesh m = box_with_hole([](const Eigen::Vector3d& c) { return c.z() > 0.999 && (c.head<2>() - Eigen::Vector2d(0.5, 0.5)).norm() < 0.4; },
                                 removed, loop);
  ASSERT_GT(loop, 300);
  const auto nf = m.F.rows();
  RepairParams p;
  p.long_loops_delaunay_first = false;  // straight to the ear clipping
  const RepairStats st = repair_mesh(m, p);
  EXPECT_TRUE(check_mesh(m).valid());
  EXPECT_EQ(m.V.rows(), 101 * 101 * 6 - 12 * 99 - 16);  // no vertex added (the grid's shared vertices)
  EXPECT_EQ(st.holes_ear_clipped, 1);
  EXPECT_EQ(st.holes_filled, 1);
  EXPECT_EQ(st.holes_unfilled, 0);
  ASSERT_EQ(m.F.rows(), nf + loop - 2);  // a triangulated simple polygon of `loop` vertices
  // The added faces tile the removed disc exactly: same area, all facing +z (no fold).
  double area = 0;
  for (Eigen::Index f = nf; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    EXPECT_GT(n.z(), 0.0);
    area += 0.5 * n.norm();
  }
  EXPECT_NEAR(area, removed, 1e-9 * removed);
}

TEST(MeshRepair, LongLoopAcrossAnEdgeClosesNearTheSurface) {
  // A strip 0.06 wide along the edge x = 1, z = 1 (both faces): one loop of 172 edges bent over
  // the edge, over a cubic limit of 100.
  double removed = 0;
  int loop = 0;
  auto strip = [](const Eigen::Vector3d& c) { return c.x() > 0.97 && c.z() > 0.97 && c.y() > 0.1 && c.y() < 0.9; };
  for (const bool delaunay_first : {false, true}) {
    TriangleMesh m = box_with_hole(strip, removed, loop);
    ASSERT_GT(loop, 100);
    const auto nf = m.F.rows();
    RepairParams p;
    p.max_cubic_loop_edges = 100;
    p.long_loops_delaunay_first = delaunay_first;
    const RepairStats st = repair_mesh(m, p);
    EXPECT_TRUE(check_mesh(m).valid()) << delaunay_first;
    EXPECT_EQ(st.holes_unfilled, 0);
    EXPECT_EQ(st.holes_filled, 1);
    if (!delaunay_first) {
      EXPECT_EQ(st.holes_ear_clipped, 1);
    }
    // Every added face stays within the strip: its centroid is within 0.03 of the removed band's
    // surface; the ear clipping's faces also span no more than the strip (edges below 0.1, the
    // strip's width across the edge being 0.03 sqrt 2 plus a grid step; CGAL's Delaunay search
    // gives faces along the strip up to 0.25 long).
    for (Eigen::Index f = nf; f < m.F.rows(); ++f) {
      const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
      const Eigen::Vector3d g = (a + b + c) / 3.0;
      EXPECT_LT(std::max({(1.0 - g.x()), (1.0 - g.z())}), 0.031) << delaunay_first;
      if (!delaunay_first) {
        EXPECT_LT(std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}), 0.1);
      }
    }
  }
}

namespace {
// Repairs the damaged sphere m with the default parameters: the result (unreferenced vertices
// removed) must be a valid closed genus-0 mesh; returns its check.
MeshCheck repair_sphere(TriangleMesh& m, RepairStats& st) {
  EXPECT_FALSE(check_mesh(m).valid());
  st = repair_mesh(m, RepairParams{});
  remove_unreferenced_vertices(m);
  const MeshCheck c = check_mesh(m);
  EXPECT_TRUE(c.valid()) << c.boundary_edges << " " << c.nonmanifold_edges << " " << c.inconsistent_edges;
  EXPECT_EQ(c.genus, 0);
  return c;
}
}  // namespace

TEST(MeshRepair, RemovesFinAndFlippedFaceThenCloses) {
  TriangleMesh m = test::icosphere(2);
  const auto nf = m.F.rows();
  // A flipped face and a fin on another edge.
  std::swap(m.F(0, 1), m.F(0, 2));
  m.V.conservativeResize(m.V.rows() + 1, 3);
  m.V.row(m.V.rows() - 1) << 2, 2, 2;
  m.F.conservativeResize(nf + 1, 3);
  m.F.row(nf) << m.F(100, 0), m.F(100, 1), static_cast<int>(m.V.rows() - 1);
  RepairStats st;
  repair_sphere(m, st);
  EXPECT_GT(st.inconsistent_faces_removed, 0);
  EXPECT_EQ(st.nonmanifold_edge_faces_removed, 3);
  EXPECT_GT(st.holes_filled, 0);
  EXPECT_GT(st.changes(), 0);
}

TEST(MeshRepair, FlipsAnInvertedComponent) {
  TriangleMesh m = tetra();
  m.F.col(1).swap(m.F.col(2));
  const RepairStats st = repair_mesh(m, RepairParams{});
  EXPECT_EQ(st.components_flipped, 1);
  EXPECT_TRUE(check_mesh(m).valid());
}

TEST(MeshRepair, RejectsBadParams) {
  TriangleMesh m = tetra();
  RepairParams p;
  p.max_rounds = 0;
  EXPECT_THROW(repair_mesh(m, p), InvalidInputError);
  p = RepairParams{};
  p.min_component_fraction = 1.5;
  EXPECT_THROW(repair_mesh(m, p), InvalidInputError);
  for (int bad : {-2, 0, 2}) {
    p = RepairParams{};
    p.max_cubic_loop_edges = bad;
    EXPECT_THROW(repair_mesh(m, p), InvalidInputError) << bad;
  }
  p.max_cubic_loop_edges = -1;
  EXPECT_NO_THROW(repair_mesh(m, p));
}

TEST(MeshRepair, FlipsAwayACollinearSliver) {
  // A tetrahedron-like closed surface where one face (0, 4, 1) is a zero-area sliver: vertex 4
  // lies exactly on edge (0, 1). Faces: sliver + the face across its long edge (1 -> 0 ...).
  TriangleMesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5, 0, 0;
  // Closed surface: the tetra (0,1,2,3) with edge (0,1) split by vertex 4 on the side of face
  // (0,1,3) only, leaving the sliver (0,4,1) against face (0,2,1)... built consistently:
  m.F.resize(6, 3);
  m.F << 0, 2, 1,   // bottom (z = 0), traverses 1 -> 0
      0, 4, 3,      // front half 1 (y = 0)
      4, 1, 3,      // front half 2
      0, 3, 2,      // left
      1, 2, 3,      // slanted
      0, 1, 4;      // the sliver: traverses 0 -> 1 -> 4 -> 0
  // Edges: (0,1): bottom 1->0, sliver 0->1 ✓; (1,4): sliver 1->4, front2 4->1 ✓; (4,0): sliver 4->0, front1 0->4 ✓.
  MeshCheck before = check_mesh(m);
  ASSERT_TRUE(before.closed() && before.manifold() && before.oriented());
  ASSERT_EQ(before.degenerate_faces, 1);
  const RepairStats st = repair_mesh(m, RepairParams{});
  const MeshCheck c = check_mesh(m);
  EXPECT_EQ(st.degenerate_faces_flipped, 1);
  EXPECT_EQ(st.degenerate_faces_removed, 0);
  EXPECT_TRUE(c.valid());
  EXPECT_EQ(m.F.rows(), 6);
  EXPECT_EQ(c.genus, 0);
}

namespace {
// The edge-hash implementation that face_components replaced: the oracle.
int face_components_by_edge_hash(const Faces& F, std::vector<int>& component) {
  const auto nf = static_cast<std::size_t>(F.rows());
  std::vector<std::size_t> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x];
    return x;
  };
  std::map<std::pair<int, int>, std::size_t> first;
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      int a = F(static_cast<Eigen::Index>(f), c), b = F(static_cast<Eigen::Index>(f), (c + 1) % 3);
      if (a > b) std::swap(a, b);
      const auto [it, inserted] = first.emplace(std::make_pair(a, b), f);
      if (!inserted) {
        const std::size_t x = find(it->second), y = find(f);
        parent[std::max(x, y)] = std::min(x, y);
      }
    }
  component.assign(nf, -1);
  std::vector<int> id(nf, -1);
  int count = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t r = find(f);
    if (id[r] < 0) id[r] = count++;
    component[f] = id[r];
  }
  return count;
}
}  // namespace

// Random face soups over few vertices (shared, non-manifold and repeated-vertex edges, faces
// holding a vertex twice or three times): the same components as the edge-hash oracle.
TEST(MeshCheck, FaceComponentsMatchTheEdgeHashOracle) {
  std::mt19937 rng(11);
  int several = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int nv = 4 + trial % 60, nf = 1 + trial % 37;
    std::uniform_int_distribution<int> vert(0, nv - 1);
    Faces F(nf, 3);
    for (int f = 0; f < nf; ++f)
      for (int c = 0; c < 3; ++c) F(f, c) = vert(rng);
    if (trial % 5 == 0) F.row(0) << F(0, 0), F(0, 0), F(0, 1);  // a repeated vertex
    std::vector<int> got, want;
    const int n = face_components(F, got);
    ASSERT_EQ(n, face_components_by_edge_hash(F, want)) << "trial " << trial;
    ASSERT_EQ(got, want) << "trial " << trial;
    several += n > 1;
  }
  EXPECT_GT(several, 50);  // the soups are not all one component
  std::vector<int> comp;
  Faces bad(1, 3);
  bad << 0, -1, 2;
  EXPECT_THROW(face_components(bad, comp), InvalidInputError);
}

TEST(MeshCheck, VertexFacesListsEachFaceOncePerVertexAscending) {
  Faces F(4, 3);
  F << 0, 1, 2,  //
      2, 2, 3,   // 2 twice: listed once under 2
      5, 1, 0,   //
      3, 3, 3;
  const VertexFaces vf(F);
  ASSERT_EQ(vf.vertices(), 6u);
  const auto faces_of = [&](int v) { return std::vector<int>(vf.begin(v), vf.end(v)); };
  EXPECT_EQ(faces_of(0), (std::vector<int>{0, 2}));
  EXPECT_EQ(faces_of(1), (std::vector<int>{0, 2}));
  EXPECT_EQ(faces_of(2), (std::vector<int>{0, 1}));
  EXPECT_EQ(faces_of(3), (std::vector<int>{1, 3}));
  EXPECT_TRUE(faces_of(4).empty());
  EXPECT_EQ(faces_of(5), (std::vector<int>{2}));
}

// Defects far apart, the last found only after the edge passes: two fins, a flipped face, and a
// lone triangle touching the sphere at one vertex (a non-manifold vertex). The passes after the
// first look only near removed faces; the result must be the closed genus-0 sphere, each defect
// counted.
TEST(MeshRepair, SeveralDefectsAreEachRemoved) {
  TriangleMesh m = test::icosphere(3);
  const auto nf = m.F.rows(), nv = m.V.rows();
  std::swap(m.F(7, 1), m.F(7, 2));
  m.V.conservativeResize(nv + 4, 3);
  m.V.row(nv) << 2, 2, 2;
  m.V.row(nv + 1) << -2, 2, 2;
  m.V.row(nv + 2) << 0, 0, 3;
  m.V.row(nv + 3) << 0, 1, 3;
  m.F.conservativeResize(nf + 3, 3);
  m.F.row(nf) << m.F(100, 0), m.F(100, 1), static_cast<int>(nv);
  m.F.row(nf + 1) << m.F(600, 0), m.F(600, 1), static_cast<int>(nv + 1);
  // A lone triangle hanging from vertex 0 of face 300: a fan of its own around that vertex.
  m.F.row(nf + 2) << m.F(300, 0), static_cast<int>(nv + 2), static_cast<int>(nv + 3);
  RepairStats st;
  const MeshCheck c = repair_sphere(m, st);
  EXPECT_EQ(c.components, 1);
  EXPECT_EQ(st.nonmanifold_edge_faces_removed, 6);  // each fin and the two faces of its edge
  EXPECT_GT(st.inconsistent_faces_removed, 0);
  EXPECT_GT(st.nonmanifold_vertex_faces_removed, 0);
  EXPECT_GT(st.holes_filled, 0);
}
