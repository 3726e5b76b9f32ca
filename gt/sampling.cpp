#include "gt/sampling.h"

#include "core/errors.h"
#include "core/normalize.h"
#include "core/random.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rfeps::gt {

SurfaceSamples sample_surface(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed) {
  if (mesh.F.rows() == 0) throw InvalidInputError("sample_surface: the mesh has no faces");
  mesh.validate("sample_surface");
  const Eigen::Index nf = mesh.F.rows();
  std::vector<double> cdf(static_cast<std::size_t>(nf));
  std::vector<Eigen::Vector3d> fn(static_cast<std::size_t>(nf));
  double total = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d A = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d B = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d C = mesh.V.row(mesh.F(f, 2)).transpose();
    const Eigen::Vector3d c = (B - A).cross(C - A);
    const double area = 0.5 * c.norm();
    fn[static_cast<std::size_t>(f)] = area > 0 ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d::Zero();
    total += area;
    cdf[static_cast<std::size_t>(f)] = total;
  }
  if (!(total > 0)) throw InvalidInputError("sample_surface: the mesh has zero total area");

  SurfaceSamples s;
  s.P.resize(static_cast<Eigen::Index>(n), 3);
  s.N.resize(static_cast<Eigen::Index>(n), 3);
  s.face.resize(n);
  // One independent stream per sample: the result does not depend on the thread count.
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
    SplitMix64 rng(derive_seed(seed, 0x73616d706c65ULL, static_cast<std::uint64_t>(i)));
    const double t = rng.uniform() * total;
    // First face whose cumulative area exceeds t; zero-area faces have an empty interval and are
    // never chosen (upper_bound skips equal cumulative values).
    auto it = std::upper_bound(cdf.begin(), cdf.end(), t);
    if (it == cdf.end()) it = std::prev(cdf.end());
    while (fn[static_cast<std::size_t>(it - cdf.begin())].squaredNorm() == 0 && it != cdf.begin()) --it;
    const Eigen::Index f = it - cdf.begin();
    double u = rng.uniform(), v = rng.uniform();
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    const Eigen::RowVector3d A = mesh.V.row(mesh.F(f, 0));
    const Eigen::RowVector3d B = mesh.V.row(mesh.F(f, 1));
    const Eigen::RowVector3d C = mesh.V.row(mesh.F(f, 2));
    s.P.row(i) = A + u * (B - A) + v * (C - A);
    s.N.row(i) = fn[static_cast<std::size_t>(f)].transpose();
    s.face[static_cast<std::size_t>(i)] = static_cast<int>(f);
  }
  return s;
}

void add_gaussian_noise(Points& P, double sigma, std::uint64_t seed) {
  if (!(sigma >= 0) || !std::isfinite(sigma))
    throw InvalidInputError("add_gaussian_noise: sigma must be finite and >= 0");
  if (sigma == 0) return;
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    SplitMix64 rng(derive_seed(seed, 0x6e6f697365ULL, static_cast<std::uint64_t>(i)));
    std::normal_distribution<double> g(0.0, sigma);
    for (int c = 0; c < 3; ++c) P(i, c) += g(rng);
  }
}

double noise_sigma(double level, const Points& reference) {
  if (!(level >= 0) || !std::isfinite(level))
    throw InvalidInputError("noise level must be finite and >= 0, got " + std::to_string(level));
  if (level == 0) return 0;
  return level * bounding_box_diagonal(reference);
}

}  // namespace rfeps::gt
