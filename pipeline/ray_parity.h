#pragma once
/// \file ray_parity.h
/// Inside/outside by ray parity against a point cloud (our addition to step 1's orientation; the
/// paper orients with PCL's MST propagation). Each point is a disc of radius rho about its
/// unoriented normal line; a ray from a point of a closed surface crosses the surface an even
/// number of times when it leaves along the outward normal and an odd number when it leaves
/// along the inward one, whatever the orientation of the other points. Hits along a ray closer
/// than `gap` to the previous one belong to the same crossing (a sheet is many overlapping
/// noisy discs), and the hits chained to the ray's origin are its own sheet.

#include "core/knn.h"
#include "core/types.h"

#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// Discs of all points in a uniform grid (each disc in every cell its bounding cube overlaps)
/// for ray traversal (3D DDA, Amanatides and Woo).
class DiscScene {
 public:
  /// `P`, `N`: #P by 3 positions and unit normal lines (sign irrelevant), kept by reference (they
  /// must outlive the scene; their signs may change meanwhile); `radius` > 0: disc radius. Throws
  /// InvalidInputError on a size mismatch or a radius <= 0.
  DiscScene(const Points& P, const Points& N, double radius);

  /// Number of surface crossings of the ray o + t d, t > 0 (d unit), beyond the ray's own sheet:
  /// hits are sorted by t and a hit farther than `gap` from the previous one (the first: from
  /// t = 0) starts a new crossing. With `doubled` (#P flags), a crossing that hits a flagged disc
  /// counts twice (a band where two sheets were pulled together, step 3c).
  int crossings(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double gap,
                const std::vector<std::uint8_t>* doubled = nullptr) const;

  /// Cells of the grid (for tests).
  std::int64_t cells() const { return static_cast<std::int64_t>(dims_[0]) * dims_[1] * dims_[2]; }

 private:
  const Points& P_;
  const Points& N_;
  double radius_, h_;
  Eigen::Vector3d lo_;
  int dims_[3];
  std::vector<std::uint32_t> offset_;  // CSR over cells
  std::vector<std::uint32_t> entry_;   // point indices
};

/// Switches of the ray-parity check of orient_normals_patches (PatchOrientationParams::parity).
/// Its discs (1.5 delta), gap (1 delta), rays per patch (64) and the vote thresholds (a patch
/// flips when 3/4 of at least 8 decided points say inward; one whose minority is a fifth joins
/// two sheets; the check is skipped when under half of the cast points decide) are constants of
/// ray_parity.cpp, with the measurements behind them.
struct RayParityParams {
  /// Run the check (our addition; false = the patch orientation as before rfeps-consolidation-9).
  bool enabled = true;
  /// Thin sheets (step 3c, our addition; false = rfeps-consolidation-9's orientation). Where a
  /// wall (or a slot) is thinner than the balls, step 1 pulls its two sheets together, the rays of
  /// 3b no longer see one sheet behind the other, and the patch signs are wrong for one of them
  /// (on the 2-delta wall of a cup at 0.5% noise, half of the normals). Such points are found by
  /// the shape of step 1's offsets: e_i = (q_i - c_i) . n_i, q_i the input position and c_i the
  /// mean of the denoised neighbours whose normal lines are within 30 degrees of n_i, is a single
  /// Gaussian across one noisy sheet (kurtosis 3) and bimodal across two (kurtosis down to 1); the
  /// kurtosis of e over the neighbourhood, averaged twice over the neighbourhoods, below 2.2 (and
  /// a spread above 0.1 delta) marks two sheets: constants in ray_parity.cpp, with their reasons.
  /// Rays that start just beyond the two sheets then say what lies there: air on both sides (a
  /// wall: its sheets face away from their mid-surface), material on both (a slot: towards it), or
  /// one of each (a step between two levels: the signs of 3b stay); one decision per connected
  /// region, by the majority of its points. A wall point's normal then points to the side of the
  /// mid-surface its input position lies on: with sheets t apart and noise sigma a point is nearer
  /// its own sheet with probability Phi(t / 2 sigma), and the nearest sheet is its most probable
  /// source, so no sign computed from the positions does better (rfeps-consolidation-10 signed
  /// such points under other conditions: rays crossing nothing either way, a spread above 1.3x the
  /// cloud's median and two sheets within 8 delta, which miss parts that are thin everywhere).
  /// Measured: see RayParityParams in the commit of rfeps-consolidation-11 and docs/.
  bool thin_sheets = true;
};

/// Crossings among the hit distances t > 0 of one ray (sorted in place): a hit farther than `gap`
/// from the previous one (the first: from t = 0) starts a new crossing.
int count_crossings(std::vector<double>& hits, double gap);

/// What the ray-parity check of orient_normals_patches did (PatchOrientationParams::parity).
struct ParityCheckResult {
  bool ran = false;             ///< the check was enabled (and the cloud had more than 6 points)
  double decided_fraction = 0;  ///< fraction of the cast points whose rays decided
  int flipped_patches = 0;      ///< patches flipped by their rays
  int flipped_points = 0;       ///< points flipped (with their patch or alone)
  int mixed_patches = 0;        ///< patches whose points were decided one by one
  int thin_points = 0;          ///< points signed by their side of the mid-surface (step 3c)
  int thin_flipped = 0;         ///< ... of which were flipped
};

/// What step 3c needs: the input positions before the denoising (rows matching the positions the
/// rays start from).
struct ThinSheetInput {
  const Points& input;
  /// Output (may be null): resized to #P, 1 for the points step 3c signed (two sheets), else 0.
  std::vector<std::uint8_t>* signed_points = nullptr;
};

/// Step 3b of orient_normals_patches: `P` #P by 3 positions, `S` their oriented normals (signs
/// changed in place), `patch` the smooth patch of each point (0..np-1), `delta` the spacing that
/// scales the discs and the gap. Rays from up to 64 points of each patch; a patch flips when at
/// least 3/4 of its decided points (at least 8) say inward, and the points of a patch whose
/// decided points split (minority at least a fifth) take the sign of their own rays. Nothing
/// changes when under half of the cast points decide.
/// With `thin` (and pp.thin_sheets), step 3c then signs the points of thin sheets
/// (RayParityParams::thin_sheets).
ParityCheckResult check_patch_signs(const Points& P, double delta, const std::vector<int>& patch, std::size_t np,
                                    const RayParityParams& pp, Points& S, const ThinSheetInput* thin = nullptr);

/// Vote of one point: +1 when the ray along +n crosses the surface an even number of times and
/// the ray along -n an odd number (n points outward), -1 for the reverse, 0 otherwise.
int parity_vote(const DiscScene& scene, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double gap);

}  // namespace rfeps::pipeline
