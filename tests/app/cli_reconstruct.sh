#!/usr/bin/env bash
# End-to-end check of `rfeps reconstruct` after `rfeps consolidate`: the stats JSON of the
# consolidation gives the sheet fallback its noise estimate (--consolidation-stats), the mesh and
# its stats are written, and the error paths leave no output behind.
# Usage: cli_reconstruct.sh PATH_TO_RFEPS
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../cli_prelude.sh"

"$rfeps" shapes --name block --out gt.ply >/dev/null
"$rfeps" sample --mesh gt.ply --n 6000 --noise 0.003 --seed 2 --no-normals --out pts.ply >/dev/null
"$rfeps" consolidate --in pts.ply --out c.ply >/dev/null
[ -s c.stats.json ] || fail "no consolidation stats"

"$rfeps" reconstruct --in c.ply --out m.ply --consolidation-stats c.stats.json > summary.txt
[ -s m.ply ] && [ -s m_stats.json ] && [ -s m_features.obj ] || fail "outputs missing"
"$rfeps" reconstruct --in c.ply --out plain.ply >/dev/null
echo '{"reconstruction": {"sheet_fallback": {"noise_ratio": 0.25}}}' > given.json
"$rfeps" reconstruct --in c.ply --out given.ply --config given.json --consolidation-stats c.stats.json >/dev/null

python3 - <<'PY' || fail "stats contract"
import json
c = json.load(open("c.stats.json"))
ratio = c["noise_sigma"] / c["delta"]
m = json.load(open("m_stats.json"))["sheet_fallback"]
assert abs(m["noise_ratio"] - ratio) <= 1e-12 * ratio, (m, ratio)
# The block is closed and sampled all over: nothing bridged, no fallback.
assert m["used"] is False and m["bridged_fraction"] < 0.01 and m["fallback_bridged_fraction"] == -1, m
p = json.load(open("plain_stats.json"))["sheet_fallback"]
assert p["noise_ratio"] == -1 and p["used"] is False, p          # unknown noise: the fallback is off
g = json.load(open("given_stats.json"))["sheet_fallback"]
assert g["noise_ratio"] == 0.25, g                                # the config's value wins
s = json.load(open("m_stats.json"))
assert s["params"]["sheet_fallback"]["mode"] == "auto"
PY

# Errors: non-zero exit, a message naming the file and the problem, no partial output.
if "$rfeps" reconstruct --in c.ply --out e.ply --consolidation-stats missing.json 2> err.txt; then
  fail "missing stats accepted"; fi
grep -q "missing.json" err.txt || fail "error does not name the stats file"
echo '{"delta": 0.01}' > nonoise.json
if "$rfeps" reconstruct --in c.ply --out e.ply --consolidation-stats nonoise.json 2> err.txt; then
  fail "stats without noise_sigma accepted"; fi
grep -q "nonoise.json: .*noise_sigma" err.txt || fail "error does not name the missing key"
echo '{"delta": 0.01,' > broken.json
if "$rfeps" reconstruct --in c.ply --out e.ply --consolidation-stats broken.json 2> err.txt; then
  fail "invalid JSON accepted"; fi
grep -q "broken.json: not valid JSON" err.txt || fail "error does not say the JSON is invalid"
echo '{"reconstruction": {"sheet_fallback": {"mode": "sometimes"}}}' > badmode.json
if "$rfeps" reconstruct --in c.ply --out e.ply --config badmode.json 2> err.txt; then fail "bad mode accepted"; fi
grep -q "badmode.json: .*mode" err.txt || fail "error does not name the config and the key"
[ ! -e e.ply ] && [ ! -e e_stats.json ] && [ ! -e e_features.obj ] || fail "output written on error"
echo "cli_reconstruct: ok"
