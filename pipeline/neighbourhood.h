#pragma once
/// \file neighbourhood.h
/// Step 0 of the consolidation (paper Sec. 3.1): the average spacing delta (footnote 1) and the
/// r-ball neighbourhoods Neigh(p_i) with r = radius x delta used by every later stage.

#include "core/knn.h"
#include "core/types.h"

namespace rfeps::pipeline {

struct NeighbourhoodParams {
  /// Ball radius r in units of delta (paper Sec. 3.1: r = 2 delta; ablation 1.5, 2, 3).
  double radius = 2.0;
  /// Number of nearest neighbours averaged for delta (paper footnote 1: six).
  int spacing_k = 6;
  /// A point whose r-ball holds fewer than this many points (itself included) gets its
  /// `min_points` nearest points instead (kNN fallback for sparse spots; not in the paper,
  /// which is silent about nearly empty balls). 0 disables the fallback.
  int min_points = 6;
  /// Throws InvalidInputError on a non-positive radius, spacing_k < 1 or min_points < 0.
  void validate() const;
};

struct NeighbourhoodResult {
  double delta = 0;     ///< average spacing (same length unit as the input points)
  double r = 0;         ///< ball radius = radius x delta
  Neighbourhoods nb;    ///< per point, itself first, then its neighbours by increasing distance
  std::size_t fallback_count = 0;  ///< points that got the kNN fallback
};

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

}  // namespace rfeps::pipeline
