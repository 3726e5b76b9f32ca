#include "pipeline/mesh_check.h"

#include "core/errors.h"
#include "core/mesh_topology.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <string>

namespace rfeps::pipeline {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

template <class Corner>
void build_vertex_faces(std::size_t nf, Corner corner, std::vector<std::size_t>& start, std::vector<int>& face) {
  int nv = 0;
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = corner(f, c);
      if (v < 0) throw InvalidInputError("mesh: face " + std::to_string(f) + " has a negative vertex index");
      nv = std::max(nv, v + 1);
    }
  start.assign(static_cast<std::size_t>(nv) + 1, 0);
  const auto distinct = [&](std::size_t f, int c) {
    const int v = corner(f, c);
    for (int d = 0; d < c; ++d)
      if (corner(f, d) == v) return false;
    return true;
  };
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c)
      if (distinct(f, c)) ++start[static_cast<std::size_t>(corner(f, c)) + 1];
  for (std::size_t v = 0; v < static_cast<std::size_t>(nv); ++v) start[v + 1] += start[v];
  face.resize(start.back());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c)
      if (distinct(f, c)) face[fill[static_cast<std::size_t>(corner(f, c))]++] = static_cast<int>(f);
}

}  // namespace

VertexFaces::VertexFaces(const Faces& F) {
  build_vertex_faces(static_cast<std::size_t>(F.rows()), [&](std::size_t f, int c) { return F(static_cast<Eigen::Index>(f), c); },
                     start, face);
}

VertexFaces::VertexFaces(const std::vector<std::array<int, 3>>& F) {
  build_vertex_faces(F.size(), [&](std::size_t f, int c) { return F[f][static_cast<std::size_t>(c)]; }, start, face);
}

int face_components(const Faces& F, std::vector<int>& component) {
  const auto nf = static_cast<std::size_t>(F.rows());
  const VertexFaces vf(F);
  UnionFind uf(nf);
  const auto has = [&](int g, int v) { return F(g, 0) == v || F(g, 1) == v || F(g, 2) == v; };
  const auto repeats = [&](int g, int v) { return (F(g, 0) == v) + (F(g, 1) == v) + (F(g, 2) == v) >= 2; };
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const auto fi = static_cast<Eigen::Index>(f);
      const int a = F(fi, c), b = F(fi, (c + 1) % 3);
      // Two distinct vertices of a face are always one of its edges; (a, a) is an edge of the
      // faces that hold a twice.
      for (const int* g = vf.begin(a); g != vf.end(a); ++g)
        if (static_cast<std::size_t>(*g) > f && (a == b ? repeats(*g, a) : has(*g, b))) uf.unite(f, static_cast<std::size_t>(*g));
    }
  component.assign(nf, -1);
  std::vector<int> id(nf, -1);
  int count = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t r = uf.find(f);
    if (id[r] < 0) id[r] = count++;
    component[f] = id[r];
  }
  return count;
}

void remove_unreferenced_vertices(TriangleMesh& mesh, std::vector<int>* old_index) {
  std::vector<int> map(static_cast<std::size_t>(mesh.V.rows()), -1);
  std::vector<int> kept;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      int& m = map[static_cast<std::size_t>(mesh.F(f, c))];
      if (m < 0) m = 0;
    }
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] == 0) {
      map[v] = static_cast<int>(kept.size());
      kept.push_back(static_cast<int>(v));
    }
  Points V(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t i = 0; i < kept.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = mesh.V.row(kept[i]);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) mesh.F(f, c) = map[static_cast<std::size_t>(mesh.F(f, c))];
  mesh.V = std::move(V);
  if (old_index) *old_index = std::move(kept);
}

double signed_volume(const Points& V, const Faces& F) {
  // Sum of signed tetrahedra against the centroid (better conditioned than the origin).
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  if (V.rows() > 0) o = V.colwise().mean().transpose();
  double vol = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose() - o;
    const Eigen::Vector3d b = V.row(F(f, 1)).transpose() - o;
    const Eigen::Vector3d c = V.row(F(f, 2)).transpose() - o;
    vol += a.dot(b.cross(c));
  }
  return vol / 6.0;
}

MeshCheck check_mesh(const TriangleMesh& mesh) {
  const Faces& F = mesh.F;
  const Points& V = mesh.V;
  const MeshTopology t = analyze_topology(F, V.rows());
  MeshCheck r;
  r.faces = static_cast<int>(t.faces);
  r.vertices = static_cast<int>(t.referenced_vertices);
  r.unreferenced_vertices = static_cast<int>(t.unreferenced_vertices);
  r.edges = static_cast<int>(t.edges);
  r.boundary_edges = static_cast<int>(t.boundary_edges);
  r.nonmanifold_edges = static_cast<int>(t.nonmanifold_edges);
  r.inconsistent_edges = static_cast<int>(t.inconsistent_edges);
  r.nonmanifold_vertices = static_cast<int>(t.nonmanifold_vertices);
  r.duplicate_faces = static_cast<int>(t.duplicate_faces);
  r.components = static_cast<int>(t.edge_components);
  // Degenerate: a repeated index, or three exactly collinear vertices (CGAL's exact predicate).
  r.degenerate_faces = static_cast<int>(t.index_degenerate_faces);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a == b || b == c || a == c) continue;
    const K::Point_3 pa(V(a, 0), V(a, 1), V(a, 2)), pb(V(b, 0), V(b, 1), V(b, 2)), pc(V(c, 0), V(c, 1), V(c, 2));
    if (CGAL::collinear(pa, pb, pc)) ++r.degenerate_faces;
  }
  if (r.closed() && r.manifold()) r.genus = static_cast<int>((2L * r.components - t.euler) / 2);
  r.volume = signed_volume(V, F);
  return r;
}

}  // namespace rfeps::pipeline
