"""The host-in-the-loop simulator end to end: build/host/hil driving the native firmware
(build/native/exo) in lock-step on the simulated finger, through its summary.json and
telemetry.csv. A full paper run is ~22 s of virtual time and well under a second of wall time.
"""
import csv
import json
import math
import subprocess
from pathlib import Path

import pytest

BUILD = Path(__file__).resolve().parents[2] / "build"

HIL = BUILD / "host" / "hil"
FIRMWARE = BUILD / "native" / "exo"

# Alam et al. 2023, experiment 1 (REFERENCE.md): MCP, PIP, DIP deg; tip x, y mm.
PAPER_EXP1 = {"mcp": 1.32, "pip": 1.46, "dip": 0.86, "x": 1.98, "y": 2.79}
FAULT_AT_S = 5.0  # 3 s into the trajectory (2 s lead-in) when the run skips the calibration sweep
NO_CAL = ("--accel-cal", "off")  # the session's accelerometer sweep takes the first ~13 s otherwise

pytestmark = pytest.mark.skipif(not (HIL.exists() and FIRMWARE.exists()),
                                reason="build/host/hil or build/native/exo not built (make host)")

# Issue 4's targets for the default run (2.5x better than experiment 1 or more).
TARGET_JOINT_DEG, TARGET_TIP_MM = 0.5, 1.0


def run_hil(out, *args, check=True):
    proc = subprocess.run([str(HIL), "--quiet", "--out", str(out), *args], capture_output=True, text=True,
                          timeout=120)
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def summary(out):
    return json.loads((out / "summary.json").read_text())


def assert_beats_experiment_1(s):
    rmse = dict(s["rmse_deg"], **s["rmse_tip_mm"])
    worse = {k: (rmse[k], PAPER_EXP1[k]) for k in PAPER_EXP1 if not rmse[k] < PAPER_EXP1[k]}
    assert not worse, f"RMSE not below the paper's experiment 1 (ours, paper): {worse}"


def test_summary_holds_every_field_the_issue_names(tmp_path):
    run_hil(tmp_path, "--duration", "2")
    s = summary(tmp_path)
    for key in ("trajectory", "law", "feedforward", "duration_s", "rmse_deg", "rmse_tip_mm",
                "rmse_theta_deg", "max_pressure_kpa", "realtime_factor", "final_state", "faults",
                "loop_overruns"):
        assert key in s, key
    assert set(s["rmse_deg"]) == {"mcp", "pip", "dip"} and set(s["rmse_tip_mm"]) == {"x", "y"}
    assert len(s["max_pressure_kpa"]) == 3
    assert s["final_state"] == "RUN" and s["rmse_samples"] > 50
    assert (s["trajectory"], s["law"], s["feedforward"]) == ("paper", "exact", "on")


def test_paper_trajectory_beats_experiment_1(tmp_path):
    run_hil(tmp_path)
    assert_beats_experiment_1(summary(tmp_path))


def test_the_default_run_meets_the_tracking_targets(tmp_path):
    run_hil(tmp_path)
    s = summary(tmp_path)
    assert s["final_state"] == "RUN"
    assert max(s["rmse_deg"].values()) <= TARGET_JOINT_DEG, s["rmse_deg"]
    assert max(s["rmse_tip_mm"].values()) <= TARGET_TIP_MM, s["rmse_tip_mm"]


@pytest.mark.parametrize("scale", ["1.2", "0.8"])
def test_still_beats_it_with_every_plant_stiffness_scaled(tmp_path, scale):
    stiffness = ["finger.joint_stiffness_nm_per_rad"] + [
        f"actuator.tau_num_{j}" for j in ("mcp", "pip", "dip")]
    args = []
    for name in stiffness:
        args += ["--set", f"{name}=*{scale}"]
    run_hil(tmp_path, *args)
    assert_beats_experiment_1(summary(tmp_path))


@pytest.mark.parametrize("law", ["exact", "paper"])
def test_either_law_runs_on_the_quasi_static_plant(tmp_path, law):
    # plant.dynamics = 0, the law's own model: no inertia, so a valve pulse jumps the joints
    # within a tick, faster than a finger moves, and the accelerometers clip on some jumps (the
    # fusion and the calibration sweep leave those readings out). No feed-forward: no dynamics.
    run_hil(tmp_path, "--set", "plant.dynamics=0", "--feedforward", "off", "--law", law)
    s = summary(tmp_path)
    assert (s["final_state"], s["accel_cal"]) == ("RUN", "fitted")
    assert max(s["rmse_deg"].values()) <= 2.0, s["rmse_deg"]


SENSOR_FAULTS = ["unplug", "nack", "bus_low", "freeze", "mprls_integrity"]
# Caught by the firmware's pneumatic watch (core/pneumatic_watch.c): FAULT 0xD0 | chamber.
PNEUMATIC_FAULTS = ["leak", "supply_loss"]


@pytest.mark.parametrize("kind", SENSOR_FAULTS + PNEUMATIC_FAULTS)
def test_each_fault_faults_and_vents_within_a_second(tmp_path, kind):
    run_hil(tmp_path, *NO_CAL, "--duration", "5", "--fault", f"{kind}@{FAULT_AT_S}")
    s = summary(tmp_path)
    f = s["faults"][0]
    assert f["kind"] == kind and f["t_s"] == FAULT_AT_S
    assert s["final_state"] == "FAULT"
    assert 0 <= f["firmware_fault_s"] - FAULT_AT_S <= 1.0, f
    assert 0 <= f["vented_s"] - FAULT_AT_S <= 1.0, f  # every chamber below 5 kPa
    assert not f["inflate_after_fault"], "an inflate valve opened after the FAULT"


@pytest.mark.parametrize("kind", ["unplug", "leak"])
def test_a_fault_during_the_calibration_sweep_ends_the_session_vented(tmp_path, kind):
    # 4 s: the exo-digit holds the finger flexed for the accelerometer sweep (RUN)
    run_hil(tmp_path, "--duration", "5", "--fault", f"{kind}@4")
    s = summary(tmp_path)
    f = s["faults"][0]
    assert s["accel_cal"] == "failed" and s["final_state"] == "FAULT"
    assert 0 <= f["firmware_fault_s"] - 4 <= 1.0 and 0 <= f["vented_s"] - 4 <= 1.0, f
    assert not f["inflate_after_fault"]


def test_the_session_calibrates_the_accelerometers_before_the_run(tmp_path):
    # The world's zero-g offsets at the datasheet's raw tolerance (50/50/80 mg): the firmware's
    # sweep fit ($acal) finds them; listed by $$ and kept in the settings (EEPROM with $save).
    raw = ("--set", "plant.accel_offset_max_m_per_s2=*10", "--duration", "3")
    run_hil(tmp_path / "on", *raw)
    run_hil(tmp_path / "off", *raw, *NO_CAL)
    on, off = summary(tmp_path / "on"), summary(tmp_path / "off")
    assert (on["accel_cal"], off["accel_cal"]) == ("fitted", "off")
    console = (tmp_path / "on" / "console.log").read_text()
    assert "> $acal" in console and "> $acal_end" in console and "$imu3_offset_y_mg=" in console
    est = {}  # the firmware's joint estimate against the truth, deg RMS per joint
    for name in ("on", "off"):
        rows = [r for r in csv.DictReader(open(tmp_path / name / "telemetry.csv")) if float(r["knot_t_s"]) >= 0]
        est[name] = [math.sqrt(sum((float(r[f"q{j}_fw_deg"]) - float(r[f"q{j}_deg"])) ** 2 for r in rows)
                               / len(rows)) for j in (1, 2, 3)]
    assert max(est["on"]) < 0.4 and sum(est["on"]) < 0.5 * sum(est["off"]), est


def test_same_seed_same_telemetry_other_seed_other(tmp_path):
    a, b, c = (tmp_path / n for n in "abc")
    for out, seed in ((a, "5"), (b, "5"), (c, "6")):
        run_hil(out, "--duration", "3", "--seed", seed)
    assert (a / "telemetry.csv").read_bytes() == (b / "telemetry.csv").read_bytes()
    assert (a / "telemetry.csv").read_bytes() != (c / "telemetry.csv").read_bytes()


def test_law_and_feedforward_reach_the_firmware(tmp_path):
    run_hil(tmp_path, "--duration", "1", "--law", "paper", "--feedforward", "off")
    s = summary(tmp_path)
    assert (s["law"], s["feedforward"]) == ("paper", "off")
    console = (tmp_path / "console.log").read_text()
    assert "> $law=0" in console and "> $feedforward=0" in console


def test_bad_options_are_clear_errors(tmp_path):
    p = run_hil(tmp_path, "--fault", "melt@1", check=False)
    assert p.returncode == 2 and "unknown kind 'melt'" in p.stderr
    p = run_hil(tmp_path, "--set", "plant.no_such_key=1", check=False)
    assert p.returncode == 1 and "no_such_key" in p.stderr
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1_deg,q2_deg,q3_deg\n0,1,2,3\n1,2,x,4\n")
    p = run_hil(tmp_path, "--traj", str(bad), check=False)
    assert p.returncode == 1 and "bad.csv:3" in p.stderr


def test_joint_csv_trajectory_runs(tmp_path):
    traj = tmp_path / "q.csv"
    traj.write_text("t,q1_deg,q2_deg,q3_deg\n0,5,20,5\n1,10,30,10\n2,15,35,15\n")
    run_hil(tmp_path, "--traj", str(traj))
    s = summary(tmp_path)
    assert s["trajectory"] == str(traj) and s["duration_s"] == 2.0 and s["rmse_samples"] > 20
