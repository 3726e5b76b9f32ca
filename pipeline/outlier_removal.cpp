#include "pipeline/outlier_removal.h"

#include "core/knn.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>

namespace rfeps::pipeline {

namespace {

constexpr int kK = kOutlierNeighbours;

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  return v[m];
}

/// median(v) + z x 1.4826 MAD(v): a robust upper bound of the values of v.
double robust_bound(const std::vector<double>& v, double z, double* median) {
  *median = median_of(v);
  std::vector<double> dev(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) dev[i] = std::abs(v[i] - *median);
  return *median + z * 1.4826 * median_of(std::move(dev));
}

/// Median of the first c values of a (c <= kK; the mean of the two middle ones when c is even).
double small_median(const double* a, std::size_t c) {
  std::array<double, kK> v{};
  std::copy(a, a + c, v.begin());
  const std::size_t m = c / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.begin() + static_cast<std::ptrdiff_t>(c));
  if (c % 2) return v[m];
  return 0.5 * (v[m] + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)));
}

struct Plane {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double spread = 0;  ///< RMS distance of the fitted points from the plane (3 degrees of freedom taken)
  double distance(const Eigen::Vector3d& q) const { return std::abs(normal.dot(q - centre)); }
};

/// Least-squares plane of the neighbours of point k whose bit is set in `use` (all bits: all of
/// them). The point itself is never among them.
Plane fit_plane(const Points& P, const Neighbourhoods& nb, std::size_t k, std::uint32_t use) {
  Plane pl;
  const std::size_t c = nb.count(k);
  std::size_t m = 0;
  for (std::size_t j = 0; j < c; ++j)
    if (use >> j & 1u) {
      pl.centre += P.row(nb.begin(k)[j]).transpose();
      ++m;
    }
  if (m == 0) return pl;
  pl.centre /= static_cast<double>(m);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < c; ++j)
    if (use >> j & 1u) {
      const Eigen::Vector3d d = P.row(nb.begin(k)[j]).transpose() - pl.centre;
      C += d * d.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  pl.normal = es.eigenvectors().col(0);
  pl.spread = m > 3 ? std::sqrt(std::max(es.eigenvalues()(0), 0.0) / static_cast<double>(m - 3)) : 0.0;
  return pl;
}

std::uint32_t all_bits(std::size_t c) { return c >= 32 ? ~0u : (1u << c) - 1u; }

}  // namespace

OutlierRemovalResult find_outliers(const Points& P) {
  static_assert(kK < 32, "neighbour masks are 32-bit");
  OutlierRemovalResult r;
  const std::size_t n = static_cast<std::size_t>(P.rows());
  r.outlier.assign(n, 0);
  if (n < static_cast<std::size_t>(kK) + 1) return r;
  const KdTree tree(P);
  const Neighbourhoods nb = tree.knn_all(kK);
  const auto row = [&](std::size_t i) -> Eigen::Vector3d { return P.row(static_cast<Eigen::Index>(i)).transpose(); };

  // (1) The score s_i (mean distance to the neighbours) and the plane of the neighbours.
  std::vector<double> score(n, 0.0);
  std::vector<Plane> plain(n);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const std::size_t c = nb.count(k);
    double s = 0;
    for (std::size_t j = 0; j < c; ++j) s += std::sqrt(nb.dist2_begin(k)[j]);
    score[k] = c ? s / static_cast<double>(c) : 0.0;
    plain[k] = fit_plane(P, nb, k, all_bits(c));
  }
  // (2) The robust plane of the neighbours: of the planes of (1) of the point and of its
  // neighbours, the one with the least median distance to the neighbours (least median of
  // squares over these candidates); the neighbours farther from it than kOutlierTrimZ robust
  // deviations (plus the floor) are left out and the plane is fitted again to the rest. Another
  // outlier among the neighbours, or the point itself among a neighbour's, is left out so.
  std::vector<Plane> robust(n);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const std::size_t c = nb.count(k);
    if (c == 0) continue;
    std::array<Eigen::Vector3d, kK> q;
    for (std::size_t j = 0; j < c; ++j) q[j] = row(static_cast<std::size_t>(nb.begin(k)[j]));
    const auto candidate = [&](std::size_t a) -> const Plane& {
      return plain[a == 0 ? k : static_cast<std::size_t>(nb.begin(k)[a - 1])];
    };
    std::array<double, kK> dist{};
    double best = -1;
    std::size_t best_a = 0;
    // A candidate can beat `best` only when enough of its distances are below it (the median
    // of c values is below best only if at least c/2 (c even) or c/2 + 1 (c odd) of them are):
    // the others skip the median (the same choice).
    const std::size_t needed = c % 2 ? c / 2 + 1 : c / 2;
    for (std::size_t a = 0; a <= c; ++a) {
      const Plane& cand = candidate(a);
      std::size_t below = 0;
      for (std::size_t j = 0; j < c; ++j) {
        dist[j] = cand.distance(q[j]);
        below += dist[j] < best;
      }
      if (best >= 0 && below < needed) continue;
      const double med = small_median(dist.data(), c);
      if (best < 0 || med < best) {
        best = med;
        best_a = a;
      }
    }
    const double bound = kOutlierTrimZ * 1.4826 * best + kOutlierSpreadFloor * score[k];
    std::uint32_t use = 0;
    std::size_t kept = 0;
    for (std::size_t j = 0; j < c; ++j)
      if (candidate(best_a).distance(q[j]) <= bound) {
        use |= 1u << j;
        ++kept;
      }
    robust[k] = fit_plane(P, nb, k, kept >= 4 ? use : all_bits(c));
  }
  // (3) The score test: far from everything.
  std::vector<double> log_score(n);
  for (std::size_t i = 0; i < n; ++i) log_score[i] = std::log(std::max(score[i], 1e-300));
  double median_log = 0;
  const double log_bound = robust_bound(log_score, kOutlierRobustZ, &median_log);
  r.median_score = std::exp(median_log);
  r.threshold = std::max(kOutlierMinRatio * r.median_score, std::exp(log_bound));
  // (4) The plane test: off every robust plane of the point and of its neighbours by more than
  // kOutlierResidualZ times that plane's spread (at least the floor).
  const auto ratio = [&](const Plane& pl, const Eigen::Vector3d& q, double s) {
    return pl.distance(q) / std::max(pl.spread, kOutlierSpreadFloor * s);
  };
  std::vector<std::uint8_t> off(n, 0);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const std::size_t c = nb.count(k);
    if (c == 0) continue;
    const Eigen::Vector3d p = row(k);
    double e = ratio(robust[k], p, score[k]);
    for (std::size_t j = 0; j < c && e > kOutlierResidualZ; ++j) {
      const std::size_t q = static_cast<std::size_t>(nb.begin(k)[j]);
      e = std::min(e, ratio(robust[q], p, score[q]));
    }
    off[k] = e > kOutlierResidualZ;
  }
  // (5) A point off every robust plane stays when the plane of its neighbours that neither test
  // flagged explains it: near a rim or a strip narrower than a neighbourhood, every robust plane
  // can be the face beside it. (The planes of the neighbours' unflagged neighbours would explain
  // more: near an edge they span both faces, and keep the outliers there too.) Repeated while
  // points are kept, so that the points kept in one round explain their neighbours in the next
  // (the flagged set only shrinks).
  const auto flagged = [&](std::size_t q) { return off[q] || score[q] > r.threshold; };
  // The plane of the neighbours of q that are not flagged (all of them when fewer than 4 are not).
  const auto unflagged_plane = [&](std::size_t q) {
    const std::size_t c = nb.count(q);
    std::uint32_t use = 0;
    std::size_t m = 0;
    for (std::size_t j = 0; j < c; ++j)
      if (!flagged(static_cast<std::size_t>(nb.begin(q)[j]))) {
        use |= 1u << j;
        ++m;
      }
    return fit_plane(P, nb, q, m >= 4 ? use : all_bits(c));
  };
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < n; ++i)
    if (off[i] && score[i] <= r.threshold) pending.push_back(i);
  for (bool changed = true; changed && !pending.empty();) {
    std::vector<std::uint8_t> now(pending.size(), 0);
#pragma omp parallel for schedule(static)
    for (long long a = 0; a < static_cast<long long>(pending.size()); ++a) {
      const std::size_t k = pending[static_cast<std::size_t>(a)];
      now[static_cast<std::size_t>(a)] = ratio(unflagged_plane(k), row(k), score[k]) <= kOutlierResidualZ;
    }
    changed = false;
    std::vector<std::size_t> rest;
    for (std::size_t a = 0; a < pending.size(); ++a)
      if (now[a]) {
        off[pending[a]] = 0;
        changed = true;
      } else {
        rest.push_back(pending[a]);
      }
    pending.swap(rest);
  }
  // The plane test counts only where the data has outliers: where the score test and it together
  // flag at least kOutlierPresence of the points. On outlier-free samples it flags the far tail
  // of the noise alone (at most 0.035% of the built-in shapes' points at 0.5-1% noise), and
  // removing those few changes outputs that hang by a thread (rotor at 0.5% noise: 5 points more
  // removed, and its oriented output bridged 6.5% of its area instead of 1.4%).
  std::size_t flagged_score = 0, flagged_plane = 0;
  for (std::size_t i = 0; i < n; ++i) {
    flagged_score += score[i] > r.threshold;
    flagged_plane += off[i] && score[i] <= r.threshold;
  }
  r.plane_flagged = flagged_plane;
  r.plane_test = static_cast<double>(flagged_score + flagged_plane) >= kOutlierPresence * static_cast<double>(n);
  if (!r.plane_test) std::fill(off.begin(), off.end(), std::uint8_t{0});
  // (6) The spacing test (rfeps-consolidation-12's plane test, kept as it was): farther from the
  // least-squares plane of its neighbours than both the local spacing (the median score of the
  // neighbours) and the robust bound of these distances over all points (median +
  // kOutlierRobustZ x 1.4826 MAD). Where the noise is a large part of the spacing it removes the
  // far tail of the noise and points between close sheets (0.7% of the points at 1% noise on 50K
  // samples, the 50 that made rotor's genus right at 0.5%), which the later steps are better
  // without: on the validation half F1 / EF1 at 0.5% noise 0.690 / 0.375 with tests (1)-(5)
  // alone against 0.722 / 0.397 with (6) too, at 1% 0.525 / 0.135 against 0.559 / 0.170.
  std::vector<double> residual(n, 0.0), local(n, 0.0);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const std::size_t c = nb.count(k);
    if (c == 0) continue;
    residual[k] = plain[k].distance(row(k));
    std::array<double, kK> v{};
    for (std::size_t j = 0; j < c; ++j) v[j] = score[static_cast<std::size_t>(nb.begin(k)[j])];
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(c / 2), v.begin() + static_cast<std::ptrdiff_t>(c));
    local[k] = v[c / 2];
  }
  double median_residual = 0;
  r.residual_threshold = robust_bound(residual, kOutlierRobustZ, &median_residual);
  for (std::size_t i = 0; i < n; ++i)
    if (score[i] > r.threshold || off[i] || residual[i] > std::max(r.residual_threshold, local[i])) {
      r.outlier[i] = 1;
      ++r.removed;
    }
  return r;
}

}  // namespace rfeps::pipeline
