#pragma once
/// \file manifest.h
/// Dataset manifests: the list of models a batch runs over (configs/README.md documents the format).
///
/// ```json
/// {"name": "cgal", "models": [
///   {"name": "fandisk", "mesh": "meshes/fandisk.off"},
///   {"name": "abc_0001", "mesh": "abc/00000001.obj", "features": "abc/00000001.yml"},
///   {"name": "cube", "shape": "cube"},
///   {"name": "scan", "cloud": "scans/part.ply"}]}
/// ```
/// Each model has exactly one of `mesh` (a ground-truth mesh: OBJ/OFF/PLY/STL, with optional ABC
/// `.yml` `features`), `shape` (a built-in model name) or `cloud` (a raw point cloud without ground
/// truth). Relative paths are resolved against the manifest's folder.

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace rfeps::batch {

/// One model of a dataset.
struct ModelSpec {
  enum class Kind { Mesh, Shape, Cloud };
  std::string name;            ///< unique within the manifest; one folder of the case id
  Kind kind = Kind::Shape;
  std::string path;            ///< resolved mesh or cloud file (Mesh, Cloud)
  std::string features;        ///< resolved ABC .yml (Mesh only), empty when not given
  std::string shape;           ///< built-in model name (Shape)
  std::string file_hash;       ///< FNV-1a 64 hex of the bytes of `path` (empty for Shape)
  std::string features_hash;   ///< FNV-1a 64 hex of the bytes of `features` (empty if none)

  /// "mesh", "shape" or "cloud".
  std::string kind_name() const;
  /// Whether a ground-truth surface is known (Mesh or Shape).
  bool has_ground_truth() const { return kind != Kind::Cloud; }
  /// The model's identity as it enters the case hash: name, kind, shape name or file content
  /// hashes (not the file paths, so moving a dataset folder does not invalidate results).
  nlohmann::json identity() const;
  /// Everything, including resolved paths (written into case.json).
  nlohmann::json to_json() const;
};

struct Manifest {
  std::string name;              ///< dataset name (optional in the file; defaults to the file stem)
  std::string source;            ///< the manifest file as given
  std::vector<ModelSpec> models; ///< at least one, names unique
};

/// Parses a manifest document. `source` names it in error messages; relative paths are resolved
/// against `base_dir`. Files must exist (their bytes are hashed). When `check_shape` is given it
/// is called with every `shape` value and throws (any std::exception) for an unknown one; its
/// message is reported at the key path.
/// Throws InvalidInputError (`source: models[2].mesh: file 'a.off' does not exist`) on unknown
/// keys, wrong types, missing files, an empty model list, duplicate names, or not exactly one of
/// mesh/shape/cloud.
Manifest parse_manifest(const nlohmann::json& doc, const std::string& source, const std::string& base_dir,
                        const std::function<void(const std::string&)>& check_shape = {});

/// Reads and parses a manifest file (base_dir = its folder). Throws IoError if unreadable.
Manifest load_manifest(const std::string& path,
                       const std::function<void(const std::string&)>& check_shape = {});

}  // namespace rfeps::batch
