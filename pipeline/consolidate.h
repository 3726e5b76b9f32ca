#pragma once
/// \file consolidate.h
/// Point consolidation, paper steps 1 to 5 (Sec. 3.1-3.3): neighbourhoods, joint denoising and
/// normal initialization (eq:denoise_init), edge zone (eq:edge_zone), normal regularization
/// (eq:three), point refinement (eq:refinement) and edge-point generation (equa:6).
/// The input is mapped to the paper's frame ([-0.5,0.5]^3, longest side 1) for the computation and
/// the output is mapped back to the input's frame. The points are processed in Morton (Z-curve)
/// order (core/spatial_order.h) for cache locality, and the outputs come back in the input order
/// (edge points ordered by their source point): a memory layout, not a change of the method (a
/// permuted input gives the permuted output up to floating-point round-off).

#include "core/log.h"
#include "core/types.h"
#include "pipeline/denoise.h"
#include "pipeline/edge_points.h"
#include "pipeline/outlier_removal.h"
#include "pipeline/edge_zone.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/normal_regularization.h"
#include "pipeline/perturb_normals.h"
#include "pipeline/refine_points.h"

#include <cstddef>

namespace rfeps::pipeline {

struct ConsolidationParams {
  /// After step 4, re-estimate the normals of the off-edge points as sharp PCA normals of the
  /// refined positions (oriented as before) for step 5 (our deviation; false = the paper, where
  /// step 5 uses the step-1 normals of off-edge neighbours).
  bool renormalize_after_refinement = true;
  NeighbourhoodParams neighbourhood;                 ///< step 0: delta, r-balls
  DenoiseParams denoise;                             ///< step 1
  EdgeZoneParams edge_zone;                          ///< step 2
  NormalRegularizationParams normal_regularization;  ///< step 3
  RefinePointsParams refine_points;                  ///< step 4
  EdgePointsParams edge_points;                      ///< step 5
  NormalPerturbationParams perturbation;             ///< robustness experiments (off by default)
  OutlierRemovalParams outliers;                     ///< before step 0 (our addition, outlier_removal.h)
  /// Validates every stage's parameters (throws InvalidInputError).
  void validate() const;
};

/// Wall-clock seconds per stage.
struct ConsolidationTimes {
  double t0 = 0;  ///< normalization, spacing delta, neighbourhoods
  double t1 = 0;  ///< step 1: PCA normals, orientation, denoising
  double t2 = 0;  ///< step 2: edge zone
  double t3 = 0;  ///< step 3: normal regularization
  double t4 = 0;  ///< step 4: point refinement
  double t5 = 0;  ///< step 5: edge-point generation
  double total() const { return t0 + t1 + t2 + t3 + t4 + t5; }
};

struct ConsolidationResult {
  /// Outlier removal (outlier_removal.h): points removed before step 0.
  std::size_t outliers_removed = 0;
  double outlier_threshold = -1;  ///< the score bound used (input units); -1 when the removal is off
  bool outlier_plane_test = false;      ///< outliers present: the robust-plane test counted (outlier_removal.h)
  std::size_t outlier_plane_flagged = 0;  ///< points that test flagged (removed only when it counted)
  /// For each consolidated input point its row in the input, when the working resolution
  /// (resolution.h) or the outlier removal left some out (empty when every input row is used, in
  /// order).
  std::vector<int> kept_rows;
  /// The working resolution (resolution.h; -1 / 1 / 0 when neighbourhood.max_noise_ratio is 0):
  /// the noise estimate over the spacing, the sigma (input units), the share of the input points
  /// kept and their number (before the outlier removal).
  double resolution_noise_ratio = -1;
  double resolution_noise_sigma = -1;
  double resolution_fraction = 1;
  std::size_t resolution_kept = 0;
  /// The augmented set in the input frame: the #P consolidated input points (labels OffEdge or
  /// EdgeZone) followed by the generated edge points (label EdgePoint), with unit normals.
  PointCloud cloud;
  double delta = 0;             ///< average spacing in the input frame
  double delta_normalized = 0;  ///< average spacing in the paper's frame
  double radius = 0;            ///< r-ball radius in the input frame
  /// Estimated noise sigma in the input frame (estimate_noise_sigma) when the noise-adaptive
  /// radius (neighbourhood.noisy_radius > 0) or the offset cap (denoise.max_offset_noise > 0) is
  /// on, else -1.
  double noise_sigma = -1;
  std::size_t offsets_capped = 0;  ///< step-1 offsets shortened by denoise.max_offset_noise
  ConsolidationTimes times;
  std::size_t input_points = 0;
  std::size_t edge_zone_points = 0;   ///< step 2, label 1
  std::size_t thin_rejected = 0;      ///< step 2, situation 3
  std::size_t edge_points = 0;        ///< step 5, label 2 (added)
  std::size_t edge_points_dropped = 0;
  std::size_t edge_points_filled = 0;  ///< of edge_points, inserted by the gap filling
  std::size_t fallback_neighbourhoods = 0;  ///< points with the kNN fallback
  int components = 0;                 ///< components of the neighbourhood graph (orientation)
  /// Step 1's Patches orientation (DenoiseResult): its smooth patches and its ray-parity check.
  int orientation_patches = 0;
  ParityCheckResult parity;
  int denoise_iterations = 0;
  int refine_iterations = 0;
  std::size_t flipped_normals = 0;    ///< perturbation experiments
  Points step1_normals;               ///< #P by 3 normals after step 1 (input frame), for diagnostics
  Points step1_points;                ///< #P by 3 positions after step 1 (input frame), for diagnostics
};

/// The re-estimation after step 4 (ConsolidationParams::renormalize_after_refinement): the rows of
/// `N` of the points outside the edge zone become the sharp normals of the refined positions `P`
/// (sharp_pca_normals with `curvature_f`), oriented like `N`.
void renormalize_off_zone(const Points& P, const Neighbourhoods& nb, const std::vector<std::uint8_t>& in_zone,
                          double curvature_f, Points& N);

/// Runs steps 0-5 on `cloud` (positions required; its normals are used only when
/// params.denoise.orientation == InputNormals). `progress` (may be empty) is called after each
/// stage with the completed fraction; returning false throws Cancelled.
/// Throws InvalidInputError on invalid parameters or input (fewer than 7 points, NaN, ...).
ConsolidationResult consolidate(const PointCloud& cloud, const ConsolidationParams& params,
                                const ProgressCallback& progress = {});

}  // namespace rfeps::pipeline
