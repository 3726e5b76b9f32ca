#pragma once
/// \file pipeline_config.h
/// A whole pipeline config file: one JSON object with the optional sections
/// "consolidation" (config/consolidation_json.h), "reconstruction" (config/reconstruction_json.h),
/// "evaluation" (config/evaluation_json.h) and "methods" ({"consolidation": "rfeps"|"none"|
/// "ear"|"rimls", "reconstruction": "rpd"|"rvd"|"spr"|"gd"|"rimls", "params": {...}} for the
/// baselines' parameters). Missing sections take the paper's defaults. configs/paper_defaults.json
/// writes every key.

#include "eval/metrics.h"
#include "pipeline/consolidate.h"
#include "pipeline/reconstruct.h"

#include <nlohmann/json.hpp>

#include <string>

namespace rfeps::config {

struct PipelineConfig {
  pipeline::ConsolidationParams consolidation;
  pipeline::ReconstructionParams reconstruction;
  eval::EvalParams evaluation;
  std::string consolidation_method = "rfeps";  ///< "rfeps" (ours), "none", or a baseline
  std::string reconstruction_method = "rpd";   ///< "rpd" (ours), "rvd", "spr", or a baseline
  nlohmann::json consolidation_method_params = nlohmann::json::object();   ///< baseline params
  nlohmann::json reconstruction_method_params = nlohmann::json::object();  ///< baseline params
  /// The folder of the config file ({config_dir} of external methods, baselines/external.h); set by
  /// read_pipeline_config, by the batch executor to the experiment file's folder; "" = the current
  /// folder. Not a JSON key.
  std::string config_dir;
};

/// Parses a config object. `source` (a file name) prefixes error messages; unknown sections,
/// unknown keys and wrong types throw InvalidInputError naming the key path.
PipelineConfig pipeline_config_from_json(const nlohmann::json& j, const std::string& source = "config");
/// Reads and parses a config file (IoError when missing, InvalidInputError on bad JSON / keys).
PipelineConfig read_pipeline_config(const std::string& path);
/// Every key of `c` (readable by pipeline_config_from_json).
nlohmann::json pipeline_config_to_json(const PipelineConfig& c);

}  // namespace rfeps::config
