#pragma once
/// \file reconstruction_json.h
/// JSON <-> ReconstructionParams for the "reconstruction" section of a config file:
/// \code{.json}
/// "reconstruction": {
///   "delta": 0,
///   "base_surface": {"backend": "open3d", "depth": 0, "scale": 1.1, "linear_fit": false,
///                    "density_trim_quantile": 0, "keep_largest_component": false,
///                    "min_component_area_fraction": 0.01, "threads": 1, "thin_width": 3,
///                    "cgal_angle_deg": 20, "cgal_radius": 30, "cgal_distance": 0.375},
///   "power_diagram": {"edge_weight": 8, "other_weight": 0},
///   "repair": {"max_rounds": 8, "min_component_fraction": 0.01, "fill_holes": true},
///   "sheet_fallback": {"mode": "auto", "noise_ratio": -1},
///   "feature_lines": {"dihedral_min_deg": 15, "dihedral_max_deg": 165}
/// }
/// \endcode
/// Every key is optional (missing = default). "backend" is "open3d" (screened Poisson) or "cgal";
/// sheet_fallback "mode" is "auto" or "off" (the paper).

#include "pipeline/reconstruct.h"

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace rfeps::config {

/// Parameters from the section `j` (a JSON object), starting from the defaults.
/// \param path key path of `j` used in error messages ("reconstruction").
/// \throws InvalidInputError naming the key path on unknown keys, wrong types, or values that
///         fail ReconstructionParams::validate().
pipeline::ReconstructionParams reconstruction_params_from_json(const nlohmann::json& j,
                                                               const std::string& path = "reconstruction");

/// The full section for `p` (every key written), readable by reconstruction_params_from_json.
nlohmann::json reconstruction_params_to_json(const pipeline::ReconstructionParams& p);

}  // namespace rfeps::config
