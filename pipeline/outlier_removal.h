#pragma once
/// \file outlier_removal.h
/// Outlier removal before step 1 (our addition for acquisition with outliers, issue 23; the paper
/// assumes none). With s_i the mean distance of point i to its k = kOutlierNeighbours nearest
/// neighbours and r_i its distance from their PCA plane, point i is an outlier when
///   s_i > max(kOutlierMinRatio x median(s), exp(median(log s) + kOutlierRobustZ x 1.4826 MAD(log s)))
/// (far from everything: the log scale lets a density that varies over the surface widen the
/// bound, a ratio of 10 changes the scores by sqrt(10)), or when
///   r_i > max(median(r) + kOutlierRobustZ x 1.4826 MAD(r), kOutlierResidualFloor x the median s_j
///   of its neighbours j)
/// (off the surface its neighbours lie on, by more than the local spacing). The test is data-driven
/// and on by default; `mode` off restores the paper. Measured in docs/method.md ("Before step 0")
/// and tests/pipeline/test_outlier_removal.cpp.

#include "core/types.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

enum class OutlierMode { Off, Auto };

inline constexpr int kOutlierNeighbours = 12;
inline constexpr double kOutlierMinRatio = 3.0;
inline constexpr double kOutlierRobustZ = 6.0;
inline constexpr double kOutlierResidualFloor = 1.0;

struct OutlierRemovalParams {
  OutlierMode mode = OutlierMode::Auto;  ///< Auto (default) or Off (the paper)
};

struct OutlierRemovalResult {
  std::vector<std::uint8_t> outlier;  ///< 1 for the removed points (#P)
  std::size_t removed = 0;
  double median_score = 0;  ///< median mean-kNN distance (input units)
  double threshold = 0;     ///< the score bound (see the file comment)
  double residual_threshold = 0;  ///< the global part of the residual bound (before the local floor)
};

/// Scores and flags the points of P (OpenMP over points; the result does not depend on the thread
/// count). Fewer than kOutlierNeighbours + 1 points: nothing is flagged.
OutlierRemovalResult find_outliers(const Points& P);

}  // namespace rfeps::pipeline
