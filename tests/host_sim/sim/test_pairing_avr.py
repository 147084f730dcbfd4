"""Telemetry paired on its own time stamp, checked on the AVR image, whose frames arrive a tick
late at 250000 baud: every row of a short run goes with the world's tick its step measured,
as the harness itself records it (avr_steps.csv: the core time of each step that packed a
telemetry frame; firmware.log: the core cycle of the world's t = 0). About 10 s of wall time:
run by make test's target test-pairing-avr (EXO_AVR_HIL=1), skipped in the plain pytest pass.
"""
import csv
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

from pc_bridge.params import Params

REPO = Path(__file__).resolve().parents[3]
BUILD = REPO / "build"
HIL, AVR_EXO, ELF = BUILD / "host" / "hil", BUILD / "host" / "avr_exo", BUILD / "avr" / "exo.elf"
F_CPU = 16e6
TICK_S = 1.0 / float(Params.load().get("loop.rate_hz"))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    if os.environ.get("EXO_AVR_HIL") != "1":
        pytest.skip("runs in make test-pairing-avr (EXO_AVR_HIL=1)")
    missing = [str(p) for p in (HIL, AVR_EXO, ELF) if not p.exists()]
    if missing:
        pytest.fail(f"needs {', '.join(missing)}")
    out = tmp_path_factory.mktemp("pairing-avr")
    env = dict(os.environ, EXO_AVR_ELF=str(ELF), EXO_AVR_STEPS_CSV=str(out / "avr_steps.csv"),
               EXO_AVR_COUNT="all")
    proc = subprocess.run([str(HIL), "--firmware", str(AVR_EXO), "--traj", "paper", "--duration", "0.3",
                           "--seed", "1", "--accel-cal", "off", "--quiet", "--out", str(out)],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    with open(out / "telemetry.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with open(out / "avr_steps.csv", newline="") as f:
        steps = list(csv.DictReader(f))
    origin = re.search(r"the world's t = 0 at core cycle (\d+)", (out / "firmware.log").read_text())
    assert origin, "firmware.log names no world origin"
    return {"rows": rows, "steps": steps, "origin_s": int(origin.group(1)) / F_CPU,
            "summary": json.loads((out / "summary.json").read_text())}


def test_every_frame_goes_with_the_tick_its_step_measured(run):
    assert run["summary"]["ticks"] > 0 and abs(run["summary"]["virtual_s"] / run["summary"]["ticks"] - TICK_S) < 1e-4
    # the steps that packed a frame, in order; the last may not have arrived before the run ended
    packed = [float(s["t_s"]) for s in run["steps"] for _ in range(int(s["msg_telemetry_pack"]))]
    rows = run["rows"]
    assert len(rows) > 200 and len(packed) - len(rows) in (0, 1)
    in_run = 0
    for row, core_s in zip(rows, packed):
        measured_tick = round((core_s - run["origin_s"]) / TICK_S)  # a step starts on its tick
        assert round(float(row["t_s"]) / TICK_S) == measured_tick, row
        in_run += row["state"] == "2"
    assert in_run > 50


def test_the_frames_arrive_late_and_the_rows_say_when(run):
    late = [round((float(r["arrived_s"]) - float(r["t_s"])) / TICK_S) for r in run["rows"] if r["state"] == "2"]
    assert min(late) >= 1  # at 250000 baud no RUN frame is through the UART within its own tick
    assert run["summary"]["telemetry_late_ticks"][0] < len(run["rows"]) // 10
