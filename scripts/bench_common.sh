# Sourced by the benchmark scripts: sets root, build, exe (rfeps_bench_paper_table) and out
# (results/bench) from BUILD_DIR (default build/), and stops when the executable is missing; the
# caller shifts BUILD_DIR off its own arguments.
#   . "$(dirname "$0")/bench_common.sh" "$(basename "$0")" "${1:-}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${2:-$root/build}"
exe="$build/bench/pipeline/rfeps_bench_paper_table"
if [ ! -x "$exe" ]; then
  echo "$1: $exe not found; build it with: cmake --build $build --target rfeps_bench_paper_table" >&2
  exit 1
fi
out="$root/results/bench"
mkdir -p "$out"
