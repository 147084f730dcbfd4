"""pc_bridge on the simulator's pseudo-terminal (build/host/hil --pty-link): the same commands
as on a board, while the simulator runs the paper trajectory in closed loop."""
import os
import subprocess
import time

import pytest

from fw_pty import BUILD
from pc_bridge import telemetry_csv
from pc_bridge.cli import main
from pc_bridge.device import Device

HIL = BUILD / "host" / "hil"
EXO = BUILD / "native" / "exo"


@pytest.mark.skipif(not (HIL.exists() and EXO.exists()), reason="build/host/hil or build/native/exo not built")
def test_status_and_log_over_the_simulators_pty(tmp_path):
    port = tmp_path / "ttyHIL"
    hil = subprocess.Popen([str(HIL), "--traj", "paper", "--duration", "4", "--realtime", "1",
                            "--pty-link", str(port), "--out", str(tmp_path / "run"), "--quiet"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        for _ in range(500):
            if port.exists():
                break
            time.sleep(0.01)
        with Device(str(port)) as d:
            assert d.info["protocol"] == "1"
            deadline = time.monotonic() + 5
            while d.status()["state"] != "Run" and time.monotonic() < deadline:
                time.sleep(0.1)
            assert d.status()["state"] == "Run"  # the simulator's own stream drives it
        csv = tmp_path / "hil.csv"
        assert main(["log", "--port", str(port), "--out", str(csv), "--duration", "1.0"]) == 0
        _, cols = telemetry_csv.read(csv)
        assert len(cols["t_s"]) >= 20 and set(cols["state"]) == {"run"}
        assert max(cols["p2_kpa"]) > 5  # chambers pressurised: the loop is closed
    finally:
        out, _ = hil.communicate(timeout=30)
    assert hil.returncode == 0, out.decode(errors="replace")[-2000:]
