#!/usr/bin/env bash
# Issue 24's million-point run (label long): `rfeps run` on 1M samples of the built-in block at 0.5%
# noise stays under 2 GiB peak resident memory (the process's own getrusage figure in report.json)
# and keeps the quality of the working resolution (pipeline/resolution.h). The wall time is printed,
# never asserted.
# Usage: run_1m.sh PATH_TO_RFEPS
set -euo pipefail
rfeps="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
start=$(date +%s)
"$rfeps" run --shape block --n 1000000 --noise 0.005 --seed 1 --no-preview --out "$dir/r" > "$dir/out.txt"
cat "$dir/out.txt"
echo "wall $(( $(date +%s) - start )) s"
grep -q "failure gate: skipped (1000000 input points > 200000" "$dir/out.txt" || { echo "FAIL: the gate was not skipped" >&2; exit 1; }
python3 - "$dir/r/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
peak = r["resources"]["peak_rss_bytes"]
assert peak <= 2 * 1024**3, f"peak RSS {peak / 1024**2:.0f} MiB > 2048 MiB"
res = r["consolidation"]["resolution"]
assert res["fraction"] < 0.3 and r["consolidation"]["working_points"] < 300000, res
m = r["metrics"]
# Measured 0.74 / 0.53 / 0.95 (all points: 0.647 / 0.038 / 0.556).
assert m["f1"] > 0.70 and m["ef1"] > 0.40 and m["nc"] > 0.90, m
assert r["reconstruction"]["valid"], r["reconstruction"]
print(f"run_1m: OK (peak {peak / 1024**2:.0f} MiB, F1 {m['f1']:.3f}, EF1 {m['ef1']:.3f}, NC {m['nc']:.3f})")
PY
