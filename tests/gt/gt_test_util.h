#pragma once
// Helpers shared by the gt tests.

#include "core/types.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <vector>

namespace rfeps::gt::testing {

using EdgeSet = std::set<std::array<int, 2>>;

inline EdgeSet mesh_edges(const TriangleMesh& m) {
  EdgeSet E;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      E.insert({std::min(a, b), std::max(a, b)});
    }
  return E;
}

// Vertex index by exact position.
inline std::map<std::array<double, 3>, int> vertex_index(const TriangleMesh& m) {
  std::map<std::array<double, 3>, int> idx;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) idx[{m.V(i, 0), m.V(i, 1), m.V(i, 2)}] = static_cast<int>(i);
  return idx;
}

// The mesh edges traversed by the curves; returns false (and stops) when a curve point is not a
// mesh vertex or two consecutive points are not joined by a mesh edge.
inline bool curve_edges(const TriangleMesh& m, const FeatureCurves& fc, EdgeSet& out) {
  const auto idx = vertex_index(m);
  const EdgeSet E = mesh_edges(m);
  for (const auto& c : fc.curves) {
    int prev = -1;
    for (Eigen::Index i = 0; i < c.rows(); ++i) {
      auto it = idx.find({c(i, 0), c(i, 1), c(i, 2)});
      if (it == idx.end()) return false;
      if (prev >= 0) {
        const std::array<int, 2> e{std::min(prev, it->second), std::max(prev, it->second)};
        if (!E.count(e)) return false;
        out.insert(e);
      }
      prev = it->second;
    }
  }
  return true;
}

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
inline double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

inline double face_area(const TriangleMesh& m, Eigen::Index f) {
  const Eigen::Vector3d A = m.V.row(m.F(f, 0)).transpose();
  const Eigen::Vector3d B = m.V.row(m.F(f, 1)).transpose();
  const Eigen::Vector3d C = m.V.row(m.F(f, 2)).transpose();
  return 0.5 * (B - A).cross(C - A).norm();
}

// Upper critical value of the chi-square distribution with `df` degrees of freedom at the
// standard-normal quantile z (z = 3.09: p = 0.001), Wilson-Hilferty approximation.
inline double chi2_critical(double df, double z = 3.09) {
  const double h = 2.0 / (9.0 * df);
  return df * std::pow(1.0 - h + z * std::sqrt(h), 3.0);
}

}  // namespace rfeps::gt::testing
