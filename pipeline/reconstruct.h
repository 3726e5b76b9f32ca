#pragma once
/// \file reconstruct.h
/// Steps 6-7 of the paper (Sec. 3.4, `subsec:RPD_recon`) chained: base surface by screened Poisson,
/// projection, restricted power diagram and its dual, repair to a closed 2-manifold, feature lines.
/// Works on any oriented point cloud, labelled (edge points = label 2) or not.

#include "core/knn.h"
#include "core/log.h"
#include "core/types.h"
#include "pipeline/base_surface.h"
#include "pipeline/feature_lines.h"
#include "pipeline/mesh_check.h"
#include "pipeline/mesh_repair.h"
#include "pipeline/power_diagram.h"

#include <vector>

namespace rfeps::pipeline {

/// Our addition after step 7 (not in the paper): the output checked against the points, and the
/// unoriented-sheet fallback. Where the two sheets of a wall lie closer than the noise lets step 1
/// separate them, step 1 merges them into one sheet whose two sides no test on the positions can
/// tell apart (docs/robustness.md); screened Poisson then closes that sheet as if it were the
/// visible side of a solid (a hollow cap comes out as a solid puck: a membrane spans its opening)
/// and the restricted dual keeps the membrane, far from every point. When
///  - the noise could have merged two sheets that the sampling would hold apart: the consolidation's
///    noise estimate is at least kMergeableNoiseRatio spacings (a wall up to 2 sigma thick can
///    merge; one a spacing thick is still sampled on both sides), and
///  - more than kMaxBridgedFraction of the output's area lies farther than kBridgedDistance delta
///    from every point (bridged_area_fraction),
/// the fallback reconstructs the thickening of the sheet instead: every point twice, at p + e n and
/// p - e n with normals +n and -n (e = kSheetOffset delta, thickened_sheet), the same set whatever
/// the signs of the normals, so no orientation is needed. Its result, a closed shell 2e thick
/// around the points, is kept only when it bridges less area than the oriented surface. Below
/// that noise a bridged region is a gap in the data (a hole, the unseen side of a scan), which
/// the oriented surface closes as it should. `Off` = the paper.
struct SheetFallbackParams {
  enum class Mode { Off, Auto };
  Mode mode = Mode::Auto;
  /// The noise of the points' source over its spacing, as the consolidation estimated it
  /// (ConsolidationResult::noise_sigma / delta; `rfeps run` and the batch pass it); < 0 = unknown,
  /// and then the fallback does not run.
  double noise_ratio = -1.0;
  /// Throws InvalidInputError naming the offending field.
  void validate() const;
};

/// The fallback runs when more than this share of the output's area is bridged: the share above
/// which `rfeps run` warns (app/pipeline_run.h kBridgedWarning), not tuned. On the development
/// models (this share, against the consolidated points) the oriented outputs that pass the gate
/// bridge at most 4.5% (rotor_small at 0.5% noise), the 9 that the fallback replaces 7.1-30.7%.
inline constexpr double kMaxBridgedFraction = 0.05;
/// See SheetFallbackParams: two sheets 2 sigma apart can merge, and sheets less than a spacing
/// apart are not sampled apart anyway, so merging by the noise needs 2 sigma >= delta.
inline constexpr double kMergeableNoiseRatio = 0.5;
/// Output faces whose centroid lies farther than this many delta from every point are bridged
/// (the same 3 delta as the run report's `coverage`, app/pipeline_run.h).
inline constexpr double kBridgedDistance = 3.0;
/// Half the thickness of the fallback's shell, in delta: 1.5 delta keeps the shell at least three
/// octree cells thick at the finest depth that the automatic base-surface depth allows (cells >=
/// delta), so that the screened Poisson indicator can hold it.
inline constexpr double kSheetOffset = 1.5;
/// The finest octree depth of the fallback's shell (sheet_depth): depth 10 on 100K doubled points
/// is the cost of a 1M-point base surface.
inline constexpr int kMaxSheetDepth = 10;

/// Parameters of the reconstruction (steps 6-7).
struct ReconstructionParams {
  BaseSurfaceParams base;        ///< step 6
  PowerDiagramParams power;      ///< step 7 (weights in delta^2)
  RepairParams repair;           ///< output guarantees
  FeatureLineParams features;    ///< feature-line extraction
  SheetFallbackParams sheet_fallback;  ///< base-surface check and unoriented-sheet fallback (ours)
  /// Point spacing delta (paper footnote 1) in model units; 0 = compute it from the cloud
  /// (mean distance to the 6 nearest neighbours).
  double delta = 0.0;
  /// Throws InvalidInputError naming the offending field.
  void validate() const;
  /// The spacing to use for the #P by 3 points `P`: `delta` if set, else the mean distance to the
  /// 6 nearest neighbours. Throws InvalidInputError when that is zero (all points coincide).
  double resolved_delta(const Points& P) const;
};

/// Output of reconstruct().
struct ReconstructionResult {
  /// The surface: every vertex is an input point (unprojected), faces outward oriented.
  TriangleMesh mesh;
  /// Input index of every mesh vertex (#V). After the sheet fallback two vertices (the point's two
  /// offset copies) can share an input index.
  std::vector<int> vertex_index;
  /// Polylines along mesh edges between edge points.
  FeatureCurves features;
  double delta = 0.0;             ///< spacing used
  TriangleMesh base_mesh;         ///< the step-6 base surface
  BaseSurfaceResult base_stats;   ///< step-6 counters (mesh moved to base_mesh)
  RestrictedDual dual_stats;      ///< step-7 counters (faces moved into mesh, projected kept)
  RepairStats repair;             ///< what the repair did
  MeshCheck check;                ///< combinatorial check of `mesh`
  bool valid = false;             ///< check.valid(): closed, 2-manifold, outward, no degenerate faces
  /// bridged_area_fraction of the surface from the oriented points (before any fallback).
  double bridged_fraction = 0.0;
  /// The same of the sheet fallback's surface, -1 when the fallback did not run.
  double fallback_bridged_fraction = -1.0;
  bool sheet_fallback = false;    ///< the output is the sheet fallback's thickened shell
  double spr_seconds = 0.0;       ///< wall time of step 6
  double rpd_seconds = 0.0;       ///< wall time of step 7 (projection + regular triangulation + dual)
  double repair_seconds = 0.0;    ///< wall time of the repair and the check
  double feature_seconds = 0.0;   ///< wall time of the feature-line extraction
  double total_seconds = 0.0;     ///< wall time of reconstruct()
};

/// Reconstructs a closed polygonal surface interpolating the points of `cloud`.
/// \param cloud    #P by 3 positions with #P by 3 oriented (outward) unit normals — normals are
///                 required: this module does not estimate them (the consolidation steps 1-5 do);
///                 labels optional (label 2 = edge point, weight params.power.edge_weight).
/// \param progress optional; called with fractions in [0,1]; returning false throws Cancelled.
/// \returns the mesh and statistics. When a guarantee still fails after repair, `valid` is false
///          and `check` says which (a warning is also logged) — never silently.
/// \throws InvalidInputError for an empty cloud, fewer than 4 distinct points, missing normals,
///         NaN/Inf, bad parameters, or degenerate inputs without a 3D extent (e.g. all coplanar);
///         Cancelled when the progress callback asks to stop.
ReconstructionResult reconstruct(const PointCloud& cloud, const ReconstructionParams& params,
                                 const ProgressCallback& progress = {});

/// The octree depth of the sheet fallback's base surface (automatic depth only): the first depth,
/// from the oriented surface's on, whose cells (scale x the largest extent of `sheet` / 2^depth,
/// Open3D's octree) are at most `offset` wide, so that the shell, 2 offset thick, spans two cells
/// or more; at most kMaxSheetDepth. The automatic depth stops where the cells get narrower than
/// the spacing (base_surface.h); the shell is the exception because each of its sides is a copy of
/// the whole sheet. Measured (development models, 50K points, the fallback at depth 7 against 8):
/// the cap abc8 at 0.5% / 1% noise genus 40 / 17 against 12 / 1 (the GT's 1), CD and F1 level.
int sheet_depth(const PointCloud& sheet, double scale, double offset, int oriented_depth);

/// Share of the area of `mesh` in faces whose centroid is farther than `distance` from every point
/// of `points` (0 for an empty mesh or tree).
double bridged_area_fraction(const TriangleMesh& mesh, const KdTree& points, double distance);

/// The sheet fallback's cloud: every point twice, at p + offset n with normal n and at
/// p - offset n with normal -n (rows 0..#P-1 and #P..2#P-1); labels repeated likewise. The set
/// does not depend on the signs of the normals. `cloud` must have unit normals.
PointCloud thickened_sheet(const PointCloud& cloud, double offset);

}  // namespace rfeps::pipeline
