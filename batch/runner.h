#pragma once
/// \file runner.h
/// The batch runner: runs cases through an injected executor, data-parallel, resumable, with
/// failure isolation and deterministic sharding.
///
/// Output layout: `<out_dir>/<case id>/` holds the executor's files and `case.json`, written
/// atomically (temporary file + rename) after the executor returned, so a case folder with a
/// parseable case.json is complete. Killing the process loses at most the cases in flight.

#include "batch/cases.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace rfeps::batch {

/// Version of the case.json layout written by the runner.
inline constexpr int kCaseSchemaVersion = 1;

/// A deterministic slice of the cases (shard_indices): N shards partition the cases exactly, a work
/// unit (Executor::group_key) never spans two shards, and the shards are balanced by estimated cost.
struct Shard {
  std::size_t index = 0;  ///< 0-based, < count (a SLURM array or Kubernetes indexed-job index)
  std::size_t count = 1;
};

/// Parses "i/N" (0 <= i < N). Throws InvalidInputError naming the text otherwise.
Shard parse_shard(const std::string& text);

/// Estimated cost of a case, for balancing shards (any unit; only ratios matter). `shared` is the
/// work it shares with the other cases of its work unit (e.g. the consolidation that every
/// reconstruction method of the same input reuses): a unit costs the largest `shared` of its cases
/// plus the sum of their `own`.
struct CaseCost {
  double shared = 0;
  double own = 1;
};
using CostFn = std::function<CaseCost(const Case&)>;
/// The partition of shard_indices for all `count` shards at once: the shard of every case, and per
/// shard its estimated cost and number of work units.
struct ShardPlan {
  std::vector<std::size_t> shard_of;  ///< per case of `cases`
  std::vector<double> load;           ///< per shard: estimated cost (unit costs as below)
  std::vector<std::size_t> units;     ///< per shard: work units
};
ShardPlan plan_shards(const std::vector<Case>& cases, std::size_t count,
                      const std::function<std::string(const Case&)>& group_key = {}, const CostFn& cost = {});
/// Positions (into `cases`, ascending) of the cases in `shard`. The cases, sorted by id, are grouped
/// into work units by `group_key` (group_work_units; no function: one case per unit); the units
/// are dealt to the shards by longest-processing-time-first: in order of decreasing estimated cost
/// (`cost`; no function: 1 per case), ties by the id of the unit's first case, each to the shard
/// with the least cost so far (ties: the lowest index). The result depends only on `cases` (never
/// on which cases have finished), so N tasks started at different times agree on the partition:
/// two shards never share a case and a resubmitted shard gets the same cases. With no key and no
/// cost this is the round robin over the id-sorted cases (positions i, i+N, i+2N, ...).
std::vector<std::size_t> shard_indices(const std::vector<Case>& cases, Shard shard,
                                       const std::function<std::string(const Case&)>& group_key = {},
                                       const CostFn& cost = {});

/// Runs one case: writes its output files into `case_dir` (which exists and is empty) and
/// returns its result object (metrics, times, mesh health, ...), merged into case.json.
/// Throwing marks the case failed (the message is recorded).
struct Executor {
  using RunFn = std::function<nlohmann::json(const Case&, const std::string& case_dir)>;
  using KeyFn = std::function<std::string(const Case&)>;
  Executor() = default;
  Executor(std::string version_, RunFn run_, KeyFn group_key_ = {})
      : version(std::move(version_)), run(std::move(run_)), group_key(std::move(group_key_)) {}
  /// Identifies what the executor computes (e.g. "inputs-1", "pipeline-1"); recorded in case.json.
  /// A finished case is reused only when its recorded version matches, so wiring in new stages
  /// invalidates old results.
  std::string version;
  /// Optional: the version of one case, when parts of the executor change independently (e.g. the
  /// defaults of one consolidation method: only its cases are recomputed). Empty: `version`.
  std::function<std::string(const Case&)> case_version;
  /// case_version(c) when set, else version.
  std::string version_of(const Case& c) const { return case_version ? case_version(c) : version; }
  RunFn run;
  /// Optional: the key of the work a case shares with other cases (e.g. the consolidation of one
  /// input by one method, which every reconstruction method of that input reuses). Cases of the
  /// shard that are to run and have the same non-empty key form one work unit: one worker runs
  /// them one after another, in the order of `cases`, so the executor can keep the shared result
  /// in a WorkerMemo and two workers never compute the same key at once. Empty key (or no
  /// function): the case is a unit of its own. A key must identify the shared result by content
  /// (a hash of everything it depends on), so that any memo hit is correct.
  KeyFn group_key;
  /// Optional: the estimated cost of a case, for balancing shards (shard_indices). Empty: 1 each.
  CostFn cost;
};

/// Per-worker memo of one shared result (see Executor::group_key): each worker thread keeps
/// the last (key, value) it computed or used, so memory is bounded by the number of workers.
/// get() returns the value for `key`, computing it with `compute` on a miss (a miss replaces the
/// thread's previous entry). Thread-safe; `compute` runs outside the lock. Values must be
/// determined by the key (content-addressed), so a hit is always correct.
template <class T>
class WorkerMemo {
 public:
  struct Entry {
    std::string key;
    std::shared_ptr<const T> value;
    bool computed = false;  ///< true when this call computed it, false for a reuse
  };
  template <class Compute>
  Entry get(const std::string& key, Compute compute) {
    const std::thread::id me = std::this_thread::get_id();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = slots_.find(me);
      if (it != slots_.end() && it->second.key == key && it->second.value) {
        ++hits_;
        return {key, it->second.value, false};
      }
    }
    std::shared_ptr<const T> v = std::make_shared<const T>(compute());
    std::lock_guard<std::mutex> lock(mutex_);
    slots_[me] = {key, v, true};
    ++computations_;
    return {key, v, true};
  }
  /// Number of misses (values computed) so far.
  std::size_t computations() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return computations_;
  }
  /// Number of hits (values reused) so far.
  std::size_t hits() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return hits_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::thread::id, Entry> slots_;
  std::size_t computations_ = 0, hits_ = 0;
};

/// Work units of run_batch: `positions` (indices into `cases`) grouped by `group_key` (see
/// Executor::group_key): units in the order of their first case, cases in a unit in the order
/// of `positions`. A key function that throws makes that case a unit of its own.
std::vector<std::vector<std::size_t>> group_work_units(const std::vector<Case>& cases,
                                                       const std::vector<std::size_t>& positions,
                                                       const std::function<std::string(const Case&)>& group_key);

/// Progress after each finished case (and once at the start).
struct Progress {
  std::size_t done = 0;     ///< finished cases of this shard, including reused ones
  std::size_t failed = 0;   ///< of which failed (run now or reused failed records)
  std::size_t skipped = 0;  ///< reused from a previous run
  std::size_t total = 0;    ///< cases in this shard
  double elapsed_s = 0;     ///< wall time since run_batch started
  double eta_s = -1;        ///< estimated remaining seconds (throughput of this run), -1 unknown
};

struct RunOptions {
  std::size_t jobs = 1;       ///< cases run concurrently (worker threads)
  Shard shard;                ///< slice to run
  bool retry_failed = false;  ///< rerun cases whose record says "failed" (otherwise reused)
  /// OpenMP threads inside each case; 0 = threads_per_case(jobs, omp_get_num_procs()).
  int omp_threads = 0;
  std::function<void(const Progress&)> progress;  ///< called serialized, from worker threads
  /// Throws InvalidInputError for jobs = 0, shard.index >= shard.count or omp_threads < 0.
  void validate() const;
};

enum class CaseStatus { Ok, Failed, ReusedOk, ReusedFailed };

struct CaseOutcome {
  std::string id;
  CaseStatus status = CaseStatus::Ok;
  std::string error;   ///< for Failed / ReusedFailed
  double wall_s = 0;   ///< wall time of this run (0 when reused)
};

struct BatchResult {
  std::vector<CaseOutcome> cases;  ///< one per case of the shard, in the order of `cases`
  std::size_t ran = 0, ok = 0, failed = 0, reused = 0;
  double wall_s = 0;
  /// True when every case of the shard has an "ok" record.
  bool all_ok() const { return failed == 0; }
};

/// State of an existing `case.json` for `c`.
enum class RecordState {
  Missing,     ///< no file (never run, or interrupted)
  Unreadable,  ///< does not parse or lacks the runner's fields (never trusted)
  Stale,       ///< a different hash or executor version
  Ok,          ///< finished, same inputs
  Failed,      ///< failed, same inputs
};
RecordState inspect_case_record(const std::string& case_json, const Case& c, const std::string& executor_version);

/// The OpenMP threads given to each case when `jobs` cases run at once on `cores` cores:
/// max(1, cores / jobs). Cases are independent, so data parallelism across cases scales best;
/// splitting the cores evenly avoids oversubscription (jobs x omp threads <= cores).
int threads_per_case(std::size_t jobs, int cores);

/// Project version, compiler and build information recorded in every case.json.
nlohmann::json version_info();

/// Runs the cases of `options.shard` (a case is run unless its record is Ok, or Failed without
/// retry_failed), in work units of group_work_units (each unit on one worker, in sequence); a case's folder is emptied before it runs (removing stale temporary files and
/// outputs of an interrupted run). Each run writes `<out_dir>/<id>/case.json` with: schema_version,
/// id, hash, status ("ok" | "failed"), error (when failed), dataset, experiment, parameters (the
/// definition plus model paths and axis order), seeds, executor, version, threads, host,
/// started_at, wall_time_s, and the executor's result merged in (these runner keys win).
/// Never throws for a failing case; throws InvalidInputError for bad options
/// (jobs = 0, a bad shard) and IoError if out_dir cannot be created.
BatchResult run_batch(const std::vector<Case>& cases, const std::string& out_dir, const RunOptions& options,
                      const Executor& executor);

}  // namespace rfeps::batch
