// Benchmarks of point-cloud I/O: write and read of a PLY with positions, normals and labels
// (binary little-endian and ASCII), 100K points, into the system temporary folder.
#include "core/io.h"
#include "core/random.h"

#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

namespace {

rfeps::PointCloud make_cloud(int n) {
  rfeps::SplitMix64 rng(7);
  rfeps::PointCloud c;
  c.P.resize(n, 3);
  c.N.resize(n, 3);
  c.labels.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    c.P.row(i) << rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5;
    Eigen::RowVector3d v(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    c.N.row(i) = v.normalized();
    c.labels[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i % 3);
  }
  return c;
}

std::string temp_file(const char* ext) {
  return (std::filesystem::temp_directory_path() / ("rfeps_bench_io_" + std::to_string(::getpid()) + ext)).string();
}

void BM_write_ply(benchmark::State& st, bool binary) {
  const rfeps::PointCloud c = make_cloud(static_cast<int>(st.range(0)));
  const std::string f = temp_file(binary ? ".bin.ply" : ".ascii.ply");
  const auto e = binary ? rfeps::PlyEncoding::BinaryLittleEndian : rfeps::PlyEncoding::Ascii;
  for (auto _ : st) rfeps::write_point_cloud(f, c, e);
  std::filesystem::remove(f);
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void BM_read_ply(benchmark::State& st, bool binary) {
  const rfeps::PointCloud c = make_cloud(static_cast<int>(st.range(0)));
  const std::string f = temp_file(binary ? ".bin.ply" : ".ascii.ply");
  rfeps::write_point_cloud(f, c, binary ? rfeps::PlyEncoding::BinaryLittleEndian : rfeps::PlyEncoding::Ascii);
  for (auto _ : st) benchmark::DoNotOptimize(rfeps::read_point_cloud(f));
  std::filesystem::remove(f);
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

}  // namespace

BENCHMARK_CAPTURE(BM_write_ply, binary, true)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_read_ply, binary, true)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_write_ply, ascii, false)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_read_ply, ascii, false)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();

// main(): bench/bench_main.cpp (rfeps::bench_main).
