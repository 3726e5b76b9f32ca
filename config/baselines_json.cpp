#include "config/baselines_json.h"

#include "config/object_io.h"
#include "core/errors.h"

#include <cmath>
#include <limits>
#include <set>
#include <vector>

namespace rfeps::config {

namespace {

// Reads the keys of one JSON object, remembering which ones were consumed.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& j, std::string path, std::vector<std::string> allowed)
      : j_(j), path_(std::move(path)), allowed_(std::move(allowed)) {
    if (!j_.is_null() && !j_.is_object())
      throw InvalidInputError(path_ + ": expected an object");
    if (j_.is_object())
      for (const auto& [key, value] : j_.items()) {
        bool ok = false;
        for (const auto& a : allowed_) ok = ok || a == key;
        if (!ok) {
          std::string list;
          for (const auto& a : allowed_) list += (list.empty() ? "" : ", ") + a;
          throw InvalidInputError(path_ + "." + key + ": unknown key (valid: " + list + ")");
        }
      }
  }
  std::string key_path(const std::string& k) const { return path_ + "." + k; }
  const nlohmann::json* find(const std::string& k) const {
    if (!j_.is_object()) return nullptr;
    const auto it = j_.find(k);
    return it == j_.end() ? nullptr : &*it;
  }
  void number(const std::string& k, double& out) const {
    if (const auto* v = find(k)) {
      if (!v->is_number()) throw InvalidInputError(key_path(k) + ": expected a number");
      out = v->get<double>();
    }
  }
  void integer(const std::string& k, int& out) const {
    if (const auto* v = find(k)) {
      if (!v->is_number_integer()) throw InvalidInputError(key_path(k) + ": expected an integer");
      const auto x = v->get<long long>();
      if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
        throw InvalidInputError(key_path(k) + ": integer out of range");
      out = static_cast<int>(x);
    }
  }
  void boolean(const std::string& k, bool& out) const {
    if (const auto* v = find(k)) {
      if (!v->is_boolean()) throw InvalidInputError(key_path(k) + ": expected true or false");
      out = v->get<bool>();
    }
  }
  void string(const std::string& k, std::string& out) const {
    if (const auto* v = find(k)) {
      if (!v->is_string()) throw InvalidInputError(key_path(k) + ": expected a string");
      out = v->get<std::string>();
    }
  }

 private:
  const nlohmann::json& j_;
  std::string path_;
  std::vector<std::string> allowed_;
};

using detail::validated;  // validate() with the object's path in front of its message

void read_normals(const ObjectReader& r, const std::string& key, baselines::NormalParams& p) {
  if (const auto* v = r.find(key)) p = normal_params_from_json(*v, r.key_path(key));
}

void read_rimls_common(const ObjectReader& r, baselines::RimlsParams& p) {
  r.number("h", p.h);
  r.number("sigma_n", p.sigma_n);
  r.number("sigma_r", p.sigma_r);
  r.integer("max_refit", p.max_refit);
  r.number("refit_tolerance", p.refit_tolerance);
  r.integer("max_projection_iterations", p.max_projection_iterations);
  r.number("projection_accuracy", p.projection_accuracy);
}

nlohmann::json rimls_common_json(const baselines::RimlsParams& p) {
  return {{"h", p.h},
          {"sigma_n", p.sigma_n},
          {"sigma_r", p.sigma_r},
          {"max_refit", p.max_refit},
          {"refit_tolerance", p.refit_tolerance},
          {"max_projection_iterations", p.max_projection_iterations},
          {"projection_accuracy", p.projection_accuracy}};
}

}  // namespace

void check_no_params(const nlohmann::json& j, const std::string& path) {
  ObjectReader r(j, path, {});
}

baselines::NormalParams normal_params_from_json(const nlohmann::json& j, const std::string& path) {
  baselines::NormalParams p;
  ObjectReader r(j, path, {"estimator", "k", "orient_k", "make_outward"});
  std::string est = baselines::to_string(p.estimator);
  r.string("estimator", est);
  try {
    p.estimator = baselines::normal_estimator_from_string(est);
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(r.key_path("estimator") + ": " + e.what());
  }
  r.integer("k", p.k);
  r.integer("orient_k", p.orient_k);
  r.boolean("make_outward", p.make_outward);
  validated(p, path);
  return p;
}

baselines::EarParams ear_params_from_json(const nlohmann::json& j, const std::string& path) {
  baselines::EarParams p;
  ObjectReader r(j, path,
                 {"normals", "use_input_normals", "smooth_iterations", "smooth_k",
                  "smooth_sharpness_angle", "smooth_radius", "sharpness_angle", "edge_sensitivity",
                  "neighbor_radius", "upsample_ratio"});
  read_normals(r, "normals", p.normals);
  r.boolean("use_input_normals", p.use_input_normals);
  r.integer("smooth_iterations", p.smooth_iterations);
  r.integer("smooth_k", p.smooth_k);
  r.number("smooth_sharpness_angle", p.smooth_sharpness_angle);
  r.number("smooth_radius", p.smooth_radius);
  r.number("sharpness_angle", p.sharpness_angle);
  r.number("edge_sensitivity", p.edge_sensitivity);
  r.number("neighbor_radius", p.neighbor_radius);
  r.number("upsample_ratio", p.upsample_ratio);
  validated(p, path);
  return p;
}

baselines::RimlsParams rimls_params_from_json(const nlohmann::json& j, const std::string& path) {
  baselines::RimlsParams p;
  ObjectReader r(j, path,
                 {"h", "sigma_n", "sigma_r", "max_refit", "refit_tolerance",
                  "max_projection_iterations", "projection_accuracy", "normals",
                  "use_input_normals"});
  read_rimls_common(r, p);
  read_normals(r, "normals", p.normals);
  r.boolean("use_input_normals", p.use_input_normals);
  validated(p, path);
  return p;
}

baselines::RimlsMeshParams rimls_mesh_params_from_json(const nlohmann::json& j,
                                                       const std::string& path) {
  baselines::RimlsMeshParams p;
  p.rimls.use_input_normals = true;
  ObjectReader r(j, path,
                 {"h", "sigma_n", "sigma_r", "max_refit", "refit_tolerance",
                  "max_projection_iterations", "projection_accuracy", "cell", "margin",
                  "min_component_fraction"});
  read_rimls_common(r, p.rimls);
  r.number("cell", p.cell);
  r.integer("margin", p.margin);
  r.number("min_component_fraction", p.min_component_fraction);
  validated(p, path);
  return p;
}

baselines::AdvancingFrontParams advancing_front_params_from_json(const nlohmann::json& j,
                                                                 const std::string& path) {
  baselines::AdvancingFrontParams p;
  ObjectReader r(j, path, {"radius_ratio_bound", "beta"});
  r.number("radius_ratio_bound", p.radius_ratio_bound);
  r.number("beta", p.beta);
  validated(p, path);
  return p;
}

nlohmann::json to_json(const baselines::NormalParams& p) {
  return {{"estimator", baselines::to_string(p.estimator)},
          {"k", p.k},
          {"orient_k", p.orient_k},
          {"make_outward", p.make_outward}};
}

nlohmann::json to_json(const baselines::EarParams& p) {
  return {{"normals", to_json(p.normals)},
          {"use_input_normals", p.use_input_normals},
          {"smooth_iterations", p.smooth_iterations},
          {"smooth_k", p.smooth_k},
          {"smooth_sharpness_angle", p.smooth_sharpness_angle},
          {"smooth_radius", p.smooth_radius},
          {"sharpness_angle", p.sharpness_angle},
          {"edge_sensitivity", p.edge_sensitivity},
          {"neighbor_radius", p.neighbor_radius},
          {"upsample_ratio", p.upsample_ratio}};
}

nlohmann::json to_json(const baselines::RimlsParams& p) {
  nlohmann::json j = rimls_common_json(p);
  j["normals"] = to_json(p.normals);
  j["use_input_normals"] = p.use_input_normals;
  return j;
}

nlohmann::json to_json(const baselines::RimlsMeshParams& p) {
  nlohmann::json j = rimls_common_json(p.rimls);
  j["cell"] = p.cell;
  j["margin"] = p.margin;
  j["min_component_fraction"] = p.min_component_fraction;
  return j;
}

nlohmann::json to_json(const baselines::AdvancingFrontParams& p) {
  return {{"radius_ratio_bound", p.radius_ratio_bound}, {"beta", p.beta}};
}

}  // namespace rfeps::config
