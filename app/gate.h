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
/// and evaluates it against `gt` with the conventions of `cfg.evaluation` (no ceiling, no
/// health). Returns {"method": "none+gd", "cd", "f1", "seconds"}. Call it before the pipeline:
/// CGAL's advancing front breaks some ties by handle addresses, and after the multi-threaded
/// stages of a run the heap is laid out differently from run to run (measured on abc9 at 0.5%:
/// CD x1e4 0.489-0.501 and once 2.10 after the pipeline, 0.491-0.492 every time before it).
/// `rfeps run --gate auto` computes the reference up to this many input points: CGAL's advancing
/// front on raw noisy points grows faster than linearly (block at 0.5% noise: 2.9 s at 50K, more
/// than 4 minutes at 1M, when the whole pipeline takes 21 s).
inline constexpr long kGateAutoPoints = 200000;

nlohmann::json gate_reference(const PointCloud& input, const config::PipelineConfig& cfg, const GroundTruthRef& gt);

/// The gate's verdict on `report` (a run_pipeline report with `metrics`, `ceiling`, `mesh_health`
/// and `ground_truth_topology`) against `reference` (gate_reference). Returns {"reference",
/// "failed", "reasons", "checked": {"cd", "f1", "topology"}}.
nlohmann::json gate_verdict(const nlohmann::json& report, const nlohmann::json& reference);

}  // namespace rfeps::app
