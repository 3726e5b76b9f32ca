#pragma once
// Test fixtures for the reconstruction tests: a box and an icosphere mesh, and the clean cube cloud
// with exact normals and edge points placed exactly on the 12 edges.
#include "core/spacing.h"
#include "core/types.h"
#include "gt/sampling.h"

#include <Eigen/Geometry>

#include <array>
#include <map>
#include <utility>
#include <vector>

namespace rfeps::test {

/// Axis-aligned box [lo, hi] as 12 outward triangles.
inline TriangleMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << (i & 1 ? hi[0] : lo[0]), (i & 2 ? hi[1] : lo[1]), (i & 4 ? hi[2] : lo[2]);
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,  // z = -h
      4, 5, 6, 5, 7, 6,     // z = +h
      0, 1, 4, 1, 5, 4,     // y = -h
      2, 6, 3, 3, 6, 7,     // y = +h
      0, 4, 2, 2, 4, 6,     // x = -h
      1, 3, 5, 3, 7, 5;     // x = +h
  return m;
}

/// Axis-aligned box [-h, h]^3.
inline TriangleMesh box_mesh(double h = 0.5) {
  return box_mesh(Eigen::Vector3d::Constant(-h), Eigen::Vector3d::Constant(h));
}

/// Unit-radius icosphere with `levels` subdivisions (vertices on the sphere), outward.
inline TriangleMesh icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> V = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : V) v.normalize();
  std::vector<std::array<int, 3>> F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto m = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      V.push_back((V[static_cast<std::size_t>(a)] + V[static_cast<std::size_t>(b)]).normalized());
      return mid[key] = static_cast<int>(V.size()) - 1;
    };
    std::vector<std::array<int, 3>> G;
    for (const auto& f : F) {
      const int a = m(f[0], f[1]), b = m(f[1], f[2]), c = m(f[2], f[0]);
      G.push_back({f[0], a, c});
      G.push_back({f[1], b, a});
      G.push_back({f[2], c, b});
      G.push_back({a, b, c});
    }
    F = std::move(G);
  }
  TriangleMesh out;
  out.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) out.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  out.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) << F[i][0], F[i][1], F[i][2];
  return out;
}

/// The 12 edges of the box [lo, hi] as segment endpoints.
inline std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> box_edges(const Eigen::Vector3d& lo,
                                                                          const Eigen::Vector3d& hi) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> E;
  for (int axis = 0; axis < 3; ++axis)
    for (int s1 = 0; s1 < 2; ++s1)
      for (int s2 = 0; s2 < 2; ++s2) {
        Eigen::Vector3d a, b;
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        a[axis] = lo[axis];
        b[axis] = hi[axis];
        a[u] = b[u] = s1 ? hi[u] : lo[u];
        a[w] = b[w] = s2 ? hi[w] : lo[w];
        E.emplace_back(a, b);
      }
  return E;
}

/// The 12 edges of [-h,h]^3.
inline std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> cube_edges(double h = 0.5) {
  return box_edges(Eigen::Vector3d::Constant(-h), Eigen::Vector3d::Constant(h));
}

inline double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

/// Clean cube cloud: `n` area-uniform samples with exact normals (label 0), plus edge points
/// (label 2) spaced about delta along each of the 12 edges, corners included once, with the mean
/// of the adjacent face normals. Returns the cloud; `delta_out` receives the samples' spacing.
inline PointCloud box_cloud(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::size_t n,
                            std::uint64_t seed, double* delta_out = nullptr, bool with_edge_points = true) {
  const TriangleMesh box = box_mesh(lo, hi);
  gt::SurfaceSamples s = gt::sample_surface(box, n, seed);
  const double delta = average_spacing(s.P, 6);
  if (delta_out) *delta_out = delta;
  std::vector<Eigen::Vector3d> EP, EN;
  if (with_edge_points) {
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p(c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]);
      EP.push_back(p);
      EN.push_back((p - centre).cwiseSign().normalized());
    }
    for (const auto& [a, b] : box_edges(lo, hi)) {
      const int axis = std::abs(a[0] - b[0]) > 0 ? 0 : (std::abs(a[1] - b[1]) > 0 ? 1 : 2);
      Eigen::Vector3d nrm = (0.5 * (a + b) - centre).cwiseSign();
      nrm[axis] = 0;
      nrm.normalize();
      const int m = static_cast<int>(std::ceil((b[axis] - a[axis]) / delta));
      for (int i = 1; i < m; ++i) {
        Eigen::Vector3d p = a;  // the other coordinates stay exactly on the box
        p[axis] = a[axis] + (b[axis] - a[axis]) * static_cast<double>(i) / m;
        EP.push_back(p);
        EN.push_back(nrm);
      }
    }
  }
  PointCloud c;
  const auto ne = static_cast<Eigen::Index>(EP.size());
  c.P.resize(s.P.rows() + ne, 3);
  c.N.resize(s.P.rows() + ne, 3);
  c.P.topRows(s.P.rows()) = s.P;
  c.N.topRows(s.P.rows()) = s.N;
  for (Eigen::Index i = 0; i < ne; ++i) {
    c.P.row(s.P.rows() + i) = EP[static_cast<std::size_t>(i)].transpose();
    c.N.row(s.P.rows() + i) = EN[static_cast<std::size_t>(i)].transpose();
  }
  c.labels.assign(static_cast<std::size_t>(c.P.rows()), 0);
  for (Eigen::Index i = 0; i < ne; ++i) c.labels[static_cast<std::size_t>(s.P.rows() + i)] = 2;
  return c;
}

/// The cube [-0.5,0.5]^3 cloud.
inline PointCloud cube_cloud(std::size_t n, std::uint64_t seed, double* delta_out = nullptr,
                             bool with_edge_points = true) {
  return box_cloud(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5), n, seed, delta_out,
                   with_edge_points);
}

/// Faces of a cube reconstruction that do not lie in one face plane of [-0.5,0.5]^3 (their
/// vertices are exact cube points, so the test is exact).
inline int straddling_faces(const TriangleMesh& m) {
  int count = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    bool in_one = false;
    for (int axis = 0; axis < 3 && !in_one; ++axis)
      for (double s : {-0.5, 0.5})
        if (m.V(m.F(f, 0), axis) == s && m.V(m.F(f, 1), axis) == s && m.V(m.F(f, 2), axis) == s) in_one = true;
    count += in_one ? 0 : 1;
  }
  return count;
}

}  // namespace rfeps::test
