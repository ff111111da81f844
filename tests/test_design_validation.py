"""Bad input is refused with an error naming the variable, its value and the allowed range."""

import math

import pytest

from microscope_support import DesignError, evaluate, load_design

BASE = load_design()


@pytest.mark.parametrize(
    "name, value, fragments",
    [
        ("M3", 0.0, ["M3", "0", "> 0"]),
        ("M3", -1.0, ["M3", "-1", "> 0"]),
        ("L2", -0.5, ["L2", "> 0"]),
        ("TBx", 0.0, ["TBx", "> 0"]),
        ("3-Iyy", -2.0, ["3-Iyy", "> 0"]),
        ("zAy", -1.0, ["zAy", ">= 0"]),
        ("CoM3", 1.2, ["CoM3", "1.2", "0 <= CoM3 <= 1"]),
        ("CoM1", -0.1, ["CoM1", "0 <= CoM1 <= 1"]),
        ("axis3", math.radians(60), ["axis3", "-20 to 55 deg", "Table 4.13"]),
        ("axis5", math.radians(50), ["axis5", "Table 4.13"]),
        ("TAy", math.nan, ["TAy", "not finite"]),
        ("Mmic", math.inf, ["Mmic", "not finite"]),
        ("Fz", math.nan, ["Fz", "not finite"]),
    ],
)
def test_out_of_range_values_are_refused(name, value, fragments):
    with pytest.raises(DesignError) as info:
        BASE.with_values({name: value})
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, message


def test_unknown_variable_is_refused_with_suggestion():
    with pytest.raises(DesignError, match=r"unknown design variable 'TAY'.*'TAy'"):
        BASE.with_values(TAY=1e5)


def test_missing_variable_is_refused():
    values = dict(BASE)
    del values["TCz"]
    with pytest.raises(DesignError, match="missing.*TCz"):
        type(BASE)(values)


def test_non_number_is_refused():
    with pytest.raises(DesignError, match="'M1' must be a number"):
        BASE.with_values(M1="heavy")


def test_triangle_inequality_of_principal_inertias():
    with pytest.raises(DesignError, match="link 3.*triangle inequality"):
        BASE.with_values({"3-Ixx": 5.0})  # 5.0 > 2.37 + 2.37


def test_configuration_out_of_table_is_refused():
    with pytest.raises(DesignError, match="configuration 7 is not one of"):
        evaluate(BASE, 7)
    with pytest.raises(DesignError, match="axis3"):
        evaluate(BASE, {"axis3": math.radians(-30)})


def test_zero_force_and_bad_force_are_refused():
    with pytest.raises(DesignError, match="force"):
        evaluate(BASE, 4, force_n=(0, 0, 0))
    with pytest.raises(DesignError, match="force_n"):
        evaluate(BASE, 4, force_n=(0, 1))


def test_unknown_reading_is_refused():
    with pytest.raises(DesignError, match="reading 'fitted' is not one of"):
        load_design("fitted")


def test_valid_changes_produce_a_new_design_and_leave_the_old_one():
    with pytest.warns(Warning, match="TAy = 110000 N.m/rad is above its practical range"):
        new = BASE.with_values({"3-Iyy": 2.5}, TAy=1.1e5, Mmic=12.0)
    assert new["TAy"] == 1.1e5 and new["3-Iyy"] == 2.5 and new["Mmic"] == 12.0
    assert BASE["TAy"] == 5.55e4
    assert set(new.changes()) == {"TAy", "3-Iyy", "Mmic"}


# --- inputs as a new user gives them (issue 11) -------------------------------------------

import pydoc
import warnings

import numpy as np
import pandas as pd

from microscope_support import PracticalRangeWarning, variables
from microscope_support.book.parameters import validate_design_overrides


@pytest.mark.parametrize("value", [True, False, np.bool_(True)])
def test_booleans_are_refused_as_numbers(value):
    with pytest.raises(DesignError, match=r"'Mmic' must be a number, got the boolean"):
        BASE.with_values(Mmic=value)


@pytest.mark.parametrize(
    "text, expected", [("1.1e5", 1.1e5), (" 6.0e4 ", 6.0e4), ("60_000", 6.0e4), ("55500", 55500.0)]
)
def test_numeric_strings_are_taken_the_same_in_python_and_in_a_params_file(text, expected):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        from_python = BASE.with_values(TAy=text)
        overrides, errors = validate_design_overrides({"TAy": text})
        assert errors == [] and overrides == {"TAy": expected} and isinstance(overrides["TAy"], float)
        assert from_python["TAy"] == expected == BASE.with_values(**overrides)["TAy"]


@pytest.mark.parametrize(
    "value, fragment",
    [("heavy", "must be a number, got the text"), (True, "booleans are not taken as 0/1"), (None, "got None")],
)
def test_a_params_file_refuses_what_python_refuses(value, fragment):
    _, errors = validate_design_overrides({"Mmic": value})
    assert len(errors) == 1 and f"design.Mmic = {value!r}" in errors[0] and fragment in errors[0], errors
    with pytest.raises(DesignError, match="'Mmic' must be a number"):
        BASE.with_values(Mmic=value)


def test_leaving_the_practical_range_warns_and_names_the_range():
    with pytest.warns(PracticalRangeWarning) as caught:
        design = BASE.with_values(TAy=1e-30)
    message = str(caught[0].message)
    assert "TAy = 1e-30 N*m/rad is below its practical range 55500..66600 N*m/rad" in message
    assert "section 4.3" in message
    assert design["TAy"] == 1e-30  # a warning, not an error
    assert design.practical_range_problems() == [message]
    with pytest.warns(
        PracticalRangeWarning,
        match=r"zAy = 90 N\*m\*s/rad is above its practical range 85 N\*m\*s/rad "
        r"\(the thesis keeps it at its initial value\)",
    ):
        BASE.with_values(zAy=90)


def test_inside_the_practical_range_or_without_one_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", PracticalRangeWarning)
        BASE.with_values(Mmic=12.0, TAy=6.0e4, M3=50.0)  # M3: the thesis gives no practical range


def test_the_package_own_studies_do_not_warn():
    """The library leaves the practical ranges on purpose (damping scaled by 1000 in the
    reading of the damping unit, the studies of section 4.1): only the caller's own
    with_values warns."""
    from microscope_support.thesis.readings import damping_unit_candidates

    with warnings.catch_warnings():
        warnings.simplefilter("error", PracticalRangeWarning)
        table = damping_unit_candidates()
    assert len(table) >= 2
    with pytest.warns(PracticalRangeWarning):
        BASE.with_values(zAy=85.0 * 1000)


def test_repr_shows_the_first_underdamped_mode():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        soft = evaluate(BASE.with_values(TAy=1e-3, Fz=-5e-5), 4)  # joint A nearly free, linear
    assert soft.first_mode >= 1 and soft.damping_ratios[0] >= 1  # mode 0 is overdamped
    text = repr(soft)
    assert f"f1={soft.first_frequency_hz:.3f} Hz" in text and f"zeta1={soft.first_damping_ratio:.4f}" in text
    assert "overdamped mode(s) below it" in text
    assert "4707682" not in text and "f1=0.000" not in text


def test_result_attributes_are_documented_where_help_shows_them():
    text = pydoc.render_doc(type(evaluate(BASE, 4)), renderer=pydoc.plaintext)
    for name in (
        "frequencies_hz",
        "damping_ratios",
        "settling_time_s",
        "static_deflection_mm",
        "objective_s_mm",
        "first_frequency_hz",
        "first_damping_ratio",
        "mode_shape_table",
        "mode_displacements",
        "to_frame",
    ):
        assert name in text, name
    assert "y vertical (up)" in text


def test_summary_has_s_and_to_frame_is_one_row_per_configuration():
    results = [evaluate(BASE, c) for c in (1, 4)]
    summary = results[1].summary()
    assert summary["objective_s_mm"] == results[1].objective_s_mm
    assert set(summary) == {
        "first_frequency_hz",
        "damping_ratio",
        "static_deflection_mm",
        "settling_time_s",
        "objective_s_mm",
    }
    assert all(type(value) is float for value in summary.values())
    table = pd.concat([r.to_frame() for r in results])
    assert list(table.index) == [1, 4] and table.index.name == "configuration"
    assert table.loc[4, "settling_time_s"] == results[1].settling_time_s


def test_mode_shapes_are_labelled_by_coordinate_and_point():
    result = evaluate(BASE, 4)
    shapes = result.mode_shape_table()
    assert list(shapes.index) == ["Ox", "Oy", "Oz", "Ax", "Ay", "Az", "Bx", "By", "Bz", "Cx", "Cy", "Cz"]
    assert list(shapes.columns) == list(range(1, 13)) and shapes.columns.name == "mode"
    np.testing.assert_allclose(shapes.to_numpy(), result.mode_shapes[2])
    assert shapes.attrs["frequencies_hz"][0] == pytest.approx(result.first_frequency_hz)
    points = result.mode_displacements(1)
    assert list(points.columns) == ["x", "y", "z"] and "Microscope" in points.index and "D" in points.index
    for bad in (0, 13, 1.5, True):
        with pytest.raises(DesignError, match=r"mode = .* allowed: an integer 1\.\.12"):
            result.mode_displacements(bad)


def test_variables_lists_units_and_every_range():
    table = variables()
    assert {"TAy", "Mmic", "3-Iyy", "mic_offset"} <= set(table.index)
    row = table.loc["TAy"]
    assert (row["unit"], row["value"], row["practical_max"], row["allowed"]) == (
        "N*m/rad",
        5.55e4,
        6.66e4,
        "TAy > 0 N*m/rad",
    )
    assert row["study_min"] == pytest.approx(0.8 * 5.55e4)
    assert set(variables("stiffness").index) == {f"T{j}{a}" for j in "OABC" for a in "xyz"}
    with pytest.raises(DesignError, match="did you mean 'stiffness'"):
        variables("stifness")


# --- the design check of a build (issue 13): designs the book cannot analyse -------------

from microscope_support.book.chapter_parameters import Chapter  # noqa: E402
from microscope_support.book.parameters import BuildParameterError, resolve_build_parameters  # noqa: E402
from microscope_support.validity import design_problems  # noqa: E402

_ALL_DAMPING = [f"z{j}{a}" for j in "OABC" for a in "xyz"]


def _quiet(**values):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        return BASE.with_values(values)


@pytest.mark.parametrize("reading", ["literal", "updated"])
def test_the_thesis_design_passes_the_design_check(reading):
    assert design_problems(load_design(reading)) == []


def test_a_stand_too_soft_for_the_linear_model_is_refused_naming_the_variables():
    problems = design_problems(_quiet(TAy=1.0e-3, Mmic=0.5))  # issue 13's second what-if
    assert len(problems) == 1
    text = problems[0]
    assert "beyond the linear range of the model" in text and "(limit 0.1 rad" in text
    assert "configurations 1, 2, 3, 4, 5, 6" in text and "joint A rotates" in text and "about y" in text
    assert "TAy = 0.001" in text and "Mmic = 0.5" in text
    # the exact remedies (K is diagonal: the rotation is (J^T F)_i / k_i)
    assert "a force of at most 7.41e-05 N" in text and "TAy >= 135 N*m/rad" in text


def test_an_undamped_stand_never_settles_and_is_answered_with_a_caveat():
    """Inside the model's validity (the book builds it), with the library's warning."""
    from microscope_support.validity import ValidityWarning, design_warnings

    undamped = _quiet(**{name: 0.0 for name in _ALL_DAMPING})
    assert design_problems(undamped) == []
    caveats = design_warnings(undamped)
    assert len(caveats) == 1 and "never settles" in caveats[0]
    assert all(f"{name} = 0" in caveats[0] for name in _ALL_DAMPING)
    with pytest.warns(ValidityWarning, match="never settles"):
        result = evaluate(undamped, 4)
    assert result.settling_time_s == math.inf and result.first_damping_ratio == 0.0
    assert math.copysign(1.0, result.first_damping_ratio) == 1.0  # 0.0, not -0.0


def test_a_stand_with_every_mode_overdamped_is_refused():
    problems = design_problems(_quiet(**{name: 1.0e6 for name in _ALL_DAMPING}))
    assert len(problems) == 1 and problems[0].startswith("configurations 1, 3, 4, 5, 6: every mode is overdamped")
    assert "zAy = 1e+06" in problems[0]


def test_a_mass_matrix_that_is_not_positive_definite_is_refused(monkeypatch):
    from microscope_support.model import matrices

    real = matrices.stand_matrices

    def broken(design, configuration=None, variant=None):
        m = real(design, configuration, variant)
        mass = m.mass.copy()
        mass[0, 0] = -1.0
        return type("Broken", (), {"mass": mass})()

    from microscope_support.dynamics import evaluation

    monkeypatch.setattr(evaluation, "stand_matrices", broken)
    problems = design_problems(_quiet(M2=1e-6))
    assert len(problems) == 1 and "the mass matrix is not positive definite" in problems[0]
    assert "smallest eigenvalue" in problems[0] and "M2 = 1e-06" in problems[0]


def test_a_softer_joint_b_passes_and_its_practical_range_is_a_warning():
    """Issue 13's first what-if (chapter 4 itself studies TBx/2): the book must build it."""
    declarations = {"ch_a": Chapter}  # design_overrides and reading
    resolved = resolve_build_parameters({"design": {"TBx": 2.0e3}}, declarations)
    assert resolved.design_overrides == {"TBx": 2000.0}
    assert (
        len(resolved.design_warnings) == 1
        and "TBx = 2000 N*m/rad is below its practical range" in resolved.design_warnings[0]
    )
    from microscope_support.book.parameters_page import render_build_parameters_page

    page = render_build_parameters_page(resolved, {"ch_a": "A"})
    assert ":::{warning}" in page and "TBx = 2000 N*m/rad is below its practical range 9250..11100 N*m/rad" in page


def test_params_refused_by_the_design_check_name_the_variables():
    declarations = {"ch_a": Chapter}
    with pytest.raises(BuildParameterError) as raised:
        resolve_build_parameters({"design": {"TAy": 1.0e-3, "Mmic": 0.5}}, declarations)
    (message,) = raised.value.messages
    assert message.startswith(
        "design: configurations 1, 2, 3, 4, 5, 6 (worst: configuration 4): the static "
        "deflection under the held force (0, 0, -10) N is beyond the linear range"
    )
    assert "TAy = 0.001" in message and "Mmic = 0.5" in message
