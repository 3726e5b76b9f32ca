#!/usr/bin/env bash
# External methods (baselines/external.h) in `rfeps batch`:
#  1. an oracle: `rfeps reconstruct` run as an external program on the raw points gives exactly the
#     metrics of the built-in none+rpd on the same input;
#  2. broken commands (non-zero exit, program not found, timeout, no output, unreadable output) are
#     failed cases with readable reasons, the sweep goes on and the report lists them; a failing
#     version command only records version_error;
#  3. bad parameters are errors naming the key; the bytes of a {config_dir} file enter the case hash;
#  4. the shipped examples (configs/experiments/external_examples.json: MeshLab's screened Poisson and
#     ball pivoting, Open3D's ball pivoting; Debian's meshlab, xvfb, python3-open3d) run on the cube.
#  (1b) an external consolidation that copies its input gives the metrics of none+rpd too.
# Usage: cli_external.sh RFEPS_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
rfeps="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work/cfg"
fail() { echo "cli_external: FAIL: $*" >&2; exit 1; }
cat > "$work/m.json" <<'EOF'
{"name": "cube", "models": [{"name": "cube", "shape": "cube"}]}
EOF
# A tool that writes an unreadable "mesh", and one that sleeps.
printf 'this is not a mesh\n' > "$work/cfg/garbage.txt"
cat > "$work/cfg/x.json" <<EOF
{"name": "x", "n_points": 3000, "noise_levels": [0.005], "seeds": [1], "render": false,
 "methods": [
  {"consolidation": "none", "reconstruction": "rpd"},
  {"consolidation": "none", "reconstruction": "external", "params": {"name": "rfeps-rpd",
     "command": ["$rfeps", "reconstruct", "--in", "{in}", "--out", "{out}"], "needs_normals": true,
     "version_command": ["false"]}},
  {"consolidation": "external", "reconstruction": "rpd", "params": {"name": "copy",
     "command": ["cp", "{in}", "{out}"], "version_command": ["cp", "--version"]}},
  {"consolidation": "none", "reconstruction": "external", "params": {"name": "exits1",
     "command": ["sh", "-c", "echo the tool complains >&2; exit 3", "{in}", "{out}"]}},
  {"consolidation": "none", "reconstruction": "external", "params": {"name": "missing",
     "command": ["/nonexistent/tool", "{in}", "{out}"]}},
  {"consolidation": "none", "reconstruction": "external", "params": {"name": "slow", "timeout_s": 1,
     "command": ["sh", "-c", "sleep 30", "sh", "{in}", "{out}"]}},
  {"consolidation": "none", "reconstruction": "external", "params": {"name": "nooutput",
     "command": ["true", "{in}", "{out}"]}},
  {"consolidation": "none", "reconstruction": "external", "params": {"name": "garbage",
     "command": ["sh", "-c", "cat \\"\$1\\" > \\"\$2\\"", "sh", "{config_dir}/garbage.txt", "{out}", "{in}"], "output_format": "off"}}
 ]}
EOF
t0=$SECONDS
if "$rfeps" batch --manifest "$work/m.json" --config "$work/cfg/x.json" --out "$work/run" --jobs 2 > "$work/run.txt" 2>&1; then
  fail "the batch should report its failed cases"
fi
[ $((SECONDS - t0)) -lt 25 ] || fail "the 1 s timeout did not stop 'sleep 30' ($((SECONDS - t0)) s)"
grep -q "8 cases (shard 0/1 of 8): 3 ok, 5 failed" "$work/run.txt" || fail "summary line: $(cat "$work/run.txt")"
python3 - "$work/run/cube/noise0.005/seed1/default" <<'PY' || fail "case records"
import json, pathlib, sys
d = pathlib.Path(sys.argv[1])
rec = {p.name: json.loads((p / "case.json").read_text()) for p in d.iterdir()}
a, b = rec["none+rpd"], rec["none+rfeps-rpd"]
assert a["status"] == b["status"] == "ok", (a.get("error"), b.get("error"))
assert a["metrics"] == b["metrics"], (a["metrics"], b["metrics"])  # the same surface
ext = b["reconstruction"]["external"]
assert ext["exit_code"] == 0 and ext["command"].endswith(".ply") and "version_error" in ext, ext
assert (d / "none+rfeps-rpd" / "external_stdout.txt").exists()
c = rec["copy+rpd"]
assert c["status"] == "ok" and c["metrics"] == a["metrics"], (c.get("error"), c.get("metrics"))
assert c["consolidation"]["external"]["version"].startswith("cp (GNU coreutils)"), c["consolidation"]["external"]
expect = {
    "exits1": ["external method 'exits1'", "exit status 3", "the tool complains"],
    "missing": ["external method 'missing'", "cannot run '/nonexistent/tool'", "No such file"],
    "slow": ["external method 'slow'", "timed out after 1 s"],
    "nooutput": ["external method 'nooutput'", "exited with status 0 but wrote no output"],
    "garbage": ["external method 'garbage'", "its output is not a readable mesh"],
}
for name, parts in expect.items():
    r = rec["none+" + name]
    assert r["status"] == "failed", (name, r["status"])
    for p in parts:
        assert p in r["error"], (name, p, r["error"])
print("external: both oracles equal, 5 failures with their reasons")
PY
"$rfeps" report "$work/run" > /dev/null 2>&1 || fail "report"
grep -q "none+slow" "$work/run/summary.md" || fail "the report does not list the failed external case"

# Bad parameters: errors that name the key.
bad() {  # $1 = methods entry, $2 = expected message part
  printf '{"methods": [%s]}' "$1" > "$work/cfg/bad.json"
  if "$rfeps" batch --manifest "$work/m.json" --config "$work/cfg/bad.json" --out "$work/bad" --dry-run > "$work/bad.txt" 2>&1; then
    fail "accepted: $1"
  fi
  grep -qF -- "$2" "$work/bad.txt" || fail "message for $1: $(cat "$work/bad.txt") (expected: $2)"
}
bad '{"consolidation": "none", "reconstruction": "external"}' 'methods[0]: an external method needs "params"'
bad '{"reconstruction": "external", "params": {"name": "a", "command": ["t", "{in}"]}}' 'methods[0].params.command: must name the input and the output file with {in} and {out}'
bad '{"reconstruction": "external", "params": {"name": "a", "command": ["t", "{in}", "{out}", "{nope}"]}}' 'methods[0].params.command[3]: unknown placeholder {nope}'
bad '{"reconstruction": "external", "params": {"name": "a", "command": ["t", "{in}", "{out}"], "speed": 1}}' 'methods[0].params.speed: unknown key'
bad '{"reconstruction": "external", "params": {"name": "a", "command": ["t", "{in}", "{out}"], "timeout_s": 0}}' 'methods[0].params.timeout_s: must be a number > 0'
bad '{"reconstruction": "external", "params": {"name": "a", "command": ["t", "{in}", "{out}", "{config_dir}/nope.mlx"]}}' "names '$work/cfg/nope.mlx' through {config_dir}, which is not a file"
bad '{"reconstruction": "gd", "params": {"name": "a"}}' 'methods[0].params: parameters are for an external method'

# The bytes of a {config_dir} file are part of the case hash.
h1=$("$rfeps" batch --manifest "$work/m.json" --config "$work/cfg/x.json" --out "$work/run" --dry-run | grep none+garbage)
printf 'edited\n' >> "$work/cfg/garbage.txt"
h2=$("$rfeps" batch --manifest "$work/m.json" --config "$work/cfg/x.json" --out "$work/run" --dry-run | grep none+garbage)
h3=$("$rfeps" batch --manifest "$work/m.json" --config "$work/cfg/x.json" --out "$work/run" --dry-run | grep none+rfeps-rpd)
[ "$h1" != "$h2" ] || fail "editing a {config_dir} file left the hash unchanged: $h1"
grep -q "none+rfeps-rpd" <<< "$h3" || fail "dry run"

# The shipped examples on the cube (10K points, 0.5% noise).
"$rfeps" batch --manifest "$work/m.json" --config "$src/configs/experiments/external_examples.json" --out "$work/examples" \
  --jobs 2 > "$work/examples.txt" 2>&1 || { cat "$work/examples.txt"; find "$work/examples" -name case.json -exec grep -h '"error"' {} \; ; fail "shipped examples"; }
python3 - "$work/examples/cube/noise0.005/seed1/default" <<'PY' || fail "shipped example values"
import json, pathlib, sys
d = pathlib.Path(sys.argv[1])
rec = {p.name: json.loads((p / "case.json").read_text()) for p in d.iterdir()}
assert set(rec) == {"none+spr", "none+meshlab-spr", "none+meshlab-bpa", "none+open3d-bpa"}, sorted(rec)
for k, r in rec.items():
    assert r["status"] == "ok", (k, r.get("error"))
    assert 0 < r["metrics"]["cd"] < 5e-4 and r["metrics"]["f1"] > 0.15, (k, r["metrics"])
    if k != "none+spr":
        assert r["reconstruction"]["external"]["version"], (k, r["reconstruction"]["external"])
# Screened Poisson, MeshLab's or ours, closes the cube: genus 0.
for k in ("none+spr", "none+meshlab-spr"):
    h = rec[k]["mesh_health"]
    assert h["closed"] and h["genus"] == 0, (k, h)
print("shipped examples:", {k: round(r["metrics"]["f1"], 3) for k, r in rec.items()})
PY
echo "cli_external: ok"
