"""Summarises robots.sh's rounds: per robot and call, this project's and Pinocchio's min and
median over the rounds (ns), and Pinocchio's time over ours (per round, then the median), as
a Markdown table headed by the date, the machine and the command.

usage: python summarize_robots.py RAW.jsonl
"""

import json
import statistics
import sys

from summarize import cpu_and_cores, today

CALLS = [
    ("rnea", "RNEA"),
    ("crba", "CRBA"),
    ("forward_dynamics", "forward dynamics"),
    ("rk4_step_25us", "RK4 step, 25 us"),
]


def cell(t):
    return f"{min(t.values()):.0f} / {statistics.median(t.values()):.0f}"


def main():
    everything = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    dof = {r["urdf"]: r["dof"] for r in everything if "dof" in r}
    times = {}
    for r in everything:
        if "call" in r:
            times.setdefault((r["urdf"], r["lib"], r["call"]), {})[r["round"]] = r["ns"]
    rounds = sorted({r["round"] for r in everything if "round" in r})
    print(f"Measured {today()} on {cpu_and_cores()}, {len(rounds)} interleaved rounds, by "
          "`benches/compare/robots.sh`; ns per call, min / median over the rounds; the ratio is "
          "Pinocchio's time over this project's (median of the per-round ratios). Ours: forward "
          "dynamics by CRBA + RNEA + a Cholesky (sparse on a branching tree), the RK4 step on the "
          "analytic plant's path for the model; Pinocchio: ABA, RK4 on ABA.\n")
    print("| robot (joints) | call | smc-arm | Pinocchio 4.1 | ratio |")
    print("|---|---|---:|---:|---:|")
    for robot in dof:
        for call, label in CALLS:
            ours = times.get((robot, "smc-arm", call))
            theirs = times.get((robot, "pinocchio", call))
            if not ours or not theirs:
                continue
            ratios = [theirs[k] / ours[k] for k in theirs if k in ours]
            print(f"| {robot} ({dof[robot]}) | {label} | {cell(ours)} | {cell(theirs)} | "
                  f"{statistics.median(ratios):.2f}x |")


if __name__ == "__main__":
    main()
