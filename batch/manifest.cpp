#include "batch/manifest.h"

#include "batch/hash.h"
#include "batch/json_check.h"

#include <algorithm>
#include <filesystem>
#include <set>

namespace rfeps::batch {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ModelSpec::kind_name() const {
  switch (kind) {
    case Kind::Mesh: return "mesh";
    case Kind::Shape: return "shape";
    case Kind::Cloud: return "cloud";
  }
  return "?";
}

json ModelSpec::identity() const {
  json j = {{"name", name}, {"kind", kind_name()}};
  if (kind == Kind::Shape) j["shape"] = shape;
  else j["file_hash"] = file_hash;
  if (!features.empty()) j["features_hash"] = features_hash;
  return j;
}

json ModelSpec::to_json() const {
  json j = identity();
  if (!path.empty()) j["path"] = path;
  if (!features.empty()) j["features"] = features;
  return j;
}

namespace {

const char* const kMeshExtensions[] = {".obj", ".off", ".ply", ".stl"};
const char* const kCloudExtensions[] = {".ply", ".xyz", ".xyzn", ".pwn"};

std::string lower_extension(const std::string& p) {
  std::string e = fs::path(p).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

template <std::size_t K>
void require_extension(const std::string& p, const char* const (&allowed)[K], const JsonPath& at,
                       const char* what) {
  const std::string e = lower_extension(p);
  for (const char* a : allowed)
    if (e == a) return;
  std::string list;
  for (const char* a : allowed) list += (list.empty() ? "" : " ") + std::string(a);
  at.fail("'" + p + "' is not a " + what + " file (expected one of: " + list + ")");
}

std::string resolve_existing(const std::string& given, const std::string& base_dir, const JsonPath& at) {
  if (given.empty()) at.fail("must not be empty");
  fs::path p(given);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  std::error_code ec;
  if (!fs::exists(p, ec)) at.fail("file '" + given + "' does not exist" +
                                  (given == p.string() ? "" : " (looked for " + p.string() + ")"));
  if (!fs::is_regular_file(p, ec)) at.fail("'" + given + "' is not a regular file");
  return p.lexically_normal().string();
}

}  // namespace

Manifest parse_manifest(const json& doc, const std::string& source, const std::string& base_dir,
                        const std::function<void(const std::string&)>& check_shape) {
  const JsonPath root(source);
  require_object(doc, root, {"name", "description", "models"});
  Manifest m;
  m.source = source;
  m.name = doc.contains("name") ? get_nonempty_string(doc["name"], root / "name")
                                : fs::path(source).stem().string();
  if (doc.contains("description")) get_string(doc["description"], root / "description");
  if (!doc.contains("models")) root.fail("missing key 'models' (a list of models)");
  const json& models = get_nonempty_array(doc["models"], root / "models");
  std::set<std::string> names;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const JsonPath at = (root / "models")[i];
    const json& e = models[i];
    require_object(e, at, {"name", "mesh", "features", "shape", "cloud"});
    ModelSpec s;
    if (!e.contains("name")) at.fail("missing key 'name'");
    s.name = get_nonempty_string(e["name"], at / "name");
    require_folder_name(s.name, at / "name");
    if (!names.insert(s.name).second) (at / "name").fail("duplicate model name '" + s.name + "'");
    const int kinds = int(e.contains("mesh")) + int(e.contains("shape")) + int(e.contains("cloud"));
    if (kinds != 1)
      at.fail("needs exactly one of 'mesh', 'shape', 'cloud' (got " + std::to_string(kinds) + ")");
    if (e.contains("features") && !e.contains("mesh"))
      (at / "features").fail("only allowed together with 'mesh'");
    if (e.contains("mesh")) {
      s.kind = ModelSpec::Kind::Mesh;
      const std::string given = get_string(e["mesh"], at / "mesh");
      require_extension(given, kMeshExtensions, at / "mesh", "mesh");
      s.path = resolve_existing(given, base_dir, at / "mesh");
      s.file_hash = to_hex(fnv1a64_file(s.path));
      if (e.contains("features")) {
        const std::string f = get_string(e["features"], at / "features");
        if (lower_extension(f) != ".yml" && lower_extension(f) != ".yaml")
          (at / "features").fail("'" + f + "' is not an ABC feature file (expected .yml)");
        s.features = resolve_existing(f, base_dir, at / "features");
        s.features_hash = to_hex(fnv1a64_file(s.features));
      }
    } else if (e.contains("cloud")) {
      s.kind = ModelSpec::Kind::Cloud;
      const std::string given = get_string(e["cloud"], at / "cloud");
      require_extension(given, kCloudExtensions, at / "cloud", "point cloud");
      s.path = resolve_existing(given, base_dir, at / "cloud");
      s.file_hash = to_hex(fnv1a64_file(s.path));
    } else {
      s.kind = ModelSpec::Kind::Shape;
      s.shape = get_nonempty_string(e["shape"], at / "shape");
      if (check_shape) {
        try {
          check_shape(s.shape);
        } catch (const std::exception& ex) {
          (at / "shape").fail(ex.what());
        }
      }
    }
    m.models.push_back(std::move(s));
  }
  return m;
}

Manifest load_manifest(const std::string& path,
                       const std::function<void(const std::string&)>& check_shape) {
  const json doc = read_json_file(path);
  const fs::path p(path);
  const std::string base = p.has_parent_path() ? p.parent_path().string() : std::string(".");
  return parse_manifest(doc, path, base, check_shape);
}

}  // namespace rfeps::batch
