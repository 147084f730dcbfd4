"""build/host/rnea against an independent reference: a world-frame, centre-of-mass
Newton-Euler written here in numpy from the same random chains (written as URDF), 1e-9."""
import shutil
import subprocess

import numpy as np
import pytest


def rot(axis, angle):
    axis = np.asarray(axis, float)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def rpy_matrix(r, p, y):
    return rot([0, 0, 1], y) @ rot([0, 1, 0], p) @ rot([1, 0, 0], r)


def random_chain(rng, moving, planar=False):
    joints = []
    while sum(j["type"] != "fixed" for j in joints) < moving:
        kind = rng.choice(["revolute", "revolute", "prismatic", "fixed"])
        if planar:
            kind = "fixed" if kind == "fixed" else "revolute"
        if not joints and kind == "fixed":
            kind = "revolute"
        rpy = (0.0, 0.0, rng.uniform(-3, 3)) if planar else rng.uniform(-3, 3, 3)
        axis = np.array([0, 0, rng.choice([-1.0, 1.0])]) if planar else rng.normal(size=3)
        principal = rng.uniform(0.2, 1.5, 3)
        joints.append(dict(
            type=kind, xyz=rng.uniform(-0.3, 0.3, 3), rpy=np.asarray(rpy, float),
            axis=axis / np.linalg.norm(axis), mass=rng.uniform(0.2, 1.5),
            com=rng.uniform(-0.2, 0.2, 3),
            inertia=0.01 * np.diag([principal[1] + principal[2], principal[0] + principal[2],
                                    principal[0] + principal[1]])))
    return joints


def write_urdf(joints, path):
    fmt = lambda v: " ".join(repr(float(x)) for x in v)
    out = ['<robot name="t">', '<link name="l0"/>']
    for i, j in enumerate(joints, 1):
        I = j["inertia"]
        out.append(f'<link name="l{i}"><inertial><origin xyz="{fmt(j["com"])}"/>'
                   f'<mass value="{float(j["mass"])!r}"/><inertia ixx="{float(I[0,0])!r}" '
                   f'iyy="{float(I[1,1])!r}" izz="{float(I[2,2])!r}" ixy="0" ixz="0" iyz="0"/>'
                   '</inertial></link>')
        limit = '<limit lower="-10" upper="10" effort="1" velocity="1"/>'
        out.append(f'<joint name="j{i}" type="{j["type"]}"><parent link="l{i-1}"/>'
                   f'<child link="l{i}"/><origin xyz="{fmt(j["xyz"])}" rpy="{fmt(j["rpy"])}"/>'
                   f'<axis xyz="{fmt(j["axis"])}"/>{limit}</joint>')
    out.append("</robot>")
    path.write_text("\n".join(out))


def reference_tau(joints, q, qd, qdd, gravity):
    """World-frame kinematics of every body's COM, then wrenches summed about each joint."""
    R, p = np.eye(3), np.zeros(3)
    w, dw, acc = np.zeros(3), np.zeros(3), -np.asarray(gravity, float)  # acc: at origin p
    axes, origins, kinds, bodies = [], [], [], []
    i = 0
    for j in joints:
        p_new = p + R @ j["xyz"]
        R = R @ rpy_matrix(*j["rpy"])
        coriolis = np.zeros(3)
        if j["type"] != "fixed":
            z = R @ j["axis"]
            axes.append(z); origins.append(p_new.copy()); kinds.append(j["type"])
            if j["type"] == "revolute":
                R = R @ rot(j["axis"], q[i])
            else:
                p_new = p_new + z * q[i]
                coriolis = 2 * np.cross(w, z * qd[i]) + z * qdd[i]
        r = p_new - p
        acc = acc + np.cross(dw, r) + np.cross(w, np.cross(w, r)) + coriolis
        p = p_new
        if j["type"] == "revolute":
            z = axes[-1]
            dw = dw + z * qdd[i] + np.cross(w, z * qd[i])
            w = w + z * qd[i]
        if j["type"] != "fixed":
            i += 1
        c = p + R @ j["com"]
        a_c = acc + np.cross(dw, c - p) + np.cross(w, np.cross(w, c - p))
        Iw = R @ j["inertia"] @ R.T
        bodies.append((i, c, j["mass"] * a_c, Iw @ dw + np.cross(w, Iw @ w)))
    tau = np.zeros(i)
    for k in range(i):
        force = sum(f for (before, _, f, _) in bodies if before > k)
        moment = sum(np.cross(c - origins[k], f) + n for (before, c, f, n) in bodies if before > k)
        tau[k] = axes[k] @ (moment if kinds[k] == "revolute" else force)
    return tau


def write_knots(path, n, knots):
    header = [f"q{i}" for i in range(1, n + 1)] + [f"qd{i}" for i in range(1, n + 1)] + \
             [f"qdd{i}" for i in range(1, n + 1)]
    np.savetxt(path, knots, delimiter=",", header=",".join(header), comments="", fmt="%.17g")


def run_cli(build_dir, *args):
    return subprocess.run([str(build_dir / "host" / "rnea"), *map(str, args)],
                          capture_output=True, text=True, timeout=60)


CASES = [("serial", 1, False), ("scan", 2, False), ("batch", 2, False), ("planar", 2, True),
         ("batch", 1, True)]


@pytest.mark.parametrize("algo,threads,planar", CASES)
def test_cli_matches_independent_reference(build_dir, tmp_path, algo, threads, planar):
    rng = np.random.default_rng(hash((algo, threads, planar)) % 2**32)
    for n in (1, 4, 13):
        joints = random_chain(rng, n, planar)
        write_urdf(joints, tmp_path / "c.urdf")
        knots = rng.uniform(-2, 2, (19, 3 * n))
        write_knots(tmp_path / "k.csv", n, knots)
        g = rng.uniform(-10, 10, 3)
        r = run_cli(build_dir, "--urdf", tmp_path / "c.urdf", "--in", tmp_path / "k.csv", "--out",
                    tmp_path / "t.csv", "--algo", algo, "--threads", threads,
                    "--gravity", ",".join(repr(float(x)) for x in g))
        assert r.returncode == 0, r.stderr
        got = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1, ndmin=2)
        want = np.array([reference_tau(joints, k[:n], k[n:2 * n], k[2 * n:], g) for k in knots])
        assert got.shape == want.shape
        assert np.linalg.norm(got - want) <= 1e-9 * np.linalg.norm(want), (algo, n)


def test_cli_mpi_two_ranks(build_dir, tmp_path):
    if shutil.which("mpirun") is None:
        pytest.skip("no mpirun")
    rng = np.random.default_rng(5)
    n = 9
    joints = random_chain(rng, n)
    write_urdf(joints, tmp_path / "c.urdf")
    knots = rng.uniform(-2, 2, (23, 3 * n))
    write_knots(tmp_path / "k.csv", n, knots)
    r = subprocess.run(["mpirun", "-np", "2", str(build_dir / "host" / "rnea"), "--urdf",
                        str(tmp_path / "c.urdf"), "--in", str(tmp_path / "k.csv"), "--out",
                        str(tmp_path / "t.csv"), "--algo", "mpi"],
                       capture_output=True, text=True, timeout=120)
    if "this build has no MPI" in r.stderr:
        pytest.skip("built without MPI")
    assert r.returncode == 0, r.stderr
    got = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1, ndmin=2)
    want = np.array([reference_tau(joints, k[:n], k[n:2 * n], k[2 * n:], [0, -9.81, 0]) for k in knots])
    assert np.linalg.norm(got - want) <= 1e-9 * np.linalg.norm(want)


def test_cli_soft_digit_and_bad_input(build_dir, tmp_path):
    n = 6
    write_knots(tmp_path / "k.csv", n, np.zeros((2, 3 * n)))
    out = tmp_path / "t.csv"
    r = run_cli(build_dir, "--soft-digit", 2, "--in", tmp_path / "k.csv", "--out", out)
    assert r.returncode == 0, r.stderr
    assert out.read_text().splitlines()[0] == ",".join(f"tau{i}" for i in range(1, n + 1))
    before = out.read_text()
    bad = tmp_path / "bad.csv"
    bad.write_text(",".join(["x"] * 3 * n) + "\n" + ",".join(["0"] * 5 + ["1e"] + ["0"] * 12) + "\n")
    r = run_cli(build_dir, "--soft-digit", 2, "--in", bad, "--out", out)
    assert r.returncode == 2
    assert f"{bad}:2:11: column 6" in r.stderr, r.stderr
    assert out.read_text() == before  # left intact
    r = run_cli(build_dir, "--soft-digit", 2, "--in", tmp_path / "k.csv", "--out", out, "--algo", "fast")
    assert r.returncode == 2 and "unknown algorithm 'fast'" in r.stderr
    r = run_cli(build_dir, "--soft-digit", 2, "--in", tmp_path / "k.csv", "--out", out,
                "--gravity", "0,1")
    assert r.returncode == 2 and "--gravity" in r.stderr
    (tmp_path / "x.urdf").write_text("<robot><link name='a'>\n<oops></robot>")
    r = run_cli(build_dir, "--urdf", tmp_path / "x.urdf", "--in", tmp_path / "k.csv", "--out", out)
    assert r.returncode == 2 and f"{tmp_path / 'x.urdf'}:" in r.stderr
