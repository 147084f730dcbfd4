"""`exo` / `python -m pc_bridge`: the command-line front end of the PC bridge.

The same on a board (--port /dev/ttyACM0) and on the simulator (--port the pty it prints);
$EXO_PORT sets the default port. docs/protocol.md describes what goes over the line.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

from pc_bridge import protocol as proto
from pc_bridge import reffile, telemetry_csv
from pc_bridge.device import Device, LinkError
from pc_bridge.params import ParamError, Params

DEFAULT_PORT = "/dev/ttyACM0"


def cmd_params(args: argparse.Namespace) -> int:
    params = Params.load(args.file)
    print(f"# {params.origin} (hash {params.hash})")
    for name in params.names():
        print(f"{name} = {params.get(name)}")
    return 0


def open_device(args, **kw) -> Device:
    return Device(args.port, args.baud, timeout=args.timeout, **kw)


def cmd_status(args) -> int:
    with open_device(args) as d:
        st = d.status()
        for k, v in st.items():
            print(f"{k:8} {','.join(f'{x:g}' for x in v) if isinstance(v, list) else v}")
        print(f"{'firmware':8} {d.info.get('VER')} params {d.info.get('PARAMS')}")
    return 0


def cmd_get(args) -> int:
    with open_device(args) as d:
        settings = [d.get(n.lstrip("$")) for n in args.names] if args.names else d.settings()
        for s in settings:
            print(f"{s.name}={s.value:g}" if args.names else
                  f"{s.name}={s.value:g} {s.unit}\t[{s.lo:g}..{s.hi:g}] default {s.default:g}: {s.help}")
    return 0


def cmd_set(args) -> int:
    with open_device(args) as d:
        for a in args.assignments:
            name, eq, value = a.lstrip("$").partition("=")
            if not eq:
                raise LinkError(f"'{a}' is not name=value")
            d.set(name, value)
        if args.save:
            d.save()
    return 0


def cmd_save(args) -> int:
    with open_device(args) as d:
        d.save()
    return 0


class TelemetryOn:
    """Turns telemetry on for the duration of a command (not saved), as it was afterwards."""

    def __init__(self, dev: Device, div: int | None):
        self.dev, self.div, self.old = dev, div, None

    def __enter__(self):
        self.old = int(self.dev.get("telemetry_div").value)
        want = self.div if self.div is not None else (self.old or 1)
        if want != self.old:
            self.dev.set("telemetry_div", want)
        return self

    def __exit__(self, *exc):
        try:
            if self.old is not None and self.dev.get("telemetry_div").value != self.old:
                self.dev.set("telemetry_div", self.old)
        except LinkError:
            pass


class CsvLog:
    """Telemetry rows to a CSV file while a command runs (the reader thread adds them)."""

    def __init__(self, path: str):
        self.path = path
        self.file = open(path, "w", newline="") if path != "-" else sys.stdout
        self.lock = threading.Lock()
        self.writer: telemetry_csv.Writer | None = None
        self.rows = 0

    def on_telemetry(self, seq, t) -> None:
        with self.lock:
            if self.writer:
                self.writer.add(seq, t)

    def start(self, dev: Device) -> None:
        settings = dev.settings()
        with self.lock:
            self.writer = telemetry_csv.Writer(self.file, dev.info, settings)

    def close(self, dev: Device) -> None:
        with self.lock:
            self.rows = self.writer.rows if self.writer else 0
            self.writer = None
        if self.file is not sys.stdout:
            self.file.close()
        print(f"exo: {self.rows} telemetry rows to {self.path}, {dev.telemetry_lost} frames lost on the way",
              file=sys.stderr)


def cmd_log(args) -> int:
    log = CsvLog(args.out)
    with open_device(args, on_telemetry=log.on_telemetry) as d:
        log.start(d)
        with TelemetryOn(d, args.div):
            t_end = time.monotonic() + args.duration
            try:
                while time.monotonic() < t_end:
                    time.sleep(0.05)
            except KeyboardInterrupt:
                pass
        log.close(d)
    return 0


def format_table(t: proto.Telemetry) -> str:
    deg = telemetry_csv.RAD_TO_DEG
    lines = [f"t {t.t_us * 1e-6:10.3f} s   state {proto.STATE_NAMES.get(t.state, t.state):5}   "
             f"fault {t.fault}   loop {t.loop_us} us   ref free {t.ref_free} gaps {t.ref_gaps}",
             f"{'':8}{'MCP':>10}{'PIP':>10}{'DIP':>10}"]
    rows = [("q deg", [v * deg for v in t.q]), ("q_d deg", [v * deg for v in t.q_d]),
            ("p kPa", [v * 1e-3 for v in t.p_pa]), ("in %", [d / 100 for d in t.duty[:3]]),
            ("ex %", [d / 100 for d in t.duty[3:]])]
    for name, vals in rows:
        lines.append(f"{name:8}" + "".join(f"{v:10.2f}" for v in vals))
    return "\n".join(lines)


def cmd_monitor(args) -> int:
    latest: list = [None]
    with open_device(args, on_telemetry=lambda seq, t: latest.__setitem__(0, t)) as d:
        with TelemetryOn(d, args.div):
            t_end = time.monotonic() + args.duration if args.duration else None
            shown = 0
            try:
                while t_end is None or time.monotonic() < t_end:
                    time.sleep(0.2)
                    if latest[0] is None:
                        continue
                    text = format_table(latest[0])
                    if sys.stdout.isatty():
                        sys.stdout.write("\033[H\033[J")
                    print(text, flush=True)
                    shown += 1
            except KeyboardInterrupt:
                pass
    if not shown:
        print("exo monitor: no telemetry arrived", file=sys.stderr)
        return 1
    return 0


class ProgressBar:
    """A one-line bar on stderr, redrawn when it changes by a percent, closed once at the end."""

    def __init__(self, width: int = 40):
        self.width = width
        self.shown = -1

    def __call__(self, done: int, total: int) -> None:
        pct = 100 * done // total if total else 100
        if pct == self.shown:
            return
        self.shown = pct
        bar = "#" * (pct * self.width // 100)
        sys.stderr.write(f"\r[{bar:<{self.width}}] {done}/{total} knots")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def cmd_stream(args) -> int:
    knots = reffile.load(args.file)
    log = CsvLog(args.log) if args.log else None
    with open_device(args, on_telemetry=log.on_telemetry if log else None) as d:
        if log:
            log.start(d)
        start = (lambda: d.command("$run")) if args.run else None
        t0 = time.monotonic()
        flow = d.stream(knots, progress=None if args.quiet else ProgressBar(), start=start,
                        timeout=args.stall_timeout)
        took = time.monotonic() - t0
        if args.run:
            d.command("$idle")
        if log:
            log.close(d)
    lost = flow.gaps + flow.overflows
    print(f"exo stream: {len(knots)} knots in {took:.2f} s; gaps {flow.gaps}, duplicates {flow.duplicates}, "
          f"overflows {flow.overflows}, frame errors {flow.frame_errors}, underruns {flow.underruns}",
          file=sys.stderr)
    return 0 if lost == 0 and flow.duplicates == 0 else 1


def cmd_plot(args) -> int:
    out = args.out or str(Path(args.csv).with_suffix(".png"))
    telemetry_csv.plot(args.csv, out)
    print(f"exo plot: {out}", file=sys.stderr)
    return 0


def cmd_flash(args) -> int:
    hexfile = Path(args.hex)
    if not hexfile.is_file():
        raise LinkError(f"no firmware image {hexfile} (build it with `make firmware`)")
    cmd = ["avrdude", "-c", "wiring", "-p", "m2560", "-P", args.port, "-b", "115200", "-D",
           "-U", f"flash:w:{hexfile}:i"]
    if args.dry_run:
        print(" ".join(cmd))
        return 0
    if shutil.which("avrdude") is None:
        raise LinkError("avrdude is not installed (apt-get install avrdude)")
    if not os.path.exists(args.port):
        raise LinkError(f"no serial port {args.port} (is the board plugged in?)")
    return subprocess.call(cmd)


def cmd_console(args) -> int:
    from pc_bridge.console_ui import run_console
    return run_console(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="exo", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    def device_cmd(name, func, help_):
        p = sub.add_parser(name, help=help_)
        p.add_argument("--port", default=os.environ.get("EXO_PORT", DEFAULT_PORT),
                       help="serial port or pty (default $EXO_PORT or /dev/ttyACM0)")
        p.add_argument("--baud", type=int, default=None,
                       help="baud rate (default $EXO_BAUD or the parameter file's loop.baud)")
        p.add_argument("--timeout", type=float, default=2.0, help="seconds to wait for a reply")
        p.set_defaults(func=func)
        return p

    p = sub.add_parser("params", help="list the model parameter file")
    p.add_argument("--file", help="parameter file (default: params/exo_digit.toml)")
    p.set_defaults(func=cmd_params)

    p = device_cmd("console", cmd_console, "interactive console (history, tab completion)")
    p.add_argument("--telemetry", action="store_true", help="show a telemetry line every second")
    device_cmd("status", cmd_status, "one status report")
    p = device_cmd("get", cmd_get, "print settings (all when no name is given)")
    p.add_argument("names", nargs="*")
    p = device_cmd("set", cmd_set, "set settings: name=value ... (console units)")
    p.add_argument("assignments", nargs="+")
    p.add_argument("--save", action="store_true", help="then $save")
    device_cmd("save", cmd_save, "write the settings to EEPROM")
    p = device_cmd("monitor", cmd_monitor, "live table of the telemetry")
    p.add_argument("--div", type=int, help="telemetry every N ticks while monitoring")
    p.add_argument("--duration", type=float, help="seconds (default: until Ctrl-C)")
    p = device_cmd("log", cmd_log, "telemetry to CSV, settings in the header")
    p.add_argument("--out", required=True, help="CSV file ('-' for stdout)")
    p.add_argument("--duration", type=float, default=10.0, help="seconds (default 10)")
    p.add_argument("--div", type=int, help="telemetry every N ticks while logging")
    p = device_cmd("stream", cmd_stream, "send a reference file, flow-controlled")
    p.add_argument("file", help="reference CSV (as refgen writes it)")
    p.add_argument("--run", action="store_true", help="$run once the buffer is primed, $idle at the end")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--log", help="also write the telemetry to this CSV while streaming")
    p.add_argument("--stall-timeout", type=float, default=5.0,
                   help="give up when the device takes no knot for this long (s)")
    p = sub.add_parser("plot", help="CSV log -> PNG")
    p.add_argument("csv")
    p.add_argument("--out", help="PNG (default: the CSV's name with .png)")
    p.set_defaults(func=cmd_plot)
    p = device_cmd("flash", cmd_flash, "write a firmware image with avrdude (MEGA 2560 bootloader)")
    p.add_argument("hex", nargs="?", default="build/avr/exo.hex")
    p.add_argument("--dry-run", action="store_true", help="print the avrdude command only")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ParamError, LinkError, reffile.RefFileError, ValueError, OSError) as err:
        print(f"exo: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
