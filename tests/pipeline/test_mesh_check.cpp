// Combinatorial checker and repair on small hand-made meshes with known answers.
#include "pipeline/mesh_check.h"
#include "pipeline/mesh_repair.h"
#include "recon_fixtures.h"

#include "core/errors.h"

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

TEST(MeshRepair, RemovesFinAndFlippedFaceThenCloses) {
  TriangleMesh m = test::icosphere(2);
  const auto nf = m.F.rows();
  // A flipped face and a fin on another edge.
  std::swap(m.F(0, 1), m.F(0, 2));
  m.V.conservativeResize(m.V.rows() + 1, 3);
  m.V.row(m.V.rows() - 1) << 2, 2, 2;
  m.F.conservativeResize(nf + 1, 3);
  m.F.row(nf) << m.F(100, 0), m.F(100, 1), static_cast<int>(m.V.rows() - 1);
  ASSERT_FALSE(check_mesh(m).valid());
  const RepairStats st = repair_mesh(m, RepairParams{});
  remove_unreferenced_vertices(m);
  const MeshCheck c = check_mesh(m);
  EXPECT_TRUE(c.valid()) << c.boundary_edges << " " << c.nonmanifold_edges << " " << c.inconsistent_edges;
  EXPECT_EQ(c.genus, 0);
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
