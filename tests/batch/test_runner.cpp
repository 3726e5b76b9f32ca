#include "batch/cases.h"
#include "batch/runner.h"
#include "core/errors.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace rfeps::batch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// 2 shapes x 3 noise levels x 2 seeds x 2 sets x 1 method = 24 cases.
std::vector<Case> make_cases() {
  const Manifest m = parse_manifest(
      json::parse(R"({"name": "t", "models": [{"name": "cube", "shape": "cube"}, {"name": "wedge", "shape": "wedge90"}]})"),
      "m.json", ".");
  const Experiment x = parse_experiment(json::parse(R"({"n_points": 100, "noise_levels": [0, 0.005, 0.01],
      "seeds": [1, 2], "parameter_sets": [{"name": "xi", "sweep": {"param": "xi", "values": [0.01]}}]})"),
                                        "e.json");
  return expand_cases(m, x);
}

/// Deterministic fake executor: a result computed from the case only, plus an output file.
json fake_result(const Case& c) {
  const double cd = 1e-5 * static_cast<double>(c.seed) + c.noise * 1e-3;
  return {{"metrics", {{"cd", cd}, {"f1", 0.5 + c.noise}}}, {"seeds", {{"sample", c.seed * 10}}},
          {"note", c.model.name + "@" + c.parameter_set}};
}

Executor counting_executor(std::atomic<int>& calls, std::mutex& m, std::set<std::string>& ran,
                           const std::string& version = "fake-1") {
  return {version, [&](const Case& c, const std::string& dir) {
            ++calls;
            {
              std::lock_guard<std::mutex> lock(m);
              ran.insert(c.id);
            }
            test::write_file(dir + "/output.txt", c.id + "\n");
            return fake_result(c);
          }};
}

json read_record(const std::string& out, const Case& c) {
  return json::parse(test::read_file(out + "/" + c.id + "/case.json"));
}

TEST(Shard, ParseAndErrors) {
  const Shard s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 5u);
  for (const char* bad : {"5/5", "1/0", "-1/3", "a/3", "1/", "/3", "3", "1/2/3", "", "1.5/3"})
    test::expect_error([&] { parse_shard(bad); }, {std::string("--shard '") + bad + "'"});
}

TEST(Shard, ShardsPartitionTheCasesExactly) {
  const std::vector<Case> cases = make_cases();
  ASSERT_EQ(cases.size(), 24u);
  for (std::size_t n = 1; n <= 7; ++n) {
    std::vector<int> owner(cases.size(), -1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<std::size_t> part = shard_indices(cases, {i, n});
      // balanced to within one case
      EXPECT_GE(part.size(), cases.size() / n);
      EXPECT_LE(part.size(), cases.size() / n + 1);
      for (std::size_t k : part) {
        EXPECT_EQ(owner[k], -1) << "case " << k << " in two shards (N=" << n << ")";
        owner[k] = static_cast<int>(i);
      }
      EXPECT_EQ(shard_indices(cases, {i, n}), part);  // deterministic
    }
    for (std::size_t k = 0; k < cases.size(); ++k) EXPECT_GE(owner[k], 0) << "case " << k << " in no shard";
  }
  // Independent of the order in which the cases are listed.
  std::vector<Case> reversed(cases.rbegin(), cases.rend());
  std::set<std::string> a, b;
  for (std::size_t k : shard_indices(cases, {1, 3})) a.insert(cases[k].id);
  for (std::size_t k : shard_indices(reversed, {1, 3})) b.insert(reversed[k].id);
  EXPECT_EQ(a, b);
  EXPECT_THROW(shard_indices(cases, {3, 3}), InvalidInputError);
}

// Work units (one per model x noise x seed: the "consolidation" its two parameter sets share) with
// made-up costs: the shards keep every unit whole, partition the cases, and their largest load is
// within the longest-processing-time bound (4/3 - 1/(3N)) of the optimum, found by brute force.
TEST(Shard, CostBalancedShardsKeepWorkUnitsWholeAndNearOptimal) {
  const std::vector<Case> cases = make_cases();
  const auto key = [](const Case& c) { return c.model.name + "/" + noise_label(c.noise) + "/" + std::to_string(c.seed); };
  // Shared cost grows with the noise level and is much larger for the wedge; own cost 1.
  const auto cost = [](const Case& c) {
    return CaseCost{(c.model.name == "wedge" ? 20.0 : 2.0) * (1 + 100 * c.noise), 1.0};
  };
  std::map<std::string, double> unit_cost;
  std::map<std::string, double> unit_shared;
  for (const Case& c : cases) {
    unit_shared[key(c)] = std::max(unit_shared[key(c)], cost(c).shared);
    unit_cost[key(c)] += cost(c).own;
  }
  std::vector<double> units;
  for (auto& [k, v] : unit_cost) units.push_back(v + unit_shared[k]);
  ASSERT_EQ(units.size(), 12u);
  for (std::size_t n = 1; n <= 4; ++n) {
    std::vector<int> owner(cases.size(), -1);
    double makespan = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<std::size_t> part = shard_indices(cases, {i, n}, key, cost);
      EXPECT_EQ(shard_indices(cases, {i, n}, key, cost), part);
      std::map<std::string, int> seen;
      double load = 0;
      for (std::size_t k : part) {
        EXPECT_EQ(owner[k], -1) << "case " << k << " in two shards (N=" << n << ")";
        owner[k] = static_cast<int>(i);
        if (seen[key(cases[k])]++ == 0) load += unit_shared[key(cases[k])];
        load += 1.0;
      }
      for (auto& [k, count] : seen) EXPECT_EQ(count, 2) << "unit " << k << " split (N=" << n << ")";
      makespan = std::max(makespan, load);
    }
    for (std::size_t k = 0; k < cases.size(); ++k) EXPECT_GE(owner[k], 0) << "case " << k << " in no shard";
    // Brute force: every assignment of the 12 units to n shards.
    double best = 1e300;
    std::size_t total = 1;
    for (std::size_t u = 0; u < units.size(); ++u) total *= n;
    for (std::size_t code = 0; code < total; ++code) {
      std::vector<double> l(n, 0.0);
      std::size_t x = code;
      for (double u : units) {
        l[x % n] += u;
        x /= n;
      }
      best = std::min(best, *std::max_element(l.begin(), l.end()));
    }
    EXPECT_LE(makespan, (4.0 / 3.0 - 1.0 / (3.0 * static_cast<double>(n))) * best + 1e-9) << "N=" << n;
    EXPECT_GE(makespan, best - 1e-9);
  }
  // Equal costs and no key: the round robin over the id-sorted cases.
  std::vector<std::size_t> by_id(cases.size());
  for (std::size_t k = 0; k < by_id.size(); ++k) by_id[k] = k;
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return cases[a].id < cases[b].id; });
  std::vector<std::size_t> expected;
  for (std::size_t k = 1; k < by_id.size(); k += 3) expected.push_back(by_id[k]);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(shard_indices(cases, {1, 3}), expected);
  // A cost function that throws counts the case at the default cost instead of failing the shard.
  const auto throwing = [](const Case& c) -> CaseCost {
    if (c.seed == 2) throw InvalidInputError("no estimate");
    return {};
  };
  EXPECT_NO_THROW(shard_indices(cases, {0, 2}, key, throwing));
}

TEST(Runner, ThreadsPerCase) {
  EXPECT_EQ(threads_per_case(1, 2), 2);
  EXPECT_EQ(threads_per_case(2, 2), 1);
  EXPECT_EQ(threads_per_case(4, 2), 1);
  EXPECT_EQ(threads_per_case(2, 8), 4);
  EXPECT_EQ(threads_per_case(3, 8), 2);
  EXPECT_EQ(threads_per_case(0, 8), 8);
}

TEST(Runner, WritesCompleteRecordsAndResumes) {
  test::TempDir out;
  const std::vector<Case> cases = make_cases();
  std::atomic<int> calls{0};
  std::mutex m;
  std::set<std::string> ran;
  std::vector<Progress> progress;
  RunOptions opt;
  opt.progress = [&](const Progress& p) { progress.push_back(p); };
  const BatchResult r = run_batch(cases, out.str(), opt, counting_executor(calls, m, ran));
  EXPECT_TRUE(r.all_ok());
  EXPECT_EQ(r.ran, 24u);
  EXPECT_EQ(r.ok, 24u);
  EXPECT_EQ(calls.load(), 24);
  ASSERT_EQ(progress.size(), 25u);
  EXPECT_EQ(progress.front().done, 0u);
  EXPECT_EQ(progress.back().done, 24u);
  EXPECT_EQ(progress.back().total, 24u);
  EXPECT_EQ(progress.back().eta_s, 0.0);
  for (std::size_t i = 1; i < progress.size(); ++i) EXPECT_EQ(progress[i].done, i);

  const json rec = read_record(out.str(), cases[5]);
  EXPECT_EQ(rec["schema_version"], kCaseSchemaVersion);
  EXPECT_EQ(rec["id"], cases[5].id);
  EXPECT_EQ(rec["hash"], cases[5].hash);
  EXPECT_EQ(rec["status"], "ok");
  EXPECT_FALSE(rec.contains("error"));
  EXPECT_EQ(rec["executor"], "fake-1");
  EXPECT_EQ(rec["metrics"], fake_result(cases[5])["metrics"]);
  EXPECT_EQ(rec["note"], fake_result(cases[5])["note"]);
  EXPECT_EQ(rec["seeds"]["case"], cases[5].seed);            // runner's seed ...
  EXPECT_EQ(rec["seeds"]["sample"], cases[5].seed * 10);     // ... merged with the executor's
  EXPECT_EQ(rec["parameters"]["noise"], cases[5].noise);
  EXPECT_EQ(rec["parameters"]["parameter_set"], cases[5].parameter_set);
  EXPECT_EQ(rec["parameters"]["config"], cases[5].config);
  EXPECT_EQ(rec["parameters"]["order"], cases[5].order);
  EXPECT_EQ(rec["parameters"]["model"]["name"], cases[5].model.name);
  EXPECT_EQ(rec["version"]["project"], version_info()["project"]);
  EXPECT_TRUE(rec["version"]["compiler"].is_string());
  EXPECT_TRUE(rec["wall_time_s"].is_number());
  EXPECT_TRUE(rec["started_at"].is_string());
  EXPECT_EQ(test::read_file(out / (cases[5].id + "/output.txt")), cases[5].id + "\n");

  // Second run: everything reused, the executor is not called.
  calls = 0;
  const BatchResult r2 = run_batch(cases, out.str(), {}, counting_executor(calls, m, ran));
  EXPECT_EQ(calls.load(), 0);
  EXPECT_EQ(r2.reused, 24u);
  EXPECT_EQ(r2.ran, 0u);
  EXPECT_TRUE(r2.all_ok());

  // A changed case (different hash) and a changed executor version are rerun.
  std::vector<Case> changed = cases;
  changed[3].config["consolidation"]["radius"] = 3;
  changed[3].hash = hash_definition(changed[3].definition());
  ran.clear();
  const BatchResult r3 = run_batch(changed, out.str(), {}, counting_executor(calls, m, ran));
  EXPECT_EQ(ran, std::set<std::string>{cases[3].id});
  EXPECT_EQ(read_record(out.str(), cases[3])["hash"], changed[3].hash);
  calls = 0;
  run_batch(changed, out.str(), {}, counting_executor(calls, m, ran, "fake-2"));
  EXPECT_EQ(calls.load(), 24);

  // A per-case version (case_version) reruns only the cases whose version changed, and records it.
  Executor per_case = counting_executor(calls, m, ran, "fake-2");
  per_case.case_version = [](const Case& c) {
    return c.model.name == "wedge" ? std::string("fake-2/wedge-2") : std::string("fake-2");
  };
  calls = 0;
  ran.clear();
  const BatchResult r4 = run_batch(changed, out.str(), {}, per_case);
  EXPECT_EQ(r4.ran, 12u);
  EXPECT_EQ(r4.reused, 12u);
  for (const std::string& id : ran) EXPECT_EQ(id.rfind("wedge/", 0), 0u) << id;
  for (const Case& c : changed)
    EXPECT_EQ(read_record(out.str(), c)["executor"], c.model.name == "wedge" ? "fake-2/wedge-2" : "fake-2");
  calls = 0;
  EXPECT_EQ(run_batch(changed, out.str(), {}, per_case).ran, 0u);
}

TEST(Runner, FailingCaseIsRecordedAndOthersContinue) {
  test::TempDir out;
  const std::vector<Case> cases = make_cases();
  std::atomic<int> calls{0};
  const std::string bad1 = cases[4].id, bad2 = cases[17].id;
  Executor ex{"fake-1", [&](const Case& c, const std::string& dir) -> json {
                ++calls;
                if (c.id == bad1) throw InvalidInputError("boom: mesh has no faces");
                if (c.id == bad2) throw 42;  // not a std::exception
                test::write_file(dir + "/output.txt", c.id);
                return fake_result(c);
              }};
  for (std::size_t jobs : {1u, 2u}) {
    fs::remove_all(out.str());
    calls = 0;
    RunOptions opt;
    opt.jobs = jobs;
    const BatchResult r = run_batch(cases, out.str(), opt, ex);
    EXPECT_FALSE(r.all_ok());
    EXPECT_EQ(r.failed, 2u);
    EXPECT_EQ(r.ok, 22u);
    EXPECT_EQ(calls.load(), 24);
    EXPECT_EQ(r.cases[4].status, CaseStatus::Failed);
    EXPECT_EQ(r.cases[4].error, "boom: mesh has no faces");
    const json rec = read_record(out.str(), cases[4]);
    EXPECT_EQ(rec["status"], "failed");
    EXPECT_EQ(rec["error"], "boom: mesh has no faces");
    EXPECT_EQ(rec["hash"], cases[4].hash);
    EXPECT_FALSE(rec.contains("metrics"));
    EXPECT_EQ(read_record(out.str(), cases[17])["error"], "unknown exception");
    EXPECT_EQ(read_record(out.str(), cases[5])["status"], "ok");
  }
  // Rerun without --retry-failed: failures are reused (and still make the batch fail).
  calls = 0;
  const BatchResult r2 = run_batch(cases, out.str(), {}, ex);
  EXPECT_EQ(calls.load(), 0);
  EXPECT_EQ(r2.failed, 2u);
  EXPECT_EQ(r2.cases[4].status, CaseStatus::ReusedFailed);
  EXPECT_EQ(r2.cases[4].error, "boom: mesh has no faces");
  // With retry_failed only the failed ones run again; now they succeed.
  calls = 0;
  RunOptions retry;
  retry.retry_failed = true;
  std::mutex m3;
  std::set<std::string> ran3;
  const BatchResult r3 = run_batch(cases, out.str(), retry, counting_executor(calls, m3, ran3));
  EXPECT_EQ(ran3, (std::set<std::string>{bad1, bad2}));
  EXPECT_EQ(calls.load(), 2);
  EXPECT_TRUE(r3.all_ok());
  EXPECT_EQ(read_record(out.str(), cases[4])["status"], "ok");
  // A non-object result is a failure too.
  fs::remove_all(out.str());
  const BatchResult r4 = run_batch({cases[0]}, out.str(), {}, {"fake-1", [](const Case&, const std::string&) {
                                                                  return json::array({1, 2});
                                                                }});
  EXPECT_EQ(r4.failed, 1u);
  EXPECT_EQ(r4.cases[0].error, "executor returned an array, not an object");
}

TEST(Runner, ResumeAfterKillStaleTempAndTruncatedRecord) {
  test::TempDir out;
  const std::vector<Case> cases = make_cases();
  // A child process runs the batch and is killed (std::_Exit, no cleanup) in the middle of case 6,
  // after that case wrote a partial output file.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int n = 0;
    Executor dying{"fake-1", [&](const Case& c, const std::string& dir) {
                     test::write_file(dir + "/output.txt", "partial");
                     if (++n == 7) std::_Exit(9);
                     return fake_result(c);
                   }};
    run_batch(cases, out.str(), {}, dying);
    std::_Exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 9);
  for (std::size_t k = 0; k < 6; ++k)
    EXPECT_EQ(inspect_case_record(out / (cases[k].id + "/case.json"), cases[k], "fake-1"), RecordState::Ok) << k;
  EXPECT_EQ(inspect_case_record(out / (cases[6].id + "/case.json"), cases[6], "fake-1"), RecordState::Missing);
  EXPECT_TRUE(fs::exists(out / (cases[6].id + "/output.txt")));  // left-over partial output
  EXPECT_FALSE(fs::exists(out / cases[7].id));

  // Simulate worse crashes: a stale temporary next to a good record, a torn (truncated) record,
  // a record of another case, and a stale temporary in an interrupted case.
  test::write_file(out / (cases[0].id + "/.case.json.tmp.4242.0"), "{\"id\": ");
  const std::string full = test::read_file(out / (cases[2].id + "/case.json"));
  test::write_file(out / (cases[2].id + "/case.json"), full.substr(0, full.size() / 2));
  test::write_file(out / (cases[3].id + "/case.json"), test::read_file(out / (cases[1].id + "/case.json")));
  test::write_file(out / (cases[6].id + "/.case.json.tmp.4242.1"), "{}");
  EXPECT_EQ(inspect_case_record(out / (cases[2].id + "/case.json"), cases[2], "fake-1"), RecordState::Unreadable);
  EXPECT_EQ(inspect_case_record(out / (cases[3].id + "/case.json"), cases[3], "fake-1"), RecordState::Unreadable);
  test::write_file(out / "bad.json", "[1]");
  EXPECT_EQ(inspect_case_record(out / "bad.json", cases[3], "fake-1"), RecordState::Unreadable);

  std::atomic<int> calls{0};
  std::mutex m;
  std::set<std::string> ran;
  const BatchResult r = run_batch(cases, out.str(), {}, counting_executor(calls, m, ran));
  EXPECT_TRUE(r.all_ok());
  std::set<std::string> expect;
  for (std::size_t k = 2; k < cases.size(); ++k)
    if (k != 4 && k != 5) expect.insert(cases[k].id);
  EXPECT_EQ(ran, expect);
  EXPECT_FALSE(fs::exists(out / (cases[0].id + "/.case.json.tmp.4242.0")));
  EXPECT_FALSE(fs::exists(out / (cases[6].id + "/.case.json.tmp.4242.1")));
  EXPECT_EQ(test::read_file(out / (cases[6].id + "/output.txt")), cases[6].id + "\n");
  for (const Case& c : cases)
    EXPECT_EQ(inspect_case_record(out / (c.id + "/case.json"), c, "fake-1"), RecordState::Ok) << c.id;
}

json without_run_details(json r) {
  for (const char* k : {"wall_time_s", "started_at", "threads"}) r.erase(k);
  return r;
}

TEST(Runner, TwoJobsGiveTheSameRecordsAsOne) {
  test::TempDir out1, out2;
  const std::vector<Case> cases = make_cases();
  std::atomic<int> c1{0}, c2{0};
  std::mutex m;
  std::set<std::string> ran;
  RunOptions one, two;
  two.jobs = 2;
  run_batch(cases, out1.str(), one, counting_executor(c1, m, ran));
  const BatchResult r = run_batch(cases, out2.str(), two, counting_executor(c2, m, ran));
  EXPECT_TRUE(r.all_ok());
  EXPECT_EQ(c2.load(), 24);
  for (const Case& c : cases) {
    EXPECT_EQ(without_run_details(read_record(out1.str(), c)), without_run_details(read_record(out2.str(), c))) << c.id;
    EXPECT_EQ(test::read_file(out1 / (c.id + "/output.txt")), test::read_file(out2 / (c.id + "/output.txt")));
  }
}

TEST(Runner, EachCaseGetsItsOpenMpThreads) {
  test::TempDir out;
  const std::vector<Case> cases = make_cases();
  std::mutex m;
  std::map<std::string, int> seen;
  Executor ex{"omp", [&](const Case& c, const std::string&) {
                int inside = 0;
#pragma omp parallel
                {
#pragma omp single
                  inside = omp_get_num_threads();
                }
                std::lock_guard<std::mutex> lock(m);
                seen[c.id] = inside;
                return json{{"omp", inside}};
              }};
  const int caller = omp_get_max_threads();
  RunOptions opt;
  opt.jobs = 1;
  opt.omp_threads = 3;
  run_batch({cases[0], cases[1]}, out.str(), opt, ex);
  EXPECT_EQ(seen[cases[0].id], 3);
  EXPECT_EQ(omp_get_max_threads(), caller);  // restored on the calling thread
  opt.jobs = 2;
  opt.omp_threads = 0;  // automatic: max(1, cores / jobs)
  fs::remove_all(out.str());
  run_batch(cases, out.str(), opt, ex);
  const int expected = threads_per_case(2, omp_get_num_procs());
  for (const Case& c : cases) EXPECT_EQ(seen[c.id], expected) << c.id;
  EXPECT_EQ(read_record(out.str(), cases[0])["threads"]["omp_per_case"], expected);
  EXPECT_EQ(read_record(out.str(), cases[0])["threads"]["jobs"], 2);
}

TEST(Runner, ShardRunsOnlyItsSlice) {
  test::TempDir out;
  const std::vector<Case> cases = make_cases();
  std::atomic<int> calls{0};
  std::mutex m;
  std::set<std::string> all;
  for (std::size_t i = 0; i < 3; ++i) {
    std::set<std::string> ran;
    RunOptions opt;
    opt.shard = {i, 3};
    const BatchResult r = run_batch(cases, out.str(), opt, counting_executor(calls, m, ran));
    EXPECT_EQ(r.cases.size(), 8u);
    EXPECT_EQ(ran.size(), 8u);
    for (const auto& id : ran) EXPECT_TRUE(all.insert(id).second) << id;
  }
  EXPECT_EQ(all.size(), cases.size());
  RunOptions zero_jobs;
  zero_jobs.jobs = 0;
  EXPECT_THROW(run_batch(cases, out.str(), zero_jobs, counting_executor(calls, m, all)), InvalidInputError);
  RunOptions bad_shard;
  bad_shard.shard = {2, 2};
  EXPECT_THROW(run_batch(cases, out.str(), bad_shard, counting_executor(calls, m, all)), InvalidInputError);
  RunOptions bad_omp;
  bad_omp.omp_threads = -1;
  EXPECT_THROW(run_batch(cases, out.str(), bad_omp, counting_executor(calls, m, all)), InvalidInputError);
  EXPECT_THROW(run_batch(cases, out.str(), {}, Executor{"none", {}}), InvalidInputError);
}


// ---- Work units: cases sharing a group key run on one worker, in sequence (shared-work reuse).

/// The key the grouped tests share work by: model, noise and seed (the 2 parameter sets of
/// make_cases() share it: 12 groups of 2 cases).
std::string input_key(const Case& c) {
  return c.model.name + "/" + noise_label(c.noise) + "/" + std::to_string(c.seed);
}

/// The shared value of a group: determined by the key (content-addressed).
double shared_value(const Case& c) { return 1.0 + c.noise * 100 + static_cast<double>(c.seed) * 1e-3; }

/// An executor that takes its shared value from a WorkerMemo and logs, per case, the worker
/// thread and a start/end sequence number.
struct GroupedRun {
  WorkerMemo<double> memo;
  std::atomic<int> seq{0};
  std::mutex m;
  std::map<std::string, std::thread::id> thread_of;
  std::map<std::string, std::pair<int, int>> span_of;
  Executor executor(bool grouped) {
    Executor ex{"fake-1", [this](const Case& c, const std::string& dir) {
                  const int start = seq++;
                  const auto e = memo.get(input_key(c), [&] { return shared_value(c); });
                  test::write_file(dir + "/output.txt", c.id + "\n");
                  json r = fake_result(c);
                  r["shared"] = *e.value;
                  r["shared_reused"] = !e.computed;
                  const int end = seq++;
                  std::lock_guard<std::mutex> lock(m);
                  thread_of[c.id] = std::this_thread::get_id();
                  span_of[c.id] = {start, end};
                  return r;
                }};
    if (grouped) ex.group_key = input_key;
    return ex;
  }
};

TEST(Runner, GroupWorkUnitsKeepsFirstAppearanceOrder) {
  const std::vector<Case> cases = make_cases();
  std::vector<std::size_t> all(cases.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto units = group_work_units(cases, all, input_key);
  ASSERT_EQ(units.size(), 12u);  // 2 models x 3 noise x 2 seeds
  std::size_t total = 0;
  std::set<std::size_t> seen;
  for (const auto& u : units) {
    ASSERT_EQ(u.size(), 2u);
    EXPECT_LT(u[0], u[1]);  // the order of `cases` inside a unit
    EXPECT_EQ(input_key(cases[u[0]]), input_key(cases[u[1]]));
    total += u.size();
    seen.insert(u.begin(), u.end());
  }
  EXPECT_EQ(total, cases.size());
  EXPECT_EQ(seen.size(), cases.size());
  for (std::size_t i = 1; i < units.size(); ++i) EXPECT_LT(units[i - 1][0], units[i][0]);  // by first case
  // No key function, an empty key, or a throwing key function: one unit per case.
  EXPECT_EQ(group_work_units(cases, all, {}).size(), cases.size());
  EXPECT_EQ(group_work_units(cases, all, [](const Case&) { return std::string(); }).size(), cases.size());
  const auto throwing = [](const Case& c) -> std::string {
    if (c.seed == 2) throw InvalidInputError("bad case");
    return input_key(c);
  };
  EXPECT_EQ(group_work_units(cases, all, throwing).size(), 6u + 12u);  // 6 groups of seed 1 + 12 singles
  // Only the given positions, in their order.
  const auto some = group_work_units(cases, {5, 1, 0}, input_key);
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0], (std::vector<std::size_t>{5}));
  EXPECT_EQ(some[1], (std::vector<std::size_t>{1, 0}));
}

TEST(Runner, GroupedCasesComputeTheSharedWorkOnceOnOneWorkerInOrder) {
  test::TempDir out_grouped, out_plain;
  const std::vector<Case> cases = make_cases();
  GroupedRun grouped, plain;
  RunOptions opt;
  opt.jobs = 3;
  ASSERT_TRUE(run_batch(cases, out_grouped.str(), opt, grouped.executor(true)).all_ok());
  ASSERT_TRUE(run_batch(cases, out_plain.str(), opt, plain.executor(false)).all_ok());
  // Computed once per key (12 keys), reused by the other case of each key.
  EXPECT_EQ(grouped.memo.computations(), 12u);
  EXPECT_EQ(grouped.memo.hits(), 12u);
  std::map<std::string, std::vector<std::size_t>> by_key;
  for (std::size_t i = 0; i < cases.size(); ++i) by_key[input_key(cases[i])].push_back(i);
  for (const auto& [key, members] : by_key) {
    ASSERT_EQ(members.size(), 2u);
    const Case& a = cases[members[0]];
    const Case& b = cases[members[1]];
    EXPECT_EQ(grouped.thread_of[a.id], grouped.thread_of[b.id]) << key;  // one worker
    EXPECT_LT(grouped.span_of[a.id].second, grouped.span_of[b.id].first) << key;  // in sequence, in order
    EXPECT_FALSE(read_record(out_grouped.str(), a)["shared_reused"].get<bool>());
    EXPECT_TRUE(read_record(out_grouped.str(), b)["shared_reused"].get<bool>());
  }
  // The same numbers as without the reuse.
  for (const Case& c : cases) {
    json g = without_run_details(read_record(out_grouped.str(), c));
    json p = without_run_details(read_record(out_plain.str(), c));
    EXPECT_EQ(g["shared"].get<double>(), shared_value(c));
    g.erase("shared_reused");
    p.erase("shared_reused");
    EXPECT_EQ(g, p) << c.id;
  }
}

TEST(Runner, ResumedGroupedBatchRecomputesOnlyTheMissingCases) {
  test::TempDir out;
  const std::vector<Case> cases = make_cases();
  RunOptions opt;
  opt.jobs = 2;
  {
    GroupedRun first;
    ASSERT_TRUE(run_batch(cases, out.str(), opt, first.executor(true)).all_ok());
  }
  std::map<std::string, json> before;
  for (const Case& c : cases) before[c.id] = without_run_details(read_record(out.str(), c));
  // Lose the second case of one group, the first case of another, and both cases of a third.
  const auto units = group_work_units(cases, [&] {
    std::vector<std::size_t> all(cases.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return all;
  }(), input_key);
  const std::vector<std::size_t> lost = {units[0][1], units[4][0], units[7][0], units[7][1]};
  for (std::size_t k : lost) fs::remove(out / (cases[k].id + "/case.json"));
  GroupedRun resumed;
  const BatchResult r = run_batch(cases, out.str(), opt, resumed.executor(true));
  EXPECT_TRUE(r.all_ok());
  EXPECT_EQ(r.ran, 4u);
  EXPECT_EQ(r.reused, 20u);
  EXPECT_EQ(resumed.span_of.size(), 4u);
  for (std::size_t k : lost) EXPECT_EQ(resumed.span_of.count(cases[k].id), 1u) << cases[k].id;
  // Three keys touched: computed once each; the complete lost group reuses within itself.
  EXPECT_EQ(resumed.memo.computations(), 3u);
  EXPECT_EQ(resumed.memo.hits(), 1u);
  for (const Case& c : cases) {
    json now = without_run_details(read_record(out.str(), c));
    json then = before[c.id];
    now.erase("shared_reused");
    then.erase("shared_reused");
    EXPECT_EQ(now, then) << c.id;
  }
}

TEST(WorkerMemo, KeepsOneEntryPerThreadAndRecomputesOnKeyChange) {
  WorkerMemo<int> memo;
  int computed = 0;
  const auto make = [&](int v) { return [&computed, v] { ++computed; return v; }; };
  EXPECT_TRUE(memo.get("a", make(1)).computed);
  const auto hit = memo.get("a", make(99));
  EXPECT_FALSE(hit.computed);
  EXPECT_EQ(*hit.value, 1);
  EXPECT_EQ(*memo.get("b", make(2)).value, 2);  // replaces "a" on this thread
  EXPECT_EQ(*memo.get("a", make(3)).value, 3);  // "a" was evicted: computed again
  EXPECT_EQ(computed, 3);
  // Another thread has its own slot: "a" is computed there too.
  std::thread t([&] { EXPECT_TRUE(memo.get("a", make(4)).computed); });
  t.join();
  EXPECT_EQ(memo.computations(), 4u);
  EXPECT_EQ(memo.hits(), 1u);
  // A throwing computation stores nothing and propagates.
  EXPECT_THROW(memo.get("c", []() -> int { throw InvalidInputError("no"); }), InvalidInputError);
  EXPECT_EQ(*memo.get("a", make(5)).value, 3);  // this thread's slot still holds "a"
  EXPECT_EQ(memo.computations(), 4u);
}

}  // namespace
}  // namespace rfeps::batch
