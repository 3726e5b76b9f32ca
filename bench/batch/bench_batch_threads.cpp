// How `rfeps batch` should share the cores between concurrent cases (--jobs) and the OpenMP
// threads inside a case. Each case runs a stand-in for the per-point consolidation stages on
// 50K points: a serial k-d tree build, OpenMP k-nearest neighbourhoods (k = 16), the OpenMP
// spacing estimate, and an OpenMP per-point PCA normal over the neighbourhood. The whole batch
// (8 cases) is timed for each (jobs, OpenMP threads per case) pair.
//
// Run: bench_batch_threads --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include "batch/cases.h"
#include "batch/runner.h"
#include "core/knn.h"
#include "core/random.h"
#include "core/spacing.h"

#include <Eigen/Eigenvalues>
#include <benchmark/benchmark.h>
#include <omp.h>

#include <filesystem>
#include <unistd.h>

namespace {

using namespace rfeps;
using nlohmann::json;

json workload(const batch::Case& c, std::size_t n) {
  Points P(static_cast<Eigen::Index>(n), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    SplitMix64 g(derive_seed(c.seed, 1, static_cast<std::uint64_t>(i)));
    P.row(i) << g.uniform(), g.uniform(), 0.1 * g.uniform();
  }
  const KdTree tree(P);
  const Neighbourhoods nb = tree.knn_all(16);
  const double delta = average_spacing(tree);
  std::vector<double> flatness(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int* j = nb.begin(i); j != nb.end(i); ++j) mean += P.row(*j).transpose();
    mean /= static_cast<double>(nb.count(i));
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
      const Eigen::Vector3d d = P.row(*j).transpose() - mean;
      C += d * d.transpose();
    }
    flatness[i] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues()(0);
  }
  double s = 0;
  for (double f : flatness) s += f;  // serial: thread-count independent
  return {{"delta", delta}, {"flatness", s}};
}

void BM_Batch(benchmark::State& state) {
  const std::size_t jobs = static_cast<std::size_t>(state.range(0));
  const int omp = static_cast<int>(state.range(1));
  const batch::Manifest m = batch::parse_manifest(
      json::parse(R"({"models": [{"name": "a", "shape": "a"}, {"name": "b", "shape": "b"},
                                 {"name": "c", "shape": "c"}, {"name": "d", "shape": "d"}]})"),
      "bench", ".");
  const batch::Experiment x = batch::parse_experiment(json::parse(R"({"noise_levels": [0], "seeds": [1, 2]})"), "bench");
  const std::vector<batch::Case> cases = batch::expand_cases(m, x);
  const std::string out =
      (std::filesystem::temp_directory_path() / ("rfeps_bench_batch_" + std::to_string(::getpid()))).string();
  batch::RunOptions opt;
  opt.jobs = jobs;
  opt.omp_threads = omp;
  const batch::Executor ex{"bench", [](const batch::Case& c, const std::string&) { return workload(c, 50000); }};
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    const batch::BatchResult r = batch::run_batch(cases, out, opt, ex);
    if (!r.all_ok()) state.SkipWithError("a case failed");
  }
  std::filesystem::remove_all(out);
  state.counters["cases"] = static_cast<double>(cases.size());
  state.counters["cores"] = omp_get_num_procs();
}

}  // namespace

BENCHMARK(BM_Batch)
    ->ArgNames({"jobs", "omp"})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Args({4, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// main(): bench/bench_main.cpp (rfeps::bench_main).
