#pragma once
/// \file pipeline_run.h
/// One pipeline run as `rfeps run` and `rfeps batch` do it: consolidation method -> reconstruction
/// method -> (with a ground truth) the evaluation of issue 3, writing the outputs into a folder.

#include "config/pipeline_config.h"
#include "core/types.h"

#include <nlohmann/json.hpp>

#include <string>

namespace rfeps::pipeline {
struct ConsolidationResult;
}

namespace rfeps::app {

/// Step 1's Patches orientation of a consolidation, for the reports (`rfeps consolidate`'s stats
/// JSON and the `consolidation` object of run and batch reports): {"patches", "parity":
/// {"decided_fraction", "flipped_patches", "flipped_points", "mixed_patches", "thin_points",
/// "thin_flipped"}}, the parity object null when the ray-parity check did not run.
nlohmann::json orientation_stats(const pipeline::ConsolidationResult& r);
/// The working resolution's report keys (pipeline/resolution.h) into `out`: "working_points" (the
/// points the steps ran on) and, when it ran, "resolution" {noise_ratio, noise_sigma, fraction, kept}.
void add_resolution_stats(const pipeline::ConsolidationResult& r, nlohmann::json& out);
/// The outlier removal's `outlier_threshold`, `outlier_plane_test` and `outlier_plane_flagged`
/// (pipeline/outlier_removal.h) into `out`, when the removal ran; rfeps run / batch and
/// rfeps consolidate's stats.
void add_outlier_stats(const pipeline::ConsolidationResult& r, nlohmann::json& out);

/// Faces farther than this many input spacings (delta, footnote 1) from every input point are
/// "bridged": the output spans a region the input has no points in.
inline constexpr double kBridgedDistance = pipeline::kBridgedDistance;
/// Its spacing is the mean over at most this many evenly strided input points.
inline constexpr Eigen::Index kBridgedSpacingQueries = 100000;
/// `rfeps run` warns above this bridged share: on the 56 area-uniform cases of
/// results/paper_defaults_builtin_cgal4 every output stays below 0.5% except rotor at 1% noise (19.9%,
/// CD x1e4 30.9); scans from 3 views bridge 5.6% on average (results/acquisition_builtin_cgal4).
inline constexpr double kBridgedWarning = 0.05;
/// The noise over the spacing of a consolidation's stats (`noise_sigma` / `delta` of the report's
/// `consolidation` object or of `rfeps consolidate`'s stats JSON): what the sheet fallback needs
/// (pipeline/reconstruct.h SheetFallbackParams::noise_ratio); -1 when either is missing.
double consolidation_noise_ratio(const nlohmann::json& info);

/// {"bridged_area_fraction": share of the mesh's area whose faces have their centroid farther than
/// kBridgedDistance x delta from every input point, "delta", "distance_delta"} (null fraction for an
/// empty mesh). Every report carries it as `coverage` (issue 23).
nlohmann::json bridged_area(const TriangleMesh& mesh, const Points& input);

/// Ground truth of a run (optional).
struct GroundTruthRef {
  const TriangleMesh* mesh = nullptr;
  const FeatureCurves* features = nullptr;
  std::string mesh_file;       ///< for the report's `inputs`
  std::string feature_source;  ///< "builtin", "abc_yml:...", "dihedral:30", ...
};

/// The consolidation stage of a run: what the reconstruction methods start from. It depends only
/// on the input cloud, `cfg.consolidation_method`, its params and `cfg.consolidation`, so one
/// stage can serve every reconstruction method of the same input (the batch executor reuses it).
struct ConsolidationStage {
  PointCloud cloud;      ///< consolidated points (labels for rfeps), with PCA normals when the method gives none
  nlohmann::json times;  ///< seconds: t0..t5 (rfeps), `consolidation` (the method), `normals` (when estimated)
  nlohmann::json info;   ///< the report's `consolidation` object (counts, delta, ...)
  Points step1_P, step1_N;  ///< rfeps: positions and normals after step 1 (for the `stage_figures`)
};

/// Runs the consolidation method of `cfg` on `input` (rfeps: pipeline::consolidate; "none": the
/// positions as given; a baseline: baselines::MethodRegistry). Baselines get positions only;
/// methods without normals get PCA + consistently oriented normals. Throws on invalid input or an
/// unknown method.
/// `external` (baselines/external.h) runs its program in `work_dir` (its input, output and logs;
/// "" = a temporary folder, removed afterwards); the stage's info then has `external` (command,
/// exit status, seconds, version).
ConsolidationStage run_consolidation(const PointCloud& input, const config::PipelineConfig& cfg,
                                     const std::string& work_dir = "");

/// Runs the methods of `cfg` on `input` and writes into `out_dir` (which must exist):
/// `consolidated.ply` (label property: 0 off-edge, 1 edge zone, 2 edge point), `mesh.ply`,
/// `feature_lines.obj` (RPD/RVD only). Returns a JSON object with `methods`, `times`
/// (seconds per stage: t0..t5 for rfeps consolidation, spr, rpd, repair, eval, total),
/// `consolidation` (counts, delta), `reconstruction` (counts, repair, valid) and, with a ground
/// truth, the evaluation keys of eval/REPORT_SCHEMA.md (`metrics`, `ceiling`, `settings`,
/// `mesh_health`, `ground_truth_topology`, `flags`, `edge_samples`) and `stage_figures` (how far each
/// stage is from the ground truth, eval/stage_figures.h: `input`, `step1`, `consolidated` (the
/// input points after step 4), `edge_points`, `base_surface` (rpd/rvd/spr)). Throws on invalid
/// input or an unknown method. Reconstruction `external` runs its program in `out_dir`
/// (`reconstruction.external`: command, exit status, seconds, version).
/// With `consolidated` given, its stage is used instead of running run_consolidation (it must be
/// the stage of the same input and config; its times and info are copied into the report).
nlohmann::json run_pipeline(const PointCloud& input, const config::PipelineConfig& cfg,
                            const GroundTruthRef* gt, const std::string& out_dir,
                            const ConsolidationStage* consolidated = nullptr);

}  // namespace rfeps::app
