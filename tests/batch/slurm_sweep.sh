#!/usr/bin/env bash
# `rfeps slurm` on a real (one-node) SLURM cluster: the shipped smoke sweep as a 2-task job array
# plus the report job, exactly the README's "On a cluster" commands. Checks that every case is ok,
# that each case was computed once, by one task, that the report job wrote the summary, and that
# the metrics equal those of a plain `rfeps batch` of the same sweep (same threads per case).
# Usage: slurm_sweep.sh RFEPS_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
rfeps="$1"; src="$2"; work="$3"
fail() { echo "slurm_sweep: FAIL: $*" >&2; exit 1; }
# shellcheck source=slurm_cluster.sh
source "$(dirname "${BASH_SOURCE[0]}")/slurm_cluster.sh"
slurm_need
rm -rf "$work"; mkdir -p "$work"
trap slurm_stop EXIT
slurm_start "$work/cluster" || fail "the test cluster did not start"

man="$src/configs/datasets/smoke.json"; cfg="$src/configs/experiments/smoke.json"
"$rfeps" batch --manifest "$man" --config "$cfg" --out "$work/plain" --jobs 2 --omp-threads 1 > "$work/plain.txt" 2>&1 \
  || { cat "$work/plain.txt"; fail "plain batch"; }

# Without --submit: scripts and the command to submit them, nothing queued.
( cd "$src" && "$rfeps" slurm --manifest configs/datasets/smoke.json --config configs/experiments/smoke.json \
    --out "$work/dry" --tasks 2 --partition debug --time 30 ) > "$work/dry.txt" || fail "rfeps slurm without --submit"
grep -q '^#SBATCH --partition=debug$' "$work/dry/slurm/sweep.sbatch" || fail "partition line"
grep -q '^#SBATCH --time=30$' "$work/dry/slurm/sweep.sbatch" || fail "time line"
# sbatch itself accepts the script (--test-only: checks it against the cluster without queueing it).
sbatch --test-only "$work/dry/slurm/sweep.sbatch" > "$work/testonly.txt" 2>&1 || { cat "$work/testonly.txt"; fail "sbatch --test-only"; }
grep -q "sbatch --parsable $work/dry/slurm/sweep.sbatch" "$work/dry.txt" || fail "printed commands: $(cat "$work/dry.txt")"
[ -z "$(squeue -h)" ] || fail "something was queued without --submit"
grep -q -- '--shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT:-2}"' "$work/dry/slurm/sweep.sbatch" || fail "sweep.sbatch"
grep -q '^#SBATCH --array=0-1$' "$work/dry/slurm/sweep.sbatch" || fail "array line"

# The README's command (run from the source folder, as a user would).
( cd "$src" && "$rfeps" slurm --manifest configs/datasets/smoke.json --config configs/experiments/smoke.json \
    --out "$work/sweep" --tasks 2 --submit ) > "$work/submit.txt" 2>&1 || { cat "$work/submit.txt"; fail "submit"; }
array=$(sed -n 's/^array_job_id=//p' "$work/submit.txt"); report=$(sed -n 's/^report_job_id=//p' "$work/submit.txt")
[ -n "$array" ] && [ -n "$report" ] || fail "job ids: $(cat "$work/submit.txt")"
slurm_wait 900 "$array" "$report" || fail "the sweep did not finish"

[ -f "$work/sweep/summary.json" ] || { cat "$work/sweep/slurm/logs/"* >&2; fail "the report job wrote no summary.json"; }
[ -f "$work/sweep/report.html" ] || fail "the report job wrote no report.html"
for i in 0 1; do
  [ -f "$work/sweep/batch-shard${i}of2.json" ] || { cat "$work/sweep/slurm/logs/"* >&2; fail "task $i left no run record"; }
done
python3 - "$work/plain" "$work/sweep" <<'PY' || fail "slurm results differ from the plain batch"
import json, pathlib, sys
plain, sweep = (pathlib.Path(a) for a in sys.argv[1:3])
def cases(root):
    return {str(f.parent.relative_to(root)): json.loads(f.read_text()) for f in root.rglob("case.json")}
a, b = cases(plain), cases(sweep)
assert len(a) == 4 and set(a) == set(b), (sorted(a), sorted(b))
for cid in a:
    assert b[cid]["status"] == "ok", (cid, b[cid].get("error"))
    assert a[cid]["hash"] == b[cid]["hash"], cid
    for key in ("metrics", "mesh_health", "ground_truth_topology"):
        assert a[cid][key] == b[cid][key], (cid, key, a[cid][key], b[cid][key])
# Each case ran once, in one task: the two run records add up to the cases, none reused.
runs = [json.loads((sweep / f"batch-shard{i}of2.json").read_text()) for i in (0, 1)]
assert sum(r["ran"] for r in runs) == 4 and all(r["reused"] == 0 and r["failed"] == 0 for r in runs), runs
assert all(r["cases_in_shard"] == 2 for r in runs), runs
s = json.loads((sweep / "summary.json").read_text())
assert s["cases"]["total"] == 4 and s["cases"]["ok"] == 4, s["cases"]
print("slurm sweep: 4 cases ok, metrics equal to the plain batch")
PY
echo "slurm_sweep: ok"
