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

/// How the 3x3 system of equa:6 is solved.
enum class EdgePointSolve {
  /// (sum_j n_j n_j^T + mu I)(z - p_i) = sum_j n_j n_j^T (p_j - p_i), as written (paper).
  Exact,
  /// Same, but the offset z - p_i is restricted to the eigenvectors of sum_j n_j n_j^T whose
  /// eigenvalue is at least `truncation` times the largest (our deviation, the truncated
  /// least-squares solve of dual contouring's quadric error functions). Along a feature line the
  /// smallest eigenvalue is ~k sin^2(normal tilt), comparable to mu = 0.01 for tilts of ~1-2
  /// degrees, so the exact solve lets z slide along the line (measured on the clean 50K cube:
  /// median 0.1 delta, 95th percentile 2.1 delta, max 25 delta), leaving coverage gaps; the
  /// truncated solve keeps p_i's position along the line (median 0.004 delta, 95th percentile
  /// 0.05 delta) and the number of gaps > 3 delta along the cube's edges drops from 39 to 24 (block
  /// 73 to 52), but the largest gap stays (6.0 vs 6.1 delta: those are where step 2 found no edge
  /// zone) and slightly fewer points lie within 0.1 delta of the line (cube 0.614 vs 0.628, block
  /// 0.674 vs 0.702), so Exact stays the default. Near a corner the third eigenvalue is large and
  /// the point is still pulled to the corner, as the paper notes.
  Truncated,
};

struct EdgePointsParams {
  double mu = 0.01;  ///< mu of equa:6 (paper 0.01; ablation 1, 0.01, 0.001)
  EdgePointSolve solve = EdgePointSolve::Exact;  ///< see EdgePointSolve (paper: Exact)
  /// Relative eigenvalue threshold of EdgePointSolve::Truncated, in (0,1).
  double truncation = 0.05;
  /// Generated points farther than this from their source p_i (units of delta) are dropped.
  /// 0 disables the test (paper: no such test).
  double max_shift = 0.0;
  /// A point generates an edge point only when at least this many of its neighbours have normals
  /// more than `other_side_angle_deg` away from its own (our deviation; 0 = the paper): with no
  /// neighbour on another face the planes of equa:6 coincide and z_i stays where p_i is, which
  /// need not be near an edge (step 2 also admits points up to ~r from an edge).
  int min_other_side = 1;
  double other_side_angle_deg = 30.0;  ///< angle defining "another face" for min_other_side
  /// Gap filling (our deviation; 0 = off, the paper): where two generated edge points lie on one
  /// feature line (see fill_edge_gaps) farther apart than 2 fill_spacing but at most this far
  /// (units of delta), points are inserted between them along the cubic Hermite curve of the two
  /// line directions, fill_spacing apart. Step 2 finds no edge zone where the random sampling
  /// leaves a stretch of an edge with only a few points, all of which carry one face's normal.
  /// Measured (consolidation_figures / edge_diagnostics, clean, 50K points, seed 7, defaults of
  /// rfeps-consolidation-4), off -> 10: largest gap along the GT edges cube 6.55 -> 2.00 delta
  /// (gaps > 3 delta 24 -> 0), block 5.22 -> 5.08 (63 -> 3), L-bracket 5.16 -> 3.97; generated
  /// points within 0.1 delta of the GT curves cube 0.976 -> 0.972, block 0.901 -> 0.895 (of the
  /// inserted ones 0.925 and 0.839). End to end (14 models of builtin_and_cgal4, RFEPS + RPD,
  /// results/defaults4_study_builtin_cgal4/, adaptive_cap vs adaptive_cap_fill), means: clean EF1
  /// 0.711 -> 0.714, F1 0.847 -> 0.848, CD x1e4 0.210 -> 0.365 (rotor 1.44 -> 3.05, wedge150 0.45
  /// -> 1.02); 0.5% EF1 0.535 -> 0.541; 1% level. So it stays off by default.
  double fill_gap_length = 0.0;
  double fill_spacing = 1.0;     ///< spacing of the inserted points, units of delta
  double fill_angle_deg = 10.0;  ///< tolerance of the line-direction tests of fill_edge_gaps
  /// Throws InvalidInputError on mu <= 0, max_shift < 0, min_other_side < 0, an angle outside (0,180),
  /// a truncation outside (0,1), a negative or non-finite fill_gap_length,
  /// fill_spacing <= 0 or fill_angle_deg outside (0,90).
  void validate() const;
};

struct EdgePointsResult {
  Points P;                 ///< #E by 3 generated edge points
  Points N;                 ///< #E by 3 normals (those of their source points)
  std::vector<int> source;  ///< index of the source edge-zone point of each
  std::size_t dropped = 0;  ///< removed by max_shift or min_other_side
  std::size_t filled = 0;   ///< inserted by fill_edge_gaps (included in P)
};

/// Closed-form solution of equa:6 for one point: `p` the source, `Pj`/`Nj` neighbour positions and
/// unit normals (k each). Exposed for tests.
Eigen::Vector3d solve_edge_point(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& Pj,
                                 const std::vector<Eigen::Vector3d>& Nj, double mu);
/// The same with EdgePointSolve::Truncated at relative threshold `truncation`.
Eigen::Vector3d solve_edge_point_truncated(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& Pj,
                                           const std::vector<Eigen::Vector3d>& Nj, double mu, double truncation);

/// Step 5 on every point with in_zone[i] != 0. `P`, `N`: #P by 3; `nb`: neighbourhoods;
/// `delta` only for max_shift. Output in increasing source index (independent of threads).
/// Throws InvalidInputError on invalid parameters or mismatched sizes.
EdgePointsResult generate_edge_points(const Points& P, const Points& N, const Neighbourhoods& nb,
                                      const std::vector<std::uint8_t>& in_zone, double delta,
                                      const EdgePointsParams& params);

/// Gap filling (EdgePointsParams::fill_gap_length > 0), applied to the result of
/// generate_edge_points in place. Each edge point gets the line direction of its source's
/// neighbourhood: the eigenvector of the smallest eigenvalue l0 of sum_j n_j n_j^T, kept when
/// l0 <= 0.1 l1 (two distinct normal groups, not a corner or a plane). Each such point links to
/// its nearest edge point ahead and behind along that direction among those within
/// fill_gap_length x delta whose direction agrees with its own and with the segment joining them
/// within fill_angle_deg and that lie within delta of its line. Linked pairs farther apart than 2
/// fill_spacing x delta are filled, fill_spacing x delta apart, along the Hermite curve (straight
/// lines stay straight), unless an inserted point would lie farther than r (the ball radius,
/// `r`) from every point of `P`: a gap across a groove or a hole is not an edge. Inserted points
/// take the normal and source of the nearer end. Output order independent of the threads.
void fill_edge_gaps(EdgePointsResult& ep, const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                    double r, const EdgePointsParams& params);

}  // namespace rfeps::pipeline
