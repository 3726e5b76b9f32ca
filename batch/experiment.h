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
/// The executor decides which names it knows. A half can be an external program
/// (baselines/external.h): its name is then the method's `name` parameter and its parameters
/// (with the content hashes of the files it names under {config_dir}) are kept here.
struct Method {
  std::string consolidation = "rfeps";
  std::string reconstruction = "rpd";
  /// Non-null: the consolidation is `external` with these parameters (baselines/external.h).
  nlohmann::json consolidation_external;
  /// Non-null: the reconstruction is `external` with these parameters.
  nlohmann::json reconstruction_external;
  /// FNV-1a 64 of the files the external halves name under {config_dir}: {path: hex}. Hashed, so
  /// editing a filter script recomputes its cases.
  nlohmann::json external_files;
  /// The folder of the experiment file ({config_dir}); not hashed (moving the folder recomputes nothing).
  std::string config_dir;
  /// "rfeps+rpd", "none+poisson-meshlab": one folder of the case id.
  std::string id() const { return consolidation + "+" + reconstruction; }
  bool external_consolidation() const { return !consolidation_external.is_null(); }
  bool external_reconstruction() const { return !reconstruction_external.is_null(); }
  /// The method in the case definition: the two names, plus the external parameters and file
  /// hashes when there are any (so the hashes of built-in methods are those of before).
  nlohmann::json to_json() const {
    nlohmann::json j = {{"consolidation", consolidation}, {"reconstruction", reconstruction}};
    if (external_consolidation()) j["consolidation_external"] = consolidation_external;
    if (external_reconstruction()) j["reconstruction_external"] = reconstruction_external;
    if (external_consolidation() || external_reconstruction()) j["external_files"] = external_files;
    return j;
  }
};

/// The name of the reference parameter set (empty patch) of every experiment.
inline constexpr const char* kDefaultSet = "default";
/// The name of the reference robustness option (empty patch), present when robustness is used.
inline constexpr const char* kNoPerturbation = "none";

/// An acquisition of the inputs (acquisition/acquisition.h): a named spec; "" = area-uniform
/// samples (no folder in the case ids).
struct AcquisitionVariant {
  std::string name;                                  ///< "scan", "scan.views=3", ...
  nlohmann::json spec = nlohmann::json::object();    ///< acquisition::to_json of the parsed spec (hashed)
};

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
  /// Key "acquisition" (an object or a list of them): how the inputs are acquired, each entry a
  /// spec of acquisition/acquisition.h with an optional "name" (default: its kind), "description"
  /// and "sweep": {"param": KEY (or "outliers.KEY"), "values": [...]}, which expands into the
  /// variants "NAME.KEY=VALUE". Empty: area-uniform samples (gt/sampling.h), as before.
  std::vector<AcquisitionVariant> acquisition;
  nlohmann::json evaluation = nlohmann::json::object();  ///< passed through as config "evaluation"
  /// Each case writes preview.png (render/preview.h); key "render": false turns it off. Not part
  /// of the case hashes (it changes no figure).
  bool render = true;
};

/// Parses an experiment document; `source` names it in errors.
/// Keys: name, description, n_points, noise_levels, seeds, base_config, parameter_sets, methods,
/// robustness, acquisition, evaluation, render. A parameter set / robustness option is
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
