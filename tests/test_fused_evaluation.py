"""evaluate's fast path (one generated function for M and the Jacobians, one LU solve with a
Cholesky proof, LAPACK's dgeev called directly) gives the results of the reference path
(the separate generated functions, check_mass_matrix, state_matrix, numpy.linalg.eigvals,
modal_properties).

Tolerance: 1e-12 relative everywhere (the task's bound). The two paths do the same
arithmetic, so on one platform they agree to the last bit; the tolerance only leaves room
for numpy's and scipy's LAPACK builds to differ in rounding on another platform. It is
tight: a rounding-level change of M alone (another grouping of its common subexpressions,
1e-17 relative in the entries) moved the damping ratios of designs like these by up to
3e-12 relative while this path was written.
"""

import math
import warnings

import numpy as np
import pytest

from microscope_support import evaluate, load_design
from microscope_support.design import variable_table
from microscope_support.dynamics import analysis, findings, metrics
from microscope_support.dynamics.evaluation import Result, force_vector
from microscope_support.model import codegen
from microscope_support.model.loads import thesis_load
from microscope_support.model.matrices import POINTS, StandMatrices, model_parameters, stand_matrices
from microscope_support.model.naming import DAMPING_NAMES, STIFFNESS_NAMES

RTOL = 1e-12
_MIC = POINTS.index("Microscope")


def _study_design(rng):
    """A design with every study variable drawn inside its chapter 4 study range."""
    values = {}
    for name, row in variable_table().iterrows():
        if row["study_mode"] in ("relative", "absolute"):
            values[name] = float(rng.uniform(row["study_min"], row["study_max"]))
    for body in "1234":  # principal inertias obey the triangle inequality
        names = (f"{body}-Ixx", f"{body}-Iyy", f"{body}-Izz")
        small = sorted(values[n] for n in names)
        largest = max(names, key=values.get)
        values[largest] = min(values[largest], small[0] + small[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # outside the practical ranges on purpose
        return load_design().with_values(values)


def _designs():
    rng = np.random.default_rng(16)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        heavy = load_design().with_values(Mmic=1e6)  # settles after S's window: a warning
        pushed = load_design().with_values(Fz=-1e9)  # beyond the linear range: a force error
    return [load_design(), load_design("updated"), heavy, pushed] + [_study_design(rng) for _ in range(6)]


DESIGNS = _designs()
CONFIGURATIONS = (1, 2, 3, 4, 5, 6, {"axis1": -1.2, "axis2": -0.4, "axis3": 0.3}, None)


def _reference(design, configuration):
    """The computation of evaluate before the fast path, step by step."""
    functions = codegen.generated_functions()
    params = model_parameters(design, configuration)
    mass = functions["mass_matrix"](*params)
    jacobians = functions["point_jacobians"](*params).reshape(len(POINTS), 3, 12)
    stiffness = np.diag([design[n] for n in STIFFNESS_NAMES])
    damping = np.diag([design[n] for n in DAMPING_NAMES])
    validity_findings = findings.mass_matrix_findings(mass, configuration, analysis.check_mass_matrix(mass))
    assert not validity_findings
    eigenvalues = np.linalg.eigvals(analysis.state_matrix(mass, damping, stiffness))
    f, z, _, _ = analysis.modal_properties(eigenvalues)
    force = np.array([design["Fx"], design["Fy"], design["Fz"]])
    static = (jacobians[_MIC].T @ force) / np.diag(stiffness)
    first = int(np.nonzero(z < 1)[0][0])
    return {
        "mass": mass,
        "jacobians": jacobians,
        "eigenvalues": np.sort_complex(eigenvalues),
        "frequencies_hz": f,
        "damping_ratios": z,
        "static_coordinates": static,
        "static_deflection_mm": float(force @ (jacobians[_MIC] @ static)) / np.linalg.norm(force) * 1e3,
        "first_mode": first,
        "settling_time_s": metrics.settling_time(2 * math.pi * f[first], z[first]),
    }


def _close(actual, expected, what):
    actual, expected = np.asarray(actual), np.asarray(expected)
    scale = np.max(np.abs(expected))  # relative to the largest entry (matrices hold zeros)
    np.testing.assert_allclose(actual, expected, rtol=RTOL, atol=RTOL * scale, err_msg=what)


@pytest.mark.parametrize("configuration", CONFIGURATIONS, ids=str)
def test_evaluate_equals_the_reference_path(configuration):
    for index, design in enumerate(DESIGNS):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = evaluate(design, configuration)
        expected = _reference(design, configuration)
        what = f"design {index}, configuration {configuration}"
        _close(result.matrices.mass, expected["mass"], f"M, {what}")
        _close(result.matrices.point_jacobians, expected["jacobians"], f"J, {what}")
        _close(np.sort_complex(result.eigenvalues), expected["eigenvalues"], f"eigenvalues, {what}")
        for name in ("frequencies_hz", "damping_ratios", "static_coordinates"):
            np.testing.assert_allclose(
                getattr(result, name), expected[name], rtol=RTOL, atol=0, err_msg=f"{name}, {what}"
            )
        assert result.first_mode == expected["first_mode"], what
        assert result.settling_time_s == pytest.approx(expected["settling_time_s"], rel=RTOL, abs=0), what
        assert result._static_deflection_mm == pytest.approx(expected["static_deflection_mm"], rel=RTOL, abs=0), what


def test_the_findings_are_those_of_the_reference_path():
    """The validity check still runs on every evaluate: the heavy microscope warns that S's
    window cut the response, the pushed design is beyond the linear range, the thesis's
    design has no finding."""
    kinds = []
    for design in DESIGNS[:4]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            kinds.append([f.kind for f in evaluate(design, 4).findings])
    assert kinds == [[], [], ["not_settled_in_window"], ["linear_range"]]


def test_the_fused_generated_function_equals_the_separate_ones():
    """codegen.stand_system (M and every point's Jacobian from one flat tuple) against the
    lambdified mass_matrix and point_jacobians, at random parameters as well as designs."""
    functions = codegen.generated_functions()
    fused = codegen.stand_system()
    rng = np.random.default_rng(7)
    for _ in range(5):
        params = tuple(rng.uniform(0.2, 1.5, len(model_parameters(load_design()))))
        mass, jacobians = fused(*params)
        _close(mass, functions["mass_matrix"](*params), "M")
        _close(jacobians, functions["point_jacobians"](*params).reshape(len(POINTS), 3, 12), "J")


def test_matrices_without_the_quick_proof_take_the_exact_checks_with_the_same_results():
    """A stiffness matrix with an off-diagonal entry of 0.0 is still diagonal; one with a tiny
    coupling is not: it takes the general solve and the eigenvalue check of M."""
    design = load_design()
    m = stand_matrices(design, 4)
    args = (design, 4)
    rest = (force_vector(design, None), thesis_load(), 20.0, 0.02, "force_direction")
    coupled = m.stiffness.copy()
    coupled[0, 1] = coupled[1, 0] = 1e-9 * coupled[0, 0]
    general = StandMatrices(m.mass, coupled, m.damping, m.point_jacobians, m.parameters)
    result = Result(*args, general, *rest)
    eigenvalues = np.linalg.eigvals(analysis.state_matrix(m.mass, m.damping, coupled))
    f, z, _, _ = analysis.modal_properties(eigenvalues)
    np.testing.assert_allclose(result.frequencies_hz, f, rtol=RTOL, atol=0)
    np.testing.assert_allclose(result.damping_ratios, z, rtol=RTOL, atol=0)
    # A mass matrix that is not positive definite is refused by the validity check's words.
    broken = m.mass.copy()
    broken[0, 0] = -1.0
    with pytest.raises(findings.ValidityError, match="not positive definite"):
        Result(*args, StandMatrices(broken, m.stiffness, m.damping, m.point_jacobians, m.parameters), *rest)


def test_the_quick_proof_refuses_what_check_mass_matrix_refuses():
    """diagonal_state_matrix gives None (the exact checks then decide) for a mass matrix that
    is indefinite, singular to working precision or not symmetric; otherwise the state
    matrix of state_matrix."""
    ones = np.ones(2)
    assert analysis.diagonal_state_matrix(np.diag([1.0, -1.0]), ones, ones) is None
    assert analysis.diagonal_state_matrix(np.diag([1.0, 1e-14]), ones, ones) is None
    assert analysis.diagonal_state_matrix(np.array([[2.0, 1.0], [0.0, 2.0]]), ones, ones) is None
    mass = np.array([[2.0, 0.5], [0.5, 1.0]])
    expected = analysis.state_matrix(mass, np.diag([0.1, 0.2]), np.diag([3.0, 4.0]))
    _close(analysis.diagonal_state_matrix(mass, np.array([0.1, 0.2]), np.array([3.0, 4.0])), expected, "A")


def test_eigenvalues_are_numpys():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(24, 24))
    _close(np.sort_complex(analysis.eigenvalues(a)), np.sort_complex(np.linalg.eigvals(a)), "eigenvalues")
    symmetric = a + a.T  # real eigenvalues: a real array, as numpy gives
    assert analysis.eigenvalues(symmetric).dtype == np.linalg.eigvals(symmetric).dtype == np.float64
    with pytest.raises(np.linalg.LinAlgError):
        analysis.eigenvalues(np.full((2, 2), np.nan))
