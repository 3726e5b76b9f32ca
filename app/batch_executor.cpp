#include "app/batch_executor.h"

#include "acquisition/acquisition.h"
#include "app/pipeline_run.h"
#include "config/pipeline_config.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/stopwatch.h"
#include "gt/features.h"
#include "gt/sampling.h"
#include "gt/shapes.h"
#include "render/preview.h"

#include <filesystem>
#include <map>

namespace rfeps::app {

namespace fs = std::filesystem;
using nlohmann::json;

void check_builtin_shape(const std::string& name) { (void)gt::make_shape(name); }

CaseInput prepare_case_input(const batch::Case& c, const std::string& case_dir) {
  const Stopwatch sw;
  CaseInput in;
  using Kind = batch::ModelSpec::Kind;
  if (c.model.kind == Kind::Cloud) {
    if (!c.acquisition.empty())
      throw InvalidInputError("case " + c.id + ": acquisition '" + c.acquisition + "' needs a ground-truth mesh or shape, model '" +
                              c.model.name + "' is a raw cloud");
    in.cloud = read_point_cloud(c.model.path);
    in.feature_source = "none";
    in.noise_sigma = gt::noise_sigma(c.noise, in.cloud.P);
    if (in.noise_sigma > 0) gt::add_gaussian_noise(in.cloud.P, in.noise_sigma, noise_seed(c.seed));
  } else {
    in.has_ground_truth = true;
    if (c.model.kind == Kind::Shape) {
      gt::ShapeModel m = gt::make_shape(c.model.shape);
      in.gt_mesh = std::move(m.mesh);
      in.gt_features = std::move(m.features);
      in.feature_source = "builtin";
    } else if (!c.model.features.empty()) {
      in.gt_mesh = read_mesh(c.model.path);
      in.gt_features = gt::read_abc_features(c.model.features, in.gt_mesh);
      in.feature_source = "abc_yml:" + c.model.features;
    } else {
      gt::GroundTruth g = gt::load_ground_truth(c.model.path);
      in.gt_mesh = std::move(g.mesh);
      in.gt_features = std::move(g.features);
      in.feature_source = g.feature_source;
    }
    if (!c.acquisition.empty()) {
      // Issue 23: a virtual scan, outliers, uneven density or holes instead of area-uniform
      // samples; the experiment's Gaussian noise is added on top.
      const acquisition::AcquisitionSpec spec =
          acquisition::parse_acquisition(c.acquisition_spec, "case " + c.id + ": acquisition");
      acquisition::AcquiredCloud a = acquisition::acquire(in.gt_mesh, c.n_points, spec, sample_seed(c.seed));
      in.cloud = std::move(a.cloud);
      in.acquisition = {{"name", c.acquisition}, {"spec", c.acquisition_spec}, {"stats", a.stats}};
    } else {
      gt::SurfaceSamples s = gt::sample_surface(in.gt_mesh, c.n_points, sample_seed(c.seed));
      in.cloud.P = std::move(s.P);
      in.cloud.N = std::move(s.N);
    }
    in.noise_sigma = gt::noise_sigma(c.noise, in.gt_mesh.V);
    if (in.noise_sigma > 0) gt::add_gaussian_noise(in.cloud.P, in.noise_sigma, noise_seed(c.seed));
  }
  write_point_cloud((fs::path(case_dir) / "input.ply").string(), in.cloud);
  in.seconds = sw.seconds();
  return in;
}

std::string consolidation_key(const batch::Case& c) {
  const json consolidation_section =
      c.config.is_object() && c.config.contains("consolidation") ? c.config["consolidation"] : json::object();
  json def = {{"kind", "consolidation"},
                    {"format_version", batch::kCaseFormatVersion},
                    {"model", c.model.identity()},
                    {"n_points", c.n_points},
                    {"noise", c.noise},
                    {"seed", c.seed},
                    {"method", c.method.consolidation},
                    {"config", consolidation_section}};
  // The input itself: an acquisition variant (issue 23) changes the points.
  if (!c.acquisition.empty()) def["acquisition"] = {{"name", c.acquisition}, {"spec", c.acquisition_spec}};
  if (!c.method.external_consolidation()) return batch::hash_definition(def);
  json ext = def;  // an external consolidation is its program: its parameters and files
  ext["external"] = {{"params", c.method.consolidation_external}, {"files", c.method.external_files}};
  return batch::hash_definition(ext);
}

json execute_case(const batch::Case& c, const std::string& case_dir, ConsolidationMemo* memo) {
  const CaseInput in = prepare_case_input(c, case_dir);
  json r;
  r["input"] = {{"file", "input.ply"},
                {"points", in.cloud.size()},
                {"noise_level", c.noise},
                {"noise_sigma", in.noise_sigma},
                {"normals", in.cloud.has_normals()}};
  if (!in.acquisition.is_null()) r["input"]["acquisition"] = in.acquisition;
  r["ground_truth"] = {{"available", in.has_ground_truth}, {"feature_source", in.feature_source}};
  if (in.has_ground_truth) {
    r["ground_truth"]["vertices"] = in.gt_mesh.V.rows();
    r["ground_truth"]["faces"] = in.gt_mesh.F.rows();
    r["ground_truth"]["feature_curves"] = in.gt_features.size();
    r["ground_truth"]["feature_length"] = in.gt_features.total_length();
  }
  r["seeds"] = {{"sample", sample_seed(c.seed)}, {"noise", noise_seed(c.seed)}};
  r["times"] = {{"input_s", in.seconds}};
  r["stages"] = json::array({"input"});
  // The pipeline and the evaluation: the case's resolved config (sections consolidation,
  // reconstruction, evaluation) plus its methods.
  nlohmann::json cfg_json = c.config.is_object() ? c.config : json::object();
  cfg_json["methods"] = {{"consolidation", c.method.external_consolidation() ? "external" : c.method.consolidation},
                         {"reconstruction", c.method.external_reconstruction() ? "external" : c.method.reconstruction}};
  if (c.method.external_consolidation()) cfg_json["methods"]["consolidation_params"] = c.method.consolidation_external;
  if (c.method.external_reconstruction()) cfg_json["methods"]["reconstruction_params"] = c.method.reconstruction_external;
  config::PipelineConfig cfg = config::pipeline_config_from_json(cfg_json, "case " + c.id);
  cfg.config_dir = c.method.config_dir;
  GroundTruthRef gt{&in.gt_mesh, &in.gt_features, "", in.feature_source};
  if (c.model.kind == batch::ModelSpec::Kind::Mesh) gt.mesh_file = c.model.path;
  json p;
  if (memo) {
    const std::string key = consolidation_key(c);
    const ConsolidationMemo::Entry e =
        memo->get(key, [&] { return SharedConsolidation{run_consolidation(in.cloud, cfg, case_dir), c.id}; });
    p = run_pipeline(in.cloud, cfg, in.has_ground_truth ? &gt : nullptr, case_dir, &e.value->stage);
    p["consolidation_reuse"] = {{"key", key}, {"reused", !e.computed}, {"computed_in", e.value->computed_in}};
  } else {
    p = run_pipeline(in.cloud, cfg, in.has_ground_truth ? &gt : nullptr, case_dir);
  }
  p["times"]["input_s"] = in.seconds;
  r.merge_patch(p);
  if (c.render) {
    // A picture that cannot be drawn does not fail the case: its figures stand; the reason is kept.
    try {
      render::write_preview(case_dir, in.cloud, in.has_ground_truth ? &in.gt_mesh : nullptr);
      r["preview"] = "preview.png";
    } catch (const std::exception& e) {
      r["preview_error"] = e.what();
    }
  }
  r["stages"] = json::array({"input", "consolidation", "reconstruction"});
  if (in.has_ground_truth) r["stages"].push_back("evaluation");
  return r;
}

std::string case_executor_version(const batch::Case& c) {
  std::string v = kExecutorVersion;
  if (c.method.consolidation == "rfeps") v += std::string("/") + kRfepsConsolidationVersion;
  if (c.method.reconstruction == "rpd" || c.method.reconstruction == "rvd") v += std::string("/") + kDualRepairVersion;
  return v;
}

batch::CaseCost estimate_case_cost(const batch::Case& c) {
  double points = static_cast<double>(c.n_points);
  if (c.model.kind == batch::ModelSpec::Kind::Cloud) {
    std::error_code ec;
    const auto bytes = fs::file_size(c.model.path, ec);
    points = ec ? points : static_cast<double>(bytes) / 24.0;
  }
  const double scale = points / 50000.0;
  const auto per_50k = [](const std::string& name, const std::map<std::string, double>& table, double other) {
    const auto it = table.find(name);
    return it == table.end() ? other : it->second;
  };
  static const std::map<std::string, double> consolidation = {{"rfeps", 4.6}, {"rimls", 3.9}, {"ear", 34.0}, {"none", 0.1}};
  static const std::map<std::string, double> reconstruction = {
      {"rpd", 8.2}, {"gd", 7.0}, {"rimls", 7.6}, {"spr", 3.5}, {"rvd", 3.5}};
  return {scale * per_50k(c.method.consolidation, consolidation, 10.0),
          scale * per_50k(c.method.reconstruction, reconstruction, 10.0)};
}

batch::Executor make_case_executor(std::shared_ptr<ConsolidationMemo> memo) {
  if (!memo) memo = std::make_shared<ConsolidationMemo>();
  batch::Executor ex;
  ex.version = kExecutorVersion;
  ex.case_version = case_executor_version;
  ex.run = [memo](const batch::Case& c, const std::string& dir) { return execute_case(c, dir, memo.get()); };
  ex.group_key = consolidation_key;
  ex.cost = estimate_case_cost;
  return ex;
}

}  // namespace rfeps::app
