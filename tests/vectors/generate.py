#!/usr/bin/env python3
"""Writes the link's shared test vectors (tests/vectors/*.txt) from pc_bridge.protocol.

The files are checked in: the C tests (tests/firmware/link/) and pytest (tests/link/) both
check them, so the firmware and pc_bridge cannot drift apart unnoticed. Rerun after a protocol
change:  .venv/bin/python tests/vectors/generate.py
Anchors that do not come from this code: the CRC-16/CCITT-FALSE check value 0x29B1 of
"123456789" (the catalogue value), and the hand-worked frame in frames.txt's header.
"""
from pathlib import Path

from pc_bridge import protocol as p

HERE = Path(__file__).resolve().parent


def hx(b: bytes) -> str:
    return b.hex() if b else "-"


def crc_vectors() -> list[str]:
    data = [b"123456789", b"", b"\x00", b"\xff", bytes(range(256)), b"exo-digit", b"\x00" * 64]
    return [f"{hx(d)} {p.crc16(d):04x}" for d in data]


FRAMES = [
    (0x01, 5, b"hello"),
    (0x02, 0, b""),
    (0x11, 65535, bytes(range(60))),
    (0x12, 258, bytes([0xFF] * 14)),
    (0x7F, 1, bytes(range(64))),
    (0x00, 0, b"\xc0\x80\xbf\xff"),
]


def frame_vectors() -> list[str]:
    return [f"{t:02x} {s} {hx(pl)} {p.encode(t, s, pl).hex()}" for t, s, pl in FRAMES]


def events(stream: bytes) -> tuple[str, str]:
    d = p.Decoder()
    out = []
    for b in stream:
        r = d.push(b)
        if isinstance(r, p.Frame):
            out.append(f"ok:{r.type:02x}:{r.seq}:{hx(r.payload)}")
        elif r is not None:
            out.append(r)
    text = bytes(b for b in stream if b < 0x80)
    return ",".join(out) or "-", hx(text)


def decode_vectors() -> list[str]:
    a = p.encode(0x01, 7, b"\x01\x02\x03")
    b = p.encode(0x12, 9, bytes(14))
    bad_crc = bytearray(a)
    bad_crc[-1] ^= 0x01
    # a header announcing 65 payload bytes (one more than allowed)
    too_long = bytes([p.SOF]) + p.pack6(bytes([0x01, 1, 0, 65]))
    streams = [
        a,
        a + b,
        b"ok\r\n" + a + b"$$\n",
        a[:10] + b"!" + a[10:],              # a real-time byte in the middle of a frame
        a[:8] + b,                          # truncated by the next start byte
        bytes(bad_crc) + b,
        b"\x85\x90" + a,                    # stray data bytes before a frame
        a[:5] + b"\xff" + b,                # a never-sent byte kills the frame in progress
        too_long + a,
        a[:-1],                             # incomplete: nothing yet
    ]
    return [" ".join((s.hex(),) + events(s)) for s in streams]


def message_vectors() -> list[str]:
    knot = p.Knot(1.5, (0.25, 0.5, -0.75), (1.0, -2.0, 4.0), (0.125, 8.0, -16.0), (0.001953125, -0.0625, 3.0))
    tel = p.Telemetry(123456789, 2, 7, (0.5, 1.0, 1.5), (0.25, 0.75, 1.25), (1000.0, 25000.5, 150000.0),
                      (0, 10000, 5000, 1, 2, 3), 850, 60, 3)
    flow = p.Flow(64, 65535, 1, 2, 3, 4, 5)
    return [
        "ref " + " ".join(repr(v) for v in (knot.t_s, *knot.q_d, *knot.qd_d, *knot.qdd_d, *knot.tau_ff)) + " " + knot.pack().hex(),
        "telemetry " + " ".join(str(v) for v in (tel.t_us, tel.state, tel.fault, *tel.q, *tel.q_d, *tel.p_pa,
                                               *tel.duty, tel.loop_us, tel.ref_free, tel.ref_gaps)) + " " + tel.pack().hex(),
        "flow " + " ".join(str(v) for v in (flow.free_slots, flow.next_seq, flow.gaps, flow.duplicates,
                                          flow.overflows, flow.frame_errors, flow.underruns)) + " " + flow.pack().hex(),
    ]


HEADERS = {
    "crc16.txt": "# CRC-16/CCITT-FALSE: <data hex | -> <crc hex>",
    "frames.txt": "# frame encoding: <type hex> <seq> <payload hex | -> <wire hex>\n"
                  "# by hand, first line: raw 01 05 00 05 68 65 6c 6c 6f + CRC, six bits per byte from 0x80, after SOF c0",
    "decode.txt": "# decoder: <stream hex> <events | -> <console text hex | ->\n"
                  "# events: ok:<type>:<seq>:<payload>, crc, length, truncated, stray, bad_byte",
    "messages.txt": "# payloads: <kind> <fields...> <payload hex>  (ref: t q_d qd_d qdd_d tau_ff;"
                    " telemetry: t_us state fault q q_d p_pa duty[6] loop_us ref_free ref_gaps;"
                    " flow: free next_seq gaps duplicates overflows frame_errors underruns)",
}


def main() -> None:
    bodies = {"crc16.txt": crc_vectors(), "frames.txt": frame_vectors(),
              "decode.txt": decode_vectors(), "messages.txt": message_vectors()}
    for name, lines in bodies.items():
        (HERE / name).write_text(HEADERS[name] + "\n" + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
