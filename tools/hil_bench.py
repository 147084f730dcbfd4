#!/usr/bin/env python3
"""Real-time factor of the host-in-the-loop simulator: virtual seconds per wall-clock second of
the default `make hil` run (the paper's 20 s trajectory, firmware + world in lock-step).

Runs build/host/hil a few times and keeps every figure; the median is the headline (the build
machines are shared, so single runs are noisy). Writes JSON (default build/bench/hil.json).
usage: hil_bench.py [--runs N] [--out FILE] [--target X]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
HIL = REPO / "build" / "host" / "hil"


def one_run(out_dir: str) -> dict:
    subprocess.run([str(HIL), "--quiet", "--out", out_dir], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out_dir, "summary.json")) as f:
        return json.load(f)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default=str(REPO / "build" / "bench" / "hil.json"))
    ap.add_argument("--target", type=float, default=50.0, help="real-time factor to reach")
    args = ap.parse_args()
    if not HIL.exists():
        print(f"hil_bench: {HIL} not built (make host)", file=sys.stderr)
        return 2
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            s = one_run(os.path.join(tmp, f"run{i}"))
            runs.append({"realtime_factor": s["realtime_factor"], "virtual_s": s["virtual_s"],
                         "wall_s": s["wall_s"], "ticks": s["ticks"]})
    rtf = [r["realtime_factor"] for r in runs]
    result = {
        "benchmark": "host-in-the-loop real-time factor (default make hil run)",
        "runs": runs,
        "realtime_factor_median": statistics.median(rtf),
        "realtime_factor_min": min(rtf),
        "realtime_factor_max": max(rtf),
        "target": args.target,
        "meets_target": statistics.median(rtf) >= args.target,
        "load_average": os.getloadavg(),
        "cpus": os.cpu_count(),
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"hil real-time factor: median {result['realtime_factor_median']:.0f}x "
          f"(min {min(rtf):.0f}, max {max(rtf):.0f}; target {args.target:.0f}x; "
          f"load average {result['load_average'][0]:.1f} on {result['cpus']} CPUs) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
