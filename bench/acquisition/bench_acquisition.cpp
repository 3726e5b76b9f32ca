// `rfeps_bench_acquisition`: issue 23's speed target, a 12-view virtual scan giving 50K points of a
// 100K-face mesh (here a geodesic sphere of 327,680 faces, more than the target asks; the BVH build,
// the pilot pass and the full pass are all part of every scan), the same scan of the built-in block,
// and the other acquisition kinds at 50K points. Wall time (UseRealTime): the ray casting is
// multi-threaded.
#include "acquisition/acquisition.h"
#include "gt/shapes.h"

#include <benchmark/benchmark.h>

namespace {

using namespace rfeps;
using nlohmann::json;

const gt::ShapeModel& sphere() {
  static const gt::ShapeModel s = gt::make_sphere(0.5, 2e-5);  // 327,680 faces
  return s;
}

void run(benchmark::State& state, const TriangleMesh& m, const char* spec) {
  const acquisition::AcquisitionSpec s = acquisition::parse_acquisition(json::parse(spec), "bench");
  for (auto _ : state) benchmark::DoNotOptimize(acquisition::acquire(m, 50000, s, 1));
  state.counters["faces"] = static_cast<double>(m.F.rows());
}

void BM_Scan12Views50KSphere(benchmark::State& state) { run(state, sphere().mesh, R"({"kind": "scan", "views": 12})"); }
BENCHMARK(BM_Scan12Views50KSphere)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Scan12Views50KBlock(benchmark::State& state) {
  static const gt::ShapeModel b = gt::make_shape("block");
  run(state, b.mesh, R"({"kind": "scan", "views": 12, "rotation_deg": 0.25, "translation": 0.001})");
}
BENCHMARK(BM_Scan12Views50KBlock)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Outliers50KSphere(benchmark::State& state) { run(state, sphere().mesh, R"({"kind": "outliers", "fraction": 0.05})"); }
BENCHMARK(BM_Outliers50KSphere)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Density50KSphere(benchmark::State& state) { run(state, sphere().mesh, R"({"kind": "density", "ratio": 10})"); }
BENCHMARK(BM_Density50KSphere)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Holes50KSphere(benchmark::State& state) { run(state, sphere().mesh, R"({"kind": "holes", "count": 5})"); }
BENCHMARK(BM_Holes50KSphere)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
