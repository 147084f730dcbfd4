#!/usr/bin/env python3
"""Seeds x plant stiffness x PWM compare sweep of build/host/hil (docs/tuning.md's "6 x 3").

    .venv/bin/python tools/hil_sweep.py [--seeds 1,2,3,4,5,6] [--scales 1,1.2,0.8]
        [--buffered 0,1] [--firmware PATH] [--console LINE]... [--set NAME=VALUE]... [--rows]

Prints, per pneumatics.pwm_compare_buffered value, the mean and worst RMSE (MCP/PIP/DIP deg,
tip x/y mm) of the runs that ended in RUN, how many beat the paper's experiment 1 on every
figure, and the runs that did not stay in RUN. Stiffness scaling as tests/hil/test_hil.py does it.
"""
import argparse
import itertools
import json
import statistics
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
HIL = REPO / "build" / "host" / "hil"
EXP1 = [1.32, 1.46, 0.86, 1.98, 2.79]  # REFERENCE.md
STIFFNESS = ["finger.joint_stiffness_nm_per_rad"] + [f"actuator.tau_num_{j}" for j in ("mcp", "pip", "dip")]


def run(args, seed, scale, buffered, scratch):
    out = tempfile.mkdtemp(dir=scratch)
    cmd = [str(HIL), "--quiet", "--out", out, "--seed", seed, "--set", f"pneumatics.pwm_compare_buffered={buffered}"]
    if args.firmware:
        cmd += ["--firmware", args.firmware]
    if scale != "1":
        for name in STIFFNESS:
            cmd += ["--set", f"{name}=*{scale}"]
    for line in args.console:
        cmd += ["--console", line]
    for s in args.set:
        cmd += ["--set", s]
    subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    s = json.loads((Path(out) / "summary.json").read_text())
    rmse = [s["rmse_deg"]["mcp"], s["rmse_deg"]["pip"], s["rmse_deg"]["dip"], s["rmse_tip_mm"]["x"], s["rmse_tip_mm"]["y"]]
    return seed, scale, buffered, rmse, s["final_state"]


def fmt(values):
    return "/".join("-" if v is None else f"{v:.2f}" for v in values)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="1,2,3,4,5,6")
    ap.add_argument("--scales", default="1,1.2,0.8")
    ap.add_argument("--buffered", default="0,1")
    ap.add_argument("--firmware")
    ap.add_argument("--console", action="append", default=[])
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--rows", action="store_true", help="print every run")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    if not HIL.exists():
        raise SystemExit(f"{HIL} not built (make hil-build)")
    jobs = list(itertools.product(args.seeds.split(","), args.scales.split(","), args.buffered.split(",")))
    with tempfile.TemporaryDirectory() as scratch, ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(lambda j: run(args, *j, scratch), jobs))
    for buffered in args.buffered.split(","):
        rs = [r for r in results if r[2] == buffered]
        ok = [r[3] for r in rs if r[4] == "RUN" and None not in r[3]]
        mean = [statistics.mean(x[i] for x in ok) for i in range(5)] if ok else [None] * 5
        worst = [max(x[i] for x in ok) for i in range(5)] if ok else [None] * 5
        beats = sum(all(x[i] < EXP1[i] for i in range(5)) for x in ok)
        off = [(r[0], r[1], r[4]) for r in rs if r[4] != "RUN"]
        print(f"buffered={buffered}: {len(rs)} runs, mean {fmt(mean)}, worst {fmt(worst)}, "
              f"beat experiment 1: {beats}, not RUN: {off}")
        if args.rows:
            for seed, scale, _, rmse, state in rs:
                print(f"  seed {seed} x{scale}: {fmt(rmse)} {state}")


if __name__ == "__main__":
    main()
