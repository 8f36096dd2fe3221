"""Speed of the bindings, side by side with the Rust binary (docs/python.md, Speed).

    python python/examples/speed.py [--paper-table PATH] [--rounds N]

1. The paper's study (its two 10 s runs at 20 kHz) from Python against the `paper_table`
   binary's own study time (its JSON `study_wall_s`), best of N rounds each.
2. A controller written in Python against a registered law: the extra wall time per control
   sample of a Python `compute` returning a preallocated torque, against `pd_gravity`, each run
   alone on 2 s of the paper scenario (40 000 samples).
Build the extension in release (`pip install ./python`) before timing it.
"""

import argparse
import json
import pathlib
import subprocess
import time

import numpy as np
import smc_arm

ROOT = pathlib.Path(__file__).resolve().parents[2]


class Constant:
    """The cheapest Python controller: the call itself is what is measured."""

    name = "python_constant"

    def __init__(self, n):
        self.tau = np.zeros(n)

    def compute(self, t, q, dq, q_ref, dq_ref, ddq_ref):
        return self.tau


def best(f, rounds):
    times = []
    for _ in range(rounds):
        started = time.perf_counter()
        f()
        times.append(time.perf_counter() - started)
    return min(times)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--paper-table", default=str(ROOT / "target/release/examples/paper_table"))
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()

    binary = []
    for _ in range(args.rounds):
        out = subprocess.run([args.paper_table, "--json"], check=True, capture_output=True, text=True)
        binary.append(json.loads(out.stdout)["study_wall_s"])
    paper = smc_arm.Scenario.paper()
    python = best(lambda: paper.run(), args.rounds)
    print(f"paper study: paper_table {min(binary):.3f} s, Python {python:.3f} s "
          f"({python / min(binary):.2f}x), best of {args.rounds}")

    scenario = smc_arm.Scenario.paper()
    scenario.duration = 2.0
    samples = round(scenario.duration * scenario.control_rate)
    builtin = best(lambda: scenario.run(controllers=[{"law": "pd_gravity"}]), args.rounds)
    constant = best(lambda: scenario.run(controllers=[Constant(scenario.dof)]), args.rounds)
    print(f"per sample: pd_gravity {1e6 * builtin / samples:.2f} us, a Python compute "
          f"{1e6 * constant / samples:.2f} us: {1e6 * (constant - builtin) / samples:.2f} us more")


if __name__ == "__main__":
    main()
