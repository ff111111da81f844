"""The optimisation of the mean settling time (studies/optimisation.py).

Each optimum is re-evaluated from scratch with evaluate() and checked against the bounds
and the constraints of sections 2.1.6 and 1.4 (tolerances 1e-9 relative: the constraints
are met exactly or hold with equality at an active bound).
"""

import numpy as np
import pytest

from microscope_support import evaluate, load_design
from microscope_support.studies import optimisation
from microscope_support.dynamics import performance
from microscope_support.studies import sweeps as studies
from microscope_support.thesis import ch4 as thesis_ch4
from microscope_support.model.matrices import configuration_numbers

TOL = 1e-9


@pytest.fixture(scope="module")
def result():
    return optimisation.minimise_settling_time(n_starts=2, seed=3)


def _check_feasible(res, initial):
    table = res.variables
    assert np.all(table["optimum"] >= table["lower"] * (1 - TOL))
    assert np.all(table["optimum"] <= table["upper"] * (1 + TOL))
    fixed = [n for n in initial if n not in studies.with_ties({v: 0 for v in table.index})]
    for name in fixed:
        assert res.design[name] == initial[name], name
    assert studies.total_mass_kg(res.design) <= studies.total_mass_kg(initial) * (1 + TOL)
    assert studies.microscope_reach_m(res.design) == pytest.approx(studies.microscope_reach_m(initial), abs=1e-12)
    for c in configuration_numbers():
        assert evaluate(res.design, c).static_deflection_mm <= evaluate(initial, c).static_deflection_mm * (1 + TOL)


def test_optimum_is_feasible_and_re_evaluates(result):
    initial = load_design()
    _check_feasible(result, initial)
    fresh = np.mean([evaluate(result.design, c).settling_time_s for c in configuration_numbers()])
    assert result.mean_settling_time_s == pytest.approx(fresh, rel=TOL)
    assert result.initial_mean_settling_time_s == pytest.approx(performance.mean_settling_time_s(initial), rel=TOL)
    for name in studies.with_ties({n: 0 for n in result.variables.index}):
        leader = name if name in result.variables.index else {"TOz": "TOx"}.get(name)
        if leader:
            assert result.design[name] == result.design[leader]


def test_optimum_not_worse_than_initial_nor_than_the_combined_design(result):
    """The combined design of section 4.4 without the mass split lies in the same box and is
    feasible, so the optimum must be at least as good (to 1e-6 s)."""
    assert result.mean_settling_time_s < result.initial_mean_settling_time_s
    combined = thesis_ch4.combined_improved_design(mass_redistribution=False)
    assert result.mean_settling_time_s <= performance.mean_settling_time_s(combined) + 1e-6
    assert result.change_pct == pytest.approx(
        (result.mean_settling_time_s / result.initial_mean_settling_time_s - 1) * 100
    )


def test_starts_agree_and_bounds_are_reported(result):
    starts = result.starts
    assert starts["feasible"].all()
    assert starts["mean_settling_time_s"].max() - starts["mean_settling_time_s"].min() < 1e-4
    table = result.variables
    for _name, row in table.iterrows():
        if row["active"] == "lower":
            assert row["optimum"] == pytest.approx(row["lower"], rel=1e-3)
        elif row["active"] == "upper":
            assert row["optimum"] == pytest.approx(row["upper"], rel=1e-3)
    # with the lengths and masses fixed the mass and reach constraints cannot change
    assert not result.constraints["can_change"].iloc[0]
    assert result.active_constraints() == []


def test_lowering_joints_b_and_c_makes_the_static_constraint_active():
    """Section 4.3: lowering the B and C stiffnesses helps the dynamics but costs static
    stiffness; with the chapter 4 ranges the robustness constraint binds."""
    names = ["TBx", "TBy", "TBz", "TCx", "TCy", "TCz"]
    bounds = {n: studies.study_range(n) for n in names}
    res = optimisation.minimise_settling_time(bounds=bounds, n_starts=1)
    _check_feasible(res, load_design())
    assert any("static deflection" in c for c in res.active_constraints())


def test_mass_scenarios_average_over_the_microscope_masses():
    res = optimisation.minimise_settling_time(microscope_masses_kg=(9.0, 12.0), n_starts=1, configurations=(1, 4))
    assert set(res.performance["microscope_mass_kg"]) == {9.0, 12.0}
    assert res.design["Mmic"] == load_design()["Mmic"]
    expected = np.mean(
        [evaluate(res.design.with_values(Mmic=m), c).settling_time_s for m in (9.0, 12.0) for c in (1, 4)]
    )
    assert res.mean_settling_time_s == pytest.approx(expected, rel=TOL)


def test_differential_evolution_reaches_the_slsqp_optimum(result):
    de = optimisation.minimise_settling_time(
        method="differential_evolution", de_population=5, de_max_generations=15, seed=5
    )
    _check_feasible(de, load_design())
    assert de.mean_settling_time_s == pytest.approx(result.mean_settling_time_s, abs=1e-3)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="'TOz' is not a Table 4.2 study variable"):
        optimisation.practical_bounds(bounds={"TOz": (1.0, 2.0)})
    with pytest.raises(ValueError, match="low < high"):
        optimisation.practical_bounds(bounds={"M3": (37.0, 33.0)})
    with pytest.raises(ValueError, match="outside the given bounds"):
        optimisation.practical_bounds(bounds={"M3": (36.0, 37.0)})
    widened = optimisation.practical_bounds(load_design().with_values(TAy=5.0e4))
    assert widened.loc["TAy", "lower"] == 5.0e4 and "widened" in widened.loc["TAy", "source"]
    with pytest.raises(ValueError, match="method"):
        optimisation.minimise_settling_time(method="newton")
    with pytest.raises(ValueError, match="n_starts"):
        optimisation.minimise_settling_time(n_starts=0)


def test_revert_column_is_the_value_of_each_choice(result):
    table = result.variables
    assert np.all(table["revert_change_s"] >= -1e-9)  # at a minimum, reverting cannot help
    name = table["revert_change_s"].idxmax()
    reverted = result.design.with_values(studies.with_ties({name: table.loc[name, "initial"]}))
    expected = np.mean([evaluate(reverted, c).settling_time_s for c in configuration_numbers()])
    assert table.loc[name, "revert_change_s"] == pytest.approx(expected - result.mean_settling_time_s, rel=1e-6)


def test_relaxed_bounds_say_what_moves_the_optimum(result):
    """Issue 17: every active bound is moved outward by 10 % of its value and the mean
    settling time re-evaluated from scratch with that variable alone moved (tolerance 1e-6
    relative: the same engine, a different code path); off-bound variables get NaN."""
    table = result.variables
    on_bound = table[table["active"] != ""]
    assert len(on_bound) > 0
    assert table.loc[table["active"] == "", "relaxed_change_s"].isna().all()
    assert optimisation.BOUND_RELAXATION == 0.10
    for name, row in on_bound.iterrows():
        limit = row["lower"] if row["active"] == "lower" else row["upper"]
        sign = -1 if row["active"] == "lower" else 1
        if np.isnan(row["relaxed_bound"]):
            with pytest.raises(ValueError):
                load_design().with_values({name: limit + sign * 0.1 * abs(limit)})
            continue
        assert row["relaxed_bound"] == pytest.approx(limit + sign * 0.1 * abs(limit), rel=1e-12)
        moved = result.design.with_values(studies.with_ties({name: row["relaxed_bound"]}))
        expected = np.mean([evaluate(moved, c).settling_time_s for c in configuration_numbers()])
        assert row["relaxed_change_s"] == pytest.approx(expected - result.mean_settling_time_s, rel=1e-6, abs=1e-9)
    # An optimum on a bound means relaxing that bound cannot make things worse to first
    # order for the variables that matter (those worth more than 10 ms when reverted).
    worthwhile = on_bound[on_bound["revert_change_s"] > 0.01]
    assert (worthwhile["relaxed_change_s"].dropna() < 0).all()


def test_relaxed_bounds_report_their_feasibility(result):
    table = result.variables
    on_bound = table[(table["active"] != "") & table["relaxed_bound"].notna()]
    initial = load_design()
    for name, row in on_bound.iterrows():
        moved = result.design.with_values(studies.with_ties({name: row["relaxed_bound"]}))
        static_ok = all(
            evaluate(moved, c).static_deflection_mm <= evaluate(initial, c).static_deflection_mm * (1 + 1e-4)
            for c in configuration_numbers()
        )
        mass_ok = studies.total_mass_kg(moved) <= studies.total_mass_kg(initial) * (1 + 1e-4)
        assert row["relaxed_feasible"] == (static_ok and mass_ok), name
    assert len(on_bound) and on_bound["relaxed_feasible"].isin([True, False]).all()
    assert table.loc[table["active"] == "", "relaxed_feasible"].isna().all()


def test_variant_bounds_span_the_study_ranges_and_table_4_7():
    from microscope_support import data_files

    design = load_design()
    bounds = optimisation.variant_bounds(design)
    for name, (low, high) in bounds["soft"].items():
        assert (low, high) == studies.study_range(name, design), name
        assert low < design[name] < high, name  # the joints B and C may also fall
    grid = data_files.read_table("table_4_7_mass_redistribution")  # the thesis's Arm and Yoke masses
    assert bounds["mass"]["M3"] == pytest.approx((grid["arm_mass_kg"].min(), grid["arm_mass_kg"].max()), abs=1e-9)
    assert bounds["mass"]["M4"] == pytest.approx((grid["yoke_mass_kg"].min(), grid["yoke_mass_kg"].max()), abs=1e-9)


def test_microscope_mass_changes_at_the_design_mass_are_the_optimisers(result):
    initial = load_design()
    changes = optimisation.microscope_mass_changes_pct(initial, result.design, None, (initial["Mmic"], 12.0))
    # at the design's own microscope mass: the optimiser's change (batch engine), 1e-6 pp
    assert changes[initial["Mmic"]] == pytest.approx(result.change_pct, abs=1e-6)
    assert np.isfinite(changes[12.0])
    unchanged = optimisation.microscope_mass_changes_pct(initial, initial, None, (9.0,))
    assert unchanged == {9.0: pytest.approx(0.0, abs=1e-12)}
