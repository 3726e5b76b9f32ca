#!/usr/bin/env bash
# `rfeps run` leaves no partial output: a run that fails (unreadable input, or a failure after some
# of its files were written) removes what it wrote, and its folder when it created it.
# Usage: cli_run.sh PATH_TO_RFEPS
set -euo pipefail
rfeps="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }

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
for f in report.json gt.ply gt_features.obj input.ply consolidated.ply mesh.ply feature_lines.obj; do
  [ -s "ok/$f" ] || fail "missing ok/$f"
done
echo "cli_run: OK"
