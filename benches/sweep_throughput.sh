#!/usr/bin/env bash
# The sweep runner's batched throughput: assets/sweeps/throughput_64.toml (64 cases x 2 laws,
# 2 s runs of the paper scenario, all completing) on one thread, every run alone (--lanes 1)
# against eight runs per batch (--lanes 8, the default), in interleaved rounds; prints the min
# and median wall
# times and their ratio, and fails if the two result files differ anywhere but the wall time.
#
#   benches/sweep_throughput.sh [ROUNDS]      (default 5; release build of the sweep command)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-5}"
cargo build --release --quiet --bin sweep
bin="target/release/sweep"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
declare -a alone batched
for ((r = 1; r <= rounds; r++)); do
  for lanes in 1 8; do
    rm -rf "$work/out$lanes"
    start=$EPOCHREALTIME
    "$bin" assets/sweeps/throughput_64.toml --out "$work/out$lanes" --threads 1 --lanes "$lanes" >/dev/null 2>&1
    end=$EPOCHREALTIME
    t=$(python3 -c "print($end - $start)")
    if [[ $lanes == 1 ]]; then alone+=("$t"); else batched+=("$t"); fi
  done
done
python3 - "$work" "${alone[*]}" "${batched[*]}" <<'PY'
import csv, statistics, sys
work, alone, batched = sys.argv[1], list(map(float, sys.argv[2].split())), list(map(float, sys.argv[3].split()))
def rows(path):
    table = list(csv.reader(open(path)))
    wall = [i for i, name in enumerate(table[0]) if name.startswith("wall")]
    return [[v for i, v in enumerate(r) if i not in wall] for r in table]
if rows(f"{work}/out1/results.csv") != rows(f"{work}/out8/results.csv"):
    sys.exit("the batched rows differ from the rows of the runs alone")
a, b = min(alone), min(batched)
ma, mb = statistics.median(alone), statistics.median(batched)
print(f"throughput_64, 128 runs of 2 s, one thread, {len(alone)} interleaved rounds:")
print(f"  each run alone : min {a:.2f} s, median {ma:.2f} s")
print(f"  8 runs a batch : min {b:.2f} s, median {mb:.2f} s")
print(f"  batched throughput: {a / b:.2f}x (min / min), {ma / mb:.2f}x (median / median); rows equal")
PY
