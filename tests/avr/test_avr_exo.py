"""avr_exo, the AVR image on the world's lock-step socket, against a small world of this test.

The world serves one register-file device at 0x68 (the harness test program's sensor), reads
the valve duties and UART bytes of every TICK, and ends the run after a number of ticks.
"""
import json
import os
import socket
import struct
import subprocess
import threading

import pytest

from conftest import BUILD

AVR_EXO = BUILD / "host" / "avr_exo"
HARNESS_ELF = BUILD / "tests" / "avr" / "harness_fw.elf"
HARNESS_MAP = BUILD.parent / "tests" / "avr" / "fw" / "harness_fw.map"

MSG_HELLO, MSG_TICK, MSG_WORLD = 1, 2, 3
KIND_REGFILE, CHANNEL_DIRECT = 2, 0xFF
TICKS = 120  # 0.6 s at 200 Hz
IRQ_FROM_TICK = 100  # before the program's switch to its interrupt-driven read

pytestmark = pytest.mark.skipif(
    not (AVR_EXO.exists() and HARNESS_ELF.exists()), reason="AVR harness not built (make host)")


def recv_exact(conn, n):
    buf = b""
    while len(buf) < n:
        chunk = conn.recv(n - len(buf))
        if not chunk:
            raise ConnectionError("firmware side closed")
        buf += chunk
    return buf


def recv_msg(conn):
    length, kind = struct.unpack("<IB", recv_exact(conn, 5))
    return kind, recv_exact(conn, length)


def world_msg(now_us, quit_run):
    image = bytes((3 * r + 1) & 0xFF for r in range(128))
    dev = struct.pack("<BBBBH", KIND_REGFILE, 0x68, CHANNEL_DIRECT, 0, len(image)) + image
    payload = struct.pack("<QHBBH", now_us, 1, 1 if quit_run else 0, 0, 0) + bytes([1]) + dev
    return struct.pack("<IB", len(payload), MSG_WORLD) + payload


def parse_tick(payload):
    duty = struct.unpack_from("<6H", payload, 0)
    freq, _rx_cap, n_tx = struct.unpack_from("<3H", payload, 12)
    tx = payload[18:18 + n_tx]
    n_writes = struct.unpack_from("<H", payload, 18 + n_tx)[0]
    writes, at = [], 20 + n_tx
    for _ in range(n_writes):
        dev, at_us, length = struct.unpack_from("<BHB", payload, at)
        writes.append((dev, at_us, payload[at + 4:at + 4 + length]))
        at += 4 + length
    _transactions, rate = struct.unpack_from("<IH", payload, at)
    assert rate == 200
    return duty, freq, tx, writes


def serve(server, ticks_seen):
    conn, _ = server.accept()
    with conn:
        kind, _hello = recv_msg(conn)
        assert kind == MSG_HELLO
        conn.sendall(world_msg(0, False))
        for k in range(1, TICKS + 1):
            kind, payload = recv_msg(conn)
            assert kind == MSG_TICK
            ticks_seen.append(parse_tick(payload))
            conn.sendall(world_msg(k * 5000, k == TICKS))


def test_avr_exo_runs_the_image_in_lock_step(tmp_path):
    path = str(tmp_path / "world.sock")
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(path)
    server.listen(1)
    ticks = []
    world = threading.Thread(target=serve, args=(server, ticks), daemon=True)
    world.start()
    cycles_json = tmp_path / "cycles.json"
    env = dict(os.environ, EXO_SIM_SOCKET=path, EXO_AVR_ELF=str(HARNESS_ELF),
               EXO_AVR_MAP=str(HARNESS_MAP), EXO_AVR_WARMUP_S="0.1",
               EXO_AVR_CYCLES_JSON=str(cycles_json))
    run = subprocess.run([str(AVR_EXO), str(HARNESS_ELF), "--map", str(HARNESS_MAP),
                          "--warmup", "0.1", "--cycles-json", str(cycles_json)],
                         env=env, capture_output=True, text=True, timeout=60)
    world.join(timeout=5)
    server.close()
    assert run.returncode == 0, run.stderr
    assert len(ticks) == TICKS
    # one exchange per control step of the binary (200 Hz); the pins give the duties
    duty, freq, _, _ = ticks[-1]
    assert duty[:4] == pytest.approx((5000, 7500, 10000, 5000), abs=2)
    assert duty[4:] == (0, 0)
    assert freq == 50
    # the sensor answered from the world's image: 3 * reg + 1 from ACCEL_XOUT_H (0x3B)
    uart = b"".join(t[2] for t in ticks).decode("ascii", "replace")
    assert "T0020b2b5b8bbbec1\n" in uart
    # each register read's pointer write goes back to the world once, timed inside its tick
    writes = [w for t in ticks[10:] for w in t[3]]
    assert writes and all(w[0] == 0 and w[2] == b"\x3b" for w in writes)
    assert all(0 <= w[1] < 5000 for w in writes)
    per_tick = [len(t[3]) for t in ticks[10:IRQ_FROM_TICK]]
    assert set(per_tick) == {1}
    budget = json.loads(cycles_json.read_text())
    assert budget["rate_hz"] == pytest.approx(200.0, rel=0.01)
    assert set(budget["cycles_per_step"]) >= {"sensor_io", "fusion", "control", "valves",
                                              "serial", "idle"}
    assert 0.0 < budget["idle_fraction"] < 1.0
    assert budget["peak_stack_bytes"] > 300  # the program's deep frame
