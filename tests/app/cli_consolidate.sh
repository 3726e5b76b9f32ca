#!/usr/bin/env bash
# End-to-end check of `rfeps consolidate` (issue 4's command line): a noisy sample of the built-in
# block without normals; the output PLY with normals and the uchar `label` property, the stats JSON
# beside it with the counts, delta, T1..T5 and step 1's orientation, and the error paths.
# Usage: cli_consolidate.sh PATH_TO_RFEPS
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../cli_prelude.sh"

"$rfeps" shapes --name block --out gt.ply >/dev/null
"$rfeps" sample --mesh gt.ply --n 6000 --noise 0.003 --seed 2 --no-normals --out pts.ply >/dev/null
"$rfeps" consolidate --in pts.ply --out out.ply > summary.txt
[ -s out.ply ] || fail "no output cloud"
[ -s out.stats.json ] || fail "no stats JSON beside the output"
grep -q "6000 points -> " summary.txt || fail "summary line"

# The PLY header, the stats and the labels, read back (python3 is installed by scripts/setup.sh).
python3 - <<'PY' || fail "output contract"
import json, struct, sys
s = json.load(open("out.stats.json"))
for k in ("input_points", "output_points", "edge_zone_points", "edge_points", "delta", "radius",
          "components", "times", "orientation", "consolidation"):
    assert k in s, "missing stats key " + k
assert s["input_points"] == 6000
# Outlier removal before step 0 (none expected on these samples, but the count is reported).
kept = 6000 - s["outliers_removed"]
assert 0 <= s["outliers_removed"] <= 60, s["outliers_removed"]
assert s["output_points"] == kept + s["edge_points"]
# The working resolution (pipeline/resolution.h): 6000 points of the block, far below its bound.
assert s["working_points"] == kept, s["working_points"]
r = s["resolution"]
assert r["fraction"] == 1 and r["kept"] == 6000 and 0 <= r["noise_ratio"] < 0.6 and r["noise_sigma"] >= 0, r
assert s["delta"] > 0 and s["edge_zone_points"] > 0 and s["edge_points"] > 0
for t in ("T0", "T1", "T2", "T3", "T4", "T5", "total"):
    assert s["times"][t] >= 0, t
p = s["orientation"]["parity"]
assert s["orientation"]["patches"] > 0 and 0 < p["decided_fraction"] <= 1
for k in ("flipped_patches", "flipped_points", "mixed_patches", "thin_points", "thin_flipped"):
    assert isinstance(p[k], int) and p[k] >= 0, "parity key " + k
assert p["thin_flipped"] <= p["thin_points"] and p["thin_flipped"] <= p["flipped_points"]
data = open("out.ply", "rb").read()
end = data.index(b"end_header\n") + len(b"end_header\n")
header = data[:end].decode().split("\n")
assert "element vertex %d" % s["output_points"] in header
props = [l.split()[1:] for l in header if l.startswith("property")]
assert props == [["double", n] for n in ("x", "y", "z", "nx", "ny", "nz")] + [["uchar", "label"]], props
rec = struct.Struct("<6dB")
labels = [rec.unpack_from(data, end + i * rec.size)[6] for i in range(s["output_points"])]
assert len(data) == end + rec.size * s["output_points"]
assert labels.count(1) == s["edge_zone_points"], "label 1 count"
assert labels.count(2) == s["edge_points"], "label 2 count"
assert all(l == 2 for l in labels[kept:]), "generated points are appended with label 2"
for i in range(0, s["output_points"], 97):
    x, y, z, nx, ny, nz, l = rec.unpack_from(data, end + i * rec.size)
    assert abs(nx * nx + ny * ny + nz * nz - 1) < 1e-9, "unit normals"
PY

# --config and --stats: the check off gives a null parity object.
echo '{"consolidation": {"denoise": {"patch_orientation": {"parity": {"enabled": false}}}}}' > off.json
"$rfeps" consolidate --in pts.ply --out off.ply --config off.json --stats off_stats.json >/dev/null
grep -q '"parity": null' off_stats.json || fail "parity not reported as off"

# Errors: non-zero exit, a message naming the problem, no partial output.
if "$rfeps" consolidate --in missing.ply --out e.ply 2> err.txt; then fail "missing input accepted"; fi
grep -q "missing.ply" err.txt || fail "error does not name the file"
[ ! -e e.ply ] && [ ! -e e.stats.json ] || fail "output written on error"
echo '{"consolidation": {"neighbourhood": {"radius": -1}}}' > bad.json
if "$rfeps" consolidate --in pts.ply --out e.ply --config bad.json 2> err.txt; then fail "bad radius accepted"; fi
grep -q "bad.json: .*radius" err.txt || fail "error does not name the config and the parameter"
[ ! -e e.ply ] || fail "output written on a config error"
echo '{"consolidation": {"denoise": {"patch_orientation": {"parity": {"majority": 0.4}}}}}' > bad2.json
if "$rfeps" consolidate --in pts.ply --out e.ply --config bad2.json 2> err.txt; then fail "bad majority accepted"; fi
grep -q "majority" err.txt || fail "error does not name the parity parameter"
echo 'ply
format ascii 1.0
element vertex 3
property float x
end_header' > trunc.ply
if "$rfeps" consolidate --in trunc.ply --out e.ply 2> err.txt; then fail "truncated input accepted"; fi
grep -q "trunc.ply" err.txt || fail "error does not name the truncated file"
printf 'ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n' > five.ply
if "$rfeps" consolidate --in five.ply --out e.ply 2> err.txt; then fail "five points accepted"; fi
grep -q "five.ply: .*7 points" err.txt || fail "error does not name the file and the problem"
if "$rfeps" consolidate --in pts.ply --out no_such_dir/e.ply 2> /dev/null; then fail "unwritable output accepted"; fi
# The stats cannot be written: the cloud, written first, is removed again.
if "$rfeps" consolidate --in pts.ply --out e.ply --stats no_such_dir/s.json 2> err.txt; then fail "unwritable stats accepted"; fi
grep -q "no_such_dir/s.json" err.txt || fail "error does not name the stats file"
[ ! -e e.ply ] || fail "cloud left behind when the stats could not be written"
ls ./*.tmp.* 2>/dev/null && fail "temporary files left behind"
echo "cli_consolidate: OK"
