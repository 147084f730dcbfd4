"""pc_bridge against the link's firmware on a pseudo-terminal (fake application behind it)."""
import os
import pty
import threading
import time

import numpy as np
import pytest

from pc_bridge import protocol as p
from pc_bridge import reffile, telemetry_csv
from pc_bridge.cli import main
from pc_bridge.params import Params
from pc_bridge.device import Device, DeviceError, Incompatible, LinkError, NoAnswer, PortBusy, PortMissing, default_baud

KV_DEFAULT = Params.load().get("controller.kv")  # the firmware's $defaults


def test_the_default_baud_is_the_parameter_files_and_the_environment_overrides_it(monkeypatch):
    monkeypatch.delenv("EXO_BAUD", raising=False)
    assert default_baud() == int(Params.load().get("loop.baud"))
    monkeypatch.setenv("EXO_BAUD", "250000")
    assert default_baud() == 250000
    monkeypatch.setenv("EXO_BAUD", "fast")
    with pytest.raises(LinkError, match="EXO_BAUD"):
        default_baud()


def test_missing_port_is_a_clear_error(tmp_path):
    with pytest.raises(PortMissing, match="no serial port"):
        Device(str(tmp_path / "nope")).connect()


def test_busy_port_is_a_clear_error(pty_device):
    with Device(pty_device.port):
        with pytest.raises(PortBusy, match="busy"):
            Device(pty_device.port).connect()


def test_silent_device_is_a_clear_error():
    master, slave = pty.openpty()
    try:
        with pytest.raises(NoAnswer, match="no answer"):
            Device(os.ttyname(slave), timeout=0.3, boot_s=0.5).connect()
    finally:
        os.close(master)
        os.close(slave)


def test_incompatible_firmware_is_refused():
    master, slave = pty.openpty()
    stop = threading.Event()

    def old_firmware():  # answers $info with another protocol version
        buf = b""
        while not stop.is_set():
            try:
                buf += os.read(master, 100)
            except OSError:
                return
            if b"$info\n" in buf:
                os.write(master, b"[VER:0.0.1 link 99]\r\n[PARAMS:00000000]\r\nok\r\n")
                buf = b""

    th = threading.Thread(target=old_firmware, daemon=True)
    th.start()
    try:
        with pytest.raises(Incompatible, match="protocol 99"):
            Device(os.ttyname(slave), timeout=1.0, boot_s=0.0).connect()
    finally:
        stop.set()
        os.close(slave)
        os.close(master)


def test_handshake_reads_the_firmware_identity(pty_device):
    with Device(pty_device.port) as d:
        assert d.info["protocol"] == "1"
        assert len(d.info["PARAMS"]) == 8
        assert d.ref_capacity > 0


def test_set_save_power_cycle_read_back_through_the_cli(pty_device, capsys):
    port = ["--port", pty_device.port]
    assert main(["set", *port, "kv_x=0.25", "p_max_kpa=85", "--save"]) == 0
    pty_device.restart()
    capsys.readouterr()
    assert main(["get", *port, "kv_x", "p_max_kpa"]) == 0
    assert capsys.readouterr().out.split() == ["kv_x=0.25", "p_max_kpa=85"]


def test_device_errors_keep_the_old_value(pty_device, capsys):
    port = ["--port", pty_device.port]
    assert main(["set", *port, "p_max_kpa=151"]) == 1
    assert "error:4 out of range" in capsys.readouterr().err
    assert main(["set", *port, "nope=1"]) == 1
    assert "error:3 unknown setting" in capsys.readouterr().err
    with Device(pty_device.port) as d:
        assert d.get("p_max_kpa").value == 100
        with pytest.raises(DeviceError) as e:
            d.command("hello")
        assert e.value.code == 1


def test_stream_delivers_every_knot_in_order(pty_device, tmp_path, capsys):
    pty_device.rate = 1000.0  # a fast tick: the test runs in about a second
    pty_device.restart()
    knots = [p.Knot(i * 0.005, (0.001 * i, 0.2, 0.3), (0.1, 0.0, 0.0)) for i in range(1500)]
    ref = tmp_path / "ref.csv"
    reffile.write(ref, knots)
    assert main(["stream", "--port", pty_device.port, str(ref), "--run", "--quiet"]) == 0
    assert "gaps 0, duplicates 0, overflows 0, frame errors 0" in capsys.readouterr().err
    pty_device.stop()
    got = [np.float32(x) for x in pty_device.knots.read_text().split()]
    assert got == [np.float32(k.t_s) for k in knots]  # every knot, once, in order


def test_log_then_plot(pty_device, tmp_path):
    with Device(pty_device.port) as d:  # telemetry off, so that `log` has to turn it on
        d.set("telemetry_div", 0)
    csv = tmp_path / "log.csv"
    assert main(["log", "--port", pty_device.port, "--out", str(csv), "--duration", "0.6", "--div", "4"]) == 0
    comments, cols = telemetry_csv.read(csv)
    assert f"# $kv_x={KV_DEFAULT[0]:g}" in comments
    assert any(c.startswith("# params: ") for c in comments)
    # 200 Hz / 4 for 0.6 s of the host's clock: about 30 rows, more or fewer on a loaded host;
    # the device's own time stamps are the exact measure of --div 4 (one row every 4 ticks)
    assert len(cols["t_s"]) >= 15
    assert all(b > a for a, b in zip(cols["t_s"], cols["t_s"][1:]))
    assert np.median(np.diff(cols["t_s"])) == pytest.approx(4 / 200, rel=0.05)
    png = tmp_path / "log.png"
    assert main(["plot", str(csv), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Device(pty_device.port) as d:  # `log` put telemetry back as it was
        assert d.get("telemetry_div").value == 0


def test_reconnects_after_a_board_reset(pty_device):
    with Device(pty_device.port, reconnect_s=5.0) as d:
        d.set("kv_y", 0.125)
        pty_device.restart()  # the settings were not saved: the device comes back with defaults
        time.sleep(0.2)
        assert d.get("kv_y").value == KV_DEFAULT[1]


def test_a_command_that_meets_the_reset_first_reconnects(pty_device):
    with Device(pty_device.port, reconnect_s=5.0, timeout=1.0) as d:
        d.set("kv_y", 0.125)
        pty_device.restart()
        time.sleep(0.2)
        d._port_lost.clear()  # as if the reader thread had not seen the reset yet
        assert d.get("kv_y").value == KV_DEFAULT[1]


def test_realtime_stop_and_status(pty_device):
    with Device(pty_device.port) as d:
        d.command("$run")
        assert d.status()["state"] == "Run"
        d.realtime("!")
        time.sleep(0.05)
        assert d.status()["state"] == "Idle"


def test_flash_dry_run_and_missing_image(tmp_path, capsys):
    hexfile = tmp_path / "exo.hex"
    hexfile.write_text(":00000001FF\n")
    assert main(["flash", str(hexfile), "--port", "/dev/ttyACM7", "--dry-run"]) == 0
    assert capsys.readouterr().out.strip() == (
        f"avrdude -c wiring -p m2560 -P /dev/ttyACM7 -b 115200 -D -U flash:w:{hexfile}:i")
    assert main(["flash", str(tmp_path / "none.hex")]) == 1
    assert "no firmware image" in capsys.readouterr().err


def test_console_session_from_a_pipe(pty_device, monkeypatch, capsys):
    import io
    monkeypatch.setattr("sys.stdin", io.StringIO("$kv_theta=0.75\n$kv_theta\n$bogus\nquit\n"))
    assert main(["console", "--port", pty_device.port]) == 0
    out = capsys.readouterr().out
    assert "$kv_theta=0.75" in out
    assert "error:1 unknown command" in out


def test_reference_file_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1,q2,q3\n0,0,0,0\n0.01,0,x,0\n")
    with pytest.raises(reffile.RefFileError, match="bad.csv:3"):
        reffile.load(bad)
    bad.write_text("t,q1,q2,q3\n0,0,0,0\n0,0,0,0\n")
    with pytest.raises(reffile.RefFileError, match="does not increase"):
        reffile.load(bad)
    bad.write_text("time,a\n")
    with pytest.raises(reffile.RefFileError, match="no time column"):
        reffile.load(bad)
    deg = tmp_path / "deg.csv"
    deg.write_text("t,q1_deg,q2_deg,q3_deg\n0,90,0,45\n")
    k = reffile.load(deg)[0]
    assert k.q_d[0] == pytest.approx(1.5707963) and k.qd_d == (0.0, 0.0, 0.0)
