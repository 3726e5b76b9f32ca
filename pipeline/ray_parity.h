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
  /// t = 0) starts a new crossing.
  int crossings(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double gap) const;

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

/// Parameters of the ray-parity check of orient_normals_patches (PatchOrientationParams::parity).
struct RayParityParams {
  /// Run the check (our addition; false = the patch orientation as before rfeps-consolidation-9).
  bool enabled = true;
  /// Disc radius, in units of the spacing delta (the median nearest-neighbour distance).
  double disc_radius = 1.5;
  /// Hits closer than this along a ray are one crossing, in units of delta.
  double gap = 1.0;
  /// Rays are cast (along +n and -n) from at most this many points of each patch, spread evenly
  /// over its members.
  int rays_per_patch = 64;
  /// A patch is flipped when at least this fraction of its decided points say inward ...
  double majority = 0.75;
  /// ... and at least this many of its points were decided (+n even and -n odd, or the reverse).
  int min_decided = 8;
  /// A patch whose decided points split with at least this fraction on the minority side joins
  /// two sheets: each of its points then takes the sign of its own rays where they decide.
  double mixed_fraction = 0.2;
  /// The check is skipped when fewer than this fraction of all cast points are decided (an open
  /// surface: rays escape through its holes).
  double min_decided_fraction = 0.5;
  /// Thin sheets (step 3c, our addition in rfeps-consolidation-10; false = rfeps-consolidation-9).
  /// Where step 1 pulled the two sheets of a thin crease together (near a 15- or 30-degree edge
  /// at 0.5% noise), a point's rays cross nothing either way, its own sheet group spanning the
  /// whole solid, and 3b keeps its patch's sign, wrong for one of the sheets. Such a point takes
  /// the side of the local mid-surface its input position lies on: n flips when
  /// (q_i - c_i) . n < 0, q_i the input position, c_i the mean of the denoised neighbours whose
  /// normal lines are within thin_angle_deg of n. With noise sigma and sheets t apart, a point is
  /// nearer its own sheet with probability Phi(t / 2 sigma); the nearest face being the most
  /// probable source, this is the best sign the positions give. Rays escape both ways from an
  /// open face too (an open box, a scan's hole), where the side is noise, so a point is signed
  /// only when also (a) its input neighbours spread about the mid-surface more than the cloud's
  /// do: v > thin_spread_ratio * median(v) + (thin_min_excess delta)^2, v the mean squared
  /// offset, smoothed thin_smoothing_passes times over the neighbourhoods; and (b) two sheets lie
  /// nearby: within thin_radius delta, the denoised points whose normal lines are within
  /// thin_angle_deg of n spread along n over at least thin_separation delta (10th to 90th
  /// percentile; the sheets beyond the collapsed band, where step 1 left them apart).
  /// Measured (consolidation_figures, 50K, seed 7; step-1 clear flips beyond 2 delta from the GT
  /// curves at 0.25 / 0.5 / 1% noise), off -> on: wedge30 0.0026 / 0.0088 / 0.0598 -> 0.0013 /
  /// 0.0038 / 0.0551, wedge120 0.0077 / 0.0272 / 0.0370 -> 0.0044 / 0.0100 / 0.0332, wedge150
  /// 0.0689 / 0.1152 / 0.2062 -> 0.0445 / 0.0800 / 0.1618; the floor of any method (the nearest GT
  /// face opposing the source face) wedge30 0.0007 / 0.0032 / 0.0091, wedge120 0.0018 / 0.0081 /
  /// 0.0259, wedge150 0.0103 / 0.0288 / 0.0704. The cost, on open boxes (open:cube): 0.0000 /
  /// 0.0001 / 0.0009 -> 0.0001 / 0.0002 / 0.0015; without (b) 0.0066 / 0.0055 / 0.0115. A larger
  /// thin_radius (12) helps wedge150 at 0.5% (0.061) and costs open boxes more (open:block at 1%
  /// 0.0042 -> 0.0053 vs 0.0069 at thin_separation 1). Needs the neighbourhoods and the input
  /// positions (ThinSheetInput); without them it does nothing.
  bool thin_sheets = true;
  /// Neighbours whose normal lines differ from the point's by more than this (degrees) are not
  /// part of its mid-surface (those of the other face at a 90-degree edge).
  double thin_angle_deg = 40.0;
  /// (a): spread ratio to the median, ...
  double thin_spread_ratio = 1.3;
  /// ... plus this excess, in units of delta (for clean clouds, whose median spread is 0) ...
  double thin_min_excess = 0.1;
  /// ... after this many smoothing passes (a single ball's spread is noisy).
  int thin_smoothing_passes = 2;
  /// (b): ball radius and least spread of the sheets nearby, in units of delta.
  double thin_radius = 8.0;
  double thin_separation = 1.5;
  /// Throws InvalidInputError unless disc_radius > 0, gap > 0, rays_per_patch >= 1,
  /// 0.5 < majority <= 1, 0 < mixed_fraction <= 0.5, min_decided >= 1, 0 <= min_decided_fraction <= 1,
  /// 0 < thin_angle_deg < 90, thin_spread_ratio >= 1, thin_min_excess >= 0, thin_smoothing_passes >= 0,
/// thin_radius > 0 and thin_separation >= 0.
  void validate() const;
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

/// What step 3c needs: the neighbourhoods of the positions the rays start from and the input
/// positions before the denoising (rows matching).
struct ThinSheetInput {
  const Neighbourhoods& nb;
  const Points& input;
};

/// Step 3b of orient_normals_patches: `P` #P by 3 positions, `S` their oriented normals (signs
/// changed in place), `patch` the smooth patch of each point (0..np-1), `delta` the spacing that
/// scales the discs and the gap. Rays from up to rays_per_patch points of each patch; a patch
/// flips when at least `majority` of its decided points (at least min_decided) say inward, and
/// the points of a patch whose decided points split (minority >= mixed_fraction) take the sign
/// of their own rays. Nothing changes when under min_decided_fraction of the cast points decide.
/// With `thin` (and pp.thin_sheets), step 3c then signs the points of thin sheets
/// (RayParityParams::thin_sheets).
ParityCheckResult check_patch_signs(const Points& P, double delta, const std::vector<int>& patch, std::size_t np,
                                    const RayParityParams& pp, Points& S, const ThinSheetInput* thin = nullptr);

/// Vote of one point: +1 when the ray along +n crosses the surface an even number of times and
/// the ray along -n an odd number (n points outward), -1 for the reverse, 0 otherwise.
int parity_vote(const DiscScene& scene, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double gap);

}  // namespace rfeps::pipeline
