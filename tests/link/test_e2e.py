"""pc_bridge against the native firmware over a real pseudo-terminal (docs/protocol.md):
every command and error path, EEPROM persistence across power cycles and a corrupt image,
the paper trajectory streamed at the full control rate, garbage injection."""
import os
import random
import subprocess
import threading
import time

import numpy as np
import pytest

from fw_pty import BUILD, Firmware, wait_state
from pc_bridge import protocol as p
from pc_bridge import reffile, telemetry_csv
from pc_bridge.cli import main
from pc_bridge.params import Params
from pc_bridge.device import DeviceError

KV_DEFAULT = Params.load().get("controller.kv")  # the firmware's $defaults

PAPER_REF = BUILD / "tests" / "link_paper_ref"
# virtual time against the wall clock for the trajectory test ($EXO_E2E_SPEED, default 2: the
# 20 s trajectory in 10 s; 1 is a board's pace)
SPEED = float(os.environ.get("EXO_E2E_SPEED", "2"))


def error_code(dev, line):
    with pytest.raises(DeviceError) as e:
        dev.command(line)
    return e.value.code


def snapshot(dev):
    return {s.name: s.value for s in dev.settings()}


def test_info_and_settings_listing(firmware):
    with firmware.device() as d:
        assert d.info["protocol"] == "1"
        assert d.info["PARAMS"] == __import__("pc_bridge.params", fromlist=["Params"]).Params.load().hash
        settings = d.settings()
        names = {s.name for s in settings}
        assert {"kv_x", "kv_y", "kv_theta", "p_max_kpa", "loop_rate_hz", "telemetry_div", "baud"} <= names
        for s in settings:
            assert s.lo <= s.default <= s.hi and s.help, s
        assert next(s for s in settings if s.name == "p_max_kpa").hi == 150  # the compiled ceiling


def test_every_command(firmware):
    with firmware.device() as d:
        wait_state(d, "Idle")
        d.command("$cal")  # gyro bias: back through BOOT to IDLE
        assert d.status()["state"] == "Boot"
        wait_state(d, "Idle")
        d.command("$zero")
        d.command("$run")
        assert d.status()["state"] == "Run"
        d.send_raw(b"$kv_x=0.")  # '!' in the middle of a line: acts at once, the line goes on
        d.realtime("!")
        wait_state(d, "Idle", 0.5)
        d.command("25")
        assert d.get("kv_x").value == 0.25
        assert error_code(d, "$run") == 6  # stopped: only '~' resumes
        d.realtime("~")
        wait_state(d, "Run", 1.0)
        d.realtime("!")
        wait_state(d, "Idle", 1.0)
        d.realtime("~")
        wait_state(d, "Run", 1.0)
        d.command("$idle")
        wait_state(d, "Idle", 1.0)
        assert error_code(d, "$clear") == 6  # nothing to clear
        d.set("kv_x", 0.3)
        d.command("$defaults")
        assert d.get("kv_x").value == KV_DEFAULT[0]
        d.save()
        assert d.command("$")[0].startswith("[HLP:")


def test_every_error_path_keeps_the_settings(firmware):
    with firmware.device() as d:
        wait_state(d, "Idle")
        before = snapshot(d)
        assert error_code(d, "hello") == 1
        assert error_code(d, "$kv_x=abc") == 2
        assert error_code(d, "$kv_x=nan") == 2
        assert error_code(d, "$nope=1") == 3
        assert error_code(d, "$p_max_kpa=150.5") == 4  # above the compiled ceiling
        assert error_code(d, "$kv_x=-1") == 4
        assert error_code(d, "$valve_duty_min=1.1") == 4
        assert error_code(d, "$i2c_hz=200000") == 9
        assert error_code(d, "$valve_duty_max=0.01") == 9  # below duty_min
        d.send_raw(b"$" + b"k" * 200 + b"\n")
        assert d.next_line(2.0) == "error:5 line too long"
        d.command("$run")
        assert error_code(d, "$save") == 7
        assert error_code(d, "$defaults") == 7
        assert error_code(d, "$loop_rate_hz=100") == 7
        assert error_code(d, "$run") == 6
        d.command("$idle")
        assert snapshot(d) == before


def test_gain_saved_survives_a_power_cycle_and_unsaved_does_not(firmware):
    port = ["--port", firmware.port]
    assert main(["set", *port, "kv_y=0.375", "--save"]) == 0
    assert main(["set", *port, "kv_x=0.125"]) == 0  # not saved
    boot = firmware.power_cycle(read_boot=True)
    assert "[MSG:settings loaded from EEPROM]" in boot
    with firmware.device() as d:
        assert d.get("kv_y").value == 0.375
        assert d.get("kv_x").value == KV_DEFAULT[0]


def test_corrupt_and_empty_eeprom_give_defaults_and_a_message(firmware):
    with firmware.device() as d:
        d.set("p_max_kpa", 90)
        d.save()
    firmware.stop()
    img = bytearray(firmware.eeprom.read_bytes())
    img[12] ^= 0xFF  # a payload byte: the CRC no longer matches
    firmware.eeprom.write_bytes(bytes(img))
    boot = firmware.start(read_boot=True)
    assert "[MSG:EEPROM corrupt, defaults]" in boot
    with firmware.device() as d:
        assert d.get("p_max_kpa").value == 100
    firmware.stop()
    firmware.eeprom.write_bytes(b"\xff" * len(img))
    assert "[MSG:EEPROM empty, defaults]" in firmware.start(read_boot=True)
    firmware.stop()
    img[2] = 0  # an older layout version
    firmware.eeprom.write_bytes(bytes(img))
    assert "[MSG:EEPROM old layout, defaults]" in firmware.start(read_boot=True)


def test_paper_trajectory_at_the_full_control_rate_loses_no_knot(tmp_path):
    if not PAPER_REF.exists():
        pytest.skip(f"{PAPER_REF} not built")
    fw = Firmware(tmp_path, speed=SPEED)
    fw.start()
    try:
        ref = tmp_path / "paper.csv"
        with fw.device() as d:
            rate = int(d.get("loop_rate_hz").value)
        subprocess.run([str(PAPER_REF), "--rate", str(rate), "--out", str(ref)], check=True)
        knots = reffile.load(ref)
        assert len(knots) == 20 * rate + 1
        telemetry = []
        ks = np.array([k.q_d for k in knots], dtype=np.float32)

        def nearest_knot(q) -> int:
            return int(np.argmin(np.abs(ks - q).sum(axis=1)))

        def reported_last_knot() -> bool:
            run = [t for t in telemetry if t.state == 2]
            return bool(run) and nearest_knot(run[-1].q_d) == len(knots) - 1

        with fw.device(on_telemetry=lambda seq, t: telemetry.append(t)) as d:
            wait_state(d, "Idle")
            flow = d.stream(knots, start=lambda: d.command("$run"), timeout=5.0)
            st = d.status()
            # a loaded host may stop before the next telemetry frame (every telemetry_div
            # ticks) shows the knot the firmware now holds: wait for it, briefly
            deadline = time.monotonic() + 2.0
            while not reported_last_knot() and time.monotonic() < deadline:
                time.sleep(0.02)
            d.command("$idle")
        assert (flow.gaps, flow.duplicates, flow.overflows, flow.frame_errors) == (0, 0, 0, 0)
        assert flow.next_seq == len(knots) & 0xFFFF
        assert st["state"] == "Run" and st["fault"] == 0  # in control throughout
        underruns = flow.underruns  # ticks the buffer ran dry, as of the FLOW reporting it empty
        print(f"paper trajectory: {len(knots)} knots at {rate} Hz, speed x{fw.speed}: underruns {underruns}")
        # Underruns (ticks that found the buffer empty and held the last knot) measure how well
        # this host kept pace with the wall clock, not the link: reported above, not asserted.
        last = np.degrees(np.float32(knots[-1].q_d))
        assert st["q_d_deg"] == pytest.approx(last, abs=0.06)  # it holds the last knot
        # the desired angles the firmware reported walk through the knots in order
        idx = [nearest_knot(t.q_d) for t in telemetry if t.state == 2]
        assert len(idx) > 100 and all(b >= a for a, b in zip(idx, idx[1:]))
        assert idx[-1] == len(knots) - 1
    finally:
        fw.stop()


def test_stream_log_and_plot_through_the_cli(firmware, tmp_path, capsys):
    if not PAPER_REF.exists():
        pytest.skip(f"{PAPER_REF} not built")
    ref = tmp_path / "paper.csv"
    subprocess.run([str(PAPER_REF), "--rate", "200", "--duration", "2", "--out", str(ref)], check=True)
    with firmware.device() as d:
        wait_state(d, "Idle")
    csv = tmp_path / "run.csv"
    assert main(["stream", "--port", firmware.port, str(ref), "--run", "--quiet", "--log", str(csv)]) == 0
    assert "knots in" in capsys.readouterr().err
    comments, cols = telemetry_csv.read(csv)
    assert any(c.startswith("# $kv_x=") for c in comments)
    assert cols["state"].count("run") >= 80  # 2 s at 200 Hz / telemetry_div 4
    png = tmp_path / "run.png"
    assert main(["plot", str(csv), "--out", str(png)]) == 0
    assert png.stat().st_size > 10000


def garbage_streams(rng):
    knot = p.Knot(0.0, (0.1, 0.2, 0.3)).pack()
    good = p.encode(p.REF, 5, knot)
    bad_crc = bytearray(good)
    bad_crc[20] ^= 0x01
    noise = bytes(b for b in rng.randbytes(20000) if b not in b"!~")  # real-time bytes are not garbage
    yield noise
    yield b"x" * 10240 + b"\n"            # a 10 kB line
    yield b"\0" * 4096                    # NULs
    yield good[:30] + good[:45] + good[:10]  # truncated frames
    yield bytes(bad_crc) * 20             # bad CRCs
    yield bytes(rng.randrange(0x80, 0x100) for _ in range(5000))  # frame-range noise


def test_garbage_leaves_it_responsive_in_control_and_settings_unchanged(firmware):
    rng = random.Random(2026)
    with firmware.device() as d:
        wait_state(d, "Idle")
        before = snapshot(d)
        d.command("$run")
        for junk in garbage_streams(rng):
            for i in range(0, len(junk), 512):
                d.send_raw(junk[i:i + 512])
                time.sleep(0.002)
            d.send_raw(b"\n")
            st = d.status()
            assert st["state"] == "Run" and st["fault"] == 0, st
        time.sleep(0.5)
        d.discard_lines()
        d.command("$idle")
        assert snapshot(d) == before


def test_reconnects_after_the_board_resets(firmware):
    with firmware.device(reconnect_s=10.0) as d:
        d.set("kv_x", 0.3)  # not saved
        firmware.power_cycle()  # the port goes away and comes back, as a board's USB does
        assert d.get("kv_x").value == KV_DEFAULT[0]  # the command reconnected; the firmware has its defaults
        assert d.info["protocol"] == "1"
