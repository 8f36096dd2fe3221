"""Summarises run.sh's rounds: per library and call, the min and median over the rounds (ns),
and the ratio to this project's time for the same call (per round, then the median), as a
Markdown table headed by the date, the machine and the command.

usage: python summarize.py RAW.jsonl
"""

import json
import os
import platform
import statistics
import sys
import time

CALLS = [
    ("rnea", "RNEA, C dq + g (ddq = 0)"),
    ("crba", "CRBA, H(q)"),
    ("forward_dynamics", "forward dynamics (ours: CRBA + RNEA + Cholesky; Pinocchio: ABA; MuJoCo: mj_forward)"),
    ("forward_dynamics_kernel", "forward dynamics, this project's chain kernel"),
    ("forward_dynamics_closed_form", "forward dynamics, this project's closed form (the plant's path)"),
    ("rk4_step_25us", "one RK4 step of 25 us (4 forward dynamics)"),
    ("euler_step_50us", "one Euler step of 50 us (MuJoCo mj_step)"),
    ("rapier_step_50us", "one rapier multibody step of 50 us (this project's rapier plant)"),
]
LIBS = ["smc-arm", "pinocchio", "mujoco"]


def cpu():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def today():
    return time.strftime("%Y-%m-%d")


def cpu_and_cores():
    return f"{cpu()}, {os.cpu_count()} cores"


def main():
    everything = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    rows = [r for r in everything if "call" in r]
    loops = [r for r in everything if "law" in r]
    times = {}
    for r in rows:
        times.setdefault((r["lib"], r["call"]), {})[r["round"]] = r["ns"]
    rounds = sorted({r["round"] for r in rows})
    print(f"Measured {today()} on {cpu_and_cores()}, "
          f"{len(rounds)} interleaved rounds, by `benches/compare/run.sh`; ns per call, "
          "min / median over the rounds; the ratio is the other library's time over this "
          "project's for the same call (median of the per-round ratios).\n")
    print("| call (CRS A465, 3 joints) | smc-arm | Pinocchio 4.1 | ratio | MuJoCo 4.0 | ratio |")
    print("|---|---:|---:|---:|---:|---:|")
    for call, label in CALLS:
        cells = []
        ours = times.get(("smc-arm", call))
        if call == "euler_step_50us":
            ours = times.get(("smc-arm", "rapier_step_50us"))
        for lib in LIBS:
            t = times.get((lib, call))
            if lib == "smc-arm" and call == "euler_step_50us":
                t = None
            if not t:
                cells.append("")
                if lib != "smc-arm":
                    cells.append("")
                continue
            v = list(t.values())
            cells.append(f"{min(v):.0f} / {statistics.median(v):.0f}")
            if lib != "smc-arm":
                if ours:
                    ratios = [t[k] / ours[k] for k in t if k in ours]
                    cells.append(f"{statistics.median(ratios):.2f}x" + (" (vs rapier)" if call == "euler_step_50us" else ""))
                else:
                    cells.append("")
        print(f"| {label} | " + " | ".join(cells) + " |")
    ok = paper_loops(loops)
    sys.exit(0 if ok else 1)


def paper_loops(loops):
    """The 10 s paper loop per law: RMSE per joint (deg, from the last round; every round gives
    the same) and the wall time, min / median over the rounds; SFSSMC must agree with this
    project to the printed digit (4 decimals), the proposed law within 0.003 deg (its rounding
    sensitivity)."""
    if not loops:
        return True
    print("\nThe paper's 10 s loop (20 kHz control, RK4 at 25 us; this project: paper_table, the two "
          "laws in parallel, one core each; the others one after the other):\n")
    print("| law | library | RMSE e1, e2, e3 (deg) | wall time, s (min / median) |")
    print("|---|---|---|---:|")
    ok = True
    ours = {r["law"]: r["rmse_deg"] for r in loops if r["lib"] == "smc-arm"}
    for law in ["proposed", "sfssmc"]:
        for lib, label in [("smc-arm", "smc-arm"), ("pinocchio", "Pinocchio 4.1"), ("mujoco", "MuJoCo 4.0")]:
            runs = [r for r in loops if r["lib"] == lib and r["law"] == law]
            if not runs:
                continue
            rmse = runs[-1]["rmse_deg"]
            walls = [r["wall_s"] for r in runs]
            note = ""
            if lib != "smc-arm" and law in ours:
                diff = max(abs(a - b) for a, b in zip(rmse, ours[law]))
                tol = 0.5e-4 if law == "sfssmc" else 3e-3
                agrees = diff <= tol or (law == "sfssmc" and [round(a, 4) for a in rmse] == [round(b, 4) for b in ours[law]])
                note = f" (max diff {diff:.1e})" + ("" if agrees else " DIFFERS")
                ok &= agrees
            print(f"| {law} | {label} | " + ", ".join(f"{x:.4f}" for x in rmse) + note +
                  f" | {min(walls):.2f} / {statistics.median(walls):.2f} |")
    return ok


if __name__ == "__main__":
    main()
