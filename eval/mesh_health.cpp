#include "eval/mesh_health.h"

#include "core/errors.h"
#include "core/mesh_topology.h"

#include <Eigen/Geometry>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace rfeps::eval {

void MeshHealthParams::validate() const {
  if (!(degenerate_relative_area >= 0) || !std::isfinite(degenerate_relative_area))
    throw InvalidInputError("mesh_health.degenerate_relative_area must be finite and >= 0, got " +
                            std::to_string(degenerate_relative_area));
}

namespace {

std::optional<std::size_t> count_self_intersections(const TriangleMesh& mesh, const std::vector<int>& faces) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  Mesh sm;
  std::vector<Mesh::Vertex_index> vid(static_cast<std::size_t>(mesh.V.rows()));
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    vid[static_cast<std::size_t>(i)] = sm.add_vertex(K::Point_3(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)));
  for (int f : faces) {
    const auto fi = sm.add_face(vid[static_cast<std::size_t>(mesh.F(f, 0))], vid[static_cast<std::size_t>(mesh.F(f, 1))],
                                vid[static_cast<std::size_t>(mesh.F(f, 2))]);
    if (fi == Mesh::null_face()) return std::nullopt;  // not representable as a halfedge mesh
  }
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(CGAL::faces(sm), sm, std::back_inserter(pairs));
  // CGAL reports each degenerate face f as the pair (f, f); those are counted separately.
  return static_cast<std::size_t>(
      std::count_if(pairs.begin(), pairs.end(), [](const auto& p) { return p.first != p.second; }));
}

}  // namespace

MeshHealth mesh_health(const TriangleMesh& mesh, const MeshHealthParams& params) {
  params.validate();
  mesh.validate("mesh_health");
  MeshHealth h;
  const std::size_t nv = static_cast<std::size_t>(mesh.V.rows());
  const std::size_t nf = static_cast<std::size_t>(mesh.F.rows());
  h.n_vertices = nv;
  h.n_faces = nf;

  // Faces repeating an index have no well-defined edges: core's analysis leaves them out of the
  // combinatorial figures, and they count as degenerate here.
  const MeshTopology t = analyze_topology(mesh.F, mesh.V.rows());
  h.n_isolated_vertices = t.unreferenced_vertices;
  h.n_edges = t.edges;
  h.n_boundary_edges = t.boundary_edges;
  h.n_nonmanifold_edges = t.nonmanifold_edges;
  h.n_nonmanifold_vertices = t.nonmanifold_vertices;
  h.n_inconsistent_edges = t.inconsistent_edges;
  h.n_components = t.vertex_components;
  h.euler_characteristic = t.euler;
  h.closed = t.boundary_edges == 0;
  h.manifold = t.manifold();
  h.consistently_oriented = t.consistently_oriented();
  // Over edge components, which equal the vertex components of a closed manifold mesh.
  h.genus = t.genus();

  std::vector<int> valid;
  valid.reserve(nf);
  h.n_degenerate_faces = t.index_degenerate_faces;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto fe = static_cast<Eigen::Index>(f);
    const int a = mesh.F(fe, 0), b = mesh.F(fe, 1), c = mesh.F(fe, 2);
    if (a == b || b == c || a == c) continue;
    valid.push_back(static_cast<int>(f));
    const Eigen::Vector3d A = mesh.V.row(a).transpose(), B = mesh.V.row(b).transpose(), C = mesh.V.row(c).transpose();
    const double area2 = (B - A).cross(C - A).norm();  // twice the area
    const double l2 = std::max({(B - A).squaredNorm(), (C - A).squaredNorm(), (C - B).squaredNorm()});
    if (area2 <= params.degenerate_relative_area * l2) ++h.n_degenerate_faces;
  }

  if (params.self_intersections && h.manifold && h.consistently_oriented && !valid.empty()) {
    h.n_self_intersecting_pairs = count_self_intersections(mesh, valid);
    h.self_intersections_checked = h.n_self_intersecting_pairs.has_value();
  }
  return h;
}

}  // namespace rfeps::eval
