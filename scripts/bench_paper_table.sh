#!/usr/bin/env bash
# Reproduces the paper's runtime table (Table tab:time) with Google Benchmark and turns the JSON into
# results/bench/paper_table.md (the paper's layout, paper figures in brackets, fitted slopes) and
# results/bench/paper_table.png (log-log time vs #V per stage).
#   scripts/bench_paper_table.sh [BUILD_DIR] [extra benchmark flags...]
# BUILD_DIR defaults to build/. RFEPS_BENCH_LARGE=1 adds 250K, 500K and 1M points;
# RFEPS_BENCH_NOISE=<level> sets the input noise (default 0.005); RFEPS_BENCH_CONFIG=<pipeline
# config JSON> replaces the consolidation defaults (its "consolidation" section); RFEPS_BENCH_TAG=<tag> writes
# paper_table_<tag>.{json,md,png} instead of paper_table.*.
# On a shared machine, wrap it in the build lock: flock /tmp/rfeps-build.lock scripts/bench_paper_table.sh
set -euo pipefail
. "$(dirname "$0")/bench_common.sh" "$(basename "$0")" "${1:-}"
[ $# -gt 0 ] && shift
stem="paper_table${RFEPS_BENCH_TAG:+_$RFEPS_BENCH_TAG}"
"$exe" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/$stem.json" --benchmark_out_format=json "$@"
# The plot needs matplotlib (Debian's python3-matplotlib): use the system python if the first
# python3 on PATH (e.g. a pyenv shim) lacks it.
py=python3
if ! "$py" -c 'import matplotlib' 2>/dev/null && [ -x /usr/bin/python3 ]; then py=/usr/bin/python3; fi
"$py" "$root/scripts/bench_table.py" "$out/$stem.json" --md "$out/$stem.md" --plot "$out/$stem.png"
echo "wrote $out/$stem.json, $out/$stem.md, $out/$stem.png"
