#include "baselines/registry.h"

#include "baselines/advancing_front.h"
#include "baselines/ear.h"
#include "baselines/rimls.h"
#include "config/baselines_json.h"
#include "core/errors.h"
#include "core/stopwatch.h"

#include <nlohmann/json.hpp>

#include <utility>

namespace rfeps::baselines {

namespace {
std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

template <class Map>
std::vector<std::string> keys(const Map& m) {
  std::vector<std::string> k;
  for (const auto& [name, f] : m) k.push_back(name);
  return k;
}
}  // namespace

MethodRegistry MethodRegistry::with_baselines() {
  MethodRegistry r;
  r.add_consolidation("none", [](const nlohmann::json& j, const std::string& path) -> ConsolidationFn {
    config::check_no_params(j, path);
    return [](const PointCloud& in) {
      Stopwatch sw;
      in.validate("none input");
      ConsolidationOutput out{in, 0};
      out.seconds = sw.seconds();
      return out;
    };
  });
  r.add_consolidation("ear", [](const nlohmann::json& j, const std::string& path) -> ConsolidationFn {
    const EarParams p = config::ear_params_from_json(j, path);
    return [p](const PointCloud& in) {
      EarResult res = ear_consolidate(in, p);
      return ConsolidationOutput{std::move(res.cloud), res.seconds};
    };
  });
  r.add_consolidation("rimls", [](const nlohmann::json& j, const std::string& path) -> ConsolidationFn {
    const RimlsParams p = config::rimls_params_from_json(j, path);
    return [p](const PointCloud& in) {
      RimlsConsolidationResult res = rimls_consolidate(in, p);
      return ConsolidationOutput{std::move(res.cloud), res.seconds};
    };
  });
  r.add_reconstruction("gd", [](const nlohmann::json& j, const std::string& path) -> ReconstructionFn {
    const AdvancingFrontParams p = config::advancing_front_params_from_json(j, path);
    return [p](const PointCloud& in) {
      AdvancingFrontResult res = advancing_front_reconstruct(in, p);
      return ReconstructionOutput{std::move(res.mesh), res.seconds};
    };
  });
  r.add_reconstruction("rimls", [](const nlohmann::json& j, const std::string& path) -> ReconstructionFn {
    const RimlsMeshParams p = config::rimls_mesh_params_from_json(j, path);
    return [p](const PointCloud& in) {
      RimlsMeshResult res = rimls_reconstruct(in, p);
      return ReconstructionOutput{std::move(res.mesh), res.seconds};
    };
  });
  return r;
}

void MethodRegistry::add_consolidation(const std::string& name, ConsolidationFactory factory) {
  if (name.empty() || !factory) throw InvalidInputError("consolidation method: empty name or factory");
  if (!consolidation_.emplace(name, std::move(factory)).second)
    throw InvalidInputError("consolidation method '" + name + "' is already registered");
}

void MethodRegistry::add_reconstruction(const std::string& name, ReconstructionFactory factory) {
  if (name.empty() || !factory) throw InvalidInputError("reconstruction method: empty name or factory");
  if (!reconstruction_.emplace(name, std::move(factory)).second)
    throw InvalidInputError("reconstruction method '" + name + "' is already registered");
}

ConsolidationFn MethodRegistry::consolidation(const std::string& name, const nlohmann::json& params,
                                              const std::string& path) const {
  const auto it = consolidation_.find(name);
  if (it == consolidation_.end())
    throw InvalidInputError(path + ".method: unknown consolidation method '" + name +
                            "'; valid: " + join(consolidation_names()));
  return it->second(params, path + ".params");
}

ReconstructionFn MethodRegistry::reconstruction(const std::string& name, const nlohmann::json& params,
                                                const std::string& path) const {
  const auto it = reconstruction_.find(name);
  if (it == reconstruction_.end())
    throw InvalidInputError(path + ".method: unknown reconstruction method '" + name +
                            "'; valid: " + join(reconstruction_names()));
  return it->second(params, path + ".params");
}

std::vector<std::string> MethodRegistry::consolidation_names() const { return keys(consolidation_); }
std::vector<std::string> MethodRegistry::reconstruction_names() const { return keys(reconstruction_); }

}  // namespace rfeps::baselines
