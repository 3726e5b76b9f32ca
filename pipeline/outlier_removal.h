#pragma once
/// \file outlier_removal.h
/// Outlier removal before step 1 (our addition for acquisition with outliers, issue 23; the paper
/// assumes none). With the k = kOutlierNeighbours nearest neighbours of each point (never the point
/// itself), point i is an outlier when
///  - it is far from everything: its mean neighbour distance s_i exceeds
///      max(kOutlierMinRatio x median(s), exp(median(log s) + kOutlierRobustZ x 1.4826 MAD(log s)))
///    (the log scale lets a density that varies over the surface widen the bound: a density ratio
///    of 10 changes the scores by sqrt(10)); or
///  - it is off the surface its neighbours lie on: each point gets a robust plane of its neighbours
///    (of the least-squares planes of its own and of its neighbours' neighbourhoods, the one with the
///    least median distance to its neighbours; neighbours farther from it than kOutlierTrimZ robust
///    deviations left out and the plane fitted again), and i is farther than kOutlierResidualZ x
///    that plane's RMS spread from every robust plane of itself and of its neighbours, and also
///    from the plane of its neighbours that neither test flagged (which keeps the points of a strip
///    narrower than the neighbourhood, where every robust plane is one of the faces beside it).
///    The spreads are at least kOutlierSpreadFloor x s (noise-free input). The bound is local, so
///    noise that varies over the part (scans) moves it; another outlier among the neighbours is
///    left out of the robust planes instead of tilting them; or
///  - it is farther from the least-squares plane of its neighbours than both the robust bound of
///    these distances (median + kOutlierRobustZ x 1.4826 MAD) and the median s of its neighbours
///    (the local spacing): the far tail of noise that is a large part of the spacing, which the
///    later steps are better without (the test of rfeps-consolidation-12, kept for that).
/// The robust-plane test counts only where the two first tests together flag at least
/// kOutlierPresence of the points (a data-driven switch: outliers present). On by default; `mode` off
/// restores the paper. Measured in docs/method.md ("Before step 0") and
/// tests/pipeline/test_outlier_removal.cpp.

#include "core/types.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

enum class OutlierMode { Off, Auto };

inline constexpr int kOutlierNeighbours = 12;
inline constexpr double kOutlierMinRatio = 3.0;
inline constexpr double kOutlierRobustZ = 6.0;
/// A surface point is within 4 spreads of a plane fitted to its neighbours (Gaussian noise); the
/// edge of a dihedral lies 1.7 spreads from the plane of a ball around it, whatever the angle.
inline constexpr double kOutlierResidualZ = 4.0;
/// The spread of noise-free points: flat faces fit with round-off, and a 4 x 0.02 = 0.08-spacing
/// band then keeps only the outliers within it.
inline constexpr double kOutlierSpreadFloor = 0.02;
/// Trimming of the robust plane: a neighbour farther than 3 robust deviations from it is left out.
inline constexpr double kOutlierTrimZ = 3.0;
/// The robust-plane test is on when the score test and it flag at least this share of the points
/// (outliers present); below it the tail of the noise is all it finds (at most 0.035% of the
/// built-in shapes' points at 0.5-1% noise). 1% of uniform outliers flags 0.6% or more.
inline constexpr double kOutlierPresence = 0.001;

struct OutlierRemovalParams {
  OutlierMode mode = OutlierMode::Auto;  ///< Auto (default) or Off (the paper)
};

struct OutlierRemovalResult {
  std::vector<std::uint8_t> outlier;  ///< 1 for the removed points (#P)
  std::size_t removed = 0;
  double median_score = 0;  ///< median mean-kNN distance (input units)
  double threshold = 0;     ///< the score bound (see the file comment)
  double residual_threshold = 0;  ///< the global part of the spacing test's bound (before the local spacing)
  std::size_t plane_flagged = 0;  ///< points the robust-plane test flagged (and the score test did not)
  bool plane_test = false;        ///< outliers present (kOutlierPresence): the robust-plane test counted
};

/// Scores and flags the points of P (OpenMP over points; the result does not depend on the thread
/// count). Fewer than kOutlierNeighbours + 1 points: nothing is flagged.
OutlierRemovalResult find_outliers(const Points& P);

}  // namespace rfeps::pipeline
