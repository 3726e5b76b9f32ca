#include "config/reconstruction_json.h"

#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <map>

namespace rfeps::config {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InvalidInputError(path + ": " + what);
}

void require_object(const json& j, const std::string& path) {
  if (!j.is_object()) fail(path, "expected an object");
}

double get_number(const json& v, const std::string& path) {
  if (!v.is_number()) fail(path, "expected a number");
  return v.get<double>();
}
int get_int(const json& v, const std::string& path) {
  if (!v.is_number_integer()) fail(path, "expected an integer");
  const auto x = v.get<long long>();
  if (x < -(1LL << 30) || x > (1LL << 30)) fail(path, "integer out of range");
  return static_cast<int>(x);
}
bool get_bool(const json& v, const std::string& path) {
  if (!v.is_boolean()) fail(path, "expected true or false");
  return v.get<bool>();
}

/// Applies a table of key handlers to an object; unknown keys are errors.
void apply(const json& j, const std::string& path,
           const std::map<std::string, std::function<void(const json&, const std::string&)>>& keys) {
  require_object(j, path);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const auto k = keys.find(it.key());
    const std::string sub = path + "." + it.key();
    if (k == keys.end()) {
      std::string known;
      for (const auto& [name, f] : keys) known += (known.empty() ? "" : ", ") + name;
      fail(sub, "unknown key (known: " + known + ")");
    }
    k->second(it.value(), sub);
  }
}

}  // namespace

pipeline::ReconstructionParams reconstruction_params_from_json(const json& j, const std::string& path) {
  pipeline::ReconstructionParams p;
  auto& b = p.base;
  auto& w = p.power;
  auto& r = p.repair;
  auto& f = p.features;
  apply(j, path,
        {{"delta", [&](const json& v, const std::string& s) { p.delta = get_number(v, s); }},
         {"base_surface",
          [&](const json& v, const std::string& s) {
            apply(v, s,
                  {{"backend",
                    [&](const json& x, const std::string& t) {
                      if (!x.is_string()) fail(t, "expected a string (\"open3d\" or \"cgal\")");
                      const auto name = x.get<std::string>();
                      if (name == "open3d") b.backend = pipeline::PoissonBackend::Open3DScreened;
                      else if (name == "cgal") b.backend = pipeline::PoissonBackend::CgalDelaunay;
                      else fail(t, "unknown backend \"" + name + "\" (expected \"open3d\" or \"cgal\")");
                    }},
                   {"depth", [&](const json& x, const std::string& t) { b.depth = get_int(x, t); }},
                   {"scale", [&](const json& x, const std::string& t) { b.scale = get_number(x, t); }},
                   {"linear_fit", [&](const json& x, const std::string& t) { b.linear_fit = get_bool(x, t); }},
                   {"density_trim_quantile",
                    [&](const json& x, const std::string& t) { b.density_trim_quantile = get_number(x, t); }},
                   {"keep_largest_component",
                    [&](const json& x, const std::string& t) { b.keep_largest_component = get_bool(x, t); }},
                   {"min_component_area_fraction",
                    [&](const json& x, const std::string& t) { b.min_component_area_fraction = get_number(x, t); }},
                   {"threads", [&](const json& x, const std::string& t) { b.threads = get_int(x, t); }},
                   {"cgal_angle_deg", [&](const json& x, const std::string& t) { b.cgal_angle_deg = get_number(x, t); }},
                   {"cgal_radius", [&](const json& x, const std::string& t) { b.cgal_radius = get_number(x, t); }},
                   {"cgal_distance", [&](const json& x, const std::string& t) { b.cgal_distance = get_number(x, t); }}});
          }},
         {"power_diagram",
          [&](const json& v, const std::string& s) {
            apply(v, s,
                  {{"edge_weight", [&](const json& x, const std::string& t) { w.edge_weight = get_number(x, t); }},
                   {"other_weight", [&](const json& x, const std::string& t) { w.other_weight = get_number(x, t); }}});
          }},
         {"repair",
          [&](const json& v, const std::string& s) {
            apply(v, s,
                  {{"max_rounds", [&](const json& x, const std::string& t) { r.max_rounds = get_int(x, t); }},
                   {"min_component_fraction",
                    [&](const json& x, const std::string& t) { r.min_component_fraction = get_number(x, t); }},
                   {"fill_holes", [&](const json& x, const std::string& t) { r.fill_holes = get_bool(x, t); }}});
          }},
         {"feature_lines", [&](const json& v, const std::string& s) {
            apply(v, s,
                  {{"dihedral_min_deg", [&](const json& x, const std::string& t) { f.dihedral_min_deg = get_number(x, t); }},
                   {"dihedral_max_deg", [&](const json& x, const std::string& t) { f.dihedral_max_deg = get_number(x, t); }}});
          }}});
  try {
    p.validate();
  } catch (const InvalidInputError& e) {
    fail(path, e.what());
  }
  return p;
}

json reconstruction_params_to_json(const pipeline::ReconstructionParams& p) {
  return json{
      {"delta", p.delta},
      {"base_surface",
       {{"backend", p.base.backend == pipeline::PoissonBackend::Open3DScreened ? "open3d" : "cgal"},
        {"depth", p.base.depth},
        {"scale", p.base.scale},
        {"linear_fit", p.base.linear_fit},
        {"density_trim_quantile", p.base.density_trim_quantile},
        {"keep_largest_component", p.base.keep_largest_component},
        {"min_component_area_fraction", p.base.min_component_area_fraction},
        {"threads", p.base.threads},
        {"cgal_angle_deg", p.base.cgal_angle_deg},
        {"cgal_radius", p.base.cgal_radius},
        {"cgal_distance", p.base.cgal_distance}}},
      {"power_diagram", {{"edge_weight", p.power.edge_weight}, {"other_weight", p.power.other_weight}}},
      {"repair",
       {{"max_rounds", p.repair.max_rounds},
        {"min_component_fraction", p.repair.min_component_fraction},
        {"fill_holes", p.repair.fill_holes}}},
      {"feature_lines",
       {{"dihedral_min_deg", p.features.dihedral_min_deg}, {"dihedral_max_deg", p.features.dihedral_max_deg}}}};
}

}  // namespace rfeps::config
