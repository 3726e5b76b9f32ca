// `rfeps eval --gt MESH [--mesh MESH] [--points CLOUD] [--features CURVES] --out JSON`
// Evaluates a reconstruction and/or a consolidated point set against a GT mesh with the
// conventions of METRICS.md, writes the JSON report (eval/REPORT_SCHEMA.md) atomically and
// prints a short summary. The GT feature curves (for OECD) come from --features, else from
// gt::load_ground_truth (an ABC .yml beside the mesh, else dihedral angles > --feature-angle).
#include "app/commands.h"
#include "core/errors.h"
#include "core/io.h"
#include "eval/metrics.h"
#include "eval/report.h"
#include "gt/features.h"

#include <iostream>
#include <memory>
#include <optional>

namespace rfeps::app {

Command add_eval_command(CLI::App& app) {
  struct Opts {
    std::string gt, mesh, points, features, out;
    std::string mode = "samples";
    std::string normalization = "unit_diagonal";
    eval::EvalParams params;
    double feature_angle = 30.0;
    bool ocd_unsquared = false, no_ceiling = false, no_health = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  eval::EvalParams& p = o->params;
  CLI::App* sub = app.add_subcommand(
      "eval", "Evaluate a reconstructed mesh (CD, F1, NC, ECD, EF1, mesh health) and/or a consolidated "
              "point set (OCD, OECD) against a ground-truth mesh; writes a JSON report");
  sub->add_option("--gt", o->gt, "Ground-truth mesh (.ply/.off/.obj/.stl)")->required();
  sub->add_option("--mesh", o->mesh, "Reconstructed mesh to evaluate");
  sub->add_option("--points", o->points, "Consolidated point set to evaluate (OCD, OECD)");
  sub->add_option("--features", o->features,
                  "GT feature curves as a polyline OBJ (for OECD; in the GT mesh's frame). Default: "
                  "the ABC .yml beside the GT mesh, else its dihedral edges");
  sub->add_option("--feature-angle", o->feature_angle,
                  "Dihedral angle (degrees from flat) above which a GT edge is a feature, when "
                  "the curves come from dihedral angles")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 179.999));
  sub->add_option("--out", o->out, "Output JSON report")->required();
  sub->add_option("--mode", o->mode, "Distance mode of CD/F1/NC: samples (published) or surface (exact)")
      ->capture_default_str()
      ->check(CLI::IsMember({"samples", "surface"}));
  sub->add_option("--normalization", o->normalization,
                  "Normalization fitted to the GT: unit_diagonal (published), unit_cube or none")
      ->capture_default_str()
      ->check(CLI::IsMember({"unit_diagonal", "unit_cube", "none"}));
  sub->add_option("--n", p.n_samples, "Samples per surface")->capture_default_str()->check(CLI::Range(std::size_t(1), std::size_t(1) << 31));
  sub->add_option("--seed", p.seed, "Base seed: GT samples seed, reconstruction seed+1, ceiling seed+2")
      ->capture_default_str();
  sub->add_option("--f1-threshold", p.f1_threshold, "F1 distance threshold (normalized length, strict <)")
      ->capture_default_str();
  sub->add_option("--edge-radius", p.edge_radius, "Edge-sample neighbourhood radius (normalized length)")
      ->capture_default_str();
  sub->add_option("--edge-dot", p.edge_max_abs_dot, "Edge-sample rule: |n_p . n_q| below this")
      ->capture_default_str();
  sub->add_option("--ef1-threshold", p.ef1_threshold, "EF1 distance threshold (normalized length, strict <)")
      ->capture_default_str();
  sub->add_option("--oecd-distance", p.oecd_feature_distance,
                  "OECD keeps points closer than this to the GT curves (normalized length)")
      ->capture_default_str();
  sub->add_option("--curve-spacing", p.curve_filter_spacing,
                  "Resampling of the GT curves for the k-d tree filter (does not change results)")
      ->capture_default_str();
  sub->add_flag("--ocd-unsquared", o->ocd_unsquared, "OCD/OECD average plain instead of squared distances");
  sub->add_flag("--no-ceiling", o->no_ceiling, "Skip the GT-vs-GT ceiling");
  sub->add_flag("--no-health", o->no_health, "Skip the mesh health figures");
  sub->add_flag("--self-intersections", p.health_params.self_intersections,
                "Count self-intersecting face pairs with CGAL (slow on large meshes)");
  sub->add_flag("-q,--quiet", o->quiet, "Do not print the summary");
  return {sub, [o] {
            eval::EvalParams params = o->params;
            params.mode = eval::parse_distance_mode(o->mode);
            params.normalization = parse_normalization(o->normalization);
            params.ocd_squared = !o->ocd_unsquared;
            params.ceiling = !o->no_ceiling;
            params.health = !o->no_health;
            params.validate();

            eval::ReportInputs info{o->gt, o->mesh, o->points, ""};
            TriangleMesh gt_mesh;
            FeatureCurves curves;  // needed for OECD only
            if (o->points.empty()) {
              gt_mesh = read_mesh(o->gt);
            } else if (!o->features.empty()) {
              gt_mesh = read_mesh(o->gt);
              curves = read_feature_curves(o->features);
              info.features_source = "file:" + o->features;
            } else {
              gt::GroundTruth g = gt::load_ground_truth(o->gt, o->feature_angle);
              gt_mesh = std::move(g.mesh);
              curves = std::move(g.features);
              info.features_source = g.feature_source;
            }
            std::optional<TriangleMesh> rec;
            if (!o->mesh.empty()) rec = read_mesh(o->mesh);
            std::optional<Points> pts;
            if (!o->points.empty()) pts = read_point_cloud(o->points).P;

            eval::EvalInputs in;
            in.gt = &gt_mesh;
            in.reconstruction = rec ? &*rec : nullptr;
            in.points = pts ? &*pts : nullptr;
            in.gt_features = o->points.empty() ? nullptr : &curves;
            const eval::EvalResult result = eval::evaluate(in, params);
            eval::write_report(o->out, result, info);
            if (!o->quiet) std::cout << eval::format_summary(result) << "report -> " << o->out << '\n';
          }};
}

}  // namespace rfeps::app
