"""tools/actuator: the bending model and the checked-in tau_s fit in params/exo_digit.toml."""
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]

sys.path.insert(0, str(REPO / "tools" / "actuator"))
import fit_tau  # noqa: E402
from bending import Chamber, Yeoh, elastic_moment_nm, soft_torque_nm  # noqa: E402

PARAMS = tomllib.loads((REPO / "params" / "exo_digit.toml").read_text())


def test_small_bending_matches_the_linear_beam_limit():
    # For small q the moment is E I q / L with E = 6 C10 (Yeoh initial modulus) and I the second
    # moment of the walls about the inextensible layer.
    rubber = Yeoh(12700.0, 0.0, 0.0)
    ch = Chamber(0.02, 0.014, 0.010, 0.0015)
    second_moment = sum(w * (y1**3 - y0**3) / 3.0 for y0, y1, w in ch.wall_strips())
    q = 1e-4
    assert elastic_moment_nm(ch, rubber, q)[0] == pytest.approx(6 * 12700.0 * second_moment * q / ch.length_m, rel=1e-3)


def test_soft_torque_resists_bending_both_ways_and_stiffens():
    ch = fit_tau.chambers(PARAMS)[0]
    rubber = fit_tau.rubber(PARAMS)
    q = np.linspace(-0.3, 1.8, 50)
    tau = soft_torque_nm(ch, rubber, q)
    assert np.all(np.sign(tau[q != 0]) == -np.sign(q[q != 0]))
    assert np.all(np.diff(tau) < 0)


def test_rp_ap_is_the_first_moment_of_the_chamber():
    ch = Chamber(0.02, 0.014, 0.010, 0.0015)
    assert ch.rp_ap_m3() == pytest.approx(0.014 * 0.010 * 0.005)


def test_checked_in_coefficients_are_the_fit_of_the_model():
    """The parameter file holds what fit_tau.py --write produces for its own geometry."""
    num = int(PARAMS["actuator"]["tau_fit_num_order"])
    den = int(PARAMS["actuator"]["tau_fit_den_order"])
    rows = fit_tau.fit_all(PARAMS, num, den)
    act = PARAMS["actuator"]
    for row in rows:
        np.testing.assert_allclose(act[f"tau_num_{row['joint']}"], row["a"], rtol=1e-8)
        np.testing.assert_allclose(act[f"tau_den_{row['joint']}"], row["b"], rtol=1e-8)
        assert row["max_abs"] < 1e-3 * row["tau_span"]  # documented fit error: < 0.1 % of span
        assert row["den_min"] > 0.5
    np.testing.assert_allclose(act["rp_ap_m3"], [r["rp_ap"] for r in rows], rtol=1e-9)


def test_fit_recovers_an_exact_rational_function():
    q = np.linspace(-0.3, 2.0, 400)
    a, b = np.array([-0.02, 0.003, -0.001]), np.array([0.7])
    a_fit, b_fit = fit_tau.fit_rational(q, fit_tau.evaluate(a, b, q), 2, 1)
    np.testing.assert_allclose(a_fit, a, rtol=1e-7)
    np.testing.assert_allclose(b_fit, b, rtol=1e-7)
