#pragma once
/// \file registry.h
/// The method names of the experiment config mapped to callables. Consolidation methods map a
/// point cloud to a point cloud, reconstruction methods an oriented point cloud to a mesh.
/// Built-in here: consolidation `none`, `ear`, `rimls`; reconstruction `gd`, `rimls`. Our own
/// methods (`rfeps`; `spr`, `rpd`, `rvd`) are added by the caller with add_consolidation /
/// add_reconstruction, so this library does not depend on the pipeline.

#include "core/types.h"

#include <nlohmann/json_fwd.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace rfeps::baselines {

/// What a consolidation method returns.
struct ConsolidationOutput {
  PointCloud cloud;    ///< consolidated points (normals when the method produces them)
  double seconds = 0;  ///< wall time of the method
};

/// What a reconstruction method returns.
struct ReconstructionOutput {
  TriangleMesh mesh;   ///< reconstructed mesh, faces oriented outward
  double seconds = 0;  ///< wall time of the method
};

using ConsolidationFn = std::function<ConsolidationOutput(const PointCloud&)>;
using ReconstructionFn = std::function<ReconstructionOutput(const PointCloud&)>;
/// Builds a method from its JSON parameters (an object; `path` names it in error messages,
/// e.g. "consolidation.params"). Throws InvalidInputError on unknown keys or wrong types.
using ConsolidationFactory =
    std::function<ConsolidationFn(const nlohmann::json& params, const std::string& path)>;
using ReconstructionFactory =
    std::function<ReconstructionFn(const nlohmann::json& params, const std::string& path)>;

/// Name -> factory tables. Not a global: each caller owns its registry.
class MethodRegistry {
 public:
  /// An empty registry.
  MethodRegistry() = default;
  /// A registry holding the baselines (`none`, `ear`, `rimls`; `gd`, `rimls`).
  static MethodRegistry with_baselines();

  /// Registers a method; throws InvalidInputError when the name is already taken or empty.
  void add_consolidation(const std::string& name, ConsolidationFactory factory);
  void add_reconstruction(const std::string& name, ReconstructionFactory factory);

  /// The callable for `name` with `params` (a JSON object; null means all defaults). Throws
  /// InvalidInputError naming `path` when the name is unknown (the message lists the valid
  /// names) or the parameters are invalid.
  ConsolidationFn consolidation(const std::string& name, const nlohmann::json& params,
                                const std::string& path = "consolidation") const;
  ReconstructionFn reconstruction(const std::string& name, const nlohmann::json& params,
                                  const std::string& path = "reconstruction") const;

  /// Registered names, sorted.
  std::vector<std::string> consolidation_names() const;
  std::vector<std::string> reconstruction_names() const;

 private:
  std::map<std::string, ConsolidationFactory> consolidation_;
  std::map<std::string, ReconstructionFactory> reconstruction_;
};

}  // namespace rfeps::baselines
