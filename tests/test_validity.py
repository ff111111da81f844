"""The library knows its limits (issue 16): the probes a new user ran, each with the
documented behaviour of :mod:`microscope_support.validity`, one sign convention and one
mode numbering."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from microscope_support import evaluate, load_design
from microscope_support.design import PracticalRangeWarning
from microscope_support.dynamics import engine, settling
from microscope_support.validity import (
    LINEAR_ROTATION_LIMIT_RAD,
    ValidityError,
    ValidityWarning,
    check,
    design_problems,
    design_warnings,
    limits,
)

ALL_DAMPING = [f"z{j}{a}" for j in "OABC" for a in "xyz"]


def _design(**values):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        return load_design().with_values(values)


def test_the_thesis_design_has_no_findings_in_any_configuration():
    for reading in ("literal", "updated"):
        for configuration in range(1, 7):
            result = evaluate(load_design(reading), configuration)
            assert result.findings == () and result.warnings == () and result.within_linear_range


def test_a_heavy_microscope_is_answered_with_the_caveat_that_s_window_cut_the_response():
    """Mmic = 1e6 kg: S = 0.363 mm would be "a hundred times better" than the thesis design;
    it is returned only with the warning that the response has not settled in S's window."""
    with pytest.warns(ValidityWarning, match="has not settled inside S's window"):
        result = evaluate(_design(Mmic=1e6), 4)
    assert not result.settled_in_objective_window
    assert result.settling_time_s > settling.default_window_s()
    assert any("eq. 2.1.2" in w for w in result.warnings)


@pytest.mark.parametrize("overrides, stiffness", [({"TAy": 1e-6}, "TAy"), ({"Fz": 1e9}, "TBx")])
def test_a_deflection_beyond_the_linear_range_is_refused_naming_the_limit_and_the_remedy(overrides, stiffness):
    """TAy = 1e-6 N m/rad (18,224,292,787 mm) and Fz = 1e9 N (1.15e8 mm): the force-dependent
    quantities raise; the modes (independent of the force's size) are still given."""
    with pytest.warns(ValidityWarning, match="beyond the linear range"):
        result = evaluate(_design(**overrides), 4)
    assert not result.within_linear_range
    for part in ("static_deflection_mm", "static_deflections_mm", "objective_s_mm"):
        with pytest.raises(ValidityError, match=f"limit {LINEAR_ROTATION_LIMIT_RAD} rad") as refused:
            getattr(result, part)
        finding = refused.value.findings[0]
        assert finding.kind == "linear_range" and stiffness in finding.variables and "Fz" in finding.variables
        assert f"{stiffness} >= " in str(refused.value) and "a force of at most" in str(refused.value)
    with pytest.raises(ValidityError):
        result.summary()
    with pytest.raises(ValidityError):
        result.response()
    assert math.isfinite(result.first_frequency_hz) and math.isfinite(result.settling_time_s)


def test_the_remedies_in_the_message_are_exact():
    """K is diagonal, so q_i = (J^T F)_i / k_i: the stiffness the message names puts the design
    exactly on the limit."""
    (finding,) = check(_design(TAy=1.0), 4)
    minimum = float(finding.message.split("TAy >= ")[1].split(" ")[0])
    inside = evaluate(_design(TAy=minimum * 1.01), 4)
    outside = evaluate(_design(TAy=minimum * 0.95), 4)
    assert inside.within_linear_range and not outside.within_linear_range


def test_an_undamped_stand_warns_that_it_never_settles_with_a_damping_ratio_of_zero():
    with pytest.warns(ValidityWarning, match="never settles"):
        result = evaluate(_design(**{name: 0.0 for name in ALL_DAMPING}), 4)
    assert result.settling_time_s == math.inf
    assert result.first_damping_ratio == 0.0 and math.copysign(1.0, result.first_damping_ratio) == 1.0
    assert not result.settled_in_objective_window


def test_a_zero_force_is_refused_for_what_it_is():
    with pytest.raises(ValidityError, match="held force .* is zero") as refused:
        evaluate(load_design(), 4, force_n=(0.0, 0.0, 0.0))
    assert refused.value.findings[0].kind == "zero_force"
    (problem,) = design_problems(_design(Fz=0.0))
    assert "is zero" in problem and "overdamped" not in problem and "Fz = 0" in problem


def test_the_book_s_check_is_the_library_s():
    from microscope_support.book import parameters

    design = _design(TAy=1e-3, Mmic=0.5)
    assert parameters.check_design({"TAy": 1e-3, "Mmic": 0.5})[0] == design_problems(design)
    assert design_warnings(_design(Mmic=1e6)) and design_problems(_design(Mmic=1e6)) == []


def test_limits_are_json_numbers():
    import json

    found = json.loads(json.dumps(limits()))
    assert found["linear_rotation_limit_rad"] == LINEAR_ROTATION_LIMIT_RAD
    assert found["objective_window_s"] == pytest.approx(14.99)


def test_a_slow_design_is_followed_past_the_thesis_s_window():
    """Settling times follow the response as long as it needs (no inf for a slow design)."""
    result = evaluate(_design(Mmic=200.0), 4)
    envelope = settling.settling_time(result, "envelope")
    measured = settling.settling_time(result, "measured")
    assert envelope > settling.default_window_s() and math.isfinite(envelope)
    assert math.isfinite(measured) and measured <= envelope + 0.02
    # eq. 1.4.1 of the first mode and the envelope agree for a response dominated by it
    assert envelope == pytest.approx(result.settling_time_s, rel=0.2)


def test_the_batch_engine_leaves_undefined_exactly_what_evaluate_refuses():
    names = list(load_design().keys())
    rows = np.array([[_design(**ov)[n] for n in names] for ov in ({}, {"TAy": 1e-6})])
    out = engine.evaluate_rows(names, rows, [4])
    assert np.isfinite(out[0, 0]).all()
    s, ts, f1, zeta, static = out[1, 0]
    assert math.isnan(s) and math.isnan(static)  # force-dependent: not defined
    assert math.isfinite(ts) and math.isfinite(f1) and math.isfinite(zeta)
    reference = evaluate(_design(TAy=1e-6), 4)
    assert f1 == pytest.approx(reference.first_frequency_hz, rel=1e-9)


# --- one sign convention -------------------------------------------------------------


@pytest.mark.parametrize("force", [(0.0, 0.0, -10.0), (10.0, 0.0, 0.0), (0.0, -5.0, 3.0)])
def test_the_plateau_of_the_response_equals_the_static_deflection(force):
    result = evaluate(load_design(), 4, force_n=force)
    plateau = result.response([4.999]).displacement[:, 0] * 1e3
    static = result.static_deflections_mm.loc["Microscope", ["x", "y", "z"]].to_numpy(dtype=float)
    np.testing.assert_allclose(plateau, static, atol=2e-3 * np.max(np.abs(static)))


# --- one mode numbering --------------------------------------------------------------


@pytest.mark.parametrize("overrides", [{}, {"TBx": 2.0e3}], ids=["thesis", "overdamped-mode"])
def test_mode_k_is_the_same_mode_everywhere(overrides):
    """``modes`` (Adams's order), ``mode_shape_table`` and ``mode_displacements(k)`` number
    the modes alike; an overdamped mode keeps its place."""
    for configuration in (1, 4):
        result = evaluate(_design(**overrides), configuration)
        modes = result.modes
        shapes = result.mode_shape_table()
        assert list(shapes.columns) == list(modes["mode"])
        np.testing.assert_allclose(shapes.attrs["frequencies_hz"], modes["undamped_natural_frequency_hz"], rtol=1e-9)
        np.testing.assert_allclose(shapes.attrs["damping_ratios"], modes["damping_ratio"], rtol=1e-6, atol=1e-12)
        m = result.matrices
        for k in modes["mode"]:
            # each shape satisfies the eigenproblem of its mode's eigenvalue
            row = modes.iloc[k - 1]
            lam = 2 * np.pi * complex(row["real_hz"], row["imag_hz"])
            phi = shapes[k].to_numpy()
            residual = (lam**2 * m.mass + lam * m.damping + m.stiffness) @ phi
            scale = np.abs(lam**2) * np.linalg.norm(m.mass) + np.linalg.norm(m.stiffness)
            assert np.linalg.norm(residual) <= 1e-8 * scale, (configuration, k)
            displacement = result.mode_displacements(int(k)).to_numpy()
            expected = np.einsum("pij,j->pi", m.point_jacobians, phi).real
            np.testing.assert_allclose(displacement, expected)


def test_the_thesis_listing_mode_7_is_the_model_s_mode_7():
    """Section 2.2's listing (Adams order): mode 7 is the 100.6 Hz, heavily damped one; the
    model's mode 7 is numbered the same way in its table and its shapes."""
    result = evaluate(load_design(), 1)
    seventh = result.modes.iloc[6]
    assert seventh["mode"] == 7
    assert result.mode_shape_table().attrs["frequencies_hz"][6] == pytest.approx(
        seventh["undamped_natural_frequency_hz"], rel=1e-9
    )
