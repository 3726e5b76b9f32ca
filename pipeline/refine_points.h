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
/// by L-BFGS over eps_i / delta with the analytic gradient (default, the paper's solver family)
/// or, selectable, by Gauss-Newton: each iteration solves the sparse symmetric positive
/// (semi)definite system J^T J s = -J^T rho by Jacobi-preconditioned conjugate gradients, followed
/// by a backtracking line search on the true objective (never increases it). Measured on the clean
/// 50K cube/block (consolidation_figures, RefineScope::NearEdgeZone): 30 L-BFGS iterations already
/// reach the Gauss-Newton minimum within 1% (objective 2.54e-6 vs 2.51e-6 on the cube), and the
/// edge points are no more accurate at the exact minimum, so L-BFGS stays the default; at 50K
/// Gauss-Newton costs 5-15 s (CG on a poorly conditioned band) against 0.3-0.9 s. The objective is
/// flat along rigid offsets of whole planar patches; both solvers start from eps = 0.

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

/// How eq:refinement is minimized.
enum class RefineSolver {
  Lbfgs,        ///< L-BFGS with max_iterations (default; the paper's solver family)
  GaussNewton,  ///< Gauss-Newton + preconditioned CG + line search (converges to the minimum)
};

struct RefinePointsParams {
  RefineScope scope = RefineScope::NearEdgeZone;  ///< which eps_i are variables (see RefineScope)
  /// For RefineScope::NearEdgeZone: how many rings of neighbours around the edge-zone points are
  /// variables too (1 = points with an edge-zone neighbour). Step 1 displaces points up to ~3 delta
  /// from an edge (clean 50K cube: 0.05 delta at 2-3 delta, 0.013 at 3-4, 0.004 at 4-6); 2 rings
  /// cut the residual displacement at 2-3 delta from 0.020 to 0.017 delta but do not improve the
  /// edge points measurably (cube 0.633 vs 0.628 within 0.1 delta, block 0.679 vs 0.702).
  int rings = 1;
  RefineSolver solver = RefineSolver::Lbfgs;  ///< minimizer of eq:refinement (see RefineSolver)
  int gauss_newton_iterations = 10;  ///< Gauss-Newton iteration cap (solver GaussNewton)
  int cg_iterations = 400;           ///< CG iteration cap per Gauss-Newton step
  double cg_tolerance = 1e-6;        ///< CG stops at ||residual|| <= cg_tolerance ||J^T rho||
  /// Gauss-Newton only: also optimize the normals of the active off-edge points (our deviation;
  /// false = eq:refinement with the step-3 normals fixed). Their step-1 normals are tilted where
  /// step 1 rounded the edge, and positions made consistent with tilted normals stay rounded; with
  /// free normals the minimum of the objective is a planar patch (zero residual), which
  /// Gauss-Newton reaches on an isolated bump (tests). The points still move along their step-3
  /// normals. Measured on the clean 50K cube it lowers the objective (2.3e-6 -> 0.86e-6) but not
  /// the edge-point error (the edge-zone normals stay fixed and tilted), so it is off by default.
  bool free_normals = false;
  double angle_deg = 30.0;  ///< Neigh' keeps neighbours with Angle(n_i, n_j) <= this (paper pi/6)
  int max_iterations = 30;  ///< L-BFGS iteration cap (0 = no refinement, both solvers)
  /// L-BFGS stops when the objective decreased by less than this fraction over 3 iterations;
  /// Gauss-Newton when one iteration decreased it by less than this fraction.
  double relative_tolerance = 1e-5;
  int memory = 6;           ///< L-BFGS memory
  /// Throws InvalidInputError on an angle outside (0,180], negative iterations/tolerance, memory < 1,
  /// rings < 1, cg_iterations < 1 or cg_tolerance not in (0,1).
  void validate() const;
};

struct RefinePointsResult {
  Points P;                  ///< #P by 3 refined positions
  Points N;                  ///< #P by 3 normals: refined where free (free_normals), else the input
  std::vector<double> eps;   ///< offsets along the normals (input length unit)
  int iterations = 0;             ///< L-BFGS or Gauss-Newton iterations
  int cg_iterations = 0;          ///< total CG iterations (Gauss-Newton)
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

struct GaussNewtonOutcome {
  int iterations = 0, cg_iterations = 0;
  double objective_initial = 0, objective_final = 0;
};

/// Minimizes sum_i sum_{e = (i->j) kept} |d_e|^2 (d_e . n_i)^2, d_e = q_i - q_j,
/// q_k = p_k + delta x_k N_k, over x (#P entries; entries of inactive points stay as given) and,
/// for points with free_normal[k] != 0 (empty = none), over their unit normals n_k (started at
/// N_k; the points still move along the input N_k). With no free normal this is eq:refinement.
/// Gauss-Newton on the residuals |d_e| (d_e . n_i), Jacobi-preconditioned CG for each step, and a
/// backtracking line search, so the objective never increases. `keep`: per neighbourhood entry,
/// whether its term is in the sum (see RefineObjective::kept()). `Nout`: #P by 3 final normals.
/// Throws InvalidInputError on mismatched sizes. Exposed for tests.
GaussNewtonOutcome gauss_newton_refine(const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                                       const std::vector<char>& keep, const std::vector<std::uint8_t>& active,
                                       const std::vector<std::uint8_t>& free_normal, const RefinePointsParams& params,
                                       Eigen::VectorXd& x, Points& Nout);

/// Step 4. `P`, `N`: #P by 3 positions and (regularized) unit normals; `nb`: neighbourhoods;
/// `delta`: spacing; `in_zone`: step-2 labels (#P), used by RefineScope::EdgeZone. Throws InvalidInputError on invalid parameters or mismatched sizes.
RefinePointsResult refine_points(const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                                 const std::vector<std::uint8_t>& in_zone, const RefinePointsParams& params);

}  // namespace rfeps::pipeline
