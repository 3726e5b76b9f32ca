#include "app/pipeline_run.h"

#include "baselines/external.h"
#include "baselines/normals.h"
#include "baselines/registry.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/knn.h"
#include "core/spacing.h"
#include "core/stopwatch.h"
#include "eval/report.h"
#include "eval/stage_figures.h"
#include "pipeline/base_surface.h"
#include "pipeline/consolidate.h"
#include "pipeline/reconstruct.h"

#include <Eigen/Geometry>
#include <omp.h>
#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

namespace rfeps::app {

using nlohmann::json;

namespace {

/// Normals for methods that need them and inputs without: PCA + consistent orientation, as the
/// paper does for the methods it compares against.
void ensure_normals(PointCloud& cloud, json& times) {
  if (cloud.has_normals()) return;
  const baselines::NormalResult n = baselines::estimate_oriented_normals(cloud.P);
  cloud.N = n.N;
  times["normals"] = n.seconds;
}

}  // namespace

json orientation_stats(const pipeline::ConsolidationResult& r) {
  json o = {{"patches", r.orientation_patches}, {"parity", nullptr}};
  if (r.parity.ran)
    o["parity"] = {{"decided_fraction", r.parity.decided_fraction},
                   {"flipped_patches", r.parity.flipped_patches},
                   {"flipped_points", r.parity.flipped_points},
                   {"mixed_patches", r.parity.mixed_patches},
                   {"thin_points", r.parity.thin_points},
                   {"thin_flipped", r.parity.thin_flipped}};
  return o;
}

void add_resolution_stats(const pipeline::ConsolidationResult& r, json& out) {
  out["working_points"] = r.kept_rows.empty() ? r.input_points : r.kept_rows.size();
  if (r.resolution_noise_ratio >= 0)
    out["resolution"] = {{"noise_ratio", r.resolution_noise_ratio}, {"noise_sigma", r.resolution_noise_sigma},
                         {"fraction", r.resolution_fraction}, {"kept", r.resolution_kept}};
}

void add_outlier_stats(const pipeline::ConsolidationResult& r, json& out) {
  if (r.outlier_threshold < 0) return;  // the removal was off
  out["outlier_threshold"] = r.outlier_threshold;
  out["outlier_plane_test"] = r.outlier_plane_test;
  out["outlier_plane_flagged"] = r.outlier_plane_flagged;
}

double consolidation_noise_ratio(const json& info) {
  const auto number = [&](const char* k) {
    return info.is_object() && info.contains(k) && info[k].is_number() ? info[k].get<double>() : -1.0;
  };
  const double sigma = number("noise_sigma"), delta = number("delta");
  return sigma >= 0 && delta > 0 ? sigma / delta : -1.0;
}

json bridged_area(const TriangleMesh& mesh, const Points& input) {
  json out = {{"bridged_area_fraction", nullptr}, {"distance_delta", kBridgedDistance}};
  if (mesh.F.rows() == 0 || input.rows() < 7) return out;
  const KdTree tree(input);
  // The mean spacing over at most kBridgedSpacingQueries evenly strided points (all of them up to
  // that count): on a 10M-point scan the full mean took longer than the whole pipeline.
  const double delta = average_spacing(tree, 6, kBridgedSpacingQueries);
  out["bridged_area_fraction"] = pipeline::bridged_area_fraction(mesh, tree, kBridgedDistance * delta);
  out["delta"] = delta;
  return out;
}

namespace {

// The method's parameters from the config (baselines/external.h), {config_dir} from the config.
baselines::ExternalMethod external_method(const json& params, baselines::ExternalRole role, const config::PipelineConfig& cfg,
                                          const char* key) {
  const std::string dir = cfg.config_dir.empty() ? std::filesystem::current_path().string() : cfg.config_dir;
  return baselines::parse_external_method(params, role, dir, std::string("methods.") + key);
}

// A temporary folder for an external consolidation run outside a case folder; removed on exit.
struct ScratchDir {
  std::string path;
  ScratchDir() {
    char tmpl[] = "/tmp/rfeps-external-XXXXXX";
    if (!::mkdtemp(tmpl)) throw IoError(std::string("mkdtemp: ") + std::strerror(errno));
    path = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

ConsolidationStage run_consolidation(const PointCloud& input, const config::PipelineConfig& cfg,
                                     const std::string& work_dir) {
  ConsolidationStage st;
  st.times = json::object();
  const std::string& cm = cfg.consolidation_method;
  if (cm == "rfeps") {
    pipeline::ConsolidationResult r = pipeline::consolidate(input, cfg.consolidation);
    st.cloud = std::move(r.cloud);
    st.step1_P = std::move(r.step1_points);
    st.step1_N = std::move(r.step1_normals);
    st.times = {{"t0", r.times.t0}, {"t1", r.times.t1}, {"t2", r.times.t2}, {"t3", r.times.t3},
                {"t4", r.times.t4}, {"t5", r.times.t5}, {"consolidation", r.times.total()}};
    st.info = {{"input_points", r.input_points}, {"edge_zone_points", r.edge_zone_points},
               {"thin_rejected", r.thin_rejected}, {"edge_points", r.edge_points},
               {"delta", r.delta}, {"radius", r.radius}, {"components", r.components}};
    if (r.noise_sigma >= 0) st.info["noise_sigma"] = r.noise_sigma;
    if (r.outlier_threshold >= 0) st.info["outliers_removed"] = r.outliers_removed;
    add_outlier_stats(r, st.info);
    add_resolution_stats(r, st.info);
    if (cfg.consolidation.denoise.orientation == pipeline::NormalOrientation::Patches)
      st.info["orientation"] = orientation_stats(r);
    if (cfg.consolidation.denoise.max_offset_noise > 0) st.info["offsets_capped"] = r.offsets_capped;
    if (cfg.consolidation.edge_points.fill_gap_length > 0) st.info["edge_points_filled"] = r.edge_points_filled;
  } else {
    // The paper gives every method the same information: positions only. Input normals (the
    // exact sample normals of synthetic runs) are dropped; methods that need normals get PCA +
    // consistent orientation (ensure_normals below), as the paper does for its comparisons.
    PointCloud in;
    in.P = input.P;
    const Stopwatch sw;
    if (cm == "none") {
      st.cloud = std::move(in);
    } else if (cm == "external") {
      const baselines::ExternalMethod m =
          external_method(cfg.consolidation_method_params, baselines::ExternalRole::Consolidation, cfg, "consolidation_params");
      if (m.needs_normals) ensure_normals(in, st.times);
      std::unique_ptr<ScratchDir> scratch;
      if (work_dir.empty()) scratch = std::make_unique<ScratchDir>();
      baselines::ExternalRecord rec;
      st.cloud = baselines::run_external_consolidation(m, in, scratch ? scratch->path : work_dir, omp_get_max_threads(), rec);
      st.info["external"] = rec.json;
    } else {
      const baselines::MethodRegistry registry = baselines::MethodRegistry::with_baselines();
      st.cloud = registry.consolidation(cm, cfg.consolidation_method_params, "methods.consolidation")(in).cloud;
    }
    st.times["consolidation"] = sw.seconds();
    st.info["input_points"] = input.size();
    st.info["output_points"] = st.cloud.size();
  }
  ensure_normals(st.cloud, st.times);
  return st;
}

json run_pipeline(const PointCloud& input, const config::PipelineConfig& cfg, const GroundTruthRef* gt,
                  const std::string& out_dir, const ConsolidationStage* precomputed) {
  namespace fs = std::filesystem;
  const Stopwatch total;
  json out;
  // An external half is named by its `name` parameter (as in the batch's case ids).
  const auto shown = [](const std::string& method, const json& params) {
    return method == "external" && params.is_object() && params.contains("name") && params["name"].is_string()
               ? params["name"].get<std::string>()
               : method;
  };
  out["methods"] = {{"consolidation", shown(cfg.consolidation_method, cfg.consolidation_method_params)},
                    {"reconstruction", shown(cfg.reconstruction_method, cfg.reconstruction_method_params)}};
  const baselines::MethodRegistry registry = baselines::MethodRegistry::with_baselines();

  // --- consolidation (or the stage computed for another case of the same input and config)
  ConsolidationStage own;
  if (!precomputed) own = run_consolidation(input, cfg, out_dir);
  const ConsolidationStage& stage = precomputed ? *precomputed : own;
  const PointCloud& consolidated = stage.cloud;
  out["times"] = stage.times;
  out["consolidation"] = stage.info;
  write_point_cloud((fs::path(out_dir) / "consolidated.ply").string(), consolidated);

  // --- reconstruction
  TriangleMesh mesh, base_mesh;
  const std::string& rm = cfg.reconstruction_method;
  if (rm == "rpd" || rm == "rvd") {
    pipeline::ReconstructionParams rp = cfg.reconstruction;
    if (rm == "rvd") rp.power.edge_weight = rp.power.other_weight = 0;  // the paper's RVD ablation
    // The sheet fallback needs the noise of the points' source: the consolidation's estimate.
    if (rp.sheet_fallback.noise_ratio < 0) rp.sheet_fallback.noise_ratio = consolidation_noise_ratio(stage.info);
    pipeline::ReconstructionResult r = pipeline::reconstruct(consolidated, rp);
    mesh = std::move(r.mesh);
    if (gt && gt->mesh) base_mesh = std::move(r.base_mesh);
    write_feature_curves((fs::path(out_dir) / "feature_lines.obj").string(), r.features);
    out["times"].update({{"spr", r.spr_seconds}, {"rpd", r.rpd_seconds}, {"repair", r.repair_seconds},
                         {"feature_lines", r.feature_seconds}, {"reconstruction", r.total_seconds}});
    out["reconstruction"] = {{"valid", r.valid}, {"faces_changed_by_repair", r.repair.changes()},
                             {"holes_unfilled", r.repair.holes_unfilled},
                             {"holes_ear_clipped", r.repair.holes_ear_clipped}, {"feature_lines", r.features.size()},
                             {"delta", r.delta}, {"base_depth", r.base_stats.depth}, {"thin_moved", r.base_stats.thin_moved},
                             {"bridged_fraction", r.bridged_fraction},
                             {"noise_ratio", rp.sheet_fallback.noise_ratio},
                             {"sheet_fallback", r.sheet_fallback},
                             {"fallback_bridged_fraction", r.fallback_bridged_fraction}};
  } else if (rm == "spr") {
    const double delta = cfg.reconstruction.resolved_delta(consolidated.P);  // as pipeline::reconstruct
    pipeline::BaseSurfaceResult b = pipeline::base_surface(consolidated, cfg.reconstruction.base, delta);
    mesh = std::move(b.mesh);
    if (gt && gt->mesh) base_mesh = mesh;
    out["times"].update({{"spr", b.seconds}, {"reconstruction", b.seconds}});
    out["reconstruction"] = {{"removed_components", b.removed_components}, {"delta", delta}, {"base_depth", b.depth}, {"thin_moved", b.thin_moved}};
  } else if (rm == "external") {
    const baselines::ExternalMethod m =
        external_method(cfg.reconstruction_method_params, baselines::ExternalRole::Reconstruction, cfg, "reconstruction_params");
    baselines::ExternalRecord rec;
    mesh = baselines::run_external_reconstruction(m, consolidated, out_dir, omp_get_max_threads(), rec);
    out["times"]["reconstruction"] = rec.json["seconds"];
    out["reconstruction"] = {{"external", rec.json}};
  } else {
    const baselines::ReconstructionOutput o =
        registry.reconstruction(rm, cfg.reconstruction_method_params, "methods.reconstruction")(consolidated);
    mesh = o.mesh;
    out["times"]["reconstruction"] = o.seconds;
  }
  write_mesh((fs::path(out_dir) / "mesh.ply").string(), mesh);
  // How much of the surface is bridged (issue 23): scans from a few views, holes and uneven density
  // leave parts without points that a closed output must span. No ground truth needed.
  out["coverage"] = bridged_area(mesh, input.P);

  // --- evaluation against the ground truth
  if (gt && gt->mesh) {
    const Stopwatch sw;
    eval::EvalInputs ei;
    ei.gt = gt->mesh;
    ei.reconstruction = &mesh;
    ei.points = &consolidated.P;
    ei.gt_features = gt->features;
    const eval::EvalResult er = eval::evaluate(ei, cfg.evaluation);
    eval::ReportInputs ri;
    ri.gt = gt->mesh_file;
    ri.mesh = (fs::path(out_dir) / "mesh.ply").string();
    ri.points = (fs::path(out_dir) / "consolidated.ply").string();
    ri.features_source = gt->feature_source;
    const json rep = json::parse(eval::report_json(er, ri));
    for (const char* k : {"schema_version", "metrics", "ceiling", "settings", "mesh_health", "ground_truth_topology", "flags",
                          "edge_samples"})
      if (rep.contains(k)) out[k] = rep[k];
    out["times"]["eval"] = sw.seconds();
    // How far each stage is from the ground truth (eval/stage_figures.h).
    const Stopwatch sw2;
    const eval::StageFigures sf(*gt->mesh);
    json stages = {{"input", sf.points(input.P, input.has_normals() ? &input.N : nullptr)}};
    // The input points that reached step 1 (all but the outliers removed before it).
    const Eigen::Index n_in = stage.info.contains("working_points")
                                  ? static_cast<Eigen::Index>(stage.info["working_points"].get<std::size_t>())
                                  : input.P.rows() - static_cast<Eigen::Index>(stage.info.value("outliers_removed", std::size_t(0)));
    if (stage.step1_P.rows() == n_in) stages["step1"] = sf.points(stage.step1_P, &stage.step1_N);
    if (consolidated.has_normals()) {
      // rfeps: the input points (labels 0, 1) and the generated edge points (label 2) apart.
      const Eigen::Index n_c = consolidated.has_labels() && consolidated.P.rows() >= n_in ? n_in : consolidated.P.rows();
      const Points P0 = consolidated.P.topRows(n_c), N0 = consolidated.N.topRows(n_c);
      stages["consolidated"] = sf.points(P0, &N0);
      if (consolidated.P.rows() > n_c) {
        const Points P1 = consolidated.P.bottomRows(consolidated.P.rows() - n_c);
        const Points N1 = consolidated.N.bottomRows(consolidated.P.rows() - n_c);
        stages["edge_points"] = sf.points(P1, &N1);
      }
    }
    if (base_mesh.F.rows() > 0) stages["base_surface"] = sf.surface(base_mesh);
    stages["units"] = "GT unit-diagonal frame; msd = mean squared distance (OCD), flipped = n . n_face < -0.5";
    out["stage_figures"] = stages;
    out["times"]["stage_figures"] = sw2.seconds();
  }
  out["times"]["total"] = total.seconds();
  return out;
}

}  // namespace rfeps::app
