#pragma once
/// \file reconstruct.h
/// Steps 6-7 of the paper (Sec. 3.4, `subsec:RPD_recon`) chained: base surface by screened Poisson,
/// projection, restricted power diagram and its dual, repair to a closed 2-manifold, feature lines.
/// Works on any oriented point cloud, labelled (edge points = label 2) or not.

#include "core/log.h"
#include "core/types.h"
#include "pipeline/base_surface.h"
#include "pipeline/feature_lines.h"
#include "pipeline/mesh_check.h"
#include "pipeline/mesh_repair.h"
#include "pipeline/power_diagram.h"

#include <vector>

namespace rfeps::pipeline {

/// Parameters of the reconstruction (steps 6-7).
struct ReconstructionParams {
  BaseSurfaceParams base;        ///< step 6
  PowerDiagramParams power;      ///< step 7 (weights in delta^2)
  RepairParams repair;           ///< output guarantees
  FeatureLineParams features;    ///< feature-line extraction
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
  /// Input index of every mesh vertex (#V).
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

}  // namespace rfeps::pipeline
