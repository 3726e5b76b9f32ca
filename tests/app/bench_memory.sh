#!/usr/bin/env bash
# The memory benchmark of issue 24: rfeps_bench_paper_table in memory mode reports a peak per stage,
# and scripts/bench_memory.py turns it into the table (known slopes on a synthetic JSON).
#   bench_memory.sh BENCH_EXE SCRIPTS_DIR
set -euo pipefail
exe="$1"
scripts="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. A real run at 10K points: every benchmark has peak_bytes > 0 and peak_bytes_per_point = peak / 10000;
#    Total (consolidate + reconstruct) holds more than step 2 alone.
RFEPS_BENCH_MEMORY=1 "$exe" --benchmark_filter='(T2_edge_zone|Total_pipeline)/10000/' --benchmark_min_time=0.000001 \
  --benchmark_out="$tmp/m.json" --benchmark_out_format=json > /dev/null
python3 - "$tmp/m.json" <<'PY' || fail "memory counters"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["context"]["memory_mode"] == "1", d["context"]
b = {x["name"].split("/")[0]: x for x in d["benchmarks"]}
assert set(b) == {"T2_edge_zone", "Total_pipeline"}, b.keys()
for x in b.values():
    assert x["peak_bytes"] > 0, x
    assert abs(x["peak_bytes_per_point"] * 10000 - x["peak_bytes"]) <= 1e-6 * x["peak_bytes"], x
assert b["Total_pipeline"]["peak_bytes"] > b["T2_edge_zone"]["peak_bytes"], b
print("peak bytes per point at 10K: T2 %.0f, Total %.0f" % (b["T2_edge_zone"]["peak_bytes_per_point"], b["Total_pipeline"]["peak_bytes_per_point"]))
PY
python3 "$scripts/bench_memory.py" "$tmp/m.json" --md "$tmp/m.md"
grep -q '^| T2 edge zone | ' "$tmp/m.md" || fail "no T2 row in the table"
grep -q '^| Total | ' "$tmp/m.md" || fail "no Total row in the table"

# 2. Synthetic figures: linear peaks give slope 1.00 and 100 bytes a point, quadratic ones slope 2.00.
python3 - "$tmp/s.json" <<'PY'
import json, sys
bm = []
for n in (10000, 100000, 1000000):
    bm.append({"name": f"T1_denoise/{n}/real_time", "run_type": "iteration", "peak_bytes": 100.0 * n})
    bm.append({"name": f"RPD_power_diagram/{n}/real_time", "run_type": "iteration", "peak_bytes": 1e-3 * n * n})
json.dump({"context": {"memory_mode": "1", "noise_level": "0.005"}, "benchmarks": bm}, open(sys.argv[1], "w"))
PY
python3 "$scripts/bench_memory.py" "$tmp/s.json" > "$tmp/s.md"
grep -q '^| T1 denoise | 100 (1.0) | 100 (9.5) | 100 (95.4) | 1.00 |$' "$tmp/s.md" || { cat "$tmp/s.md"; fail "linear row"; }
grep -q '^| RPD + repair | .* | 2.00 |$' "$tmp/s.md" || { cat "$tmp/s.md"; fail "quadratic row"; }
# 3. A JSON without the counter is refused.
echo '{"context": {}, "benchmarks": [{"name": "T1_denoise/10000", "run_type": "iteration"}]}' > "$tmp/bad.json"
if python3 "$scripts/bench_memory.py" "$tmp/bad.json" 2> "$tmp/err"; then fail "accepted a JSON without peak_bytes"; fi
grep -q "no benchmark with a peak_bytes counter" "$tmp/err" || fail "error message: $(cat "$tmp/err")"
echo "bench_memory: ok"
