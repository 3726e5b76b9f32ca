#pragma once
/// \file outlier_removal.h
/// Outlier removal before step 1 (our addition for acquisition with outliers, issue 23; the paper
/// assumes none). A point is an outlier when it is far from its neighbours compared with the rest
/// of the cloud: its score s_i, the mean distance to its k = 8 nearest neighbours, exceeds both
/// kMinRatio = 3 x the median score and the robust z-score bound median + kRobustZ x 1.4826 x MAD
/// (kRobustZ = 6). The test is data-driven and on by default: on a cloud without outliers no
/// score passes both bounds (removed < 1% of the clean built-in shapes at 0-1% noise, tests/pipeline),
/// so nothing changes; `mode` off restores the paper.
///
/// Why these two bounds: surface samples have scores within a factor ~2 of the median even at
/// sharp corners, at 1% noise, and along a density gradient of 10 (scores scale with the square
/// root of the density); points uniform in the bounding box are ~10-20 spacings from anything.
/// The MAD bound adapts to a spread-out score distribution (uneven density), the ratio bound keeps
/// a very tight one (clean uniform samples) from flagging its ordinary tail.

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
  double threshold = 0;     ///< max(kOutlierMinRatio x median, median + kOutlierRobustZ x 1.4826 MAD)
  double residual_threshold = 0;  ///< max(kOutlierResidualFloor x median score, robust bound of the residuals)
};

/// Scores and flags the points of P (OpenMP over points; the result does not depend on the thread
/// count). Fewer than kOutlierNeighbours + 1 points: nothing is flagged.
OutlierRemovalResult find_outliers(const Points& P);

}  // namespace rfeps::pipeline
