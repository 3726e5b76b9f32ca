#include "batch/slurm.h"

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/subprocess.h"

#include <filesystem>
#include <regex>
#include <sstream>

namespace rfeps::batch {

namespace fs = std::filesystem;

void validate(const SlurmOptions& o) {
  if (o.tasks == 0) throw InvalidInputError("rfeps slurm: --tasks must be at least 1");
  if (o.cpus_per_task < 1) throw InvalidInputError("rfeps slurm: --cpus-per-task must be at least 1");
  const auto path_ok = [](const std::string& what, const std::string& p) {
    if (p.empty() || !fs::path(p).is_absolute())
      throw InvalidInputError("rfeps slurm: " + what + " '" + p + "' must be an absolute path");
    if (p.find_first_of(" \t\n\r%") != std::string::npos)
      throw InvalidInputError("rfeps slurm: " + what + " '" + p +
                              "': SLURM's #SBATCH lines cannot carry whitespace or '%' in a path; use another folder");
  };
  path_ok("rfeps binary", o.rfeps);
  path_ok("--manifest", o.manifest);
  path_ok("--config", o.config);
  path_ok("--out", o.out);
  static const std::regex name(R"([A-Za-z0-9_.+-]+)");
  if (!std::regex_match(o.job_name, name))
    throw InvalidInputError("rfeps slurm: job name '" + o.job_name + "': letters, digits and _ . + - only");
  if (!o.partition.empty() && !std::regex_match(o.partition, std::regex(R"([A-Za-z0-9_.,-]+)")))
    throw InvalidInputError("rfeps slurm: --partition '" + o.partition + "': not a partition name (letters, digits, _ . , -)");
  static const std::regex time(R"((\d+(:\d+){0,2})|(\d+-\d+(:\d+){0,2})|UNLIMITED|unlimited|INFINITE|infinite)");
  if (!o.time.empty() && !std::regex_match(o.time, time))
    throw InvalidInputError("rfeps slurm: --time '" + o.time +
                            "': expected a SLURM time limit (M, M:S, H:M:S, D-H, D-H:M, D-H:M:S or UNLIMITED)");
}

std::string slurm_dir(const SlurmOptions& o) { return (fs::path(o.out) / "slurm").string(); }
std::string slurm_sweep_path(const SlurmOptions& o) { return (fs::path(slurm_dir(o)) / "sweep.sbatch").string(); }
std::string slurm_report_path(const SlurmOptions& o) { return (fs::path(slurm_dir(o)) / "report.sbatch").string(); }

namespace {

std::string common_header(const SlurmOptions& o, const std::string& job_name) {
  std::ostringstream s;
  s << "#SBATCH --job-name=" << job_name << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  return s.str();
}

}  // namespace

std::string slurm_sweep_script(const SlurmOptions& o) {
  validate(o);
  const std::string logs = (fs::path(slurm_dir(o)) / "logs").string();
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `rfeps slurm`: the sweep as a job array of " << o.tasks << " tasks. Task i runs shard i of "
    << o.tasks << " (batch/runner.h, shard_indices:\n"
    << "# the shards partition the cases, keep a consolidation's cases on one task and balance the estimated\n"
    << "# cost). Each task runs --jobs cases at once, one OpenMP thread each. Submitting this script again\n"
    << "# resumes the sweep: finished cases (same hash) are skipped, unfinished ones are run from scratch.\n"
    << common_header(o, o.job_name) << "#SBATCH --array=0-" << (o.tasks - 1) << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  s << "#SBATCH --output=" << logs << "/sweep-%A_%a.out\n"
    << "set -euo pipefail\n"
    << "exec " << shell_quote(o.rfeps) << " batch --manifest " << shell_quote(o.manifest) << " --config "
    << shell_quote(o.config) << " --out " << shell_quote(o.out) << " \\\n"
    << "  --shard \"${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT:-" << o.tasks << "}\" --jobs \"${SLURM_CPUS_PER_TASK:-"
    << o.cpus_per_task << "}\" --omp-threads 1\n";
  return s.str();
}

std::string slurm_report_script(const SlurmOptions& o) {
  validate(o);
  const std::string logs = (fs::path(slurm_dir(o)) / "logs").string();
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `rfeps slurm`: the report of the sweep, submitted with --dependency=afterany on the array\n"
    << "# (it runs when every task has ended, also after failed or cancelled tasks: failed cases are listed).\n"
    << common_header(o, o.job_name + "-report") << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << logs << "/report-%j.out\n"
    << "set -euo pipefail\n"
    << "exec " << shell_quote(o.rfeps) << " report " << shell_quote(o.out) << (o.html ? " --html" : "") << "\n";
  return s.str();
}

void write_slurm_scripts(const SlurmOptions& o) {
  const std::string sweep = slurm_sweep_script(o), report = slurm_report_script(o);
  std::error_code ec;
  fs::create_directories(fs::path(slurm_dir(o)) / "logs", ec);
  if (ec) throw IoError(slurm_dir(o) + ": cannot create: " + ec.message());
  for (const auto& [path, text] : {std::pair{slurm_sweep_path(o), sweep}, std::pair{slurm_report_path(o), report}}) {
    write_text_atomic(path, text);
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add, ec);
    if (ec) throw IoError(path + ": cannot make executable: " + ec.message());
  }
}

}  // namespace rfeps::batch
