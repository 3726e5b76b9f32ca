#pragma once
// Analytic test shapes for the consolidation tests: prisms (box, L-shaped block, wedges) as small
// triangle meshes with their exact sharp edges, and brute-force distances to them. Header-only,
// test code.

#include "core/types.h"
#include "gt/sampling.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rfeps::test {

struct Segment {
  Eigen::Vector3d a, b;
};

struct AnalyticShape {
  std::string name;
  TriangleMesh mesh;
  std::vector<Segment> edges;  // every sharp edge
};

// Prism over a CCW polygon `poly` (x,y) between z0 and z1. The cap is fanned from vertex `fan`
// (the polygon must be star-shaped from it). Every polygon edge at both caps and every vertical
// edge is sharp.
inline AnalyticShape prism(const std::string& name, const std::vector<Eigen::Vector2d>& poly, double z0, double z1,
                           int fan = 0) {
  AnalyticShape s;
  s.name = name;
  const int m = static_cast<int>(poly.size());
  s.mesh.V.resize(2 * m, 3);
  for (int k = 0; k < m; ++k) {
    s.mesh.V.row(k) << poly[static_cast<std::size_t>(k)].x(), poly[static_cast<std::size_t>(k)].y(), z0;
    s.mesh.V.row(m + k) << poly[static_cast<std::size_t>(k)].x(), poly[static_cast<std::size_t>(k)].y(), z1;
  }
  std::vector<Eigen::Vector3i> F;
  for (int k = 0; k < m; ++k) {
    const int a = k, b = (k + 1) % m;
    F.emplace_back(a, b, m + b);
    F.emplace_back(a, m + b, m + a);
  }
  for (int t = 1; t + 1 < m; ++t) {
    const int a = (fan + t) % m, b = (fan + t + 1) % m;
    F.emplace_back(m + fan, m + a, m + b);  // top, +z
    F.emplace_back(fan, b, a);              // bottom, -z
  }
  s.mesh.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) s.mesh.F.row(static_cast<Eigen::Index>(f)) = F[f].transpose();
  for (int k = 0; k < m; ++k) {
    const int b = (k + 1) % m;
    s.edges.push_back({s.mesh.V.row(k).transpose(), s.mesh.V.row(b).transpose()});
    s.edges.push_back({s.mesh.V.row(m + k).transpose(), s.mesh.V.row(m + b).transpose()});
    s.edges.push_back({s.mesh.V.row(k).transpose(), s.mesh.V.row(m + k).transpose()});
  }
  return s;
}

inline AnalyticShape box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& name = "box") {
  return prism(name, {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}}, lo.z(), hi.z());
}

// A closed box [lo, hi] with a wall `t` thick: the outer box and, facing inward, the box inset by t
// (two components). Its walls are two sheets t apart with opposite outward normals.
inline AnalyticShape hollow_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double t,
                                const std::string& name = "hollow_box") {
  AnalyticShape s = box(lo, hi, name);
  const AnalyticShape in = box(lo + Eigen::Vector3d::Constant(t), hi - Eigen::Vector3d::Constant(t));
  const Eigen::Index nv = s.mesh.V.rows(), nf = s.mesh.F.rows();
  s.mesh.V.conservativeResize(nv + in.mesh.V.rows(), 3);
  s.mesh.V.bottomRows(in.mesh.V.rows()) = in.mesh.V;
  s.mesh.F.conservativeResize(nf + in.mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < in.mesh.F.rows(); ++f)
    s.mesh.F.row(nf + f) << in.mesh.F(f, 0) + static_cast<int>(nv), in.mesh.F(f, 2) + static_cast<int>(nv),
        in.mesh.F(f, 1) + static_cast<int>(nv);  // reversed: the inner faces look into the cavity
  s.edges.insert(s.edges.end(), in.edges.begin(), in.edges.end());
  return s;
}

inline AnalyticShape cube() { return box(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5), "cube"); }

// An L-shaped block 1 x 1 x 0.5 with a 0.5 x 0.5 notch: convex and concave 90-degree edges.
inline AnalyticShape lblock() {
  return prism("block", {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.0}, {0.0, 0.0}, {0.0, 0.5}, {-0.5, 0.5}}, -0.25, 0.25,
               /*fan=*/3);
}

// A triangular prism whose cross-section has apex angle `deg` (the dihedral angle of its apex
// edge); the two other vertical edges have dihedral angles (180 - deg) / 2.
inline AnalyticShape wedge(double deg) {
  const double h = 0.5 * deg * M_PI / 180.0;
  return prism("wedge" + std::to_string(static_cast<int>(deg)),
               {{0, 0}, {std::cos(h), -std::sin(h)}, {std::cos(h), std::sin(h)}}, 0.0, 0.6);
}

inline AnalyticShape by_name(const std::string& n) {
  if (n == "cube") return cube();
  if (n == "block") return lblock();
  if (n.rfind("wedge", 0) == 0) return wedge(std::stod(n.substr(5)));
  throw std::invalid_argument("unknown analytic shape " + n);
}

inline double point_segment_distance(const Eigen::Vector3d& p, const Segment& s) {
  const Eigen::Vector3d d = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (s.a + t * d - p).norm();
}

// Closest point on triangle (Ericson, Real-Time Collision Detection 5.1.5).
inline Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1.0 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

// Distance to the surface and the normal of the nearest face.
inline double distance_to_mesh(const AnalyticShape& s, const Eigen::Vector3d& p, Eigen::Vector3d* normal = nullptr) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = s.mesh.V.row(s.mesh.F(f, 0)).transpose(), b = s.mesh.V.row(s.mesh.F(f, 1)).transpose(),
                          c = s.mesh.V.row(s.mesh.F(f, 2)).transpose();
    const double d = (closest_on_triangle(p, a, b, c) - p).norm();
    if (d < best) {
      best = d;
      if (normal) *normal = (b - a).cross(c - a).normalized();
    }
  }
  return best;
}

inline double distance_to_edges(const AnalyticShape& s, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& e : s.edges) best = std::min(best, point_segment_distance(p, e));
  return best;
}

// distance_to_mesh for many queries: the faces' bounding spheres, computed once, skip the faces
// that cannot be nearer than the best so far. Same faces in the same order with the same tests,
// so the same answers (test: AnalyticShapes.NearestFaceMatchesDistanceToMesh).
class NearestFace {
 public:
  explicit NearestFace(const AnalyticShape& s) : s_(s) {
    for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f) {
      const Eigen::Vector3d a = s.mesh.V.row(s.mesh.F(f, 0)).transpose(), b = s.mesh.V.row(s.mesh.F(f, 1)).transpose(),
                            c = s.mesh.V.row(s.mesh.F(f, 2)).transpose();
      const Eigen::Vector3d m = (a + b + c) / 3.0;
      centre_.push_back(m);
      radius_.push_back(std::max({(a - m).norm(), (b - m).norm(), (c - m).norm()}));
    }
  }
  double operator()(const Eigen::Vector3d& p, Eigen::Vector3d* normal = nullptr) const {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < s_.mesh.F.rows(); ++f) {
      const auto uf = static_cast<std::size_t>(f);
      if ((p - centre_[uf]).norm() - radius_[uf] >= best) continue;  // no point of the face is nearer
      const Eigen::Vector3d a = s_.mesh.V.row(s_.mesh.F(f, 0)).transpose(),
                            b = s_.mesh.V.row(s_.mesh.F(f, 1)).transpose(),
                            c = s_.mesh.V.row(s_.mesh.F(f, 2)).transpose();
      const double d = (closest_on_triangle(p, a, b, c) - p).norm();
      if (d < best) {
        best = d;
        if (normal) *normal = (b - a).cross(c - a).normalized();
      }
    }
    return best;
  }

 private:
  const AnalyticShape& s_;
  std::vector<Eigen::Vector3d> centre_;
  std::vector<double> radius_;
};

inline double mean_squared_distance(const AnalyticShape& s, const Points& P, Eigen::Index first = 0,
                                    Eigen::Index count = -1) {
  if (count < 0) count = P.rows() - first;
  const NearestFace nearest(s);
  double sum = 0;
  for (Eigen::Index i = first; i < first + count; ++i) {
    const double d = nearest(P.row(i).transpose());
    sum += d * d;
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

// Sorted parameters (arc length from e.a, clamped to [0, |e|]) of the points of E within `tube`
// of edge e, with both ends (0 and |e|) included.
inline std::vector<double> edge_parameters(const Segment& e, const Points& E, double tube) {
  const Eigen::Vector3d d = e.b - e.a;
  const double len = d.norm();
  std::vector<double> t = {0.0, len};
  for (Eigen::Index i = 0; i < E.rows(); ++i)
    if (point_segment_distance(E.row(i).transpose(), e) <= tube)
      t.push_back(std::clamp((E.row(i).transpose() - e.a).dot(d) / len, 0.0, len));
  std::sort(t.begin(), t.end());
  return t;
}

// Largest gap (including both ends) along each edge between the parameters of the points within
// `tube` of it; the maximum over all edges.
inline double largest_edge_gap(const AnalyticShape& s, const Points& E, double tube) {
  double worst = 0;
  for (const Segment& e : s.edges) {
    const std::vector<double> t = edge_parameters(e, E, tube);
    for (std::size_t k = 1; k < t.size(); ++k) worst = std::max(worst, t[k] - t[k - 1]);
  }
  return worst;
}

struct SampledShape {
  AnalyticShape shape;
  PointCloud cloud;  // positions (noisy), exact normals of the source faces
};

inline SampledShape sample(const AnalyticShape& s, std::size_t n, double noise_level, std::uint64_t seed) {
  SampledShape out{s, {}};
  gt::SurfaceSamples smp = gt::sample_surface(s.mesh, n, seed);
  const double sigma = gt::noise_sigma(noise_level, s.mesh.V);
  if (sigma > 0) gt::add_gaussian_noise(smp.P, sigma, seed ^ 0x6e6f697365ULL);
  out.cloud.P = std::move(smp.P);
  out.cloud.N = std::move(smp.N);
  return out;
}

}  // namespace rfeps::test

namespace rfeps::test {

// Fraction of the total sharp-edge length NOT inside a gap longer than `max_gap` between
// consecutive points (within `tube` of the edge) or the edge ends.
inline double covered_fraction(const AnalyticShape& s, const Points& E, double tube, double max_gap) {
  double total = 0, uncovered = 0;
  for (const Segment& e : s.edges) {
    total += (e.b - e.a).norm();
    const std::vector<double> t = edge_parameters(e, E, tube);
    for (std::size_t k = 1; k < t.size(); ++k)
      if (t[k] - t[k - 1] > max_gap) uncovered += t[k] - t[k - 1];
  }
  return total > 0 ? 1.0 - uncovered / total : 0.0;
}

}  // namespace rfeps::test
