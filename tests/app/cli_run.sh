#!/usr/bin/env bash
# `rfeps run` leaves no partial output: a run that fails (unreadable input, or a failure after some
# of its files were written) removes what it wrote, and its folder when it created it.
# Usage: cli_run.sh PATH_TO_RFEPS
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../cli_prelude.sh"

if "$rfeps" run --in missing.ply --out new_dir 2> err.txt; then fail "missing input accepted"; fi
grep -q "missing.ply" err.txt || fail "error does not name the file"
[ ! -e new_dir ] || fail "folder left behind"

# Five points: input.ply is written, then the consolidation refuses the cloud.
printf 'ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n' > five.ply
mkdir kept
echo keep > kept/other.txt
if "$rfeps" run --in five.ply --out kept 2> err.txt; then fail "five points accepted"; fi
grep -q "five.ply" err.txt || fail "error does not name the input"
[ "$(ls kept)" = "other.txt" ] || fail "partial output left in an existing folder: $(ls kept | tr '\n' ' ')"
if "$rfeps" run --in five.ply --out fresh 2> /dev/null; then fail "five points accepted"; fi
[ ! -e fresh ] || fail "created folder left behind"

# A good run writes everything.
"$rfeps" run --shape cube --n 3000 --noise 0 --seed 1 --out ok > /dev/null
for f in report.json gt.ply gt_features.obj input.ply consolidated.ply mesh.ply feature_lines.obj preview.png; do
  [ -s "ok/$f" ] || fail "missing ok/$f"
done
[ "$(od -An -tx1 -j1 -N3 ok/preview.png | tr -d ' ')" = "504e47" ] || fail "preview.png is not a PNG"
"$rfeps" run --shape cube --n 3000 --noise 0 --seed 1 --no-preview --out nopreview > /dev/null
[ ! -e nopreview/preview.png ] || fail "--no-preview wrote preview.png"
# With a ground truth the report has the failure gate's verdict against none+gd on the same
# input, and the stage figures; the summary prints the verdict.
"$rfeps" run --shape cube --n 3000 --noise 0 --seed 1 --out gated > out.txt
grep -q "failure gate: " out.txt || fail "no verdict printed"
python3 - gated/report.json <<'PY' || fail "gate or stages missing from report.json"
import json, sys
r = json.load(open(sys.argv[1]))
g = r["gate"]
assert g["reference"]["method"] == "none+gd" and 0 < g["reference"]["f1"] <= 1 and g["reference"]["cd"] > 0, g
assert isinstance(g["failed"], bool) and isinstance(g["reasons"], list) and g["failed"] == (len(g["reasons"]) > 0), g
assert g["checked"]["cd"] and g["checked"]["f1"], g
t = r["ground_truth_topology"]
assert t["closed_manifold"] and t["genus"] == 0 and t["components"] == 1 and t["resolved_components"] == 1, t
s = r["stage_figures"]
for k in ("input", "step1", "consolidated", "edge_points", "base_surface"):
    assert k in s, k
assert s["input"]["points"] == 3000 and s["input"]["msd"] < 1e-20, s["input"]  # clean samples lie on the cube
assert s["consolidated"]["points"] == 3000 and 0 <= s["consolidated"]["flipped"] <= 1, s["consolidated"]
assert s["base_surface"]["cd"] > 0 and 0 <= s["base_surface"]["far_fraction"] <= 1, s["base_surface"]
assert 1e6 < r["resources"]["peak_rss_bytes"] < 64e9, r["resources"]
c = r["consolidation"]
assert c["working_points"] == 3000 and c["resolution"]["fraction"] == 1 and c["resolution"]["kept"] == 3000, c
assert 0 <= c["resolution"]["noise_ratio"] < 0.1, c["resolution"]  # clean
# The sheet fallback's figures: the consolidation's noise ratio passed on, nothing bridged, no fallback.
rc = r["reconstruction"]
assert abs(rc["noise_ratio"] - c["noise_sigma"] / c["delta"]) <= 1e-12, rc
assert rc["sheet_fallback"] is False and rc["fallback_bridged_fraction"] == -1 and 0 <= rc["bridged_fraction"] < 0.01, rc
PY
grep -q "peak memory: [0-9]* MiB" out.txt || fail "no peak memory printed"
# --gate off skips the reference (and says so); a bad value is refused.
"$rfeps" run --shape cube --n 3000 --noise 0 --seed 1 --no-preview --gate off --out nogate > out.txt
grep -q "failure gate: skipped (--gate off)" out.txt || fail "--gate off not reported: $(cat out.txt)"
python3 -c "import json,sys; g=json.load(open('nogate/report.json'))['gate']; assert g == {'skipped': '--gate off'}, g" || fail "gate record"
if "$rfeps" run --shape cube --n 3000 --out badgate --gate sometimes 2> err.txt; then fail "--gate sometimes accepted"; fi
grep -q "gate" err.txt || fail "the --gate error does not name the option"
# Coverage (no ground truth needed): a one-view scan of the block leaves its back unseen, the closed mesh
# bridges it, and `rfeps run` says so on stderr; the report has the share.
"$rfeps" shapes --name block --out "$dir/block.ply" > /dev/null
"$rfeps" sample --mesh "$dir/block.ply" --n 6000 --acquisition '{"kind": "scan", "views": 1}' --no-normals \
  --out "$dir/scan1.ply" > /dev/null
"$rfeps" run --in "$dir/scan1.ply" --out "$dir/scan1" --no-preview > "$dir/scan1.txt" 2> "$dir/scan1.err" || fail "one-view scan"
grep -q "rfeps: warning: .*% of the mesh spans regions without input points" "$dir/scan1.err" || fail "no coverage warning: $(cat "$dir/scan1.err")"
python3 - "$dir/scan1/report.json" <<'PY' || fail "coverage of the one-view scan"
import json, sys
c = json.load(open(sys.argv[1]))["coverage"]
assert 0.3 < c["bridged_area_fraction"] < 0.9 and c["distance_delta"] == 3 and c["delta"] > 0, c
PY
echo "cli_run: OK"
