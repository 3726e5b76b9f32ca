#pragma once
/// \file evaluation_json.h
/// JSON <-> eval::EvalParams for the "evaluation" section of a config file:
/// \code{.json}
/// "evaluation": {"normalization": "unit_diagonal", "n_samples": 100000, "seed": 1,
///                "f1_threshold": 0.003, "edge_radius": 0.004, "edge_max_abs_dot": 0.2,
///                "ef1_threshold": 0.005, "mode": "samples", "ocd_squared": true,
///                "oecd_feature_distance": 0.005, "ceiling": true, "health": true,
///                "self_intersections": false}
/// \endcode
/// Every key is optional (missing = METRICS.md's convention).

#include "eval/metrics.h"

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace rfeps::config {

/// Throws InvalidInputError naming the key path on unknown keys, wrong types or invalid values.
eval::EvalParams evaluation_params_from_json(const nlohmann::json& j, const std::string& path = "evaluation");
/// The full section (every key written), readable by evaluation_params_from_json.
nlohmann::json evaluation_params_to_json(const eval::EvalParams& p);

}  // namespace rfeps::config
