#include "pipeline/resolution.h"

#include "core/errors.h"
#include "core/knn.h"
#include "core/random.h"
#include "core/spacing.h"
#include "core/spatial_order.h"
#include "pipeline/neighbourhood.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace rfeps::pipeline {

namespace {

constexpr std::uint64_t kSeed = 0x7265736f6c7574ULL;  // "resolut"

// Rows whose hash falls below `fraction` of the range: a function of the row alone.
std::vector<int> hashed_subset(Eigen::Index n, double fraction, std::uint64_t stream) {
  std::vector<int> rows;
  const auto bound = static_cast<std::uint64_t>(std::min(fraction, 1.0 - 1e-12) * 0x1.0p64);
  for (Eigen::Index i = 0; i < n; ++i)
    if (derive_seed(kSeed, stream, static_cast<std::uint64_t>(i)) < bound) rows.push_back(static_cast<int>(i));
  return rows;
}

// The mean 6-NN spacing: exact up to kSpacingQueries points, above that over every
// ceil(n / kSpacingQueries)-th point (a mean over 100K points is within a fraction of a percent of
// the whole one, and a million queries cost seconds).
constexpr Eigen::Index kSpacingQueries = 100000;
double spacing_of(const KdTree& tree) { return average_spacing(tree, 6, kSpacingQueries); }

}  // namespace

NoiseEstimate estimate_noise_calibrated(const Points& P) {
  const Eigen::Index n = P.rows();
  if (n < 7) throw InvalidInputError("noise estimate: need at least 7 points, got " + std::to_string(n));
  NoiseEstimate out;
  out.delta = spacing_of(KdTree(P));
  Points S;
  const bool subset = static_cast<std::size_t>(n) > kCalibratedPoints;
  if (subset) {
    const std::vector<int> rows =
        hashed_subset(n, static_cast<double>(kCalibratedPoints) / static_cast<double>(n), 1);
    S = permute_rows(P, rows);
  }
  const Points& Q = subset ? S : P;
  out.sample = static_cast<std::size_t>(Q.rows());
  if (Q.rows() < 7) return out;
  const KdTree qtree(Q);
  const double dq = subset ? average_spacing(qtree, 6) : out.delta;
  // The r-balls of build_neighbourhoods' default radius (2 spacings), as the noise-adaptive radius.
  out.sigma = estimate_noise_sigma(Q, qtree.radius_all(NeighbourhoodParams{}.radius * dq, true));
  return out;
}

ResolutionResult working_resolution(const Points& P, double max_noise_ratio) {
  if (!(max_noise_ratio >= 0) || !std::isfinite(max_noise_ratio))
    throw InvalidInputError("neighbourhood.max_noise_ratio must be >= 0 (0 = off), got " +
                            std::to_string(max_noise_ratio));
  ResolutionResult res;
  if (max_noise_ratio == 0) return res;
  res.noise = estimate_noise_calibrated(P);
  if (!(res.noise.delta > 0)) return res;
  res.ratio = res.noise.sigma / res.noise.delta;
  if (!(res.ratio > max_noise_ratio)) return res;
  // delta does not grow exactly as 1/sqrt(density) (noise wider than the spacing spreads the
  // points in 3D), so the fraction is refined on the subset until its spacing holds the ratio
  // (the hashed subsets of decreasing fractions are nested).
  double fraction = 1, ratio = res.ratio;
  for (int round = 0; round < 4 && ratio > max_noise_ratio * 1.05; ++round) {
    fraction *= std::pow(max_noise_ratio / ratio, 2.0);
    res.rows = hashed_subset(P.rows(), fraction, 0);
    if (res.rows.size() < 7) break;
    ratio = res.noise.sigma / spacing_of(KdTree(permute_rows(P, res.rows)));
  }
  res.fraction = fraction;
  if (res.rows.size() < 7) {  // too few to go on: keep all
    res.rows.clear();
    res.fraction = 1;
  }
  return res;
}

}  // namespace rfeps::pipeline
