// `rfeps batch --manifest JSON --config JSON --out DIR [--jobs N] [--shard I/N] [--methods LIST] [--retry-failed]`
#include "app/batch_executor.h"
#include "app/commands.h"
#include "batch/cases.h"
#include "batch/experiment.h"
#include "batch/manifest.h"
#include "batch/runner.h"
#include "core/atomic_file.h"
#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <unistd.h>

namespace rfeps::app {

namespace {

std::string hms(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "--:--:--";
  const long t = std::lround(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

/// A one-line progress bar on stderr, redrawn in place.
void draw_bar(const batch::Progress& p) {
  constexpr int kWidth = 30;
  const double frac = p.total ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar += std::string(static_cast<std::size_t>(kWidth - filled), '-');
  std::fprintf(stderr, "\r[%s] %zu/%zu done, %zu failed, %zu reused | elapsed %s | ETA %s ", bar.c_str(), p.done,
               p.total, p.failed, p.skipped, hms(p.elapsed_s).c_str(), hms(p.eta_s).c_str());
  if (p.done == p.total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace

Command add_batch_command(CLI::App& app) {
  struct Opts {
    std::string manifest, config, out, shard = "0/1";
    std::vector<std::string> methods;
    std::size_t jobs = 1;
    int omp_threads = 0;
    bool retry_failed = false, dry_run = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "batch", "Run an experiment over a dataset: every model x noise level x seed x parameter set x method");
  sub->add_option("--manifest", o->manifest, "Dataset manifest JSON (configs/datasets/, see configs/README.md)")
      ->required();
  sub->add_option("--config", o->config, "Experiment config JSON (configs/experiments/)")->required();
  sub->add_option("--out", o->out, "Output folder: one sub-folder with case.json per case")->required();
  sub->add_option("--jobs", o->jobs, "Cases run at once; each gets max(1, cores / jobs) OpenMP threads")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t(1), std::size_t(1024)));
  sub->add_option("--omp-threads", o->omp_threads, "OpenMP threads per case (0 = max(1, cores / jobs))")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  sub->add_option("--shard", o->shard,
                  "Run slice I of N (0-based): the N slices partition the cases, keep the cases of one "
                  "consolidation together and are balanced by estimated cost (batch/runner.h, shard_indices)")
      ->capture_default_str();
  sub->add_option("--methods", o->methods,
                  "Run only these methods: ids such as rfeps+rpd, or consolidation methods such as rfeps "
                  "(comma-separated; case ids and hashes unchanged)")
      ->delimiter(',');
  sub->add_flag("--retry-failed", o->retry_failed, "Rerun cases whose case.json says failed");
  sub->add_flag("--dry-run", o->dry_run, "List the cases of the shard (id and hash) without running them");
  return {sub, [o] {
            const batch::Manifest manifest = batch::load_manifest(o->manifest, check_builtin_shape);
            const batch::Experiment experiment = batch::load_experiment(o->config);
            std::vector<batch::Case> cases = batch::expand_cases(manifest, experiment);
            if (!o->methods.empty()) cases = batch::select_methods(cases, o->methods);
            batch::RunOptions opt;
            opt.jobs = o->jobs;
            opt.shard = batch::parse_shard(o->shard);
            opt.retry_failed = o->retry_failed;
            opt.omp_threads = o->omp_threads;
            const batch::Executor executor = make_case_executor();
            if (o->dry_run) {
              for (std::size_t k : batch::shard_indices(cases, opt.shard, executor.group_key, executor.cost))
                std::cout << cases[k].id << ' ' << cases[k].hash << '\n';
              return;
            }
            if (::isatty(STDERR_FILENO)) opt.progress = draw_bar;
            const batch::BatchResult r = batch::run_batch(cases, o->out, opt, executor);
            // A small run record per shard: what ran, how long, with which build.
            const nlohmann::json run = {
                {"manifest", o->manifest},        {"config", o->config},
                {"shard", o->shard},              {"jobs", o->jobs},
                {"cases_total", cases.size()},    {"cases_in_shard", r.cases.size()},
                {"ran", r.ran},                   {"reused", r.reused},
                {"ok", r.ok},                     {"failed", r.failed},
                {"wall_time_s", r.wall_s},        {"executor", kExecutorVersion},
                {"version", batch::version_info()}};
            const std::string run_file = (std::filesystem::path(o->out) /
                                          ("batch-shard" + std::to_string(opt.shard.index) + "of" +
                                           std::to_string(opt.shard.count) + ".json"))
                                             .string();
            write_text_atomic(run_file, run.dump(2) + "\n");
            std::cout << "batch: " << r.cases.size() << " cases (shard " << o->shard << " of " << cases.size()
                      << "): " << r.ok << " ok, " << r.failed << " failed, " << r.reused << " reused; "
                      << r.wall_s << " s -> " << o->out << '\n';
            if (!r.all_ok()) {
              std::string first;
              for (const auto& c : r.cases)
                if (c.status == batch::CaseStatus::Failed || c.status == batch::CaseStatus::ReusedFailed) {
                  first = c.id + ": " + c.error;
                  break;
                }
              throw std::runtime_error(std::to_string(r.failed) + " of " + std::to_string(r.cases.size()) +
                                       " cases failed (first: " + first + "); details in their case.json, "
                                       "summary with `rfeps report " + o->out + "`");
            }
          }};
}

}  // namespace rfeps::app
