"""Fixtures of the link's end-to-end tests (the helpers are in fw_pty.py)."""
import pytest

from fw_pty import Firmware


@pytest.fixture
def firmware(tmp_path):
    fw = Firmware(tmp_path)
    fw.start()
    yield fw
    fw.stop()

