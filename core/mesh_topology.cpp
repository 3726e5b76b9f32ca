#include "core/mesh_topology.h"

#include "core/errors.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <string>

namespace rfeps {

UnionFind::UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t(0)); }

std::size_t UnionFind::find(std::size_t x) {
  while (parent_[x] != x) {
    parent_[x] = parent_[parent_[x]];
    x = parent_[x];
  }
  return x;
}

bool UnionFind::unite(std::size_t a, std::size_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return false;
  parent_[std::max(a, b)] = std::min(a, b);
  return true;
}

std::optional<long> MeshTopology::genus() const {
  if (!closed() || !manifold() || !consistently_oriented()) return std::nullopt;
  const long twice_g = 2 * static_cast<long>(edge_components) - euler;
  if (twice_g < 0 || twice_g % 2 != 0) return std::nullopt;
  return twice_g / 2;
}

namespace {

struct HalfEdge {
  std::uint64_t key;  // (min vertex << 32) | max vertex
  int face;
  int local;          // runs from corner `local` to corner (local+1)%3 of `face`
  bool forward;       // from the smaller to the larger vertex index
};

}  // namespace

MeshTopology analyze_topology(const Faces& F, Eigen::Index n_vertices, std::vector<int>* face_component) {
  MeshTopology t;
  const auto nf = static_cast<std::size_t>(F.rows());
  const auto nv = static_cast<std::size_t>(std::max<Eigen::Index>(0, n_vertices));
  t.faces = nf;
  std::vector<int> valid;
  valid.reserve(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto fe = static_cast<Eigen::Index>(f);
    for (int c = 0; c < 3; ++c)
      if (F(fe, c) < 0 || F(fe, c) >= n_vertices)
        throw InvalidInputError("mesh topology: face " + std::to_string(f) + " has vertex index " +
                                std::to_string(F(fe, c)) + " outside [0, " + std::to_string(n_vertices) + ")");
    const int a = F(fe, 0), b = F(fe, 1), c = F(fe, 2);
    if (a == b || b == c || a == c)
      ++t.index_degenerate_faces;
    else
      valid.push_back(static_cast<int>(f));
  }
  t.valid_faces = valid.size();

  // Vertices: referenced, and components through shared vertices.
  std::vector<char> used(nv, 0);
  UnionFind vertex_sets(nv);
  for (int f : valid) {
    for (int c = 0; c < 3; ++c) used[static_cast<std::size_t>(F(f, c))] = 1;
    vertex_sets.unite(static_cast<std::size_t>(F(f, 0)), static_cast<std::size_t>(F(f, 1)));
    vertex_sets.unite(static_cast<std::size_t>(F(f, 0)), static_cast<std::size_t>(F(f, 2)));
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (used[v]) {
      ++t.referenced_vertices;
      if (vertex_sets.find(v) == v) ++t.vertex_components;
    }
  t.unreferenced_vertices = nv - t.referenced_vertices;

  // Duplicate faces: same vertex set as an earlier face.
  {
    std::vector<std::array<int, 3>> sorted;
    sorted.reserve(valid.size());
    for (int f : valid) {
      std::array<int, 3> s = {F(f, 0), F(f, 1), F(f, 2)};
      std::sort(s.begin(), s.end());
      sorted.push_back(s);
    }
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 1; i < sorted.size(); ++i)
      if (sorted[i] == sorted[i - 1]) ++t.duplicate_faces;
  }

  // Undirected edges from sorted half-edges; faces joined through every shared edge (components)
  // and corners joined across manifold edges (vertex fans).
  std::vector<HalfEdge> he;
  he.reserve(3 * valid.size());
  for (int f : valid)
    for (int c = 0; c < 3; ++c) {
      const auto u = static_cast<std::uint64_t>(F(f, c)), w = static_cast<std::uint64_t>(F(f, (c + 1) % 3));
      he.push_back({(std::min(u, w) << 32) | std::max(u, w), f, c, u < w});
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& a, const HalfEdge& b) {
    return a.key != b.key ? a.key < b.key : a.face < b.face;
  });
  UnionFind face_sets(nf);
  UnionFind corners(3 * nf);
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i;
    while (j < he.size() && he[j].key == he[i].key) ++j;
    const std::size_t k = j - i;
    ++t.edges;
    for (std::size_t m = i + 1; m < j; ++m)
      face_sets.unite(static_cast<std::size_t>(he[i].face), static_cast<std::size_t>(he[m].face));
    if (k == 1) {
      ++t.boundary_edges;
    } else if (k == 2) {
      const HalfEdge& e0 = he[i];
      const HalfEdge& e1 = he[i + 1];
      if (e0.forward == e1.forward) ++t.inconsistent_edges;
      // e0's start vertex is its corner `local`; in e1 that vertex is corner e1.local when both
      // run the same way, else (e1.local+1)%3; likewise for the end vertex.
      const int s0 = e0.local, t0 = (e0.local + 1) % 3;
      const int s1 = e0.forward == e1.forward ? e1.local : (e1.local + 1) % 3;
      const int t1 = e0.forward == e1.forward ? (e1.local + 1) % 3 : e1.local;
      corners.unite(3 * static_cast<std::size_t>(e0.face) + static_cast<std::size_t>(s0),
                    3 * static_cast<std::size_t>(e1.face) + static_cast<std::size_t>(s1));
      corners.unite(3 * static_cast<std::size_t>(e0.face) + static_cast<std::size_t>(t0),
                    3 * static_cast<std::size_t>(e1.face) + static_cast<std::size_t>(t1));
    } else {
      ++t.nonmanifold_edges;
    }
    i = j;
  }
  std::vector<std::pair<int, std::size_t>> fans;  // (vertex, fan root)
  fans.reserve(3 * valid.size());
  for (int f : valid)
    for (int c = 0; c < 3; ++c)
      fans.emplace_back(F(f, c), corners.find(3 * static_cast<std::size_t>(f) + static_cast<std::size_t>(c)));
  std::sort(fans.begin(), fans.end());
  fans.erase(std::unique(fans.begin(), fans.end()), fans.end());
  for (std::size_t i = 0; i < fans.size();) {
    std::size_t j = i;
    while (j < fans.size() && fans[j].first == fans[i].first) ++j;
    if (j - i > 1) ++t.nonmanifold_vertices;
    i = j;
  }

  // Edge components, numbered in order of their first face.
  std::vector<int> id(nf, -1);
  if (face_component) face_component->assign(nf, -1);
  int count = 0;
  for (int f : valid) {
    const std::size_t r = face_sets.find(static_cast<std::size_t>(f));
    if (id[r] < 0) id[r] = count++;
    if (face_component) (*face_component)[static_cast<std::size_t>(f)] = id[r];
  }
  t.edge_components = static_cast<std::size_t>(count);
  t.euler = static_cast<long>(t.referenced_vertices) - static_cast<long>(t.edges) + static_cast<long>(t.valid_faces);
  return t;
}

}  // namespace rfeps
