"""A device on a pseudo-terminal for pc_bridge's tests: the link's firmware sources over the
test fakes (build/tests/link_pty_device, see tests/link/pty_device.c)."""
import os
import subprocess
import time
from pathlib import Path

import pytest

BUILD = Path(__file__).resolve().parents[2] / "build"
PTY_DEVICE = BUILD / "tests" / "link_pty_device"


class PtyDevice:
    def __init__(self, tmp: Path, rate: float = 200.0):
        self.tmp = tmp
        self.port = str(tmp / "ttyEXO")
        self.eeprom = tmp / "eeprom.bin"
        self.knots = tmp / "knots.txt"
        self.rate = rate
        self.proc = None

    def start(self):
        if not PTY_DEVICE.exists():
            pytest.skip(f"{PTY_DEVICE} not built (make host)")
        env = dict(os.environ, EXO_SIM_EEPROM=str(self.eeprom))
        self.proc = subprocess.Popen([str(PTY_DEVICE), "--pty", self.port, "--rate", str(self.rate),
                                      "--knots-out", str(self.knots)], env=env)
        for _ in range(200):
            if os.path.exists(self.port):
                return self
            time.sleep(0.01)
        raise RuntimeError("link_pty_device did not create its pty")

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=5)
        self.proc = None

    def restart(self):
        self.stop()
        return self.start()


@pytest.fixture
def pty_device(tmp_path):
    dev = PtyDevice(tmp_path).start()
    yield dev
    dev.stop()
