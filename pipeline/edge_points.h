#pragma once
/// \file edge_points.h
/// Step 5 (paper Sec. 3.3, eq. `equa:6`): for each edge-zone point p_i,
///
///   z_i = argmin_z sum_{p_j in Neigh(p_i)} ((z - p_j) . n_j)^2 + mu ||z - p_i||^2,
///
/// i.e. (sum_j n_j n_j^T + mu I) (z - p_i) = sum_j n_j n_j^T (p_j - p_i), a symmetric positive
/// definite 3x3 system (mu > 0) solved in closed form (adjugate / determinant). The z_i are *added*
/// to the set, labelled PointLabel::EdgePoint. Both terms have units length^2, so mu is
/// dimensionless; it is compared with the sum over ~k neighbours (k ~ 15 at r = 2 delta), so
/// mu = 0.01 mainly fixes the position along the feature line.

#include "core/knn.h"
#include "core/types.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// A neighbour is on "another face" (EdgePointsParams::min_other_side) when its normal is more than
/// this many degrees from the source's: the paper's pi/6.
inline constexpr double kOtherSideAngleDeg = 30.0;
/// Gap filling (EdgePointsParams::fill_gap_length): the spacing of the inserted points (units of
/// delta; gaps over twice it are filled), the tolerance of its line-direction tests (degrees) and
/// the trust test of the points that start a fill: an RMS distance from the planes (p_j, n_j) of the
/// source's neighbourhood of at most kFillResidualFactor x the median of that residual over the
/// edge points with a line direction, or kFillResidualFloor x delta, whichever is larger. Measured
/// (consolidation_figures, clean 50K, seed 7), within 0.1 delta, untested -> trust test: wedge120
/// 0.739 -> 0.845 (no filling 0.873), wedge60 0.924 -> 0.934 (0.950), block 0.991 -> 0.992, cube
/// 0.997 -> 0.997; the cube's and block's largest gaps stay 2.72 and 2.80 delta (with a floor of
/// 0.02 delta they are 4.37 and 3.68). Spacing 1 instead of 1.4 gave the same end-to-end means
/// (defaults8_study). A Truncated solve of equa:6 and junction ends for the filling, both measured
/// worse and off, were removed in rfeps-consolidation-11 with their settings.
inline constexpr double kFillSpacing = 1.4;
inline constexpr double kFillAngleDeg = 10.0;
inline constexpr double kFillResidualFactor = 3.0;
inline constexpr double kFillResidualFloor = 0.05;

struct EdgePointsParams {
  double mu = 0.01;  ///< mu of equa:6 (paper 0.01; ablation 1, 0.01, 0.001)
  /// Generated points farther than this from their source p_i (units of the ball radius r) are
  /// dropped (our deviation; 0 = the paper, which has no such test). The planes of equa:6 are
  /// those of Neigh(p_i), an r-ball: a solution outside it extrapolates them, and where they are
  /// nearly parallel (the two sides of a slot or of a thin slab, a shallow crease under noise) it
  /// lies arbitrarily far off, where the restricted diagram then connects it to the surface.
  /// Default 1 (the ball) since rfeps-consolidation-11. Measured (50K, seed 1, RFEPS + RPD, issue
  /// 20's ABC parts), off -> 3 delta: abc5 at 0.5% noise CD x1e4 79.7 -> 0.37, F1 0.54 -> 0.69; clean
  /// abc9 CD 0.34 -> 0.13, genus 11 -> 0 (GT 0); clean abc8 CD 0.50 -> 0.14.
  double max_shift = 1.0;
  /// A point generates an edge point only when at least this many of its neighbours have normals
  /// more than kOtherSideAngleDeg away from its own (our deviation; 0 = the paper): with no
  /// neighbour on another face the planes of equa:6 coincide and z_i stays where p_i is, which
  /// need not be near an edge (step 2 also admits points up to ~r from an edge).
  int min_other_side = 1;
  /// Gap filling (our deviation; 0 = off, the paper): where two generated edge points lie on one
  /// feature line (see fill_edge_gaps) farther apart than 2 kFillSpacing but at most this far
  /// (units of delta), points are inserted between them along the cubic Hermite curve of the two
  /// line directions, kFillSpacing apart. Step 2 finds no edge zone where the random sampling
  /// leaves a stretch of an edge with only a few points, all of which carry one face's normal.
  /// Default 10 with fill_spacing 1.4 since rfeps-consolidation-8 (so only gaps over 2.8 delta
  /// are filled). Measured (consolidation_figures, clean 50K, seed 7, with the trust test),
  /// off -> 10 / 1.4: largest gap along the GT edges cube 6.55 -> 2.72 delta, block 5.14 -> 2.80,
  /// L-bracket 4.41 -> 4.04; generated points within 0.1 delta of the GT curves cube 0.997 ->
  /// 0.997, block 0.993 -> 0.992, L-bracket 0.998 -> 0.997. Seeds 1, 2, 3: cube gaps 2.79 / 2.77 /
  /// 2.77, block 4.73 / 4.85 / 4.58 (at edge ends next to corners, where no pair of trusted edge
  /// points brackets the gap), within 0.1 delta block 0.991 / 0.986 / 0.995. End to end (14 models of
  /// builtin_and_cgal4, RFEPS + RPD, defaults8_study with fill_spacing 1), means, off -> on: clean
  /// CD x1e4 0.197 -> 0.156, EF1 0.714 -> 0.714; 0.5% EF1 0.545 -> 0.554; 1% EF1 0.211 -> 0.213.
  /// (Under rfeps-consolidation-4, with less accurate edge points, it raised the clean CD from
  /// 0.210 to 0.365 and stayed off.)
  double fill_gap_length = 10.0;
  /// Throws InvalidInputError on mu <= 0, a negative max_shift, min_other_side or fill_gap_length,
  /// or a non-finite value.
  void validate() const;
};

struct EdgePointsResult {
  Points P;                 ///< #E by 3 generated edge points
  Points N;                 ///< #E by 3 normals (those of their source points)
  std::vector<int> source;  ///< index of the source edge-zone point of each
  std::size_t dropped = 0;  ///< removed by max_shift or min_other_side
  std::size_t filled = 0;   ///< inserted by fill_edge_gaps (included in P)
  /// Per point, for a layout-independent order: -1 for generated points; for inserted ones the
  /// source of the far end of their gap and their count (1, 2, ...) from the near end.
  std::vector<int> fill_far_source, fill_step;
};

/// Closed-form solution of equa:6 for one point: `p` the source, `Pj`/`Nj` neighbour positions and
/// unit normals (k each). Exposed for tests.
Eigen::Vector3d solve_edge_point(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& Pj,
                                 const std::vector<Eigen::Vector3d>& Nj, double mu);
/// Step 5 on every point with in_zone[i] != 0. `P`, `N`: #P by 3; `nb`: neighbourhoods;
/// `r` (the ball radius) only for max_shift. Output in increasing source index (independent of threads).
/// Throws InvalidInputError on invalid parameters or mismatched sizes.
EdgePointsResult generate_edge_points(const Points& P, const Points& N, const Neighbourhoods& nb,
                                      const std::vector<std::uint8_t>& in_zone, double r,
                                      const EdgePointsParams& params);

/// Gap filling (EdgePointsParams::fill_gap_length > 0), applied to the result of
/// generate_edge_points in place. Each edge point gets the line direction of its source's
/// neighbourhood: the eigenvector of the smallest eigenvalue l0 of sum_j n_j n_j^T, kept when
/// l0 <= 0.1 l1 (two distinct normal groups, not a corner or a plane). Each such point links to
/// its nearest edge point ahead and behind along that direction among those within
/// fill_gap_length x delta whose direction agrees with its own and with the segment joining them
/// within kFillAngleDeg and that lie within delta of its line; only trusted points (kFillResidualFactor)
/// start a link. Linked pairs farther apart than 2 kFillSpacing x delta are filled, kFillSpacing x
/// delta apart, along the Hermite curve (straight
/// lines stay straight), unless an inserted point would lie farther than r (the ball radius,
/// `r`) from every point of `P`: a gap across a groove or a hole is not an edge. Inserted points
/// take the normal and source of the nearer end. Output order independent of the threads.
void fill_edge_gaps(EdgePointsResult& ep, const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                    double r, const EdgePointsParams& params);

/// Step 5 as consolidate() runs it: generate_edge_points, then fill_edge_gaps (`r` the ball
/// radius, used by the filling only).
EdgePointsResult edge_points_step(const Points& P, const Points& N, const Neighbourhoods& nb,
                                  const std::vector<std::uint8_t>& in_zone, double delta, double r,
                                  const EdgePointsParams& params);

}  // namespace rfeps::pipeline
