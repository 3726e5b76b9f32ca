#!/usr/bin/env bash
# `rfeps sample --acquisition`: a 3-view scan with its per-point views file, and the error paths
# (named in the message, non-zero exit, no output left behind).
# Usage: cli_sample.sh RFEPS_BINARY WORK_DIR
set -euo pipefail
rfeps="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "cli_sample: FAIL: $*" >&2; exit 1; }
"$rfeps" shapes --name block --out block.ply > /dev/null
"$rfeps" sample --mesh block.ply --n 5000 --acquisition '{"kind": "scan", "views": 3, "outliers": {"fraction": 0.02}}' \
  --views views.txt --out scan.xyzn > out.txt || fail "scan"
[ "$(wc -l < scan.xyzn)" -eq 5000 ] || fail "scan.xyzn has $(wc -l < scan.xyzn) lines"
[ "$(wc -l < views.txt)" -eq 5000 ] || fail "views.txt has $(wc -l < views.txt) lines"
[ "$(awk '$5 == 1' views.txt | wc -l)" -eq 100 ] || fail "expected 100 outliers in views.txt"
[ "$(awk '$1 >= 0 && $1 <= 2' views.txt | wc -l)" -eq 4900 ] || fail "scanned points need a view 0..2"
grep -q '"views":3' out.txt || fail "stats: $(cat out.txt)"
# The same seed gives the same file.
"$rfeps" sample --mesh block.ply --n 5000 --acquisition '{"kind": "scan", "views": 3, "outliers": {"fraction": 0.02}}' \
  --out again.xyzn > /dev/null
cmp -s scan.xyzn again.xyzn || fail "not reproducible"
# A spec from a file.
echo '{"kind": "holes", "count": 3, "radius": 0.05}' > holes.json
"$rfeps" sample --mesh block.ply --n 2000 --acquisition holes.json --out holes.ply > /dev/null || fail "spec file"
[ -s holes.ply ] || fail "holes.ply"
bad() {  # $1 = acquisition argument, $2 = expected message part
  if "$rfeps" sample --mesh block.ply --n 100 --acquisition "$1" --views bad.txt --out bad.ply 2> err.txt; then fail "accepted: $1"; fi
  grep -qF -- "$2" err.txt || fail "message for $1: $(cat err.txt)"
  [ ! -e bad.ply ] && [ ! -e bad.txt ] || fail "output left behind for $1"
}
bad '{"kind": "laser"}' "--acquisition.kind: 'laser' is not one of"
bad '{"kind": "scan", "views": 0}' "--acquisition.views"
bad '{"kind": ' "--acquisition: not valid JSON"
bad 'nope.json' "nope.json: cannot read the --acquisition file"
if "$rfeps" sample --mesh block.ply --n 100 --views v.txt --out x.ply 2> err.txt; then fail "--views without --acquisition"; fi
grep -q "views needs --acquisition" err.txt || fail "message: $(cat err.txt)"
echo "cli_sample: ok"
