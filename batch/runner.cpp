#include "batch/runner.h"

#include "batch/json_check.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/stopwatch.h"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <numeric>
#include <thread>

#ifndef RFEPS_VERSION
#define RFEPS_VERSION "unknown"
#endif
#ifndef RFEPS_BUILD_TYPE
#define RFEPS_BUILD_TYPE "unknown"
#endif

namespace rfeps::batch {

namespace fs = std::filesystem;
using nlohmann::json;

Shard parse_shard(const std::string& text) {
  const auto bad = [&] {
    throw InvalidInputError("--shard '" + text + "': expected I/N with 0 <= I < N (e.g. 0/4)");
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  const auto digits = [](const std::string& s) {
    return s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(a) || !digits(b)) bad();
  Shard s{std::stoul(a), std::stoul(b)};
  if (s.count == 0 || s.index >= s.count) bad();
  return s;
}

ShardPlan plan_shards(const std::vector<Case>& cases, std::size_t count,
                      const std::function<std::string(const Case&)>& group_key, const CostFn& cost) {
  if (count == 0) throw InvalidInputError("shards: the count must be at least 1");
  std::vector<std::size_t> by_id(cases.size());
  std::iota(by_id.begin(), by_id.end(), std::size_t(0));
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t x, std::size_t y) { return cases[x].id < cases[y].id; });
  // Work units in the order of their first (smallest) id, each with its estimated cost.
  const std::vector<std::vector<std::size_t>> units = group_work_units(cases, by_id, group_key);
  std::vector<double> unit_cost(units.size(), 0.0);
  for (std::size_t u = 0; u < units.size(); ++u) {
    double shared = 0, own = 0;
    for (const std::size_t k : units[u]) {
      CaseCost c;
      if (cost) {
        try {
          c = cost(cases[k]);
        } catch (const std::exception&) {
          c = CaseCost{};  // the case fails (or not) on its own when it runs
        }
      }
      shared = std::max(shared, std::max(0.0, c.shared));
      own += std::max(0.0, c.own);
    }
    unit_cost[u] = shared + own;
  }
  // Longest processing time first: the most expensive unit goes to the least loaded shard. A stable
  // sort keeps equal costs in id order, so equal costs deal round robin.
  std::vector<std::size_t> order(units.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return unit_cost[a] > unit_cost[b]; });
  ShardPlan plan;
  plan.shard_of.assign(cases.size(), 0);
  plan.load.assign(count, 0.0);
  plan.units.assign(count, 0);
  for (const std::size_t u : order) {
    const std::size_t target =
        static_cast<std::size_t>(std::min_element(plan.load.begin(), plan.load.end()) - plan.load.begin());  // first minimum
    plan.load[target] += unit_cost[u];
    ++plan.units[target];
    for (const std::size_t k : units[u]) plan.shard_of[k] = target;
  }
  return plan;
}

std::vector<std::size_t> shard_indices(const std::vector<Case>& cases, Shard shard,
                                       const std::function<std::string(const Case&)>& group_key, const CostFn& cost) {
  if (shard.count == 0 || shard.index >= shard.count)
    throw InvalidInputError("shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) +
                            ": expected 0 <= index < count");
  const ShardPlan plan = plan_shards(cases, shard.count, group_key, cost);
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < cases.size(); ++k)
    if (plan.shard_of[k] == shard.index) out.push_back(k);
  return out;
}

RecordState inspect_case_record(const std::string& case_json, const Case& c, const std::string& executor_version) {
  std::error_code ec;
  if (!fs::exists(case_json, ec)) return RecordState::Missing;
  json r;
  try {
    r = json::parse(read_text_file(case_json));
  } catch (const std::exception&) {
    return RecordState::Unreadable;
  }
  if (!r.is_object() || !r.contains("schema_version") || !r.contains("id") || !r.contains("hash") ||
      !r.contains("status") || !r["hash"].is_string() || !r["status"].is_string() || !r["id"].is_string())
    return RecordState::Unreadable;
  if (r["id"] != c.id) return RecordState::Unreadable;
  if (r["schema_version"] != kCaseSchemaVersion || r["hash"] != c.hash || !r.contains("executor") ||
      r["executor"] != executor_version)
    return RecordState::Stale;
  if (r["status"] == "ok") return RecordState::Ok;
  if (r["status"] == "failed") return RecordState::Failed;
  return RecordState::Unreadable;
}

int threads_per_case(std::size_t jobs, int cores) {
  if (jobs == 0) jobs = 1;
  return std::max(1, cores / static_cast<int>(std::min<std::size_t>(jobs, 1 << 20)));
}

json version_info() {
#if defined(__clang__)
  const std::string compiler = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  const std::string compiler = std::string("gcc ") + __VERSION__;
#else
  const std::string compiler = "unknown";
#endif
  return {{"project", RFEPS_VERSION},
          {"compiler", compiler},
          {"cplusplus", static_cast<long>(__cplusplus)},
          {"build_type", RFEPS_BUILD_TYPE},
          {"openmp", static_cast<long>(_OPENMP)}};
}

namespace {

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string record_error(const std::string& case_json) {
  try {
    const json r = json::parse(read_text_file(case_json));
    if (r.contains("error") && r["error"].is_string()) return r["error"].get<std::string>();
  } catch (const std::exception&) {
  }
  return "failed in a previous run";
}

/// Removes leftover temporary files of an atomic write of case.json.
void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".case.json.tmp.", 0) == 0) fs::remove(e.path(), ec);
  }
}

}  // namespace

std::vector<std::vector<std::size_t>> group_work_units(const std::vector<Case>& cases,
                                                       const std::vector<std::size_t>& positions,
                                                       const std::function<std::string(const Case&)>& group_key) {
  std::vector<std::vector<std::size_t>> units;
  std::map<std::string, std::size_t> unit_of_key;
  for (const std::size_t k : positions) {
    std::string key;
    if (group_key) {
      try {
        key = group_key(cases[k]);
      } catch (const std::exception&) {
        key.clear();  // the case will fail (or not) on its own when it runs
      }
    }
    if (key.empty()) {
      units.push_back({k});
      continue;
    }
    const auto it = unit_of_key.find(key);
    if (it == unit_of_key.end()) {
      unit_of_key[key] = units.size();
      units.push_back({k});
    } else {
      units[it->second].push_back(k);
    }
  }
  return units;
}

void RunOptions::validate() const {
  if (jobs == 0) throw InvalidInputError("run_batch: jobs must be at least 1");
  if (shard.count == 0 || shard.index >= shard.count)
    throw InvalidInputError("run_batch: shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) +
                            ": expected 0 <= index < count");
  if (omp_threads < 0) throw InvalidInputError("run_batch: omp_threads must be >= 0 (0 = automatic)");
}

BatchResult run_batch(const std::vector<Case>& cases, const std::string& out_dir, const RunOptions& options,
                      const Executor& executor) {
  options.validate();
  if (!executor.run) throw InvalidInputError("run_batch: no executor");
  const Stopwatch clock;
  const std::vector<std::size_t> mine = shard_indices(cases, options.shard, executor.group_key, executor.cost);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir + ": cannot create output folder: " + ec.message());

  BatchResult result;
  result.cases.resize(mine.size());
  std::vector<std::size_t> to_run;  // positions into `mine`
  std::size_t reused_failed = 0;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const Case& c = cases[mine[k]];
    const fs::path dir = fs::path(out_dir) / c.id;
    const std::string record = (dir / "case.json").string();
    const RecordState st = inspect_case_record(record, c, executor.version_of(c));
    result.cases[k].id = c.id;
    if (st == RecordState::Ok) {
      result.cases[k].status = CaseStatus::ReusedOk;
      remove_stale_temporaries(dir);
    } else if (st == RecordState::Failed && !options.retry_failed) {
      result.cases[k].status = CaseStatus::ReusedFailed;
      result.cases[k].error = record_error(record);
      ++reused_failed;
    } else {
      to_run.push_back(k);
    }
  }
  result.reused = mine.size() - to_run.size();

  const int cores = omp_get_num_procs();
  const int omp_threads = options.omp_threads > 0 ? options.omp_threads : threads_per_case(options.jobs, cores);
  const json versions = version_info();
  const std::string host = host_name();

  std::mutex mutex;  // guards the counters below and the progress callback
  std::size_t done = result.reused, failed = reused_failed, ran = 0;
  const auto report = [&] {
    if (!options.progress) return;
    Progress p;
    p.done = done;
    p.failed = failed;
    p.skipped = result.reused;
    p.total = mine.size();
    p.elapsed_s = clock.seconds();
    p.eta_s = ran > 0 ? p.elapsed_s / static_cast<double>(ran) * static_cast<double>(to_run.size() - ran) : -1.0;
    if (ran == to_run.size()) p.eta_s = 0;
    options.progress(p);
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    report();
  }

  // Work units: cases sharing a group key run on one worker, in sequence (Executor::group_key).
  std::vector<std::size_t> to_run_cases;  // positions into `cases`
  std::vector<std::size_t> mine_pos(cases.size(), 0);
  for (std::size_t k : to_run) {
    to_run_cases.push_back(mine[k]);
    mine_pos[mine[k]] = k;
  }
  const std::vector<std::vector<std::size_t>> units = group_work_units(cases, to_run_cases, executor.group_key);

  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    omp_set_num_threads(omp_threads);  // per-thread ICV: parallel regions started by this case
    while (true) {
      const std::size_t u = next.fetch_add(1);
      if (u >= units.size()) break;
      for (const std::size_t case_pos : units[u]) {
        const std::size_t k = mine_pos[case_pos];
        const Case& c = cases[mine[k]];
        CaseOutcome& out = result.cases[k];
        const fs::path dir = fs::path(out_dir) / c.id;
        const std::string started = utc_now();
        const Stopwatch sw;
        json res;
        bool ok = true;
        std::string error;
        try {
          std::error_code e2;
          fs::remove_all(dir, e2);
          if (e2) throw IoError(dir.string() + ": cannot clear case folder: " + e2.message());
          fs::create_directories(dir, e2);
          if (e2) throw IoError(dir.string() + ": cannot create case folder: " + e2.message());
          res = executor.run(c, dir.string());
          if (!res.is_object()) throw InvalidInputError("executor returned " + json_type_name(res) + ", not an object");
        } catch (const std::exception& e) {
          ok = false;
          error = e.what();
        } catch (...) {
          ok = false;
          error = "unknown exception";
        }
        json rec = {{"seeds", {{"case", c.seed}}}};
        if (ok) rec.merge_patch(res);
        json params = c.definition();
        params["model"] = c.model.to_json();
        params["order"] = c.order;
        rec["schema_version"] = kCaseSchemaVersion;
        rec["id"] = c.id;
        rec["hash"] = c.hash;
        rec["status"] = ok ? "ok" : "failed";
        if (!ok) rec["error"] = error;
        else rec.erase("error");
        rec["dataset"] = c.dataset;
        rec["experiment"] = c.experiment;
        rec["parameters"] = params;
        rec["executor"] = executor.version_of(c);
        rec["version"] = versions;
        rec["threads"] = {{"jobs", options.jobs}, {"omp_per_case", omp_threads}, {"cores", cores}};
        rec["host"] = host;
        rec["started_at"] = started;
        rec["wall_time_s"] = sw.seconds();
        try {
          write_text_atomic((dir / "case.json").string(), rec.dump(2) + "\n");
        } catch (const std::exception& e) {
          ok = false;
          error = std::string("cannot write case.json: ") + e.what();
        }
        out.status = ok ? CaseStatus::Ok : CaseStatus::Failed;
        out.error = error;
        out.wall_s = sw.seconds();
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        ++ran;
        if (!ok) ++failed;
        report();
      }
    }
  };
  const std::size_t n_threads = std::min(options.jobs, std::max<std::size_t>(units.size(), 1));
  if (n_threads <= 1) {
    const int caller_threads = omp_get_max_threads();
    worker();
    omp_set_num_threads(caller_threads);  // the worker ran on the caller's thread: restore its ICV
  } else {
    std::vector<std::thread> pool;
    for (std::size_t i = 0; i < n_threads; ++i) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }

  for (const auto& o : result.cases) {
    if (o.status == CaseStatus::Ok || o.status == CaseStatus::ReusedOk) ++result.ok;
    else ++result.failed;
  }
  result.ran = to_run.size();
  result.wall_s = clock.seconds();
  return result;
}

}  // namespace rfeps::batch
