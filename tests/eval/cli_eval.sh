#!/usr/bin/env bash
# End-to-end check of `rfeps eval`: built-in block model, a noisy sample of it as the point set,
# the model itself as the reconstruction. Checks the report's contract keys and the error paths.
# Usage: cli_eval.sh PATH_TO_RFEPS
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../cli_prelude.sh"

"$rfeps" shapes --name block --out gt.ply --features gt_f.obj >/dev/null
"$rfeps" sample --mesh gt.ply --n 20000 --noise 0.002 --seed 3 --out pts.ply >/dev/null
"$rfeps" eval --gt gt.ply --mesh gt.ply --points pts.ply --n 20000 --seed 9 --out r.json > summary.txt
grep -q "GT-vs-GT" summary.txt || fail "summary has no ceiling row"
grep -q '"schema_version": 1' r.json || fail "schema_version"
for k in metrics ceiling settings mesh_health flags edge_samples; do
  grep -q "\"$k\": {" r.json || fail "missing section $k"
done
for k in cd f1 nc ecd ef1 ocd oecd; do
  grep -q "\"$k\": [0-9]" r.json || fail "missing metric $k"
done
grep -q '"n_samples": 20000' r.json || fail "n_samples not recorded"
grep -q '"reconstruction": 10' r.json || fail "seed + 1 not recorded"
grep -q '"features": "dihedral:30"' r.json || fail "feature source not recorded"

# Curves from a file, surface mode, no ceiling.
"$rfeps" eval --gt gt.ply --points pts.ply --features gt_f.obj --mode surface --no-ceiling -q --out s.json
grep -q '"distance_mode": "surface"' s.json || fail "mode not recorded"
grep -q '"ceiling": {' s.json && fail "ceiling written although disabled"
grep -q '"features": "file:gt_f.obj"' s.json || fail "feature file not recorded"

# Errors: non-zero exit, a message naming the problem, no partial output.
if "$rfeps" eval --gt missing.ply --out e.json 2> err.txt; then fail "missing GT accepted"; fi
grep -q "missing.ply" err.txt || fail "error does not name the file"
[ ! -e e.json ] || fail "report written on error"
if "$rfeps" eval --gt gt.ply --mode exact --out e.json 2> /dev/null; then fail "bad mode accepted"; fi
if "$rfeps" eval --gt gt.ply --f1-threshold -1 --out e.json 2> err.txt; then fail "bad threshold accepted"; fi
grep -q "f1_threshold" err.txt || fail "error does not name the parameter"
if "$rfeps" eval --gt gt.ply --out no_such_dir/r.json 2> /dev/null; then fail "unwritable output accepted"; fi
echo "cli_eval: OK"
