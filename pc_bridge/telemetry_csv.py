"""Telemetry as CSV (`exo log`), with the device's identity and settings in a `#` header, and
the plots of such a file (`exo plot`). Console units at this edge: deg, kPa, % (named columns)."""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import TextIO

from pc_bridge.protocol import STATE_NAMES, Telemetry

RAD_TO_DEG = 180.0 / math.pi

COLUMNS = (["seq", "t_s", "state", "fault"] + [f"q{i}_deg" for i in (1, 2, 3)]
           + [f"q_d{i}_deg" for i in (1, 2, 3)] + [f"p{i}_kpa" for i in (1, 2, 3)]
           + [f"duty_in{i}_pct" for i in (1, 2, 3)] + [f"duty_ex{i}_pct" for i in (1, 2, 3)]
           + ["loop_us", "ref_free", "ref_gaps"])


def header_lines(info: dict, settings: list) -> list[str]:
    out = ["# exo-digit telemetry log"]
    for key in ("VER", "BUILD", "PARAMS", "REFBUF"):
        if key in info:
            out.append(f"# {key.lower()}: {info[key]}")
    for s in settings:
        unit = f" {s.unit}" if s.unit else ""
        out.append(f"# ${s.name}={s.value:g}{unit}")
    return out


def row(seq: int, t: Telemetry) -> list:
    return ([seq, f"{t.t_us * 1e-6:.6f}", STATE_NAMES.get(t.state, str(t.state)), t.fault]
            + [f"{v * RAD_TO_DEG:.4f}" for v in t.q] + [f"{v * RAD_TO_DEG:.4f}" for v in t.q_d]
            + [f"{v * 1e-3:.3f}" for v in t.p_pa] + [f"{d / 100.0:.2f}" for d in t.duty]
            + [t.loop_us, t.ref_free, t.ref_gaps])


class Writer:
    def __init__(self, f: TextIO, info: dict, settings: list):
        for ln in header_lines(info, settings):
            f.write(ln + "\n")
        self._w = csv.writer(f)
        self._w.writerow(COLUMNS)
        self._f = f
        self.rows = 0

    def add(self, seq: int, t: Telemetry) -> None:
        self._w.writerow(row(seq, t))
        self.rows += 1


def read(path: str | Path) -> tuple[list[str], dict[str, list]]:
    """(header comment lines, columns by name) of a log; numbers as floats where they are."""
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if not ln.startswith("#")]
    if not body:
        raise ValueError(f"{path}: no CSV header")
    rd = csv.reader(body)
    names = next(rd)
    cols: dict[str, list] = {n: [] for n in names}
    for r in rd:
        for n, v in zip(names, r):
            try:
                cols[n].append(float(v))
            except ValueError:
                cols[n].append(v)
    return comments, cols


def plot(csv_path: str | Path, png_path: str | Path) -> None:
    """Joint angles against their references, chamber pressures and valve duties over time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    comments, c = read(csv_path)
    if "t_s" not in c or not c["t_s"]:
        raise ValueError(f"{csv_path}: no telemetry rows")
    t = c["t_s"]
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    names = ("MCP", "PIP", "DIP")
    for i, color in enumerate(("tab:blue", "tab:orange", "tab:green")):  # one colour per joint
        ax[0].plot(t, c[f"q{i + 1}_deg"], color=color, label=f"{names[i]} q")
        ax[0].plot(t, c[f"q_d{i + 1}_deg"], "--", color=color, label=f"{names[i]} q_d")
        ax[1].plot(t, c[f"p{i + 1}_kpa"], color=color, label=f"{names[i]}")
        ax[2].plot(t, c[f"duty_in{i + 1}_pct"], color=color, label=f"{names[i]} inflate")
        ax[2].plot(t, c[f"duty_ex{i + 1}_pct"], ":", color=color, label=f"{names[i]} exhaust")
    ax[0].set_ylabel("joint angle (deg)")
    ax[1].set_ylabel("chamber pressure (kPa)")
    ax[2].set_ylabel("valve duty (%)")
    ax[2].set_xlabel("t (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=3, loc="upper right")
    title = next((ln[2:] for ln in comments if ln.startswith("# ver:")), "exo-digit")
    fig.suptitle(f"telemetry: {Path(csv_path).name} ({title})")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)
