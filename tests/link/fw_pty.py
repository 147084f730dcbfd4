"""The native firmware behind a pseudo-terminal, for the end-to-end tests of the link.

Served by build/tests/link_bench_pty (the firmware on the in-process bench rig, see
bench_pty.c). $EXO_SIM_EEPROM keeps its EEPROM in a file: a restart is a power cycle.
"""
import os
import subprocess
import termios
import time
from pathlib import Path

import pytest

from pc_bridge.device import Device

BUILD = Path(__file__).resolve().parents[2] / "build"
BENCH_PTY = BUILD / "tests" / "link_bench_pty"


class Firmware:
    def __init__(self, tmp: Path, speed: float = 1.0):
        self.port = str(tmp / "ttyEXO0")
        self.eeprom = tmp / "eeprom.bin"
        self.speed = speed
        self.proc = None

    def start(self, read_boot: bool = False) -> str:
        """Starts (powers up) the firmware; returns its boot text when read_boot."""
        if not BENCH_PTY.exists():
            pytest.skip(f"{BENCH_PTY} not built (needs firmware/core/app.c and the bench)")
        env = dict(os.environ, EXO_SIM_EEPROM=str(self.eeprom))
        self.proc = subprocess.Popen([str(BENCH_PTY), "--pty", self.port, "--speed", str(self.speed)], env=env)
        for _ in range(300):
            if os.path.exists(self.port):
                break
            time.sleep(0.01)
        else:
            raise RuntimeError("link_bench_pty did not create its pty")
        return self.read_raw(until=b"]\r\n", timeout=2.0) if read_boot else ""

    def read_raw(self, until: bytes, timeout: float) -> str:
        """What the firmware sent so far, read straight from the pty (pyserial flushes it)."""
        fd = os.open(self.port, os.O_RDONLY | os.O_NOCTTY | os.O_NONBLOCK)
        try:
            attrs = termios.tcgetattr(fd)
            data = b""
            deadline = time.monotonic() + timeout
            while until not in data and time.monotonic() < deadline:
                try:
                    data += os.read(fd, 4096)
                except BlockingIOError:
                    time.sleep(0.01)
            del attrs
            return bytes(b for b in data if b < 0x80).decode("ascii", "replace")
        finally:
            os.close(fd)

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=10)
        self.proc = None

    def power_cycle(self, read_boot: bool = False) -> str:
        self.stop()
        return self.start(read_boot)

    def device(self, **kw) -> Device:
        return Device(self.port, timeout=3.0, **kw)


def wait_state(dev: Device, state: str, timeout: float = 5.0) -> dict:
    deadline = time.monotonic() + timeout
    st = dev.status()
    while st["state"] != state and time.monotonic() < deadline:
        time.sleep(0.05)
        st = dev.status()
    assert st["state"] == state, st
    return st
