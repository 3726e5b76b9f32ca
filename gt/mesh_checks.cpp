#include "gt/mesh_checks.h"

#include "core/errors.h"
#include "core/mesh_topology.h"

#include <Eigen/Geometry>

namespace rfeps::gt {

MeshReport check_mesh(const TriangleMesh& mesh, double area_eps) {
  mesh.validate("check_mesh");
  const MeshTopology t = analyze_topology(mesh.F, mesh.V.rows());
  MeshReport r;
  r.faces = t.faces;
  r.vertices = t.referenced_vertices;
  r.unreferenced_vertices = t.unreferenced_vertices;
  r.edges = t.edges;
  r.boundary_edges = t.boundary_edges;
  r.nonmanifold_edges = t.nonmanifold_edges;
  r.inconsistent_edges = t.inconsistent_edges;
  r.nonmanifold_vertices = t.nonmanifold_vertices;
  r.components = t.edge_components;
  r.euler = t.euler;

  const Eigen::Index nf = mesh.F.rows();
  double diag2 = 0;
  if (mesh.V.rows() > 0) diag2 = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).squaredNorm();
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    const Eigen::Vector3d A = mesh.V.row(a).transpose();
    const Eigen::Vector3d B = mesh.V.row(b).transpose();
    const Eigen::Vector3d C = mesh.V.row(c).transpose();
    const double area = 0.5 * (B - A).cross(C - A).norm();
    r.area += area;
    r.signed_volume += A.dot(B.cross(C)) / 6.0;
    if (a == b || b == c || a == c || !(area > area_eps * diag2)) ++r.degenerate_faces;
  }
  return r;
}

}  // namespace rfeps::gt
