#!/usr/bin/env bash
# Times this project's dynamics calls against Pinocchio's on any URDFs (public robots, say
# example-robot-data's Panda, UR5 and iCub), on this machine: for each URDF, first checks that
# Pinocchio loads the same model (check_urdf_pinocchio.py: H, C dq + g and g at random states
# to 1e-9, the joints in the same order), then runs examples/compare_calls.rs and
# pinocchio_calls.cpp (RNEA, CRBA, forward dynamics, one RK4 step of 25 us; 64 fixed states,
# 200 000 calls, best of three passes) in ROUNDS interleaved rounds. Prints a Markdown table
# (min / median ns per call, and Pinocchio's time over ours, the median of the per-round
# ratios) and keeps the raw rounds in target/compare/robots_raw.jsonl.
#
#   ROUNDS=5 benches/compare/robots.sh URDF [URDF ...]
#
# Only URDFs with revolute and prismatic joints (continuous joints are (cos, sin) pairs in
# Pinocchio's state, which the timed programs do not draw). Needs what run.sh needs; the
# Pinocchio program compiles in about 1.5 minutes the first time.
set -euo pipefail
if [ $# -eq 0 ]; then
  echo "usage: [ROUNDS=5] $0 URDF [URDF ...]" >&2
  exit 2
fi
URDFS=()
for urdf in "$@"; do
  if [ ! -f "$urdf" ]; then
    echo "robots.sh: no such URDF file: $urdf" >&2
    exit 2
  fi
  URDFS+=("$(cd "$(dirname "$urdf")" && pwd)/$(basename "$urdf")")
done
cd "$(dirname "$0")/../.."
ROUNDS="${ROUNDS:-5}"
# shellcheck source=benches/compare/setup.sh
. benches/compare/setup.sh

cargo build --release --quiet --example compare_calls --example model_terms
pinocchio_build pinocchio_calls
for urdf in "${URDFS[@]}"; do
  echo "checking $urdf against Pinocchio" >&2
  "$VENV/bin/python" benches/compare/check_urdf_pinocchio.py "$urdf" \
    target/release/examples/model_terms 3 >&2
done

RAW="$OUT/robots_raw.jsonl"
: > "$RAW"
for urdf in "${URDFS[@]}"; do
  target/release/examples/model_terms --urdf "$urdf" | "$VENV/bin/python" -c '
import json, sys
print(json.dumps({"urdf": sys.argv[1], "dof": len(json.load(sys.stdin)["joints"])}))
' "$(basename "$urdf" .urdf)" >> "$RAW"
done
for round in $(seq 1 "$ROUNDS"); do
  for urdf in "${URDFS[@]}"; do
    # Our side without the rapier step, which the table does not show.
    for program in compare pinocchio; do
      if [[ $program == compare ]]; then
        cmd=(target/release/examples/compare_calls "$urdf" --no-rapier)
      else
        cmd=("$OUT/pinocchio_calls" "$urdf")
      fi
      "${cmd[@]}" 2>/dev/null \
        | sed "s|}\$|, \"urdf\": \"$(basename "$urdf" .urdf)\", \"round\": $round}|" >> "$RAW"
    done
  done
  echo "round $round of $ROUNDS done" >&2
done
"$VENV/bin/python" benches/compare/summarize_robots.py "$RAW" | tee "$OUT/robots_table.md"
