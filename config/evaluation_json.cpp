#include "config/evaluation_json.h"

#include "config/json_util.h"

namespace rfeps::config {

using namespace json_util;

eval::EvalParams evaluation_params_from_json(const json& j, const std::string& path) {
  eval::EvalParams p;
  apply(j, path,
        {{"normalization",
          [&](const json& v, const std::string& k) {
            try {
              p.normalization = parse_normalization(get_string(v, k));
            } catch (const InvalidInputError& e) {
              fail(k, e.what());
            }
          }},
         {"n_samples", [&](const json& v, const std::string& k) { p.n_samples = static_cast<std::size_t>(get_integer(v, k, 1, 1LL << 31)); }},
         {"seed", [&](const json& v, const std::string& k) { p.seed = static_cast<std::uint64_t>(get_integer(v, k, 0, 1LL << 62)); }},
         {"f1_threshold", [&](const json& v, const std::string& k) { p.f1_threshold = get_number(v, k); }},
         {"edge_radius", [&](const json& v, const std::string& k) { p.edge_radius = get_number(v, k); }},
         {"edge_max_abs_dot", [&](const json& v, const std::string& k) { p.edge_max_abs_dot = get_number(v, k); }},
         {"ef1_threshold", [&](const json& v, const std::string& k) { p.ef1_threshold = get_number(v, k); }},
         {"mode",
          [&](const json& v, const std::string& k) {
            try {
              p.mode = eval::parse_distance_mode(get_string(v, k));
            } catch (const InvalidInputError& e) {
              fail(k, e.what());
            }
          }},
         {"ocd_squared", [&](const json& v, const std::string& k) { p.ocd_squared = get_bool(v, k); }},
         {"oecd_feature_distance", [&](const json& v, const std::string& k) { p.oecd_feature_distance = get_number(v, k); }},
         {"ceiling", [&](const json& v, const std::string& k) { p.ceiling = get_bool(v, k); }},
         {"health", [&](const json& v, const std::string& k) { p.health = get_bool(v, k); }},
         {"self_intersections", [&](const json& v, const std::string& k) { p.health_params.self_intersections = get_bool(v, k); }}});
  try {
    p.validate();
  } catch (const InvalidInputError& e) {
    fail(path, e.what());
  }
  return p;
}

json evaluation_params_to_json(const eval::EvalParams& p) {
  return {{"normalization", to_string(p.normalization)},
          {"n_samples", p.n_samples},
          {"seed", p.seed},
          {"f1_threshold", p.f1_threshold},
          {"edge_radius", p.edge_radius},
          {"edge_max_abs_dot", p.edge_max_abs_dot},
          {"ef1_threshold", p.ef1_threshold},
          {"mode", eval::to_string(p.mode)},
          {"ocd_squared", p.ocd_squared},
          {"oecd_feature_distance", p.oecd_feature_distance},
          {"ceiling", p.ceiling},
          {"health", p.health},
          {"self_intersections", p.health_params.self_intersections}};
}

}  // namespace rfeps::config
