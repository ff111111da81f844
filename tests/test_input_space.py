"""Every public analysis, for designs anywhere in the allowed input space (issue 13).

Hypothesis draws designs over the *allowed* range of every design variable
(:func:`microscope_support.design.allowed_range`, the ranges :class:`~microscope_support.Design`
accepts), not only chapter 4's study ranges, in both readings of the thesis text:

- stiffnesses, masses, lengths and inertias (> 0, no upper bound): the thesis value times
  10^u with u anywhere in [-6, 6] (twelve decades: from a joint that is almost free to one
  that is almost rigid, from a 10 mg microscope to a 10 t one);
- the joints' damping (>= 0): exactly 0 (an undamped joint) or the thesis value times 10^u;
- centres of mass: anywhere in [0, 1] of the link (both ends included);
- the axis angles anywhere in their ranges of Table 4.13, the Support's inclination in
  (-pi/2, pi/2), the force's components 0 or +-10^u N (all three zero: refused), the
  microscope's offset in [-0.5, 0.5] m and its inertia ratios in (0, 100];
- principal inertias drawn inside the triangle inequality most of the time (outside it the
  design is refused, which is checked too).

Each draw changes a random subset of the variables (hypothesis shrinks towards the thesis's
design). Every public analysis is then called, and each call must either

- return a result whose numbers are finite, except where the analysis's docstring says a
  value is not defined (NaN) or does not settle (infinity), or
- raise the package's own error (a ``ValueError`` subclass defined in ``microscope_support``:
  ``DesignError``, ``DamperError``, ``SettlingError``, ...) with a message that names the
  cause;

never a numpy broadcast error, an ``IndexError``, a ``LinAlgError``, a
``ZeroDivisionError``, a ``TypeError`` or an overflow warning turned into a crash. The
examples are derandomised (tests/conftest.py): the same designs on every run. The number of
examples per property is :data:`EXAMPLES` (override with ``INPUT_SPACE_EXAMPLES=...``); the
studies and the robust cases take half as many. ``pytest -s`` prints how many calls each
analysis got and how they ended.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections import Counter

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from microscope_support import evaluate, load_design
from microscope_support.damper import robust
from microscope_support.damper import stand_damper
from microscope_support.damper.parameters import DIRECTIONS
from microscope_support.design import PracticalRangeWarning, READINGS, allowed_range, variable_names, variable_table
from microscope_support.dynamics import engine, settling
from microscope_support.dynamics.performance import configuration_performance, mean_settling_time_s
from microscope_support.studies import sweeps

EXAMPLES = int(os.environ.get("INPUT_SPACE_EXAMPLES", "30"))

#: Decades of the positive variables around their thesis values.
DECADES = 6.0

#: Calls made and how they ended, by analysis (printed at the end of the module with -s).
TALLY: Counter = Counter()

_INERTIA = {body: (f"{body}-Ixx", f"{body}-Iyy", f"{body}-Izz") for body in "1234"}
_MIC_RATIOS = ("mic_inertia_ratio_x", "mic_inertia_ratio_z")


# --------------------------------------------------------------------------- strategies
def _scaled(value: float):
    """The thesis value times 10^u, u in [-DECADES, DECADES]."""
    return st.floats(-DECADES, DECADES).map(lambda u: float(value * 10.0**u))


def _variable_strategy(name: str, value: float):
    """Values inside the allowed range of one variable (module docstring)."""
    low, high, low_open, high_open, _ = allowed_range(name)
    group = variable_table()["group"].get(name, "model")
    if group == "damping":
        return st.one_of(st.just(0.0), _scaled(value))
    if group == "force":
        magnitude = st.floats(-3.0, 4.0).map(lambda u: 10.0**u)
        return st.one_of(st.just(0.0), st.tuples(st.sampled_from((-1.0, 1.0)), magnitude).map(lambda s: s[0] * s[1]))
    if math.isinf(high) and low == 0.0 and low_open:
        return _scaled(value)
    return st.floats(low, high, exclude_min=low_open, exclude_max=high_open, allow_nan=False)


#: Whether a link's drawn inertias are brought inside the triangle inequality: 19 times in 20
#: (hypothesis favours the first element).
_REPAIR = st.sampled_from([True] * 19 + [False])


def _third_side(a: float, b: float):
    """A third principal inertia c with the triangle inequality for (a, b, c): c in
    [|a - b|, a + b], a margin of 1e-6 min(a, b) inside (at |a - b| exactly, b + c rounds below
    a); where rounding leaves no room, c = max(a, b)."""
    margin = 1e-6 * min(a, b)
    low, high = abs(a - b) + margin, a + b - margin
    return st.floats(low, high) if low < high else st.just(max(a, b))


@st.composite
def designs(draw, readings=READINGS):
    """A design anywhere in the allowed input space (module docstring), or None where the
    drawn values are refused by :class:`Design` (then the refusal itself is checked)."""
    reading = draw(st.sampled_from(readings))
    base = load_design(reading)
    changed = {}
    names = [n for n in variable_names() if n not in _MIC_RATIOS]
    for name in names:
        if draw(st.booleans()):
            changed[name] = draw(_variable_strategy(name, base[name]))
    # Principal inertias: mostly inside the triangle inequality (the third between the
    # difference and the sum of the other two); sometimes left as drawn.
    for triple in _INERTIA.values():
        if any(n in changed for n in triple) and draw(_REPAIR):
            a = changed.get(triple[0], base[triple[0]])
            b = changed.get(triple[1], base[triple[1]])
            changed[triple[2]] = draw(_third_side(a, b))
    if draw(st.booleans()):
        rx = draw(st.floats(0.0, 100.0, exclude_min=True))
        changed["mic_inertia_ratio_x"] = rx
        changed["mic_inertia_ratio_z"] = draw(_third_side(rx, 1.0).map(lambda z: min(z, 100.0)))
    return reading, changed


def _make_design(reading: str, changed: dict):
    """The design, or None after checking that the refusal names a variable."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        try:
            design = load_design(reading).with_values(changed)
        except Exception as error:  # noqa: BLE001 - checked right here
            _check_refusal("Design", error)
            assert "inertia" in str(error) or "force" in str(error), str(error)
            return None
    TALLY[("Design", f"result ({reading})")] += 1
    return design


# --------------------------------------------------------------------------- checks
_GENERIC = re.compile(
    r"operands could not be broadcast|index \d+ is out of bounds|singular matrix|"
    r"division by zero|must be real number|unsupported operand|object is not|"
    r"array must not contain infs or NaNs|did not converge|zero-size array"
)


def _check_refusal(what: str, error: BaseException) -> None:
    """``error`` is the package's own, with a message naming the cause."""
    cls = type(error)
    assert isinstance(error, ValueError) and cls.__module__.startswith("microscope_support"), (
        f"{what} raised {cls.__module__}.{cls.__name__}: {error} (not an error of the package)"
    )
    message = str(error)
    assert len(message) >= 20 and not _GENERIC.search(message), f"{what}: unhelpful message {message!r}"
    TALLY[(what, f"refused: {cls.__name__}")] += 1


def call(what: str, function, *args, **kwargs):
    """``function(*args, **kwargs)``, or None if it raised the package's own error (checked).

    numpy's floating-point warnings are errors here: an overflow or an invalid operation
    that the package does not handle itself would give a silent NaN or infinity.
    """
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            out = function(*args, **kwargs)
    except Exception as error:  # noqa: BLE001 - what it is, is the test
        _check_refusal(what, error)
        return None
    TALLY[(what, "result")] += 1
    return out


def finite(what: str, values, allow_inf: bool = False, allow_nan: bool = False) -> None:
    array = np.asarray(values, dtype=complex if np.iscomplexobj(values) else float)
    parts = (array.real, array.imag) if np.iscomplexobj(array) else (array,)
    for part in parts:
        bad = ~np.isfinite(part)
        if allow_inf:
            bad &= ~np.isinf(part)
        if allow_nan:
            bad &= ~np.isnan(part)
        assert not bad.any(), f"{what}: not finite where defined: {part[bad][:5]}"


def _frame_finite(what: str, frame: pd.DataFrame, **allow) -> None:
    numbers = frame.select_dtypes(include=[np.number, "complex"])
    finite(what, numbers.to_numpy(), **{k: v for k, v in allow.items() if k != "inf_columns"})
    for column in allow.get("inf_columns", ()):
        finite(f"{what}[{column}]", frame[column].to_numpy(dtype=float), allow_inf=True)


def check_result(result, where: str) -> None:
    """Every public part of a Result (or DamperResult)."""
    n = result.matrices.mass.shape[0]
    finite(f"{where} frequencies_hz", result.frequencies_hz)
    finite(f"{where} damping_ratios", result.damping_ratios)
    assert result.frequencies_hz.shape == result.damping_ratios.shape
    assert len(result.frequencies_hz) <= n
    assert np.all(result.damping_ratios >= 0)
    assert result.damping_ratios[result.first_mode] < 1
    finite(f"{where} first mode", [result.first_frequency_hz, result.first_damping_ratio])
    if result.within_linear_range:
        finite(f"{where} static deflection", [result.static_deflection_mm])
    else:
        # Beyond the linear range the force-dependent parts refuse, naming a stiffness and the
        # force (microscope_support.validity); they never give a number.
        from microscope_support.validity import ValidityError

        for part in ("static_deflection_mm", "static_deflections_mm", "objective_s_mm"):
            with pytest.raises(ValidityError, match="beyond the linear range") as refused:
                getattr(result, part)
            assert any(name.startswith("T") for name in refused.value.findings[0].variables)
        assert any("linear range" in w for w in result.warnings)
    # eq. 1.4.1 gives infinity only for an undamped first mode (the docstring's "never settles").
    assert math.isfinite(result.settling_time_s) or result.first_damping_ratio <= 1e-12
    assert result.settling_time_s > 0
    repr(result)
    modes = call(f"{where} modes", lambda: result.modes)
    if modes is not None:
        assert len(modes) == len(result.frequencies_hz)
        finite(f"{where} modes", modes.drop(columns="mode").to_numpy())
    deflections = call(f"{where} static_deflections_mm", lambda: result.static_deflections_mm)
    if deflections is not None:
        finite(f"{where} static deflections", deflections.to_numpy())
    shapes = call(f"{where} mode_shape_table", result.mode_shape_table)
    if shapes is not None:
        finite(f"{where} mode shapes", shapes.to_numpy())
        if modes is not None:
            # one mode numbering: mode k of the shapes is mode k of Result.modes
            np.testing.assert_allclose(
                shapes.attrs["frequencies_hz"], modes["undamped_natural_frequency_hz"], rtol=1e-6
            )
        if shapes.shape[1]:
            finite(
                f"{where} mode displacements",
                call(f"{where} mode_displacements", result.mode_displacements, 1).to_numpy(),
            )
    response = call(f"{where} response", result.response)
    if response is not None:
        assert response.displacement.shape == (3, response.time_s.size)
        finite(f"{where} response", [response.displacement, response.velocity])
    s = call(f"{where} objective_s_mm", lambda: result.objective_s_mm)
    if s is not None:
        finite(f"{where} S", s)
        assert s >= 0
    summary = call(f"{where} summary", result.summary)
    if summary is not None:
        for key, value in summary.items():
            finite(f"{where} summary[{key}]", value, allow_inf=(key == "settling_time_s"))
        frame = call(f"{where} to_frame", result.to_frame)
        assert list(frame.columns) == list(summary)
    times = call(f"{where} settling_times", settling.settling_times, result)
    if times is not None:
        for key, value in times.items():
            # nan: no participating underdamped mode; inf: not within the simulated window.
            finite(
                f"{where} settling time {key}",
                value,
                allow_inf=True,
                allow_nan=key in ("least_damped_participating", "slowest_participating"),
            )
            assert not value < 0


# --------------------------------------------------------------------------- properties
#: A failing draw is reported as it is; ``INPUT_SPACE_SHRINK=1`` shrinks it first (for a design
#: of sixty variables that takes minutes).
_PHASES = (
    tuple(Phase) if os.environ.get("INPUT_SPACE_SHRINK", "0") == "1" else tuple(p for p in Phase if p != Phase.shrink)
)
common = settings(max_examples=EXAMPLES, deadline=None, phases=_PHASES, suppress_health_check=[HealthCheck.too_slow])


@common
@given(designs(), st.integers(1, 6))
def test_evaluate_and_every_part_of_its_result(drawn, configuration):
    design = _make_design(*drawn)
    if design is None:
        return
    result = call("evaluate", evaluate, design, configuration)
    if result is not None:
        check_result(result, f"evaluate(configuration={configuration})")


@common
@given(
    designs(), st.sampled_from([None, {"axis1": 0.3, "axis3": -0.2}]), st.sampled_from(["force_direction", "magnitude"])
)
def test_evaluate_with_own_angles_and_velocity_measures(drawn, configuration, measure):
    design = _make_design(*drawn)
    if design is None:
        return
    result = call("evaluate(angles)", evaluate, design, configuration, velocity_measure=measure)
    if result is not None:
        s = call("evaluate(angles) S", lambda: result.objective_s_mm)
        assert s is None or (math.isfinite(s) and s >= 0)
        distance = call("evaluate(angles) travelled distance", lambda: result.travelled_distance_mm)
        assert distance is None or (math.isfinite(distance) and distance >= 0)


@settings(common, max_examples=max(EXAMPLES // 2, 5))
@given(designs())
def test_configuration_performance(drawn):
    design = _make_design(*drawn)
    if design is None:
        return
    table = call("configuration_performance", configuration_performance, design)
    if table is not None:
        assert list(table.index) == [1, 2, 3, 4, 5, 6]
        _frame_finite("configuration_performance", table.drop(columns="settling_time_s"))
        finite("configuration_performance settling", table["settling_time_s"], allow_inf=True)
        mean = call("mean_settling_time_s", mean_settling_time_s, design)
        assert mean is not None and (math.isinf(mean) or math.isclose(mean, table["settling_time_s"].mean()))


_STUDY = list(sweeps.study_variables().index)


@settings(common, max_examples=max(EXAMPLES // 2, 5))
@given(
    designs(), st.lists(st.sampled_from(_STUDY), min_size=2, max_size=2, unique=True), st.sampled_from([(4,), (1, 4)])
)
def test_a_small_study_and_the_batch_engine(drawn, variables, configurations):
    """``one_at_a_time`` (2 levels of 2 variables) around the drawn design and
    ``evaluate_rows`` on the design itself, vectorised and one by one (the reference)."""
    design = _make_design(*drawn)
    if design is None:
        return
    study = call("one_at_a_time", sweeps.one_at_a_time, variables, 2, configurations, design, progress=False)
    if study is not None:
        assert len(study) == 2 * 2 * len(configurations)
        numbers = study.select_dtypes(include=[np.number])
        # NaN where eq. 1.4.1 has no first mode (the docstring); never infinite except t_s.
        finite("one_at_a_time", numbers.drop(columns=[c for c in numbers if "settling" in c]), allow_nan=True)
    names = variable_names()
    row = np.array([[design[n] for n in names]])
    fast = call("evaluate_rows", engine.evaluate_rows, names, row, list(configurations), design.reading)
    slow = call(
        "evaluate_rows(reference)",
        engine.evaluate_rows,
        names,
        row,
        list(configurations),
        design.reading,
        vectorised=False,
    )
    assert (fast is None) == (slow is None)
    if fast is not None:
        assert fast.shape == slow.shape == (1, len(configurations), len(engine.MEASURES))
        finite("evaluate_rows", fast, allow_inf=True, allow_nan=True)
        # Where both define a measure they agree (same model, two code paths).
        both = np.isfinite(fast) & np.isfinite(slow)
        np.testing.assert_allclose(fast[both], slow[both], rtol=1e-6, atol=1e-9)
        # The vectorised path leaves undefined only what eq. 1.4.1 does not define.
        for k, configuration in enumerate(configurations):
            result = call("evaluate (engine check)", evaluate, design, configuration)
            if result is not None:
                assert np.isfinite(fast[0, k, 2:4]).all(), (configuration, fast[0, k])
                # the static deflection (and S) exactly where the design is inside the linear range
                assert np.isfinite(fast[0, k, 4]) == result.within_linear_range, (configuration, fast[0, k])


@common
@given(
    designs(),
    st.integers(1, 6),
    st.one_of(st.just(0.0), st.floats(-3.0, 2.0).map(lambda u: 10.0**u)),
    st.floats(-2.0, 2.0).map(lambda u: 10.0**u),
    st.one_of(st.just(0.0), st.floats(0.0, 2.0)),
    st.sampled_from(sorted(DIRECTIONS)),
)
def test_the_stand_with_a_damper(drawn, configuration, m2_kg, f2_hz, zeta2, directions):
    """``evaluate_with_damper`` for any damper the parameters allow (m2 >= 0 kg, f2 > 0 Hz,
    zeta2 >= 0): every part of its result and its settling-time definitions."""
    design = _make_design(*drawn)
    if design is None:
        return
    result = call(
        "evaluate_with_damper",
        stand_damper.evaluate_with_damper,
        design,
        configuration,
        m2_kg,
        f2_hz,
        zeta2,
        directions,
    )
    if result is None:
        return
    check_result(result, "evaluate_with_damper")
    table = call("release_table", lambda: result.release_table)
    if table is not None:
        _frame_finite("release_table", table, allow_inf=True)
    for definition in settling.DEFINITIONS:
        value = call(f"DamperResult.settling_time({definition})", result.settling_time, definition)
        assert value is None or not value < 0
    call("first_mode_is_slowest", lambda: result.first_mode_is_slowest)
    summary = call("DamperResult.summary", result.summary)
    if summary is not None:
        finite("damper summary", [v for k, v in summary.items() if k != "settling_time_s"])
    call("frequency_response", stand_damper.frequency_response_mm_per_n, result, np.linspace(0.0, 20.0, 41))


@settings(common, max_examples=max(EXAMPLES // 2, 5))
@given(
    designs(),
    st.floats(-2.0, 1.5).map(lambda u: 10.0**u),
    st.lists(st.integers(1, 6), min_size=1, max_size=2, unique=True),
    st.lists(st.floats(1.0, 50.0), min_size=1, max_size=2, unique=True),
    st.floats(0.5, 10.0),
    st.floats(0.0, 1.0),
    st.sampled_from(sorted(DIRECTIONS)),
)
def test_the_robust_cases(drawn, m2_kg, configurations, masses, f2_hz, zeta2, directions):
    """The worst case of damper/robust.py: the cases, their envelope settling times for a
    tuning, the chunkable grid and the case table."""
    design = _make_design(*drawn)
    if design is None:
        return
    cases = call("robust_cases", robust.robust_cases, design, m2_kg, configurations, masses, directions)
    if cases is None:
        return
    assert len(cases) == len(configurations) * len(masses)
    times = call("case_settling_times", robust.case_settling_times, cases, f2_hz, zeta2)
    if times is not None:
        finite("case_settling_times", times, allow_inf=True)
        assert np.all(times > 0)
        worst = call("worst_case_settling_time", robust.worst_case_settling_time, cases, f2_hz, zeta2)
        assert worst == times.max()
    grid = call(
        "evaluate_case_grid",
        robust.evaluate_case_grid,
        design,
        m2_kg,
        [(f2_hz, zeta2)],
        [(c.configuration, c.microscope_mass_kg) for c in cases],
        directions,
    )
    if grid is not None and times is not None:
        np.testing.assert_array_equal(grid[0], times)
    damper = stand_damper.TunedMassDamper(m2_kg, f2_hz, zeta2, directions)
    table = call(
        "case_table", robust.case_table, damper, design, configurations=configurations, microscope_masses_kg=masses
    )
    if table is not None:
        assert len(table) == len(cases)


def test_every_analysis_was_reached():
    """The draws reach every analysis with a result, not only refusals (run last)."""
    reached = {what for (what, outcome) in TALLY if outcome == "result"}
    if not reached:
        pytest.skip("run with the property tests of this module")
    for what in (
        "evaluate",
        "configuration_performance",
        "one_at_a_time",
        "evaluate_rows",
        "evaluate_with_damper",
        "robust_cases",
        "case_settling_times",
    ):
        assert what in reached, f"{what}: no draw gave a result ({sorted(TALLY.items())})"
    designs_drawn = sum(n for (w, o), n in TALLY.items() if w == "Design")
    calls = sum(n for (w, o), n in TALLY.items() if w != "Design")
    refused = sum(n for (w, o), n in TALLY.items() if w != "Design" and o.startswith("refused"))
    print(
        f"\ninput space: {designs_drawn} designs drawn, {calls} calls of the analyses ({refused} refused "
        f"with the package's error):",
        ", ".join(f"{w} {o} x{n}" for (w, o), n in sorted(TALLY.items())),
    )


# --------------------------------------------------------------------------- what the draws found
# (dynamics/analysis.py, fixed; each test below failed before the fix)
from microscope_support.dynamics import analysis  # noqa: E402


def test_a_fast_heavily_damped_mode_does_not_overflow_the_response():
    """1-Iyy = 0.0043 kg m^2 (a thousandth of the thesis's) in configuration 1: a mode so fast and
    damped that exp(lambda dt) is 1e-300 or less; the uniform-grid recurrence divided by it and
    overflowed ("overflow encountered in divide")."""
    design = _make_design("literal", {"1-Iyy": 0.0043})
    result = evaluate(design, 1)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        response = result.response()
        s = result.objective_s_mm
    finite("response", [response.displacement, response.velocity])
    assert math.isfinite(s) and s > 0


def test_exp_outer_on_a_uniform_grid_matches_the_direct_exponential():
    lam = np.array([-1e5 + 3j, -0.5 + 20j, -2.0, -4e4 - 1e3j])
    tau = np.linspace(0.0, 20.0, 1001)
    with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        fast = analysis._exp_outer(lam, tau)
    np.testing.assert_allclose(fast, np.exp(lam[:, None] * tau), rtol=1e-12, atol=1e-300)


def test_an_undamped_mode_has_a_damping_ratio_of_zero_not_minus_rounding():
    """Zero joint damping gives eigenvalues whose real parts are +-1e-16 |lambda| from rounding;
    the damping ratio read -4.8e-7 for a design of the draws."""
    lam = np.array([1e-9 + 10j, 1e-9 - 10j, -0.5 + 30j, -0.5 - 30j, -1e3, -2e3])
    f, z, _, reps = analysis.modal_properties(lam)
    assert np.all(z >= 0) and z[0] == 0.0
    assert np.all(reps.real <= 0)


def test_a_growing_mode_beyond_rounding_is_refused():
    with pytest.raises(analysis.ModelError, match="real part"):
        analysis.passive_eigenvalues(np.array([0.5 + 10j, 0.5 - 10j, -1.0 + 2j]))
    lam = analysis.passive_eigenvalues(np.array([1e-12 + 10j, 3e-12 + 0j, -1.0 + 2j]))
    assert lam[0] == 10j and lam[1] == -3e-12


def test_a_mass_matrix_singular_to_working_precision_is_refused_by_name():
    mass = np.diag([1.0, 1e-14])
    with pytest.raises(analysis.ModelError, match="mass matrix is singular to working precision"):
        analysis.state_matrix(mass, np.eye(2), np.eye(2))
    stack = np.stack([np.eye(2), mass])
    with pytest.raises(analysis.ModelError, match="system 1 of a stack of 2"):
        analysis.state_matrix(stack, np.eye(2), np.eye(2))
    analysis.state_matrix(np.diag([1.0, 1e-11]), np.eye(2), np.eye(2))  # within the limit


def test_an_absurd_design_is_refused_by_evaluate_not_a_linalg_error():
    """A 15,000 t Support of 546 km with a 79 t microscope: the mass matrix is singular to
    working precision in configuration 2 (LinAlgError "Singular matrix") and has a condition
    number of 1e20 in configuration 1 (eigenvalues with real parts of +511 1/s, a response that
    overflowed)."""
    design = _make_design(
        "updated",
        {
            "M2": 15339400.0,
            "Mmic": 78920.0,
            "L2": 546400.0,
            "L3": 52140.0,
            "3-Ixx": 1.82084,
            "3-Iyy": 0.000165,
            "3-Izz": 1.82085,
        },
    )
    for configuration in (1, 2):
        with pytest.raises(analysis.ModelError, match="orders of magnitude"):
            evaluate(design, configuration)


def test_the_measures_refuse_what_they_do_not_define_with_the_packages_error():
    from microscope_support.dynamics import metrics

    for call_, match in (
        (lambda: metrics.settling_time(10.0, 1.0), "damping_ratio"),
        (lambda: metrics.settling_time(0.0, 0.1), "natural_frequency_rad_s"),
        (lambda: metrics.relative_change_pct(1.0, 0.0), "old"),
        (lambda: metrics.objective_s(np.zeros(3), np.zeros(3)), "N = 750"),
        (lambda: metrics.measured_settling_time([0.0, 1.0], [0.0, 0.0], 0.0), "zero"),
    ):
        with pytest.raises(metrics.MeasureError, match=match) as caught:
            call_()
        _check_refusal("metrics", caught.value)


# --------------------------------------------------------------------------- found elsewhere
# Failing until the modules named are fixed (they belong to other parts of the package).
_NANOGRAM_YOKE = {"Mmic": 1e-9, "Imic": 1e-12, "M4": 1e-9, "4-Ixx": 1e-12, "4-Iyy": 1e-12, "4-Izz": 1e-12}


def test_evaluate_rows_gives_the_same_vectorised_or_not_for_a_design_the_model_cannot_analyse():
    """dynamics/engine.py: the reference path gives NaN (not defined) for a design whose mass
    matrix is singular to working precision (evaluate raises ModelError, a DesignError); the
    vectorised path must not raise for the whole block (it documents: rows it cannot take are
    evaluated one by one)."""
    design = _make_design("literal", _NANOGRAM_YOKE)
    names = variable_names()
    rows = np.array([[design[n] for n in names], [load_design()[n] for n in names]])
    slow = engine.evaluate_rows(names, rows, [4], vectorised=False)
    assert np.isnan(slow[0]).all() and np.isfinite(slow[1]).all()
    fast = engine.evaluate_rows(names, rows, [4])
    np.testing.assert_array_equal(np.isnan(fast), np.isnan(slow))
    np.testing.assert_allclose(fast[1], slow[1], rtol=1e-9)


def test_the_design_check_names_a_design_the_model_cannot_analyse_for_what_it_is():
    """The design check (microscope_support.validity.design_problems): evaluate refuses the design with ModelError (the mass
    matrix is singular to working precision); the check reported it as "every mode is
    overdamped"."""
    from microscope_support.validity import design_problems

    problems = design_problems(_make_design("literal", _NANOGRAM_YOKE))
    assert problems
    assert not any("overdamped" in p for p in problems), problems
    assert any("precision" in p or "orders of magnitude" in p for p in problems), problems
    assert any("Imic = " in p or "M4 = " in p for p in problems), problems


def test_a_one_at_a_time_study_of_a_variable_whose_value_is_zero():
    """studies/sweeps.py one_at_a_time_table: ``value / design[name]`` divided 0 by 0 for a
    variable the design sets to 0 (an undamped joint, zAy = 0): a RuntimeWarning and a NaN
    relative value. Either the study refuses the variable, naming it (its relative study range
    0.8-1.2 x 0 is empty), or gives the relative value as not defined without a warning."""
    design = _make_design("literal", {"zAy": 0.0})
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            study = sweeps.one_at_a_time(["zAy", "TAy"], 2, (4,), design, objective=False, progress=False)
        except ValueError as error:
            assert "zAy" in str(error), error
            return
    assert len(study) == 4
