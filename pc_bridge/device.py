"""One exo-digit on a serial port (a board's /dev/ttyACM0 or the simulator's pseudo-terminal).

The reader thread sorts every received byte (docs/protocol.md): bit 7 set goes to the frame
decoder (telemetry, flow control), the rest is console text, split into lines. Commands are
sent one at a time and wait for their `ok` / `error:<code> <text>` (grbl's send-response).
"""
from __future__ import annotations

import errno
import os
import queue
import re
import threading
import time
from dataclasses import dataclass
from typing import Callable, Iterable

import serial

from pc_bridge import protocol as proto
from pc_bridge.params import Params

BANNER = "exo-digit "
STATUS_RE = re.compile(r"^<(?P<body>[^>]*)>$")


class LinkError(Exception):
    """A problem with the link, worded for the user."""


class PortMissing(LinkError):
    pass


class PortBusy(LinkError):
    pass


class NoAnswer(LinkError):
    pass


class Incompatible(LinkError):
    pass


class DeviceError(LinkError):
    def __init__(self, code: int, text: str, line: str):
        super().__init__(f"'{line}': error:{code} {text}")
        self.code = code
        self.text = text


@dataclass
class Setting:
    name: str
    value: float
    unit: str
    lo: float
    hi: float
    default: float
    help: str


SETTING_RE = re.compile(
    r"^\$(?P<name>[a-z0-9_]+)=(?P<value>\S+)(?: (?P<unit>[^\[\s]+))? \[(?P<lo>\S+)\.\.(?P<hi>\S+)\] "
    r"\(default (?P<default>\S+)\) (?P<help>.*)$")


def parse_setting(line: str) -> Setting | None:
    m = SETTING_RE.match(line)
    if not m:
        return None
    return Setting(m["name"], float(m["value"]), m["unit"] or "", float(m["lo"]), float(m["hi"]),
                   float(m["default"]), m["help"])


def parse_status(line: str) -> dict | None:
    """'<Idle|t:1.5|q_deg:1,2,3|...>' -> {'state': 'Idle', 't': 1.5, 'q_deg': [1, 2, 3], ...}."""
    m = STATUS_RE.match(line)
    if not m:
        return None
    fields = m["body"].split("|")
    out: dict = {"state": fields[0]}
    for f in fields[1:]:
        key, _, val = f.partition(":")
        nums = [float(v) for v in val.split(",")]
        out[key] = nums if len(nums) > 1 else nums[0]
    return out


def open_port(port: str, baud: int) -> serial.Serial:
    try:
        return serial.Serial(port, baud, timeout=0.02, write_timeout=2.0, exclusive=True)
    except serial.SerialException as err:
        cause = err.__cause__ or err.__context__
        no = getattr(cause, "errno", None) if cause else getattr(err, "errno", None)
        text = str(err)
        if no == errno.ENOENT or "No such file" in text or "could not open port" in text and "No such" in text:
            raise PortMissing(f"no serial port {port} (is the board plugged in / the simulator running?)") from None
        if no in (errno.EBUSY, errno.EAGAIN, errno.EWOULDBLOCK) or "lock" in text.lower() or "busy" in text.lower():
            raise PortBusy(f"serial port {port} is busy: another program has it open") from None
        if no == errno.EACCES:
            raise LinkError(f"no permission to open {port} (add yourself to the dialout group)") from None
        raise LinkError(f"cannot open {port}: {text}") from None


def default_baud() -> int:
    """$EXO_BAUD, else the firmware's default: the parameter file's loop.baud."""
    env = os.environ.get("EXO_BAUD")
    if env:
        try:
            return int(env)
        except ValueError:
            raise LinkError(f"EXO_BAUD={env!r} is not a baud rate") from None
    return int(Params.load().get("loop.baud"))


class Device:
    """A connected exo-digit. Use as a context manager; every method is thread-safe."""

    def __init__(self, port: str, baud: int | None = None, timeout: float = 2.0,
                 reconnect_s: float = 10.0, boot_s: float = 2.5, on_text: Callable[[str], None] | None = None,
                 on_telemetry: Callable[[int, proto.Telemetry], None] | None = None):
        self.port_name = port
        self.baud = baud or default_baud()
        self.timeout = timeout
        self.reconnect_s = reconnect_s
        self.boot_s = boot_s
        self.on_text = on_text
        self.on_telemetry = on_telemetry
        self.info: dict[str, str] = {}
        self.resets = 0
        self.flow: proto.Flow | None = None
        self.telemetry_lost = 0
        self._lines: queue.Queue[str] = queue.Queue()
        self._flow_cv = threading.Condition()
        self._cmd_lock = threading.Lock()
        self._stop = threading.Event()
        self._port_lost = threading.Event()
        self._ser: serial.Serial | None = None
        self._reader: threading.Thread | None = None
        self._last_tel_seq: int | None = None
        self._stream: _Stream | None = None

    # ---- connection ---------------------------------------------------------------------
    def __enter__(self) -> "Device":
        self.connect()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def connect(self) -> None:
        self._ser = open_port(self.port_name, self.baud)
        self._stop.clear()
        self._port_lost.clear()
        self._reader = threading.Thread(target=self._read_loop, name="exo-reader", daemon=True)
        self._reader.start()
        self._handshake()

    def close(self) -> None:
        self._stop.set()
        if self._reader:
            self._reader.join(timeout=1.0)
        if self._ser:
            try:
                self._ser.close()
            except OSError:
                pass
        self._ser = None

    def _handshake(self) -> None:
        # Opening a MEGA 2560's USB port resets the board (DTR): its bootloader runs for a moment
        # before the firmware answers, so ask again until boot_s has passed.
        deadline = time.monotonic() + self.timeout + self.boot_s
        while True:
            self._write(b"\n")  # ends whatever half line the device holds
            time.sleep(0.05)
            self._drain_lines()
            try:
                lines = self._command_once("$info", min(self.timeout, max(0.1, deadline - time.monotonic())))
                break
            except NoAnswer:
                if time.monotonic() < deadline and not self._port_lost.is_set():
                    continue
                raise NoAnswer(f"no answer from {self.port_name} at {self.baud} baud: not an exo-digit, "
                               "wrong baud rate, or the firmware is not running") from None
            except DeviceError as err:
                raise Incompatible(f"{self.port_name}: the device does not know $info ({err}): "
                                   "not an exo-digit firmware") from None
        info = {}
        for ln in lines:
            m = re.match(r"^\[(\w+):(.*)\]$", ln)
            if m:
                info[m[1]] = m[2]
        m = re.match(r"^(\S+) link (\d+)$", info.get("VER", ""))
        if not m:
            raise Incompatible(f"{self.port_name}: unexpected $info reply {lines!r}")
        if int(m[2]) != proto.PROTOCOL_VERSION:
            raise Incompatible(f"{self.port_name}: firmware {m[1]} speaks link protocol {m[2]}, "
                               f"this pc_bridge speaks {proto.PROTOCOL_VERSION}: update one of them")
        info["version"], info["protocol"] = m[1], m[2]
        self.info = info

    def reconnect(self) -> None:
        """Reopens the port (a board reset re-enumerates USB) and redoes the handshake."""
        self.close()
        deadline = time.monotonic() + self.reconnect_s
        while True:
            try:
                self.connect()
                return
            except (PortMissing, PortBusy, NoAnswer, LinkError):
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.3)

    # ---- the reader thread ------------------------------------------------------------------
    def _read_loop(self) -> None:
        dec = proto.Decoder()
        text = bytearray()
        while not self._stop.is_set():
            try:
                # at least one byte (or the timeout), then all that is waiting: no latency
                data = self._ser.read(1)
                if data and self._ser.in_waiting:
                    data += self._ser.read(self._ser.in_waiting)
            except (serial.SerialException, OSError, TypeError, AttributeError):
                self._port_lost.set()
                return
            if not data:
                continue
            frames, txt = dec.feed(data)
            for fr in frames:
                self._frame(fr)
            text += txt
            while b"\n" in text:
                raw, _, rest = bytes(text).partition(b"\n")
                text = bytearray(rest)
                line = raw.decode("ascii", "replace").strip("\r")
                self._line(line)

    def _frame(self, fr: proto.Frame) -> None:
        msg = proto.parse_payload(fr)
        if isinstance(msg, proto.Flow):
            self._pump(msg)
            with self._flow_cv:
                self.flow = msg
                self._flow_cv.notify_all()
        elif isinstance(msg, proto.Telemetry):
            if self._last_tel_seq is not None:
                self.telemetry_lost += (fr.seq - self._last_tel_seq - 1) & 0xFFFF
            self._last_tel_seq = fr.seq
            if self.on_telemetry:
                self.on_telemetry(fr.seq, msg)

    def _line(self, line: str) -> None:
        if line.startswith(BANNER):
            self.resets += 1
        if line.startswith(BANNER) or line.startswith("[MSG:"):
            if self.on_text:
                self.on_text(line)
            return
        if line:
            self._lines.put(line)

    def _drain_lines(self) -> list[str]:
        out = []
        while True:
            try:
                out.append(self._lines.get_nowait())
            except queue.Empty:
                return out

    def _write(self, data: bytes) -> None:
        if self._ser is None or self._port_lost.is_set():
            raise LinkError(f"{self.port_name}: the port went away (board reset or unplugged)")
        try:
            self._ser.write(data)
        except (serial.SerialException, OSError) as err:
            self._port_lost.set()
            raise LinkError(f"{self.port_name}: write failed: {err}") from None

    # ---- console ------------------------------------------------------------------------
    def _command_once(self, line: str, timeout: float) -> list[str]:
        self._write(line.encode("ascii") + b"\n")
        deadline = time.monotonic() + timeout
        got: list[str] = []
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or self._port_lost.is_set():
                raise NoAnswer(f"{self.port_name}: no reply to '{line}' within {timeout:.1f} s")
            try:
                ln = self._lines.get(timeout=min(left, 0.1))
            except queue.Empty:
                continue
            if ln == "ok":
                return got
            m = re.match(r"^error:(\d+) ?(.*)$", ln)
            if m:
                raise DeviceError(int(m[1]), m[2], line)
            if STATUS_RE.match(ln):
                continue  # a '?' report that crossed this command
            got.append(ln)

    def command(self, line: str, timeout: float | None = None) -> list[str]:
        """Sends one console line; returns the lines before its `ok`. Reconnects once if the
        port went away (board reset)."""
        if any(ord(c) >= 0x80 or c in "\r\n" for c in line) or len(line) > 80:
            raise LinkError(f"not a console line: {line!r}")
        with self._cmd_lock:
            if self._port_lost.is_set():
                self.reconnect()
            try:
                return self._command_once(line, timeout or self.timeout)
            except (LinkError, NoAnswer):
                # The reader thread may notice a reset only when this command's write or wait
                # hits the closed port: that is the same board reset, so reconnect once here.
                if not self._port_lost.is_set():
                    raise
            self.reconnect()
            return self._command_once(line, timeout or self.timeout)

    def send_raw(self, data: bytes) -> None:
        """Bytes as they are, bypassing the console's checks (diagnostics, garbage tests)."""
        self._write(data)

    def next_line(self, timeout: float) -> str:
        """The next console line the device sent that no command took (replies to send_raw)."""
        try:
            return self._lines.get(timeout=timeout)
        except queue.Empty:
            raise NoAnswer(f"{self.port_name}: no line within {timeout:.1f} s") from None

    def discard_lines(self) -> None:
        self._drain_lines()

    def realtime(self, byte: str) -> None:
        if byte not in "!~?":
            raise LinkError(f"not a real-time byte: {byte!r}")
        self._write(byte.encode())

    def status(self) -> dict:
        with self._cmd_lock:
            self._drain_lines()
            self._write(b"?")
            deadline = time.monotonic() + self.timeout
            while time.monotonic() < deadline:
                try:
                    ln = self._lines.get(timeout=0.1)
                except queue.Empty:
                    continue
                st = parse_status(ln)
                if st is not None:
                    return st
        raise NoAnswer(f"{self.port_name}: no status report within {self.timeout:.1f} s")

    def settings(self) -> list[Setting]:
        out = []
        for ln in self.command("$$", timeout=max(self.timeout, 5.0)):
            s = parse_setting(ln)
            if s:
                out.append(s)
        return out

    def get(self, name: str) -> Setting:
        lines = self.command(f"${name}")
        s = parse_setting(lines[0]) if lines else None
        if s is None:
            raise LinkError(f"unexpected reply to ${name}: {lines!r}")
        return s

    def set(self, name: str, value: float | str) -> None:
        self.command(f"${name}={value}")

    @property
    def ref_capacity(self) -> int:
        return int(self.info.get("REFBUF", "0"))

    def save(self) -> None:
        self.command("$save", timeout=max(self.timeout, 10.0))

    # ---- reference stream ---------------------------------------------------------------
    def _wait_flow(self, pred: Callable[[proto.Flow], bool], timeout: float) -> proto.Flow:
        with self._flow_cv:
            ok = self._flow_cv.wait_for(lambda: self.flow is not None and pred(self.flow), timeout)
            if not ok:
                raise NoAnswer(f"{self.port_name}: no flow-control report within {timeout:.1f} s")
            return self.flow

    def stream(self, knots: Iterable[proto.Knot], progress: Callable[[int, int], None] | None = None,
               start: Callable[[], None] | None = None, timeout: float = 5.0,
               drain: bool = True) -> proto.Flow:
        """Sends every knot under the device's credit (docs/protocol.md, "Reference flow
        control"); `start` runs once the buffer has its first knots (e.g. `$run`). Returns the
        last FLOW once the device has taken them all and, with `drain`, used them all.
        The reader thread sends the next knots the moment a FLOW arrives (no thread hand-off)."""
        st = _Stream([proto.encode(proto.REF, i & 0xFFFF, k.pack()) for i, k in enumerate(knots)])
        with self._flow_cv:
            self.flow = None
        self._write(proto.encode(proto.REF_RESET, 0))
        flow = self._wait_flow(lambda f: f.next_seq == 0, timeout)
        self._stream = st
        try:
            self._pump(flow)
            if start is not None:
                start()
            n = len(st.frames)
            while True:
                taken = st.sent - ((st.sent - flow.next_seq) & 0xFFFF)
                if progress:
                    progress(taken, n)
                if taken == n and (not drain or flow.free_slots >= self.ref_capacity):
                    return flow
                seen = flow
                try:
                    flow = self._wait_flow(lambda f: f is not seen, timeout)
                except NoAnswer:
                    raise NoAnswer(f"{self.port_name}: the device took no knot for {timeout:.1f} s "
                                   f"({taken} of {n} taken): is it running?") from None
                if st.error:
                    raise st.error
        finally:
            self._stream = None

    def _pump(self, flow: proto.Flow) -> None:
        """Sends what the credit of `flow` allows (the reader thread, or stream() at start)."""
        st = self._stream
        if st is None:
            return
        with st.lock:
            in_flight = (st.sent - flow.next_seq) & 0xFFFF  # sent, not yet taken
            end = min(len(st.frames), st.sent + max(0, flow.free_slots - in_flight))
            if end > st.sent:
                try:
                    self._write(b"".join(st.frames[st.sent:end]))
                except LinkError as err:
                    st.error = err
                    return
                st.sent = end


class _Stream:
    def __init__(self, frames: list[bytes]):
        self.frames = frames
        self.sent = 0
        self.lock = threading.Lock()
        self.error: LinkError | None = None
