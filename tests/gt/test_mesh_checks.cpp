#include "core/errors.h"
#include "gt/mesh_checks.h"
#include "gt/shapes.h"

#include <gtest/gtest.h>

namespace rfeps::gt {
namespace {

TriangleMesh tetra(double dx = 0) {
  TriangleMesh m;
  m.V.resize(4, 3);
  m.V << 0 + dx, 0, 0, 1 + dx, 0, 0, 0 + dx, 1, 0, 0 + dx, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

TEST(MeshChecks, TetrahedronIsAClosedSphere) {
  const MeshReport r = check_mesh(tetra());
  EXPECT_TRUE(r.closed_manifold());
  EXPECT_EQ(r.vertices, 4u);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.faces, 4u);
  EXPECT_EQ(r.euler, 2);
  EXPECT_EQ(r.genus(), 0);
  EXPECT_EQ(r.components, 1u);
  EXPECT_NEAR(r.signed_volume, 1.0 / 6.0, 1e-15);
}

TEST(MeshChecks, DetectsEachDefect) {
  {  // open: one face removed
    TriangleMesh m = tetra();
    m.F.conservativeResize(3, 3);
    const MeshReport r = check_mesh(m);
    EXPECT_EQ(r.boundary_edges, 3u);
    EXPECT_FALSE(r.closed_manifold());
  }
  {  // one face flipped
    TriangleMesh m = tetra();
    std::swap(m.F(3, 1), m.F(3, 2));
    const MeshReport r = check_mesh(m);
    EXPECT_EQ(r.inconsistent_edges, 3u);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_FALSE(r.closed_manifold());
  }
  {  // inside out: consistent but negative volume
    TriangleMesh m = tetra();
    m.F.col(1).swap(m.F.col(2));
    const MeshReport r = check_mesh(m);
    EXPECT_TRUE(r.closed_manifold());
    EXPECT_NEAR(r.signed_volume, -1.0 / 6.0, 1e-15);
  }
  {  // two tetrahedra sharing one vertex: a non-manifold vertex, two components
    TriangleMesh a = tetra(), b = tetra(-1);
    TriangleMesh m;
    m.V.resize(7, 3);
    m.V.topRows(4) = a.V;
    // b's vertex 1 is (0,0,0) = a's vertex 0; keep b's other three vertices.
    m.V.row(4) = b.V.row(0);
    m.V.row(5) = b.V.row(2);
    m.V.row(6) = b.V.row(3);
    m.F.resize(8, 3);
    m.F.topRows(4) = a.F;
    const int map[4] = {4, 0, 5, 6};
    for (int f = 0; f < 4; ++f)
      for (int c = 0; c < 3; ++c) m.F(4 + f, c) = map[b.F(f, c)];
    const MeshReport r = check_mesh(m);
    EXPECT_EQ(r.nonmanifold_vertices, 1u);
    EXPECT_EQ(r.components, 2u);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.nonmanifold_edges, 0u);
    EXPECT_FALSE(r.closed_manifold());
  }
  {  // a fin: a third face on one edge
    TriangleMesh m = tetra();
    m.V.conservativeResize(5, 3);
    m.V.row(4) << 0.5, -1, 0;
    m.F.conservativeResize(5, 3);
    m.F.row(4) << 0, 1, 4;
    const MeshReport r = check_mesh(m);
    EXPECT_EQ(r.nonmanifold_edges, 1u);
    EXPECT_FALSE(r.closed_manifold());
  }
  {  // degenerate faces and an unused vertex
    TriangleMesh m = tetra();
    m.V.conservativeResize(6, 3);
    m.V.row(4) << 2, 0, 0;  // collinear with 0 and 1
    m.V.row(5) << 9, 9, 9;  // unused
    m.F.conservativeResize(6, 3);
    m.F.row(4) << 0, 1, 4;
    m.F.row(5) << 0, 0, 1;
    const MeshReport r = check_mesh(m);
    EXPECT_EQ(r.degenerate_faces, 2u);
    EXPECT_EQ(r.unreferenced_vertices, 1u);
    EXPECT_EQ(r.vertices, 5u);
    EXPECT_FALSE(r.closed_manifold());
  }
  {  // bad indices
    TriangleMesh m = tetra();
    m.F(0, 0) = 7;
    EXPECT_THROW(check_mesh(m), InvalidInputError);
  }
}

TEST(MeshChecks, GenusOfTheBuiltInModels) {
  EXPECT_EQ(check_mesh(make_shape("cube").mesh).genus(), 0);
  EXPECT_EQ(check_mesh(make_shape("block").mesh).genus(), 1);
  EXPECT_EQ(check_mesh(make_shape("lbracket").mesh).genus(), 2);
}

}  // namespace
}  // namespace rfeps::gt
