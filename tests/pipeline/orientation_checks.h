#pragma once
// Orientation diagnostics of estimated normals against the GT normals of sampled test shapes
// (test code, header-only): each point's normal n is compared with the normal g of the face it
// was sampled from and split into
//   agree      n . g > 0,
//   ambiguous  -0.5 <= n . g <= 0 (near an edge the normal of the other face is a legitimate
//              sharp normal: n . g = cos(angle between the face normals), e.g. 0 at a 90-degree
//              edge; not an orientation error),
//   flip       n . g < -0.5 (clear flips), further split by the distance of the point to the GT
//              feature curves, and into "inward": flips that no GT face within `band` of the
//              point supports (n . n_f <= 0.5 for every such face n_f). A point on face A near an
//              acute edge that got face B's correctly oriented normal has n . g = cos(angle
//              between the normals) < -0.5, but is not inward.

#include "core/types.h"
#include "gt/shapes.h"
#include "tests/pipeline/analytic_shapes.h"

#include <array>
#include <string>
#include <vector>

namespace rfeps::test {

// A built-in GT model (gt::make_shape) as a test shape: its mesh and its feature polylines as
// segments. Names prefixed "analytic:" give the tests' analytic prisms instead.
inline AnalyticShape builtin_shape(const std::string& name) {
  if (name.rfind("analytic:", 0) == 0) return by_name(name.substr(9));
  const gt::ShapeModel m = gt::make_shape(name);
  AnalyticShape s;
  s.name = name;
  s.mesh = m.mesh;
  for (const auto& c : m.features.curves)
    for (Eigen::Index k = 0; k + 1 < c.rows(); ++k) s.edges.push_back({c.row(k).transpose(), c.row(k + 1).transpose()});
  return s;
}

// Removes the samples whose source face's outward normal has a z component of at least 0.9 (the
// lid of a box): an open surface whose floor's rays escape both ways.
inline void remove_top_faces(SampledShape& s) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < s.cloud.P.rows(); ++i)
    if (s.cloud.N(i, 2) < 0.9) keep.push_back(i);
  Points P(static_cast<Eigen::Index>(keep.size()), 3), N(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t k = 0; k < keep.size(); ++k) {
    P.row(static_cast<Eigen::Index>(k)) = s.cloud.P.row(keep[k]);
    N.row(static_cast<Eigen::Index>(k)) = s.cloud.N.row(keep[k]);
  }
  s.cloud.P = std::move(P);
  s.cloud.N = std::move(N);
}

struct OrientationBreakdown {
  std::size_t points = 0;
  std::size_t agree = 0;      // n . g > 0
  std::size_t ambiguous = 0;  // -0.5 <= n . g <= 0
  std::size_t flip = 0;       // n . g < -0.5
  std::size_t flip_outside = 0;     // flips farther than `band` from the GT feature curves
  std::size_t outside = 0;          // points farther than `band` from the GT feature curves
  std::size_t inward = 0;           // flips no GT face within `band` supports
  // Oracle floor of flip_outside: points farther than `band` from the GT curves whose nearest GT
  // face has a normal n_f with n_f . g < -0.5. Under isotropic Gaussian noise of equal density on
  // both sheets the nearest face is the most probable source face of a position, so no normal
  // computed from the positions alone can have fewer sampled-from-face flips than this on average.
  std::size_t oracle_flip_outside = 0;
  // Flips by distance to the GT curves in units of delta: [0,1), [1,2), [2,4), [4,8), >= 8.
  std::array<std::size_t, 5> flip_by_distance{};
  double agree_fraction() const { return points ? double(agree) / double(points) : 0.0; }
  double flip_fraction() const { return points ? double(flip) / double(points) : 0.0; }
  double ambiguous_fraction() const { return points ? double(ambiguous) / double(points) : 0.0; }
  double flip_outside_fraction() const { return outside ? double(flip_outside) / double(outside) : 0.0; }
  double inward_fraction() const { return points ? double(inward) / double(points) : 0.0; }
  double oracle_flip_outside_fraction() const { return outside ? double(oracle_flip_outside) / double(outside) : 0.0; }
};

// `P`: #P by 3 positions the distances are measured from (the input samples), `N`: #P by 3
// estimated normals, `G`: #P by 3 GT normals; `band` = 2 delta by default.
inline OrientationBreakdown orientation_breakdown(const AnalyticShape& s, const Points& P, const Points& N,
                                                  const Points& G, double delta, double band_in_delta = 2.0) {
  OrientationBreakdown b;
  b.points = static_cast<std::size_t>(P.rows());
  const double band = band_in_delta * delta;
  std::vector<Eigen::Vector3d> fn(static_cast<std::size_t>(s.mesh.F.rows()));
  for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = s.mesh.V.row(s.mesh.F(f, 0)).transpose(), bb = s.mesh.V.row(s.mesh.F(f, 1)).transpose(),
                          c = s.mesh.V.row(s.mesh.F(f, 2)).transpose();
    fn[static_cast<std::size_t>(f)] = (bb - a).cross(c - a).normalized();
  }
  const NearestFace nearest(s);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    const double dot = N.row(i).dot(G.row(i));
    const double de = distance_to_edges(s, p);
    const bool out = de > band;
    b.outside += out;
    if (out) {
      Eigen::Vector3d nearest_normal = Eigen::Vector3d::Zero();  // stays 0 for a mesh without faces
      nearest(p, &nearest_normal);
      b.oracle_flip_outside += nearest_normal.dot(G.row(i).transpose()) < -0.5;
    }
    if (dot > 0) {
      ++b.agree;
      continue;
    }
    if (dot >= -0.5) {
      ++b.ambiguous;
      continue;
    }
    ++b.flip;
    b.flip_outside += out;
    const double u = de / delta;
    b.flip_by_distance[u < 1 ? 0 : u < 2 ? 1 : u < 4 ? 2 : u < 8 ? 3 : 4] += 1;
    bool supported = false;
    for (Eigen::Index f = 0; f < s.mesh.F.rows() && !supported; ++f) {
      if (N.row(i).dot(fn[static_cast<std::size_t>(f)].transpose()) <= 0.5) continue;
      const Eigen::Vector3d a = s.mesh.V.row(s.mesh.F(f, 0)).transpose(),
                            bb = s.mesh.V.row(s.mesh.F(f, 1)).transpose(),
                            c = s.mesh.V.row(s.mesh.F(f, 2)).transpose();
      supported = (closest_on_triangle(p, a, bb, c) - p).norm() <= band;
    }
    b.inward += !supported;
  }
  return b;
}

}  // namespace rfeps::test
