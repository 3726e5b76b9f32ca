#pragma once
/// \file slurm.h
/// A sweep as a SLURM job array (`rfeps slurm`): SLURM schedules, rfeps only writes the two batch
/// scripts. Task i of the array runs `rfeps batch ... --shard i/N` (batch/runner.h: the shards
/// partition the cases, keep each work unit on one task and balance the estimated cost), and a
/// report job, submitted with `--dependency=afterany` on the array, runs `rfeps report`.
///
/// Why this is safe on a shared file system: a case is written by exactly one task (the shards
/// partition the cases, computed from the case list alone); its case.json is written last, by
/// rename, so a task killed by scancel or a node failure leaves either a complete record or none
/// (the folder of an unfinished case is emptied when it is run again); and resubmitting the same
/// array resumes, because every task skips the cases whose record has the same hash.

#include <cstddef>
#include <string>

namespace rfeps::batch {

struct SlurmOptions {
  std::string rfeps;     ///< absolute path of the rfeps binary the tasks run
  std::string manifest;  ///< dataset manifest (made absolute)
  std::string config;    ///< experiment config (made absolute)
  std::string out;       ///< output folder on the shared file system (made absolute)
  std::string job_name = "rfeps";  ///< SLURM job name (the report job gets "-report")
  std::size_t tasks = 1;           ///< array tasks (shards)
  int cpus_per_task = 1;           ///< cases run at once in a task (`--jobs`), one OpenMP thread each
  std::string partition;           ///< "" = the cluster's default
  std::string time;                ///< time limit of each task ("" = the partition's default)
  bool html = true;                ///< the report job also writes report.html
};

/// Throws InvalidInputError naming the option when tasks or cpus_per_task is 0, a path is not
/// absolute or holds characters that an #SBATCH line cannot carry (whitespace, '%'), the partition
/// is not a plain name, or the time is not in a SLURM time format (M, M:S, H:M:S, D-H, D-H:M,
/// D-H:M:S, or UNLIMITED).
void validate(const SlurmOptions& o);

/// The job array script (one task per shard).
std::string slurm_sweep_script(const SlurmOptions& o);
/// The report script (run after the array).
std::string slurm_report_script(const SlurmOptions& o);

/// Where the scripts go: `<out>/slurm/sweep.sbatch`, `<out>/slurm/report.sbatch`, logs in
/// `<out>/slurm/logs/`.
std::string slurm_dir(const SlurmOptions& o);
std::string slurm_sweep_path(const SlurmOptions& o);
std::string slurm_report_path(const SlurmOptions& o);

/// Validates and writes both scripts (atomically, executable) and creates the logs folder.
void write_slurm_scripts(const SlurmOptions& o);

}  // namespace rfeps::batch
