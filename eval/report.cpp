#include "eval/report.h"

#include "core/atomic_file.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <sstream>

namespace rfeps::eval {

namespace {

using nlohmann::json;

json str_or_null(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

json headline(const ReconstructionMetrics& m) {
  return {{"cd", m.cd}, {"f1", m.f1}, {"nc", m.nc}, {"ecd", m.ecd}, {"ef1", m.ef1}};
}

json details(const ReconstructionMetrics& m) {
  return {{"distance_mode", to_string(m.mode)},
          {"cd_gt_to_rec", m.cd_gt_to_rec},
          {"cd_rec_to_gt", m.cd_rec_to_gt},
          {"precision", m.precision},
          {"recall", m.recall},
          {"nc_gt_to_rec", m.nc_gt_to_rec},
          {"nc_rec_to_gt", m.nc_rec_to_gt},
          {"ecd_gt_to_rec", m.ecd_gt_to_rec},
          {"ecd_rec_to_gt", m.ecd_rec_to_gt},
          {"edge_precision", m.edge_precision},
          {"edge_recall", m.edge_recall},
          {"n_samples_gt", m.n_samples_gt},
          {"n_samples_rec", m.n_samples_rec},
          {"n_edge_samples_gt", m.n_edge_samples_gt},
          {"n_edge_samples_rec", m.n_edge_samples_rec},
          {"no_gt_edge_samples", m.no_gt_edge_samples},
          {"no_rec_edge_samples", m.no_rec_edge_samples}};
}

json health_json(const MeshHealth& h) {
  return {{"n_vertices", h.n_vertices},
          {"n_faces", h.n_faces},
          {"n_isolated_vertices", h.n_isolated_vertices},
          {"n_edges", h.n_edges},
          {"n_boundary_edges", h.n_boundary_edges},
          {"n_nonmanifold_edges", h.n_nonmanifold_edges},
          {"n_nonmanifold_vertices", h.n_nonmanifold_vertices},
          {"n_components", h.n_components},
          {"euler_characteristic", h.euler_characteristic},
          {"closed", h.closed},
          {"manifold", h.manifold},
          {"consistently_oriented", h.consistently_oriented},
          {"n_inconsistent_edges", h.n_inconsistent_edges},
          {"genus", h.genus ? json(*h.genus) : json(nullptr)},
          {"n_degenerate_faces", h.n_degenerate_faces},
          {"self_intersections_checked", h.self_intersections_checked},
          {"n_self_intersecting_pairs",
           h.n_self_intersecting_pairs ? json(*h.n_self_intersecting_pairs) : json(nullptr)}};
}

json settings_json(const EvalResult& r) {
  const EvalParams& p = r.params;
  return {{"normalization", to_string(p.normalization)},
          {"normalization_center", {r.transform.center.x(), r.transform.center.y(), r.transform.center.z()}},
          {"normalization_scale", r.transform.scale},
          {"length_unit", "normalized frame: x' = (x - normalization_center) / normalization_scale"},
          {"n_samples", p.n_samples},
          {"sampling", "area-uniform, face normals"},
          {"seeds", {{"gt", p.gt_seed()}, {"reconstruction", p.reconstruction_seed()}, {"ceiling", p.ceiling_seed()}}},
          {"distance_mode", to_string(p.mode)},
          {"edge_distance_mode", "samples"},
          {"cd_definition", "mean(d^2 gt->rec) + mean(d^2 rec->gt)"},
          {"f1_threshold", p.f1_threshold},
          {"threshold_comparison", "strict_less"},
          {"nc_definition", "mean |n_s . n_t| per direction, averaged over the two directions"},
          {"edge_radius", p.edge_radius},
          {"edge_max_abs_dot", p.edge_max_abs_dot},
          {"ef1_threshold", p.ef1_threshold},
          {"no_gt_edge_rule", "ecd = 0, ef1 = 1"},
          {"no_rec_edge_rule", "reconstruction edge set = one point at the origin"},
          {"ocd_squared", p.ocd_squared},
          {"oecd_feature_distance", p.oecd_feature_distance},
          {"curve_filter_spacing", p.curve_filter_spacing},
          {"ceiling", p.ceiling},
          {"mesh_health", p.health},
          {"self_intersections", p.health_params.self_intersections},
          {"degenerate_relative_area", p.health_params.degenerate_relative_area}};
}

}  // namespace

std::string report_json(const EvalResult& r, const ReportInputs& in, int indent) {
  json j;
  j["schema_version"] = kReportSchemaVersion;
  j["generator"] = "rfeps eval";
  j["inputs"] = {{"gt", str_or_null(in.gt)},
                 {"mesh", str_or_null(in.mesh)},
                 {"points", str_or_null(in.points)},
                 {"features", str_or_null(in.features_source)}};
  j["settings"] = settings_json(r);

  json metrics = json::object();
  json det = json::object();
  json flags = json::object();
  json edges = json::object();
  if (r.reconstruction) {
    metrics.update(headline(*r.reconstruction));
    det["reconstruction"] = details(*r.reconstruction);
    flags["no_gt_edge_samples"] = r.reconstruction->no_gt_edge_samples;
    flags["no_rec_edge_samples"] = r.reconstruction->no_rec_edge_samples;
    edges["gt"] = r.reconstruction->n_edge_samples_gt;
    edges["reconstruction"] = r.reconstruction->n_edge_samples_rec;
  }
  if (r.consolidation) {
    const ConsolidationMetrics& c = *r.consolidation;
    metrics["ocd"] = c.ocd;
    if (c.features_given) metrics["oecd"] = c.oecd ? json(*c.oecd) : json(nullptr);
    det["consolidation"] = {{"squared", c.squared},
                            {"n_points", c.n_points},
                            {"features_given", c.features_given},
                            {"n_oecd_points", c.n_oecd_points}};
    if (c.features_given) flags["oecd_no_points"] = !c.oecd.has_value();
  }
  j["metrics"] = metrics;
  if (r.ceiling) {
    j["ceiling"] = headline(*r.ceiling);
    det["ceiling"] = details(*r.ceiling);
    flags["ceiling_no_gt_edge_samples"] = r.ceiling->no_gt_edge_samples;
    flags["ceiling_no_rec_edge_samples"] = r.ceiling->no_rec_edge_samples;
    edges["gt"] = r.ceiling->n_edge_samples_gt;
    edges["ceiling_gt_resampled"] = r.ceiling->n_edge_samples_rec;
  }
  j["flags"] = flags;
  j["edge_samples"] = edges;
  j["details"] = det;
  if (r.health) j["mesh_health"] = health_json(*r.health);
  if (r.gt_topology) {
    const GtTopology& g = *r.gt_topology;
    j["ground_truth_topology"] = {{"closed_manifold", g.closed_manifold},
                                  {"genus", g.genus ? json(*g.genus) : json(nullptr)},
                                  {"components", g.components},
                                  {"resolved_components", g.resolved_components},
                                  {"merge_distance", g.merge_distance}};
  }
  json t = json::object();
  for (const auto& [name, s] : r.timings) t[name] = s;
  j["timings_s"] = t;
  return j.dump(indent);
}

void write_report(const std::string& path, const EvalResult& result, const ReportInputs& inputs) {
  write_text_atomic(path, report_json(result, inputs) + "\n");
}

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string row(const char* name, const ReconstructionMetrics& m) {
  std::ostringstream s;
  s << name << fmt("%10.4f", m.cd * 1e4) << fmt("%8.4f", m.f1) << fmt("%8.4f", m.nc) << fmt("%11.4f", m.ecd * 1e2)
    << fmt("%8.4f", m.ef1);
  if (m.no_gt_edge_samples) s << "  [no GT edge samples: ECD=0, EF1=1]";
  if (m.no_rec_edge_samples && !m.no_gt_edge_samples) s << "  [no edge samples: origin used]";
  s << '\n';
  return s.str();
}

}  // namespace

std::string format_summary(const EvalResult& r) {
  const EvalParams& p = r.params;
  std::ostringstream s;
  s << "normalization " << to_string(p.normalization) << ", N = " << p.n_samples << " a side, seeds "
    << p.gt_seed() << "/" << p.reconstruction_seed() << "/" << p.ceiling_seed() << ", mode "
    << to_string(p.mode) << ", F1 < " << p.f1_threshold << ", edges r " << p.edge_radius << " |dot| < "
    << p.edge_max_abs_dot << ", EF1 < " << p.ef1_threshold << '\n';
  if (r.reconstruction || r.ceiling) {
    s << "           CD(x1e4)      F1      NC  ECD(x1e2)     EF1\n";
    if (r.reconstruction) s << row("result  ", *r.reconstruction);
    if (r.ceiling) s << row("GT-vs-GT", *r.ceiling);
    if (r.reconstruction)
      s << "edge samples: GT " << r.reconstruction->n_edge_samples_gt << ", reconstruction "
        << r.reconstruction->n_edge_samples_rec << '\n';
  }
  if (r.consolidation) {
    const ConsolidationMetrics& c = *r.consolidation;
    const char* unit = c.squared ? "(x1e4, squared)" : "(x1e4, unsquared)";
    s << "OCD" << unit << fmt(" %.4f", c.ocd * 1e4) << "  over " << c.n_points << " points";
    if (c.features_given) {
      s << "; OECD" << unit;
      if (c.oecd)
        s << fmt(" %.4f", *c.oecd * 1e4) << " over " << c.n_oecd_points << " points within "
          << p.oecd_feature_distance << " of the GT curves";
      else
        s << " n/a (no point within " << p.oecd_feature_distance << " of the GT curves)";
    }
    s << '\n';
  }
  if (r.health) {
    const MeshHealth& h = *r.health;
    s << "mesh: " << h.n_vertices << " vertices, " << h.n_faces << " faces, " << h.n_components
      << " component(s), chi " << h.euler_characteristic;
    if (h.genus) s << ", genus " << *h.genus;
    s << ", " << h.n_boundary_edges << " boundary / " << h.n_nonmanifold_edges << " non-manifold edges, "
      << h.n_nonmanifold_vertices << " non-manifold vertices, "
      << (h.consistently_oriented ? "consistently oriented" : "NOT consistently oriented") << ", "
      << h.n_degenerate_faces << " degenerate faces";
    if (h.self_intersections_checked) s << ", " << *h.n_self_intersecting_pairs << " self-intersecting pairs";
    s << '\n';
  }
  return s.str();
}

}  // namespace rfeps::eval
