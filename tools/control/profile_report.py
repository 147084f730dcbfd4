#!/usr/bin/env python3
"""Self cycles per function of one profiled call (tools/control/pc_profile's histogram).

    profile_report.py HIST NM_OUTPUT TITLE

HIST: "byte_address cycles" lines and "calls N" (pc_profile); NM_OUTPUT: `avr-nm -n
--defined-only` of the same ELF. Prints the functions by self cycles per call (an assembly
kernel's internal labels count as their own rows), then the total per call.
"""
import bisect
import sys


def read_symbols(path):
    syms = []
    for line in open(path):
        parts = line.split()
        if len(parts) == 3 and parts[1] in "tT":
            syms.append((int(parts[0], 16), parts[2]))
    syms.sort()
    return syms


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    hist_path, nm_path, title = argv[1:]
    syms = read_symbols(nm_path)
    addrs = [a for a, _ in syms]
    calls, by_func = 0, {}
    for line in open(hist_path):
        parts = line.split()
        if len(parts) != 2:
            continue
        if parts[0] == "calls":
            calls = int(parts[1])
            continue
        i = bisect.bisect_right(addrs, int(parts[0], 16)) - 1
        name = syms[i][1] if i >= 0 else "?"
        by_func[name] = by_func.get(name, 0) + int(parts[1])
    if calls == 0:
        sys.exit(f"profile_report: {hist_path}: the profiled function was never called")
    print(f"# {title}: self cycles per call over {calls} calls")
    for name, cyc in sorted(by_func.items(), key=lambda kv: -kv[1]):
        print(f"{cyc / calls:9.1f}  {name}")
    print(f"{sum(by_func.values()) / calls:9.1f}  total")


if __name__ == "__main__":
    main(sys.argv)
