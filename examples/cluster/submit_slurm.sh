#!/bin/bash
# Submits a sweep to Slurm: builds the sweep command once, then a job array of SHARDS tasks
# (one shard each, on a shared file system) and a merge job that waits for all of them.
#
#   examples/cluster/submit_slurm.sh assets/sweeps/monte_carlo.toml 16 /shared/sweeps/mc
#
# Arguments: the sweep file, the number of shards (default 8), the output folder (default
# sweep_out, on a file system every node sees). Extra sbatch options (partition, account) go in
# SBATCH_PARTITION / SBATCH_ACCOUNT, which sbatch reads itself; SWEEP_BIN, when set, is the sweep
# command to run instead of the release build made here. examples/cluster/test_slurm.sh runs this
# on a one-node Slurm cluster.
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 SWEEP.toml [SHARDS] [OUT]" >&2
  exit 2
fi
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
export CLUSTER_DIR="$ROOT/examples/cluster"
export SWEEP_FILE="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
export SHARDS="${2:-8}"
export OUT="$(mkdir -p "${3:-sweep_out}" && cd "${3:-sweep_out}" && pwd)"
export FIGURES="${FIGURES:-$OUT/figures}"
# The sweep command: SWEEP_BIN when it is set (a build of your own), else built here once.
if [ -z "${SWEEP_BIN:-}" ]; then
  (cd "$ROOT" && cargo build --release --bin sweep)
  SWEEP_BIN="$ROOT/target/release/sweep"
fi
export SWEEP_BIN
array=$(sbatch --parsable --array="1-$SHARDS" --export=ALL "$CLUSTER_DIR/slurm_shard.sbatch")
merge=$(sbatch --parsable --dependency="afterok:$array" --export=ALL "$CLUSTER_DIR/slurm_merge.sbatch")
echo "submitted shards as job $array (array 1-$SHARDS) and the merge as job $merge; results in $OUT"
