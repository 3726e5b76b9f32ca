// `rfeps run --in CLOUD --out DIR [--config JSON]` and
// `rfeps run --shape NAME --n N --noise LEVEL --seed S --out DIR [--config JSON]`:
// consolidation (steps 1-5) + reconstruction (steps 6-7), and with a built-in shape (or --gt)
// the evaluation against its ground truth, all written into DIR.
#include "app/commands.h"
#include "app/gate.h"
#include "app/pipeline_run.h"
#include "config/pipeline_config.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io.h"
#include "eval/report.h"
#include "gt/features.h"
#include "gt/sampling.h"
#include "gt/shapes.h"
#include "render/preview.h"

#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace rfeps::app {

namespace {

std::string fmt(double v, int prec = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

void print_summary(const nlohmann::json& r, const std::string& dir) {
  std::cout << "rfeps run -> " << dir << '\n';
  const auto& t = r["times"];
  std::cout << "  times (s):";
  for (const char* k : {"t0", "t1", "t2", "t3", "t4", "t5", "spr", "rpd", "repair", "eval", "total"})
    if (t.contains(k)) std::cout << ' ' << k << '=' << fmt(t[k].get<double>());
  std::cout << '\n';
  if (r.contains("resources") && r["resources"].contains("peak_rss_bytes"))
    std::cout << "  peak memory: " << fmt(r["resources"]["peak_rss_bytes"].get<double>() / (1024.0 * 1024.0), 0) << " MiB\n";
  if (r.contains("consolidation") && r["consolidation"].contains("edge_points"))
    std::cout << "  consolidation: " << r["consolidation"]["input_points"] << " points, "
              << r["consolidation"]["edge_zone_points"] << " in the edge zone, "
              << r["consolidation"]["edge_points"] << " edge points added\n";
  if (r.contains("consolidation") && r["consolidation"].contains("resolution") &&
      r["consolidation"]["resolution"]["fraction"].get<double>() < 1)
    std::cout << "  working resolution: noise " << r["consolidation"]["resolution"]["noise_ratio"].get<double>()
              << " spacings, the steps ran on " << r["consolidation"]["resolution"]["kept"] << " of "
              << r["consolidation"]["input_points"] << " points (pipeline/resolution.h)\n";
  if (r.contains("consolidation") && r["consolidation"].value("outliers_removed", std::size_t(0)) > 0)
    std::cout << "  outliers removed before step 1: " << r["consolidation"]["outliers_removed"] << "\n";
  if (r.contains("reconstruction") && r["reconstruction"].contains("valid"))
    std::cout << "  mesh: " << (r["reconstruction"]["valid"].get<bool>() ? "closed 2-manifold, outward" : "NOT a valid closed 2-manifold")
              << ", " << r["reconstruction"]["feature_lines"] << " feature lines\n";
  if (r.contains("reconstruction") && r["reconstruction"].value("sheet_fallback", false))
    std::cout << "  sheet fallback: the oriented surface bridged "
              << fmt(100 * r["reconstruction"]["bridged_fraction"].get<double>(), 1)
              << "% of its area at a noise of " << fmt(r["reconstruction"]["noise_ratio"].get<double>(), 2)
              << " spacings (two sheets merged?); the output is the shell around the thickened sheet "
                 "(docs/method.md, \"the sheet fallback\")\n";
  // Bridged area (needs no ground truth): what the mesh spans where the input has no points.
  if (r.contains("coverage") && r["coverage"]["bridged_area_fraction"].is_number()) {
    const double b = r["coverage"]["bridged_area_fraction"].get<double>();
    std::cout << "  coverage: " << fmt(100 * b, 2) << "% of the mesh area is farther than " << kBridgedDistance
              << " spacings from every input point\n";
    if (b > kBridgedWarning)
      std::cerr << "rfeps: warning: " << fmt(100 * b, 1) << "% of the mesh spans regions without input points (unseen "
                << "sides or holes in the data, or a reconstruction that left the points); look at preview.png\n";
  }
  if (r.contains("metrics")) {
    const auto& m = r["metrics"];
    auto g = [&](const nlohmann::json& o, const char* k, double scale) {
      return o.contains(k) && o[k].is_number() ? fmt(o[k].get<double>() * scale) : std::string("-");
    };
    std::cout << "  metrics (unit-diagonal GT, " << r["settings"].value("n_samples", 0) << " samples, "
              << r["settings"].value("mode", std::string("samples")) << " mode): CD x1e4 " << g(m, "cd", 1e4)
              << ", F1 " << g(m, "f1", 1) << ", NC " << g(m, "nc", 1) << ", ECD x1e2 " << g(m, "ecd", 1e2)
              << ", EF1 " << g(m, "ef1", 1) << ", OCD x1e4 " << g(m, "ocd", 1e4) << ", OECD x1e4 " << g(m, "oecd", 1e4) << '\n';
    if (r.contains("ceiling")) {
      const auto& c = r["ceiling"];
      std::cout << "  ceiling (GT vs GT resampled): CD x1e4 " << g(c, "cd", 1e4) << ", F1 " << g(c, "f1", 1)
                << ", NC " << g(c, "nc", 1) << ", ECD x1e2 " << g(c, "ecd", 1e2) << ", EF1 " << g(c, "ef1", 1) << '\n';
    }
  }
  if (r.contains("gate") && r["gate"].contains("skipped")) {
    std::cout << "  failure gate: skipped (" << r["gate"]["skipped"].get<std::string>() << ")\n";
  } else if (r.contains("gate")) {
    const auto& gate = r["gate"];
    std::cout << "  failure gate: " << (gate["failed"].get<bool>() ? "FAIL" : "pass") << " (reference none+gd: CD x1e4 "
              << fmt(gate["reference"]["cd"].get<double>() * 1e4) << ", F1 " << fmt(gate["reference"]["f1"].get<double>())
              << ")";
    for (const auto& why : gate["reasons"]) std::cout << "\n    " << why.get<std::string>();
    std::cout << '\n';
  }
}

}  // namespace

Command add_run_command(CLI::App& app) {
  struct Opts {
    std::string in, out, config, shape, gt;
    std::size_t n = 50000;
    double noise = 0.0;
    std::uint64_t seed = 1;
    bool no_preview = false;
    std::string gate = "auto";
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "run", "Consolidate + reconstruct end to end (and evaluate against a ground truth when there is one)");
  auto* in_opt = sub->add_option("--in", o->in, "Input point cloud (.ply/.xyz/.xyzn/.pwn)");
  auto* shape_opt = sub->add_option("--shape", o->shape, "Start from a built-in model instead (see `rfeps shapes --list`)");
  in_opt->excludes(shape_opt);
  sub->add_option("--gt", o->gt, "Ground-truth mesh for the evaluation of an --in cloud")->excludes(shape_opt);
  sub->add_option("--n", o->n, "With --shape: number of samples")->capture_default_str()->check(CLI::Range(std::size_t(10), std::size_t(1) << 31));
  sub->add_option("--noise", o->noise, "With --shape: Gaussian noise sigma as a fraction of the bbox diagonal")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--seed", o->seed, "With --shape: sampling and noise seed")->capture_default_str();
  sub->add_option("--config", o->config, "Pipeline config JSON (configs/paper_defaults.json has every key)");
  sub->add_option("--out", o->out, "Output folder")->required();
  sub->add_option("--gate", o->gate,
                  "With a ground truth: the failure gate's none+gd reference (greedy Delaunay on the raw points, "
                  "minutes on a million noisy points): auto = up to " + std::to_string(kGateAutoPoints) +
                  " input points, on, off")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "on", "off"}));
  sub->add_flag("--no-preview", o->no_preview,
                "Do not write preview.png (input, consolidated points, mesh with feature lines, error map)");
  return {sub, [o] {
            namespace fs = std::filesystem;
            if (o->in.empty() && o->shape.empty()) throw InvalidInputError("run: give --in CLOUD or --shape NAME");
            const config::PipelineConfig cfg = o->config.empty() ? config::PipelineConfig{} : config::read_pipeline_config(o->config);
            std::error_code ec;
            const bool existed = fs::exists(o->out, ec);
            fs::create_directories(o->out, ec);
            if (ec) throw IoError(o->out + ": cannot create folder: " + ec.message());
            // A failed run leaves no partial output: the files it writes (report.json last) are
            // removed again, and the folder too when this run created it.
            try {
              PointCloud input;
              TriangleMesh gt_mesh;
              FeatureCurves gt_features;
              GroundTruthRef gt;
              nlohmann::json source;
              if (!o->shape.empty()) {
                gt::ShapeModel m = gt::make_shape(o->shape);
                gt_mesh = std::move(m.mesh);
                gt_features = std::move(m.features);
                gt::SurfaceSamples s = gt::sample_surface(gt_mesh, o->n, o->seed);
                const double sigma = gt::noise_sigma(o->noise, gt_mesh.V);
                if (sigma > 0) gt::add_gaussian_noise(s.P, sigma, o->seed ^ 0x6e6f697365ULL);  // as `rfeps sample`
                input.P = std::move(s.P);
                input.N = std::move(s.N);
                write_mesh((fs::path(o->out) / "gt.ply").string(), gt_mesh);
                write_feature_curves((fs::path(o->out) / "gt_features.obj").string(), gt_features);
                gt = {&gt_mesh, &gt_features, (fs::path(o->out) / "gt.ply").string(), "builtin"};
                source = {{"shape", o->shape}, {"n", o->n}, {"noise_level", o->noise}, {"noise_sigma", sigma}, {"seed", o->seed}};
              } else {
                input = read_point_cloud(o->in);
                source = {{"file", o->in}, {"points", input.size()}};
                if (!o->gt.empty()) {
                  gt::GroundTruth g = gt::load_ground_truth(o->gt);
                  gt_mesh = std::move(g.mesh);
                  gt_features = std::move(g.features);
                  gt = {&gt_mesh, &gt_features, o->gt, g.feature_source};
                }
              }
              write_point_cloud((fs::path(o->out) / "input.ply").string(), input);
              // The failure gate's reference first (app/gate.h says why).
              const bool gate_on = gt.mesh && (o->gate == "on" || (o->gate == "auto" && input.P.rows() <= kGateAutoPoints));
              const nlohmann::json reference = gate_on ? gate_reference(input, cfg, gt) : nlohmann::json();
              nlohmann::json report;
              try {
                report = run_pipeline(input, cfg, gt.mesh ? &gt : nullptr, o->out);
              } catch (const InvalidInputError& e) {  // name the input the data error is about
                throw InvalidInputError((o->in.empty() ? "--shape " + o->shape : o->in) + ": " + e.what());
              }
              if (gate_on && report.contains("metrics") && report["metrics"].contains("cd"))
                report["gate"] = gate_verdict(report, reference);
              else if (gt.mesh)
                report["gate"] = {{"skipped", o->gate == "off" ? std::string("--gate off")
                                                               : std::to_string(input.P.rows()) + " input points > " +
                                                                     std::to_string(kGateAutoPoints) + "; --gate on computes it"}};
              report["input"] = source;
              {
                // The whole process's peak resident set (issue 24's memory target; Linux: KiB).
                struct rusage ru {};
                if (getrusage(RUSAGE_SELF, &ru) == 0)
                  report["resources"] = {{"peak_rss_bytes", static_cast<std::uint64_t>(ru.ru_maxrss) * 1024u}};
              }
              report["config"] = config::pipeline_config_to_json(cfg);
              if (!o->no_preview) render::write_preview(o->out, input, gt.mesh ? &gt_mesh : nullptr);
              write_text_atomic((fs::path(o->out) / "report.json").string(), report.dump(2) + "\n");
              print_summary(report, o->out);
            } catch (...) {
              for (const char* f : {"report.json", "gt.ply", "gt_features.obj", "input.ply", "consolidated.ply",
                                    "mesh.ply", "feature_lines.obj", "preview.png"})
                fs::remove(fs::path(o->out) / f, ec);
              if (!existed) fs::remove(o->out, ec);  // only when empty
              throw;
            }
          }};
}

}  // namespace rfeps::app
