// `rfeps slurm --manifest M --config C --out DIR --tasks N [--partition P] [--time T]
//  [--cpus-per-task K] [--submit]`: the sweep as a SLURM job array (batch/slurm.h).
#include "app/batch_executor.h"
#include "app/commands.h"
#include "batch/cases.h"
#include "batch/experiment.h"
#include "batch/manifest.h"
#include "batch/runner.h"
#include "batch/slurm.h"
#include "core/errors.h"
#include "core/subprocess.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <memory>

namespace rfeps::app {

namespace fs = std::filesystem;

namespace {

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

// The job id printed by `sbatch --parsable` ("123" or "123;cluster").
std::string parse_job_id(const std::string& out, const std::string& script) {
  std::string id = out.substr(0, out.find_first_of(";\n"));
  if (id.empty() || !std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; }))
    throw std::runtime_error("sbatch " + script + ": expected a job id, got '" + out + "'");
  return id;
}

}  // namespace

Command add_slurm_command(CLI::App& app) {
  struct Opts {
    std::string manifest, config, out, partition, time;
    std::size_t tasks = 0;
    int cpus = 1;
    bool submit = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "slurm", "Write (and with --submit, submit) the sweep as a SLURM job array of `rfeps batch --shard` tasks plus a "
               "report job run after it");
  sub->add_option("--manifest", o->manifest, "Dataset manifest JSON")->required();
  sub->add_option("--config", o->config, "Experiment config JSON")->required();
  sub->add_option("--out", o->out, "Output folder on a file system shared by the nodes; scripts go to OUT/slurm/")
      ->required();
  sub->add_option("--tasks", o->tasks, "Array tasks (shards of the sweep)")->required()->check(CLI::Range(std::size_t(1), std::size_t(100000)));
  sub->add_option("--partition", o->partition, "SLURM partition (default: the cluster's default)");
  sub->add_option("--time", o->time, "Time limit of each task, in SLURM's format (e.g. 2:00:00)");
  sub->add_option("--cpus-per-task", o->cpus, "CPUs of each task = cases it runs at once, one thread each")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  sub->add_flag("--submit", o->submit, "Call sbatch (the array, then the report with --dependency=afterany) and print the job ids");
  return {sub, [o] {
            // Everything a task will read is checked here, before anything is submitted.
            const batch::Manifest manifest = batch::load_manifest(o->manifest, check_builtin_shape);
            const batch::Experiment experiment = batch::load_experiment(o->config);
            const std::vector<batch::Case> cases = batch::expand_cases(manifest, experiment);
            batch::SlurmOptions s;
            s.rfeps = fs::canonical("/proc/self/exe").string();
            s.manifest = absolute(o->manifest);
            s.config = absolute(o->config);
            s.out = absolute(o->out);
            s.job_name = "rfeps-" + experiment.name;
            s.tasks = o->tasks;
            s.cpus_per_task = o->cpus;
            s.partition = o->partition;
            s.time = o->time;
            batch::write_slurm_scripts(s);

            // How the cases fall on the tasks (the same partition the tasks compute).
            const batch::Executor ex = make_case_executor();
            const batch::ShardPlan plan = batch::plan_shards(cases, s.tasks, ex.group_key, ex.cost);
            const std::size_t empty = static_cast<std::size_t>(std::count(plan.units.begin(), plan.units.end(), 0));
            const double max_cost = *std::max_element(plan.load.begin(), plan.load.end());
            const double total_cost = std::accumulate(plan.load.begin(), plan.load.end(), 0.0);
            std::cout << "slurm: " << cases.size() << " cases on " << s.tasks << " tasks x " << s.cpus_per_task
                      << " CPUs; estimated " << std::fixed << std::setprecision(0) << total_cost
                      << " CPU-s in all, the longest task " << max_cost << " CPU-s"
                      << (empty ? " (" + std::to_string(empty) + " tasks get no case: fewer work units than tasks)" : "")
                      << "\n  " << batch::slurm_sweep_path(s) << "\n  " << batch::slurm_report_path(s) << "\n";
            const std::string sweep = batch::slurm_sweep_path(s), report = batch::slurm_report_path(s);
            if (!o->submit) {
              std::cout << "submit with:\n  jid=$(sbatch --parsable " << shell_quote(sweep)
                        << ") && sbatch --dependency=afterany:${jid%%;*} " << shell_quote(report) << "\n";
              return;
            }
            const std::string array_id = parse_job_id(capture_subprocess({"sbatch", "--parsable", sweep}, 120), sweep);
            const std::string report_id = parse_job_id(
                capture_subprocess({"sbatch", "--parsable", "--dependency=afterany:" + array_id, report}, 120), report);
            std::cout << "submitted: array job " << array_id << " (" << s.tasks << " tasks), report job " << report_id
                      << " (after the array); logs in " << batch::slurm_dir(s) << "/logs, summary in " << s.out
                      << "/summary.md\n"
                      << "array_job_id=" << array_id << "\nreport_job_id=" << report_id << "\n";
          }};
}

}  // namespace rfeps::app
