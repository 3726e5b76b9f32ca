#include "batch/report_detail.h"

#include <algorithm>
#include <cstdio>
#include <set>

namespace rfeps::batch::detail {

std::vector<std::string> variant_cols(std::vector<std::string> cols, bool any_robustness) {
  std::vector<std::string> c = {cols[0], "Parameters"};
  if (any_robustness) c.push_back("Robustness");
  c.insert(c.end(), cols.begin() + 1, cols.end());
  return c;
}

std::vector<std::string> variant_cells(const RowKey& k, std::vector<std::string> rest, bool any_robustness) {
  std::vector<std::string> c = {md_escape(k.method), md_escape(k.set)};
  if (any_robustness) c.push_back(md_escape(k.robustness));
  c.insert(c.end(), rest.begin(), rest.end());
  return c;
}

void append_health_time_and_settings(const SectionInput& in, json& summary, std::ostringstream& md) {
  const std::vector<Rec>& recs = in.recs;
  const std::vector<RowKey>& recon_rows = in.recon_rows;
  const std::vector<double>& noises = in.noises;
  const std::vector<std::string>& unreadable = in.unreadable;
  const std::vector<std::string>& duplicates = in.duplicates;
  const auto variant_cols = [&](std::vector<std::string> cols) {
    return detail::variant_cols(std::move(cols), in.any_robustness);
  };
  const auto variant_cells = [&](const RowKey& k, std::vector<std::string> rest) {
    return detail::variant_cells(k, std::move(rest), in.any_robustness);
  };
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
      std::vector<double> comps, boundary, nonmanifold, bridged;
      for (const Rec& r : recs) {
        if (!r.ok || !r.has_health || r.method() != k.method || r.set != k.set || r.robustness != k.robustness) continue;
        ++n;
        if (r.bridged >= 0) bridged.push_back(r.bridged);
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
                       {{"median", opt_json(median(nonmanifold))}, {"max", opt_json(max_of(nonmanifold))}}},
                      {"bridged_area_fraction", {{"median", opt_json(median(bridged))}, {"max", opt_json(max_of(bridged))}}}});
      const auto percent = [](std::optional<double> v) {
        if (!v) return std::string("-");
        char b[32];
        std::snprintf(b, sizeof b, "%.2f", 100 * *v);
        return std::string(b);
      };
      table_row(t, variant_cells(k, {std::to_string(closed) + "/" + std::to_string(n),
                                     std::to_string(single) + "/" + std::to_string(n), opt_cell(median(comps), true),
                                     opt_cell(max_of(comps), true), opt_cell(median(boundary), true),
                                     opt_cell(max_of(boundary), true), opt_cell(median(nonmanifold), true),
                                     opt_cell(max_of(nonmanifold), true), percent(median(bridged)),
                                     percent(max_of(bridged))}));
    }
    summary["mesh_health_detail"] = rows;
    if (!rows.empty()) {
      md << "\n## Mesh health per method (all noise levels)\n\n";
      table_header(md, variant_cols({"Method", "closed 2-manifold", "1 component", "components median",
                                     "components max", "boundary edges median", "boundary edges max",
                                     "non-manifold edges median", "non-manifold edges max", "bridged area % median",
                                     "bridged area % max"}));
      md << t.str();
      md << "\nBridged area: the share of a mesh's area whose faces are farther than 3 input spacings from every "
            "input point (`coverage` in case.json): what a closed output spans where the input has no points.\n";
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
  }}

}  // namespace rfeps::batch::detail
