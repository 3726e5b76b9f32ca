#!/usr/bin/env bash
# End-to-end check of `rfeps batch` / `rfeps report` on the shipped smoke configs:
# runs, resumes, shards, merges shard folders, dry-run, and a located config error.
# Usage: cli_smoke.sh RFEPS_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
rfeps="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "cli_smoke: FAIL: $*" >&2; exit 1; }
man="$src/configs/datasets/smoke.json"; cfg="$src/configs/experiments/smoke.json"

"$rfeps" batch --manifest "$man" --config "$cfg" --out "$work/run" --jobs 2 > "$work/out1.txt" 2>&1 \
  || { cat "$work/out1.txt"; fail "first run"; }
n=$(find "$work/run" -name case.json | wc -l); [ "$n" -eq 4 ] || fail "expected 4 case.json, got $n"
n=$(find "$work/run" -name input.ply | wc -l); [ "$n" -eq 4 ] || fail "expected 4 input.ply, got $n"
grep -q '"status": "ok"' "$work/run/cube/noise0.005/seed1/default/rfeps+rpd/case.json" || fail "status ok"
grep -q "4 ok, 0 failed, 0 reused" "$work/out1.txt" || fail "summary line: $(cat "$work/out1.txt")"

# Plausible values: every output is a closed 2-manifold with the ground truth's genus (cube 0,
# L-bracket 2), and at 0% noise EF1 reaches at least half of the GT-vs-GT ceiling. Why half: the
# smoke run has 10,000 input points (5x fewer than the paper's 50K), so the mesh spacing (~0.007
# in the unit-diagonal frame) exceeds the EF1 threshold 0.005; the reference RFEPS code reaches
# 84% of the ceiling at 50K (METHOD.md), and this run measured 98% (cube) and 95% (L-bracket).
# (At 5,000 points, 0.5% noise closed the L-bracket's holes with the default Patches orientation;
# see configs/experiments/smoke.json.)
python3 - "$work/run" <<'PY' || fail "smoke values"
import json, pathlib, sys
genus = {"cube": 0, "lbracket": 2}
for f in sorted(pathlib.Path(sys.argv[1]).rglob("case.json")):
    r = json.loads(f.read_text())
    name = f.relative_to(sys.argv[1]).parts[0]
    h, m, c = r["mesh_health"], r["metrics"], r["ceiling"]
    assert h["closed"] and h["genus"] == genus[name], (f, h)
    assert 0 < m["cd"] < 1e-3 and 0 < m["f1"] <= 1, (f, m)
    if r["input"]["noise_level"] == 0:
        assert m["ef1"] >= 0.5 * c["ef1"], (f, m["ef1"], c["ef1"])
print("smoke values ok")
PY

"$rfeps" batch --manifest "$man" --config "$cfg" --out "$work/run" > "$work/out2.txt" 2>&1 || fail "rerun"
grep -q "4 ok, 0 failed, 4 reused" "$work/out2.txt" || fail "resume: $(cat "$work/out2.txt")"

"$rfeps" batch --manifest "$man" --config "$cfg" --out "$work/shards/s0" --shard 0/2 > /dev/null 2>&1 || fail "shard 0"
"$rfeps" batch --manifest "$man" --config "$cfg" --out "$work/shards/s1" --shard 1/2 > /dev/null 2>&1 || fail "shard 1"
a=$(find "$work/shards/s0" -name case.json | wc -l); b=$(find "$work/shards/s1" -name case.json | wc -l)
[ "$a" -eq 2 ] && [ "$b" -eq 2 ] || fail "shards should hold 2 + 2 cases, got $a + $b"
"$rfeps" report "$work/shards" > "$work/rep.txt" 2>&1 || fail "report"
grep -q '"total": 4' "$work/shards/summary.json" || fail "merged report total"
grep -q "## Failed cases" "$work/shards/summary.md" || fail "summary.md"

n=$("$rfeps" batch --manifest "$man" --config "$cfg" --out "$work/dry" --dry-run | wc -l)
[ "$n" -eq 4 ] || fail "dry-run lists $n cases"

printf '{"models": [{"name": "x", "mesh": "nope.off"}]}' > "$work/bad.json"
if "$rfeps" batch --manifest "$work/bad.json" --config "$cfg" --out "$work/bad" > "$work/bad.txt" 2>&1; then
  fail "bad manifest accepted"
fi
grep -q "models\[0\].mesh: file 'nope.off' does not exist" "$work/bad.txt" || fail "error message: $(cat "$work/bad.txt")"
echo "cli_smoke: ok"
