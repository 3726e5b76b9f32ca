// The main() of the Google Benchmark executables: benchmark_main's, after the allocator tuning of
// the rfeps executable (core/allocator.h), so that the benchmarks time what `rfeps` runs.
#include "core/allocator.h"

#include <benchmark/benchmark.h>

int main(int argc, char** argv) {
  rfeps::tune_allocator();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
