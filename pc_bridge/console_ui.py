"""`exo console`: an interactive console on the device, with line history (~/.exo_history),
tab completion of commands and setting names, and asynchronous output (device messages,
telemetry with --telemetry) printed above the prompt without garbling what is being typed.

Lines are sent as they are; `?`, `!` and `~` alone are sent as the real-time bytes.
`quit` or Ctrl-D leaves.
"""
from __future__ import annotations

import os
import sys
import threading
import time

from pc_bridge.device import Device, DeviceError, LinkError, NoAnswer

COMMANDS = ["$$", "$save", "$defaults", "$run", "$idle", "$clear", "$zero", "$cal", "$info", "?", "!", "~", "quit"]
HISTORY = os.path.expanduser("~/.exo_history")
PROMPT = "exo> "


class AsyncPrinter:
    """Prints a line above the prompt and redraws the prompt and the half-typed input."""

    def __init__(self, readline_mod):
        self.rl = readline_mod
        self.lock = threading.Lock()
        self.reading = False

    def __call__(self, text: str) -> None:
        with self.lock:
            if self.reading and self.rl is not None and sys.stdout.isatty():
                buf = self.rl.get_line_buffer()
                sys.stdout.write("\r\033[K" + text + "\n" + PROMPT + buf)
            else:
                sys.stdout.write(text + "\n")
            sys.stdout.flush()


def completer_for(names: list[str]):
    words = COMMANDS + [f"${n}" for n in names] + [f"${n}=" for n in names]

    def complete(text: str, state: int):
        matches = [w for w in words if w.startswith(text)]
        return matches[state] if state < len(matches) else None

    return complete


def run_console(args) -> int:
    try:
        import readline
    except ImportError:  # not on every platform: a plain prompt then
        readline = None
    show = AsyncPrinter(readline)
    last_tel = [0.0]

    def on_tel(seq, t):
        if args.telemetry and time.monotonic() - last_tel[0] >= 1.0:
            last_tel[0] = time.monotonic()
            q = ",".join(f"{v * 57.29578:.1f}" for v in t.q)
            p = ",".join(f"{v * 1e-3:.1f}" for v in t.p_pa)
            show(f"[TEL #{seq} t={t.t_us * 1e-6:.2f} q_deg={q} p_kpa={p} free={t.ref_free}]")

    with Device(args.port, args.baud, timeout=args.timeout, on_text=show, on_telemetry=on_tel) as d:
        names = [s.name for s in d.settings()]
        if readline is not None:
            readline.set_completer(completer_for(names))
            readline.set_completer_delims(" ")
            readline.parse_and_bind("tab: complete")
            try:
                readline.read_history_file(HISTORY)
            except OSError:
                pass
        print(f"connected to {args.port}: firmware {d.info.get('VER')}, params {d.info.get('PARAMS')}. "
              "Tab completes, quit leaves.")
        try:
            while True:
                show.reading = True
                try:
                    line = input(PROMPT).strip()
                except EOFError:
                    print()
                    break
                finally:
                    show.reading = False
                if not line:
                    continue
                if line in ("quit", "exit"):
                    break
                try:
                    if line == "?":
                        st = d.status()
                        show(" ".join(f"{k}={v}" for k, v in st.items()))
                    elif line in ("!", "~"):
                        d.realtime(line)
                    else:
                        for out in d.command(line, timeout=max(args.timeout, 10.0)):
                            show(out)
                        show("ok")
                except DeviceError as err:
                    show(f"error:{err.code} {err.text}")
                except NoAnswer as err:
                    show(f"(no answer: {err})")
                except LinkError as err:
                    show(f"({err}; reconnecting)")
                    d.reconnect()
        finally:
            if readline is not None:
                try:
                    readline.write_history_file(HISTORY)
                except OSError:
                    pass
    return 0
