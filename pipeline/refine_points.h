#pragma once
/// \file refine_points.h
/// Step 4 (paper Sec. 3.3, eq. `eq:refinement`): point-location refinement with the regularized
/// normals fixed,
///
///   min_{eps_i} sum_i sum_{p_j in Neigh'(p_i)} || M_ij n_i ||^2,
///   M_ij = (p'_i - p'_j)(p'_i - p'_j)^T,  p'_i = p_i + eps_i n_i,
///   Neigh'(p_i) = { p_j in Neigh(p_i), j != i : Angle(n_i, n_j) <= pi/6 },
///
/// i.e. sum ||d_ij||^2 (d_ij . n_i)^2 with d_ij = p'_i - p'_j; no regularizer on eps (paper).
/// Solved by L-BFGS over eps_i / delta from eps = 0 with the analytic gradient; the objective is
/// flat along rigid offsets of whole planar patches, and starting from 0 the solver does not
/// move along those directions.

#include "core/knn.h"
#include "core/types.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// Which offsets eps_i are optimized.
enum class RefineScope {
  /// Only the edge-zone points move; the other points keep their step-1 positions.
  EdgeZone,
  /// The edge-zone points and every point with an edge-zone neighbour move (default; our
  /// deviation). eq:refinement has no regularizer, so with every eps_i free whole planar patches
  /// drift rigidly along their normals (a null space of the objective that the edge terms push
  /// along: measured 0.06 delta rms drift far from edges on a clean cube). Points farther than
  /// ~3 delta from an edge anchor the patches; the band that step 1 rounds is re-planarized.
  NearEdgeZone,
  /// Every point moves (the paper's eq:refinement as written).
  All,
};

struct RefinePointsParams {
  RefineScope scope = RefineScope::NearEdgeZone;  ///< which eps_i are variables (see RefineScope)
  double angle_deg = 30.0;  ///< Neigh' keeps neighbours with Angle(n_i, n_j) <= this (paper pi/6)
  int max_iterations = 30;  ///< L-BFGS iteration cap (0 = no refinement)
  /// L-BFGS stops when the objective decreased by less than this fraction over 3 iterations.
  double relative_tolerance = 1e-5;
  int memory = 6;           ///< L-BFGS memory
  /// Throws InvalidInputError on an angle outside (0,180], negative iterations/tolerance, memory < 1.
  void validate() const;
};

struct RefinePointsResult {
  Points P;                  ///< #P by 3 refined positions
  std::vector<double> eps;   ///< offsets along the normals (input length unit)
  int iterations = 0;
  double objective_initial = 0, objective_final = 0;
};

/// The eq:refinement objective over x = eps / delta (#P entries) with its analytic gradient.
class RefineObjective {
 public:
  /// `active`: #P flags of the points whose offsets are variables (empty = all). The gradient of
  /// inactive points is 0, so the solver leaves them in place.
  RefineObjective(const Points& P, const Points& N, const Neighbourhoods& nb, double delta, double angle_deg,
                  const std::vector<std::uint8_t>& active = {});
  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd* grad);

 private:
  const Points& P_;
  const Points& N_;
  const Neighbourhoods& nb_;
  double delta_;
  std::vector<char> keep_;  // per neighbourhood entry: j in Neigh'(i) and the term varies
  std::vector<int> rows_;   // rows i with at least one kept entry
  std::vector<std::uint8_t> active_;
  std::vector<std::size_t> rev_offset_, rev_entry_;
  std::vector<double> wi_, wj_;  // per entry: d f_ij / d eps_i and d f_ij / d eps_j
  std::vector<double> f_;
  Points q_;
};

/// Step 4. `P`, `N`: #P by 3 positions and (regularized) unit normals; `nb`: neighbourhoods;
/// `delta`: spacing; `in_zone`: step-2 labels (#P), used by RefineScope::EdgeZone. Throws InvalidInputError on invalid parameters or mismatched sizes.
RefinePointsResult refine_points(const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                                 const std::vector<std::uint8_t>& in_zone, const RefinePointsParams& params);

}  // namespace rfeps::pipeline
