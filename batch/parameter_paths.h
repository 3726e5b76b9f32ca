#pragma once
/// \file parameter_paths.h
/// The one place that maps the short parameter names used by experiment configs (`"param": "xi"`
/// in a sweep, or a key of a `"set"` object) to key paths of the pipeline config JSON
/// (config/ module). When a pipeline config key moves, change it here only: the shipped experiment
/// configs (configs/experiments/*.json) refer to these names, not to the paths.

#include <string>
#include <utility>
#include <vector>

namespace rfeps::batch {

/// (short name, dotted pipeline-config key path), paper symbol in the comment.
inline const std::vector<std::pair<std::string, std::string>>& parameter_paths() {
  static const std::vector<std::pair<std::string, std::string>> table = {
      {"xi", "consolidation.denoise.xi"},                 // xi, eq:denoise_init (default 0.1)
      {"r", "consolidation.radius"},                      // r in units of delta (default 2)
      {"mu", "consolidation.edge_points.mu"},             // mu, equa:6 (default 0.01)
      {"edge_zone_solver", "consolidation.edge_zone.solver"},  // "transport" (eq:edge_zone) | "kmeans"
      {"normal_flip_fraction", "consolidation.perturb_normals.flip_fraction"},  // sec:limitation
      {"normal_noise_tau", "consolidation.perturb_normals.noise_tau"},          // sec:limitation
      {"rpd_edge_weight", "reconstruction.rpd.edge_weight"},  // 8 delta^2 (Sec. 3.4), units delta^2
  };
  return table;
}

}  // namespace rfeps::batch
