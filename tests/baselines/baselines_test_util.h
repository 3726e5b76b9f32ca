#pragma once
// Helpers shared by the baseline tests: sampled inputs, exact distances to the analytic shapes,
// a symmetric sample-based Chamfer distance.

#include "core/knn.h"
#include "core/types.h"
#include "gt/mesh_checks.h"
#include "gt/sampling.h"
#include "gt/shapes.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace rfeps::baselines::testing {

// `n` samples of a built-in shape with exact normals, plus Gaussian noise of `level` x bbox
// diagonal (0.005 = the paper's 0.5%).
inline PointCloud sampled(const std::string& shape, std::size_t n, double level, std::uint64_t seed) {
  const gt::ShapeModel m = gt::make_shape(shape);
  gt::SurfaceSamples s = gt::sample_surface(m.mesh, n, seed);
  if (level > 0) gt::add_gaussian_noise(s.P, gt::noise_sigma(level, m.mesh.V), seed + 1);
  PointCloud pc;
  pc.P = s.P;
  pc.N = s.N;
  return pc;
}

// Exact distance to the surface of the cube [-0.5,0.5]^3.
inline double cube_distance(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p.cwiseAbs() - Eigen::Vector3d::Constant(0.5);
  if ((q.array() <= 0).all()) return -q.maxCoeff();
  return q.cwiseMax(0.0).norm();
}
// Exact distance to the sphere of radius 0.5 about the origin.
inline double sphere_distance(const Eigen::Vector3d& p) { return std::abs(p.norm() - 0.5); }
// Exact distance to the surface of the capped cylinder x^2 + y^2 <= 0.25, |z| <= 0.5.
inline double cylinder_distance(const Eigen::Vector3d& p) {
  const double dr = std::hypot(p.x(), p.y()) - 0.5, dz = std::abs(p.z()) - 0.5;
  if (dr <= 0 && dz <= 0) return -std::max(dr, dz);
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
}
inline std::function<double(const Eigen::Vector3d&)> shape_distance(const std::string& shape) {
  if (shape == "cube") return cube_distance;
  if (shape == "sphere") return sphere_distance;
  return cylinder_distance;
}

// Mean squared exact distance of the rows of P to the shape's surface.
inline double mean_sq_distance(const Points& P, const std::string& shape) {
  const auto dist = shape_distance(shape);
  double s = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double d = dist(P.row(i).transpose());
    s += d * d;
  }
  return s / double(std::max<Eigen::Index>(P.rows(), 1));
}

// Symmetric Chamfer distance between two sample sets: mean squared nearest-neighbour distance
// A -> B plus B -> A (the METRICS.md convention).
inline double chamfer(const Points& A, const Points& B) {
  const KdTree ta(A), tb(B);
  std::vector<int> idx;
  std::vector<double> d2;
  double sab = 0, sba = 0;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    tb.knn(A.row(i).transpose(), 1, idx, d2);
    sab += d2[0];
  }
  for (Eigen::Index i = 0; i < B.rows(); ++i) {
    ta.knn(B.row(i).transpose(), 1, idx, d2);
    sba += d2[0];
  }
  return sab / double(A.rows()) + sba / double(B.rows());
}

// CD between `n` samples of `mesh` and `n` samples of the GT shape.
inline double mesh_chamfer(const TriangleMesh& mesh, const std::string& shape, std::size_t n) {
  const gt::ShapeModel m = gt::make_shape(shape);
  return chamfer(gt::sample_surface(mesh, n, 101).P, gt::sample_surface(m.mesh, n, 202).P);
}

// The expected CD of two independent uniform n-samplings of the same surface of area `area`:
// for a Poisson process of density rho in the plane E[d_NN^2] = 1 / (pi rho), in each direction.
inline double sampling_chamfer(double area, std::size_t n) {
  return 2.0 * area / (M_PI * double(n));
}

// Fraction of the area of `m`, projected onto the reference normal (the mean of the reference
// normals `N` of each face's three vertices; rows of N belong to the rows of m.V), that faces the
// same way as the reference. Faces standing on edge to the surface (zig-zags of a noisy
// interpolant) weigh little. For an open mesh (where the signed volume means nothing) this
// measures outward orientation.
inline double oriented_area_fraction(const TriangleMesh& m, const Points& N) {
  double agree = 0, total = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d A = m.V.row(m.F(f, 0)).transpose(), B = m.V.row(m.F(f, 1)).transpose(),
                          C = m.V.row(m.F(f, 2)).transpose();
    const Eigen::Vector3d n2a = (B - A).cross(C - A);
    const Eigen::Vector3d ref = (N.row(m.F(f, 0)) + N.row(m.F(f, 1)) + N.row(m.F(f, 2))).transpose();
    if (!(ref.norm() > 0)) continue;
    const double projected = n2a.dot(ref.normalized());
    total += std::abs(projected);
    if (projected > 0) agree += projected;
  }
  return total > 0 ? agree / total : 0;
}

}  // namespace rfeps::baselines::testing
