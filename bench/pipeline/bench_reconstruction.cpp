// Benchmarks of the reconstruction (steps 6-7) on the clean cube with exact edge points:
// base surface (screened Poisson, depth 7 and 8) and restricted power diagram + dual, at
// 10K/50K/100K points. Real (wall) time: the stages are multi-threaded.
#include "pipeline/base_surface.h"
#include "pipeline/power_diagram.h"
#include "pipeline/reconstruct.h"
#include "tests/pipeline/recon_fixtures.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>

using namespace rfeps;
using namespace rfeps::pipeline;

namespace {

struct Input {
  PointCloud cloud;
  double delta = 0;
};

const Input& cube_input(std::size_t n) {
  static std::map<std::size_t, Input> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    Input in;
    in.cloud = test::cube_cloud(n, 1, &in.delta);
    it = cache.emplace(n, std::move(in)).first;
  }
  return it->second;
}

void BM_BaseSurface(benchmark::State& state) {
  const Input& in = cube_input(static_cast<std::size_t>(state.range(0)));
  BaseSurfaceParams p;
  p.depth = static_cast<int>(state.range(1));
  p.threads = static_cast<int>(state.range(2));
  for (auto _ : state) {
    BaseSurfaceResult r = base_surface(in.cloud, p, in.delta);
    benchmark::DoNotOptimize(r.mesh.F.data());
  }
  state.counters["points"] = static_cast<double>(in.cloud.size());
}

void BM_RestrictedDual(benchmark::State& state) {
  const Input& in = cube_input(static_cast<std::size_t>(state.range(0)));
  BaseSurfaceParams bp;
  bp.depth = static_cast<int>(state.range(1));
  const TriangleMesh base = base_surface(in.cloud, bp, in.delta).mesh;
  double proj = 0, tri = 0, dual = 0;
  for (auto _ : state) {
    RestrictedDual d = restricted_power_dual(in.cloud.P, in.cloud.labels, base, in.delta, PowerDiagramParams{});
    proj += d.seconds_projection;
    tri += d.seconds_triangulation;
    dual += d.seconds_dual;
    benchmark::DoNotOptimize(d.F.data());
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["projection_s"] = proj / it;
  state.counters["regular_tri_s"] = tri / it;
  state.counters["dual_s"] = dual / it;
}

/// Distance from p to the surface of the cube [-0.5,0.5]^3.
double cube_distance(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p.cwiseAbs() - Eigen::Vector3d::Constant(0.5);
  if ((q.array() <= 0).all()) return -q.maxCoeff();
  return q.cwiseMax(0.0).norm();
}

/// Full steps 6-7 on the cube; args: points, depth, noise in 1e-4 of the diagonal. Counters give
/// what the depth does to the result: validity, repairs, faces straddling a cube edge, and the
/// mean distance of face centroids to the true cube (clean input: 0 for faces inside a face).
void BM_Reconstruct(benchmark::State& state) {
  Input in = cube_input(static_cast<std::size_t>(state.range(0)));
  const double noise = static_cast<double>(state.range(2)) * 1e-4;
  if (noise > 0) gt::add_gaussian_noise(in.cloud.P, gt::noise_sigma(noise, in.cloud.P), 99);
  ReconstructionParams p;
  p.base.depth = static_cast<int>(state.range(1));
  double spr = 0, rpd = 0, rep = 0;
  ReconstructionResult r;
  for (auto _ : state) {
    r = reconstruct(in.cloud, p);
    spr += r.spr_seconds;
    rpd += r.rpd_seconds;
    rep += r.repair_seconds;
    benchmark::DoNotOptimize(r.mesh.F.data());
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["spr_s"] = spr / it;
  state.counters["rpd_s"] = rpd / it;
  state.counters["repair_s"] = rep / it;
  state.counters["valid"] = r.valid ? 1 : 0;
  state.counters["repairs"] = r.repair.changes();
  state.counters["multi_hit"] = r.dual_stats.multi_hit_facets;
  state.counters["straddle"] = test::straddling_faces(r.mesh);
  double dist = 0;
  for (Eigen::Index f = 0; f < r.mesh.F.rows(); ++f)
    dist += cube_distance((r.mesh.V.row(r.mesh.F(f, 0)) + r.mesh.V.row(r.mesh.F(f, 1)) + r.mesh.V.row(r.mesh.F(f, 2))).transpose() / 3.0);
  state.counters["centroid_dist_1e4"] = 1e4 * dist / static_cast<double>(std::max<Eigen::Index>(1, r.mesh.F.rows()));
  state.counters["feature_len"] = r.features.total_length();
}

}  // namespace

BENCHMARK(BM_BaseSurface)->ArgsProduct({{10000, 50000, 100000}, {6, 7, 8}, {1}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RestrictedDual)->ArgsProduct({{10000, 50000, 100000}, {6}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Reconstruct)->ArgsProduct({{50000}, {5, 6, 7, 8}, {0, 25}})->Unit(benchmark::kMillisecond)->UseRealTime();
