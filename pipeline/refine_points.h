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
/// It is a sum of squares of rho_ij = ||d_ij|| (d_ij . n_i), smooth in eps and nearly linear
/// (d_ij . n_i is linear in eps; ||d_ij|| is dominated by the tangential offset), so it is solved
/// by L-BFGS over eps_i / delta with the analytic gradient (the paper's solver family), 30
/// iterations from eps = 0 (kRefineIterations). A Gauss-Newton solver (preconditioned CG and a line
/// search, removed in rfeps-consolidation-11 with its four settings) reached the minimum exactly:
/// on the clean 50K cube/block 30 L-BFGS iterations come within 1% of it (objective 2.54e-6 vs
/// 2.51e-6 on the cube), the edge points were no more accurate at the exact minimum, and at 50K it
/// cost 5-15 s against 0.3-0.9 s. The objective is flat along rigid offsets of whole planar
/// patches.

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

/// L-BFGS iterations of step 4 (the earlier parameter refine_points.max_iterations).
inline constexpr int kRefineIterations = 30;

struct RefinePointsParams {
  /// RefineScope::NearEdgeZone frees one ring of neighbours around the edge-zone points (the
  /// points with an edge-zone neighbour). Step 1 displaces points up to ~3 delta from an edge
  /// (clean 50K cube: 0.05 delta at 2-3 delta, 0.013 at 3-4, 0.004 at 4-6); 2 rings cut the
  /// residual displacement at 2-3 delta from 0.020 to 0.017 delta but did not improve the edge
  /// points measurably (cube 0.633 vs 0.628 within 0.1 delta, block 0.679 vs 0.702).
  RefineScope scope = RefineScope::NearEdgeZone;  ///< which eps_i are variables (see RefineScope)
  double angle_deg = 30.0;  ///< Neigh' keeps neighbours with Angle(n_i, n_j) <= this (paper pi/6)
  /// Throws InvalidInputError on an angle outside (0,180].
  void validate() const;
};

struct RefinePointsResult {
  Points P;                  ///< #P by 3 refined positions
  Points N;                  ///< #P by 3 normals: the input's (eq:refinement moves the points only)
  std::vector<double> eps;   ///< offsets along the normals (input length unit)
  int iterations = 0;             ///< L-BFGS iterations
  std::size_t variables = 0;      ///< number of free offsets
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
  /// Per neighbourhood entry: whether the term f_ij is in the objective (j in Neigh'(i), j != i,
  /// and i or j active).
  const std::vector<char>& kept() const { return keep_; }
  const std::vector<std::uint8_t>& active() const { return active_; }

 private:
  const Points& P_;
  const Points& N_;
  const Neighbourhoods& nb_;
  double delta_;
  std::vector<char> keep_;  // per neighbourhood entry: j in Neigh'(i) and the term varies
  std::vector<int> rows_;   // rows i with at least one kept entry
  std::vector<std::uint8_t> active_;
  // Per active point j: the kept entries (i -> j), in the order of the transposed neighbourhoods.
  std::vector<std::size_t> rev_offset_, rev_entry_;
  std::vector<double> wj_;    // per entry (i -> j) with j active: d f_ij / d x_j
  std::vector<double> gown_;  // per point i: sum over its kept entries of d f_ij / d x_i
  std::vector<double> f_;
  Points q_;
};

/// Step 4. `P`, `N`: #P by 3 positions and (regularized) unit normals; `nb`: neighbourhoods;
/// `delta`: spacing; `in_zone`: step-2 labels (#P), used by RefineScope::EdgeZone. Throws InvalidInputError on invalid parameters or mismatched sizes.
RefinePointsResult refine_points(const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                                 const std::vector<std::uint8_t>& in_zone, const RefinePointsParams& params);

}  // namespace rfeps::pipeline
