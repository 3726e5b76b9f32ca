#include "pipeline/mesh_check.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace rfeps::pipeline {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int x) {
    while (p[static_cast<std::size_t>(x)] != x) {
      p[static_cast<std::size_t>(x)] = p[static_cast<std::size_t>(p[static_cast<std::size_t>(x)])];
      x = p[static_cast<std::size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) p[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

}  // namespace

int face_components(const Faces& F, std::vector<int>& component) {
  const auto nf = static_cast<std::size_t>(F.rows());
  UnionFind uf(nf);
  std::unordered_map<std::uint64_t, int> first;
  first.reserve(nf * 2);
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const auto key = edge_key(F(static_cast<Eigen::Index>(f), c), F(static_cast<Eigen::Index>(f), (c + 1) % 3));
      auto [it, inserted] = first.emplace(key, static_cast<int>(f));
      if (!inserted) uf.unite(it->second, static_cast<int>(f));
    }
  component.assign(nf, -1);
  std::vector<int> id(nf, -1);
  int count = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const int r = uf.find(static_cast<int>(f));
    if (id[static_cast<std::size_t>(r)] < 0) id[static_cast<std::size_t>(r)] = count++;
    component[f] = id[static_cast<std::size_t>(r)];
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
  MeshCheck r;
  const Faces& F = mesh.F;
  const Points& V = mesh.V;
  r.faces = static_cast<int>(F.rows());

  // Edges: count faces and the direction balance (+1 for a->b with a<b, -1 otherwise).
  struct EdgeInfo {
    int count = 0;
    int balance = 0;
  };
  std::unordered_map<std::uint64_t, EdgeInfo> edges;
  edges.reserve(static_cast<std::size_t>(F.rows()) * 2);
  std::vector<char> referenced(static_cast<std::size_t>(V.rows()), 0);
  std::unordered_map<std::uint64_t, int> face_set;  // hashed sorted triple -> first face
  std::vector<std::array<int, 3>> sorted(static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a == b || b == c || a == c) {
      ++r.degenerate_faces;
    } else {
      const K::Point_3 pa(V(a, 0), V(a, 1), V(a, 2)), pb(V(b, 0), V(b, 1), V(b, 2)),
          pc(V(c, 0), V(c, 1), V(c, 2));
      if (CGAL::collinear(pa, pb, pc)) ++r.degenerate_faces;
    }
    for (int k = 0; k < 3; ++k) {
      const int u = F(f, k), w = F(f, (k + 1) % 3);
      referenced[static_cast<std::size_t>(u)] = 1;
      if (u == w) continue;
      EdgeInfo& e = edges[edge_key(u, w)];
      ++e.count;
      e.balance += u < w ? 1 : -1;
    }
    std::array<int, 3> s = {a, b, c};
    std::sort(s.begin(), s.end());
    sorted[static_cast<std::size_t>(f)] = s;
  }
  {
    std::vector<std::array<int, 3>> all = sorted;
    std::sort(all.begin(), all.end());
    for (std::size_t i = 1; i < all.size(); ++i)
      if (all[i] == all[i - 1]) ++r.duplicate_faces;
  }
  r.edges = static_cast<int>(edges.size());
  for (const auto& [key, e] : edges) {
    if (e.count == 1) ++r.boundary_edges;
    else if (e.count > 2) ++r.nonmanifold_edges;
    else if (e.balance != 0) ++r.inconsistent_edges;
  }
  for (char c : referenced) {
    if (c) ++r.vertices;
    else ++r.unreferenced_vertices;
  }

  // Vertex manifoldness: the link of each vertex (opposite edges of its incident faces) must be
  // connected. Collect link edges per vertex, then a small union-find per vertex.
  {
    const auto nv = static_cast<std::size_t>(V.rows());
    std::vector<int> start(nv + 1, 0);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) ++start[static_cast<std::size_t>(F(f, k)) + 1];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<std::array<int, 2>> link(static_cast<std::size_t>(start[nv]));
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const auto v = static_cast<std::size_t>(F(f, k));
        link[static_cast<std::size_t>(fill[v]++)] = {F(f, (k + 1) % 3), F(f, (k + 2) % 3)};
      }
    std::vector<int> local;
    std::vector<int> parent;
    for (std::size_t v = 0; v < nv; ++v) {
      const int b = start[v], e = start[v + 1];
      if (e - b == 0) continue;
      local.clear();
      for (int i = b; i < e; ++i) {
        local.push_back(link[static_cast<std::size_t>(i)][0]);
        local.push_back(link[static_cast<std::size_t>(i)][1]);
      }
      std::sort(local.begin(), local.end());
      local.erase(std::unique(local.begin(), local.end()), local.end());
      parent.resize(local.size());
      std::iota(parent.begin(), parent.end(), 0);
      auto idx = [&](int x) {
        return static_cast<int>(std::lower_bound(local.begin(), local.end(), x) - local.begin());
      };
      auto find = [&](int x) {
        while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
        return x;
      };
      int groups = static_cast<int>(local.size());
      for (int i = b; i < e; ++i) {
        const int x = find(idx(link[static_cast<std::size_t>(i)][0]));
        const int y = find(idx(link[static_cast<std::size_t>(i)][1]));
        if (x != y) {
          parent[static_cast<std::size_t>(std::max(x, y))] = std::min(x, y);
          --groups;
        }
      }
      if (groups > 1) ++r.nonmanifold_vertices;
    }
  }

  std::vector<int> comp;
  r.components = face_components(F, comp);
  if (r.closed() && r.manifold()) {
    const long chi = static_cast<long>(r.vertices) - r.edges + r.faces;
    r.genus = static_cast<int>((2L * r.components - chi) / 2);
  }
  r.volume = signed_volume(V, F);
  return r;
}

}  // namespace rfeps::pipeline
