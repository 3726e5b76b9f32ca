#include "eval/mesh_health.h"

#include "core/errors.h"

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

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t(0)); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

struct EdgeRecord {
  std::uint64_t key;  // (min vertex, max vertex)
  int face;
  int local;          // the edge runs from corner `local` to corner (local+1)%3 of `face`
  bool forward;       // true when it runs from the smaller to the larger vertex index
};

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

  // Degenerate faces; faces repeating an index have no well-defined edges and are left out of
  // the combinatorial figures.
  std::vector<int> valid;
  valid.reserve(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto fe = static_cast<Eigen::Index>(f);
    const int a = mesh.F(fe, 0), b = mesh.F(fe, 1), c = mesh.F(fe, 2);
    if (a == b || b == c || a == c) {
      ++h.n_degenerate_faces;
      continue;
    }
    valid.push_back(static_cast<int>(f));
    const Eigen::Vector3d A = mesh.V.row(a).transpose(), B = mesh.V.row(b).transpose(), C = mesh.V.row(c).transpose();
    const double area2 = (B - A).cross(C - A).norm();  // twice the area
    const double l2 = std::max({(B - A).squaredNorm(), (C - A).squaredNorm(), (C - B).squaredNorm()});
    if (area2 <= params.degenerate_relative_area * l2) ++h.n_degenerate_faces;
  }

  // Used vertices and components (faces joined through shared vertices).
  std::vector<char> used(nv, 0);
  UnionFind vertex_sets(nv);
  for (int f : valid) {
    for (int c = 0; c < 3; ++c) used[static_cast<std::size_t>(mesh.F(f, c))] = 1;
    vertex_sets.unite(static_cast<std::size_t>(mesh.F(f, 0)), static_cast<std::size_t>(mesh.F(f, 1)));
    vertex_sets.unite(static_cast<std::size_t>(mesh.F(f, 0)), static_cast<std::size_t>(mesh.F(f, 2)));
  }
  std::size_t n_used = 0;
  for (std::size_t v = 0; v < nv; ++v)
    if (used[v]) {
      ++n_used;
      if (vertex_sets.find(v) == v) ++h.n_components;
    }
  h.n_isolated_vertices = nv - n_used;

  // Edge map: sorted half-edge records grouped by undirected edge.
  std::vector<EdgeRecord> edges;
  edges.reserve(3 * valid.size());
  for (int f : valid)
    for (int c = 0; c < 3; ++c) {
      const auto u = static_cast<std::uint64_t>(mesh.F(f, c)), w = static_cast<std::uint64_t>(mesh.F(f, (c + 1) % 3));
      const std::uint64_t lo = std::min(u, w), hi = std::max(u, w);
      edges.push_back({(lo << 32) | hi, f, c, u < w});
    }
  std::sort(edges.begin(), edges.end(), [](const EdgeRecord& a, const EdgeRecord& b) {
    return a.key != b.key ? a.key < b.key : a.face < b.face;
  });
  // Corners (face, local vertex) joined across manifold edges: the fans around each vertex.
  UnionFind corners(3 * nf);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const std::size_t k = j - i;
    ++h.n_edges;
    if (k == 1) {
      ++h.n_boundary_edges;
    } else if (k == 2) {
      const EdgeRecord& e0 = edges[i];
      const EdgeRecord& e1 = edges[i + 1];
      if (e0.forward == e1.forward) ++h.n_inconsistent_edges;
      // Corner of e0's start vertex is e0.local; in e1 that vertex is at e1.local (same
      // direction) or (e1.local+1)%3 (opposite direction); likewise for the end vertex.
      const int s0 = e0.local, t0 = (e0.local + 1) % 3;
      const int s1 = e0.forward == e1.forward ? e1.local : (e1.local + 1) % 3;
      const int t1 = e0.forward == e1.forward ? (e1.local + 1) % 3 : e1.local;
      corners.unite(3 * static_cast<std::size_t>(e0.face) + static_cast<std::size_t>(s0),
                    3 * static_cast<std::size_t>(e1.face) + static_cast<std::size_t>(s1));
      corners.unite(3 * static_cast<std::size_t>(e0.face) + static_cast<std::size_t>(t0),
                    3 * static_cast<std::size_t>(e1.face) + static_cast<std::size_t>(t1));
    } else {
      ++h.n_nonmanifold_edges;
    }
    i = j;
  }
  std::vector<std::pair<int, std::size_t>> fans;  // (vertex, fan root)
  fans.reserve(3 * valid.size());
  for (int f : valid)
    for (int c = 0; c < 3; ++c)
      fans.emplace_back(mesh.F(f, c), corners.find(3 * static_cast<std::size_t>(f) + static_cast<std::size_t>(c)));
  std::sort(fans.begin(), fans.end());
  fans.erase(std::unique(fans.begin(), fans.end()), fans.end());
  for (std::size_t i = 0; i < fans.size();) {
    std::size_t j = i;
    while (j < fans.size() && fans[j].first == fans[i].first) ++j;
    if (j - i > 1) ++h.n_nonmanifold_vertices;
    i = j;
  }

  h.euler_characteristic = static_cast<long>(n_used) - static_cast<long>(h.n_edges) + static_cast<long>(valid.size());
  h.closed = h.n_boundary_edges == 0;
  h.manifold = h.n_nonmanifold_edges == 0 && h.n_nonmanifold_vertices == 0;
  h.consistently_oriented = h.n_inconsistent_edges == 0;
  if (h.closed && h.manifold && h.consistently_oriented && !valid.empty()) {
    const long twice_g = 2 * static_cast<long>(h.n_components) - h.euler_characteristic;
    if (twice_g >= 0 && twice_g % 2 == 0) h.genus = twice_g / 2;
  }

  if (params.self_intersections && h.manifold && h.consistently_oriented && !valid.empty()) {
    h.n_self_intersecting_pairs = count_self_intersections(mesh, valid);
    h.self_intersections_checked = h.n_self_intersecting_pairs.has_value();
  }
  return h;
}

}  // namespace rfeps::eval
