#!/usr/bin/env python3
"""The fusion's correction pattern against the valves' PWM: estimate and tracking RMSE per start phase.

    phase_table.py [--seeds 1 2 3 4] [--phases 4] [--firmware PATH ... | --avr [--elf PATH ...]]
                   [--jobs N] [--out DIR] [-- HIL ARGS]

The gyro calibration (`$cal`) restarts the fusion, and its one-link-a-tick accelerometer pattern
counts from that restart; the valves' PWM periods count from the firmware's start. The world's
calibration routine sends `$cal` on a half-second grid (100 ticks: a whole number of 4-tick PWM
periods); `EXO_HIL_CAL_SHIFT_TICKS=k` sends it k ticks later, so the pattern starts at phase k of
the PWM period, and nothing else moves (`$zero` and `$run` stay on their ticks: `--start-at` /
`--run-at`, as make hil-avr). For every firmware given (native builds, e.g. one per schedule; or
AVR images with --avr, build/avr/exo.elf unless --elf names others), every seed and k = 0..phases-1: the estimate RMSE (the firmware's
joint angles against the world's) and the tracking RMSE, then per firmware the mean over all
runs, the mean relative spread over k (max - min over the mean, per seed and figure) and the mean
of the worst k. Writes DIR/phase_table.json. Measures, asserts nothing.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hil_report import load_json  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
FIGURES = [("estimate_rmse_deg", k) for k in ("mcp", "pip", "dip")] + \
          [("rmse_deg", k) for k in ("mcp", "pip", "dip")] + [("rmse_tip_mm", k) for k in ("x", "y")]


def run(out, firmware, elf, seed, shift, extra):
    out.mkdir(parents=True, exist_ok=True)
    cmd = [str(ROOT / "build/host/hil"), "--traj", "paper", "--seed", str(seed), "--quiet", "--out", str(out),
           "--firmware", firmware] + extra
    env = dict(os.environ, EXO_HIL_CAL_SHIFT_TICKS=str(shift))
    if elf:
        env.update(EXO_AVR_ELF=str(Path(elf).resolve()), EXO_AVR_CYCLES_JSON=str(out / "avr_cycles.json"))
    done = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if done.returncode != 0:
        sys.exit(f"phase_table: {' '.join(cmd)} failed ({done.returncode}):\n{done.stdout[-2000:]}")
    s = load_json(out / "summary.json")
    return {f"{g}.{k}": s[g][k] for g, k in FIGURES}


def stats(cells, seeds, phases, prefix):
    """mean, mean relative spread over the phases, mean worst phase of the figures under prefix"""
    keys = [f"{g}.{k}" for g, k in FIGURES if g.startswith(prefix)]
    every, spread, worst = [], [], []
    for s in seeds:
        for key in keys:
            v = [cells[(s, k)][key] for k in range(phases)]
            every += v
            spread.append((max(v) - min(v)) / statistics.mean(v))
            worst.append(max(v))
    return statistics.mean(every), statistics.mean(spread), statistics.mean(worst)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--phases", type=int, default=4, help="start phases k = 0..phases-1 (the PWM period in ticks)")
    ap.add_argument("--firmware", nargs="+", default=[str(ROOT / "build/native/exo")])
    ap.add_argument("--avr", action="store_true", help="AVR images (build/host/avr_exo) instead")
    ap.add_argument("--elf", nargs="+", default=[str(ROOT / "build/avr/exo.elf")], help="with --avr: the images")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "build/phase-table"))
    ap.add_argument("--start-at", type=float, default=1.3)
    ap.add_argument("--run-at", type=float, default=13.5)
    ap.add_argument("hil_args", nargs="*", help="after --: passed to every run")
    a = ap.parse_args()
    if a.phases < 1 or a.jobs < 1 or not a.seeds:
        sys.exit("phase_table: --phases and --jobs must be >= 1, at least one seed")
    # (firmware, image): the native builds, or avr_exo with each image
    firmwares = [(str(ROOT / "build/host/avr_exo"), elf) for elf in a.elf] if a.avr else [(fw, None) for fw in a.firmware]
    extra = ["--start-at", str(a.start_at), "--run-at", str(a.run_at)] + a.hil_args
    out = Path(a.out)
    report = {}
    with ThreadPoolExecutor(a.jobs) as pool:
        for n, (fw, elf) in enumerate(firmwares):
            jobs = {(s, k): pool.submit(run, out / f"fw{n}" / f"seed{s}_k{k}", fw, elf, s, k, extra)
                    for s in a.seeds for k in range(a.phases)}
            cells = {key: f.result() for key, f in jobs.items()}
            name = elf or fw
            print(f"{name}: estimate RMSE MCP/PIP/DIP deg per start phase k")
            for s in a.seeds:
                row = "  ".join("/".join(f"{cells[(s, k)][f'estimate_rmse_deg.{j}']:.3f}" for j in ("mcp", "pip", "dip"))
                                for k in range(a.phases))
                print(f"  seed {s}: {row}")
            summary = {}
            for prefix, name in (("estimate", "estimate"), ("rmse", "tracking")):
                mean, spread, worst = stats(cells, a.seeds, a.phases, prefix)
                summary[name] = {"mean": mean, "mean_relative_spread": spread, "mean_worst_phase": worst}
                print(f"  {name}: mean {mean:.4f}, relative spread over k {spread:.2f}, worst k {worst:.4f}")
            report[name] = {"summary": summary,
                          "runs": [{"seed": s, "k": k, **cells[(s, k)]} for s in a.seeds for k in range(a.phases)]}
    out.mkdir(parents=True, exist_ok=True)
    (out / "phase_table.json").write_text(json.dumps(report, indent=1))
    print(f"wrote {out / 'phase_table.json'}")


if __name__ == "__main__":
    main()
