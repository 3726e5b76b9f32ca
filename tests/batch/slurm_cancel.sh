#!/usr/bin/env bash
# A task of the job array cancelled mid-run (scancel of one array task while it computes its second
# case), then the same array resubmitted: every record left behind is complete and ok, the resubmitted
# array computes exactly the cases that were missing (nothing lost, nothing computed twice), and the
# cases finished before the cancel keep their records.
# Usage: slurm_cancel.sh RFEPS_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
rfeps="$1"; src="$2"; work="$3"
fail() { echo "slurm_cancel: FAIL: $*" >&2; exit 1; }
# shellcheck source=slurm_cluster.sh
source "$(dirname "${BASH_SOURCE[0]}")/slurm_cluster.sh"
slurm_need
rm -rf "$work"; mkdir -p "$work"
trap slurm_stop EXIT
slurm_start "$work/cluster" || fail "the test cluster did not start"

man="$src/configs/datasets/smoke.json"; cfg="$src/configs/experiments/smoke.json"
out="$work/sweep"
"$rfeps" slurm --manifest "$man" --config "$cfg" --out "$out" --tasks 2 > "$work/write.txt" || fail "rfeps slurm"
# Which cases task 1 owns (the same partition the task computes).
"$rfeps" batch --manifest "$man" --config "$cfg" --out "$out" --shard 1/2 --dry-run | cut -d' ' -f1 > "$work/task1.txt"
[ "$(wc -l < "$work/task1.txt")" -eq 2 ] || fail "task 1 should own 2 cases: $(cat "$work/task1.txt")"
first=$(sed -n 1p "$work/task1.txt"); second=$(sed -n 2p "$work/task1.txt")

array=$(sbatch --parsable "$out/slurm/sweep.sbatch") || fail "sbatch"
array=${array%%;*}
# Cancel task 1 as soon as its first case is recorded: its second case is then being computed.
t0=$SECONDS
until [ -f "$out/$first/case.json" ]; do
  [ $((SECONDS - t0)) -lt 600 ] || fail "task 1's first case never finished"
  sleep 0.1
done
scancel "${array}_1"
slurm_wait 600 "$array" || fail "the array did not end after the cancel"
[ ! -f "$out/$second/case.json" ] || fail "task 1 finished its second case before the cancel (too fast to test)"

python3 - "$out" "$work/before.json" <<'PY' || fail "records after the cancel"
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
recs = {}
for f in out.rglob("case.json"):
    r = json.loads(f.read_text())  # complete: every record left behind parses
    assert r["status"] == "ok", (f, r.get("error"))
    recs[str(f.parent.relative_to(out))] = r["started_at"]
assert len(recs) == 3, sorted(recs)  # task 0's two cases and task 1's first
pathlib.Path(sys.argv[2]).write_text(json.dumps(recs))
print("after the cancel:", len(recs), "complete records")
PY

# Resubmit the same array and the report.
array2=$(sbatch --parsable "$out/slurm/sweep.sbatch") || fail "resubmit"; array2=${array2%%;*}
report=$(sbatch --parsable --dependency=afterany:"$array2" "$out/slurm/report.sbatch") || fail "report"; report=${report%%;*}
slurm_wait 900 "$array2" "$report" || fail "the resubmitted sweep did not finish"

python3 - "$out" "$work/before.json" <<'PY' || fail "records after the resubmission"
import json, pathlib, sys
out = pathlib.Path(sys.argv[1]); before = json.loads(pathlib.Path(sys.argv[2]).read_text())
recs = {str(f.parent.relative_to(out)): json.loads(f.read_text()) for f in out.rglob("case.json")}
assert len(recs) == 4 and all(r["status"] == "ok" for r in recs.values()), {k: r["status"] for k, r in recs.items()}
for cid, started in before.items():
    assert recs[cid]["started_at"] == started, ("recomputed", cid)  # nothing computed twice
runs = [json.loads((out / f"batch-shard{i}of2.json").read_text()) for i in (0, 1)]
assert [r["ran"] for r in runs] == [0, 1] and [r["reused"] for r in runs] == [2, 1], runs  # nothing lost
s = json.loads((out / "summary.json").read_text())
assert s["cases"]["ok"] == 4, s["cases"]
print("after the resubmission: 4 ok, 1 computed, 3 reused")
PY
echo "slurm_cancel: ok"
