#!/usr/bin/env bash
# A one-node SLURM cluster for the slurm tests, sourced by slurm_sweep.sh and slurm_cancel.sh:
# munged, slurmctld and slurmd of Debian's munge / slurm-wlm (installed by scripts/setup.sh) on
# localhost, every file (key, configuration, state, logs, sockets) in one temporary folder, ports
# picked at random, so nothing of the machine's own configuration is touched or used.
#   slurm_start DIR   starts the daemons, exports SLURM_CONF, waits until the node is idle
#   slurm_stop        stops them (the tests call it from an EXIT trap)
#   slurm_wait SECONDS JOBID...   waits until the jobs have left the queue (fails at the bound)
# slurmd must run as root to start jobs; without root the tests are skipped (exit 77), unless
# RFEPS_REQUIRE_SLURM=1 (as in .ci/run), which turns the skip into a failure.

slurm_need() {
  local why=""
  [ "$(id -u)" -eq 0 ] || why="slurmd needs root to start jobs"
  for b in munged slurmctld slurmd sbatch squeue scancel sinfo; do
    command -v "$b" > /dev/null 2>&1 || why="$b not found (scripts/setup.sh installs slurm-wlm and munge)"
  done
  if [ -n "$why" ]; then
    if [ "${RFEPS_REQUIRE_SLURM:-0}" = "1" ]; then echo "slurm test: FAIL: $why" >&2; exit 1; fi
    echo "slurm test: SKIPPED: $why" >&2; exit 77
  fi
}

slurm_start() {
  SLURM_TEST_DIR="$1"
  local d="$SLURM_TEST_DIR"
  rm -rf "$d"; mkdir -p "$d"/{munge,state,spool,log,run}
  chmod 700 "$d/munge"
  head -c 1024 /dev/urandom > "$d/munge/munge.key"; chmod 400 "$d/munge/munge.key"
  munged --force --key-file="$d/munge/munge.key" --socket="$d/munge/socket" --pid-file="$d/munge/munged.pid" \
    --log-file="$d/log/munged.log" --seed-file="$d/munge/seed" || { echo "munged did not start" >&2; return 1; }
  local host cpus port
  host=$(hostname -s); cpus=$(nproc); port=$((20000 + RANDOM % 20000))
  cat > "$d/slurm.conf" <<CONF
ClusterName=rfepstest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$d/munge/socket
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/run/slurmctld.pid
SlurmdPidFile=$d/run/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$d/slurm.conf"
  slurmctld -i || { cat "$d/log/slurmctld.log" >&2; return 1; }
  slurmd || { cat "$d/log/slurmd.log" >&2; return 1; }
  local t
  for t in $(seq 1 60); do
    if [ "$(sinfo -h -o %T 2>/dev/null)" = "idle" ]; then return 0; fi
    sleep 0.5
  done
  echo "the test cluster's node did not become idle:" >&2; sinfo >&2 || true
  tail -20 "$d/log/slurmctld.log" "$d/log/slurmd.log" >&2
  return 1
}

slurm_stop() {
  local d="${SLURM_TEST_DIR:-}"
  [ -n "$d" ] || return 0
  local f pid
  for f in "$d/run/slurmd.pid" "$d/run/slurmctld.pid" "$d/munge/munged.pid"; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  SLURM_TEST_DIR=""
}

slurm_wait() {
  local bound="$1"; shift
  local ids; ids=$(IFS=,; echo "$*")
  local t0=$SECONDS
  while [ -n "$(squeue -h -j "$ids" 2>/dev/null)" ]; do
    if [ $((SECONDS - t0)) -gt "$bound" ]; then
      echo "jobs $ids still queued after $bound s:" >&2; squeue >&2; return 1
    fi
    sleep 1
  done
}
