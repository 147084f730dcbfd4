"""tools/control/bench_report.py: the AVR bench's log turned into control_cycles.json, and its check."""
import json
import subprocess
import sys
from pathlib import Path

REPORT = Path(__file__).resolve().parents[2] / "tools" / "control" / "bench_report.py"
LAWS, CONFIGS = 2, 4  # paper, exact; kv0.5, kv1, kv-per-output, defaults


CONFIG_COST = (200, 0, 300, 100)  # the shipped configuration (defaults) not the costliest


def cycles(law, config, index):
    """Distinct figures per step: the first step of each run the largest (no cached knot)."""
    return 5000 + 1000 * law + CONFIG_COST[config] + (900 if index == 0 else index)


def log_text(skip=None, dev_mpa=1500):
    lines = []
    for law in range(LAWS):
        for config in range(CONFIGS):
            if (law, config) == skip:
                continue
            for i in range(3):
                dev = dev_mpa if config < CONFIGS - 1 else -1  # the defaults are not twin-checked
                lines.append(f"cyc {law} {config} {i} {cycles(law, config, i)} 0 {dev}")
    return "\n".join(lines + ["done"]) + "\n"


def run(*args):
    return subprocess.run([sys.executable, str(REPORT), *map(str, args)], capture_output=True, text=True)


def write_report(tmp_path, text):
    (tmp_path / "log").write_text(text)
    out = tmp_path / "c.json"
    return run(tmp_path / "log", out), out


def test_the_headline_is_the_shipped_configuration_and_every_configuration_is_reported(tmp_path):
    r, out = write_report(tmp_path, log_text())
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    law = ["paper", "exact"].index(data["default_law"])
    assert data["cycles_per_step"] == cycles(law, 3, 2)  # steady steps only: the first is apart
    assert data["laws"][data["default_law"]]["configs"]["defaults"]["first_step"] == cycles(law, 3, 0)
    assert data["every_config_max"] == cycles(1, 2, 2)
    assert data["every_config_max_at"] == "exact law, kv-per-output"
    assert data["meets_target"] is (data["cycles_per_step"] <= 8000)
    assert data["kv_below_1_max"] == cycles(1, 2, 2)
    assert data["laws"]["paper"]["configs"]["kv-per-output"]["max_abs_p_error_vs_twin_pa"] == 1.5
    assert "max_abs_p_error_vs_twin_pa" not in data["laws"]["paper"]["configs"]["defaults"]
    assert run("--check", out).returncode == 0


def test_a_run_that_lost_a_configuration_is_an_error(tmp_path):
    r, _ = write_report(tmp_path, log_text(skip=(1, 2)))
    assert r.returncode != 0
    assert "no timed step" in r.stderr


def test_an_unfinished_run_is_an_error(tmp_path):
    r, _ = write_report(tmp_path, log_text().replace("done\n", ""))
    assert r.returncode != 0
    assert "did not finish" in r.stderr


def test_the_check_refuses_a_headline_that_is_not_the_shipped_configuration(tmp_path):
    _, out = write_report(tmp_path, log_text())
    data = json.loads(out.read_text())
    data["cycles_per_step"] = data["cycles_per_step"] - 1
    out.write_text(json.dumps(data))
    r = run("--check", out)
    assert r.returncode != 0
    assert "shipped configuration" in r.stderr


def test_the_check_refuses_an_every_config_max_below_a_configuration(tmp_path):
    _, out = write_report(tmp_path, log_text())
    data = json.loads(out.read_text())
    data["every_config_max"] -= 1
    out.write_text(json.dumps(data))
    assert run("--check", out).returncode != 0


def test_the_check_refuses_pressures_off_the_twin(tmp_path):
    _, out = write_report(tmp_path, log_text(dev_mpa=50001))
    r = run("--check", out)
    assert r.returncode != 0
    assert "off the double twin" in r.stderr
