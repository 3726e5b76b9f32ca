#pragma once
/// \file baselines_json.h
/// JSON <-> Params of the baseline methods (baselines/). Every reader takes a JSON object (null
/// = all defaults) and the key path of that object for error messages; a missing key keeps its
/// default, an unknown key or a wrong type throws InvalidInputError naming the full key path
/// (e.g. `consolidation.params.sharpness_angle: expected a number`), and the result is
/// validated. Writers emit every field, so `from_json(to_json(p)) == p`.

#include "baselines/advancing_front.h"
#include "baselines/ear.h"
#include "baselines/normals.h"
#include "baselines/rimls.h"

#include <nlohmann/json.hpp>

#include <string>

namespace rfeps::config {

/// Throws unless `j` is null or an empty object (methods without parameters, e.g. `none`).
void check_no_params(const nlohmann::json& j, const std::string& path);

baselines::NormalParams normal_params_from_json(const nlohmann::json& j, const std::string& path);
baselines::EarParams ear_params_from_json(const nlohmann::json& j, const std::string& path);
/// RIMLS consolidation (projection) parameters.
baselines::RimlsParams rimls_params_from_json(const nlohmann::json& j, const std::string& path);
/// RIMLS reconstruction: the RIMLS keys except `normals` / `use_input_normals` (the input
/// normals are always used), plus `cell`, `margin` and `min_component_fraction`.
baselines::RimlsMeshParams rimls_mesh_params_from_json(const nlohmann::json& j,
                                                       const std::string& path);
baselines::AdvancingFrontParams advancing_front_params_from_json(const nlohmann::json& j,
                                                                 const std::string& path);

nlohmann::json to_json(const baselines::NormalParams& p);
nlohmann::json to_json(const baselines::EarParams& p);
nlohmann::json to_json(const baselines::RimlsParams& p);
nlohmann::json to_json(const baselines::RimlsMeshParams& p);
nlohmann::json to_json(const baselines::AdvancingFrontParams& p);

}  // namespace rfeps::config
