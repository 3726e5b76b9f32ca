#include "gt/mesh_checks.h"

#include "core/errors.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <numeric>
#include <tuple>
#include <vector>

namespace rfeps::gt {

namespace {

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
  void unite(int a, int b) { p[static_cast<std::size_t>(find(a))] = find(b); }
};

}  // namespace

MeshReport check_mesh(const TriangleMesh& mesh, double area_eps) {
  mesh.validate("check_mesh");
  MeshReport r;
  const Eigen::Index nf = mesh.F.rows();
  const std::size_t nv = static_cast<std::size_t>(mesh.V.rows());
  r.faces = static_cast<std::size_t>(nf);

  std::vector<char> referenced(nv, 0);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) referenced[static_cast<std::size_t>(mesh.F(f, c))] = 1;
  r.vertices = static_cast<std::size_t>(std::count(referenced.begin(), referenced.end(), 1));
  r.unreferenced_vertices = nv - r.vertices;

  double diag2 = 0;
  if (nv > 0) diag2 = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).squaredNorm();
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

  // Undirected edges from half-edges (lo, hi, forward?, face).
  std::vector<std::tuple<int, int, bool, int>> he;
  he.reserve(static_cast<std::size_t>(3 * nf));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (a == b) continue;
      he.emplace_back(std::min(a, b), std::max(a, b), a < b, static_cast<int>(f));
    }
  std::sort(he.begin(), he.end());
  UnionFind comp(static_cast<std::size_t>(nf));
  for (auto it = he.begin(); it != he.end();) {
    const auto end = std::find_if(it, he.end(), [&](const auto& x) {
      return std::get<0>(x) != std::get<0>(*it) || std::get<1>(x) != std::get<1>(*it);
    });
    ++r.edges;
    const auto k = end - it;
    if (k == 1) ++r.boundary_edges;
    if (k > 2) ++r.nonmanifold_edges;
    if (k == 2 && std::get<2>(*it) == std::get<2>(*(it + 1))) ++r.inconsistent_edges;
    for (auto m = it + 1; m != end; ++m) comp.unite(std::get<3>(*it), std::get<3>(*m));
    it = end;
  }
  for (Eigen::Index f = 0; f < nf; ++f)
    if (comp.find(static_cast<int>(f)) == static_cast<int>(f)) ++r.components;

  // Vertex manifoldness: the faces around v, linked through the edges (v, w) they share, must
  // form a single fan.
  std::vector<std::tuple<int, int, int>> vwf;  // (v, w, face)
  vwf.reserve(static_cast<std::size_t>(6 * nf));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      vwf.emplace_back(v, mesh.F(f, (k + 1) % 3), static_cast<int>(f));
      vwf.emplace_back(v, mesh.F(f, (k + 2) % 3), static_cast<int>(f));
    }
  std::sort(vwf.begin(), vwf.end());
  for (auto it = vwf.begin(); it != vwf.end();) {
    const auto end = std::find_if(it, vwf.end(),
                                  [&](const auto& x) { return std::get<0>(x) != std::get<0>(*it); });
    // Local union-find over the faces of this vertex.
    std::vector<int> faces;
    for (auto m = it; m != end; ++m) faces.push_back(std::get<2>(*m));
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    auto local = [&](int f) {
      return static_cast<int>(std::lower_bound(faces.begin(), faces.end(), f) - faces.begin());
    };
    UnionFind uf(faces.size());
    for (auto m = it; m != end;) {
      const auto n = std::find_if(m, end, [&](const auto& x) { return std::get<1>(x) != std::get<1>(*m); });
      for (auto q = m + 1; q != n; ++q) uf.unite(local(std::get<2>(*m)), local(std::get<2>(*q)));
      m = n;
    }
    std::size_t fans = 0;
    for (std::size_t q = 0; q < faces.size(); ++q)
      if (uf.find(static_cast<int>(q)) == static_cast<int>(q)) ++fans;
    if (fans != 1) ++r.nonmanifold_vertices;
    it = end;
  }
  r.euler = static_cast<long>(r.vertices) - static_cast<long>(r.edges) + static_cast<long>(r.faces);
  return r;
}

}  // namespace rfeps::gt
