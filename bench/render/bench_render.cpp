// `rfeps_bench_render`: issue 21's speed target, an 800x600 picture of a 100K-face mesh, here a
// geodesic sphere of 327,680 faces (more than the target asks; the BVH build is part of every
// picture), and the block with its feature lines, plus the error map of that sphere against a larger
// one and the splats of a 50K-point cloud. Wall time (UseRealTime): the ray casting is multi-threaded.
#include "gt/shapes.h"
#include "render/image.h"
#include "render/render.h"

#include <benchmark/benchmark.h>

namespace {

using namespace rfeps;

const gt::ShapeModel& sphere() {
  static const gt::ShapeModel s = gt::make_sphere(0.5, 2e-5);  // 327,680 faces
  return s;
}

void BM_RenderMesh800x600(benchmark::State& state) {
  const TriangleMesh& m = sphere().mesh;
  const render::Camera cam = render::make_camera(render::View::Iso, render::framing_of(m.V), 800, 600);
  for (auto _ : state) benchmark::DoNotOptimize(render::render_mesh(m, cam));
  state.counters["faces"] = static_cast<double>(m.F.rows());
}
BENCHMARK(BM_RenderMesh800x600)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderMeshAndPng800x600(benchmark::State& state) {
  const TriangleMesh& m = sphere().mesh;
  const render::Camera cam = render::make_camera(render::View::Iso, render::framing_of(m.V), 800, 600);
  for (auto _ : state) benchmark::DoNotOptimize(render::encode_png(render::render_mesh(m, cam)));
  state.counters["faces"] = static_cast<double>(m.F.rows());
}
BENCHMARK(BM_RenderMeshAndPng800x600)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderBlockWithFeatureLines(benchmark::State& state) {
  const gt::ShapeModel b = gt::make_shape("block");
  const render::Camera cam = render::make_camera(render::View::Iso, render::framing_of(b.mesh.V), 800, 600);
  for (auto _ : state) benchmark::DoNotOptimize(render::render_mesh(b.mesh, cam, {}, nullptr, &b.features));
}
BENCHMARK(BM_RenderBlockWithFeatureLines)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ErrorValues(benchmark::State& state) {
  const TriangleMesh& m = sphere().mesh;
  const TriangleMesh gt = gt::make_sphere(0.55, 1e-4).mesh;
  for (auto _ : state) benchmark::DoNotOptimize(render::error_values(m, gt));
}
BENCHMARK(BM_ErrorValues)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderPoints50K(benchmark::State& state) {
  const TriangleMesh& m = sphere().mesh;
  PointCloud c;
  c.P = m.V.topRows(std::min<Eigen::Index>(50000, m.V.rows()));
  const render::Camera cam = render::make_camera(render::View::Iso, render::framing_of(m.V), 800, 600);
  for (auto _ : state) benchmark::DoNotOptimize(render::render_points(c, cam, render::PointColour::Plain));
  state.counters["points"] = static_cast<double>(c.P.rows());
}
BENCHMARK(BM_RenderPoints50K)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
