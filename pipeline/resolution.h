#pragma once
/// \file resolution.h
/// The working resolution (our addition, issue 24; the paper is silent): the r-balls of every step
/// are measured in units of the spacing delta (Sec. 3.1), and the method works while the noise
/// stays below about half a spacing, the regime of the paper's experiments and of every tuned
/// default. A dense scan breaks it: at a fixed noise relative to the part, delta shrinks as
/// 1/sqrt(#P) and the noise becomes larger than the balls (measured on the built-in block at 0.5%
/// noise, random subsets of one 1M-point sample: 50K points F1 / EF1 / NC 0.725 / 0.581 / 0.970,
/// 100K 0.741 / 0.568 / 0.960, 200K 0.740 / 0.373 / 0.928, all 1M 0.647 / 0.038 / 0.556, and 1M
/// took 175 s).
///
/// So, before step 0, the noise sigma is estimated where its estimator was calibrated, and
/// compared with the spacing of all the points: on a seeded random subset of at most
/// kCalibratedPoints points (all of them when there are fewer), estimate_noise_sigma on the
/// r-balls of 2 subset spacings (the estimate of the noise-adaptive radius, measured on the
/// 50K-point development sweeps: sigma / delta 0.30-0.39 at 0.25% noise, 0.46-0.55 at 0.5%, at
/// most 0.687 at 1% over 216 cases); with delta the mean 6-NN spacing of all the points, when
/// sigma exceeds max_noise_ratio x delta, the steps run on a seeded random subset whose spacing
/// holds the ratio: a fraction (max_noise_ratio x delta / sigma)^2 of the points (delta grows as
/// one over the square root of the density; refined on the subset, since noise wider than the
/// spacing spreads the points in 3D). The default 0.6 was chosen on 1M-point samples at 0.5%
/// noise (docs/method.md, "Before step 0: the working resolution"): at 0.7 a thin validation part
/// (abc4) lost its edges and normals (EF1 0.085, NC 0.60), at 0.6 and 0.5 it kept them.
/// Random, not averaged: averaging the points of a voxel rounds the edges (the same 1M block
/// averaged to 85K points: EF1 0.300 against 0.568 for a random 100K). The subsets are functions
/// of the row index and a fixed seed only (no thread or order dependence). max_noise_ratio 0
/// keeps every point (the paper).

#include "core/types.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// The size of the development sweeps' inputs, where the noise estimate's figures were measured.
inline constexpr std::size_t kCalibratedPoints = 50000;

struct NoiseEstimate {
  double delta = 0;        ///< mean 6-NN spacing of all the points (over 100K of them above 100K)
  double sigma = 0;        ///< noise sigma (length unit of the points)
  std::size_t sample = 0;  ///< points the sigma was estimated on
};

/// The estimate described in the file comment. At least 7 points.
NoiseEstimate estimate_noise_calibrated(const Points& P);

struct ResolutionResult {
  NoiseEstimate noise;
  double ratio = 0;          ///< noise.sigma / noise.delta (all the points)
  double fraction = 1;       ///< the share of the points kept (1: all)
  std::vector<int> rows;     ///< the kept rows, increasing (empty when all are kept)
};

/// Decides the working resolution of `P` (see the file comment) for
/// NeighbourhoodParams::max_noise_ratio (0: keep all, without estimating).
ResolutionResult working_resolution(const Points& P, double max_noise_ratio);

}  // namespace rfeps::pipeline
