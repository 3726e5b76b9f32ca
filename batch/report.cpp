#include "batch/report.h"
#include "batch/report_html.h"

#include "batch/report_detail.h"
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

using namespace detail;

namespace {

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

/// The paper's consolidation columns and reconstruction rows (tab:quantitative_noisefree).
const std::pair<const char*, const char*> kPaperConsolidations[] = {
    {"none", "w.o."}, {"rimls", "RIMLS"}, {"ear", "EAR"}, {"rfeps", "Ours"}};
struct PaperRow {
  std::string label;
  std::vector<std::string> reconstructions;  ///< the first one with records is used per column
};

/// Is `r` in the paper layouts: the reference parameter set, no perturbation (`variant` empty), or
/// the robustness / acquisition variant `variant`.
bool in_paper_layout(const Rec& r, const std::string& variant = "") {
  if (r.set != "default") return false;
  return variant.empty() ? r.robustness.empty() || r.robustness == "none" : r.robustness == variant;
}

/// tab:quantitative_noisefree: per noise level, rows = reconstruction methods, columns = the
/// consolidation methods for each of CD x1e4, F1, NC, ECD x1e2, EF1, plus the GT-vs-GT ceiling.
json paper_noisefree_tables(const std::vector<Rec>& recs, const std::vector<double>& noises, std::size_t n_models,
                            std::ostringstream& md, const std::string& variant = "") {
  std::vector<const Rec*> sel;
  std::set<std::string> combos;
  for (const Rec& r : recs)
    if (in_paper_layout(r, variant)) {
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
  const auto keep_layout = [&](const Rec& r) { return in_paper_layout(r, variant); };
  json ceiling = json::object();
  std::vector<std::string> ceiling_cells;
  for (std::size_t i = 0; i < 5; ++i) {
    const Agg a = aggregate(recs, keep_layout, kReconMetrics[i], true);
    ceiling[kReconMetrics[i]] = agg_json(a);
    ceiling_cells.push_back(cell(a, scale[i], n_models));
  }
  json out = {{"consolidations", json::array()}, {"ceiling", ceiling}, {"by_noise", json::array()}};
  for (const auto& c : cols) out["consolidations"].push_back({{"method", c.first}, {"label", c.second}});
  md << "\n## Reconstruction x consolidation (paper layout, tab:quantitative_noisefree"
     << (variant.empty() ? std::string() : ", variant " + variant) << ")\n\n"
        "Parameter set \"default\", "
     << (variant.empty() ? std::string("no perturbation") : "inputs of variant " + variant) << ". Columns per metric: ";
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
              return in_paper_layout(r, variant) && r.consolidation == c.first && r.reconstruction == rc && r.noise == nz;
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
    return detail::variant_cols(std::move(cols), any_robustness);
  };
  const auto variant_cells = [&](const RowKey& k, std::vector<std::string> rest) {
    return detail::variant_cells(k, std::move(rest), any_robustness);
  };

  // ---- Failures first: the cases a reader must look at.
  append_failures(recs, summary, md);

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
  // ... and one per acquisition (issue 23) in the experiments' order: the comparison under each.
  {
    std::vector<std::pair<std::size_t, std::string>> variants;
    for (const Rec& r : recs)
      if (r.acquisition && r.set == "default" &&
          std::find_if(variants.begin(), variants.end(), [&](const auto& v) { return v.second == r.robustness; }) == variants.end())
        variants.emplace_back(r.order_robustness, r.robustness);
    std::stable_sort(variants.begin(), variants.end());
    json by_variant = json::object();
    for (const auto& [order, v] : variants) {
      json t = paper_noisefree_tables(recs, noises, n_models, md, v);
      if (!t.is_null()) by_variant[v] = std::move(t);
    }
    if (!by_variant.empty()) summary["paper_noisefree_by_acquisition"] = by_variant;
  }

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
  append_health_time_and_settings({recs, recon_rows, noises, unreadable, duplicates, any_robustness}, summary, md);
  return {summary, md.str()};
}

Report write_report(const std::vector<std::string>& dirs, const std::string& out_dir, bool html) {
  std::vector<std::string> unreadable;
  const std::vector<json> records = collect_case_records(dirs, unreadable);
  Report rep = build_report(records, dirs, unreadable);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  write_text_atomic((fs::path(out_dir) / "summary.json").string(), rep.summary.dump(2) + "\n");
  write_text_atomic((fs::path(out_dir) / "summary.md").string(), rep.markdown);
  if (html) {
    std::vector<HtmlCase> cases;
    std::set<std::string> seen;
    for (const json& r : records) {
      const std::string id = r.value("id", std::string());
      if (!seen.insert(id).second) continue;  // a duplicate id: the report lists it; the gallery once
      HtmlCase hc{r, "", false};
      for (const std::string& d : dirs) {
        const fs::path folder = fs::path(d) / id;
        if (!id.empty() && fs::exists(folder / "case.json", ec)) {
          hc.folder = fs::relative(folder, out_dir, ec).generic_string();
          if (ec) hc.folder = fs::absolute(folder).generic_string();
          hc.has_preview = fs::exists(folder / "preview.png", ec);
          break;
        }
      }
      cases.push_back(std::move(hc));
    }
    write_text_atomic((fs::path(out_dir) / "report.html").string(), report_html(rep.markdown, cases));
  }
  return rep;
}

}  // namespace rfeps::batch
