#!/usr/bin/env python3
"""Plots of one host-in-the-loop run (build/hil/<run>/telemetry.csv), after the paper's figures:

  joints.png     desired vs actual MCP, PIP, DIP angles (Alam et al. 2023, Fig. 13)
  tip_path.png   desired vs actual fingertip path in the x-y plane (Fig. 14)
  pressures.png  chamber gauge pressures, true and as the firmware measured them
  valves.png     inflate and exhaust valve duties

usage: hil_plots.py RUN_DIR
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

JOINTS = ("MCP", "PIP", "DIP")


def load(path: Path) -> dict:
    with path.open() as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no telemetry rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def on_trajectory(d: dict) -> list:
    """Indices of rows in RUN on the trajectory (the lead-in excluded)."""
    return [i for i, (s, k) in enumerate(zip(d["state"], d["knot_t_s"])) if s == 2 and k >= 0]


def pick(d: dict, key: str, idx: list) -> list:
    return [d[key][i] for i in idx]


def plot_joints(d: dict, idx: list, out: Path) -> None:
    t = pick(d, "knot_t_s", idx)
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(t, pick(d, f"q{j + 1}_d_deg", idx), "k--", label="desired")
        ax.plot(t, pick(d, f"q{j + 1}_deg", idx), "C0", label="actual (plant)")
        ax.plot(t, pick(d, f"q{j + 1}_fw_deg", idx), "C1:", label="firmware estimate")
        ax.set_ylabel(f"{JOINTS[j]} (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Joint angles, desired vs actual")
    fig.tight_layout()
    fig.savefig(out / "joints.png", dpi=110)
    plt.close(fig)


def plot_tip(d: dict, idx: list, out: Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(pick(d, "x_d_mm", idx), pick(d, "y_d_mm", idx), "k--", label="desired")
    ax.plot(pick(d, "x_mm", idx), pick(d, "y_mm", idx), "C0", label="actual")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm, flexion positive)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Fingertip path")
    fig.tight_layout()
    fig.savefig(out / "tip_path.png", dpi=110)
    plt.close(fig)


def plot_pressures(d: dict, out: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    for j in range(3):
        ax.plot(d["t_s"], d[f"p{j + 1}_kpa"], f"C{j}", label=f"{JOINTS[j]} chamber")
        ax.plot(d["t_s"], d[f"p{j + 1}_fw_kpa"], f"C{j}:", lw=0.8)
    ax.set_xlabel("t (s, virtual)")
    ax.set_ylabel("gauge pressure (kPa)")
    ax.grid(alpha=0.3)
    ax.legend(title="solid: true, dotted: MPRLS", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "pressures.png", dpi=110)
    plt.close(fig)


def plot_valves(d: dict, out: Path) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for j in range(3):
        axes[0].plot(d["t_s"], [v / 100 for v in d[f"duty_in{j + 1}"]], f"C{j}", label=JOINTS[j])
        axes[1].plot(d["t_s"], [v / 100 for v in d[f"duty_ex{j + 1}"]], f"C{j}", label=JOINTS[j])
    axes[0].set_ylabel("inflate duty (%)")
    axes[1].set_ylabel("exhaust duty (%)")
    axes[1].set_xlabel("t (s, virtual)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "valves.png", dpi=110)
    plt.close(fig)


def main(argv: list) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = Path(argv[1])
    d = load(out / "telemetry.csv")
    idx = on_trajectory(d)
    if idx:
        plot_joints(d, idx, out)
        plot_tip(d, idx, out)
    else:
        print("hil_plots: no rows on the trajectory (never in RUN?): joint and path plots skipped")
    plot_pressures(d, out)
    plot_valves(d, out)
    print(f"plots in {out}: " + ", ".join(p.name for p in sorted(out.glob("*.png"))))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
