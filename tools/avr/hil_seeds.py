#!/usr/bin/env python3
"""The AVR image against the native firmware over several seeds: RMSE ratio table.

    hil_seeds.py [--seeds 1 2 3 4] [--start-at S] [--run-at S] [--shifts K] [--jobs N] [--out DIR]
                 [-- HIL ARGS]

For each seed, `build/host/hil` runs the native firmware and the AVR image (build/host/avr_exo)
on the paper trajectory with the same options and the same `--start-at` / `--run-at` (both zero
their angles and start the trajectory on the same tick of the world, so the same noise meets the
same part of it), then the table of AVR / native per seed, and pooled over the seeds (the RMSE
of all their samples together).
`--shifts K` adds, per seed, K native runs whose `$zero` and `$run` are 1..K ticks later: how far the native
loop's own RMSE moves when only the tick the trajectory starts on changes (the closed loop's
noise; each AVR run costs 1-2 min here, a native one under a second), and a last row: the AVR
runs pooled against every native run pooled (the image against the native loop's average rather
than one sample of it). Writes DIR/seeds.json.
Measures, asserts nothing: exit 0 unless a run fails or its output cannot be read.
"""
import argparse
import json
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hil_report import RMSE_KEYS, RMSE_TOLERANCE, load_json  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from pc_bridge.params import Params  # noqa: E402  (the repository's parameter reader)
ESTIMATE_KEYS = [("estimate MCP deg", "estimate_rmse_deg", "mcp"),
                 ("estimate PIP deg", "estimate_rmse_deg", "pip"),
                 ("estimate DIP deg", "estimate_rmse_deg", "dip")]


def run_hil(out, seed, at, extra, avr, build):
    """One closed-loop run into `out` (at: its --start-at and --run-at); its summary.json."""
    out.mkdir(parents=True, exist_ok=True)
    cmd = [str(build / "host" / "hil"), "--traj", "paper", "--seed", str(seed), "--start-at", f"{at[0]:.3f}",
           "--run-at", f"{at[1]:.3f}", "--quiet", "--out", str(out)] + extra
    env = dict(os.environ)
    if avr:
        cmd[1:1] = ["--firmware", str(build / "host" / "avr_exo")]
        env.update(EXO_AVR_ELF=str(build / "avr" / "exo.elf"), EXO_AVR_CYCLES_JSON=str(out / "avr_cycles.json"))
    done = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if done.returncode != 0:
        sys.exit(f"hil_seeds: {' '.join(cmd)} failed ({done.returncode}):\n{done.stdout[-2000:]}")
    return load_json(out / "summary.json")


def value(summary, group, key):
    v = summary.get(group, {}).get(key)
    return v if isinstance(v, (int, float)) and math.isfinite(v) else None


def ratio(a, n):
    return a / n if a is not None and n else None


def pooled(summaries, group, key):
    """The RMSE over the samples of every run: the runs' mean squares weighted by their samples."""
    num = den = 0.0
    for s in summaries:
        v, n = value(s, group, key), s.get("rmse_samples", 0)
        if v is None or not n:
            return None
        num += n * v * v
        den += n
    return math.sqrt(num / den) if den else None


def table(seeds, native, avr, shifted):
    """Rows of the ratio table: per seed AVR / native (and the shifted natives' range), pooled."""
    keys = RMSE_KEYS + ESTIMATE_KEYS
    rows = []
    for i, seed in enumerate(seeds):
        row = {"seed": seed, "run_start_s": [native[i].get("run_start_s"), avr[i].get("run_start_s")]}
        for label, g, k in keys:
            n, a = value(native[i], g, k), value(avr[i], g, k)
            cell = {"native": n, "avr": a, "ratio": ratio(a, n)}
            others = [ratio(value(s, g, k), n) for s in shifted[i]]
            if others and None not in others:
                cell["native_shifted_ratio"] = [min(others), max(others)]
            row[label] = cell
        rows.append(row)
    every_native = native + [s for runs in shifted for s in runs]
    for name, natives in (("pooled", native), ("pooled, every native run", every_native)):
        if name != "pooled" and len(natives) == len(native):
            break  # no shifted runs: the same row again
        total = {"seed": name}
        for label, g, k in keys:
            n, a = pooled(natives, g, k), pooled(avr, g, k)
            total[label] = {"native": n, "avr": a, "ratio": ratio(a, n)}
        rows.append(total)
    return rows


def fmt(v, digits=2):
    return "-" if v is None else f"{v:.{digits}f}"


def print_table(rows):
    keys = [label for label, _, _ in RMSE_KEYS + ESTIMATE_KEYS]
    print("AVR / native RMSE (native, AVR in each cell; [min-max] of the shifted native runs / native)")
    print("| seed | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for r in rows:
        cells = []
        for k in keys:
            c = r[k]
            shift = c.get("native_shifted_ratio")
            extra = f" [{fmt(shift[0])}-{fmt(shift[1])}]" if shift else ""
            mark = "" if c["ratio"] is None or abs(c["ratio"] - 1) <= RMSE_TOLERANCE else " *"
            cells.append(f"{fmt(c['ratio'])}{mark} ({fmt(c['native'], 3)}, {fmt(c['avr'], 3)}){extra}")
        print(f"| {r['seed']} | " + " | ".join(cells) + " |")
    print(f"* : outside {100 * RMSE_TOLERANCE:.0f} % of native")
    starts = [r["run_start_s"] for r in rows if "run_start_s" in r]
    if any(n != a for n, a in starts):
        print("note: $run went out on different ticks in some seeds (native, AVR): "
              + ", ".join(f"{n}/{a}" for n, a in starts) + "; raise --run-at")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--start-at", type=float, default=1.3,
                    help="virtual time of the first console line ($zero) in both runs (default 1.3 s: after"
                         " the boot, which ends at ~1.2 s)")
    ap.add_argument("--run-at", type=float, default=1.5,
                    help="virtual time of $run in both runs (default 1.5 s; with --accel-cal on, after the sweep)")
    ap.add_argument("--shifts", type=int, default=0, help="native runs per seed with $zero and $run 1..K ticks later")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "build" / "hil-avr" / "seeds"))
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("hil_args", nargs="*", help="after --: options for both runs (default --accel-cal off)")
    a = ap.parse_args()
    if min(a.start_at, a.run_at, a.shifts) < 0 or a.jobs < 1 or not a.seeds:
        sys.exit("hil_seeds: --start-at, --run-at and --shifts must be >= 0, --jobs >= 1, at least one seed")
    extra = a.hil_args or ["--accel-cal", "off"]
    tick_s = 1.0 / float(Params.load().get("loop.rate_hz"))  # the shifts' step
    out, build = Path(a.out), Path(a.build)
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        at = (a.start_at, a.run_at)
        avr = [pool.submit(run_hil, out / f"seed{s}" / "avr", s, at, extra, True, build) for s in a.seeds]
        native = [pool.submit(run_hil, out / f"seed{s}" / "native", s, at, extra, False, build) for s in a.seeds]
        shifted = [[pool.submit(run_hil, out / f"seed{s}" / f"native_shift{k}", s,
                                (a.start_at + k * tick_s, a.run_at + k * tick_s), extra, False, build)
                    for k in range(1, a.shifts + 1)] for s in a.seeds]
        rows = table(a.seeds, [f.result() for f in native], [f.result() for f in avr],
                     [[f.result() for f in fs] for fs in shifted])
    print_table(rows)
    (out / "seeds.json").write_text(json.dumps({"hil_args": extra, "start_at_s": a.start_at, "run_at_s": a.run_at,
                                                "rows": rows}, indent=2) + "\n")
    print(f"wrote {out}/seeds.json")


if __name__ == "__main__":
    main()
