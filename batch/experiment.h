#pragma once
/// \file experiment.h
/// Experiment configs: what to run on every model of a manifest (configs/README.md documents the
/// format). The cross product models x noise levels x seeds x parameter sets x robustness options
/// x methods becomes the list of cases (batch/cases.h).

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace rfeps::batch {

/// A named patch of the pipeline config (sections "consolidation", "reconstruction"), applied
/// with JSON merge-patch semantics (RFC 7386). Used for parameter sets and robustness options.
struct Variant {
  std::string name;
  nlohmann::json patch = nlohmann::json::object();
};

/// A consolidation method combined with a reconstruction method (e.g. "rfeps" + "rpd").
/// The executor decides which names it knows.
struct Method {
  std::string consolidation = "rfeps";
  std::string reconstruction = "rpd";
  /// "rfeps+rpd": one folder of the case id.
  std::string id() const { return consolidation + "+" + reconstruction; }
  nlohmann::json to_json() const { return {{"consolidation", consolidation}, {"reconstruction", reconstruction}}; }
};

/// The name of the reference parameter set (empty patch) of every experiment.
inline constexpr const char* kDefaultSet = "default";
/// The name of the reference robustness option (empty patch), present when robustness is used.
inline constexpr const char* kNoPerturbation = "none";

struct Experiment {
  std::string name;                 ///< optional in the file; defaults to the file stem
  std::string source;               ///< the file as given
  std::uint64_t n_points = 50000;   ///< surface samples per input (paper: 50K)
  std::vector<double> noise_levels{0.0, 0.0025, 0.005, 0.01};  ///< sigma / bbox diagonal (paper)
  std::vector<std::uint64_t> seeds{1};                          ///< one case per seed
  nlohmann::json base_config = nlohmann::json::object();  ///< patch applied to every case first
  std::vector<Variant> parameter_sets;  ///< [0] is always "default" (empty patch)
  std::vector<Variant> robustness;      ///< empty, or [0] is "none" (empty patch)
  std::vector<Method> methods{Method{}};
  nlohmann::json evaluation = nlohmann::json::object();  ///< passed through as config "evaluation"
  /// Each case writes preview.png (render/preview.h); key "render": false turns it off. Not part
  /// of the case hashes (it changes no figure).
  bool render = true;
};

/// Parses an experiment document; `source` names it in errors.
/// Keys: name, description, n_points, noise_levels, seeds, base_config, parameter_sets, methods,
/// robustness, evaluation, render. A parameter set / robustness option is
/// `{"name": N, "config": PATCH}`, `{"name": N, "set": {"xi": 0.01, "consolidation.radius": 3}}`
/// (short names from parameter_paths.h or dotted paths), or a sweep
/// `{"name": "xi", "sweep": {"param": "xi" | "path": "consolidation.denoise.xi", "values": [...]}}`
/// that expands to sets "xi=1", "xi=0.1", ...
/// Throws InvalidInputError naming the key path on unknown keys, wrong types, empty lists,
/// duplicate names, a non-empty patch for "default"/"none", or a patch touching other sections.
Experiment parse_experiment(const nlohmann::json& doc, const std::string& source);

/// Reads and parses an experiment file.
Experiment load_experiment(const std::string& path);

/// RFC 7386 merge-patch: returns `target` with `patch` merged in (objects merge recursively,
/// null deletes a key, anything else replaces).
nlohmann::json merge_patch(nlohmann::json target, const nlohmann::json& patch);

/// The patch that sets the dotted key path `path` ("consolidation.denoise.xi") to `value`.
nlohmann::json path_patch(const std::string& path, const nlohmann::json& value);

/// Resolves a short parameter name (parameter_paths.h) or returns `name_or_path` unchanged when
/// it is already a dotted path. Throws InvalidInputError for an unknown short name.
std::string resolve_parameter_path(const std::string& name_or_path);

}  // namespace rfeps::batch
