#include "batch/report_detail.h"

#include "batch/json_check.h"
#include "batch/report.h"
#include "core/atomic_file.h"
#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace rfeps::batch {

namespace fs = std::filesystem;

namespace detail {

const json* find(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

std::string str_or(const json& j, const char* key, const std::string& dflt) {
  const json* v = find(j, key);
  return v && v->is_string() ? v->get<std::string>() : dflt;
}

std::size_t uint_or(const json& j, const char* key, std::size_t dflt) {
  const json* v = find(j, key);
  if (v && v->is_number_unsigned()) return v->get<std::size_t>();
  if (v && v->is_number_integer() && v->get<std::int64_t>() >= 0) return static_cast<std::size_t>(v->get<std::int64_t>());
  return dflt;
}

std::map<std::string, double> numbers_of(const json& j) {
  std::map<std::string, double> m;
  if (!j.is_object()) return m;
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.value().is_number() && std::isfinite(it.value().get<double>())) m[it.key()] = it.value().get<double>();
  return m;
}

bool is_record(const json& r) {
  return r.is_object() && r.contains("id") && r["id"].is_string() && r.contains("status") &&
         r["status"].is_string() && r.contains("parameters") && r["parameters"].is_object();
}

Rec flatten(const json& r) {
  Rec x;
  x.id = r["id"].get<std::string>();
  x.ok = r["status"] == "ok";
  x.error = str_or(r, "error", x.ok ? "" : "(no message)");
  const json& p = r["parameters"];
  x.model = p.contains("model") ? str_or(p["model"], "name", "?") : "?";
  const json* noise = find(p, "noise");
  x.noise = noise && noise->is_number() ? noise->get<double>() : 0.0;
  x.seed = uint_or(p, "seed", 0);
  x.set = str_or(p, "parameter_set", "default");
  x.robustness = str_or(p, "robustness", "");
  // An acquisition variant (issue 23) is reported along the robustness axis: its own rows in the
  // robustness tables, and the failure gate compares with none+gd of the same acquisition.
  if (const json* a = find(p, "acquisition"); a && a->is_object() && a->contains("name") && (*a)["name"].is_string()) {
    const std::string acq = (*a)["name"].get<std::string>();
    x.acquisition = true;
    x.robustness = x.robustness.empty() || x.robustness == "none" ? acq : x.robustness + "+" + acq;
  }
  if (const json* m = find(p, "method")) {
    x.consolidation = str_or(*m, "consolidation", "?");
    x.reconstruction = str_or(*m, "reconstruction", "?");
  }
  if (const json* o = find(p, "order")) {
    x.order_model = uint_or(*o, "model", 0);
    x.order_set = uint_or(*o, "parameter_set", 0);
    x.order_robustness = uint_or(*o, "robustness", 0) * 1000 + uint_or(*o, "acquisition", 0);
    x.order_method = uint_or(*o, "method", 0);
  }
  if (const json* m = find(r, "metrics")) x.metrics = numbers_of(*m);
  if (const json* c = find(r, "coverage"))
    if (const json* b = find(*c, "bridged_area_fraction"); b && b->is_number()) x.bridged = b->get<double>();
  if (const json* m = find(r, "ceiling")) x.ceiling = numbers_of(*m);
  if (const json* h = find(r, "mesh_health"); h && h->is_object()) {
    x.has_health = true;
    const json* closed = find(*h, "closed");
    const json* manifold = find(*h, "manifold");
    const json* comps = find(*h, "n_components");  // eval/REPORT_SCHEMA.md
    if (!comps) comps = find(*h, "components");
    x.closed_manifold = closed && closed->is_boolean() && closed->get<bool>() && manifold &&
                        manifold->is_boolean() && manifold->get<bool>();
    x.single_component = comps && comps->is_number() && comps->get<double>() == 1;
    const auto count = [&](const char* key) {
      const json* v = find(*h, key);
      return v && v->is_number() ? v->get<double>() : -1.0;
    };
    x.components = comps && comps->is_number() ? comps->get<double>() : -1.0;
    if (const json* g = find(*h, "genus"); g && g->is_number_integer()) x.genus = g->get<long>();
    x.boundary_edges = count("n_boundary_edges");
    x.nonmanifold_edges = count("n_nonmanifold_edges");
  }
  if (const json* t = find(r, "ground_truth_topology"); t && t->is_object()) {
    if (const json* g = find(*t, "genus"); g && g->is_number_integer()) x.gt_genus = g->get<long>();
    if (const json* c = find(*t, "resolved_components"); c && c->is_number_integer()) x.gt_components = c->get<long>();
  }
  if (const json* w = find(r, "wall_time_s"); w && w->is_number()) x.wall_s = w->get<double>();
  if (const json* t = find(r, "times"); t && t->is_object()) {
    const auto time = [&](const char* key) {
      const json* v = find(*t, key);
      return v && v->is_number() ? v->get<double>() : -1.0;
    };
    x.consolidation_s = time("consolidation");
    x.normals_s = time("normals");
    x.reconstruction_s = time("reconstruction");
  }
  if (const json* u = find(r, "consolidation_reuse"))
    if (const json* v = find(*u, "reused"); v && v->is_boolean()) x.consolidation_reused = v->get<bool>();
  if (const json* s = find(r, "settings")) x.settings = *s;
  x.experiment = str_or(r, "experiment", "?");
  x.dataset = str_or(r, "dataset", "?");
  return x;
}

json agg_json(const Agg& a) { return {{"mean", a.mean ? json(*a.mean) : json(nullptr)}, {"models", a.models}}; }

std::string fixed3(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string cell(const Agg& a, double scale, std::size_t n_models) {
  if (!a.mean) return "-";
  std::string s = fixed3(*a.mean * scale);
  if (a.models < n_models) s += " (" + std::to_string(a.models) + "/" + std::to_string(n_models) + ")";
  return s;
}

std::string noise_text(double noise) { return format_number(noise * 100) + "%"; }

std::string md_escape(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  return out;
}

/// Rows in the experiment's order (method, set, robustness indices of their first record).
std::vector<RowKey> ordered_rows(const std::vector<Rec>& recs, bool consolidation_only) {
  std::map<RowKey, std::tuple<std::size_t, std::size_t, std::size_t>> first;
  for (const Rec& r : recs) {
    const RowKey k{consolidation_only ? r.consolidation : r.method(), r.set, r.robustness};
    const auto o = std::make_tuple(r.order_method, r.order_set, r.order_robustness);
    const auto it = first.find(k);
    if (it == first.end() || o < it->second) first[k] = o;
  }
  std::vector<RowKey> rows;
  for (const auto& kv : first) rows.push_back(kv.first);
  std::stable_sort(rows.begin(), rows.end(), [&](const RowKey& a, const RowKey& b) {
    return first[a] < first[b];
  });
  return rows;
}

void table_header(std::ostringstream& md, const std::vector<std::string>& cols) {
  md << '|';
  for (const auto& c : cols) md << ' ' << c << " |";
  md << "\n|";
  for (std::size_t i = 0; i < cols.size(); ++i) md << (i < 3 ? "---|" : "---:|");
  md << '\n';
}

void table_row(std::ostringstream& md, const std::vector<std::string>& cells) {
  md << '|';
  for (const auto& c : cells) md << ' ' << c << " |";
  md << '\n';
}

/// Median of `v` (mean of the two middle values for an even count); nullopt when empty.
std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json opt_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
std::string opt_cell(const std::optional<double>& v, bool integer) {
  if (!v) return "-";
  if (integer && *v == std::floor(*v)) return std::to_string(static_cast<long long>(*v));
  return fixed3(*v);
}

}  // namespace detail

using namespace detail;

std::vector<json> collect_case_records(const std::vector<std::string>& dirs, std::vector<std::string>& unreadable) {
  std::vector<std::string> files;
  for (const auto& d : dirs) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw IoError(d + ": folder does not exist");
    for (auto it = fs::recursive_directory_iterator(d, ec); it != fs::recursive_directory_iterator(); ++it)
      if (it->is_regular_file(ec) && it->path().filename() == "case.json") files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  std::vector<json> out;
  for (const auto& f : files) {
    try {
      json r = json::parse(read_text_file(f));
      if (!is_record(r)) {
        unreadable.push_back(f);
        continue;
      }
      out.push_back(std::move(r));
    } catch (const std::exception&) {
      unreadable.push_back(f);
    }
  }
  return out;
}

}  // namespace rfeps::batch
