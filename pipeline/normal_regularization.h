#pragma once
/// \file normal_regularization.h
/// Step 3 (paper Sec. 3.3, eq. `eq:three`): for every edge-zone point p_i, three unit targets
/// n1, n2, n3 and per-neighbour weights lambda_j^(1,2,3) in [0,1] summing to 1 minimize
///
///   sum_j (lambda_j^1 rho_1 + lambda_j^2 rho_2 + lambda_j^3 rho_3) / (||p_i - p_j||^2 + epsilon),
///
/// with lambda_j = 0 for edge-zone neighbours; the target with the largest sum_j lambda_j^d
/// (TargetPick::Count, the paper; the default TargetPick::Plane is our deviation)
/// replaces n_i. Exact alternating solver: for fixed targets each lambda_j is one-hot on the
/// nearest target (a linear function on the simplex is minimized at a vertex); for fixed lambda the
/// targets are normalized weighted means. This is weighted spherical 3-means, whose objective
/// never increases. The `KMeans` variant (paper Sec. sec:kmeans_init, k = 3) clusters all
/// neighbour normals, unweighted, edge-zone neighbours included.

#include "core/knn.h"
#include "core/types.h"

#include <array>
#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// Which of the three targets replaces n_i.
enum class TargetPick {
  /// The most significant target, the one with the largest sum_j lambda_j^d (paper).
  Count,
  /// Our deviation: the target whose plane passes nearest to p_i. Each target d defines the plane
  /// through the weighted centroid c_d of its neighbours (weights of eq:three) with normal n_d;
  /// among the targets holding at least `plane_min_fraction` of the eligible neighbours, the one
  /// minimizing |(p_i - c_d) . n_d| is taken (ties: the larger count). An edge-zone point near
  /// an edge has neighbours of both faces in its ball, and the larger group wins the count even
  /// when p_i lies on the other face; its normal is then the other face's, whose plane misses the
  /// edge by p_i's distance from it, and steps 4 and 5 build on that plane.
  Plane,
};

enum class RegularizationMethod {
  Transport,  ///< eq:three (paper)
  KMeans,     ///< plain 3-means of all neighbour normals
};

/// TargetPick::Plane: targets holding fewer than this fraction of the eligible neighbours are not
/// candidates (a target of a few stray normals; 0.15 kept every face of the block's and the
/// L-bracket's edges and corners as a candidate).
inline constexpr double kPlaneMinFraction = 0.15;
/// NormalRegularizationParams::curvature_f: the support of the curved-target fit (units of r) and
/// how close to the target its members' normals lie (radius 2 gave block 0.982 within 0.1 delta, 3
/// gave 0.984, 2.5 0.985; the angle of step 1's filter).
inline constexpr double kCurvatureRadius = 2.5;
inline constexpr double kCurvatureAngleDeg = 30.0;

struct NormalRegularizationParams {
  RegularizationMethod method = RegularizationMethod::Transport;  ///< formulation (paper: Transport)
  /// epsilon of eq:three, the same as eq:edge_zone's (consolidate() sets it from
  /// EdgeZoneParams::epsilon; squared length in the [-0.5,0.5]^3 frame). Not a separate setting.
  double epsilon = 1e-4;
  /// Which target replaces n_i (see TargetPick; paper: Count). Plane, measured on the clean 50K
  /// built-in shapes (consolidation_figures, seed 7), generated edge points within 0.1 delta of
  /// the GT curves, Count -> Plane: block 0.901 -> 0.912, L-bracket 0.919 -> 0.933, cube 0.976 ->
  /// 0.982 (before denoise.sharp_curvature_f; with it block 0.928 -> 0.941, L-bracket 0.955
  /// -> 0.965, wedge60 0.913 -> 0.926); fewer sources are dropped by edge_points.min_other_side
  /// (block 43 -> 1), since points at an edge keep their own face's normal. At 0.25-1% noise the
  /// figures move within their seed-to-seed spread. Also measured and not kept: merging targets
  /// closer than 30 degrees (block 0.941 -> 0.928), and a first-order fit of the target's normal
  /// field evaluated at p_i (block 0.931, cube 0.961).
  TargetPick pick = TargetPick::Plane;
  /// The candidates of eq:three are the points within support_radius x r of p_i (our deviation;
  /// 1 = the r-ball, the paper). An edge-zone point has few off-zone points in its own r-ball
  /// (1-7 on the block's round walls), so its targets are means of a handful of normals taken on
  /// one side of it. Measured, clean 50K (consolidation_figures, seed 7), edge points within 0.1
  /// delta of the GT curves, 1 -> 1.5: cube 0.982 -> 0.991, block 0.941 -> 0.962, L-bracket 0.963
  /// -> 0.971, cylinder 0.990 -> 1.000, wedge60 0.924 -> 0.939, wedge120 0.864 -> 0.881; median
  /// distance cube 0.0028 -> 0.0019 delta, block 0.0051 -> 0.0029. At 0.5% noise (r = 3 delta)
  /// the figures move within their seed-to-seed spread.
  double support_radius = 1.5;
  /// Curved targets (our deviation; 0 = off, the paper's target normal). A target is the mean of
  /// its neighbours' normals, i.e. the surface normal near their centroid, which on a curved face
  /// is off by (distance of p_i from that centroid) / R: the edge-zone points on the walls of the
  /// clean 50K block's round hole, pocket and slot got targets off by a median of 2.9 and a 95th
  /// percentile of 11 degrees, and equa:6 on their rims put 0.855 of the points within 0.1 delta.
  /// With curvature_f > 0, the off-edge points within kCurvatureRadius x r of p_i whose normals
  /// lie within kCurvatureAngleDeg of the chosen target (at least 8; the 1.5 r candidates hold
  /// fewer than 8 for a third of the block's zone points) are fitted by a quadric height field over
  /// the target's frame (fit_height_quadric), and where its F test passes at curvature_f, the
  /// quadric's normal at p_i replaces the target (unless it tilts over 45 degrees). Clean planes
  /// never pass, and noise on a plane passes with probability < 1e-4 at F > 100 once k >= 12.
  /// Measured with EdgeZoneParams::corner_targets (consolidation_figures, clean 50K, seed 7),
  /// edge points within 0.1 delta of the GT curves, off -> on: block 0.962 -> 0.985 (rims 0.855
  /// -> 0.978; zone wall normals median 2.9 -> 0.9, p95 11 -> 2.6 degrees), L-bracket 0.971 ->
  /// 0.994, cube 0.991 -> 0.991; radius 2 gave block 0.982, 3 gave 0.984; F 30 / 300 / 1000 gave
  /// 0.979 / 0.985 / 0.987 at radius 2.5. At 0.25-1% noise the figures move within their
  /// seed-to-seed spread.
  double curvature_f = 100.0;
  /// Throws InvalidInputError on epsilon <= 0, a support_radius under 1 or a negative or
  /// non-finite curvature_f.
  void validate() const;
};

struct NormalRegularizationResult {
  Points N;                    ///< #P by 3 normals: regularized for edge-zone points, unchanged otherwise
  std::size_t changed = 0;     ///< edge-zone points whose normal was replaced
  std::size_t no_support = 0;  ///< edge-zone points with no eligible neighbour (normal kept)
};

/// The clusters of the weighted spherical 3-means below.
struct ThreeMeans {
  std::array<Eigen::Vector3d, 3> target;  ///< unit targets
  std::array<double, 3> count{};          ///< number of entries assigned to each
  std::vector<int> assign;                ///< per entry: its target (-1 for weight 0)
};

/// Weighted spherical 3-means of unit `normals` with positive `weights` (entries with weight 0 are
/// ignored): farthest-point seeding, then alternation until no assignment changes or
/// `max_iterations`. Returns false when no entry has a positive weight.
bool spherical_three_means(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                           int max_iterations, ThreeMeans& out);

/// Weighted spherical 3-means of unit `normals` with positive `weights` (entries with weight 0
/// are ignored). Returns the most significant unit target (largest count), or false when no entry
/// has a positive weight.
bool most_significant_of_three(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                               int max_iterations, Eigen::Vector3d& out);

/// Step 3. `P`, `N`: #P by 3 positions and unit normals; `in_zone`: step-2 labels (#P);
/// `nb`: neighbourhoods; `r`: their ball radius, for support_radius (<= 0: the candidates are the
/// rows of `nb`, whatever support_radius says). Throws InvalidInputError on invalid parameters or
/// mismatched sizes.
NormalRegularizationResult regularize_normals(const Points& P, const Points& N, const Neighbourhoods& nb,
                                              const std::vector<std::uint8_t>& in_zone,
                                              const NormalRegularizationParams& params, double r = 0.0);

}  // namespace rfeps::pipeline
