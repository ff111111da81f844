"""Physical properties of the stand model, for random valid designs (hypothesis)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from microscope_support import evaluate, load_design
from microscope_support.dynamics import analysis
from microscope_support.model import derivation
from microscope_support.design import variable_table
from microscope_support.model.matrices import configuration_angles, stand_matrices

from tests import independent_kinematics

BASE = load_design()


@st.composite
def designs(draw):
    """Designs with every study variable drawn inside its chapter 4 study range and
    random configuration angles inside Table 4.13."""
    table = variable_table()
    values = {}
    for name, row in table.iterrows():
        if row["study_mode"] in ("relative", "absolute"):
            values[name] = draw(st.floats(float(row["study_min"]), float(row["study_max"])))
    for name in ("axis1", "axis2", "axis3", "axis4", "axis5", "axis6"):
        lo, hi = table.loc[name, "practical_min"], table.loc[name, "practical_max"]
        values[name] = draw(st.floats(float(lo), float(hi)))
    values["mic_offset"] = draw(st.floats(0.0, 0.1))
    values["mic_inertia_ratio_x"] = ratio_x = draw(st.floats(0.5, 20.0))
    values["mic_inertia_ratio_z"] = draw(st.floats(abs(ratio_x - 1) + 1e-6, ratio_x + 1 - 1e-6))
    # Keep principal inertias physical (triangle inequality): cap the largest.
    for body in "1234":
        names = (f"{body}-Ixx", f"{body}-Iyy", f"{body}-Izz")
        small = sorted(values[n] for n in names)
        largest = max(names, key=values.get)
        values[largest] = min(values[largest], small[0] + small[1])
    return BASE.with_values(values)


def _is_spd(a, tol=1e-10):
    return np.allclose(a, a.T, rtol=0, atol=tol * np.abs(a).max()) and np.linalg.eigvalsh(a).min() > 0


@settings(max_examples=40, deadline=None)
@given(designs())
def test_mass_matrix_symmetric_positive_definite(design):
    m = stand_matrices(design, None)
    assert _is_spd(m.mass)
    for matrix in (m.stiffness, m.damping):
        assert np.array_equal(matrix, matrix.T)
        assert np.linalg.eigvalsh(matrix).min() >= 0


@settings(max_examples=20, deadline=None)
@given(designs(), st.floats(0.3, 3.0))
def test_stiffness_scaling_scales_undamped_frequencies_by_sqrt(design, s):
    m = stand_matrices(design, None)
    f = analysis.undamped_frequencies_hz(m.mass, m.stiffness)
    f_scaled = analysis.undamped_frequencies_hz(m.mass, s * m.stiffness)
    np.testing.assert_allclose(f_scaled, np.sqrt(s) * f, rtol=1e-9)


@settings(max_examples=20, deadline=None)
@given(designs())
def test_compliance_is_symmetric_maxwell_betti(design):
    """Deflection at point P in direction i from a unit force at Q in direction j equals
    the deflection at Q in j from a unit force at P in i."""
    m = stand_matrices(design, None)
    jac = m.point_jacobians
    kinv = 1.0 / np.diag(m.stiffness)
    points = [derivation.POINTS.index(p) for p in ("Microscope", "CoM Arm", "C", "CoM Yoke")]
    for p in points:
        for q in points:
            for i in range(3):
                for j in range(3):
                    u_p_from_q = jac[p, i] @ (kinv * jac[q, j])
                    u_q_from_p = jac[q, j] @ (kinv * jac[p, i])
                    assert u_p_from_q == pytest.approx(u_q_from_p, rel=1e-12, abs=1e-18)
    # ... and it equals the static response computed through a full solve
    q_static = np.linalg.solve(m.stiffness, jac[points[0]].T @ np.array([0, 0, 1.0]))
    assert jac[points[1], 2] @ q_static == pytest.approx(
        jac[points[0], 2] @ np.linalg.solve(m.stiffness, jac[points[1]].T @ np.array([0, 0, 1.0])), rel=1e-10
    )


@settings(max_examples=10, deadline=None)
@given(designs())
def test_undamped_response_conserves_energy(design):
    m = stand_matrices(design, None)
    n = 12
    rng = np.random.default_rng(1)
    q0 = rng.normal(size=n) * 1e-4
    t = np.linspace(0, 2.0, 401)
    identity = np.eye(n)
    r = analysis.free_response(m.mass, np.zeros((n, n)), m.stiffness, q0, np.zeros(n), identity, t)
    energy = 0.5 * np.einsum("it,ij,jt->t", r.velocity, m.mass, r.velocity) + 0.5 * np.einsum(
        "it,ij,jt->t", r.displacement, m.stiffness, r.displacement
    )
    np.testing.assert_allclose(energy, energy[0], rtol=1e-8)
    # With damping the energy only decreases (dE/dt = -q'^T C q' <= 0).
    rd = analysis.free_response(m.mass, m.damping, m.stiffness, q0, np.zeros(n), identity, t)
    e_d = 0.5 * np.einsum("it,ij,jt->t", rd.velocity, m.mass, rd.velocity) + 0.5 * np.einsum(
        "it,ij,jt->t", rd.displacement, m.stiffness, rd.displacement
    )
    assert np.all(np.diff(e_d) <= 1e-12 * e_d[0])


@settings(max_examples=15, deadline=None)
@given(designs())
def test_sympy_mass_matrix_matches_finite_difference_kinematics(design):
    m = stand_matrices(design, None)
    numeric = independent_kinematics.mass_matrix(dict(design))
    np.testing.assert_allclose(m.mass, numeric, rtol=1e-6, atol=1e-6 * np.abs(numeric).max())


@pytest.mark.parametrize("configuration", [1, 2, 3, 4, 5, 6])
def test_sympy_mass_matrix_matches_finite_differences_in_each_configuration(configuration):
    design = BASE.with_values(configuration_angles(configuration))
    numeric = independent_kinematics.mass_matrix(dict(design))
    np.testing.assert_allclose(stand_matrices(design, None).mass, numeric, rtol=1e-6, atol=1e-6 * np.abs(numeric).max())


def test_configuration_numbers_set_the_axis_angles():
    a = evaluate(BASE, 3)
    b = evaluate(BASE.with_values(configuration_angles(3)), None)
    np.testing.assert_allclose(a.frequencies_hz, b.frequencies_hz, rtol=1e-12)


def test_mirror_configuration_gives_the_same_modes():
    """Configuration 1 with the Arm folded to the other side (axis1 = axis2 = +pi/2) is the
    mirror image of axis1 = axis2 = -pi/2; the Base is symmetric (TOx = TOz) so the modes agree."""
    left = evaluate(BASE, {"axis1": -np.pi / 2, "axis2": -np.pi / 2})
    right = evaluate(BASE, {"axis1": np.pi / 2, "axis2": np.pi / 2})
    np.testing.assert_allclose(left.frequencies_hz, right.frequencies_hz, rtol=1e-9)
