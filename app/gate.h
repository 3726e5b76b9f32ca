#pragma once
/// \file gate.h
/// The failure gate of `rfeps run` (eval/failure_gate.h): the same verdict `rfeps report` gives a
/// batch case, with the reference none+gd run here on the same input.

#include "app/pipeline_run.h"
#include "config/pipeline_config.h"
#include "core/types.h"

#include <nlohmann/json.hpp>

namespace rfeps::app {

/// Runs none+gd on `input` (positions only; PCA + consistently oriented normals, as in a batch)
/// and evaluates it against `gt` with the conventions of `cfg.evaluation` (no ceiling, no health),
/// then applies the gate to `report` (a run_pipeline report with `metrics`, `ceiling`,
/// `mesh_health` and `ground_truth_topology`). Returns {"reference": {"method", "cd", "f1",
/// "seconds"}, "failed", "reasons", "checked": {"cd", "f1", "topology"}}.
nlohmann::json run_gate(const PointCloud& input, const config::PipelineConfig& cfg, const GroundTruthRef& gt,
                        const nlohmann::json& report);

}  // namespace rfeps::app
