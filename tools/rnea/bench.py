"""`make bench` for the RNEA engine: Table 2 of Colorado et al. (seeds/000) on this machine.

For n = 32..512 (pt = 1000 knots) on two chains, a random 3-D all-revolute chain ("3d") and
the soft exo-digit ("digit", planar), every algorithm at 1 and 2 threads and Pinocchio (C++
headers of the PyPI `pin` wheel, tools/rnea/pin_bench.cpp) on the same chains and knots in
the same run; n = 42,220 on the digit; one-knot latency at n = 512. Writes
build/bench/rnea.json, build/bench/rnea_fig4.png and docs/rnea.md. Medians of >= 5 runs.
"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
BENCH = REPO / "build" / "bench"
RNEA_BENCH = BENCH / "rnea_bench"
PIN_BENCH = BENCH / "pin_bench"
ALGOS_3D = ["serial", "batch", "scan"]
ALGOS_PLANAR = ["serial", "batch", "planar", "scan"]


def rpy_matrix(r, p, y):
    def rot(axis, a):
        c, s = np.cos(a), np.sin(a)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m = np.eye(3)
        m[i, i] = m[j, j] = c
        m[i, j], m[j, i] = -s, s
        return m
    return rot(2, y) @ rot(1, p) @ rot(0, r)


def random_3d_urdf(n, path, rng):
    """All-revolute chain, random axes, orientations and offsets (as REFERENCE.md's Pinocchio)."""
    f = lambda v: " ".join(repr(float(x)) for x in v)
    out = ['<robot name="random3d">', '<link name="l0"/>']
    for i in range(1, n + 1):
        axis = rng.normal(size=3)
        pr = [float(x) for x in rng.uniform(0.5, 1.5, 3)]
        out.append(f'<link name="l{i}"><inertial><origin xyz="{f(rng.uniform(-0.05, 0.05, 3))}"/>'
                   f'<mass value="{float(rng.uniform(0.5, 1.5))!r}"/><inertia ixx="{0.01 * (pr[1] + pr[2])!r}" '
                   f'iyy="{0.01 * (pr[0] + pr[2])!r}" izz="{0.01 * (pr[0] + pr[1])!r}" ixy="0" ixz="0" iyz="0"/>'
                   '</inertial></link>')
        out.append(f'<joint name="j{i}" type="revolute"><parent link="l{i-1}"/><child link="l{i}"/>'
                   f'<origin xyz="{f(rng.uniform(-0.1, 0.1, 3))}" rpy="{f(rng.uniform(-3, 3, 3))}"/>'
                   f'<axis xyz="{f(axis / np.linalg.norm(axis))}"/>'
                   '<limit lower="-1e9" upper="1e9" effort="1e9" velocity="1e9"/></joint>')
    out.append("</robot>")
    path.write_text("\n".join(out))


def run_json(cmd, timeout=3600):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))}: {r.stderr.strip()}")
    return [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]


def mem_available_bytes():
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemAvailable:"):
            return int(line.split()[1]) * 1024
    return 0


def pinocchio_data_bytes(n):
    # Pinocchio's Data holds several nv x nv x nv tensors (second-order derivatives).
    return 5 * 8 * n ** 3 + 200 * 8 * n ** 2


def time_pinocchio(chain_txt, n, pt, reps, threads, knots, tau_out, notes):
    need = threads * pinocchio_data_bytes(n)
    if need > 0.5 * mem_available_bytes():
        notes.append(f"Pinocchio n={n}, {threads} thread(s) not run: {threads} Data would take "
                     f"~{need / 2**30:.1f} GiB of {mem_available_bytes() / 2**30:.1f} GiB available "
                     "(shared machine)")
        return None
    return run_json([PIN_BENCH, chain_txt, pt, reps, threads, knots, tau_out])[0]["seconds"]


def bench_chain(kind, n, pt, reps, work, rng, rows, notes):
    urdf = work / f"{kind}_{n}.urdf"
    if kind == "3d":
        random_3d_urdf(n, urdf, rng)
    else:
        subprocess.run([RNEA_BENCH, "export-digit", str(n), urdf], check=True)
    chain_txt = work / f"{kind}_{n}.txt"
    subprocess.run([RNEA_BENCH, "export-chain", urdf, chain_txt], check=True)
    knots = work / f"knots_{n}.f64"
    rng.uniform(-1.0, 1.0, (3, pt, n)).tofile(knots)  # Q, V, A; each n x pt column-major
    algos = ALGOS_PLANAR if kind == "digit" else ALGOS_3D
    ours = run_json([RNEA_BENCH, "time", urdf, pt, reps, ",".join(algos), "1,2", knots, work / "tau_ours.f64"])
    pin = {}
    for threads in (1, 2):
        pin[threads] = time_pinocchio(chain_txt, n, pt, reps, threads, knots, work / "tau_pin.f64", notes)
        if pin[threads] is not None and threads == 1:
            a, b = np.fromfile(work / "tau_ours.f64"), np.fromfile(work / "tau_pin.f64")
            diff = float(np.linalg.norm(a - b) / np.linalg.norm(b))
            if diff > 1e-9:
                raise RuntimeError(f"{kind} n={n}: torques differ from Pinocchio by {diff:.2e} (relative)")
            notes.append(f"{kind} n={n}: torques agree with Pinocchio to {diff:.1e} relative")
    for row in ours:
        row.update(chain=kind, pinocchio_seconds=pin[row["threads"]])
        rows.append(row)
        print(json.dumps(row), flush=True)
    for f in (knots, work / "tau_ours.f64", work / "tau_pin.f64"):
        f.unlink(missing_ok=True)
    return urdf


def plot(rows, paper, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5.5))
    ns = paper["n"]
    for label, ys in paper["rows"].items():
        ax.plot(ns, ys, "k--" if "serial" in label else "k:", marker="s", ms=4, alpha=0.6, label=label)
    sel = [r for r in rows if r["pt"] > 1]
    for chain, algo, style in [("3d", "serial", "C0-o"), ("3d", "batch", "C1-o"), ("3d", "scan", "C2-o"),
                               ("digit", "planar", "C3-^"), ("digit", "scan", "C2-^")]:
        for threads, ls in ((1, "-"), (2, "--")):
            pts = sorted((r["n"], r["seconds"]) for r in sel
                         if r["chain"] == chain and r["algo"] == algo and r["threads"] == threads)
            if pts:
                ax.plot(*zip(*pts), style[:2] + ls, marker=style[-1], ms=4,
                        label=f"{algo} {chain}, {threads} thr")
    for threads, ls in ((1, "-"), (2, "--")):
        pts = sorted((r["n"], r["pinocchio_seconds"]) for r in sel if r["chain"] == "3d" and
                     r["algo"] == "serial" and r["threads"] == threads and r["pinocchio_seconds"])
        if pts:
            ax.plot(*zip(*pts), "m" + ls, marker="x", label=f"Pinocchio 3d, {threads} thr")
    ax.axhline(paper["n_42220_seconds"], color="gray", lw=0.8)
    ax.text(33, paper["n_42220_seconds"] * 1.1, "paper, n = 42,220: 6.9 s", color="gray", fontsize=8)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("degrees of freedom n")
    ax.set_ylabel(f"seconds for pt = {sel[0]['pt'] if sel else 1000} knots")
    ax.set_title("Inverse dynamics, pt = 1000 (cf. Colorado et al. Fig. 4)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def ratio(a, b):
    return f"{a / b:.2f}" if a and b else "—"


DESIGN = """## What runs

- `serial`: Algorithm 1 (Featherstone's body-frame RNEA, with the velocity-product terms the
  paper's listing leaves out), one knot at a time; for one knot the work that does not depend on
  the parent (sin/cos, joint rotations, body forces) runs SIMD across joints, only the two
  recurrences are serial. Threads split the knots.
- `batch`: the same equations on 8 knots per instruction (AVX-512 lanes), threads split the knots.
- `planar`: the parallel-axis fast path (the finger, the soft digit): 3-component motions and
  forces, exact for such chains, 8 knots per instruction including sin/cos.
- `scan`: Algorithm 2: per knot, the velocity recurrence as a Kogge-Stone scan of affine maps
  (rigid transform, vector), accelerations and forces as Kogge-Stone prefix/suffix sums in the
  base frame; ceil(log2 n) + 1 steps on p threads, each owning a block of joints, a barrier per
  step. Its work is O(n log n) against the serial O(n) and it pays a barrier per step: on two
  (shared) cores it loses to `serial` at every n here, by about log2(n)/2 in work alone and far
  more with the barriers when the cores are oversubscribed. What the depth buys is latency with
  many cores: with p >= n cores one knot takes ~3 (log2 n + 1) steps of ~100 flops instead of
  ~n x 300 flops; on 2 cores that is not available.
- Pinocchio: `pinocchio::rnea` from the C++ headers of the PyPI `pin` wheel (clang++-14 -O3
  -march=native, tools/rnea/pin_bench.cpp), one `Data` per thread, on the same chains (fixed joints
  merged identically) and the same knots; its torques are checked against ours (the bench stops
  above 1e-9 relative).
"""


def write_doc(rows, paper, notes, meta, path, pt):
    lines = ["# RNEA engine: benchmark", "", DESIGN,
             "Generated by `make bench` (tools/rnea/bench.py); the raw rows are in "
             "`build/bench/rnea.json`, the plot in `build/bench/rnea_fig4.png`.", "",
             f"Measured {meta['date']} on {meta['cpu']} ({meta['cores']} cores), load average at "
             f"start {meta['load_start']}, at end {meta['load_end']}. The machine is shared: "
             "numbers measured under load are noisy; each is the median of "
             f"{meta['reps']} runs after one warm-up.", "",
             "Ratios: `ours / Pinocchio` (< 1: faster than Pinocchio, same chain, same knots, same thread "
             "count, same run) and `paper / ours` (Table 2, their serial C and their best parallel row).", "",
             "| chain | n | algo | threads | seconds | Pinocchio s | ours / Pinocchio | paper serial / ours | paper parallel / ours |",
             "|---|---|---|---|---|---|---|---|---|"]
    paper_serial = dict(zip(paper["n"], paper["rows"]["paper serial O(n) C (i7)"]))
    paper_par = dict(zip(paper["n"], paper["rows"]["paper parallel O(log2 n) MPI (i7 + Quadro)"]))
    paper_serial[42220] = paper_par[42220] = paper["n_42220_seconds"]
    if pt != 1000:  # Table 2 is for pt = 1000
        paper_serial, paper_par = {}, {}
    for r in rows:
        if r["pt"] != pt:
            continue
        pin = r["pinocchio_seconds"]
        lines.append(f"| {r['chain']} | {r['n']} | {r['algo']} | {r['threads']} | {r['seconds']:.4g} | "
                     f"{pin if pin is None else f'{pin:.4g}'} | {ratio(r['seconds'], pin)} | "
                     f"{ratio(paper_serial.get(r['n']), r['seconds'])} | {ratio(paper_par.get(r['n']), r['seconds'])} |")
    lines += ["", "One knot at a time (a controller's latency), n = 512, one thread:", "",
              "| chain | algo | seconds per knot |", "|---|---|---|"]
    for r in rows:
        if r["pt"] == 1:
            lines.append(f"| {r['chain']} | {r['algo']} | {r['seconds'] * 1e6:.2f} µs |")
    lines += ["", "Notes:", ""] + [f"- {n}" for n in notes] + [
        "", "Reproduce: `make bench` (or `.venv/bin/python tools/rnea/bench.py`; `--quick` for a smoke run).", ""]
    path.write_text("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--pt", type=int, default=1000)
    ap.add_argument("--sizes", default="32,64,128,256,512")
    ap.add_argument("--big", type=int, default=42220, help="the large digit chain (0: skip)")
    ap.add_argument("--quick", action="store_true", help="smoke run: small sizes, 2 reps, no big chain")
    ap.add_argument("--doc", default=str(REPO / "docs" / "rnea.md"))
    ap.add_argument("--json", default=str(BENCH / "rnea.json"))
    ap.add_argument("--png", default=str(BENCH / "rnea_fig4.png"))
    ap.add_argument("--from-json", action="store_true",
                    help="measure nothing: redraw the plot and rewrite the doc from --json (and its _meta)")
    args = ap.parse_args()
    if args.quick:
        args.reps, args.sizes, args.big, args.pt = 2, "32,64", 0, 100
    paper = json.loads((REPO / "tools" / "rnea" / "paper_table2.json").read_text())
    meta_path = Path(args.json).with_name(Path(args.json).stem + "_meta.json")
    if args.from_json:
        rows = json.loads(Path(args.json).read_text())
        saved = json.loads(meta_path.read_text()) if meta_path.exists() else {}
        meta = saved.get("meta", dict(date="?", cpu="?", cores=os.cpu_count(), reps=args.reps, load_start="?", load_end="?"))
        notes = saved.get("notes", ["every Pinocchio row: torques agreed with ours to <= 1e-9 relative (the bench stops otherwise)"])
        plot(rows, paper, args.png)
        write_doc(rows, paper, notes, meta, Path(args.doc), max(r["pt"] for r in rows))
        return
    for exe in (RNEA_BENCH, PIN_BENCH):
        if not exe.exists():
            sys.exit(f"bench: {exe} missing (make bench builds it)")
    work = BENCH / "rnea_work"
    work.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(2024)
    rows, notes = [], []
    meta = dict(date=datetime.datetime.now().strftime("%Y-%m-%d %H:%M"), cpu=platform.processor() or
                subprocess.run(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"],
                               capture_output=True, text=True).stdout.strip(),
                cores=os.cpu_count(), reps=args.reps, load_start=f"{os.getloadavg()[0]:.2f}")
    for n in [int(s) for s in args.sizes.split(",")]:
        for kind in ("3d", "digit"):
            urdf = bench_chain(kind, n, args.pt, args.reps, work, rng, rows, notes)
            if n == 512 and kind == "3d":
                lat3d = urdf
            if n == 512 and kind == "digit":
                for algo in ("serial", "planar"):
                    row = run_json([RNEA_BENCH, "latency", urdf, algo, 2000, 7])[0]
                    row.update(chain="digit", pinocchio_seconds=None)
                    rows.append(row)
                row = run_json([RNEA_BENCH, "latency", lat3d, "serial", 2000, 7])[0]
                row.update(chain="3d", pinocchio_seconds=None)
                rows.append(row)
    if args.big:
        urdf = work / f"digit_{args.big}.urdf"
        subprocess.run([RNEA_BENCH, "export-digit", str(args.big), urdf], check=True)
        for row in run_json([RNEA_BENCH, "time", urdf, args.pt, args.reps, ",".join(ALGOS_PLANAR), "1,2", "random:1"]):
            row.update(chain="digit", pinocchio_seconds=None)
            rows.append(row)
            print(json.dumps(row), flush=True)
        notes.append(f"n={args.big}: Pinocchio not run: its Data needs ~{pinocchio_data_bytes(args.big) / 2**40:.0f} TiB")
    meta["load_end"] = f"{os.getloadavg()[0]:.2f}"
    Path(args.json).write_text(json.dumps(rows, indent=1))
    meta_path.write_text(json.dumps(dict(meta=meta, notes=notes), indent=1))
    plot(rows, paper, args.png)
    write_doc(rows, paper, notes, meta, Path(args.doc), args.pt)
    print(f"bench: {len(rows)} rows -> {args.json}, {args.png}, {args.doc}")


if __name__ == "__main__":
    main()
