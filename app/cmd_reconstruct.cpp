// `rfeps reconstruct --in CLOUD --out MESH [--config JSON] [--consolidation-stats JSON]`: steps 6-7
// (base surface, restricted power diagram dual, repair, feature lines) on an oriented point cloud.
// Writes MESH, the feature lines as <stem>_features.obj and statistics as <stem>_stats.json beside
// it. With the stats of `rfeps consolidate`, the sheet fallback (pipeline/reconstruct.h) gets the
// noise estimate it needs, so the two commands give what `rfeps run` gives.
#include "app/commands.h"
#include "app/pipeline_run.h"
#include "config/reconstruction_json.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io.h"
#include "pipeline/reconstruct.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

namespace rfeps::app {

namespace {

nlohmann::json read_json(const std::string& path) {
  try {
    return nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInputError(path + ": not valid JSON: " + e.what());
  }
}

pipeline::ReconstructionParams load_params(const std::string& path) {
  if (path.empty()) return {};
  const nlohmann::json j = read_json(path);
  if (!j.is_object()) throw InvalidInputError(path + ": expected a JSON object with sections");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "consolidation" && it.key() != "reconstruction" && it.key() != "evaluation")
      throw InvalidInputError(path + ": " + it.key() +
                              ": unknown section (known: consolidation, reconstruction, evaluation)");
  if (!j.contains("reconstruction")) return {};
  try {
    return config::reconstruction_params_from_json(j["reconstruction"]);
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(path + ": " + e.what());
  }
}

/// The noise over the spacing from the stats JSON of `rfeps consolidate` (as `rfeps run` takes it).
double noise_ratio_from_stats(const std::string& path) {
  const double ratio = consolidation_noise_ratio(read_json(path));
  if (ratio < 0)
    throw InvalidInputError(path + ": not the stats of `rfeps consolidate` with a noise estimate (needs "
                            "\"noise_sigma\" >= 0 and a positive \"delta\")");
  return ratio;
}

nlohmann::json stats_json(const pipeline::ReconstructionResult& r, const pipeline::ReconstructionParams& p) {
  const auto& c = r.check;
  const auto& d = r.dual_stats;
  const auto& s = r.repair;
  return {
      {"vertices", r.mesh.V.rows()},
      {"faces", r.mesh.F.rows()},
      {"delta", r.delta},
      {"valid", r.valid},
      {"times_s",
       {{"spr", r.spr_seconds},
        {"rpd", r.rpd_seconds},
        {"rpd_projection", d.seconds_projection},
        {"rpd_regular_triangulation", d.seconds_triangulation},
        {"rpd_dual", d.seconds_dual},
        {"repair", r.repair_seconds},
        {"feature_lines", r.feature_seconds},
        {"total", r.total_seconds}}},
      {"base_surface",
       {{"vertices", r.base_mesh.V.rows()},
        {"faces", r.base_mesh.F.rows()},
        {"removed_components", r.base_stats.removed_components},
        {"trimmed_vertices", r.base_stats.trimmed_vertices},
        {"depth", r.base_stats.depth},
        {"thin_fraction", r.base_stats.thin_fraction},
        {"thin_moved", r.base_stats.thin_moved}}},
      {"sheet_fallback",
       {{"used", r.sheet_fallback},
        {"bridged_fraction", r.bridged_fraction},
        {"fallback_bridged_fraction", r.fallback_bridged_fraction},
        {"noise_ratio", p.sheet_fallback.noise_ratio}}},
      {"dual",
       {{"facets", d.dual_facets},
        {"ray_facets", d.ray_facets},
        {"multi_hit_facets", d.multi_hit_facets},
        {"unoriented_facets", d.unoriented_facets},
        {"hidden_points", d.hidden_points}}},
      {"repair",
       {{"changes", s.changes()},
        {"degenerate_faces_flipped", s.degenerate_faces_flipped},
        {"degenerate_faces_removed", s.degenerate_faces_removed},
        {"duplicate_faces_removed", s.duplicate_faces_removed},
        {"nonmanifold_edge_faces_removed", s.nonmanifold_edge_faces_removed},
        {"inconsistent_faces_removed", s.inconsistent_faces_removed},
        {"nonmanifold_vertex_faces_removed", s.nonmanifold_vertex_faces_removed},
        {"small_components_removed", s.small_components_removed},
        {"small_component_faces_removed", s.small_component_faces_removed},
        {"holes_filled", s.holes_filled},
        {"hole_faces_added", s.hole_faces_added},
        {"holes_unfilled", s.holes_unfilled},
        {"holes_ear_clipped", s.holes_ear_clipped},
        {"components_flipped", s.components_flipped},
        {"rounds", s.rounds}}},
      {"check",
       {{"boundary_edges", c.boundary_edges},
        {"nonmanifold_edges", c.nonmanifold_edges},
        {"nonmanifold_vertices", c.nonmanifold_vertices},
        {"inconsistent_edges", c.inconsistent_edges},
        {"degenerate_faces", c.degenerate_faces},
        {"duplicate_faces", c.duplicate_faces},
        {"components", c.components},
        {"genus", c.genus},
        {"volume", c.volume}}},
      {"feature_lines", {{"curves", r.features.size()}, {"total_length", r.features.total_length()}}},
      {"params", config::reconstruction_params_to_json(p)}};
}

}  // namespace

Command add_reconstruct_command(CLI::App& app) {
  struct Opts {
    std::string in, out, config, base_out, consolidation_stats;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "reconstruct",
      "Steps 6-7: screened Poisson base surface, restricted power diagram dual, repair to a closed "
      "2-manifold, feature lines (input: an oriented cloud; label 2 = edge point)");
  sub->add_option("--in", o->in, "Input oriented point cloud (.ply with normals [and label], .xyzn/.pwn)")->required();
  sub->add_option("--out", o->out, "Output mesh (.ply/.off/.obj/.stl); also writes <stem>_features.obj and <stem>_stats.json")
      ->required();
  sub->add_option("--config", o->config, "Config JSON (its \"reconstruction\" section is used)");
  sub->add_option("--base-out", o->base_out, "Also write the step-6 base surface (screened Poisson) to this mesh file");
  sub->add_option("--consolidation-stats", o->consolidation_stats,
                  "Stats JSON of `rfeps consolidate` (<stem>.stats.json): its noise estimate lets the sheet "
                  "fallback run as in `rfeps run` (without it, or reconstruction.sheet_fallback.noise_ratio, "
                  "the fallback is off)");
  return {sub, [o] {
            pipeline::ReconstructionParams params = load_params(o->config);
            if (!o->consolidation_stats.empty() && params.sheet_fallback.noise_ratio < 0)
              params.sheet_fallback.noise_ratio = noise_ratio_from_stats(o->consolidation_stats);
            const PointCloud cloud = read_point_cloud(o->in);
            if (!cloud.has_normals())
              throw InvalidInputError(o->in + ": the cloud has no normals; `rfeps reconstruct` needs oriented normals");
            const pipeline::ReconstructionResult r = pipeline::reconstruct(cloud, params);
            const std::filesystem::path out(o->out);
            const std::string stem = (out.parent_path() / out.stem()).string();
            const std::string text = stats_json(r, params).dump(2) + "\n";
            std::vector<OutputFile> files = {
                {o->out, [&](const std::string& p) { write_mesh(p, r.mesh); }},
                {stem + "_features.obj", [&](const std::string& p) { write_feature_curves(p, r.features); }},
                {stem + "_stats.json", [&](const std::string& p) { write_text_atomic(p, text); }}};
            if (!o->base_out.empty()) files.push_back({o->base_out, [&](const std::string& p) { write_mesh(p, r.base_mesh); }});
            write_all_or_nothing(files);
            std::cout << o->in << ": " << r.mesh.V.rows() << " vertices, " << r.mesh.F.rows() << " faces, "
                      << r.features.size() << " feature lines, SPR " << r.spr_seconds << " s, RPD "
                      << r.rpd_seconds << " s, repair changes " << r.repair.changes()
                      << (r.sheet_fallback ? ", sheet fallback (thickened sheet)" : "")
                      << (r.valid ? "" : " (WARNING: output guarantees failed, see stats)") << " -> " << o->out
                      << '\n';
            if (!r.valid)
              std::cerr << "rfeps: warning: the output is not a closed, outward-oriented 2-manifold; see "
                        << stem << "_stats.json (\"check\")\n";
          }};
}

}  // namespace rfeps::app
