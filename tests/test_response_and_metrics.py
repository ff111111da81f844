"""The exact response, the thesis's load and the metrics."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from microscope_support import evaluate, load_design
from microscope_support.dynamics import analysis
from microscope_support.dynamics import metrics
from microscope_support.model.loads import adams_step, literal_bracket, thesis_load


def test_thesis_load_is_eq_2_1_1_with_the_held_force_as_the_design_s_force():
    """The bracket of eq. 2.1.1 as printed is -1 while held; the package's load factor is its
    negative (0 -> 1 -> 0), so that force_n is the held force (one sign convention)."""
    t = np.array([0.0, 2.0, 4.0, 4.5, 5.0, 5.005, 5.01, 10.0])
    printed = adams_step(t, 0, 1, 4, 0) - adams_step(t, 5, 1, 5.01, 0)
    np.testing.assert_allclose(literal_bracket()(t), printed)
    load = thesis_load()
    np.testing.assert_allclose(load(t), -printed)
    assert load(0.0) == 0.0 and load(4.5) == 1.0 and load(6.0) == 0.0
    assert load(2.0) == pytest.approx(0.5)


def test_piecewise_polynomial_form_equals_the_step_sum():
    load = thesis_load()
    breaks, coeffs = load.segments()
    t = np.linspace(0, 8, 2001)
    k = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, None)
    tau = t - breaks[k]
    poly = coeffs[k, 0] + tau * (coeffs[k, 1] + tau * (coeffs[k, 2] + tau * coeffs[k, 3]))
    np.testing.assert_allclose(poly, load(t), atol=1e-12)


def test_exact_response_matches_a_tight_ode_integration():
    """The modal superposition agrees with scipy's Radau at rtol 1e-10 on the full model."""
    design = load_design()
    r = evaluate(design, 4)
    m = r.matrices
    f = r.force_n
    load_vector = m.microscope_jacobian.T @ f
    t = np.linspace(0, 8, 801)
    exact = r.response(t)
    a = analysis.state_matrix(m.mass, m.damping, m.stiffness)
    b = np.concatenate([np.zeros(12), np.linalg.solve(m.mass, load_vector)])
    load = thesis_load()

    sol = solve_ivp(
        lambda s, x: a @ x + b * load(s),
        (0, 8),
        np.zeros(24),
        method="Radau",
        t_eval=t,
        rtol=1e-10,
        atol=1e-14,
        jac=lambda s, x: a,
        first_step=1e-4,
        max_step=2e-3,
    )
    z_ode = (m.microscope_jacobian @ sol.y[:12])[2]
    np.testing.assert_allclose(exact.displacement[2], z_ode, atol=1e-9)  # 1 nm on ~1 mm


@pytest.mark.parametrize("reading", ["literal", "updated"])
@pytest.mark.parametrize("configuration", [1, 4, 6])
def test_the_plateau_of_the_response_is_the_static_deflection_sign_included(reading, configuration):
    """One sign convention (issue 16): held at force_n from 4 s to 5 s, the microscope sits at
    static_deflections_mm, every component with its sign (within the ring-down of the ramp,
    1e-3 of the deflection at 4.99 s)."""
    r = evaluate(load_design(reading), configuration)
    resp = r.response(np.array([4.5, 4.99]))
    static = r.static_deflections_mm.loc["Microscope", ["x", "y", "z"]].to_numpy(dtype=float)
    scale = np.max(np.abs(static))
    np.testing.assert_allclose(resp.displacement[:, 1] * 1e3, static, atol=1e-3 * scale)
    along = r.force_direction @ resp.displacement
    np.testing.assert_allclose(along * 1e3, r.static_deflection_mm, rtol=1e-3)
    assert r.static_deflection_mm > 0  # along the force: the stand yields to it


def test_settling_time_eq_1_4_1():
    wn, zeta = 2 * math.pi * 3.01, 0.026
    assert metrics.settling_time(wn, zeta) == pytest.approx(-math.log(0.02 * math.sqrt(1 - zeta**2)) / (zeta * wn))
    with pytest.raises(ValueError, match="damping_ratio"):
        metrics.settling_time(wn, 1.2)
    with pytest.raises(ValueError, match="natural_frequency_rad_s"):
        metrics.settling_time(-1.0, 0.1)


def test_measured_settling_time_of_a_damped_oscillator_matches_eq_1_4_1():
    """For x = e^{-zeta wn t} cos(wd t) the envelope reaches 2 % at eq. 1.4.1's time
    (within one half period, since the last excursion outside the band is a peak)."""
    wn, zeta = 2 * math.pi * 3.0, 0.03
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.linspace(0, 12, 120001)
    x = np.exp(-zeta * wn * t) * np.cos(wd * t - math.atan2(zeta, math.sqrt(1 - zeta**2))) / math.sqrt(1 - zeta**2)
    measured = metrics.measured_settling_time(t, x, 0.0)
    assert measured == pytest.approx(metrics.settling_time(wn, zeta), abs=math.pi / wd)


def test_relative_change_eq_1_4_2():
    assert metrics.relative_change_pct(4, 5) == pytest.approx(-20.0)


def test_objective_s_window_is_the_last_three_quarters():
    t = np.linspace(0, 20, 1001)
    v = np.where(t >= 5, 1.0, 100.0)
    # |v| = 1 over the last 750 samples: S = t_end * 1
    assert metrics.objective_s(t, v) == pytest.approx(20.0)
    assert metrics.travelled_distance(t, v) == pytest.approx(15.0, rel=1e-3)


def test_same_inputs_same_numbers():
    a = evaluate(load_design("updated"), 2)
    b = evaluate(load_design("updated"), 2)
    assert a.objective_s_mm == b.objective_s_mm
    np.testing.assert_array_equal(a.frequencies_hz, b.frequencies_hz)
