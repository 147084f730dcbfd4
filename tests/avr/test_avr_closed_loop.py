"""The real AVR image in closed loop: build/host/hil with build/host/avr_exo as its firmware.

A short run (`--duration 2` of the paper trajectory, without the world's accelerometer sweep,
`--accel-cal off`, so the image's RUN steps are the trajectory's; 10-20 s of wall time), and
three short runs with a sensor fault injected just after `$run`, each beside the native
firmware's. Runs from `make test` through its target test-avr-hil,
which builds the image first and sets EXO_AVR_HIL=1; the plain pytest pass leaves it to that
target (once is enough).
Asserts the loop, not the budget: the budget is measured by `make bench`.
"""
import csv
import json
import os
import subprocess

import pytest

from conftest import BUILD, REPO

HIL = BUILD / "host" / "hil"
AVR_EXO = BUILD / "host" / "avr_exo"
ELF = BUILD / "avr" / "exo.elf"
REQUIRED = os.environ.get("EXO_AVR_HIL") == "1"
MISSING = [str(p) for p in (HIL, AVR_EXO, ELF) if not p.exists()]

STATE_IDLE, STATE_RUN, STATE_FAULT = 1, 2, 3
DUTY_FULL = 10000
IDLE_ANGLE_TOLERANCE_DEG = 5.0


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    if not REQUIRED:
        pytest.skip("runs in make test-avr-hil (EXO_AVR_HIL=1)")
    if MISSING:
        pytest.fail(f"AVR closed loop needs {', '.join(MISSING)}")
    out = tmp_path_factory.mktemp("hil-avr")
    env = dict(os.environ, EXO_AVR_ELF=str(ELF), EXO_AVR_CYCLES_JSON=str(out / "avr_cycles.json"),
               EXO_AVR_STEPS_CSV=str(out / "avr_steps.csv"), EXO_AVR_COUNT="all",
               EXO_AVR_WARMUP_S="0")
    proc = subprocess.run([str(HIL), "--firmware", str(AVR_EXO), "--traj", "paper",
                           "--duration", "2", "--seed", "1", "--accel-cal", "off", "--quiet",
                           "--out", str(out)],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    log = (out / "firmware.log").read_text() if (out / "firmware.log").exists() else ""
    assert proc.returncode == 0, proc.stderr + log
    with open(out / "telemetry.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {"out": out, "rows": rows, "log": log,
            "summary": json.loads((out / "summary.json").read_text()),
            "cycles": json.loads((out / "avr_cycles.json").read_text())}


def rows_in(run, state):
    return [r for r in run["rows"] if int(r["state"]) == state]


def test_at_least_two_seconds_of_virtual_time(run):
    assert run["summary"]["virtual_s"] >= 2.0 + run["summary"]["lead_in_s"]
    assert run["cycles"]["steps"] >= 200 * 2


def test_sensors_answer_through_the_twi_bridge(run):
    # IDLE is reached only after every device was found and configured; the fused angles
    # then follow the plant's.
    idle = rows_in(run, STATE_IDLE)
    assert idle, run["log"]
    for r in idle:
        for j in (1, 2, 3):
            assert abs(float(r[f"q{j}_fw_deg"]) - float(r[f"q{j}_deg"])) < IDLE_ANGLE_TOLERANCE_DEG
    assert run["cycles"]["cycles_per_step"]["sensor_io"] > 0


def duties(r):
    return tuple(int(r[f"duty_{kind}{j}"]) for kind in ("in", "ex") for j in (1, 2, 3))


def test_console_and_stream_start_the_law_and_valves_move(run):
    # $law, $feedforward and $run went over USART0 and were accepted (the world stops the run
    # otherwise); in RUN the law drives the valve pins away from IDLE's vent.
    running = rows_in(run, STATE_RUN)
    assert running, "the image never ran\n" + run["log"]
    idle_duties = {duties(r) for r in rows_in(run, STATE_IDLE)}
    assert any(duties(r) not in idle_duties for r in running)
    assert run["cycles"]["max_cycles_per_phase"]["control"] > 0


def test_a_fault_leaves_the_valves_safe(run):
    # Whatever ends a run in FAULT, the pins show the safe
    # state: every inflow valve closed, every exhaust open.
    for r in rows_in(run, STATE_FAULT)[2:]:  # the valve driver acts on the tick after
        assert [int(r[f"duty_in{j}"]) for j in (1, 2, 3)] == [0, 0, 0]
        assert [int(r[f"duty_ex{j}"]) for j in (1, 2, 3)] == [DUTY_FULL] * 3


def test_budget_file_has_the_issue_keys(run):
    c = run["cycles"]
    assert {"rate_hz", "cycles_per_step", "worst_cycles", "idle_fraction", "peak_stack_bytes",
            "static_ram_bytes", "flash_bytes"} <= set(c)
    assert 0 < c["peak_stack_bytes"] < 8192 - c["static_ram_bytes"]
    assert c["worst_cycles"] >= c["cycles_per_step"]["busy"]


F_CPU_HZ = 16_000_000
LOOP_HZ = 200
PERIOD_CYCLES = F_CPU_HZ // LOOP_HZ


def run_steps(run):
    with open(run["out"] / "avr_steps.csv", newline="") as f:
        return [r for r in csv.DictReader(f) if int(r["control"]) > 0]


def test_the_loop_keeps_up(run):
    # Every RUN step ends within its tick: the step's work (from the entry of app_step to its
    # return, interrupts and bus waits included; avr_steps.csv's `work`) is shorter than a
    # period, so no tick is missed, and nothing ends the run in FAULT.
    steps = run_steps(run)
    assert len(steps) >= LOOP_HZ, run["log"]
    for s in steps:
        assert int(s["work"]) < PERIOD_CYCLES, s
    assert not rows_in(run, STATE_FAULT), "FAULT while running\n" + run["log"]
    assert run["cycles"]["rate_hz"] >= LOOP_HZ * 0.99


def run_with_fault(out, spec, firmware=None):
    out.mkdir()
    env = dict(os.environ, EXO_AVR_ELF=str(ELF), EXO_AVR_CYCLES_JSON=str(out / "avr_cycles.json"))
    cmd = [str(HIL), "--traj", "paper", "--duration", "1", "--seed", "1", "--quiet",
           "--out", str(out), "--fault", spec]
    if firmware:
        cmd += ["--firmware", str(firmware)]
    proc = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "summary.json").read_text())["faults"][0]


@pytest.mark.parametrize("kind", ["bus_low", "unplug", "nack"])
def test_a_sensor_fault_gives_the_native_code_and_vents(run, tmp_path, kind):
    # The interrupt-driven TWI's error paths on the image: SDA held low (every transaction's
    # timeout, then the bus recovery), an IMU gone (address NACK), an IMU refusing data (data
    # NACK). Injected just after $run (the same boot as the fixture's run), each ends in the
    # FAULT code the native firmware gives for the same fault, with the valves vented.
    t_run = float(rows_in(run, STATE_RUN)[0]["t_s"])
    spec = f"{kind}@{t_run + 0.02:.3f}"
    avr = run_with_fault(tmp_path / "avr", spec, AVR_EXO)
    native = run_with_fault(tmp_path / "native", spec)
    assert avr["fault_code"] == native["fault_code"] != 0, (avr, native)
    assert 0 <= avr["firmware_fault_s"] - avr["t_s"] <= 1.0, avr
    assert 0 <= avr["vented_s"] - avr["t_s"] <= 1.0, avr
    assert not avr["inflate_after_fault"], avr
