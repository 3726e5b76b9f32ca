#include "batch/cases.h"

#include "batch/hash.h"
#include "batch/json_check.h"
#include "core/errors.h"

#include <set>

namespace rfeps::batch {

using nlohmann::json;

json Case::definition() const {
  json d = {{"format_version", kCaseFormatVersion},
          {"model", model.identity()},
          {"n_points", n_points},
          {"noise", noise},
          {"seed", seed},
          {"parameter_set", parameter_set},
          {"robustness", robustness},
          {"method", method.to_json()},
          {"config", config}};
  // Only when there is one: the hashes of area-uniform cases are those of before.
  if (!acquisition.empty()) d["acquisition"] = {{"name", acquisition}, {"spec", acquisition_spec}};
  return d;
}

std::string hash_definition(const json& definition) { return to_hex(fnv1a64(definition.dump())); }

std::string noise_label(double noise) { return "noise" + format_number(noise); }

std::vector<Case> expand_cases(const Manifest& manifest, const Experiment& x) {
  std::vector<Case> out;
  const std::vector<Variant> no_robustness{{"", json::object()}};
  const std::vector<Variant>& robustness = x.robustness.empty() ? no_robustness : x.robustness;
  const std::vector<AcquisitionVariant> no_acquisition{{"", json()}};
  const std::vector<AcquisitionVariant>& acquisitions = x.acquisition.empty() ? no_acquisition : x.acquisition;
  const json base = merge_patch({{"consolidation", json::object()}, {"reconstruction", json::object()}},
                                x.base_config);
  std::set<std::string> ids;
  for (std::size_t im = 0; im < manifest.models.size(); ++im)
    for (std::size_t in = 0; in < x.noise_levels.size(); ++in)
     for (std::size_t ia = 0; ia < acquisitions.size(); ++ia)
      for (std::size_t is = 0; is < x.seeds.size(); ++is)
        for (std::size_t ip = 0; ip < x.parameter_sets.size(); ++ip)
          for (std::size_t ir = 0; ir < robustness.size(); ++ir)
            for (std::size_t ik = 0; ik < x.methods.size(); ++ik) {
              Case c;
              c.dataset = manifest.name;
              c.experiment = x.name;
              c.model = manifest.models[im];
              c.n_points = x.n_points;
              c.noise = x.noise_levels[in];
              c.seed = x.seeds[is];
              c.parameter_set = x.parameter_sets[ip].name;
              c.robustness = robustness[ir].name;
              c.acquisition = acquisitions[ia].name;
              c.acquisition_spec = acquisitions[ia].spec;
              c.method = x.methods[ik];
              c.config = merge_patch(merge_patch(base, x.parameter_sets[ip].patch), robustness[ir].patch);
              c.config["evaluation"] = x.evaluation;
              c.render = x.render;
              c.order = {{"model", im},         {"noise", in},      {"seed", is},
                         {"parameter_set", ip}, {"robustness", ir}, {"method", ik}};
              if (!c.acquisition.empty()) c.order["acquisition"] = ia;
              c.id = c.model.name + "/" + noise_label(c.noise) + "/" + (c.acquisition.empty() ? "" : c.acquisition + "/") +
                     "seed" + std::to_string(c.seed) + "/" +
                     c.parameter_set + "/" + (c.robustness.empty() ? "" : c.robustness + "/") + c.method.id();
              if (!ids.insert(c.id).second)
                throw InvalidInputError(x.source + ": two cases get the same id '" + c.id + "'");
              c.hash = hash_definition(c.definition());
              out.push_back(std::move(c));
            }
  return out;
}

std::vector<Case> select_methods(const std::vector<Case>& cases, const std::vector<std::string>& methods) {
  std::vector<Case> out;
  std::set<std::string> used;
  for (const Case& c : cases)
    for (const std::string& m : methods)
      if (m == c.method.id() || m == c.method.consolidation) {
        out.push_back(c);
        used.insert(m);
        break;
      }
  for (const std::string& m : methods)
    if (!used.count(m))
      throw InvalidInputError("--methods: '" + m + "' selects no case of the experiment (give a method id such as " +
                              (cases.empty() ? std::string("rfeps+rpd") : cases.front().method.id()) +
                              " or a consolidation method)");
  return out;
}

}  // namespace rfeps::batch
