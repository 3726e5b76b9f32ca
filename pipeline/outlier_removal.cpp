#include "pipeline/outlier_removal.h"

#include "core/knn.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace rfeps::pipeline {

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  return v[m];
}

}  // namespace

OutlierRemovalResult find_outliers(const Points& P) {
  OutlierRemovalResult r;
  const std::size_t n = static_cast<std::size_t>(P.rows());
  r.outlier.assign(n, 0);
  if (n < static_cast<std::size_t>(kOutlierNeighbours) + 1) return r;
  const KdTree tree(P);
  const Neighbourhoods nb = tree.knn_all(kOutlierNeighbours);
  std::vector<double> score(n, 0.0), residual(n, 0.0);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const std::size_t c = nb.count(k);
    if (c == 0) continue;
    double s = 0;
    const double* d2 = nb.dist2_begin(k);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < c; ++j) {
      s += std::sqrt(d2[j]);
      mean += P.row(nb.begin(k)[j]).transpose();
    }
    score[k] = s / static_cast<double>(c);
    mean /= static_cast<double>(c);
    // Distance of the point from the plane of its neighbours (not including itself).
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < c; ++j) {
      const Eigen::Vector3d d = P.row(nb.begin(k)[j]).transpose() - mean;
      C += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    residual[k] = std::abs(es.eigenvectors().col(0).dot(P.row(static_cast<Eigen::Index>(k)).transpose() - mean));
  }
  const auto robust_bound = [&](const std::vector<double>& v, double& median) {
    median = median_of(v);
    std::vector<double> dev(n);
    for (std::size_t i = 0; i < n; ++i) dev[i] = std::abs(v[i] - median);
    return median + kOutlierRobustZ * 1.4826 * median_of(dev);
  };
  // Scores on a log scale: a density that varies over the surface spreads them, and the bound
  // widens with it (a density ratio of 10 changes the scores by sqrt(10)).
  std::vector<double> log_score(n);
  for (std::size_t i = 0; i < n; ++i) log_score[i] = std::log(std::max(score[i], 1e-300));
  double median_log = 0, median_residual = 0;
  const double log_bound = robust_bound(log_score, median_log);
  r.median_score = std::exp(median_log);
  r.threshold = std::max(kOutlierMinRatio * r.median_score, std::exp(log_bound));
  r.residual_threshold = robust_bound(residual, median_residual);
  // The residual bound is at least the local spacing: the median score of the point's neighbours.
  std::vector<double> local(n, 0.0);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    std::vector<double> v;
    for (const int* j = nb.begin(k); j != nb.end(k); ++j) v.push_back(score[static_cast<std::size_t>(*j)]);
    local[k] = median_of(std::move(v));
  }
  for (std::size_t i = 0; i < n; ++i)
    if (score[i] > r.threshold || residual[i] > std::max(r.residual_threshold, kOutlierResidualFloor * local[i])) {
      r.outlier[i] = 1;
      ++r.removed;
    }
  return r;
}

}  // namespace rfeps::pipeline
