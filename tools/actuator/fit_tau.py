#!/usr/bin/env python3
"""Fit Eq. 11's rational form to the physical bending model and (with --write) store the
coefficients and r_p A_p in params/exo_digit.toml.

Form kept for the AVR (docs/actuator.md says why this order):
    tau_s,i(q) = q (a0 + a1 q + ... + a_n q^n) / (1 + b1 q + ... + b_m q^m)
tau_s(0) = 0 is built in. Linear least squares on q P(q) - tau (Q(q) - 1) = tau over a dense
grid of the fit interval, then a report of the largest error against the model.

usage: fit_tau.py [--params FILE] [--write] [--num N] [--den M]
"""
from __future__ import annotations

import argparse
import re
import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bending import Chamber, Yeoh, soft_torque_nm  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
JOINTS = ("mcp", "pip", "dip")


def load(path: Path) -> dict:
    return tomllib.loads(path.read_text())


def chambers(p: dict) -> list[Chamber]:
    a = p["actuator"]
    return [Chamber(p["exo"]["soft_length_m"][i], a["chamber_width_m"][i], a["chamber_height_m"][i],
                    a["wall_thickness_m"][i]) for i in range(3)]


def rubber(p: dict) -> Yeoh:
    a = p["actuator"]
    return Yeoh(a["yeoh_c10_pa"], a["yeoh_c20_pa"], a["yeoh_c30_pa"])


def fit_interval(p: dict, i: int) -> tuple[float, float]:
    margin = p["actuator"]["tau_fit_margin_rad"]
    return p["finger"]["joint_min_rad"][i] - margin, p["finger"]["joint_max_rad"][i] + margin


def fit_rational(q: np.ndarray, tau: np.ndarray, num: int, den: int) -> tuple[np.ndarray, np.ndarray]:
    """Returns (a[0..num], b[1..den]) of tau = q sum a_k q^k / (1 + sum b_j q^j)."""
    cols = [q ** (k + 1) for k in range(num + 1)] + [-tau * q**j for j in range(1, den + 1)]
    scale = 1.0 / np.maximum(np.abs(tau), 1e-3 * np.abs(tau).max())   # relative weighting
    sol, *_ = np.linalg.lstsq(np.column_stack(cols) * scale[:, None], tau * scale, rcond=None)
    return sol[: num + 1], sol[num + 1:]


def evaluate(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    numer = np.polyval(a[::-1], q) * q
    denom = 1.0 + q * np.polyval(b[::-1], q) if len(b) else np.ones_like(q)
    return numer / denom


def fit_all(p: dict, num: int, den: int):
    rows = []
    for i, ch in enumerate(chambers(p)):
        lo, hi = fit_interval(p, i)
        q = np.linspace(lo, hi, 2001)
        tau = soft_torque_nm(ch, rubber(p), q)
        a, b = fit_rational(q, tau, num, den)
        err = evaluate(a, b, q) - tau
        wide = np.linspace(lo, hi, 4001)  # the firmware clamps q to the fit interval
        den_min = (1.0 + wide * np.polyval(b[::-1], wide)).min() if len(b) else 1.0
        rows.append(dict(joint=JOINTS[i], a=a, b=b, rp_ap=ch.rp_ap_m3(), lo=lo, hi=hi,
                         max_abs=np.abs(err).max(), tau_span=np.abs(tau).max(),
                         den_min=den_min))
    return rows


def fmt(values) -> str:
    return "[" + ", ".join(f"{v:.10g}" for v in values) + "]"


def write_params(path: Path, rows) -> None:
    text = path.read_text()
    updates = {"rp_ap_m3": fmt([r["rp_ap"] for r in rows])}
    for r in rows:
        updates[f"tau_num_{r['joint']}"] = fmt(r["a"])
        updates[f"tau_den_{r['joint']}"] = fmt(r["b"])
    for key, value in updates.items():
        pattern = re.compile(rf"^{key}\s*=.*$", re.M)
        line = f"{key} = {value}"
        if not pattern.search(text):
            raise SystemExit(f"fit_tau: key {key} missing from {path} ([actuator] section)")
        text = pattern.sub(line, text, count=1)
    path.write_text(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", type=Path, default=ROOT / "params" / "exo_digit.toml")
    ap.add_argument("--write", action="store_true", help="store the coefficients in the file")
    ap.add_argument("--num", type=int, default=None, help="numerator order n (default: file)")
    ap.add_argument("--den", type=int, default=None, help="denominator order m (default: file)")
    args = ap.parse_args(argv)
    p = load(args.params)
    num = args.num if args.num is not None else int(p["actuator"]["tau_fit_num_order"])
    den = args.den if args.den is not None else int(p["actuator"]["tau_fit_den_order"])
    rows = fit_all(p, num, den)
    for r in rows:
        print(f"{r['joint']}: q in [{r['lo']:.3f}, {r['hi']:.3f}] rad, |tau_s| <= {r['tau_span']:.4g} N·m, "
              f"fit max error {r['max_abs']:.3g} N·m ({100 * r['max_abs'] / r['tau_span']:.3f} % of span), "
              f"min denominator on the interval {r['den_min']:.3f}, r_p A_p = {r['rp_ap']:.4g} m^3")
        if r["den_min"] <= 0.05:
            print(f"fit_tau: {r['joint']} denominator gets near zero close to the range", file=sys.stderr)
            return 1
    if args.write:
        write_params(args.params, rows)
        print(f"wrote coefficients to {args.params}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
