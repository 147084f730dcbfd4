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
# bench/control/control_bench_avr.c's configurations: bench_kv's (control_maps --bench-header), then the defaults
CONFIGS = {0: "kv0.5", 1: "kv1", 2: "kv-per-output", 3: "defaults"}
SHIPPED = "defaults"  # with the parameter file's law: what a flashed board runs
TARGET_CYCLES, STRETCH_CYCLES = 8000, 4000  # issue 3


def config_text(controller: dict) -> dict:
    """What each bench configuration is; the defaults' gains from the parameter file."""
    kv = "/".join(f"{k:g}" for k in controller["kv"])
    return {
        "kv0.5": "kv 0.5, integral gain 0, pressures checked against the double twin",
        "kv1": "kv 1, integral gain 0, pressures checked against the double twin",
        "kv-per-output": "kv (0.5, 0.6, 0.5), a diagonal K_v, integral gain 0, pressures checked against the "
                         "double twin (the exact law cannot take its second-order start: Newton steps instead)",
        "defaults": f"settings_defaults() (kv {kv}, integral gain {controller['integral_gain']:g}) with the "
                    "law forced; not checked against the twin (the integral shifts the target)",
    }

ROOT = Path(__file__).resolve().parents[2]
LINE = re.compile(r"cyc (\d+) (\d+) (\d+) (\d+) (\d+) (-?\d+)")
MAX_DEVIATION_PA = 50.0  # the float-vs-double bound (0.05 kPa)


def parse(log_text: str) -> tuple[dict, dict]:
    text = re.sub(r"\x1b\[[0-9;]*m", "", log_text)
    if "done" not in text:
        raise SystemExit("bench_report: the AVR run did not finish (no 'done' in the log)")
    runs: dict = {(law, cfg): [] for law in LAWS.values() for cfg in CONFIGS.values()}
    worst: dict = {key: None for key in runs}
    for law, cfg, _index, cycles, _flags, dev_mpa in LINE.findall(text):
        key = (LAWS[int(law)], CONFIGS[int(cfg)])
        runs[key].append(int(cycles))
        if int(dev_mpa) >= 0:
            worst[key] = max(worst[key] or 0.0, int(dev_mpa) / 1000.0)
    if not all(runs.values()):
        raise SystemExit("bench_report: a configuration has no timed step in the log")
    return runs, worst


def summary(cycles: list[int]) -> dict:
    steady = cycles[1:] or cycles  # the first step also computes the `now` knot (no cache yet)
    return {"min": min(steady), "max": max(steady), "mean": round(statistics.mean(steady), 1),
            "first_step": cycles[0], "steps": len(cycles), "per_config": cycles}


def report(log: Path, out: Path, elf: str | None) -> None:
    runs, worst = parse(log.read_text(errors="replace"))
    params = tomllib.loads((ROOT / "params" / "exo_digit.toml").read_text())
    default_law = LAWS[int(params["controller"]["law"])]
    laws: dict = {}
    for name in LAWS.values():
        configs = {}
        for cfg in CONFIGS.values():
            configs[cfg] = summary(runs[(name, cfg)])
            if worst[(name, cfg)] is not None:
                configs[cfg]["max_abs_p_error_vs_twin_pa"] = worst[(name, cfg)]
        checked = [c["max_abs_p_error_vs_twin_pa"] for c in configs.values() if "max_abs_p_error_vs_twin_pa" in c]
        laws[name] = {"max": max(c["max"] for c in configs.values()),
                      "max_abs_p_error_vs_twin_pa": max(checked), "configs": configs}
    every = max(((law, c) for law in laws for c in CONFIGS.values()), key=lambda k: laws[k[0]]["configs"][k[1]]["max"])
    every_max = laws[every[0]]["configs"][every[1]]["max"]
    n = laws[default_law]["configs"][SHIPPED]["max"]
    data = {
        "cycles_per_step": n,
        "cycles_per_step_at": f"the shipped configuration: the {default_law} law (the parameter file's), "
                              "settings_defaults()",
        "statistic": "max over the steady steps along the trajectory (law + pressure loop + input checks); "
                     "first_step (no cached knot) reported apart; every law and configuration under laws",
        "meets_target": n <= TARGET_CYCLES,
        "every_config_max": every_max,
        "every_config_max_at": f"{every[0]} law, {every[1]}",
        "every_config_meets_target": every_max <= TARGET_CYCLES,
        "kv_below_1_max": max(laws[name]["configs"][c]["max"] for name in laws for c in ("kv0.5", "kv-per-output")),
        "default_law": default_law,
        "f_cpu_hz": 16000000,
        "us_per_step": round(n / 16.0, 1),
        "target_cycles": TARGET_CYCLES,
        "stretch_cycles": STRETCH_CYCLES,
        "laws": laws,
        "config_meaning": config_text(params["controller"]),
        "configurations": "paper Section 5.3 trajectory, 16 knots over t = 0..15 s, q off by (0.01, -0.015, 0.02) rad",
        "tool": "simavr -m atmega2560 -f 16000000, avr-gcc -Os, Timer1 clk/1 with overflow count",
        "elf": elf,
    }
    out.write_text(json.dumps(data, indent=2) + "\n")


def check(out: Path) -> None:
    data = json.loads(out.read_text())
    n, every_max = data["cycles_per_step"], data["every_config_max"]
    if not (isinstance(n, int) and n > 0):
        raise SystemExit(f"bench_report: bad cycles_per_step {n!r}")
    if n != data["laws"][data["default_law"]]["configs"][SHIPPED]["max"]:
        raise SystemExit("bench_report: cycles_per_step is not the shipped configuration's max")
    maxima = []
    for name in LAWS.values():
        law = data["laws"][name]
        if set(law["configs"]) != set(CONFIGS.values()):
            raise SystemExit(f"bench_report: the {name} law lacks configurations")
        for cfg, c in law["configs"].items():
            if not (0 < c["min"] <= c["mean"] <= c["max"]):
                raise SystemExit(f"bench_report: inconsistent figures for {name} {cfg}")
            maxima.append(c["max"])
            dev = c.get("max_abs_p_error_vs_twin_pa")
            if dev is not None and not dev <= MAX_DEVIATION_PA:
                raise SystemExit(f"bench_report: the AVR {name} law ({cfg}) is {dev} Pa off the double twin "
                                 f"(limit {MAX_DEVIATION_PA} Pa)")
    if every_max != max(maxima):
        raise SystemExit("bench_report: every_config_max is not the largest configuration's max")
    devs = ", ".join(f"{k} {v['max_abs_p_error_vs_twin_pa']:.2f} Pa" for k, v in data["laws"].items())
    print(f"control bench: {n} cycles per step (max, {data['cycles_per_step_at']}; target {TARGET_CYCLES}); "
          f"every law and configuration: {every_max} ({data['every_config_max_at']}); AVR vs twin: {devs}; "
          f"report {out}")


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
