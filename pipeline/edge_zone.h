#pragma once
/// \file edge_zone.h
/// Step 2 (paper Sec. 3.2): edge-zone identification by discrete optimal transport,
/// eq. `equa:FeatureZone` with the distance weights of eq. `eq:edge_zone`:
///
///   min_{lambda, n1, n2} sum_j w_j [lambda_j ||n_j - n1||^2 + (1 - lambda_j) ||n_j - n2||^2],
///   w_j = 1 / (||p_i - p_j||^2 + epsilon),  0 <= lambda_j <= 1,  sum_j lambda_j = k/2,
///   ||n1|| = ||n2|| = 1,
///
/// then the three situations: Angle(n1,n2) <= pi/6 -> off-edge; > pi/6 and Cost <= 0.25 -> edge
/// zone; > pi/6 and Cost > 0.25 -> off-edge (thin tubes).
///
/// Solver (exact alternating minimization): for fixed targets the lambda problem is a fractional
/// knapsack (sort c_j = w_j (rho1_j - rho2_j), give lambda = 1 to the floor(k/2) smallest and the
/// remaining fraction to the next one); for fixed lambda the optimal unit targets are the
/// normalized weighted means. Each half-step is a global minimization of its block, so the
/// objective never increases. Initialization as in the paper: 2-means of the k normals, lambda = 0.5.

#include "core/knn.h"
#include "core/types.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

enum class EdgeZoneMethod {
  Transport,  ///< eq:edge_zone, optimal transport with k/2 balance and distance weights (paper)
  KMeans,     ///< plain 2-means of the neighbour normals (the paper's Sec. sec:kmeans_init baseline)
};

/// What "Cost(p_i)" compared with 0.25 is normalized by.
enum class EdgeZoneCost {
  /// Objective divided by the sum of the weights: a weighted mean of ||n_j - n_hat||^2 in [0,4],
  /// independent of k and of epsilon's unit (default; our reading of the paper's 0.25:
  /// 0.25 = mean squared chord of ~29 degrees).
  WeightedMean,
  /// The objective value as written (a sum over k neighbours weighted by ~1e4): selectable for
  /// comparison, it makes the 0.25 threshold reject almost every point.
  Sum,
};

/// Cap on the alternations of the exact solver and on the 2- and 3-means iterations (steps 2 and
/// 3; each half-step is a global minimization of its block, and the alternation stops as soon as
/// the objective stops decreasing, within 3-10 alternations on the measured shapes).
inline constexpr int kTargetIterations = 50;
/// The largest angle between two of the three targets of a corner (EdgeZoneParams::corner_targets):
/// 5 pi / 6, the paper's largest dihedral angle.
inline constexpr double kCornerMaxAngleDeg = 150.0;

struct EdgeZoneParams {
  EdgeZoneMethod method = EdgeZoneMethod::Transport;  ///< formulation (paper: Transport)
  /// epsilon of eq:edge_zone, in squared length units of the paper's [-0.5,0.5]^3 frame
  /// (paper: 1e-4; with r = 2 delta ~ 0.01 at 50K points the weights vary by about 2x).
  double epsilon = 1e-4;
  double angle_deg = 30.0;       ///< Angle(n1,n2) threshold of the three situations (pi/6)
  double cost_threshold = 0.25;  ///< Cost(p_i) threshold of situations 2 and 3
  EdgeZoneCost cost = EdgeZoneCost::WeightedMean;  ///< normalization of Cost (see EdgeZoneCost)
  /// Corners (our deviation; false = the paper's three situations). Where three faces meet, two
  /// targets leave the third face's normals unexplained, so Cost exceeds 0.25 and the paper's
  /// situation 3 (thin tubes) labels the point off-edge: its blended step-1 normal then enters
  /// steps 4 and 5 of its edge-zone neighbours unregularized (measured on the clean 50K block:
  /// off-zone points within 1 delta of a corner with normals 20-24 degrees from every face, and 37
  /// of the 70 generated points farther than 0.1 delta from the GT curves within 3 delta of a
  /// corner). With corner_targets, a point of situation 3 is in the edge zone when the weighted
  /// spherical 3-means of the same normals and weights (spherical_three_means) has a Cost of at
  /// most cost_threshold and its three targets are pairwise between angle_deg and
  /// 150 degrees apart (5 pi / 6, the paper's largest dihedral angle): a thin tube's normals go round the axis and leave a 3-target
  /// Cost near 0.35, a thin sheet's two sides are nearly opposite. See the measurements at
  /// NormalRegularizationParams::curvature_f.
  bool corner_targets = true;
  /// The two faces meet within the ball (our deviation, rfeps-consolidation-11; false = the paper's
  /// situations). An edge is where two faces meet; the two targets of equa:FeatureZone also
  /// explain a ball that holds the two sheets of a wall or a slot thinner than the ball, whose
  /// normals are opposite (Angle(n1, n2) ~ 180 degrees, Cost ~ 0), and the paper's situation 2
  /// puts such points in the edge zone: steps 3-5 then treat a flat wall as a crease, and step 5
  /// puts edge points on its mid-surface. With faces_meet, a point of situation 2 is in the zone
  /// only when the line where the two targets' planes meet (each through the weighted centroid of
  /// the neighbours it explains) passes within the ball (its farthest neighbour); otherwise it
  /// is off-edge (counted in EdgeZoneResult::sheets). Parallel sheets never meet; at an edge of
  /// any dihedral angle the planes meet at the edge, within r of the points of its zone.
  bool faces_meet = true;
  /// Throws InvalidInputError on epsilon <= 0, an angle outside (0,180), cost_threshold < 0,
  /// or angle_deg at or above kCornerMaxAngleDeg.
  void validate() const;
};

/// Optimal targets of one neighbourhood.
struct TwoTargetFit {
  Eigen::Vector3d n1 = Eigen::Vector3d::UnitZ(), n2 = Eigen::Vector3d::UnitZ();
  std::vector<double> lambda;  ///< one per normal (KMeans: 1 for cluster 1, 0 for cluster 2)
  double objective = 0;        ///< weighted objective of equa:FeatureZone / eq:edge_zone
  double weight_sum = 0;       ///< sum of the weights
  double angle_deg = 0;        ///< Angle(n1, n2)
  int iterations = 0;
};

/// The value of the eq:edge_zone objective for given lambda and targets (for tests and solvers).
double two_target_objective(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                            const std::vector<double>& lambda, const Eigen::Vector3d& n1,
                            const Eigen::Vector3d& n2);

/// Spherical 2-means of unit `normals` (unweighted; farthest-point seeding from normals[0]).
/// Returns the two unit centroids and the assignment (1 = first, 0 = second) in `assign`.
void two_means(const std::vector<Eigen::Vector3d>& normals, int max_iterations, Eigen::Vector3d& c1,
               Eigen::Vector3d& c2, std::vector<double>& assign);

/// Solves eq:edge_zone for one neighbourhood (`normals` unit, `weights` > 0, same size >= 1)
/// by the exact alternating solver, started from 2-means and lambda = 0.5.
TwoTargetFit fit_two_targets(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                             int max_iterations);

struct EdgeZoneResult {
  std::vector<std::uint8_t> in_zone;  ///< 1 for edge-zone points, else 0
  std::vector<double> angle_deg;      ///< Angle(n1,n2) per point
  std::vector<double> cost;           ///< Cost(p_i) per point (normalized per EdgeZoneCost)
  std::size_t count = 0;              ///< number of edge-zone points
  std::size_t thin = 0;               ///< points rejected by situation 3
  std::size_t corner = 0;             ///< situation-3 points admitted by the corner rule (in count)
  std::size_t sheets = 0;             ///< points whose two targets' planes do not meet in the ball (faces_meet)
};

/// Step 2 on every point. `P`, `N`: #P by 3 positions and unit normals (after step 1);
/// `nb`: neighbourhoods of P (self included). Throws InvalidInputError on invalid parameters or
/// mismatched sizes.
EdgeZoneResult edge_zone(const Points& P, const Points& N, const Neighbourhoods& nb, const EdgeZoneParams& params);

}  // namespace rfeps::pipeline
