"""build/host/refgen: host_sim/traj's trajectory sampled at the rate asked, tau_ff by virtual
work over the soft chain (checked through build/host/rnea on the micro knots), the file
pc_bridge streams, clear errors."""
import subprocess

import numpy as np
import pytest


def refgen(build_dir, *args):
    return subprocess.run([str(build_dir / "host" / "refgen"), *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def rnea_segments(build_dir, tmp_path, ref, m):
    """Q_s from the rnea CLI on the micro knots: each segment angle spread over m joints."""
    micro = lambda x: np.repeat(x / m, m, axis=1)
    knots = np.hstack([micro(ref[:, 1:4]), micro(ref[:, 4:7]), micro(ref[:, 7:10])])
    n = 3 * m
    header = ",".join([f"q{i}" for i in range(1, n + 1)] + [f"qd{i}" for i in range(1, n + 1)]
                      + [f"qdd{i}" for i in range(1, n + 1)])
    np.savetxt(tmp_path / "k.csv", knots, delimiter=",", header=header, comments="", fmt="%.17g")
    r = subprocess.run([str(build_dir / "host" / "rnea"), "--soft-digit", str(m), "--in", str(tmp_path / "k.csv"),
                        "--out", str(tmp_path / "tau.csv"), "--algo", "serial"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    tau = np.loadtxt(tmp_path / "tau.csv", delimiter=",", skiprows=1, ndmin=2)
    return tau.reshape(len(ref), 3, m).mean(axis=2)


def test_refgen_paper_trajectory_feedforward(build_dir, tmp_path):
    m, rate = 4, 50
    r = refgen(build_dir, "--out", tmp_path / "ref.csv", "--rate", rate, "--duration", 2, "--micro", m)
    assert r.returncode == 0, r.stderr
    ref = np.loadtxt(tmp_path / "ref.csv", delimiter=",", skiprows=1)
    assert ref.shape == (2 * rate + 1, 13)
    assert np.allclose(np.diff(ref[:, 0]), 1.0 / rate)
    # q(0) of the paper's path (REFERENCE.md: about 2.6, 33.2, 0.2 degrees).
    assert np.allclose(np.degrees(ref[0, 1:4]), [2.6, 33.2, 0.2], atol=0.6)
    # The rates are the derivative of the angles (central differences, O(h^2)).
    dq = (ref[2:, 1:4] - ref[:-2, 1:4]) * rate / 2
    assert np.allclose(dq, ref[1:-1, 4:7], atol=2e-3)
    Q = rnea_segments(build_dir, tmp_path, ref, m)
    assert np.abs(Q).max() > 1e-4
    assert np.allclose(ref[:, 10:13], Q, rtol=1e-10, atol=1e-15)


def test_refgen_joint_csv_passes_through_its_samples(build_dir, tmp_path):
    t = np.arange(0.0, 1.01, 0.1)
    q = np.column_stack([10 + 30 * t, 20 + 10 * np.sin(t), 5 + 40 * t * t])
    np.savetxt(tmp_path / "j.csv", np.column_stack([t, q]), delimiter=",", header="t,q1_deg,q2_deg,q3_deg",
               comments="", fmt="%.17g")
    r = refgen(build_dir, "--traj", tmp_path / "j.csv", "--out", tmp_path / "ref.csv", "--rate", 10, "--micro", 3)
    assert r.returncode == 0, r.stderr
    ref = np.loadtxt(tmp_path / "ref.csv", delimiter=",", skiprows=1)
    assert np.allclose(np.degrees(ref[:, 1:4]), q, atol=1e-9)  # the spline goes through the samples
    assert np.allclose(ref[:, 10:13], rnea_segments(build_dir, tmp_path, ref, 3), rtol=1e-10, atol=1e-15)


def test_pc_bridge_reads_refgen_output(build_dir, tmp_path):
    reffile = pytest.importorskip("pc_bridge.reffile")  # the link engineer's reader
    r = refgen(build_dir, "--out", tmp_path / "ref.csv", "--rate", 20, "--duration", 1)
    assert r.returncode == 0, r.stderr
    ref = np.loadtxt(tmp_path / "ref.csv", delimiter=",", skiprows=1)
    knots = reffile.load(tmp_path / "ref.csv")
    assert len(knots) == len(ref)
    assert np.allclose(knots[3].tau_ff, ref[3, 10:13])
    assert np.allclose(knots[3].q_d, ref[3, 1:4])


def test_refgen_rejects_bad_input(build_dir, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1_deg,q2_deg,q3_deg\n0,1,2,3\n0.02,1,2,3\n0.01,1,2,3\n")
    r = refgen(build_dir, "--traj", bad, "--out", tmp_path / "o.csv")
    assert r.returncode == 2 and str(bad) in r.stderr, r.stderr
    r = refgen(build_dir, "--out", tmp_path / "o.csv", "--rate", "-5")
    assert r.returncode == 2 and "--rate expects a positive number" in r.stderr
    r = refgen(build_dir, "--out", tmp_path / "o.csv", "--algo", "fast")
    assert r.returncode == 2 and "unknown algorithm" in r.stderr
    assert not (tmp_path / "o.csv").exists()
    r = refgen(build_dir, "--traj", "paper")
    assert r.returncode == 2 and "--out is required" in r.stderr
