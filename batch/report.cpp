#include "batch/report.h"

#include "batch/json_check.h"
#include "core/atomic_file.h"
#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

namespace rfeps::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* const kReconMetrics[] = {"cd", "f1", "nc", "ecd", "ef1"};
const char* const kConsMetrics[] = {"ocd", "oecd"};

/// One case record, flattened.
struct Rec {
  std::string id, model, set, robustness, consolidation, reconstruction, error;
  double noise = 0;
  std::uint64_t seed = 0;
  bool ok = false;
  std::size_t order_model = 0, order_set = 0, order_robustness = 0, order_method = 0;
  std::map<std::string, double> metrics, ceiling;
  bool has_health = false, closed_manifold = false, single_component = false;
  double components = -1, boundary_edges = -1, nonmanifold_edges = -1;  ///< -1: not recorded
  double wall_s = -1;
  double consolidation_s = -1, normals_s = -1, reconstruction_s = -1;  ///< times.*, -1: not recorded
  bool consolidation_reused = false;  ///< consolidation_reuse.reused: times copied from another case
  json settings;
  std::string experiment, dataset;
  std::string method() const { return consolidation + "+" + reconstruction; }
};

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
  if (const json* m = find(p, "method")) {
    x.consolidation = str_or(*m, "consolidation", "?");
    x.reconstruction = str_or(*m, "reconstruction", "?");
  }
  if (const json* o = find(p, "order")) {
    x.order_model = uint_or(*o, "model", 0);
    x.order_set = uint_or(*o, "parameter_set", 0);
    x.order_robustness = uint_or(*o, "robustness", 0);
    x.order_method = uint_or(*o, "method", 0);
  }
  if (const json* m = find(r, "metrics")) x.metrics = numbers_of(*m);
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
    x.boundary_edges = count("n_boundary_edges");
    x.nonmanifold_edges = count("n_nonmanifold_edges");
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

/// Dataset value of a metric over the ok records passing `keep`: mean over models of the mean
/// over that model's records.
struct Agg {
  std::optional<double> mean;
  std::size_t models = 0;
};

template <class Keep>
Agg aggregate(const std::vector<Rec>& recs, Keep keep, const std::string& key, bool from_ceiling) {
  std::map<std::string, std::pair<double, std::size_t>> per_model;
  for (const Rec& r : recs) {
    if (!r.ok || !keep(r)) continue;
    const auto& m = from_ceiling ? r.ceiling : r.metrics;
    const auto it = m.find(key);
    if (it == m.end()) continue;
    auto& acc = per_model[r.model];
    acc.first += it->second;
    acc.second += 1;
  }
  Agg a;
  if (per_model.empty()) return a;
  double sum = 0;
  for (const auto& [model, acc] : per_model) sum += acc.first / static_cast<double>(acc.second);
  a.models = per_model.size();
  a.mean = sum / static_cast<double>(a.models);
  return a;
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

/// A table row variant: (method or consolidation name, parameter set, robustness).
struct RowKey {
  std::string method, set, robustness;
  bool operator<(const RowKey& o) const {
    return std::tie(method, set, robustness) < std::tie(o.method, o.set, o.robustness);
  }
};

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

/// Relative tables along one axis: the parameter sets (reference "default") when `along_sets`,
/// else the robustness options (reference "none"). Per group of the other variant fields and
/// noise level, each member's dataset mean is divided by the reference's, both over the models
/// that have the metric for both. Appends Markdown tables to `md`; returns the JSON groups.
json relative_tables(const std::vector<Rec>& recs, const std::vector<RowKey>& rows, const std::vector<double>& noises,
                     std::size_t n_models, bool along_sets, std::ostringstream& md) {
  const std::string ref = along_sets ? "default" : "none";
  const auto member_of = [&](const std::string& set, const std::string& robustness) -> const std::string& {
    return along_sets ? set : robustness;
  };
  const auto other_of = [&](const std::string& set, const std::string& robustness) -> const std::string& {
    return along_sets ? robustness : set;
  };
  std::vector<std::pair<std::string, std::string>> groups;  // (method, other field)
  for (const RowKey& k : rows) {
    const std::pair<std::string, std::string> g{k.method, other_of(k.set, k.robustness)};
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  json out = json::array();
  for (const auto& [method, other] : groups) {
    std::vector<std::string> members;
    for (const RowKey& k : rows)
      if (k.method == method && other_of(k.set, k.robustness) == other) members.push_back(member_of(k.set, k.robustness));
    if (members.size() < 2 || std::find(members.begin(), members.end(), ref) == members.end()) continue;
    for (double nz : noises) {
      const auto in_group = [&](const Rec& r) {
        return r.method() == method && other_of(r.set, r.robustness) == other && r.noise == nz;
      };
      json jrows = json::array();
      std::ostringstream tt;
      bool any = false;
      for (const std::string& s : members) {
        json rel = json::object();
        std::vector<std::string> cells = {md_escape(s)};
        for (const char* m : kReconMetrics) {
          std::set<std::string> with_member, with_ref;
          for (const Rec& r : recs) {
            if (!r.ok || !in_group(r) || !r.metrics.count(m)) continue;
            if (member_of(r.set, r.robustness) == s) with_member.insert(r.model);
            if (member_of(r.set, r.robustness) == ref) with_ref.insert(r.model);
          }
          std::set<std::string> common;
          for (const auto& x : with_member)
            if (with_ref.count(x)) common.insert(x);
          const auto keep = [&](const std::string& who) {
            return [&, who](const Rec& r) {
              return in_group(r) && member_of(r.set, r.robustness) == who && common.count(r.model) > 0;
            };
          };
          const Agg a = aggregate(recs, keep(s), m, false);
          const Agg d = aggregate(recs, keep(ref), m, false);
          if (a.mean && d.mean && *d.mean != 0) {
            const double ratio = *a.mean / *d.mean;
            rel[m] = {{"ratio", ratio}, {"models", common.size()}};
            std::string cell_text = fixed3(ratio);
            if (common.size() < n_models)
              cell_text += " (" + std::to_string(common.size()) + "/" + std::to_string(n_models) + ")";
            cells.push_back(cell_text);
            any = true;
          } else {
            rel[m] = {{"ratio", nullptr}, {"models", common.size()}};
            cells.push_back("-");
          }
        }
        jrows.push_back({{along_sets ? "parameter_set" : "robustness", s}, {"relative", rel}});
        table_row(tt, cells);
      }
      if (!any) continue;
      out.push_back({{"method", method}, {along_sets ? "robustness" : "parameter_set", other}, {"noise", nz},
                     {"rows", jrows}});
      md << "\n### " << md_escape(method);
      if (!along_sets) md << ", " << md_escape(other);
      else if (!other.empty()) md << ", " << md_escape(other);
      md << ", noise " << noise_text(nz) << "\n\n";
      table_header(md, {along_sets ? "Parameters" : "Robustness", "CD", "F1", "NC", "ECD", "EF1"});
      md << tt.str();
    }
  }
  return out;
}

/// Median of `v` (mean of the two middle values for an even count); nullopt when empty.
std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json opt_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
std::string opt_cell(const std::optional<double>& v, bool integer = false) {
  if (!v) return "-";
  if (integer && *v == std::floor(*v)) return std::to_string(static_cast<long long>(*v));
  return fixed3(*v);
}

/// The paper's consolidation columns and reconstruction rows (tab:quantitative_noisefree).
const std::pair<const char*, const char*> kPaperConsolidations[] = {
    {"none", "w.o."}, {"rimls", "RIMLS"}, {"ear", "EAR"}, {"rfeps", "Ours"}};
struct PaperRow {
  std::string label;
  std::vector<std::string> reconstructions;  ///< the first one with records is used per column
};

/// Is `r` in the paper layouts: the reference parameter set, no perturbation.
bool in_paper_layout(const Rec& r) {
  return r.set == "default" && (r.robustness.empty() || r.robustness == "none");
}

/// tab:quantitative_noisefree: per noise level, rows = reconstruction methods, columns = the
/// consolidation methods for each of CD x1e4, F1, NC, ECD x1e2, EF1, plus the GT-vs-GT ceiling.
json paper_noisefree_tables(const std::vector<Rec>& recs, const std::vector<double>& noises, std::size_t n_models,
                            std::ostringstream& md) {
  std::vector<const Rec*> sel;
  std::set<std::string> combos;
  for (const Rec& r : recs)
    if (in_paper_layout(r)) {
      sel.push_back(&r);
      combos.insert(r.method());
    }
  if (combos.size() < 2) return nullptr;
  // Columns: the paper's four, then any other consolidation in the experiment's order.
  std::vector<std::pair<std::string, std::string>> cols;
  for (const auto& [name, label] : kPaperConsolidations) cols.emplace_back(name, label);
  std::vector<std::string> recons;
  for (const Rec* r : sel) {
    bool known = false;
    for (const auto& c : cols) known = known || c.first == r->consolidation;
    if (!known) cols.emplace_back(r->consolidation, r->consolidation);
    if (std::find(recons.begin(), recons.end(), r->reconstruction) == recons.end()) recons.push_back(r->reconstruction);
  }
  const auto has = [&](const std::string& cons, const std::string& recon) {
    for (const Rec* r : sel)
      if (r->ok && r->consolidation == cons && r->reconstruction == recon) return true;
    return false;
  };
  std::vector<PaperRow> rows = {{"GD", {"gd"}}, {"RIMLS", {"rimls"}}, {"SPR", {"spr"}}, {"RVD/RPD", {"rpd", "rvd"}}};
  bool rvd_ablation = false;  // some consolidation has both: its RVD gets a row of its own
  for (const auto& c : cols) rvd_ablation = rvd_ablation || (has(c.first, "rpd") && has(c.first, "rvd"));
  if (rvd_ablation) rows.push_back({"RVD (zero weights)", {"rvd"}});
  for (const std::string& rc : recons)
    if (rc != "gd" && rc != "rimls" && rc != "spr" && rc != "rpd" && rc != "rvd") rows.push_back({rc, {rc}});
  // The reconstruction a cell uses: the first of the row's list with records for that column;
  // the ablation row only for consolidations that have both rpd and rvd.
  const auto pick = [&](const PaperRow& row, const std::string& cons) -> std::string {
    if (row.label == "RVD (zero weights)") return has(cons, "rpd") && has(cons, "rvd") ? "rvd" : "";
    for (const std::string& rc : row.reconstructions)
      if (has(cons, rc)) return rc;
    return "";
  };
  const double scale[] = {1e4, 1, 1, 1e2, 1};
  const char* const names[] = {"CD x1e4", "F1", "NC", "ECD x1e2", "EF1"};
  const auto keep_layout = [](const Rec& r) { return in_paper_layout(r); };
  json ceiling = json::object();
  std::vector<std::string> ceiling_cells;
  for (std::size_t i = 0; i < 5; ++i) {
    const Agg a = aggregate(recs, keep_layout, kReconMetrics[i], true);
    ceiling[kReconMetrics[i]] = agg_json(a);
    ceiling_cells.push_back(cell(a, scale[i], n_models));
  }
  json out = {{"consolidations", json::array()}, {"ceiling", ceiling}, {"by_noise", json::array()}};
  for (const auto& c : cols) out["consolidations"].push_back({{"method", c.first}, {"label", c.second}});
  md << "\n## Reconstruction x consolidation (paper layout, tab:quantitative_noisefree)\n\n"
        "Parameter set \"default\", no perturbation. Columns per metric: ";
  for (std::size_t j = 0; j < cols.size(); ++j)
    md << (j ? ", " : "") << cols[j].second << " = " << (cols[j].first == "none" ? "none (raw input)" : cols[j].first);
  md << ". Row RVD/RPD: `rpd` where the consolidation has it (ours), else `rvd` (the baselines give no edge "
        "points, so RPD = RVD)";
  if (rvd_ablation) md << "; row RVD (zero weights): the RVD ablation of the consolidations that have both";
  md << ". The GT-vs-GT row is the ceiling of each metric (two independent samplings of the ground truth; "
        "the same for every column).\n";
  for (double nz : noises) {
    json jrows = json::array();
    std::ostringstream t;
    bool any = false;
    for (const PaperRow& row : rows) {
      std::vector<std::string> cells = {md_escape(row.label)};
      json jcells = json::array();
      std::vector<std::vector<std::string>> by_metric(5);
      bool row_any = false;
      for (const auto& c : cols) {
        const std::string rc = pick(row, c.first);
        json jm = json::object();
        for (std::size_t i = 0; i < 5; ++i) {
          Agg a;
          if (!rc.empty())
            a = aggregate(recs, [&](const Rec& r) {
              return in_paper_layout(r) && r.consolidation == c.first && r.reconstruction == rc && r.noise == nz;
            }, kReconMetrics[i], false);
          row_any = row_any || a.mean.has_value();
          jm[kReconMetrics[i]] = agg_json(a);
          by_metric[i].push_back(cell(a, scale[i], n_models));
        }
        jcells.push_back({{"consolidation", c.first}, {"reconstruction", rc.empty() ? json(nullptr) : json(rc)},
                          {"metrics", jm}});
      }
      for (const auto& m : by_metric) cells.insert(cells.end(), m.begin(), m.end());
      jrows.push_back({{"row", row.label}, {"cells", jcells}});
      if (!row_any) continue;
      any = true;
      table_row(t, cells);
    }
    out["by_noise"].push_back({{"noise", nz}, {"rows", jrows}});
    if (!any) continue;
    md << "\n### Noise " << noise_text(nz) << "\n\n";
    std::vector<std::string> header = {"Method"};
    for (const char* n : names)
      for (const auto& c : cols) header.push_back(std::string(n) + " " + c.second);
    table_header(md, header);
    std::vector<std::string> crow = {"GT vs GT (ceiling)"};
    for (std::size_t i = 0; i < 5; ++i)
      for (std::size_t j = 0; j < cols.size(); ++j) crow.push_back(ceiling_cells[i]);
    table_row(md, crow);
    md << t.str();
  }
  return out;
}

}  // namespace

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

Report build_report(const std::vector<json>& records, const std::vector<std::string>& sources,
                    const std::vector<std::string>& unreadable) {
  // Deduplicate by id: ok beats failed, else the first.
  std::map<std::string, std::size_t> by_id;
  std::vector<Rec> recs;
  std::vector<std::string> duplicates;
  for (const json& j : records) {
    if (!is_record(j)) continue;
    Rec r = flatten(j);
    const auto it = by_id.find(r.id);
    if (it == by_id.end()) {
      by_id[r.id] = recs.size();
      recs.push_back(std::move(r));
      continue;
    }
    duplicates.push_back(r.id);
    if (r.ok && !recs[it->second].ok) recs[it->second] = std::move(r);
  }

  // The experiment's order (axis indices recorded by the runner), so listings are stable.
  std::stable_sort(recs.begin(), recs.end(), [](const Rec& a, const Rec& b) {
    return std::tie(a.order_model, a.model, a.noise, a.seed, a.order_set, a.set, a.order_robustness,
                    a.robustness, a.order_method, a.id) <
           std::tie(b.order_model, b.model, b.noise, b.seed, b.order_set, b.set, b.order_robustness,
                    b.robustness, b.order_method, b.id);
  });

  // Models and noise levels.
  std::map<std::string, std::size_t> model_order;
  std::set<double> noise_set;
  for (const Rec& r : recs) {
    const auto it = model_order.find(r.model);
    if (it == model_order.end() || r.order_model < it->second) model_order[r.model] = r.order_model;
    noise_set.insert(r.noise);
  }
  std::vector<std::string> models;
  for (const auto& kv : model_order) models.push_back(kv.first);
  std::stable_sort(models.begin(), models.end(),
                   [&](const std::string& a, const std::string& b) { return model_order[a] < model_order[b]; });
  const std::vector<double> noises(noise_set.begin(), noise_set.end());
  const std::size_t n_models = models.size();
  bool any_robustness = false;
  for (const Rec& r : recs) any_robustness = any_robustness || !r.robustness.empty();

  std::size_t n_ok = 0;
  std::set<std::string> experiments, datasets;
  for (const Rec& r : recs) {
    n_ok += r.ok ? 1 : 0;
    experiments.insert(r.experiment);
    datasets.insert(r.dataset);
  }

  json summary = {{"schema_version", kSummarySchemaVersion},
                  {"sources", sources},
                  {"cases", {{"total", recs.size()}, {"ok", n_ok}, {"failed", recs.size() - n_ok},
                             {"unreadable", unreadable}, {"duplicates", duplicates}}},
                  {"experiments", experiments},
                  {"datasets", datasets},
                  {"models", models},
                  {"noise_levels", noises},
                  {"aggregation", "dataset value = mean over models of the per-model mean over seeds; raw values"},
                  {"markdown_scale", {{"cd", 1e4}, {"ocd", 1e4}, {"oecd", 1e4}, {"ecd", 1e2}}}};

  std::ostringstream md;
  md << "# Batch report\n\n";
  md << recs.size() << " cases (" << n_ok << " ok, " << recs.size() - n_ok << " failed), " << n_models
     << " models";
  if (!models.empty()) {
    md << " (";
    for (std::size_t i = 0; i < models.size(); ++i) md << (i ? ", " : "") << models[i];
    md << ")";
  }
  const auto join = [](const std::set<std::string>& s) {
    std::string out;
    for (const auto& x : s) out += (out.empty() ? "" : ", ") + x;
    return out;
  };
  md << "; experiment " << join(experiments) << " on dataset " << join(datasets);
  if (experiments.size() > 1 || datasets.size() > 1)
    md << " (**several experiments or datasets are mixed in these folders**)";
  md << ". Values are the arithmetic mean over models (each model: mean over its seeds); "
        "\"(k/n)\" marks a mean over k of the n models, \"-\" no value.\n";

  const auto variant_cols = [&](std::vector<std::string> cols) {
    std::vector<std::string> c = {cols[0], "Parameters"};
    if (any_robustness) c.push_back("Robustness");
    c.insert(c.end(), cols.begin() + 1, cols.end());
    return c;
  };
  const auto variant_cells = [&](const RowKey& k, std::vector<std::string> rest) {
    std::vector<std::string> c = {md_escape(k.method), md_escape(k.set)};
    if (any_robustness) c.push_back(md_escape(k.robustness));
    c.insert(c.end(), rest.begin(), rest.end());
    return c;
  };

  // ---- Consolidation: OCD / OECD by noise (tab:quantitative).
  {
    json rows = json::array();
    std::ostringstream t;
    bool any = false;
    for (const RowKey& k : ordered_rows(recs, true)) {
      const auto keep_row = [&](const Rec& r) {
        return r.consolidation == k.method && r.set == k.set && r.robustness == k.robustness;
      };
      std::vector<std::string> cells;
      json by_noise = json::array();
      bool row_any = false;
      for (const char* m : kConsMetrics)
        for (double nz : noises) {
          const Agg a = aggregate(recs, [&](const Rec& r) { return keep_row(r) && r.noise == nz; }, m, false);
          row_any = row_any || a.mean.has_value();
          cells.push_back(cell(a, 1e4, n_models));
        }
      for (double nz : noises) {
        json e = {{"noise", nz}, {"metrics", json::object()}};
        for (const char* m : kConsMetrics)
          e["metrics"][m] = agg_json(aggregate(recs, [&](const Rec& r) { return keep_row(r) && r.noise == nz; }, m, false));
        by_noise.push_back(e);
      }
      if (!row_any) continue;
      any = true;
      rows.push_back({{"consolidation", k.method}, {"parameter_set", k.set}, {"robustness", k.robustness},
                      {"by_noise", by_noise}});
      table_row(t, variant_cells(k, cells));
    }
    summary["consolidation"] = rows;
    md << "\n## Consolidation (OCD x1e4, OECD x1e4 by noise level)\n\n";
    if (!any) {
      md << "No case has OCD/OECD values.\n";
    } else {
      std::vector<std::string> cols = {"Consolidation"};
      for (const char* m : kConsMetrics)
        for (double nz : noises) cols.push_back(std::string(m[1] == 'e' ? "OECD" : "OCD") + " " + noise_text(nz));
      table_header(md, variant_cols(cols));
      md << t.str();
      md << "\nOCD/OECD are measured on the consolidated cloud; for `none` (the paper's \"w.o.\") that is the raw "
            "noisy input itself. The value of a consolidation is the same for all its reconstruction methods.\n";
    }
  }

  // ---- Ceiling.
  json ceiling = json::object();
  bool any_ceiling = false;
  std::vector<std::string> ceiling_cells;
  const double recon_scale[] = {1e4, 1, 1, 1e2, 1};
  for (std::size_t i = 0; i < 5; ++i) {
    const Agg a = aggregate(recs, [](const Rec&) { return true; }, kReconMetrics[i], true);
    ceiling[kReconMetrics[i]] = agg_json(a);
    any_ceiling = any_ceiling || a.mean.has_value();
    ceiling_cells.push_back(cell(a, recon_scale[i], n_models));
  }
  summary["ceiling"] = ceiling;

  // ---- Reconstruction: CD x1e4, F1, NC, ECD x1e2, EF1 by noise (tab:quantitative_noisefree).
  const std::vector<RowKey> recon_rows = ordered_rows(recs, false);
  {
    json rows = json::array();
    std::ostringstream t;
    bool any = false;
    for (const RowKey& k : recon_rows) {
      const auto keep_row = [&](const Rec& r) {
        return r.method() == k.method && r.set == k.set && r.robustness == k.robustness;
      };
      json by_noise = json::array();
      for (double nz : noises) {
        json e = {{"noise", nz}, {"metrics", json::object()}};
        std::vector<std::string> cells;
        bool row_any = false;
        for (std::size_t i = 0; i < 5; ++i) {
          const Agg a = aggregate(recs, [&](const Rec& r) { return keep_row(r) && r.noise == nz; }, kReconMetrics[i], false);
          e["metrics"][kReconMetrics[i]] = agg_json(a);
          row_any = row_any || a.mean.has_value();
          cells.push_back(cell(a, recon_scale[i], n_models));
        }
        by_noise.push_back(e);
        if (!row_any) continue;
        any = true;
        cells.insert(cells.begin(), noise_text(nz));
        table_row(t, variant_cells(k, cells));
      }
      rows.push_back({{"method", k.method}, {"parameter_set", k.set}, {"robustness", k.robustness},
                      {"by_noise", by_noise}});
    }
    summary["reconstruction"] = rows;
    md << "\n## Reconstruction (CD x1e4, F1, NC, ECD x1e2, EF1)\n\n";
    if (!any && !any_ceiling) {
      md << "No case has reconstruction metrics.\n";
    } else {
      table_header(md, variant_cols({"Method", "Noise", "CD x1e4", "F1", "NC", "ECD x1e2", "EF1"}));
      if (any_ceiling) {
        std::vector<std::string> c = {"GT vs GT (ceiling)", "-"};
        if (any_robustness) c.push_back("-");
        c.push_back("-");
        c.insert(c.end(), ceiling_cells.begin(), ceiling_cells.end());
        table_row(md, c);
      }
      md << t.str();
    }
  }

  // ---- The paper's comparison layout (tab:quantitative_noisefree).
  summary["paper_noisefree"] = paper_noisefree_tables(recs, noises, n_models, md);

  // ---- Ablation: each metric relative to the "default" set (tab:ablation).
  {
    std::ostringstream t;
    summary["ablation"] = relative_tables(recs, recon_rows, noises, n_models, true, t);
    if (!summary["ablation"].empty())
      md << "\n## Ablation (each metric relative to the \"default\" set; ratios of dataset means over the "
            "models that have both)\n"
         << t.str();
  }

  // ---- Robustness: each metric relative to the unperturbed option "none" (sec:limitation).
  {
    std::ostringstream t;
    summary["robustness"] = relative_tables(recs, recon_rows, noises, n_models, false, t);
    if (!summary["robustness"].empty())
      md << "\n## Robustness (each metric relative to \"none\", the unperturbed run; ratios of dataset means "
            "over the models that have both)\n"
         << t.str();
  }

  // ---- Mesh health: closed 2-manifold outputs.
  {
    json rows = json::array();
    std::ostringstream t;
    bool any = false;
    for (const RowKey& k : recon_rows) {
      std::vector<std::string> cells;
      json by_noise = json::array();
      std::size_t tot_k = 0, tot_n = 0;
      double wall_sum = 0;
      std::size_t wall_n = 0;
      for (double nz : noises) {
        std::size_t n = 0, closed = 0, single = 0;
        for (const Rec& r : recs) {
          if (!r.ok || r.method() != k.method || r.set != k.set || r.robustness != k.robustness || r.noise != nz)
            continue;
          if (r.wall_s >= 0) {
            wall_sum += r.wall_s;
            ++wall_n;
          }
          if (!r.has_health) continue;
          ++n;
          closed += r.closed_manifold ? 1 : 0;
          single += r.single_component ? 1 : 0;
        }
        tot_k += closed;
        tot_n += n;
        by_noise.push_back({{"noise", nz}, {"with_health", n}, {"closed_manifold", closed}, {"single_component", single}});
        cells.push_back(n ? std::to_string(closed) + "/" + std::to_string(n) : "-");
      }
      if (tot_n == 0) continue;
      any = true;
      cells.push_back(std::to_string(tot_k) + "/" + std::to_string(tot_n));
      cells.push_back(wall_n ? fixed3(wall_sum / static_cast<double>(wall_n)) : "-");
      rows.push_back({{"method", k.method}, {"parameter_set", k.set}, {"robustness", k.robustness},
                      {"by_noise", by_noise}});
      table_row(t, variant_cells(k, cells));
    }
    summary["mesh_health"] = rows;
    md << "\n## Mesh health (outputs that are closed 2-manifolds)\n\n";
    if (!any) {
      md << "No case has mesh health figures.\n";
    } else {
      std::vector<std::string> cols = {"Method"};
      for (double nz : noises) cols.push_back(noise_text(nz));
      cols.push_back("all");
      cols.push_back("mean wall s");
      table_header(md, variant_cols(cols));
      md << t.str();
    }
  }

  // ---- Mesh health in detail, per method: how often watertight 2-manifolds, and how far from it.
  {
    json rows = json::array();
    std::ostringstream t;
    for (const RowKey& k : recon_rows) {
      std::size_t n = 0, closed = 0, single = 0;
      std::vector<double> comps, boundary, nonmanifold;
      for (const Rec& r : recs) {
        if (!r.ok || !r.has_health || r.method() != k.method || r.set != k.set || r.robustness != k.robustness) continue;
        ++n;
        closed += r.closed_manifold ? 1 : 0;
        single += r.single_component ? 1 : 0;
        if (r.components >= 0) comps.push_back(r.components);
        if (r.boundary_edges >= 0) boundary.push_back(r.boundary_edges);
        if (r.nonmanifold_edges >= 0) nonmanifold.push_back(r.nonmanifold_edges);
      }
      if (n == 0) continue;
      const auto max_of = [](const std::vector<double>& v) {
        return v.empty() ? std::optional<double>() : std::optional<double>(*std::max_element(v.begin(), v.end()));
      };
      rows.push_back({{"method", k.method}, {"parameter_set", k.set}, {"robustness", k.robustness},
                      {"with_health", n}, {"closed_manifold", closed}, {"single_component", single},
                      {"components", {{"median", opt_json(median(comps))}, {"max", opt_json(max_of(comps))}}},
                      {"boundary_edges", {{"median", opt_json(median(boundary))}, {"max", opt_json(max_of(boundary))}}},
                      {"nonmanifold_edges",
                       {{"median", opt_json(median(nonmanifold))}, {"max", opt_json(max_of(nonmanifold))}}}});
      table_row(t, variant_cells(k, {std::to_string(closed) + "/" + std::to_string(n),
                                     std::to_string(single) + "/" + std::to_string(n), opt_cell(median(comps), true),
                                     opt_cell(max_of(comps), true), opt_cell(median(boundary), true),
                                     opt_cell(max_of(boundary), true), opt_cell(median(nonmanifold), true),
                                     opt_cell(max_of(nonmanifold), true)}));
    }
    summary["mesh_health_detail"] = rows;
    if (!rows.empty()) {
      md << "\n## Mesh health per method (all noise levels)\n\n";
      table_header(md, variant_cols({"Method", "closed 2-manifold", "1 component", "components median",
                                     "components max", "boundary edges median", "boundary edges max",
                                     "non-manifold edges median", "non-manifold edges max"}));
      md << t.str();
    }
  }

  // ---- Wall time per method, medians: consolidation (one value per computation: a reused
  // consolidation carries the time of the case that computed it and is not counted again) and
  // reconstruction (per case).
  {
    json cons_rows = json::array(), recon_rows_json = json::array();
    std::ostringstream tc, tr;
    for (const RowKey& k : ordered_rows(recs, true)) {
      std::vector<double> cs, ns;
      std::size_t reused = 0;
      for (const Rec& r : recs) {
        if (!r.ok || r.consolidation != k.method || r.set != k.set || r.robustness != k.robustness) continue;
        if (r.consolidation_reused) {
          ++reused;
          continue;
        }
        if (r.consolidation_s >= 0) cs.push_back(r.consolidation_s);
        if (r.normals_s >= 0) ns.push_back(r.normals_s);
      }
      if (cs.empty()) continue;
      cons_rows.push_back({{"consolidation", k.method}, {"parameter_set", k.set}, {"robustness", k.robustness},
                           {"computed", cs.size()}, {"reused", reused}, {"median_s", opt_json(median(cs))},
                           {"normals_median_s", opt_json(median(ns))}});
      table_row(tc, variant_cells(k, {std::to_string(cs.size()), std::to_string(reused), opt_cell(median(cs)),
                                      opt_cell(median(ns))}));
    }
    for (const RowKey& k : recon_rows) {
      std::vector<double> rs, ws;
      for (const Rec& r : recs) {
        if (!r.ok || r.method() != k.method || r.set != k.set || r.robustness != k.robustness) continue;
        if (r.reconstruction_s >= 0) rs.push_back(r.reconstruction_s);
        if (r.wall_s >= 0) ws.push_back(r.wall_s);
      }
      if (rs.empty() && ws.empty()) continue;
      recon_rows_json.push_back({{"method", k.method}, {"parameter_set", k.set}, {"robustness", k.robustness},
                                 {"cases", std::max(rs.size(), ws.size())},
                                 {"reconstruction_median_s", opt_json(median(rs))},
                                 {"case_wall_median_s", opt_json(median(ws))}});
      table_row(tr, variant_cells(k, {std::to_string(std::max(rs.size(), ws.size())), opt_cell(median(rs)),
                                      opt_cell(median(ws))}));
    }
    summary["times"] = {{"consolidation", cons_rows}, {"reconstruction", recon_rows_json}};
    if (!cons_rows.empty() || !recon_rows_json.empty()) {
      md << "\n## Wall time per method (medians, seconds)\n\n"
            "Consolidation: one value per computation (cases that reused a consolidation computed for another "
            "reconstruction method of the same input carry its time and are counted as reused); normals: PCA + "
            "orientation for methods that give none. Reconstruction: the reconstruction method alone; case: the "
            "whole case (input, consolidation unless reused, reconstruction, evaluation).\n\n";
      if (!cons_rows.empty()) {
        table_header(md, variant_cols({"Consolidation", "computed", "reused", "median s", "normals median s"}));
        md << tc.str() << '\n';
      }
      if (!recon_rows_json.empty()) {
        table_header(md, variant_cols({"Method", "cases", "reconstruction median s", "case median s"}));
        md << tr.str();
      }
    }
  }

  // ---- Failed cases.
  {
    json failed = json::array();
    for (const Rec& r : recs)
      if (!r.ok) failed.push_back({{"id", r.id}, {"error", r.error}});
    summary["failed"] = failed;
    md << "\n## Failed cases\n\n";
    if (failed.empty()) {
      md << "None.\n";
    } else {
      table_header(md, {"Case", "Error"});
      for (const Rec& r : recs) {
        if (r.ok) continue;
        std::string e = r.error.substr(0, r.error.find('\n'));
        if (e.size() > 200) e = e.substr(0, 200) + "...";
        table_row(md, {md_escape(r.id), md_escape(e)});
      }
    }
    if (!unreadable.empty()) {
      md << "\nUnreadable case files (ignored):\n\n";
      for (const auto& u : unreadable) md << "- " << u << '\n';
    }
    if (!duplicates.empty())
      md << "\n" << duplicates.size() << " duplicate case record(s) (same id in several folders) were ignored.\n";
  }

  // ---- Evaluation settings (every number carries its convention, METRICS.md). The normalization
  // frame (center, scale) is per model; it is kept per model and left out of the grouping.
  {
    std::map<std::string, std::size_t> distinct;
    std::vector<std::string> first_seen;
    json frames = json::object();
    for (const Rec& r : recs) {
      if (!r.ok || r.settings.is_null()) continue;
      json g = r.settings;
      if (g.is_object()) {
        json frame = json::object();
        for (const char* k : {"normalization_center", "normalization_scale"})
          if (g.contains(k)) {
            frame[k] = g[k];
            g.erase(k);
          }
        if (!frame.empty() && !frames.contains(r.model)) frames[r.model] = frame;
      }
      const std::string s = g.dump();
      if (distinct[s]++ == 0) first_seen.push_back(s);
    }
    json settings = json::array();
    for (const auto& s : first_seen) settings.push_back({{"settings", json::parse(s)}, {"cases", distinct[s]}});
    summary["settings"] = settings;
    summary["normalization_by_model"] = frames;
    if (!first_seen.empty()) {
      md << "\n## Evaluation settings\n\n";
      for (const auto& s : first_seen) md << "- " << distinct[s] << " case(s): `" << s << "`\n";
      if (!frames.empty())
        md << "\nnormalization_center and normalization_scale are per model (the ground truth's frame) and left out "
              "above; summary.json lists them under `normalization_by_model`.\n";
    }
  }
  return {summary, md.str()};
}

Report write_report(const std::vector<std::string>& dirs, const std::string& out_dir) {
  std::vector<std::string> unreadable;
  const std::vector<json> records = collect_case_records(dirs, unreadable);
  Report rep = build_report(records, dirs, unreadable);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  write_text_atomic((fs::path(out_dir) / "summary.json").string(), rep.summary.dump(2) + "\n");
  write_text_atomic((fs::path(out_dir) / "summary.md").string(), rep.markdown);
  return rep;
}

}  // namespace rfeps::batch
