#pragma once
/// \file pipeline_run.h
/// One pipeline run as `rfeps run` and `rfeps batch` do it: consolidation method -> reconstruction
/// method -> (with a ground truth) the evaluation of issue 3, writing the outputs into a folder.

#include "config/pipeline_config.h"
#include "core/types.h"

#include <nlohmann/json.hpp>

#include <string>

namespace rfeps::app {

/// Ground truth of a run (optional).
struct GroundTruthRef {
  const TriangleMesh* mesh = nullptr;
  const FeatureCurves* features = nullptr;
  std::string mesh_file;       ///< for the report's `inputs`
  std::string feature_source;  ///< "builtin", "abc_yml:...", "dihedral:30", ...
};

/// Runs the methods of `cfg` on `input` and writes into `out_dir` (which must exist):
/// `consolidated.ply` (label property: 0 off-edge, 1 edge zone, 2 edge point), `mesh.ply`,
/// `feature_lines.obj` (RPD/RVD only). Returns a JSON object with `methods`, `times`
/// (seconds per stage: t0..t5 for rfeps consolidation, spr, rpd, repair, eval, total),
/// `consolidation` (counts, delta), `reconstruction` (counts, repair, valid) and, with a ground
/// truth, the evaluation keys of eval/REPORT_SCHEMA.md (`metrics`, `ceiling`, `settings`,
/// `mesh_health`, `flags`, `edge_samples`). Throws on invalid input or an unknown method.
nlohmann::json run_pipeline(const PointCloud& input, const config::PipelineConfig& cfg,
                            const GroundTruthRef* gt, const std::string& out_dir);

}  // namespace rfeps::app
