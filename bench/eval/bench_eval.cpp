// Benchmarks of the evaluation module: one full mesh evaluation with METRICS.md's conventions
// (100K samples a side, CD/F1/NC/ECD/EF1, the GT-vs-GT ceiling, mesh health, OCD/OECD of a 100K
// point set, `samples` mode) and the Embree closest-point queries.
#include "core/random.h"
#include "eval/closest_point.h"
#include "eval/metrics.h"
#include "gt/sampling.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <array>
#include <map>

namespace {

using rfeps::Points;
using rfeps::TriangleMesh;

// Closed cube [-s/2, s/2]^3, each face an n x n grid of quads split in two triangles, welded,
// outward-oriented. `jitter` displaces every vertex by a deterministic pseudo-random offset.
TriangleMesh make_cube(double s, int n, double jitter = 0.0, std::uint64_t seed = 7) {
  TriangleMesh m;
  std::map<std::array<int, 3>, int> id;
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  auto vertex = [&](std::array<int, 3> c) {
    auto it = id.find(c);
    if (it != id.end()) return it->second;
    const int k = static_cast<int>(V.size());
    id.emplace(c, k);
    V.emplace_back(s * (c[0] / double(n) - 0.5), s * (c[1] / double(n) - 0.5), s * (c[2] / double(n) - 0.5));
    return k;
  };
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const int u = (d + 1) % 3, v = (d + 2) % 3;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          auto at = [&](int i, int j) {
            std::array<int, 3> c{};
            c[d] = side ? n : 0;
            c[u] = i;
            c[v] = j;
            return vertex(c);
          };
          const int p00 = at(a, b), p10 = at(a + 1, b), p11 = at(a + 1, b + 1), p01 = at(a, b + 1);
          if (side) {
            F.emplace_back(p00, p10, p11);
            F.emplace_back(p00, p11, p01);
          } else {
            F.emplace_back(p00, p11, p10);
            F.emplace_back(p00, p01, p11);
          }
        }
    }
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) {
    rfeps::SplitMix64 rng(rfeps::derive_seed(seed, 1, i));
    Eigen::Vector3d off(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    m.V.row(static_cast<Eigen::Index>(i)) = (V[i] + 2 * jitter * off).transpose();
  }
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  return m;
}

rfeps::FeatureCurves cube_edges(double s) {
  rfeps::FeatureCurves c;
  const double h = s / 2;
  for (int d = 0; d < 3; ++d)
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        Points P(2, 3);
        const int u = (d + 1) % 3, v = (d + 2) % 3;
        for (int e = 0; e < 2; ++e) {
          P(e, d) = e ? h : -h;
          P(e, u) = a ? h : -h;
          P(e, v) = b ? h : -h;
        }
        c.curves.push_back(P);
      }
  return c;
}

struct Fixture {
  TriangleMesh gt = make_cube(1.0, 20);
  TriangleMesh rec = make_cube(1.0, 60, 0.002);  // a reconstruction-like mesh: 43,200 faces
  rfeps::FeatureCurves curves = cube_edges(1.0);
  Points points;
  Fixture() {
    auto s = rfeps::gt::sample_surface(gt, 100000, 5);
    rfeps::gt::add_gaussian_noise(s.P, 0.002, 6);
    points = s.P;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_FullEvaluation(benchmark::State& state) {
  const Fixture& f = fixture();
  rfeps::eval::EvalParams p;  // METRICS.md defaults: 100K samples, samples mode, ceiling, health
  p.mode = state.range(0) ? rfeps::eval::DistanceMode::Surface : rfeps::eval::DistanceMode::Samples;
  rfeps::eval::EvalInputs in;
  in.gt = &f.gt;
  in.reconstruction = &f.rec;
  in.points = &f.points;
  in.gt_features = &f.curves;
  for (auto _ : state) {
    auto r = rfeps::eval::evaluate(in, p);
    benchmark::DoNotOptimize(r.reconstruction->cd);
  }
  state.SetLabel(state.range(0) ? "surface mode" : "samples mode");
}
BENCHMARK(BM_FullEvaluation)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FullEvaluationWithoutPoints(benchmark::State& state) {
  const Fixture& f = fixture();
  rfeps::eval::EvalParams p;
  rfeps::eval::EvalInputs in;
  in.gt = &f.gt;
  in.reconstruction = &f.rec;
  for (auto _ : state) {
    auto r = rfeps::eval::evaluate(in, p);
    benchmark::DoNotOptimize(r.reconstruction->cd);
  }
}
BENCHMARK(BM_FullEvaluationWithoutPoints)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClosestPointBuild(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    rfeps::eval::ClosestPointIndex idx(f.rec);
    benchmark::DoNotOptimize(&idx);
  }
  state.counters["faces"] = static_cast<double>(f.rec.F.rows());
}
BENCHMARK(BM_ClosestPointBuild)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClosestPointQueries(benchmark::State& state) {
  const Fixture& f = fixture();
  const rfeps::eval::ClosestPointIndex idx(f.rec);
  for (auto _ : state) {
    auto cp = idx.query_all(f.points);
    benchmark::DoNotOptimize(cp.distance.data());
  }
  state.SetItemsProcessed(state.iterations() * f.points.rows());
}
BENCHMARK(BM_ClosestPointQueries)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// main(): bench/bench_main.cpp (rfeps::bench_main).
