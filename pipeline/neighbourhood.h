#pragma once
/// \file neighbourhood.h
/// Step 0 of the consolidation (paper Sec. 3.1): the average spacing delta (footnote 1) and the
/// r-ball neighbourhoods Neigh(p_i) with r = radius x delta used by every later stage.

#include "core/knn.h"
#include "core/types.h"

#include <cstddef>
#include <vector>

namespace rfeps::pipeline {

/// A point whose r-ball holds fewer than this many points (itself included) gets its this-many
/// nearest points instead (a kNN fallback for sparse spots; not in the paper, which is silent about
/// nearly empty balls): six, the points of footnote 1's spacing. (The earlier parameter
/// neighbourhood.min_points; it changed no measured result, isolated points being rare.)
inline constexpr int kMinBallPoints = 6;

struct NeighbourhoodParams {
  /// Ball radius r in units of delta (paper Sec. 3.1: r = 2 delta; ablation 1.5, 2, 3).
  double radius = 2.0;
  /// Number of nearest neighbours averaged for delta (paper footnote 1: six).
  int spacing_k = 6;
  /// Noise-adaptive radius (our deviation; 0 = off, the paper's fixed r, configs/fixed_radius.json):
  /// when > 0, the noise is estimated first on the r-balls of `radius` (estimate_noise_sigma) and,
  /// when it exceeds noise_threshold x delta, every neighbourhood uses this radius (units of
  /// delta) instead. Default 3 since rfeps-consolidation-4. Measured with a fixed r = 3 delta
  /// against 2 (results/radius_builtin_cgal4/, 13 models without the sphere, 50K, seed 1, RFEPS +
  /// RPD, means): at 0.5% noise F1 0.672 -> 0.733, NC 0.871 -> 0.930, EF1 0.214 -> 0.500; at 1% F1
  /// 0.431 -> 0.572, EF1 0.058 -> 0.157; worse on clean and 0.25% input (F1 0.844 -> 0.804 and
  /// 0.793 -> 0.759), where the adaptive switch keeps 2 delta: on all 56 cases of the 14 models it
  /// gave the metrics of r = 2 delta at 0 and 0.25% and of r = 3 delta at 0.5% and 1%. The cost is
  /// about 3x the consolidation time on noisy input.
  double noisy_radius = 3.0;
  /// Noise level (estimated sigma over delta) above which noisy_radius applies. Measured at 50K
  /// points (seed 1), estimated sigma / delta: clean <= 0.010; 0.25% noise 0.30 (cube), 0.31
  /// (block), 0.37 (wedge120, rotor), 0.38 (fandisk), 0.39 (part); 0.5% 0.46 (cube), 0.47
  /// (block), 0.52-0.55 (wedge120, fandisk, part, rotor); 1% 0.64 (part). Over the 14 models of
  /// results/radius_builtin_cgal4/: clean <= 0.010, 0.25% 0.30-0.39, 0.5% 0.46-0.55, 1% 0.59-0.64.
  /// 0.42 lies between the 0.25% and 0.5% groups, the levels where r = 3 delta starts to win (see
  /// noisy_radius); there the adaptive cases gave the metrics of the fixed-radius cases.
  double noise_threshold = 0.42;
  /// The working resolution (resolution.h, our addition; 0 = off, the paper: every point is used):
  /// before step 0, when the noise estimated with growing balls exceeds this many spacings, the
  /// steps run on a seeded random subset whose spacing holds the ratio. See resolution.h for the
  /// measurements that set it.
  double max_noise_ratio = 0.6;
  /// Throws InvalidInputError on a non-positive radius, spacing_k < 1, a
  /// negative or non-finite noisy_radius, noise_threshold or max_noise_ratio.
  void validate() const;
};

struct NeighbourhoodResult {
  double delta = 0;     ///< average spacing (same length unit as the input points)
  double r = 0;         ///< ball radius = radius x delta
  Neighbourhoods nb;    ///< per point, itself first, then its neighbours by increasing distance
  std::size_t fallback_count = 0;  ///< points that got the kNN fallback
  double radius = 0;    ///< the radius used, in units of delta (params.radius or noisy_radius)
  double noise_sigma = -1;  ///< estimated noise (length unit of P) when noisy_radius > 0, else -1
  /// When noisy_radius replaced `radius`: the r-balls of `radius` (without the kNN fallback),
  /// which step 1's orientation keeps using (see denoise()); else empty.
  Neighbourhoods base_nb;
};

/// Noise estimate of a sampled surface: the square root of the median, over the points, of the
/// smallest eigenvalue of the covariance of their neighbourhood (the variance across the local
/// tangent plane; the median ignores the points near edges, whose balls are not planar). For a
/// plane with Gaussian noise sigma (up to ~r/6) along its normal and ~12 points a ball it is
/// about 0.84 sigma; larger noise is underestimated (the balls no longer hold its spread).
/// Returns 0 for fewer than one point with a neighbourhood of at least 3 points.
double estimate_noise_sigma(const Points& P, const Neighbourhoods& nb);

/// Spacing and r-ball neighbourhoods of `P` (#P by 3, at least spacing_k + 1 points).
/// Each neighbourhood contains the point itself first (distance 0). With the kNN fallback the
/// neighbourhood relation is not symmetric; see transpose_neighbourhoods().
/// Throws InvalidInputError on too few points or invalid parameters.
NeighbourhoodResult build_neighbourhoods(const Points& P, const NeighbourhoodParams& params);

/// For every neighbourhood entry e = (i -> j) the list of entries pointing *to* each point:
/// `rev.index[rev.offset[j] .. rev.offset[j+1])` are entry positions e (into nb.index) with
/// nb.index[e] == j, sorted by e. Used to gather scattered gradients deterministically.
struct ReverseEntries {
  std::vector<std::size_t> offset;
  std::vector<std::size_t> entry;
};
ReverseEntries transpose_neighbourhoods(const Neighbourhoods& nb);

/// `rev` restricted to the entries e for which keep(e) holds, each list in the same order.
template <class Keep>
ReverseEntries filter_reverse_entries(const ReverseEntries& rev, Keep&& keep) {
  ReverseEntries out;
  out.offset.assign(rev.offset.size(), 0);
  out.entry.reserve(rev.entry.size());
  for (std::size_t j = 0; j + 1 < rev.offset.size(); ++j) {
    for (std::size_t t = rev.offset[j]; t < rev.offset[j + 1]; ++t)
      if (keep(rev.entry[t])) out.entry.push_back(rev.entry[t]);
    out.offset[j + 1] = out.entry.size();
  }
  return out;
}

/// The point owning each neighbourhood entry: rows[e] = i for every e = (i -> j).
std::vector<int> entry_rows(const Neighbourhoods& nb);

}  // namespace rfeps::pipeline
