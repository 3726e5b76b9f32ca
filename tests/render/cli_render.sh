#!/usr/bin/env bash
# `rfeps render`: pictures of a mesh, an error map, a labelled cloud and a 3-view sheet, with the
# size asked for; bad input gives an error naming the file and leaves no output.
# Usage: cli_render.sh PATH_TO_RFEPS
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../cli_prelude.sh"
# width and height from the PNG header (bytes 16-23, big endian)
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{print $1*16777216+$2*65536+$3*256+$4 "x" $5*16777216+$6*65536+$7*256+$8}'; }

"$rfeps" shapes --name block --out block.ply --features block_features.obj > /dev/null
"$rfeps" render --mesh block.ply --features block_features.obj --width 320 --height 240 --out mesh.png > /dev/null
[ "$(png_size mesh.png)" = "320x240" ] || fail "mesh.png is $(png_size mesh.png)"
"$rfeps" render --mesh block.ply --view sheet --width 200 --height 150 --out sheet.png > /dev/null
[ "$(png_size sheet.png)" = "600x150" ] || fail "sheet.png is $(png_size sheet.png)"
"$rfeps" render --mesh block.ply --features block_features.obj --width 320 --height 240 --out again.png > /dev/null
cmp -s mesh.png again.png || fail "the same input gave different bytes"

"$rfeps" sample --mesh block.ply --n 5000 --noise 0.005 --seed 1 --out cloud.ply > /dev/null
"$rfeps" consolidate --in cloud.ply --out cons.ply > /dev/null
"$rfeps" render --points cons.ply --colour label --frame block.ply --width 320 --height 240 --out cons.png > /dev/null
[ -s cons.png ] || fail "no cons.png"
"$rfeps" reconstruct --in cons.ply --out mesh_rec.ply --base-out base_rec.ply > /dev/null
# --base-out: the step-6 base surface, as many faces as the stats say.
python3 - <<'PY' || fail "base surface file"
import json
s = json.load(open("mesh_rec_stats.json"))["base_surface"]
h = open("base_rec.ply", "rb").read(400).decode("latin-1")
faces = int(h.split("element face ")[1].split()[0])
assert faces == s["faces"] > 0, (faces, s)
PY
"$rfeps" render --mesh mesh_rec.ply --gt block.ply --width 320 --height 240 --out err.png > /dev/null
[ -s err.png ] || fail "no err.png"

# Bad input: named in the error, non-zero exit, no output.
if "$rfeps" render --mesh missing.ply --out bad.png 2> err.txt; then fail "missing mesh accepted"; fi
grep -q "missing.ply" err.txt || fail "error does not name the file: $(cat err.txt)"
[ ! -e bad.png ] || fail "output left behind"
if "$rfeps" render --points cloud.ply --colour label --out bad.png 2> err.txt; then fail "label colours without labels accepted"; fi
grep -q "cloud.ply" err.txt || fail "error does not name the cloud: $(cat err.txt)"
[ ! -e bad.png ] || fail "output left behind"
if "$rfeps" render --mesh block.ply --view diagonal --out bad.png 2> err.txt; then fail "unknown view accepted"; fi
grep -q "diagonal" err.txt || fail "error does not name the view"
[ ! -e bad.png ] || fail "output left behind"
echo "cli_render: ok"
