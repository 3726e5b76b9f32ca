// Google Benchmark reproduction of the paper's runtime table (Table tab:time): each stage of the
// pipeline on the built-in block model at #V = 10K, 30K, 50K, 70K, 100K points (0.5% noise, seeded),
// plus 250K, 500K, 1M when RFEPS_BENCH_LARGE=1. RFEPS_BENCH_CONFIG=<pipeline config JSON> replaces
// the consolidation defaults. RFEPS_BENCH_NOISE=<level> changes the noise level
// (fraction of the bounding-box diagonal, e.g. 0 for clean input; default 0.005). Every stage's input is produced by the previous
// stages once per size, outside the timed region, so each figure times one stage alone:
//   T1 denoise (step 1), T2 edge zone (step 2), T3 normal regularization (step 3),
//   T4 point refinement (step 4, with the re-estimation of off-edge normals that consolidate()
//   times with it), T5 edge points (step 5), SPR base surface (step 6), RPD restricted power dual
//   + repair (step 7, as reconstruct() times it), Total = consolidate() + reconstruct() on the raw
//   cloud (includes step 0, the neighbourhoods, and the feature-line extraction, which no row has).
// Wall time (UseRealTime), milliseconds. Run via scripts/bench_paper_table.sh.
// Memory (RFEPS_BENCH_MEMORY=1 only, scripts/bench_memory.sh): every benchmark also reports
// peak_bytes, the most resident memory the stage added above what the process held before it
// (VmHWM, reset through /proc/self/clear_refs, minus VmRSS), and peak_bytes_per_point (over #V).
// Memory mode keeps glibc's default allocator thresholds and trims the heap before each stage, so
// that a stage's allocations are not served from pages an earlier stage freed but kept (which
// core/allocator.h's tuning does on purpose for speed).
#include "core/allocator.h"
#include "config/pipeline_config.h"
#include "core/normalize.h"
#include "core/spatial_order.h"
#include "gt/sampling.h"
#include "gt/shapes.h"
#include "pipeline/consolidate.h"
#include "pipeline/pca_normals.h"
#include "pipeline/reconstruct.h"

#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

namespace {

using namespace rfeps;
using namespace rfeps::pipeline;

/// Noise level (fraction of the bounding-box diagonal): 0.5% as the paper's runs, or RFEPS_BENCH_NOISE.
double noise_level() {
  static const double level = [] {
    const char* v = std::getenv("RFEPS_BENCH_NOISE");
    if (!v || !*v) return 0.005;
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (end == v || *end != '\0' || !(x >= 0 && x < 1)) {
      std::fprintf(stderr, "rfeps_bench_paper_table: RFEPS_BENCH_NOISE='%s' is not a noise level in [0,1)\n", v);
      std::exit(2);
    }
    return x;
  }();
  return level;
}
constexpr std::uint64_t kSeed = 1;

/// The consolidation parameters: the defaults, or the "consolidation" section of the pipeline
/// config JSON named by RFEPS_BENCH_CONFIG (e.g. configs/fixed_radius.json).
const ConsolidationParams& consolidation_params() {
  static const ConsolidationParams params = [] {
    const char* v = std::getenv("RFEPS_BENCH_CONFIG");
    if (!v || !*v) return ConsolidationParams();
    try {
      return config::read_pipeline_config(v).consolidation;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rfeps_bench_paper_table: RFEPS_BENCH_CONFIG: %s\n", e.what());
      std::exit(2);
    }
  }();
  return params;
}

/// Inputs of every stage for one size: steps 0-5 in the normalized frame (as consolidate() runs
/// them), then the consolidated cloud and the base surface in the model frame (as reconstruct()).
struct StageInputs {
  PointCloud raw;  // sampled block with noise, model frame
  Points P;        // normalized positions (step 0 input)
  Points N0;       // input normals, normalized frame (rotation-free scaling: unchanged)
  NeighbourhoodResult nbr;
  DenoiseResult d;
  EdgeZoneResult ez;
  NormalRegularizationResult nr;
  RefinePointsResult rp;
  Points N4;       // normals after step 4's re-estimation (input of step 5)
  PointCloud consolidated;
  double delta = 0;  // spacing of the consolidated cloud (reconstruct()'s automatic delta)
  TriangleMesh base;
};

const StageInputs& inputs(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<StageInputs>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  slot = std::make_unique<StageInputs>();
  StageInputs& s = *slot;
  const gt::ShapeModel m = gt::make_shape("block");
  gt::SurfaceSamples smp = gt::sample_surface(m.mesh, n, kSeed);
  gt::add_gaussian_noise(smp.P, gt::noise_sigma(noise_level(), m.mesh.V), kSeed ^ 0x6e6f697365ULL);  // as `rfeps run`
  s.raw.P = std::move(smp.P);
  s.raw.N = std::move(smp.N);

  const ConsolidationParams& p = consolidation_params();
  s.P = s.raw.P;
  fit_normalization(s.P, Normalization::UnitCube).apply(s.P);
  s.N0 = s.raw.N;
  {  // the processing order consolidate() uses (core/spatial_order.h)
    const std::vector<int> order = morton_order(s.P);
    s.P = permute_rows(s.P, order);
    s.N0 = permute_rows(s.N0, order);
  }
  s.nbr = build_neighbourhoods(s.P, p.neighbourhood);
  s.d = denoise(s.P, s.nbr, p.denoise, s.N0);
  s.ez = edge_zone(s.d.P, s.d.N, s.nbr.nb, p.edge_zone);
  s.nr = regularize_normals(s.d.P, s.d.N, s.nbr.nb, s.ez.in_zone, p.normal_regularization, s.nbr.r);
  s.rp = refine_points(s.d.P, s.nr.N, s.nbr.nb, s.nbr.delta, s.ez.in_zone, p.refine_points);
  s.N4 = s.nr.N;
  renormalize_off_zone(s.rp.P, s.nbr.nb, s.ez.in_zone, p.denoise.sharp_curvature_f, s.N4);
  s.consolidated = consolidate(s.raw, p).cloud;
  s.delta = ReconstructionParams{}.resolved_delta(s.consolidated.P);
  s.base = base_surface(s.consolidated, ReconstructionParams{}.base, s.delta).mesh;
  return s;
}

std::size_t size_of(const benchmark::State& st) { return static_cast<std::size_t>(st.range(0)); }

/// A field of /proc/self/status in bytes ("VmRSS", "VmHWM"); -1 where there is none.
double status_bytes(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::string prefix = std::string(key) + ":";
  while (std::getline(f, line))
    if (line.compare(0, prefix.size(), prefix) == 0) return 1024.0 * std::strtod(line.c_str() + prefix.size(), nullptr);
  return -1;
}

bool memory_mode() {
  static const bool on = [] {
    const char* v = std::getenv("RFEPS_BENCH_MEMORY");
    return v && std::strcmp(v, "1") == 0;
  }();
  return on;
}

/// Peak resident memory of one stage (see the file comment): constructed after the stage's inputs
/// exist, it trims the heap, resets the high-water mark and records the resident size; its
/// destructor sets the counters.
class PeakMeter {
 public:
  PeakMeter(benchmark::State& st, std::size_t points) : st_(st), points_(points) {
    if (!memory_mode()) return;  // the runtime table's runs keep their allocator state and no counters
    malloc_trim(0);
    std::ofstream("/proc/self/clear_refs") << "5";  // resets VmHWM to the current VmRSS (Linux >= 4.0)
    base_ = status_bytes("VmRSS");
  }
  ~PeakMeter() {
    if (base_ < 0) return;  // not in memory mode (or no /proc)
    const double hwm = status_bytes("VmHWM");
    if (hwm < 0) return;
    const double peak = std::max(0.0, hwm - base_);
    st_.counters["peak_bytes"] = peak;
    st_.counters["peak_bytes_per_point"] = peak / static_cast<double>(points_);
  }
  PeakMeter(const PeakMeter&) = delete;
  PeakMeter& operator=(const PeakMeter&) = delete;

 private:
  benchmark::State& st_;
  std::size_t points_;
  double base_ = -1;
};

void T1_denoise(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const DenoiseParams p;
  for (auto _ : st) benchmark::DoNotOptimize(denoise(s.P, s.nbr, p, s.N0));
  st.counters["lbfgs_iterations"] = s.d.iterations;  // of the cached run (same input and params)
  st.counters["mean_neighbours"] = static_cast<double>(s.nbr.nb.index.size()) / static_cast<double>(s.P.rows());  // mean r-ball size
}

void T2_edge_zone(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const EdgeZoneParams p;
  for (auto _ : st) benchmark::DoNotOptimize(edge_zone(s.d.P, s.d.N, s.nbr.nb, p));
  st.counters["edge_zone"] = static_cast<double>(s.ez.count);
  st.counters["edge_zone_fraction"] = static_cast<double>(s.ez.count) / static_cast<double>(s.P.rows());
}

void T3_normal_regularization(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const NormalRegularizationParams p;
  for (auto _ : st) benchmark::DoNotOptimize(regularize_normals(s.d.P, s.d.N, s.nbr.nb, s.ez.in_zone, p, s.nbr.r));
}

void T4_refine_points(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const ConsolidationParams& cp = consolidation_params();
  for (auto _ : st) {
    st.PauseTiming();
    Points N = s.nr.N;  // the re-estimation below overwrites it
    st.ResumeTiming();
    RefinePointsResult rp = refine_points(s.d.P, N, s.nbr.nb, s.nbr.delta, s.ez.in_zone, cp.refine_points);
    if (cp.renormalize_after_refinement)  // as consolidate() times it with step 4
      renormalize_off_zone(rp.P, s.nbr.nb, s.ez.in_zone, cp.denoise.sharp_curvature_f, N);
    benchmark::DoNotOptimize(rp.P.data());
    benchmark::DoNotOptimize(N.data());
  }
  st.counters["lbfgs_iterations"] = s.rp.iterations;  // of the cached run (same input and params)
}

void T5_edge_points(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const EdgePointsParams& p = consolidation_params().edge_points;
  std::size_t filled = 0;
  for (auto _ : st) {  // equa:6 and the gap filling, as consolidate() times them
    EdgePointsResult ep = edge_points_step(s.rp.P, s.N4, s.nbr.nb, s.ez.in_zone, s.nbr.delta, s.nbr.r, p);
    filled = ep.filled;
    benchmark::DoNotOptimize(ep.P.data());
  }
  st.counters["edge_zone"] = static_cast<double>(s.ez.count);
  st.counters["filled"] = static_cast<double>(filled);
}

void SPR_base_surface(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const BaseSurfaceParams p = ReconstructionParams{}.base;
  for (auto _ : st) {
    BaseSurfaceResult r = base_surface(s.consolidated, p, s.delta);
    benchmark::DoNotOptimize(r.mesh.F.data());
  }
  st.counters["points"] = static_cast<double>(s.consolidated.size());
}

void RPD_power_diagram(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const ReconstructionParams p;
  bool valid = false;
  for (auto _ : st) {  // restricted power dual + repair, as reconstruct() times rpd + repair
    RestrictedDual d = restricted_power_dual(s.consolidated.P, s.consolidated.labels, s.base, s.delta, p.power);
    TriangleMesh m;
    m.V = s.consolidated.P;
    m.F = std::move(d.F);
    repair_mesh(m, p.repair);
    std::vector<int> index;
    remove_unreferenced_vertices(m, &index);
    valid = check_mesh(m).valid();
    benchmark::DoNotOptimize(m.F.data());
  }
  st.counters["valid"] = valid ? 1 : 0;
}

void Total_pipeline(benchmark::State& st) {
  const StageInputs& s = inputs(size_of(st));
  const PeakMeter meter(st, size_of(st));
  const ConsolidationParams& cp = consolidation_params();
  const ReconstructionParams rp;
  for (auto _ : st) {
    ConsolidationResult c = consolidate(s.raw, cp);
    ReconstructionResult r = reconstruct(c.cloud, rp);
    benchmark::DoNotOptimize(r.mesh.F.data());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (!memory_mode()) rfeps::tune_allocator();
  std::vector<std::int64_t> sizes = {10000, 30000, 50000, 70000, 100000};
  const char* large = std::getenv("RFEPS_BENCH_LARGE");
  if (large && std::strcmp(large, "1") == 0) sizes.insert(sizes.end(), {250000, 500000, 1000000});
  using Fn = void (*)(benchmark::State&);
  const std::pair<const char*, Fn> families[] = {
      {"T1_denoise", T1_denoise},
      {"T2_edge_zone", T2_edge_zone},
      {"T3_normal_regularization", T3_normal_regularization},
      {"T4_refine_points", T4_refine_points},
      {"T5_edge_points", T5_edge_points},
      {"SPR_base_surface", SPR_base_surface},
      {"RPD_power_diagram", RPD_power_diagram},
      {"Total_pipeline", Total_pipeline},
  };
  for (const auto& [name, fn] : families) {
    benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark(name, fn);
    for (std::int64_t n : sizes) b->Arg(n);
    b->UseRealTime()->Unit(benchmark::kMillisecond);
  }
  benchmark::AddCustomContext("noise_level", std::to_string(noise_level()));
  benchmark::AddCustomContext("memory_mode", memory_mode() ? "1" : "0");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
