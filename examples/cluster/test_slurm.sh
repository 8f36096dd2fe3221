#!/usr/bin/env bash
# The Slurm launcher, really run: starts a one-node Slurm cluster on this machine (munge,
# slurmctld and slurmd from Debian's packages, installed where missing), submits a sweep through
# examples/cluster/submit_slurm.sh as a job array of 4 shards and a merge job, and checks that
# the merged results.csv equals the unsharded run's rows (every column but wall times); then
# submits it again, requeues a running shard (Slurm kills it and runs it again, and the shard
# resumes from what it wrote), and checks the rows once more. Every daemon it started is stopped,
# by PID, on every exit path.
#
#   examples/cluster/test_slurm.sh [SWEEP_BIN]
#
# SWEEP_BIN: the sweep command to run (default: target/debug/sweep, which `cargo test
# --workspace` builds; otherwise built here). Needs root (it installs packages and runs the
# daemons); prints "skipped: ..." and exits 0 where it cannot run (not root, no packages).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$ROOT"
started=$(date +%s)
skip() {
  echo "skipped: $*"
  exit 0
}
[ "$(id -u)" -eq 0 ] || skip "the one-node Slurm test needs root (packages and daemons)"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
  || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  command -v apt-get >/dev/null || skip "no apt-get to install Slurm and munge"
  install() {
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      slurmctld slurmd slurm-client munge >/dev/null
  }
  if ! install 2>/dev/null; then
    apt-get update -q >/dev/null 2>&1 || true
    install || skip "Debian's slurmctld, slurmd, slurm-client and munge did not install"
  fi
fi
SWEEP_BIN="${1:-$ROOT/target/debug/sweep}"
if [ ! -x "$SWEEP_BIN" ]; then
  cargo build --quiet --bin sweep
  SWEEP_BIN="$ROOT/target/debug/sweep"
fi

WORK="$(mktemp -d /tmp/smc-slurm-test.XXXXXX)"
chmod 700 "$WORK"
PIDS=()
cleanup() {
  local status=$?
  for pid in "${PIDS[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$status" -ne 0 ]; then
    echo "test_slurm: failed; the daemons' logs:" >&2
    tail -n 20 "$WORK"/*.log >&2 2>/dev/null || true
  fi
  rm -rf "$WORK"
  exit "$status"
}
trap cleanup EXIT INT TERM

# munge, with a key and socket of its own.
dd if=/dev/urandom of="$WORK/munge.key" bs=1024 count=1 status=none
chmod 600 "$WORK/munge.key"
munged --foreground --force --key-file="$WORK/munge.key" --socket="$WORK/munge.sock" \
  --pid-file="$WORK/munged.pid" --log-file="$WORK/munged.log" --seed-file="$WORK/munge.seed" \
  >"$WORK/munged.out.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$WORK/munge.sock" ] && break; sleep 0.1; done
[ -S "$WORK/munge.sock" ] || { echo "test_slurm: munged did not start" >&2; exit 1; }

# A one-node cluster: this machine, 4 CPUs declared (the shard job asks for 4; the node's own
# count is overridden), everything under $WORK, ports away from a real Slurm's.
NODE="$(hostname -s)"
export SLURM_CONF="$WORK/slurm.conf"
cat > "$SLURM_CONF" <<EOF
ClusterName=smctest
SlurmctldHost=$NODE
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$WORK/munge.sock
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
MpiDefault=none
NodeName=$NODE CPUs=4 RealMemory=8192 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
mkdir -p "$WORK/state" "$WORK/spool"
slurmctld -D -i -f "$SLURM_CONF" >"$WORK/slurmctld.out.log" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >"$WORK/slurmd.out.log" 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 120); do
  state="$(sinfo -h -n "$NODE" -o %T 2>/dev/null || true)"
  [ "$state" = "idle" ] && break
  sleep 0.5
done
[ "$state" = "idle" ] || { echo "test_slurm: node $NODE is '$state', not idle, after 60 s" >&2; exit 1; }
echo "test_slurm: one-node cluster up ($NODE idle) after $(($(date +%s) - started)) s"

# Waits until no job of this cluster is pending or running (timeout $1 s), then checks that
# every job and array task named in $2.. completed.
wait_jobs() {
  local timeout=$1
  shift
  for _ in $(seq $((timeout * 2))); do
    [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
    sleep 0.5
  done
  if [ -n "$(squeue -h -o %i)" ]; then
    echo "test_slurm: jobs still queued after $timeout s:" >&2
    squeue >&2
    exit 1
  fi
  for job in "$@"; do
    local s
    s="$(scontrol -o show job "$job" 2>/dev/null | grep -o 'JobState=[A-Z]*' | sort -u | tr '\n' ' ')"
    if [ "$s" != "JobState=COMPLETED " ]; then
      echo "test_slurm: job $job ended as: $s" >&2
      exit 1
    fi
  done
}

# Rows of a results.csv without its wall-time columns, sorted: what must not depend on sharding.
rows() {
  python3 - "$1" <<'PY'
import csv, sys
with open(sys.argv[1], newline="") as f:
    table = list(csv.reader(f))
keep = [i for i, name in enumerate(table[0]) if "wall" not in name]
for row in sorted(table[1:]):
    print(",".join(row[i] for i in keep))
PY
}

# Submits through the launcher from $WORK (where Slurm writes the jobs' logs); sets ARRAY and
# MERGE from what it prints ("submitted shards as job A (array 1-N) and the merge as job M").
submit() {
  (cd "$WORK" && SWEEP_BIN="$SWEEP_BIN" "$ROOT/examples/cluster/submit_slurm.sh" "$@") \
    > "$WORK/submitted"
  ARRAY=$(grep -o 'shards as job [0-9]*' "$WORK/submitted" | grep -o '[0-9]*$')
  MERGE=$(grep -o 'merge as job [0-9]*' "$WORK/submitted" | grep -o '[0-9]*$')
}

# 1. The payload sweep as 4 shards, against the unsharded run.
"$SWEEP_BIN" assets/sweeps/payload.toml --out "$WORK/whole" >/dev/null 2>&1
submit "$ROOT/assets/sweeps/payload.toml" 4 "$WORK/sharded"
wait_jobs 120 "$ARRAY" "$MERGE"
for file in results.csv results.arrow summary.json; do
  [ -s "$WORK/sharded/$file" ] || { echo "test_slurm: the merge wrote no $file" >&2; exit 1; }
done
if ! diff <(rows "$WORK/whole/results.csv") <(rows "$WORK/sharded/results.csv") >/dev/null; then
  echo "test_slurm: the merged rows differ from the unsharded run's" >&2
  exit 1
fi
echo "test_slurm: ($(($(date +%s) - started)) s) 4 shards and the merge: the unsharded run's $(($(wc -l < "$WORK/whole/results.csv") - 1)) rows"

# 2. A longer sweep (400 draws), whose shard 1 is requeued while it runs: Slurm kills the task
# and runs it again, and it resumes (--resume) from the rows its first attempt wrote.
sed -e 's/^samples = .*/samples = 400/' assets/sweeps/payload.toml > "$WORK/payload_long.toml"
sed -i "s|^scenario = \"\\(.*\\)\"|scenario = \"$ROOT/assets/sweeps/\\1\"|" "$WORK/payload_long.toml"
"$SWEEP_BIN" "$WORK/payload_long.toml" --out "$WORK/long_whole" >/dev/null 2>&1
submit "$WORK/payload_long.toml" 4 "$WORK/long_sharded"
requeued=""
for _ in $(seq 240); do
  if [ "$(squeue -h -j "${ARRAY}_1" -o %T 2>/dev/null)" = "RUNNING" ]; then
    sleep 1
    scontrol requeue "${ARRAY}_1" && requeued=yes
    echo "test_slurm: ($(($(date +%s) - started)) s) requeued shard 1 while it ran"
    # Slurm makes a requeued job eligible only after a delay (its BeginTime); a user would
    # wait it out, the test brings it forward once the kill is done.
    for _ in $(seq 120); do
      [ "$(squeue -h -j "${ARRAY}_1" -o %T 2>/dev/null)" = "PENDING" ] && break
      sleep 0.25
    done
    scontrol update JobId="${ARRAY}_1" StartTime=now 2>/dev/null || true
    break
  fi
  sleep 0.25
done
[ -n "$requeued" ] || { echo "test_slurm: shard 1 never ran, so it was not requeued" >&2; exit 1; }
wait_jobs 240 "$ARRAY" "$MERGE"
restarts="$(scontrol -o show job "${ARRAY}_1" | grep -o 'Restarts=[0-9]*')"
[ "$restarts" = "Restarts=1" ] || { echo "test_slurm: shard 1 shows $restarts" >&2; exit 1; }
if ! diff <(rows "$WORK/long_whole/results.csv") <(rows "$WORK/long_sharded/results.csv") >/dev/null; then
  echo "test_slurm: after the requeue the merged rows differ from the unsharded run's" >&2
  exit 1
fi
echo "test_slurm: ($(($(date +%s) - started)) s) shard 1 requeued while running ($restarts), resumed: the unsharded run's $(($(wc -l < "$WORK/long_whole/results.csv") - 1)) rows"
echo "test_slurm: passed in $(($(date +%s) - started)) s"
