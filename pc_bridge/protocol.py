"""The exo-digit serial link, PC side: CRC-16, frames and their payloads (docs/protocol.md).

Mirrors firmware/link/{crc16,frame,messages}.c; tests/vectors/ holds what both must agree on.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field

PROTOCOL_VERSION = 1

SOF = 0xC0
MAX_PAYLOAD = 64
HEADER_SIZE = 4
RAW_OVERHEAD = 6

REF = 0x01
REF_RESET = 0x02
TELEMETRY = 0x11
FLOW = 0x12

STATE_NAMES = {0: "boot", 1: "idle", 2: "run", 3: "fault"}


def crc16(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final XOR."""
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def wire_size(payload_len: int) -> int:
    return 1 + (8 * (payload_len + RAW_OVERHEAD) + 5) // 6


def encode(ftype: int, seq: int, payload: bytes = b"") -> bytes:
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload of {len(payload)} bytes exceeds {MAX_PAYLOAD}")
    raw = bytes([ftype & 0xFF]) + struct.pack("<HB", seq & 0xFFFF, len(payload)) + payload
    raw += struct.pack("<H", crc16(raw))
    return bytes([SOF]) + pack6(raw)


def pack6(raw: bytes) -> bytes:
    """Raw bytes six bits per wire byte (0x80 | bits), MSB first, the last one zero-padded."""
    nbits = 8 * len(raw)
    nchars = (nbits + 5) // 6
    bits = int.from_bytes(raw, "big") << (6 * nchars - nbits)
    return bytes(0x80 | ((bits >> (6 * (nchars - 1 - i))) & 0x3F) for i in range(nchars))


@dataclass
class Frame:
    type: int
    seq: int
    payload: bytes


@dataclass
class DecoderCounters:
    ok: int = 0
    crc: int = 0
    length: int = 0
    truncated: int = 0
    stray: int = 0
    bad_byte: int = 0


@dataclass
class Decoder:
    """Incremental decoder. feed() returns the frames completed and the console text seen."""

    count: DecoderCounters = field(default_factory=DecoderCounters)
    _active: bool = False
    _raw: bytearray = field(default_factory=bytearray)
    _acc: int = 0
    _nbits: int = 0

    def _restart(self, active: bool) -> None:
        self._active = active
        self._raw = bytearray()
        self._acc = 0
        self._nbits = 0

    def push(self, byte: int) -> str | Frame | None:
        """One byte: a Frame when one completes, an error name, or None."""
        if byte < 0x80:
            return None
        if byte == SOF:
            was = self._active
            self._restart(True)
            if was:
                self.count.truncated += 1
                return "truncated"
            return None
        if byte > 0xBF:
            was = self._active
            self._restart(False)
            self.count.bad_byte += 1
            return "bad_byte" if was else None
        if not self._active:
            self.count.stray += 1
            return "stray"
        self._acc = (self._acc << 6) | (byte & 0x3F)
        self._nbits += 6
        if self._nbits < 8:
            return None
        self._nbits -= 8
        self._raw.append(self._acc >> self._nbits)
        self._acc &= (1 << self._nbits) - 1
        raw = self._raw
        if len(raw) >= HEADER_SIZE and raw[3] > MAX_PAYLOAD:
            self._restart(False)
            self.count.length += 1
            return "length"
        if len(raw) < HEADER_SIZE or len(raw) < RAW_OVERHEAD + raw[3]:
            return None
        padding_clear = self._acc == 0  # the encoder pads with zeros: catch flips there too
        self._restart(False)
        body, got = bytes(raw[:-2]), raw[-2] | (raw[-1] << 8)
        if not padding_clear or crc16(body) != got:
            self.count.crc += 1
            return "crc"
        self.count.ok += 1
        return Frame(body[0], body[1] | (body[2] << 8), body[4:])

    def feed(self, data: bytes) -> tuple[list[Frame], bytes]:
        frames, text = [], bytearray()
        for b in data:
            if b < 0x80:
                text.append(b)
                continue
            r = self.push(b)
            if isinstance(r, Frame):
                frames.append(r)
        return frames, bytes(text)


# ---- payloads ------------------------------------------------------------------------------

_REF = struct.Struct("<13f")
_TELEMETRY = struct.Struct("<IBB9f6HHHH")
_FLOW = struct.Struct("<7H")


@dataclass
class Knot:
    t_s: float
    q_d: tuple[float, float, float]
    qd_d: tuple[float, float, float] = (0.0, 0.0, 0.0)
    qdd_d: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tau_ff: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def pack(self) -> bytes:
        values = [self.t_s, *self.q_d, *self.qd_d, *self.qdd_d, *self.tau_ff]
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"knot at t={self.t_s} has a non-finite value")
        return _REF.pack(*values)

    @classmethod
    def unpack(cls, payload: bytes) -> "Knot":
        v = _REF.unpack(payload)
        return cls(v[0], v[1:4], v[4:7], v[7:10], v[10:13])


@dataclass
class Telemetry:
    t_us: int
    state: int
    fault: int
    q: tuple[float, float, float]
    q_d: tuple[float, float, float]
    p_pa: tuple[float, float, float]
    duty: tuple[int, ...]
    loop_us: int
    ref_free: int
    ref_gaps: int

    SIZE = _TELEMETRY.size

    @classmethod
    def unpack(cls, payload: bytes) -> "Telemetry":
        v = _TELEMETRY.unpack(payload)
        return cls(v[0], v[1], v[2], v[3:6], v[6:9], v[9:12], v[12:18], v[18], v[19], v[20])

    def pack(self) -> bytes:
        return _TELEMETRY.pack(self.t_us, self.state, self.fault, *self.q, *self.q_d, *self.p_pa,
                               *self.duty, self.loop_us, self.ref_free, self.ref_gaps)


@dataclass
class Flow:
    free_slots: int
    next_seq: int
    gaps: int
    duplicates: int
    overflows: int
    frame_errors: int
    underruns: int = 0

    SIZE = _FLOW.size

    @classmethod
    def unpack(cls, payload: bytes) -> "Flow":
        return cls(*_FLOW.unpack(payload))

    def pack(self) -> bytes:
        return _FLOW.pack(self.free_slots, self.next_seq, self.gaps, self.duplicates,
                          self.overflows, self.frame_errors, self.underruns)


def parse_payload(frame: Frame):
    """The payload object of a known frame type of the right size, else None."""
    kinds = {REF: (Knot, _REF.size), TELEMETRY: (Telemetry, _TELEMETRY.size), FLOW: (Flow, _FLOW.size)}
    kind = kinds.get(frame.type)
    if kind is None or len(frame.payload) != kind[1]:
        return None
    return kind[0].unpack(frame.payload)
