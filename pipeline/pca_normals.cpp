#include "pipeline/pca_normals.h"

#include "core/errors.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rfeps::pipeline {

Points pca_normals(const Points& P, const Neighbourhoods& nb) {
  std::vector<double> residual;
  return pca_normals(P, nb, residual);
}

void fit_balls(const Points& P, const Neighbourhoods& nb, Points& N, std::vector<double>& residual, Points* C,
               std::vector<double>* variance) {
  const Eigen::Index n = P.rows();
  N.resize(n, 3);
  if (C) *C = P;
  residual.assign(static_cast<std::size_t>(n), 1.0);
  if (variance) variance->assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const std::size_t k = nb.count(s);
    if (k < 3) {
      N.row(i) << 0, 0, 1;
      continue;
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const int* j = nb.begin(s); j != nb.end(s); ++j) c += P.row(*j).transpose();
    c /= static_cast<double>(k);
    if (C) C->row(i) = c.transpose();
    Eigen::Matrix3d Cv = Eigen::Matrix3d::Zero();
    for (const int* j = nb.begin(s); j != nb.end(s); ++j) {
      const Eigen::Vector3d d = P.row(*j).transpose() - c;
      Cv.noalias() += d * d.transpose();
    }
    // The variance by the iterative solver on the covariance itself: computeDirect's closed-form
    // roots leave ~1e-20 of the trace where the exact smallest eigenvalue is 0 (a noise-free plane).
    if (variance)
      (*variance)[s] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Cv / static_cast<double>(k),
                                                                      Eigen::EigenvaluesOnly)
                           .eigenvalues()(0);
    // Scale to O(1) so the direct (closed-form) eigen solver keeps its accuracy.
    const double tr = Cv.trace();
    if (!(tr > 0)) {
      N.row(i) << 0, 0, 1;
      continue;
    }
    Cv /= tr;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(Cv);
    Eigen::Vector3d v = es.eigenvectors().col(0);
    // computeDirect loses accuracy when the two smallest eigenvalues are close; polish with
    // one iterative solve in that rare case.
    if (es.eigenvalues()(1) - es.eigenvalues()(0) < 1e-6) {
      es.compute(Cv);
      v = es.eigenvectors().col(0);
    }
    N.row(i) = v.normalized().transpose();
    residual[s] = std::max(0.0, es.eigenvalues()(0));  // Cv has unit trace
  }
}

std::vector<int> best_balls(const Neighbourhoods& nb, const std::vector<double>& residual) {
  const std::size_t n = nb.size();
  std::vector<int> best(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    int b = static_cast<int>(i);
    for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
      const double rj = residual[static_cast<std::size_t>(*j)], rb = residual[static_cast<std::size_t>(b)];
      if (rj < rb || (rj == rb && *j < b)) b = *j;
    }
    best[i] = b;
  }
  return best;
}

Points pca_normals(const Points& P, const Neighbourhoods& nb, std::vector<double>& residual) {
  Points N;
  fit_balls(P, nb, N, residual, nullptr);
  return N;
}

std::vector<double> ball_plane_variance(const Points& P, const Neighbourhoods& nb) {
  Points N;
  std::vector<double> residual, variance;
  fit_balls(P, nb, N, residual, nullptr, &variance);
  return variance;
}

HeightQuadric fit_height_quadric(const Points& P, const int* first, const int* last, const Eigen::Vector3d& n,
                                 double f_min) {
  HeightQuadric f;
  const auto k = static_cast<std::size_t>(last - first);
  if (k < 8) return f;  // 6 unknowns: too few points for a meaningful comparison with the plane
  for (const int* j = first; j != last; ++j) f.c += P.row(*j).transpose();
  f.c /= static_cast<double>(k);
  for (const int* j = first; j != last; ++j) f.scale = std::max(f.scale, (P.row(*j).transpose() - f.c).norm());
  if (!(f.scale > 0)) return f;
  f.n = n;
  f.e1 = f.n.unitOrthogonal();
  f.e2 = f.n.cross(f.e1);
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  double hh = 0;  // heights over the plane through c
  for (const int* j = first; j != last; ++j) {
    const Eigen::Vector3d d = (P.row(*j).transpose() - f.c) / f.scale;
    const double u = d.dot(f.e1), v = d.dot(f.e2), h = d.dot(f.n);
    Eigen::Matrix<double, 6, 1> m;
    m << u * u, u * v, v * v, u, v, 1;
    A.noalias() += m * m.transpose();
    rhs += h * m;
    hh += h * h;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
  if (ldlt.info() != Eigen::Success) return f;
  f.x = ldlt.solve(rhs);
  if (!f.x.allFinite()) return f;
  // The best plane h = x3 u + x4 v + x5: the lower right 3x3 block.
  const Eigen::LDLT<Eigen::Matrix3d> lin(A.bottomRightCorner<3, 3>());
  if (lin.info() != Eigen::Success) return f;
  const Eigen::Vector3d xl = lin.solve(rhs.tail<3>());
  if (!xl.allFinite()) return f;
  const double plane_rss = std::max(0.0, hh - xl.dot(rhs.tail<3>()));
  const double quadric_rss = std::max(0.0, hh - f.x.dot(rhs));
  // Curved only when the quadric's 3 extra unknowns explain significantly more than noise would:
  // F ~ F(3, k - 6) on a noisy plane.
  f.curved = plane_rss > 1e-14 * static_cast<double>(k) &&
             (plane_rss - quadric_rss) * static_cast<double>(k - 6) > 3 * f_min * quadric_rss;
  return f;
}

bool HeightQuadric::normal_at(const Eigen::Vector3d& p, Eigen::Vector3d& out) const {
  constexpr double kMaxTiltTan2 = 1.0;  // tan^2(45 degrees)
  if (!curved) return false;
  const Eigen::Vector3d d = (p - c) / scale;
  const double u = d.dot(e1), v = d.dot(e2);
  const double hu = 2 * x(0) * u + x(1) * v + x(3), hv = x(1) * u + 2 * x(2) * v + x(4);
  if (hu * hu + hv * hv > kMaxTiltTan2) return false;
  out = (n - hu * e1 - hv * e2).normalized();
  return true;
}

namespace {

// sharp_pca_normals' curvature correction (see pca_normals.h): a quadric height field over the
// best ball's PCA frame, evaluated at p_i, where it fits much better than the plane. One fit per
// ball that is some point's best (many points share one), then one evaluation per point.
void curvature_correct(const Points& P, const Neighbourhoods& nb, const Points& N0, const std::vector<int>& best,
                       double f_min, Points& N) {
  const std::size_t np = static_cast<std::size_t>(P.rows());
  std::vector<int> slot(np, -1), balls;
  for (std::size_t i = 0; i < np; ++i) {
    const auto b = static_cast<std::size_t>(best[i]);
    if (slot[b] < 0) {
      slot[b] = static_cast<int>(balls.size());
      balls.push_back(static_cast<int>(b));
    }
  }
  std::vector<HeightQuadric> fits(balls.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t t = 0; t < static_cast<std::ptrdiff_t>(balls.size()); ++t) {
    const auto sb = static_cast<std::size_t>(balls[static_cast<std::size_t>(t)]);
    fits[static_cast<std::size_t>(t)] =
        fit_height_quadric(P, nb.begin(sb), nb.end(sb), N0.row(static_cast<Eigen::Index>(sb)).transpose(), f_min);
  }
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const HeightQuadric& f =
        fits[static_cast<std::size_t>(slot[static_cast<std::size_t>(best[static_cast<std::size_t>(i)])])];
    Eigen::Vector3d m;
    if (f.normal_at(P.row(i).transpose(), m)) N.row(i) = m.transpose();
  }
}

}  // namespace

Points sharp_pca_normals(const Points& P, const Neighbourhoods& nb, double curvature_f) {
  if (!(curvature_f >= 0) || !std::isfinite(curvature_f))
    throw InvalidInputError("sharp_pca_normals: curvature_f must be finite and >= 0");
  std::vector<double> residual;
  Points N0;
  fit_balls(P, nb, N0, residual, nullptr);
  const std::vector<int> best = best_balls(nb, residual);
  Points N(P.rows(), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) N.row(i) = N0.row(best[static_cast<std::size_t>(i)]);
  if (curvature_f > 0) curvature_correct(P, nb, N0, best, curvature_f, N);
  return N;
}

}  // namespace rfeps::pipeline
