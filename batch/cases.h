#pragma once
/// \file cases.h
/// Expansion of a manifest and an experiment into cases, each with a stable readable id and a
/// content hash.

#include "batch/experiment.h"
#include "batch/manifest.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace rfeps::batch {

/// Version of the case definition that enters the hash; bump it when the meaning of a field of
/// the definition changes, so old results are recomputed.
inline constexpr int kCaseFormatVersion = 1;

/// One unit of work: one model, noise level, seed, parameter set, robustness option and method.
struct Case {
  std::string id;      ///< "fandisk/noise0.005/seed1/xi=0.1/rfeps+rpd" (robustness folder before
                       ///< the method when the experiment has robustness options; acquisition
                       ///< folder after the noise folder when it has acquisitions)
  std::string hash;    ///< FNV-1a 64 hex of the canonical JSON of definition()
  std::string dataset;     ///< manifest name (not hashed)
  std::string experiment;  ///< experiment name (not hashed)
  ModelSpec model;
  std::uint64_t n_points = 0;
  double noise = 0;           ///< sigma / bbox diagonal
  std::uint64_t seed = 0;
  std::string parameter_set;  ///< "default", "xi=0.1", ...
  std::string robustness;     ///< "" when the experiment has none, else "none", "flip=0.05", ...
  std::string acquisition;    ///< "" (area-uniform samples) or the acquisition variant, "scan.views=3", ...
  nlohmann::json acquisition_spec;  ///< its spec (acquisition/acquisition.h), null when none
  Method method;
  nlohmann::json config;      ///< resolved pipeline config: consolidation, reconstruction, evaluation
  bool render = true;         ///< write preview.png (Experiment::render; not hashed)
  nlohmann::json order;       ///< index along each axis (model, noise, seed, parameter_set,
                              ///< robustness, method): lets reports keep the experiment's order

  /// Everything that defines the case (hashed): format version, model identity (with file content
  /// hashes), n_points, noise, seed, parameter set and robustness names, method, resolved config.
  nlohmann::json definition() const;
};

/// Hash of a definition: FNV-1a 64 of its canonical JSON (sorted keys, no whitespace,
/// shortest round-trip numbers), as 16 hex digits.
std::string hash_definition(const nlohmann::json& definition);

/// The cross product models x noise_levels x seeds x parameter_sets x robustness x methods, in
/// that nesting order (models outermost). The config of a case is
/// merge_patch(merge_patch(merge_patch({consolidation:{}, reconstruction:{}}, base_config),
/// set.patch), robustness.patch) with "evaluation" = experiment.evaluation.
/// Throws InvalidInputError if two cases would get the same id.
std::vector<Case> expand_cases(const Manifest& manifest, const Experiment& experiment);

/// The cases whose method is one of `methods`: a method id ("rfeps+rpd") or a consolidation
/// method ("rfeps" = every rfeps+* combination). Ids, hashes and axis order are unchanged, so a
/// later run of the whole experiment into the same folder reuses them. Throws InvalidInputError
/// naming a method that selects no case.
std::vector<Case> select_methods(const std::vector<Case>& cases, const std::vector<std::string>& methods);

/// Noise folder name: "noise0", "noise0.005".
std::string noise_label(double noise);

}  // namespace rfeps::batch
