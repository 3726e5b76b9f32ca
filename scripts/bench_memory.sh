#!/usr/bin/env bash
# Peak memory per stage (issue 24): rfeps_bench_paper_table in memory mode (RFEPS_BENCH_MEMORY=1:
# glibc's default allocator, heap trimmed and the high-water mark reset before each stage), one
# iteration per stage and size, 10K to 1M points; writes results/bench/memory.{json,md}.
#   scripts/bench_memory.sh [BUILD_DIR] [extra benchmark flags...]
# RFEPS_BENCH_NOISE / RFEPS_BENCH_CONFIG as for bench_paper_table.sh; RFEPS_BENCH_LARGE=0 stops at 100K.
set -euo pipefail
. "$(dirname "$0")/bench_common.sh" "$(basename "$0")" "${1:-}"
[ $# -gt 0 ] && shift
RFEPS_BENCH_MEMORY=1 RFEPS_BENCH_LARGE="${RFEPS_BENCH_LARGE:-1}" "$exe" --benchmark_min_time=0.000001 \
  --benchmark_out="$out/memory.json.tmp" --benchmark_out_format=json "$@"
mv "$out/memory.json.tmp" "$out/memory.json"
python3 "$root/scripts/bench_memory.py" "$out/memory.json" --md "$out/memory.md"
echo "wrote $out/memory.json, $out/memory.md"
