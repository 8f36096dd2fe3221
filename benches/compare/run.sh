#!/usr/bin/env bash
# Benchmarks this project's dynamics against Pinocchio and MuJoCo on the CRS A465, on this
# machine, from a fresh clone: installs pin and mujoco from PyPI into target/compare-venv,
# checks that both load the same model as this project (H and C dq + g at four states, to
# 1e-9), builds the small C/C++ programs here against the wheels' headers and libraries, and
# times the same calls by the same method in ROUNDS interleaved rounds (default 5). Prints a
# Markdown table (the README's speed table) and keeps the raw rounds in target/compare/.
#
#   benches/compare/run.sh [ROUNDS]
#
# Needs python3 (3.9+) with venv, g++ and gcc. About 4 minutes the first time (the Pinocchio
# program's templates take 1.5 min to compile), then 1 minute per run.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROUNDS="${1:-5}"
URDF=assets/crs_a465/crs_a465.urdf
# shellcheck source=benches/compare/setup.sh
. benches/compare/setup.sh

cargo build --release --quiet --example compare_calls --example model_terms --example paper_table
"$VENV/bin/python" benches/compare/check_models.py "$URDF" target/release/examples/model_terms

for program in pinocchio_calls pinocchio_paper; do
  pinocchio_build "$program"
done
gcc -O3 -std=c11 -I"$MJ/include" benches/compare/mujoco_calls.c -o "$OUT/mujoco_calls" \
  "$MJ"/libmujoco.so.* -Wl,-rpath,"$MJ"
g++ -O3 -std=c++17 -I"$MJ/include" benches/compare/mujoco_paper.cpp -o "$OUT/mujoco_paper" \
  "$MJ"/libmujoco.so.* -Wl,-rpath,"$MJ"

RAW="$OUT/raw.jsonl"
: > "$RAW"
for round in $(seq 1 "$ROUNDS"); do
  for program in target/release/examples/compare_calls "$OUT/pinocchio_calls" "$OUT/mujoco_calls" \
                 "$OUT/pinocchio_paper" "$OUT/mujoco_paper"; do
    "$program" "$URDF" 2>/dev/null | sed "s/}\$/, \"round\": $round}/" >> "$RAW"
  done
  # This project's paper loop: paper_table's runs (the two laws in parallel, one core each).
  target/release/examples/paper_table --json 2>/dev/null | "$VENV/bin/python" -c '
import json, sys
d = json.load(sys.stdin)
for c in d["controllers"]:
    print(json.dumps({"lib": "smc-arm", "law": c["controller"], "rmse_deg": c["metrics"]["rmse_deg"], "wall_s": c["wall_s"], "round": int(sys.argv[1])}))
' "$round" >> "$RAW"
  echo "round $round of $ROUNDS done" >&2
done
"$VENV/bin/python" benches/compare/summarize.py "$RAW" | tee "$OUT/table.md"
