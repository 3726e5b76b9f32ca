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
