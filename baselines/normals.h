#pragma once
/// \file normals.h
/// Unoriented normal estimation (PCA or jet fitting, CGAL) followed by a consistent orientation
/// (CGAL's minimum-spanning-tree propagation, Hoppe et al. 1992), made outward for closed
/// surfaces by a signed-volume check. This is how the paper supplies normals to the competitor
/// methods that need them ("PCA + consistent orientation", Sec. 4.2 / METHOD.md step 1).

#include "core/types.h"

#include <cstddef>
#include <string>

namespace rfeps::baselines {

/// Which local fit gives the unoriented normal.
enum class NormalEstimator {
  Pca,  ///< CGAL::pca_estimate_normals: smallest eigenvector of the k-NN covariance (the paper)
  Jet,  ///< CGAL::jet_estimate_normals: normal of a fitted quadric jet (CGAL's EAR pipeline)
};

/// Parameters of estimate_oriented_normals.
struct NormalParams {
  /// Local fit: PCA (the paper's choice) or jet.
  NormalEstimator estimator = NormalEstimator::Pca;
  /// Neighbours of the local fit (count, including the point). CGAL's examples use 18.
  int k = 18;
  /// Neighbours of the Riemannian graph of the MST orientation (count). CGAL's examples use 18.
  int orient_k = 18;
  /// Flip all normals when sum_i n_i . (p_i - c) < 0 (c = centroid). For a closed surface this
  /// sum approximates 3 x enclosed volume x (samples per area) by the divergence theorem, so
  /// its sign tells outward from inward.
  bool make_outward = true;
  /// Throws InvalidInputError unless k >= 3 and orient_k >= 3.
  void validate() const;
};

/// Output of estimate_oriented_normals.
struct NormalResult {
  Points N;                     ///< #P by 3 unit normals, row i belongs to input point i
  std::size_t unoriented = 0;   ///< points the MST could not reach (left as estimated)
  bool flipped = false;         ///< true when the outward check flipped every normal
  double seconds = 0;           ///< wall time
};

/// Estimates and orients normals of `P` (#P by 3). Deterministic (sequential CGAL calls).
/// Throws InvalidInputError (naming `what`) when P has fewer than max(k, orient_k) + 1 points
/// or contains NaN/Inf, or when params are invalid.
NormalResult estimate_oriented_normals(const Points& P, const NormalParams& params = {},
                                       const std::string& what = "points");

/// Parses "pca" / "jet"; throws InvalidInputError listing the valid names otherwise.
NormalEstimator normal_estimator_from_string(const std::string& name);
/// "pca" or "jet".
std::string to_string(NormalEstimator e);

}  // namespace rfeps::baselines
