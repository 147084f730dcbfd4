#!/usr/bin/env python3
"""Draw the control-law maps from the CSV that host/control_maps writes (make control-maps).

  det_lgh.png            det L_G h over (q2, q3) for several q1 (the paper's Fig. A1)
  pressure_p{1,2,3}.png  pressure holding each configuration (Figs. 5-7)
  trajectory_pressures.png  pressures of both laws along the Section 5.3 trajectory (Fig. 9)

usage: plot_maps.py DIR   (reads DIR/config_maps.csv, DIR/trajectory_pressures.csv)
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


def panel_grid(cfg: dict, column: str, title: str, unit: str, out: Path) -> None:
    q1_values = np.unique(cfg["q1_deg"])
    fig, axes = plt.subplots(1, len(q1_values), figsize=(3.0 * len(q1_values), 3.2), sharey=True)
    vmin, vmax = np.nanmin(cfg[column]), np.nanmax(cfg[column])
    for ax, q1 in zip(np.atleast_1d(axes), q1_values):
        sel = cfg["q1_deg"] == q1
        q2, q3 = np.unique(cfg["q2_deg"][sel]), np.unique(cfg["q3_deg"][sel])
        z = cfg[column][sel].reshape(len(q2), len(q3))
        mesh = ax.pcolormesh(q3, q2, z, shading="auto", vmin=vmin, vmax=vmax, cmap="viridis")
        ax.set_title(f"q1 = {q1:.0f}°")
        ax.set_xlabel("q3 (deg)")
    np.atleast_1d(axes)[0].set_ylabel("q2 (deg)")
    fig.colorbar(mesh, ax=axes, label=unit)
    fig.suptitle(title, y=1.06)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def trajectory(traj: dict, out: Path) -> None:
    fig, (ax_q, ax_p) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for i, name in enumerate(("MCP", "PIP", "DIP")):
        ax_q.plot(traj["t_s"], traj[f"q{i + 1}_deg"], label=name)
        line, = ax_p.plot(traj["t_s"], traj[f"exact_p{i + 1}_kpa"], label=f"{name} exact")
        ax_p.plot(traj["t_s"], traj[f"paper_p{i + 1}_kpa"], "--", color=line.get_color(), label=f"{name} paper")
    ax_q.set_ylabel("q_d (deg)")
    ax_q.legend()
    ax_p.axvline(15.0, color="grey", lw=0.8)
    ax_p.set_ylabel("pressure (kPa)")
    ax_p.set_xlabel("t (s)")
    ax_p.legend(ncol=3, fontsize=8)
    fig.suptitle("Pressures along the paper's Section 5.3 trajectory")
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    d = Path(argv[1])
    cfg = load(d / "config_maps.csv")
    panel_grid(cfg, "det_lgh", "det L_G h over the configuration space (cf. paper Fig. A1)", "det L_G h", d / "det_lgh.png")
    for i in (1, 2, 3):
        panel_grid(cfg, f"p{i}_kpa", f"p{i} holding each configuration (cf. Figs. 5-7)", "kPa", d / f"pressure_p{i}.png")
    trajectory(load(d / "trajectory_pressures.csv"), d / "trajectory_pressures.png")
    print(f"plots written to {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
