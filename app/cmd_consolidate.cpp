// `rfeps consolidate --in CLOUD --out CLOUD [--config JSON] [--stats JSON]`: paper steps 1-5.
#include "app/commands.h"
#include "app/pipeline_run.h"
#include "config/consolidation_json.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io.h"
#include "pipeline/consolidate.h"

#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

namespace rfeps::app {

namespace {

// "dir/name.ply" -> "dir/name.stats.json".
std::string stats_path_for(const std::string& out) {
  const auto slash = out.find_last_of('/');
  const auto dot = out.find_last_of('.');
  const std::string stem = (dot != std::string::npos && (slash == std::string::npos || dot > slash)) ? out.substr(0, dot) : out;
  return stem + ".stats.json";
}

pipeline::ConsolidationParams params_from_config_file(const std::string& path) {
  if (path.empty()) return {};
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInputError(path + ": invalid JSON: " + e.what());
  }
  if (!j.is_object()) throw InvalidInputError(path + ": expected a JSON object with sections");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "consolidation" && it.key() != "reconstruction" && it.key() != "evaluation")
      throw InvalidInputError(path + ": " + it.key() + ": unknown section");
  if (!j.contains("consolidation")) return {};
  try {
    return config::consolidation_from_json(j["consolidation"]);
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(path + ": " + e.what());
  }
}

}  // namespace

Command add_consolidate_command(CLI::App& app) {
  struct Opts {
    std::string in, out, config, stats;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "consolidate", "Point consolidation (paper steps 1-5): denoise, edge zone, normal regularization, "
                     "refinement, edge points; writes the augmented cloud with normals and labels");
  sub->add_option("--in", o->in, "Input cloud (.ply/.xyz/.xyzn); normals are not needed")->required();
  sub->add_option("--out", o->out, "Output cloud (.ply: normals + uchar label 0 off-edge, 1 edge zone, 2 edge point)")
      ->required();
  sub->add_option("--config", o->config, "Config JSON (its \"consolidation\" section is used)");
  sub->add_option("--stats", o->stats, "Stats JSON (default: beside --out, <stem>.stats.json)");
  return {sub, [o] {
            // params_from_config_file has validated the parameters (its errors name the config
            // file), so what consolidate() refuses is the data.
            const pipeline::ConsolidationParams params = params_from_config_file(o->config);
            const PointCloud cloud = read_point_cloud(o->in);
            pipeline::ConsolidationResult r;
            try {
              r = pipeline::consolidate(cloud, params);
            } catch (const InvalidInputError& e) {
              throw InvalidInputError(o->in + ": " + e.what());
            }
            nlohmann::json s;
            s["input"] = o->in;
            s["output"] = o->out;
            s["input_points"] = r.input_points;
            s["outliers_removed"] = r.outliers_removed;  // before step 0 (pipeline/outlier_removal.h)
            add_outlier_stats(r, s);  // the score bound and the robust-plane switch
            add_resolution_stats(r, s);  // the working resolution (pipeline/resolution.h)
            s["output_points"] = r.cloud.size();
            s["edge_zone_points"] = r.edge_zone_points;
            s["edge_points"] = r.edge_points;
            s["edge_points_dropped"] = r.edge_points_dropped;
            s["edge_points_filled"] = r.edge_points_filled;
            s["offsets_capped"] = r.offsets_capped;
            s["thin_rejected"] = r.thin_rejected;
            s["fallback_neighbourhoods"] = r.fallback_neighbourhoods;
            s["components"] = r.components;
            if (params.denoise.orientation == pipeline::NormalOrientation::Patches)
              s["orientation"] = orientation_stats(r);
            s["delta"] = r.delta;
            s["delta_normalized"] = r.delta_normalized;
            s["radius"] = r.radius;
            if (r.noise_sigma >= 0) s["noise_sigma"] = r.noise_sigma;
            s["denoise_iterations"] = r.denoise_iterations;
            s["refine_iterations"] = r.refine_iterations;
            s["times"] = {{"T0", r.times.t0}, {"T1", r.times.t1}, {"T2", r.times.t2}, {"T3", r.times.t3},
                          {"T4", r.times.t4}, {"T5", r.times.t5}, {"total", r.times.total()}};
            s["consolidation"] = config::consolidation_to_json(params);
            const std::string stats = o->stats.empty() ? stats_path_for(o->out) : o->stats;
            const std::string text = s.dump(2) + "\n";
            write_all_or_nothing({{o->out, [&](const std::string& p) { write_point_cloud(p, r.cloud); }},
                                  {stats, [&](const std::string& p) { write_text_atomic(p, text); }}});
            std::cout << r.input_points << " points -> " << r.cloud.size() << " (" << r.edge_zone_points
                      << " edge zone, " << r.edge_points << " edge points), delta " << r.delta << ", "
                      << r.times.total() << " s -> " << o->out << ", " << stats << '\n';
          }};
}

}  // namespace rfeps::app
