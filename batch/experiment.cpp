#include "batch/experiment.h"

#include "acquisition/acquisition.h"
#include "baselines/external.h"
#include "batch/hash.h"
#include "batch/json_check.h"
#include "batch/parameter_paths.h"
#include "core/errors.h"

#include <cstdio>
#include <filesystem>
#include <set>

namespace rfeps::batch {

namespace fs = std::filesystem;

using nlohmann::json;

json merge_patch(json target, const json& patch) {
  target.merge_patch(patch);
  return target;
}

json path_patch(const std::string& path, const json& value) {
  json patch = value;
  std::size_t end = path.size();
  while (true) {
    const std::size_t dot = path.rfind('.', end == 0 ? 0 : end - 1);
    const std::size_t begin = dot == std::string::npos ? 0 : dot + 1;
    patch = json{{path.substr(begin, end - begin), std::move(patch)}};
    if (dot == std::string::npos) break;
    end = dot;
  }
  return patch;
}

std::string resolve_parameter_path(const std::string& name_or_path) {
  if (name_or_path.find('.') != std::string::npos) return name_or_path;
  for (const auto& [name, path] : parameter_paths())
    if (name == name_or_path) return path;
  std::string list;
  for (const auto& p : parameter_paths()) list += (list.empty() ? "" : ", ") + p.first;
  throw InvalidInputError("unknown parameter name '" + name_or_path +
                          "' (known: " + list + "; or give a dotted key path)");
}

namespace {

const char* const kSections[] = {"consolidation", "reconstruction"};

bool is_section(const std::string& k) {
  for (const char* s : kSections)
    if (k == s) return true;
  return false;
}

/// A config patch: an object whose top-level keys are pipeline sections holding objects.
json check_patch(const json& p, const JsonPath& at) {
  require_object(p, at, {"consolidation", "reconstruction"});
  for (auto it = p.begin(); it != p.end(); ++it) require_object(it.value(), at / it.key());
  return p;
}

/// Checks a dotted path: identifiers separated by dots, first one a section.
std::string check_path(const std::string& path, const JsonPath& at) {
  if (path.empty()) at.fail("must not be empty");
  std::size_t begin = 0;
  bool first = true;
  while (true) {
    const std::size_t dot = path.find('.', begin);
    const std::string part = path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    if (part.empty()) at.fail("'" + path + "' has an empty key component");
    if (first && !is_section(part))
      at.fail("'" + path + "' must start with 'consolidation.' or 'reconstruction.'");
    if (first && dot == std::string::npos)
      at.fail("'" + path + "' names a whole section; give a key inside it");
    first = false;
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  return path;
}

std::string resolve_at(const std::string& key, const JsonPath& at) {
  try {
    return check_path(resolve_parameter_path(key), at);
  } catch (const InvalidInputError& e) {
    const std::string what = e.what();
    if (what.rfind(at.source(), 0) == 0) throw;  // already located
    at.fail(what);
  }
}

std::string value_label(const json& v, const JsonPath& at) {
  if (v.is_number()) return format_number(v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_string()) return v.get<std::string>();
  at.fail("sweep values must be numbers, strings or booleans, got " + json_type_name(v));
}

/// Parses a list of variants; the reference (`ref`, empty patch) comes first, added when absent.
std::vector<Variant> parse_variants(const json& list, const JsonPath& at, const std::string& ref) {
  get_nonempty_array(list, at);
  std::vector<Variant> out;
  out.push_back({ref, json::object()});
  bool ref_given = false;
  std::set<std::string> names{ref};
  const auto add = [&](Variant v, const JsonPath& where) {
    require_folder_name(v.name, where);
    if (v.name == ref) {
      if (ref_given) where.fail("duplicate name '" + v.name + "'");
      if (!v.patch.empty())
        where.fail("'" + ref + "' is the reference and must have an empty patch (give the variant another name)");
      ref_given = true;
      return;
    }
    if (!names.insert(v.name).second) where.fail("duplicate name '" + v.name + "'");
    out.push_back(std::move(v));
  };
  for (std::size_t i = 0; i < list.size(); ++i) {
    const JsonPath e_at = at[i];
    const json& e = list[i];
    require_object(e, e_at, {"name", "description", "config", "set", "sweep"});
    if (!e.contains("name")) e_at.fail("missing key 'name'");
    const std::string name = get_nonempty_string(e["name"], e_at / "name");
    if (e.contains("description")) get_string(e["description"], e_at / "description");
    const int forms = int(e.contains("config")) + int(e.contains("set")) + int(e.contains("sweep"));
    if (forms > 1) e_at.fail("give only one of 'config', 'set', 'sweep'");
    if (e.contains("sweep")) {
      const JsonPath s_at = e_at / "sweep";
      const json& s = e["sweep"];
      require_object(s, s_at, {"param", "path", "values"});
      if (int(s.contains("param")) + int(s.contains("path")) != 1)
        s_at.fail("needs exactly one of 'param' (a short name) or 'path' (a dotted key path)");
      std::string path;
      if (s.contains("param")) path = resolve_at(get_nonempty_string(s["param"], s_at / "param"), s_at / "param");
      else path = check_path(get_nonempty_string(s["path"], s_at / "path"), s_at / "path");
      if (!s.contains("values")) s_at.fail("missing key 'values'");
      const json& values = get_nonempty_array(s["values"], s_at / "values");
      for (std::size_t k = 0; k < values.size(); ++k) {
        const std::string label = value_label(values[k], (s_at / "values")[k]);
        add({name + "=" + label, path_patch(path, values[k])}, (s_at / "values")[k]);
      }
      continue;
    }
    Variant v{name, json::object()};
    if (e.contains("config")) v.patch = check_patch(e["config"], e_at / "config");
    if (e.contains("set")) {
      const JsonPath set_at = e_at / "set";
      require_object(e["set"], set_at);
      if (e["set"].empty()) set_at.fail("empty object");
      for (auto it = e["set"].begin(); it != e["set"].end(); ++it)
        v.patch = merge_patch(v.patch, path_patch(resolve_at(it.key(), set_at / it.key()), it.value()));
    }
    add(std::move(v), e_at / "name");
  }
  return out;
}

}  // namespace

Experiment parse_experiment(const json& doc, const std::string& source) {
  const JsonPath root(source);
  require_object(doc, root,
                 {"name", "description", "n_points", "noise_levels", "seeds", "base_config",
                  "parameter_sets", "methods", "robustness", "acquisition", "evaluation", "render"});
  Experiment x;
  x.source = source;
  x.name = doc.contains("name") ? get_nonempty_string(doc["name"], root / "name")
                                : std::filesystem::path(source).stem().string();
  if (doc.contains("description")) get_string(doc["description"], root / "description");
  if (doc.contains("n_points")) {
    x.n_points = get_uint(doc["n_points"], root / "n_points");
    if (x.n_points == 0) (root / "n_points").fail("must be at least 1");
  }
  if (doc.contains("noise_levels")) {
    const JsonPath at = root / "noise_levels";
    const json& a = get_nonempty_array(doc["noise_levels"], at);
    x.noise_levels.clear();
    std::set<double> seen;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double v = get_number(a[i], at[i]);
      if (v < 0 || v >= 1) at[i].fail("noise level must be in [0, 1) (a fraction of the bbox diagonal), got " + a[i].dump());
      if (!seen.insert(v).second) at[i].fail("duplicate noise level " + a[i].dump());
      x.noise_levels.push_back(v);
    }
  }
  if (doc.contains("seeds")) {
    const JsonPath at = root / "seeds";
    const json& a = get_nonempty_array(doc["seeds"], at);
    x.seeds.clear();
    std::set<std::uint64_t> seen;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::uint64_t s = get_uint(a[i], at[i]);
      if (!seen.insert(s).second) at[i].fail("duplicate seed " + a[i].dump());
      x.seeds.push_back(s);
    }
  }
  if (doc.contains("base_config")) x.base_config = check_patch(doc["base_config"], root / "base_config");
  if (doc.contains("parameter_sets"))
    x.parameter_sets = parse_variants(doc["parameter_sets"], root / "parameter_sets", kDefaultSet);
  else
    x.parameter_sets = {{kDefaultSet, json::object()}};
  if (doc.contains("robustness"))
    x.robustness = parse_variants(doc["robustness"], root / "robustness", kNoPerturbation);
  if (doc.contains("methods")) {
    const JsonPath at = root / "methods";
    const json& a = get_nonempty_array(doc["methods"], at);
    x.methods.clear();
    std::set<std::string> ids;
    for (std::size_t i = 0; i < a.size(); ++i) {
      require_object(a[i], at[i], {"consolidation", "reconstruction", "params", "consolidation_params", "reconstruction_params"});
      Method m;
      const fs::path parent = fs::path(source).parent_path();
      m.config_dir = (parent.empty() ? fs::current_path() : fs::absolute(parent)).lexically_normal().string();
      if (a[i].contains("consolidation")) {
        m.consolidation = get_nonempty_string(a[i]["consolidation"], at[i] / "consolidation");
        require_folder_name(m.consolidation, at[i] / "consolidation");
      }
      if (a[i].contains("reconstruction")) {
        m.reconstruction = get_nonempty_string(a[i]["reconstruction"], at[i] / "reconstruction");
        require_folder_name(m.reconstruction, at[i] / "reconstruction");
      }
      // External halves (baselines/external.h): "params" belongs to the one external half,
      // "consolidation_params" / "reconstruction_params" name theirs.
      const bool ext_c = m.consolidation == "external", ext_r = m.reconstruction == "external";
      const auto params_of = [&](bool is_ext, const char* own_key, bool other_ext) -> const json* {
        const json* p = nullptr;
        if (a[i].contains(own_key)) p = &a[i][own_key];
        if (a[i].contains("params")) {
          if (other_ext && is_ext) (at[i] / "params").fail("both halves are external: give consolidation_params and reconstruction_params");
          if (is_ext && !p) p = &a[i]["params"];
        }
        if (p && !is_ext)
          (at[i] / own_key).fail(std::string("parameters are for an external method; this half is '") +
                                 (own_key[0] == 'c' ? m.consolidation : m.reconstruction) + "'");
        if (is_ext && !p)
          (at[i]).fail("an external method needs \"params\" with at least \"name\" and \"command\" (configs/README.md)");
        return p;
      };
      const json* pc = params_of(ext_c, "consolidation_params", ext_r);
      const json* pr = params_of(ext_r, "reconstruction_params", ext_c);
      if (a[i].contains("params") && !ext_c && !ext_r)
        (at[i] / "params").fail("parameters are for an external method; neither half is \"external\"");
      json files = json::object();
      const auto external = [&](const json& params, baselines::ExternalRole role, const JsonPath& where) {
        const std::string key = a[i].contains("params") && &params == &a[i]["params"] ? "params"
                                : role == baselines::ExternalRole::Consolidation ? "consolidation_params"
                                                                                 : "reconstruction_params";
        const baselines::ExternalMethod e = baselines::parse_external_method(params, role, m.config_dir, where.source() + ": " + (where / key).path());
        for (const std::string& f : baselines::config_files(e)) {
          std::error_code ec;
          if (!fs::is_regular_file(f, ec))
            (where / key).fail("the command names '" + f + "' through {config_dir}, which is not a file");
          char hex[17];
          std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64_file(f)));
          files[fs::relative(f, m.config_dir).string()] = hex;
        }
        return e;
      };
      if (pc) {
        const baselines::ExternalMethod e = external(*pc, baselines::ExternalRole::Consolidation, at[i]);
        m.consolidation = e.name;
        m.consolidation_external = baselines::to_json(e);
      }
      if (pr) {
        const baselines::ExternalMethod e = external(*pr, baselines::ExternalRole::Reconstruction, at[i]);
        m.reconstruction = e.name;
        m.reconstruction_external = baselines::to_json(e);
      }
      if (pc || pr) m.external_files = files;
      if (!ids.insert(m.id()).second) at[i].fail("duplicate method '" + m.id() + "'");
      x.methods.push_back(m);
    }
  }
  if (doc.contains("acquisition")) {
    const JsonPath at = root / "acquisition";
    const json& a = doc["acquisition"];
    if (!a.is_object() && !a.is_array()) at.fail("must be an acquisition object or a non-empty list of them");
    const json list = a.is_object() ? json::array({a}) : a;
    if (list.empty()) at.fail("empty list");
    std::set<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const JsonPath e_at = a.is_object() ? at : at[i];
      const json& e = list[i];
      if (!e.is_object()) e_at.fail("must be an object with a \"kind\"");
      json spec = e;
      std::string name = e.contains("kind") && e["kind"].is_string() ? e["kind"].get<std::string>() : "";
      if (e.contains("name")) name = get_nonempty_string(e["name"], e_at / "name");
      if (e.contains("description")) get_string(e["description"], e_at / "description");
      spec.erase("name");
      spec.erase("description");
      spec.erase("sweep");
      const std::string where = e_at.source() + ": " + e_at.path();
      const auto add = [&](const std::string& n, const json& sp, const JsonPath& w) {
        require_folder_name(n, w);
        if (!names.insert(n).second) w.fail("duplicate acquisition name '" + n + "'");
        x.acquisition.push_back({n, acquisition::to_json(acquisition::parse_acquisition(sp, where))});
      };
      if (!e.contains("sweep")) {
        add(name, spec, e_at);
        continue;
      }
      const JsonPath s_at = e_at / "sweep";
      const json& sw = e["sweep"];
      require_object(sw, s_at, {"param", "values"});
      if (!sw.contains("param")) s_at.fail("missing key 'param' (a key of the spec, or outliers.KEY)");
      const std::string param = get_nonempty_string(sw["param"], s_at / "param");
      if (!sw.contains("values")) s_at.fail("missing key 'values'");
      const json& values = get_nonempty_array(sw["values"], s_at / "values");
      for (std::size_t k = 0; k < values.size(); ++k) {
        json sp = spec;
        const std::size_t dot = param.find('.');
        if (dot == std::string::npos) sp[param] = values[k];
        else sp[param.substr(0, dot)][param.substr(dot + 1)] = values[k];
        add(name + "." + param + "=" + value_label(values[k], (s_at / "values")[k]), sp, (s_at / "values")[k]);
      }
    }
  }
  if (doc.contains("evaluation")) {
    require_object(doc["evaluation"], root / "evaluation");
    x.evaluation = doc["evaluation"];
  }
  if (doc.contains("render")) {
    if (!doc["render"].is_boolean()) (root / "render").fail("must be true or false, got " + doc["render"].dump());
    x.render = doc["render"].get<bool>();
  }
  return x;
}

Experiment load_experiment(const std::string& path) { return parse_experiment(read_json_file(path), path); }

}  // namespace rfeps::batch
