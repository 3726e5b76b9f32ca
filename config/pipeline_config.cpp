#include "config/pipeline_config.h"

#include <filesystem>

#include "config/consolidation_json.h"
#include "config/evaluation_json.h"
#include "config/json_util.h"
#include "config/reconstruction_json.h"
#include "core/atomic_file.h"

namespace rfeps::config {

using namespace json_util;

PipelineConfig pipeline_config_from_json(const json& j, const std::string& source) {
  PipelineConfig c;
  try {
    apply(j, "config",
          {{"consolidation", [&](const json& v, const std::string&) { c.consolidation = consolidation_from_json(v, "consolidation"); }},
           {"reconstruction", [&](const json& v, const std::string&) { c.reconstruction = reconstruction_params_from_json(v, "reconstruction"); }},
           {"evaluation", [&](const json& v, const std::string&) { c.evaluation = evaluation_params_from_json(v, "evaluation"); }},
           {"methods",
            [&](const json& v, const std::string& k) {
              apply(v, k,
                    {{"consolidation", [&](const json& x, const std::string& kk) { c.consolidation_method = get_string(x, kk); }},
                     {"reconstruction", [&](const json& x, const std::string& kk) { c.reconstruction_method = get_string(x, kk); }},
                     {"consolidation_params",
                      [&](const json& x, const std::string& kk) {
                        if (!x.is_object()) fail(kk, "expected an object");
                        c.consolidation_method_params = x;
                      }},
                     {"reconstruction_params",
                      [&](const json& x, const std::string& kk) {
                        if (!x.is_object()) fail(kk, "expected an object");
                        c.reconstruction_method_params = x;
                      }}});
            }},
           {"description", [&](const json& v, const std::string& k) { get_string(v, k); }}});
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(source + ": " + e.what());
  }
  return c;
}

PipelineConfig read_pipeline_config(const std::string& path) {
  const std::string text = read_text_file(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InvalidInputError(path + ": not valid JSON: " + e.what());
  }
  PipelineConfig c = pipeline_config_from_json(j, path);
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  c.config_dir = (parent.empty() ? std::filesystem::current_path() : std::filesystem::absolute(parent)).lexically_normal().string();
  return c;
}

json pipeline_config_to_json(const PipelineConfig& c) {
  return {{"consolidation", consolidation_to_json(c.consolidation)},
          {"reconstruction", reconstruction_params_to_json(c.reconstruction)},
          {"evaluation", evaluation_params_to_json(c.evaluation)},
          {"methods",
           {{"consolidation", c.consolidation_method},
            {"reconstruction", c.reconstruction_method},
            {"consolidation_params", c.consolidation_method_params},
            {"reconstruction_params", c.reconstruction_method_params}}}};
}

}  // namespace rfeps::config
