#!/usr/bin/env python3
"""Turn the simavr log of bench/control/control_bench_avr.c into build/bench/control_cycles.json.

usage: bench_report.py LOG OUT.json [--elf ELF]     write the report
       bench_report.py --check OUT.json             verify a report is complete (make test)
"""
from __future__ import annotations

import json
import re
import statistics
import sys
import tomllib
from pathlib import Path

LAWS = {0: "paper", 1: "exact"}
ROOT = Path(__file__).resolve().parents[2]
LINE = re.compile(r"cyc (\d+) (\d+) (\d+) (\d+) (\d+)")
MAX_DEVIATION_PA = 50.0  # the float-vs-double bound (0.05 kPa)


def parse(log_text: str) -> tuple[dict[str, list[int]], dict[str, float]]:
    text = re.sub(r"\x1b\[[0-9;]*m", "", log_text)
    if "done" not in text:
        raise SystemExit("bench_report: the AVR run did not finish (no 'done' in the log)")
    runs: dict[str, list[int]] = {name: [] for name in LAWS.values()}
    worst: dict[str, float] = {name: 0.0 for name in LAWS.values()}
    for law, _index, cycles, _flags, dev_mpa in LINE.findall(text):
        runs[LAWS[int(law)]].append(int(cycles))
        worst[LAWS[int(law)]] = max(worst[LAWS[int(law)]], int(dev_mpa) / 1000.0)
    if not all(runs.values()):
        raise SystemExit("bench_report: a law has no timed step in the log")
    return runs, worst


def summary(cycles: list[int]) -> dict:
    steady = cycles[1:] or cycles  # the first step also computes h(q_d) of `now` (no cache yet)
    return {"min": min(steady), "max": max(steady), "mean": round(statistics.mean(steady), 1),
            "first_step": cycles[0], "steps": len(cycles), "per_config": cycles}


def report(log: Path, out: Path, elf: str | None) -> None:
    runs, worst = parse(log.read_text(errors="replace"))
    params = tomllib.loads((ROOT / "params" / "exo_digit.toml").read_text())
    default_law = LAWS[int(params["controller"]["law"])]
    laws = {name: summary(c) for name, c in runs.items()}
    for name in laws:
        laws[name]["max_abs_p_error_vs_twin_pa"] = worst[name]
    data = {
        "cycles_per_step": laws[default_law]["max"],
        "law": default_law,
        "statistic": "max over the steady steps along the trajectory (law + pressure loop)",
        "f_cpu_hz": 16000000,
        "us_per_step": round(laws[default_law]["max"] / 16.0, 1),
        "target_cycles": 8000,
        "stretch_cycles": 4000,
        "laws": laws,
        "configurations": "paper Section 5.3 trajectory, 16 knots over t = 0..15 s, q off by (0.01, -0.015, 0.02) rad",
        "tool": "simavr -m atmega2560 -f 16000000, avr-gcc -Os, Timer1 clk/1 with overflow count",
        "elf": elf,
    }
    out.write_text(json.dumps(data, indent=2) + "\n")


def check(out: Path) -> None:
    data = json.loads(out.read_text())
    n = data["cycles_per_step"]
    if not (isinstance(n, int) and n > 0):
        raise SystemExit(f"bench_report: bad cycles_per_step {n!r}")
    for name in LAWS.values():
        law = data["laws"][name]
        if not (0 < law["min"] <= law["mean"] <= law["max"]):
            raise SystemExit(f"bench_report: inconsistent figures for {name}")
        if not law["max_abs_p_error_vs_twin_pa"] <= MAX_DEVIATION_PA:
            raise SystemExit(f"bench_report: the AVR {name} law is {law['max_abs_p_error_vs_twin_pa']} Pa "
                             f"off the double twin (limit {MAX_DEVIATION_PA} Pa)")
    devs = ", ".join(f"{k} {v['max_abs_p_error_vs_twin_pa']:.2f} Pa" for k, v in data["laws"].items())
    print(f"control bench: {n} cycles per step ({data['law']} law, max); AVR vs twin: {devs}; report {out}")


def main(argv: list[str]) -> int:
    if len(argv) == 3 and argv[1] == "--check":
        check(Path(argv[2]))
        return 0
    if len(argv) in (3, 5):
        elf = argv[4] if len(argv) == 5 and argv[3] == "--elf" else None
        report(Path(argv[1]), Path(argv[2]), elf)
        return 0
    print(__doc__.strip().splitlines()[2], file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
