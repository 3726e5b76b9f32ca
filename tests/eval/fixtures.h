#pragma once
// Meshes and point sets with known answers for the evaluation tests.

#include "core/random.h"
#include "core/types.h"

#include <array>
#include <map>
#include <vector>

namespace rfeps::eval::test {

/// Closed cube [-s/2, s/2]^3 (centred at `c`), each face an n x n grid of quads split into two
/// triangles, welded and outward-oriented: 6 n^2 2 faces, 6 n^2 + 2 vertices.
inline TriangleMesh make_cube(double s, int n = 1, const Eigen::Vector3d& c = Eigen::Vector3d::Zero()) {
  std::map<std::array<int, 3>, int> id;
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  auto vertex = [&](std::array<int, 3> g) {
    auto it = id.find(g);
    if (it != id.end()) return it->second;
    const int k = static_cast<int>(V.size());
    id.emplace(g, k);
    V.push_back(c + s * Eigen::Vector3d(g[0] / double(n) - 0.5, g[1] / double(n) - 0.5, g[2] / double(n) - 0.5));
    return k;
  };
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const int u = (d + 1) % 3, v = (d + 2) % 3;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          auto at = [&](int i, int j) {
            std::array<int, 3> g{};
            g[d] = side ? n : 0;
            g[u] = i;
            g[v] = j;
            return vertex(g);
          };
          const int p00 = at(a, b), p10 = at(a + 1, b), p11 = at(a + 1, b + 1), p01 = at(a, b + 1);
          if (side) {  // e_u x e_v = e_d: counter-clockwise seen from outside (+d)
            F.emplace_back(p00, p10, p11);
            F.emplace_back(p00, p11, p01);
          } else {
            F.emplace_back(p00, p11, p10);
            F.emplace_back(p00, p01, p11);
          }
        }
    }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  return m;
}

/// The 12 edges of make_cube(s, n, c) as two-point polylines.
inline FeatureCurves cube_edges(double s, const Eigen::Vector3d& c = Eigen::Vector3d::Zero()) {
  FeatureCurves out;
  const double h = s / 2;
  for (int d = 0; d < 3; ++d)
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        Points P(2, 3);
        const int u = (d + 1) % 3, v = (d + 2) % 3;
        for (int e = 0; e < 2; ++e) {
          P(e, d) = c[d] + (e ? h : -h);
          P(e, u) = c[u] + (a ? h : -h);
          P(e, v) = c[v] + (b ? h : -h);
        }
        out.curves.push_back(P);
      }
  return out;
}

/// Concatenates meshes (disjoint union).
inline TriangleMesh merge(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

/// Random triangle soup in [0,1]^3 plus a few degenerate triangles (collinear, repeated vertex).
inline TriangleMesh random_soup(int nf, std::uint64_t seed) {
  SplitMix64 rng(seed);
  TriangleMesh m;
  m.V.resize(3 * nf, 3);
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d c(rng.uniform(), rng.uniform(), rng.uniform());
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      m.V.row(3 * f + k) = (c + 0.3 * d).transpose();
      m.F(f, k) = 3 * f + k;
    }
    if (f % 17 == 5) m.V.row(3 * f + 2) = 0.5 * (m.V.row(3 * f) + m.V.row(3 * f + 1));  // collinear
    if (f % 23 == 7) m.V.row(3 * f + 1) = m.V.row(3 * f);                               // a point pair
  }
  return m;
}

}  // namespace rfeps::eval::test
