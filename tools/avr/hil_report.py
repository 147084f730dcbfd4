#!/usr/bin/env python3
"""The AVR-in-the-loop report: RMSE of the real binary against the native run on the same
trajectory and seed, the cycle budget against the issue's targets, and two plots.

    hil_report.py --native DIR --avr DIR [--plots]

DIR are `build/host/hil` output directories (summary.json, telemetry.csv); the AVR one also
holds avr_cycles.json and avr_steps.csv from build/host/avr_exo. Writes DIR_avr/comparison.json
(and tracking.png, cycles.png with --plots). Targets are measured, not asserted: a missed one
is printed as MISS and the exit status stays 0; bad or missing input exits 1.
"""
import argparse
import csv
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from pc_bridge.params import Params  # noqa: E402  (the repository's parameter reader)

RMSE_KEYS = [("MCP deg", "rmse_deg", "mcp"), ("PIP deg", "rmse_deg", "pip"),
             ("DIP deg", "rmse_deg", "dip"), ("tip x mm", "rmse_tip_mm", "x"),
             ("tip y mm", "rmse_tip_mm", "y")]
PHASES = ["sensor_io", "fusion", "control", "valves", "serial", "other"]
RMSE_TOLERANCE = 0.10       # AVR within 10 % of native
IDLE_MIN = 0.30             # at the configured rate
CONTROL_MAX_CYCLES = 8000   # control law per step
RAM_MAX_BYTES = 6 * 1024    # static RAM + peak stack
F_CPU = 16e6


def load_json(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"hil_report: cannot read {path}: {e}")


def rmse_rows(native, avr):
    rows = []
    for label, group, key in RMSE_KEYS:
        n, a = native[group][key], avr[group][key]
        ratio = a / n if (n and a is not None and math.isfinite(a)) else None
        ok = ratio is not None and abs(ratio - 1.0) <= RMSE_TOLERANCE
        rows.append({"quantity": label, "native": n, "avr": a, "ratio": ratio, "within_10pct": ok})
    return rows


def fmt(v, digits=2):
    return "-" if v is None else f"{v:.{digits}f}"


def print_rmse(rows, native, avr):
    print(f"Tracking RMSE, '{avr['trajectory']}' ({avr['duration_s']:g} s), native vs AVR image")
    print("| quantity | native | AVR (simavr) | AVR / native | within 10 % |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['quantity']} | {fmt(r['native'])} | {fmt(r['avr'])} | {fmt(r['ratio'], 3)} |"
              f" {'yes' if r['within_10pct'] else 'NO'} |")
    est = [" / ".join(fmt(s.get("estimate_rmse_deg", {}).get(j)) for j in ("mcp", "pip", "dip"))
           for s in (native, avr)]
    print(f"estimate error (firmware q against the world's at the frame's own tick): native {est[0]},"
          f" AVR {est[1]} deg")
    print(f"final state: native {native['final_state']}, AVR {avr['final_state']};"
          f" AVR loop overruns seen in telemetry: {avr.get('loop_overruns', '?')}")


def steps_over_a_tick(avr_dir, configured_hz):
    """RUN steps whose work (app_step's entry to its return, avr_steps.csv) passed a period; None
    without that column. The telemetry's loop_us comes from the image's own clock, which the
    simulator sets about 32.8 ms back a few times a run (loop_us 65535, docs/avr_hil.md)."""
    path = Path(avr_dir) / "avr_steps.csv"
    if not path.exists():
        return None
    steps = [r for r in read_csv(path) if int(r["control"]) > 0]
    if not steps or "work" not in steps[0]:
        return None
    return sum(int(r["work"]) > F_CPU / configured_hz for r in steps)


def trajectory_rate(d):
    """Trajectory seconds per second in RUN, from the knots the telemetry reports: below 1 the
    image held its last knot (the reference stream did not keep up)."""
    rows = [r for r in read_csv(Path(d) / "telemetry.csv")
            if int(r["state"]) == 2 and float(r["knot_t_s"]) > -1.0]
    if len(rows) < 2 or float(rows[-1]["t_s"]) <= float(rows[0]["t_s"]):
        return None
    return ((float(rows[-1]["knot_t_s"]) - float(rows[0]["knot_t_s"]))
            / (float(rows[-1]["t_s"]) - float(rows[0]["t_s"])))


def budget_rows(c, configured_hz, overruns, over_a_tick):
    per = c["cycles_per_step"]
    ram = c["static_ram_bytes"] + c["peak_stack_bytes"]
    missed = overruns if over_a_tick is None else over_a_tick
    held = c["steps"] > 0 and c["rate_hz"] >= 0.99 * configured_hz and missed == 0
    steps_text = "" if over_a_tick is None else f"{over_a_tick} RUN steps over a tick, "
    return [
        ("rate held", f"{c['rate_hz']:.1f} Hz measured of {configured_hz:g} Hz, {steps_text}"
         f"{overruns} telemetry rows with loop_us over a tick", held),
        ("idle at that rate", f"{100 * c['idle_fraction']:.1f} % (>= {100 * IDLE_MIN:.0f} %)",
         held and c["idle_fraction"] >= IDLE_MIN),
        ("control law", f"{per['control']:.0f} cycles/step mean,"
         f" {c['max_cycles_per_phase']['control']} max (<= {CONTROL_MAX_CYCLES})",
         c["steps"] > 0 and c["max_cycles_per_phase"]["control"] <= CONTROL_MAX_CYCLES),
        ("static RAM + peak stack", f"{c['static_ram_bytes']} + {c['peak_stack_bytes']} ="
         f" {ram} B (<= {RAM_MAX_BYTES})", ram <= RAM_MAX_BYTES),
    ]


def print_budget(c, rows):
    print(f"\nCycle budget of the AVR image ({c['steps']} steps {c['steps_counted']},"
          f" ATmega2560 @ 16 MHz)")
    print("| phase | mean cycles/step | us/step | max in a step |")
    print("|---|---|---|---|")
    for p in PHASES:
        v = c["cycles_per_step"][p]
        print(f"| {p} | {v:.0f} | {v / F_CPU * 1e6:.0f} | {c['max_cycles_per_phase'][p]} |")
    busy = c["cycles_per_step"]["busy"]
    print(f"| busy | {busy:.0f} | {busy / F_CPU * 1e6:.0f} | {c['worst_cycles']} (worst step) |")
    print(f"| idle | {c['cycles_per_step']['idle']:.0f} |"
          f" {c['cycles_per_step']['idle'] / F_CPU * 1e6:.0f} | |")
    print(f"flash {c['flash_bytes']} B, static RAM {c['static_ram_bytes']} B,"
          f" peak stack {c['peak_stack_bytes']} B")
    print("\n| target | measured | |\n|---|---|---|")
    for name, text, ok in rows:
        print(f"| {name} | {text} | {'met' if ok else 'MISS'} |")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot(native_dir, avr_dir, configured_hz):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for d, style, name in ((native_dir, "-", "native"), (avr_dir, "--", "AVR")):
        rows = read_csv(Path(d) / "telemetry.csv")
        t = [float(r["t_s"]) for r in rows]
        for j, ax in enumerate(axes):
            ax.plot(t, [float(r[f"q{j + 1}_deg"]) for r in rows], style, label=f"q {name}")
            if name == "native":
                ax.plot(t, [float(r[f"q{j + 1}_d_deg"]) for r in rows], ":", label="q_d")
    for j, (ax, joint) in enumerate(zip(axes, ("MCP", "PIP", "DIP"))):
        ax.set_ylabel(f"{joint} q_deg")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("t_s")
    fig.suptitle("Joint angles: native firmware vs the AVR image (plant truth)")
    fig.tight_layout()
    fig.savefig(Path(avr_dir) / "tracking.png", dpi=110)
    plt.close(fig)

    steps = read_csv(Path(avr_dir) / "avr_steps.csv")
    t = [float(r["t_s"]) for r in steps]
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.stackplot(t, [[int(r[p]) for r in steps] for p in PHASES], labels=PHASES)
    ax.axhline(F_CPU / configured_hz, color="k", lw=1, label=f"period at {configured_hz:g} Hz")
    ax.set_xlabel("t_s")
    ax.set_ylabel("busy cycles per step")
    ax.legend(loc="upper left", fontsize=7, ncol=4)
    ax.set_title("AVR image: cycles per control step by phase")
    fig.tight_layout()
    fig.savefig(Path(avr_dir) / "cycles.png", dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--native", required=True)
    ap.add_argument("--avr", required=True)
    ap.add_argument("--plots", action="store_true")
    a = ap.parse_args()
    a.rate_hz = float(Params.load().get("loop.rate_hz"))  # the configured rate
    native = load_json(Path(a.native) / "summary.json")
    avr = load_json(Path(a.avr) / "summary.json")
    cycles = load_json(Path(a.avr) / "avr_cycles.json")
    rows = rmse_rows(native, avr)
    print_rmse(rows, native, avr)
    rates = {name: trajectory_rate(d) for name, d in (("native", a.native), ("AVR", a.avr))}
    print("trajectory s per s in RUN (below 1: knots held, the stream did not keep up): "
          + ", ".join(f"{k} {fmt(v, 3)}" for k, v in rates.items()))
    budget = budget_rows(cycles, a.rate_hz, int(avr.get("loop_overruns", 0)),
                         steps_over_a_tick(a.avr, a.rate_hz))
    print_budget(cycles, budget)
    out = {"rmse": rows, "budget": [{"target": n, "measured": t, "met": ok} for n, t, ok in budget],
           "trajectory_rate": rates,
           "cycles": cycles, "native_final_state": native["final_state"],
           "avr_final_state": avr["final_state"]}
    (Path(a.avr) / "comparison.json").write_text(json.dumps(out, indent=2) + "\n")
    if a.plots:
        plot(a.native, a.avr, a.rate_hz)
        print(f"wrote {a.avr}/comparison.json, tracking.png, cycles.png")


if __name__ == "__main__":
    main()
