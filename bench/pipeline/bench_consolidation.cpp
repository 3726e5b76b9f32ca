// Google Benchmark of each consolidation stage (paper steps 0-5) on the block model at 50K
// points (the paper's Table tab:time setting), clean and at 0.5% noise. Each stage's input is
// produced once, outside the timed region. Run:
//   bench_consolidation --benchmark_filter=... [--benchmark_repetitions=5]
#include "core/normalize.h"
#include "pipeline/consolidate.h"
#include "tests/pipeline/analytic_shapes.h"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

namespace {

using namespace rfeps;
using namespace rfeps::pipeline;

// Inputs of every stage for one (n, noise) setting, in the paper's frame.
struct StageInputs {
  Points P;
  NeighbourhoodResult nbr;
  DenoiseResult d;
  EdgeZoneResult ez;
  NormalRegularizationResult nr;
  RefinePointsResult rp;
};

const StageInputs& inputs(std::size_t n, int noise_permille) {
  static std::map<std::pair<std::size_t, int>, std::unique_ptr<StageInputs>> cache;
  auto& slot = cache[{n, noise_permille}];
  if (!slot) {
    slot = std::make_unique<StageInputs>();
    StageInputs& s = *slot;
    // The L-shaped block of the tests (convex and concave 90-degree edges).
    const test::SampledShape smp = test::sample(test::lblock(), n, noise_permille / 1000.0, 7);
    s.P = smp.cloud.P;
    fit_normalization(s.P, Normalization::UnitCube).apply(s.P);
    const ConsolidationParams p;
    s.nbr = build_neighbourhoods(s.P, p.neighbourhood);
    s.d = denoise(s.P, s.nbr, p.denoise);
    s.ez = edge_zone(s.d.P, s.d.N, s.nbr.nb, p.edge_zone);
    s.nr = regularize_normals(s.d.P, s.d.N, s.nbr.nb, s.ez.in_zone, p.normal_regularization, s.nbr.r);
    s.rp = refine_points(s.d.P, s.nr.N, s.nbr.nb, s.nbr.delta, s.ez.in_zone, p.refine_points);
  }
  return *slot;
}

void BM_OutlierRemoval(benchmark::State& st) {  // before step 0 (pipeline/outlier_removal.h)
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  for (auto _ : st) benchmark::DoNotOptimize(find_outliers(s.P));
}
void BM_Neighbourhoods(benchmark::State& st) {
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  for (auto _ : st) benchmark::DoNotOptimize(build_neighbourhoods(s.P, NeighbourhoodParams()));
}
void BM_Denoise(benchmark::State& st) {  // T1
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  for (auto _ : st) benchmark::DoNotOptimize(denoise(s.P, s.nbr, DenoiseParams()));
}
void BM_EdgeZone(benchmark::State& st) {  // T2
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  for (auto _ : st) benchmark::DoNotOptimize(edge_zone(s.d.P, s.d.N, s.nbr.nb, EdgeZoneParams()));
}
void BM_NormalRegularization(benchmark::State& st) {  // T3
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  for (auto _ : st)
    benchmark::DoNotOptimize(regularize_normals(s.d.P, s.d.N, s.nbr.nb, s.ez.in_zone, NormalRegularizationParams(), s.nbr.r));
}
void BM_RefinePoints(benchmark::State& st) {  // T4
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  for (auto _ : st)
    benchmark::DoNotOptimize(refine_points(s.d.P, s.nr.N, s.nbr.nb, s.nbr.delta, s.ez.in_zone, RefinePointsParams()));
}
void BM_EdgePoints(benchmark::State& st) {  // T5
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  const EdgePointsParams p;
  for (auto _ : st) {  // equa:6 and the gap filling, as consolidate() times them
    EdgePointsResult ep = edge_points_step(s.rp.P, s.nr.N, s.nbr.nb, s.ez.in_zone, s.nbr.delta, s.nbr.r, p);
    benchmark::DoNotOptimize(ep.P.data());
  }
}
void BM_Consolidate(benchmark::State& st) {  // steps 0-5 end to end
  const StageInputs& s = inputs(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
  PointCloud in;
  in.P = s.P;
  for (auto _ : st) benchmark::DoNotOptimize(consolidate(in, ConsolidationParams()));
}

// Args: {number of points, noise in per mille of the bounding-box diagonal}.
#define RFEPS_STAGE(fn)                                                                             \
  BENCHMARK(fn)->Args({50000, 0})->Args({50000, 5})->Unit(benchmark::kMillisecond)->UseRealTime()
RFEPS_STAGE(BM_OutlierRemoval);
RFEPS_STAGE(BM_Neighbourhoods);
RFEPS_STAGE(BM_Denoise);
RFEPS_STAGE(BM_EdgeZone);
RFEPS_STAGE(BM_NormalRegularization);
RFEPS_STAGE(BM_RefinePoints);
RFEPS_STAGE(BM_EdgePoints);
// Linearity in the number of points (paper Table tab:time: 10K..100K).
BENCHMARK(BM_Consolidate)
    ->Args({10000, 5})
    ->Args({30000, 5})
    ->Args({50000, 0})
    ->Args({50000, 5})
    ->Args({100000, 5})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

// main(): bench/bench_main.cpp (rfeps::bench_main).
