#pragma once
/// \file consolidation_json.h
/// JSON <-> pipeline::ConsolidationParams for the "consolidation" section of a config file.
///
/// Layout (every key optional, defaults = this code's, listed in configs/paper_defaults.json;
/// the Params structs of pipeline/*.h document each key, its unit and the paper's value):
///   { "renormalize_after_refinement": true,
///     "neighbourhood": {"radius": 2, "spacing_k": 6, "noisy_radius": 3, "noise_threshold": 0.42},
///     "denoise": {"xi": 0.01, "scaling": "paper"|"normalized", "orientation": "mst"|"patches"|"input_normals",
///                 "patch_orientation": {"parity": {"enabled": true, "thin_sheets": true}},
///                 "sharp_normals": true, "side_aware": true, "sharp_curvature_f": 30,
///                 "filter_angle_deg": 30, "max_offset_noise": 6, "max_iterations": 30},
///     "edge_zone": {"method": "transport"|"kmeans", "epsilon": 1e-4, "angle_deg": 30,
///                   "cost_threshold": 0.25, "cost": "weighted_mean"|"sum", "corner_targets": true,
///                   "faces_meet": true},
///     "normal_regularization": {"method": "transport"|"kmeans", "pick": "plane"|"count",
///                               "support_radius": 1.5, "curvature_f": 100},
///     "refine_points": {"scope": "near_edge_zone"|"edge_zone"|"all", "angle_deg": 30},
///     "edge_points": {"mu": 0.01, "max_shift": 1, "min_other_side": 1, "fill_gap_length": 10},
///     "perturbation": {"stage": "none"|"before_edge_zone"|"before_edge_points",
///                      "flip_fraction": 0, "tau": 0, "seed": 1} }
/// The settings removed in rfeps-consolidation-11 are constants of the stage that uses them, with
/// the measurement behind each; a config that names one is refused as an unknown key.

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
