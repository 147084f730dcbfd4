"""Reference files (what refgen writes, what `exo stream` sends): CSV, a header row, one knot
per row. Columns are found by name, SI unless the name says deg:
  t | t_s                                   time of the knot, s
  q1..q3 | q_d1.. | q1_rad.. | q1_deg..     desired joint angles (0- or 1-based indices)
  qd1.. | qd_d1.. | qd1_rad_s.. | qd1_deg_s..   rates          (optional, 0 when absent)
  qdd1.. | qdd_d1.. | qdd1_rad_s2..         accelerations      (optional)
  tau1.. | tau_ff1.. | tau1_nm..            feed-forward torques (optional)
"""
from __future__ import annotations

import csv
import math
import re
from pathlib import Path

from pc_bridge.protocol import Knot


class RefFileError(ValueError):
    pass


_FIELDS = {
    "q": r"q(?:_d)?",
    "qd": r"qd(?:_d)?",
    "qdd": r"qdd(?:_d)?",
    "tau": r"tau(?:_ff)?",
}


def _columns(header: list[str], path: str) -> dict:
    names = [h.strip().lower() for h in header]
    cols: dict = {}
    for i, n in enumerate(names):
        if n in ("t", "t_s"):
            cols["t"] = (i, 1.0)
    if "t" not in cols:
        raise RefFileError(f"{path}:1: no time column (t or t_s) in the header {header}")
    for field, pat in _FIELDS.items():
        found = {}
        for i, n in enumerate(names):
            m = re.fullmatch(pat + r"_?([0-3])(?:_(rad|deg|nm|n_m)(?:_s2?|_per_s2?)?)?", n)
            if m:
                scale = math.pi / 180.0 if m[2] == "deg" else 1.0
                found[int(m[1])] = (i, scale)
        if found:
            base = min(found)
            if sorted(found) != [base, base + 1, base + 2]:
                raise RefFileError(f"{path}:1: {field} columns must be three consecutive indices, got {sorted(found)}")
            cols[field] = [found[base + j] for j in range(3)]
    if "q" not in cols:
        raise RefFileError(f"{path}:1: no joint angle columns (q1..q3, q_d1.., q1_deg..) in the header")
    return cols


def load(path: str | Path) -> list[Knot]:
    path = str(path)
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    except OSError as err:
        raise RefFileError(f"cannot read reference file {path}: {err.strerror}") from None
    if not rows:
        raise RefFileError(f"{path}: empty reference file")
    cols = _columns(rows[0], path)
    knots, last_t = [], -math.inf
    for lineno, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        try:
            def val(c):
                i, scale = c
                return float(row[i]) * scale

            t = val(cols["t"])
            vec = {f: tuple(val(c) for c in cols[f]) if f in cols else (0.0, 0.0, 0.0) for f in _FIELDS}
        except (ValueError, IndexError):
            raise RefFileError(f"{path}:{lineno}: not a row of numbers: {','.join(row)}") from None
        values = [t, *vec["q"], *vec["qd"], *vec["qdd"], *vec["tau"]]
        if not all(math.isfinite(v) for v in values):
            raise RefFileError(f"{path}:{lineno}: non-finite value")
        if t <= last_t:
            raise RefFileError(f"{path}:{lineno}: time {t} does not increase")
        last_t = t
        knots.append(Knot(t, vec["q"], vec["qd"], vec["qdd"], vec["tau"]))
    if not knots:
        raise RefFileError(f"{path}: no knots")
    return knots


def write(path: str | Path, knots: list[Knot]) -> None:
    """The format refgen writes (SI): t_s, q1..3_rad, qd1..3_rad_s, qdd1..3_rad_s2, tau1..3_nm."""
    header = (["t_s"] + [f"q{i}_rad" for i in (1, 2, 3)] + [f"qd{i}_rad_s" for i in (1, 2, 3)]
              + [f"qdd{i}_rad_s2" for i in (1, 2, 3)] + [f"tau{i}_nm" for i in (1, 2, 3)])
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for k in knots:
            w.writerow([repr(v) for v in (k.t_s, *k.q_d, *k.qd_d, *k.qdd_d, *k.tau_ff)])
