"""The identification of Table 4.14's design (issue 9): the generic library
(microscope_support.studies.identification) and its application (thesis.table_4_14).

Tolerances: residuals are in printed digits (0.01 Hz, 0.1 percentage point); the
re-identification must reproduce the committed file's round designs exactly and its
least-squares residuals to 0.05 digit.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from microscope_support.design import load_design
from microscope_support.dynamics.performance import configuration_performance
from microscope_support.studies import identification as idn
from microscope_support.thesis import table_4_14 as t414


# --------------------------------------------------------------------------------------
# Library: generic, on synthetic targets
# --------------------------------------------------------------------------------------


def test_branch_and_bound_matches_brute_force():
    rng = np.random.default_rng(3)
    for trial in range(25):
        m, k = int(rng.integers(3, 9)), int(rng.integers(2, 6))
        jac, y = rng.normal(size=(m, k)), 3 * rng.normal(size=m)
        grids = [np.arange(-int(rng.integers(0, 3)), int(rng.integers(1, 4))) * rng.uniform(0.5, 2) for _ in range(k)]
        for limit in (None, 1, 2):
            got = idn._best_on_grid(y, jac, grids, keep=5, max_changes=limit)
            points = [
                np.array(p) for p in itertools.product(*grids) if limit is None or np.sum(np.abs(p) > 1e-9) <= limit
            ]
            expected = sorted(float(np.sum((y + jac @ p) ** 2)) for p in points)[:5]
            assert np.allclose([c for c, _ in got], expected), (trial, limit)
            for cost, p in got:
                assert cost == pytest.approx(float(np.sum((y + jac @ p) ** 2)))
                assert limit is None or np.sum(np.abs(p) > 1e-9) <= limit


def test_change_and_target_errors_name_the_problem():
    design = load_design()
    with pytest.raises(ValueError, match="'TAy'.*bounds"):
        idn.relative_change(design, "TAy", 10, 0)
    with pytest.raises(ValueError, match="'Tay' is not a design variable"):
        idn.offset_change("Tay", 0, 1, 1, "N*m/rad")
    with pytest.raises(ValueError, match="grid values"):
        idn.Change("M3", ("M3",), (1.0,), -1.0, 0.0, 1.0, "kg", grid=(-1.0, 2.0))
    with pytest.raises(ValueError, match="3 configurations but 2 frequencies"):
        idn.Targets((1, 2, 3), (3.0, 3.1), (2.0, 2.0, 2.0), 0.01, 0.1)
    problem = idn.Problem(
        design, [idn.relative_change(design, "TAy", 0, 50)], idn.Targets((4,), (3.0,), (2.6,), 0.01, 0.1)
    )
    with pytest.raises(ValueError, match="'TAy' = 60 % is outside its bounds 0 .. 50 %"):
        problem.design_of([60.0])


@pytest.fixture(scope="module")
def synthetic():
    """Targets made by a known round design (TAy +20 %, CoM3 -0.1, M3 -3 kg)."""
    design = load_design()
    changes = [
        idn.relative_change(design, "TAy", 0, 50, 10),
        idn.offset_change("CoM3", -0.125, 0, 0.025, "1"),
        idn.offset_change("M3", -5, 1, 1, "kg"),
        idn.relative_change(design, "TOx", 0, 50, 10, ("TOz",)),
    ]
    truth = np.array([20.0, -0.1, -3.0, 0.0])
    dummy = idn.Targets((1, 3, 4, 5), (3.0,) * 4, (3.0,) * 4, 0.01, 0.1)
    made = idn.Problem(design, changes, dummy).predict(truth)[0]
    targets = idn.Targets((1, 3, 4, 5), tuple(made[:4]), tuple(made[4:]), 0.01, 0.1)
    return idn.Problem(design, changes, targets), truth


def test_least_squares_and_discrete_search_recover_a_known_design(synthetic):
    problem, truth = synthetic
    fit = idn.least_squares_fit(problem, starts=2, seed=1)
    assert fit.cost < 1e-6
    assert np.allclose(fit.changes, truth, atol=1e-3 * problem.steps)
    found = idn.discrete_search(problem, anchor=fit.changes, keep=20)
    assert np.allclose(found.changes, truth) and found.cost < 1e-6
    two = idn.discrete_search(problem, keep=20, max_changes=2)
    assert np.sum(np.abs(two.changes) > 0) <= 2 and two.cost > 1.0  # three changes are needed
    # The design the problem builds is the one the single-design path evaluates to the same numbers.
    performance = configuration_performance(problem.design_of(truth), problem.targets.configurations, objective=False)
    assert np.allclose(performance["first_frequency_hz"], problem.targets.first_frequency_hz, atol=1e-9)
    assert np.allclose(performance["damping_ratio_pct"], problem.targets.damping_ratio_pct, atol=1e-9)


def test_singular_values_are_the_residual_change_of_one_step(synthetic):
    problem, _ = synthetic
    middle = (problem.lower + problem.upper) / 2
    values, vectors = idn.sensitivity_svd(problem, middle)
    h = 0.02
    for i, direction in enumerate(vectors.columns):
        v = vectors[direction].to_numpy() * problem.steps
        change = problem.residuals(np.array([middle + h * v, middle - h * v]))
        measured = np.linalg.norm(change[0] - change[1]) / (2 * h)
        assert measured == pytest.approx(values["singular_value"].iloc[i], rel=0.02, abs=0.01)
    assert list(values["uncertainty_steps"]) == pytest.approx(list(idn.ROUNDING_STD / values["singular_value"]))


def test_gauss_newton_refit_and_profile_agree_with_least_squares(synthetic):
    problem, truth = synthetic
    exact = idn.least_squares_fit(problem, starts=1, fixed={"TAy": 30.0}, initial=truth)
    point, cost = idn.gauss_newton_refit(problem, truth, {"TAy": 30.0}, iterations=6)
    assert point[0] == 30.0
    assert cost == pytest.approx(exact.cost, rel=0.02, abs=0.05)
    profile = idn.change_profile(problem, truth, "TAy", [20.0, 30.0], iterations=4)
    assert profile["cost"].iloc[0] < 1e-6
    assert profile["cost"].iloc[1] == pytest.approx(exact.cost, rel=0.02, abs=0.05)


# --------------------------------------------------------------------------------------
# Thesis: Table 4.14
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module", params=["literal", "updated"])
def identification(request):
    return t414.identify(request.param)


def test_committed_file_is_what_the_identification_finds(identification):
    reading = identification.reading
    committed = t414.identified_changes(reading, "identified")
    found = identification.chosen.as_series()
    assert found[found != 0].round(9).to_dict() == committed.round(9).to_dict()
    for n, result in enumerate(identification.path, start=1):
        got = result.as_series()
        assert got[got != 0].round(9).to_dict() == t414.identified_changes(reading, f"round_{n}").round(9).to_dict()
    got = identification.without_arm.as_series()
    assert got[got != 0].round(9).to_dict() == t414.identified_changes(reading, "without_arm").round(9).to_dict()
    p = identification.problem
    stored = t414._change_vector(p, reading, "least_squares")
    assert p.cost(stored)[0] == pytest.approx(identification.fit.cost, rel=1e-3)
    assert np.allclose(p.residuals(stored)[0], identification.fit.residuals, atol=0.05)


def test_identified_design_reproduces_table_4_14_as_reported(identification):
    reading = identification.reading
    design = t414.identified_design(reading)
    assert design.reading == reading
    # Evaluated design by design (not by the batch engine the identification used).
    targets = identification.problem.targets
    performance = configuration_performance(design, targets.configurations, objective=False)
    residuals = np.r_[
        (performance["first_frequency_hz"].to_numpy() - targets.first_frequency_hz) / 0.01,
        (performance["damping_ratio_pct"].to_numpy() - targets.damping_ratio_pct) / 0.1,
    ]
    assert np.allclose(residuals, identification.chosen.residuals, atol=1e-6)
    summary = t414.summary(reading)
    assert summary["max_residual_digits"] == pytest.approx(np.max(np.abs(residuals)))
    assert summary["cost"] == pytest.approx(identification.chosen.cost)
    # Inside the confidence region of the least-squares fit, and within two printed digits.
    assert identification.chosen.cost <= identification.limit
    assert summary["max_frequency_rise_difference_hz"] <= 0.02
    assert summary["max_damping_rise_difference_pp"] <= 0.2
    # Fewer changes do not reach the region, nor do up to four round changes that leave the Arm alone.
    assert all(r.cost > identification.limit for r in identification.path[:-1])
    assert identification.without_arm.cost > identification.limit
    assert not set(identification.without_arm.as_series()[lambda v: v != 0].index) & set(t414.ARM_CHANGES)


def test_least_squares_and_discrete_search_agree_on_identifiable_changes(identification):
    agreement = t414.agreement_table(identification)
    determined = agreement[agreement["determined"] == "determined"]
    assert len(determined) >= 1
    assert (determined["difference_steps"].abs() <= 0.5).all(), determined
    # The Arm's centre of mass is moved towards the base in both readings, and determined.
    assert "CoM3" in set(determined["change"])
    assert float(identification.chosen.as_series()["CoM3"]) < 0


def test_svd_three_directions_determined_the_rest_not(identification):
    table = t414.identifiability_table(identification.reading)
    assert (table["determined"] == "determined").sum() == 3 == identification.determined
    assert table["singular_value"].is_monotonic_decreasing
    assert "Mmic" in table["leading"].iloc[0] and "TAy" in table["leading"].iloc[0]
    # TAx and TAz over their whole range move the twelve numbers by less than one printed digit.
    p = identification.problem
    for label in ("TAx", "TAz"):
        vector = np.where(np.array(p.labels) == label, p.upper, 0.0)
        shift = p.residuals(np.vstack([np.zeros(len(p.labels)), vector]))
        assert np.linalg.norm(shift[1] - shift[0]) < 1.0
        assert label in identification.chosen.frozen


def test_recommended_stiffnesses_are_ruled_out_and_the_reconstruction_is_far(identification):
    reading = identification.reading
    screening = t414.screening_table(reading)
    forced = screening[screening["kind"] == "forced"].set_index("subject")
    assert forced.loc["TOx", "verdict"] == "ruled out" and forced.loc["TAy", "verdict"] == "ruled out"
    assert forced.loc["CoM1", "verdict"] == "allowed" and forced.loc["CoM4", "verdict"] == "allowed"
    profile = t414.profile_table(reading)
    assert np.allclose(profile["cost"], profile["stored_cost"], rtol=1e-6)
    row = profile[(profile["change"] == "TOx") & (profile["value"] == 20.0)]
    assert row["inside"].iloc[0] == "outside"
    # Every recommendation of sections 4.1-4.3 at once misses by far.
    p = identification.problem
    everything = np.array([t414.recommended_changes(p.design).get(label, 0.0) for label in p.labels])
    assert p.cost(everything)[0] > 10 * identification.limit


def test_default_reading_mean_settling_time_within_the_thesis_rounding():
    summary = t414.summary("literal")
    assert summary["thesis_change_low_pct"] <= summary["change_pct"] <= summary["thesis_change_high_pct"]
    assert summary["thesis_change_low_pct"] < -17.5 < summary["thesis_change_high_pct"]
    assert summary["thesis_mean_settling_s"] == pytest.approx(5.29, abs=0.005)


def test_identified_design_loading_errors():
    with pytest.raises(ValueError, match="design = 'best' is not in"):
        t414.identified_design("literal", "best")
    with pytest.raises(ValueError, match="reading = 'other'"):
        t414.identified_design("other")
    with pytest.raises(ValueError, match="kind = 'relative'"):
        t414.targets("literal", "relative")
    table = t414.readings_table()
    assert set(table.columns) >= {"change", "initial", "literal", "updated"}
    assert isinstance(t414.path_table("literal"), pd.DataFrame)
