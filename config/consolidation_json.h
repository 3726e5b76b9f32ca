#pragma once
/// \file consolidation_json.h
/// JSON <-> pipeline::ConsolidationParams for the "consolidation" section of a config file.
///
/// Layout (every key optional, defaults = the paper's):
///   { "normalize": true, "renormalize_after_refinement": true,
///     "neighbourhood": {"radius": 2.0, "spacing_k": 6, "min_points": 6},
///     "denoise": {"xi": 0.1, "scaling": "paper"|"normalized", "sharp_normals": true, "sharp_curvature_f": 30,
///                 "orientation": "mst"|"input_normals", "max_iterations": 10,
///                 "relative_tolerance": 1e-5, "memory": 6},
///     "edge_zone": {"method": "transport"|"kmeans", "epsilon": 1e-4, "distance_weights": true,
///                   "angle_deg": 30, "cost_threshold": 0.25, "cost": "weighted_mean"|"sum",
///                   "corner_targets": true, "corner_max_angle_deg": 150,
///                   "max_iterations": 50},
///     "normal_regularization": {"method": "transport"|"kmeans", "epsilon": 1e-4, "max_iterations": 50,
///                               "pick": "plane"|"count", "plane_min_fraction": 0.15,
///                               "support_radius": 1.5, "curvature_f": 100, "curvature_radius": 2.5,
///                               "curvature_angle_deg": 30,
///                               "refit_near_zone": false, "refit_iterations": 2, "refit_angle_deg": 30},
///     "refine_points": {"scope": "near_edge_zone"|"edge_zone"|"all", "angle_deg": 30,
///                       "max_iterations": 30, "relative_tolerance": 1e-5, "memory": 6},
///     "edge_points": {"mu": 0.01, "max_shift": 1, "min_other_side": 1, "other_side_angle_deg": 30,
///                     "fill_gap_length": 10, "fill_spacing": 1.4, "fill_angle_deg": 10,
///                     "fill_residual_factor": 3, "fill_residual_floor": 0.05},
///     "perturbation": {"stage": "none"|"before_edge_zone"|"before_edge_points",
///                      "flip_fraction": 0, "tau": 0, "seed": 1} }

#include "pipeline/consolidate.h"

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace rfeps::config {

/// Reads `section` (a JSON object) over the defaults. Unknown keys, wrong types and invalid values
/// throw InvalidInputError naming the key path, e.g. "consolidation.denoise.xi: expected a number".
pipeline::ConsolidationParams consolidation_from_json(const nlohmann::json& section,
                                                      const std::string& path = "consolidation");

/// The full section for `params` (every key written); consolidation_from_json inverts it.
nlohmann::json consolidation_to_json(const pipeline::ConsolidationParams& params);

}  // namespace rfeps::config
