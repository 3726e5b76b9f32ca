#include "app/batch_executor.h"

#include "core/errors.h"
#include "core/io.h"
#include "core/stopwatch.h"
#include "gt/features.h"
#include "gt/sampling.h"
#include "gt/shapes.h"

#include <filesystem>

namespace rfeps::app {

namespace fs = std::filesystem;
using nlohmann::json;

void check_builtin_shape(const std::string& name) { (void)gt::make_shape(name); }

CaseInput prepare_case_input(const batch::Case& c, const std::string& case_dir) {
  const Stopwatch sw;
  CaseInput in;
  using Kind = batch::ModelSpec::Kind;
  if (c.model.kind == Kind::Cloud) {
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
    gt::SurfaceSamples s = gt::sample_surface(in.gt_mesh, c.n_points, sample_seed(c.seed));
    in.noise_sigma = gt::noise_sigma(c.noise, in.gt_mesh.V);
    if (in.noise_sigma > 0) gt::add_gaussian_noise(s.P, in.noise_sigma, noise_seed(c.seed));
    in.cloud.P = std::move(s.P);
    in.cloud.N = std::move(s.N);
  }
  write_point_cloud((fs::path(case_dir) / "input.ply").string(), in.cloud);
  in.seconds = sw.seconds();
  return in;
}

json execute_case(const batch::Case& c, const std::string& case_dir) {
  const CaseInput in = prepare_case_input(c, case_dir);
  json r;
  r["input"] = {{"file", "input.ply"},
                {"points", in.cloud.size()},
                {"noise_level", c.noise},
                {"noise_sigma", in.noise_sigma},
                {"normals", in.cloud.has_normals()}};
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
  // WIRE (lead): with the pipeline config c.config ("consolidation", "reconstruction") and the
  // method names c.method.consolidation ("rfeps" | "none") / c.method.reconstruction
  // ("rpd" | "rvd" | "spr"):
  //   consolidated = consolidate(in.cloud, params)    -> consolidated.ply, times.consolidation_s
  //   mesh, lines  = reconstruct(consolidated, params) -> mesh.ply, feature_lines.obj, times.reconstruction_s
  //   report       = evaluate(in.gt_mesh, in.gt_features, mesh, consolidated, c.config["evaluation"])
  //   r.merge_patch({metrics, ceiling, settings, mesh_health}) (only when in.has_ground_truth)
  // then append the stage names to r["stages"] and bump kExecutorVersion.
  return r;
}

batch::Executor make_case_executor() { return {kExecutorVersion, execute_case}; }

}  // namespace rfeps::app
