"""build/host/refgen: finite differences, tau_ff by virtual work over the soft chain (checked
through build/host/rnea on the micro knots), the file pc_bridge streams, clear errors."""
import subprocess

import numpy as np
import pytest


def refgen(build_dir, *args):
    return subprocess.run([str(build_dir / "host" / "refgen"), *map(str, args)],
                          capture_output=True, text=True, timeout=60)


def quadratic_samples(path):
    t = np.array([0.0, 0.013, 0.02, 0.031, 0.05, 0.061, 0.08])  # uneven on purpose
    c0, c1, c2 = np.array([2.6, 33.2, 0.2]), np.array([40.0, -20.0, 15.0]), np.array([-90.0, 60.0, 200.0])
    q = c0 + np.outer(t, c1) + np.outer(t * t, c2)  # degrees
    rows = np.column_stack([t, q])
    np.savetxt(path, rows, delimiter=",", header="t,q1_deg,q2_deg,q3_deg", comments="", fmt="%.17g")
    d2r = np.pi / 180
    return t, q * d2r, (c1 + 2 * np.outer(t, c2)) * d2r, np.tile(2 * c2 * d2r, (len(t), 1))


def test_refgen_derivatives_and_feedforward(build_dir, tmp_path):
    t, q, qd, qdd = quadratic_samples(tmp_path / "traj.csv")
    m = 4
    r = refgen(build_dir, "--traj", tmp_path / "traj.csv", "--out", tmp_path / "ref.csv", "--micro", m)
    assert r.returncode == 0, r.stderr
    ref = np.loadtxt(tmp_path / "ref.csv", delimiter=",", skiprows=1)
    assert np.allclose(ref[:, 0], t, rtol=0, atol=1e-15)
    assert np.allclose(ref[:, 1:4], q, rtol=1e-12, atol=1e-14)
    assert np.allclose(ref[:, 4:7], qd, rtol=1e-9, atol=1e-9)    # exact for a parabola
    assert np.allclose(ref[:, 7:10], qdd, rtol=1e-7, atol=1e-7)
    # The same knots spread over the micro joints, through the rnea CLI, then Q_s = mean.
    micro = lambda x: np.repeat(x / m, m, axis=1)
    knots = np.hstack([micro(ref[:, 1:4]), micro(ref[:, 4:7]), micro(ref[:, 7:10])])
    n = 3 * m
    header = ",".join([f"q{i}" for i in range(1, n + 1)] + [f"qd{i}" for i in range(1, n + 1)]
                      + [f"qdd{i}" for i in range(1, n + 1)])
    np.savetxt(tmp_path / "k.csv", knots, delimiter=",", header=header, comments="", fmt="%.17g")
    r = subprocess.run([str(build_dir / "host" / "rnea"), "--soft-digit", str(m), "--in", str(tmp_path / "k.csv"),
                        "--out", str(tmp_path / "tau.csv"), "--algo", "serial"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    tau = np.loadtxt(tmp_path / "tau.csv", delimiter=",", skiprows=1)
    Q = tau.reshape(len(t), 3, m).mean(axis=2)
    assert np.abs(Q).max() > 1e-4
    assert np.allclose(ref[:, 10:13], Q, rtol=1e-10, atol=1e-15)


def test_pc_bridge_reads_refgen_output(build_dir, tmp_path):
    reffile = pytest.importorskip("pc_bridge.reffile")  # the link engineer's reader
    t, *_ = quadratic_samples(tmp_path / "traj.csv")
    r = refgen(build_dir, "--traj", tmp_path / "traj.csv", "--out", tmp_path / "ref.csv")
    assert r.returncode == 0, r.stderr
    ref = np.loadtxt(tmp_path / "ref.csv", delimiter=",", skiprows=1)
    knots = reffile.load(tmp_path / "ref.csv")
    assert len(knots) == len(t)
    assert np.allclose(knots[3].tau_ff, ref[3, 10:13])
    assert np.allclose(knots[3].q_d, ref[3, 1:4])


def test_refgen_rejects_bad_input(build_dir, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1_deg,q2_deg,q3_deg\n0,1,2,3\n0.02,1,2,3\n0.01,1,2,3\n")
    r = refgen(build_dir, "--traj", bad, "--out", tmp_path / "o.csv")
    assert r.returncode == 2 and f"{bad}:4:1: time" in r.stderr, r.stderr
    bad.write_text("t,x_mm,y_mm,theta_deg\n0,1,2,3\n1,1,2,3\n2,1,2,3\n")
    r = refgen(build_dir, "--traj", bad, "--out", tmp_path / "o.csv")
    assert r.returncode == 2 and "expected the header t,q1_deg,q2_deg,q3_deg" in r.stderr, r.stderr
    bad.write_text("t,q1_deg,q2_deg,q3_deg\n0,1,2,3\n1,1,2,3\n")
    r = refgen(build_dir, "--traj", bad, "--out", tmp_path / "o.csv")
    assert r.returncode == 2 and "at least 3 samples" in r.stderr
    assert not (tmp_path / "o.csv").exists()
    r = refgen(build_dir, "--out", tmp_path / "o.csv")
    assert r.returncode == 2 and "--traj and --out are required" in r.stderr
