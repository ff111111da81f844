"""The design studies of chapter 4 (studies/sweeps.py), the batch engine (dynamics/engine.py)
and the chapter 4 comparisons with the thesis (thesis/ch4.py).

Tolerances: engine results against direct evaluate() calls to 1e-9 relative (the same
arithmetic in a different order; observed ~1e-13); thesis quantities as stated per test.
"""

import numpy as np
import pandas as pd
import pytest

from microscope_support.dynamics import metrics

from microscope_support import evaluate, load_design
from microscope_support import data_files
from microscope_support.design import Design, DesignError
from microscope_support.dynamics import engine, performance
from microscope_support.model.matrices import configuration_numbers
from microscope_support.studies import sweeps as studies
from microscope_support.thesis import ch4 as thesis_ch4
from microscope_support.thesis.comparison import thesis_settling_times

CONFIGURATIONS = configuration_numbers()

pytestmark = pytest.mark.filterwarnings("ignore:.*practical range")
REL = 1e-9


def _direct(design, configuration):
    r = evaluate(design, configuration)
    return {
        "objective_s_mm": r.objective_s_mm,
        "settling_time_s": r.settling_time_s,
        "first_frequency_hz": r.first_frequency_hz,
        "damping_ratio": r.first_damping_ratio,
        "static_deflection_mm": r.static_deflection_mm,
    }


# --- variables, levels, ties --------------------------------------------------------------


def test_the_44_variables_of_table_4_2():
    table = studies.study_variables()
    assert len(table) == data_files.scalar("parametric_variable_count")
    assert set(table["group"]) == set(studies.STUDY_GROUPS)
    # no follower of a tie is a study variable; every follower's leader is one
    for follower, leader in data_files.tied_variables().items():
        assert follower not in table.index and leader in table.index
    assert table.loc["TOx", "tied"] == ("TOz",)


def test_levels_follow_sections_4_1_1_to_4_1_6():
    design = load_design()
    tay = studies.study_levels("TAy", 5)
    assert tay == pytest.approx(design["TAy"] * np.array([0.8, 0.9, 1.0, 1.1, 1.2]), rel=1e-12)
    com = studies.study_levels("CoM3", 5)
    assert com == pytest.approx([0.1, 0.3, 0.5, 0.7, 0.9], abs=1e-12)
    # relative ranges follow a design's own value
    heavy = design.with_values(M3=40.0)
    assert studies.study_range("M3", heavy) == pytest.approx((32.0, 48.0))


def test_bad_study_input_raises_naming_the_parameter():
    with pytest.raises(ValueError, match="levels = 1"):
        studies.study_levels("TAy", 1)
    with pytest.raises(ValueError, match="'TOz' is tied to 'TOx'"):
        studies.study_levels("TOz")
    with pytest.raises(ValueError, match="'Fz' is not one of the 44 study variables"):
        studies.study_levels("Fz")
    with pytest.raises(ValueError, match="configuration 7"):
        studies.one_at_a_time(["TAy"], 2, configurations=[7])
    with pytest.raises(ValueError, match="progress"):
        studies.one_at_a_time(["TAy"], 2, progress="sometimes")


def test_tied_variables_move_together():
    labels, table = studies.one_at_a_time_table(["TOx", "zOx", "1-Ixx", "2-Ixx", "3-Iyy", "4-Ixx"], 3)
    for follower, leader in data_files.tied_variables().items():
        assert np.array_equal(table[follower].to_numpy(), table[leader].to_numpy()), follower
    varied = labels["variable"] == "TOx"
    assert len(set(table.loc[varied, "TOz"])) == 3
    assert studies.with_ties({"3-Iyy": 2.5}) == {"3-Iyy": 2.5, "3-Izz": 2.5}
    with pytest.raises(ValueError, match="tied"):
        studies.with_ties({"TOz": 3e5})


# --- the engine against direct evaluate() calls -------------------------------------------


def test_one_at_a_time_table_equals_direct_evaluations():
    variables = ["L3", "TAy", "TOx", "CoM3", "3-Iyy", "zBy", "Mmic"]
    study = studies.one_at_a_time(variables, 3, configurations=(1, 4, 6))
    assert list(study.columns) == list(studies.STUDY_COLUMNS)
    assert len(study) == len(variables) * 3 * 3
    base = load_design()
    for row in study.itertuples():
        design = base.with_values(studies.with_ties({row.variable: row.value}))
        expected = _direct(design, row.configuration)
        for measure in engine.MEASURES:
            assert getattr(row, measure) == pytest.approx(expected[measure], rel=REL), (row.variable, measure)


def test_vectorised_kernel_equals_evaluate_on_random_designs():
    """Random designs over the whole study box (all 44 variables at once), six configurations."""
    rng = np.random.default_rng(7)
    names = list(studies.study_variables().index)
    changes = []
    for _ in range(12):
        changes.append({n: rng.uniform(*studies.study_range(n)) for n in names})
    table = studies.parameter_table(changes)
    fast = engine.evaluate_rows(tuple(table.columns), table.to_numpy(), CONFIGURATIONS)
    slow = engine.evaluate_rows(tuple(table.columns), table.to_numpy(), CONFIGURATIONS, vectorised=False)
    assert np.allclose(fast, slow, rtol=REL, atol=0)
    base = load_design()
    for i in (0, 5):
        direct = _direct(base.with_values(studies.with_ties(changes[i])), 5)
        for k, measure in enumerate(engine.MEASURES):
            assert fast[i, 4, k] == pytest.approx(direct[measure], rel=REL)


def test_objective_s_with_fewer_outputs_equals_the_full_response():
    for c in CONFIGURATIONS:
        r = evaluate(load_design(), c)
        # S summed over the whole response on the thesis's grid (x, y, z), independently of
        # the engine's shortcut (the window only, the one velocity S uses).
        full = r.response()
        expected = metrics.objective_s(full.time_s, r.velocity_for_objective(full), r.t_end_s, r.t_step_s) * 1e3
        assert r.objective_s_mm == pytest.approx(expected, rel=1e-12)


def test_fast_designs_equal_validated_designs():
    _, table = studies.one_at_a_time_table(["L2", "CoM1", "4-Ixx"], 2, load_design("updated"))
    names = tuple(table.columns)
    for row in table.to_numpy():
        values = dict(zip(names, row))
        assert engine.design_from_row(values, "updated") == Design(values, "updated")


def test_bad_parameter_table_raises_the_design_error():
    _, table = studies.one_at_a_time_table(["TAy"], 2)
    table.loc[1, "M3"] = -1.0
    with pytest.raises(DesignError, match=r"row 1: design variable 'M3' = -1"):
        engine.evaluate_parameter_table(table)
    _, table = studies.one_at_a_time_table(["TAy"], 2)
    table.loc[0, "3-Ixx"] = 10.0  # > 3-Iyy + 3-Izz
    with pytest.raises(DesignError, match="triangle inequality"):
        engine.evaluate_parameter_table(table)
    with pytest.raises(DesignError, match="missing"):
        engine.evaluate_parameter_table(table.drop(columns="TOx"))


def test_parallel_evaluation_gives_the_same_table():
    _, table = studies.one_at_a_time_table(["TAy", "CoM4"], 5)
    serial = engine.evaluate_parameter_table(table, (2, 4), chunk_size=3)
    parallel = engine.evaluate_parameter_table(table, (2, 4), chunk_size=3, n_jobs=2)
    pd.testing.assert_frame_equal(serial, parallel)


# --- redistributions (Tables 4.4, 4.5, 4.7) -------------------------------------------------


@pytest.mark.parametrize("kind", ["horizontal", "vertical", "mass"])
def test_redistribution_masks_match_the_thesis(kind):
    """The cells that keep the total mass and point D are exactly the thesis's 'x' cells."""
    study = thesis_ch4.redistribution_study(kind, configurations=(4,), objective=False)
    assert len(study) == 25
    assert study["valid"].sum() == 5
    assert np.array_equal(study["valid"].to_numpy(), study["thesis_valid"].to_numpy())
    matrix = studies.redistribution_matrix(study, kind, "valid")
    assert np.array_equal(matrix.to_numpy()[:, ::-1], np.eye(5, dtype=bool))  # anti-diagonal as printed


@pytest.mark.parametrize("kind", ["horizontal", "vertical", "mass"])
def test_redistribution_centre_cell_is_the_initial_design(kind):
    labels, table = studies.redistribution_table(kind)
    centre = labels.index[labels["trial"] == 13][0]
    initial = load_design().as_series()
    assert np.allclose(table.loc[centre].to_numpy(dtype=float), initial.to_numpy(dtype=float), rtol=1e-14)


def test_horizontal_redistribution_keeps_the_vertical_support_part():
    design = load_design()
    assert studies.support_horizontal_length_m(design) == pytest.approx(
        data_files.scalar("support_horizontal_length_config4_m"), abs=0.005
    )
    assert studies.support_vertical_length_m(design) == pytest.approx(
        data_files.scalar("support_vertical_length_config4_m"), abs=0.005
    )
    labels, table = studies.redistribution_table("horizontal")
    names = tuple(table.columns)
    lsy0 = studies.support_vertical_length_m(design)
    step = data_files.scalar("length_redistribution_step_m")
    for label, row in zip(labels.itertuples(), table.to_numpy()):
        d = engine.design_from_row(row, "literal", names)
        assert studies.support_vertical_length_m(d) == pytest.approx(lsy0, abs=1e-12)
        assert studies.support_horizontal_length_m(d) == pytest.approx(label.support_lsx_m, abs=1e-12)
        # the grid steps by the thesis's 0.10 m
        offset = (label.support_lsx_m - studies.support_horizontal_length_m(design)) / step
        assert offset == pytest.approx(round(offset), abs=1e-9)


def test_trial_numbers_read_the_tables_column_by_column():
    grid = thesis_ch4.thesis_redistribution_grid("horizontal")
    valid_trials = grid.loc[grid["valid"] == 1, "trial"].tolist()
    assert valid_trials == [5, 9, 13, 17, 21]
    first = grid[grid["trial"] == 1].iloc[0]
    assert (first["support_lsx_m"], first["arm_lax_m"]) == (0.25, 0.7)


# --- constraints and performance ------------------------------------------------------------


def test_reach_is_eq_2_1_4_and_2_1_5_in_configuration_4():
    design = load_design()
    horizontal, vertical = studies.microscope_reach_m(design)
    assert horizontal == pytest.approx(studies.support_horizontal_length_m(design) + design["L3"], rel=1e-12)
    assert vertical == pytest.approx(design["L1"] + studies.support_vertical_length_m(design) - design["L4"], rel=1e-12)
    assert studies.total_mass_kg(design) == pytest.approx(232.0)


def test_eq_1_4_1_on_the_thesis_tables_gives_its_averages():
    """6.42 s (Table 4.12) and 5.29 s (Table 4.14), each to the printed 0.01 s."""
    before = thesis_settling_times("table_4_12_initial_performance")["settling_time_s"].mean()
    after = thesis_settling_times("table_4_14_improved_performance")["settling_time_s"].mean()
    assert before == pytest.approx(data_files.scalar("model_settling_time_s"), abs=0.005)
    assert after == pytest.approx(data_files.scalar("improved_settling_time_s"), abs=0.005)


@pytest.mark.parametrize("reading", ["literal", "updated"])
def test_model_mean_settling_time_near_6_42_s(reading):
    """Our model's mean of eq. 1.4.1 over the six configurations within 5 % of 6.42 s."""
    mean = performance.mean_settling_time_s(load_design(reading))
    assert mean == pytest.approx(data_files.scalar("model_settling_time_s"), rel=0.05)


def test_combined_improvement_stays_in_practical_ranges_and_moves_as_table_4_14():
    """Table 4.14 against Table 4.12: every configuration's first frequency and damping ratio rise."""
    choices = thesis_ch4.combined_improvement_choices()
    table = studies.study_variables()
    for name, row in choices.iterrows():
        low, high = table.loc[name, ["practical_min", "practical_max"]]
        if np.isfinite(low):
            assert low - 1e-12 <= row["new"] <= high + 1e-12, name
    improved = thesis_ch4.combined_improved_design()
    assert studies.total_mass_kg(improved) == pytest.approx(studies.total_mass_kg(load_design()))
    assert improved["TOz"] == improved["TOx"]
    ours0 = performance.configuration_performance(load_design(), objective=False)
    ours1 = performance.configuration_performance(improved, objective=False)
    thesis0 = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    thesis1 = data_files.read_table("table_4_14_improved_performance").set_index("configuration")
    assert np.all(np.sign(thesis1["first_frequency_hz"] - thesis0["first_frequency_hz"]) == 1)
    assert np.all(ours1["first_frequency_hz"] > ours0["first_frequency_hz"])
    assert np.all(ours1["damping_ratio_pct"] > ours0["damping_ratio_pct"])
    assert np.all(ours1["static_deflection_mm"] <= ours0["static_deflection_mm"])


def test_mean_settling_times_beside_tables_4_12_and_4_14():
    """Sections 4.2 and 4.4: the thesis's means as printed (data/) and recomputed with eq.
    1.4.1 (to the printed 0.01 s); the model's mean within 5 % of 6.42 s; the combined design
    faster (eq. 4.4.1 negative, as the thesis's -17.5 %)."""
    initial = thesis_ch4.initial_performance(objective=False)
    base = thesis_ch4.baseline_mean_settling(initial)
    printed = data_files.scalar("model_settling_time_s")
    assert base["thesis_printed_mean_settling_time_s"] == printed
    assert base["measured_mean_settling_time_s"] == data_files.scalar("measured_settling_time_s")
    assert base["thesis_baseline_mean_settling_time_s"] == pytest.approx(printed, abs=0.005)
    assert base["baseline_mean_settling_time_s"] == pytest.approx(printed, rel=0.05)
    assert base["baseline_vs_thesis_pct"] == pytest.approx(
        (base["baseline_mean_settling_time_s"] / printed - 1) * 100, rel=1e-12
    )
    assert 0 < base["max_f1_diff_pct"] < 10  # Table 4.12's first frequencies within 10 %
    improved, no_mass = (
        thesis_ch4.improved_performance(thesis_ch4.combined_improved_design(mass_redistribution=m), initial=initial)
        for m in (True, False)
    )
    combined = thesis_ch4.combined_mean_settling(initial, improved, no_mass)
    assert combined["thesis_combined_mean_s"] == data_files.scalar("improved_settling_time_s")
    assert combined["thesis_combined_change_pct"] == data_files.scalar("improved_settling_time_change_pct")
    assert combined["thesis_414_mean_s"] == pytest.approx(data_files.scalar("improved_settling_time_s"), abs=0.005)
    assert combined["model_mean_before_s"] == pytest.approx(base["baseline_mean_settling_time_s"], rel=1e-12)
    assert combined["combined_change_pct"] < 0 and combined["combined_no_mass_change_pct"] < 0
    assert combined["combined_static_change_config4_pct"] <= 0  # section 4.4: no larger deflection
    without_4 = thesis_ch4.combined_mean_settling(initial, improved.loc[[1, 2]], no_mass.loc[[1, 2]], (1, 2))
    assert np.isnan(without_4["combined_static_change_config4_pct"])


# --- trends against the thesis's statements -------------------------------------------------


@pytest.fixture(scope="module")
def oat_config4():
    return studies.one_at_a_time(configurations=(4,))


def test_arm_length_has_the_largest_effect_of_the_lengths(oat_config4):
    """Section 4.1.1: 'The effect is the greatest for adjustments of the length of the Arm.'"""
    trends = studies.trend_table(oat_config4)
    lengths = trends[trends["group"] == "length"]
    assert lengths["range"].idxmax() == "L3"
    assert all(trends.loc[n, "sign"] == 1 for n in ("L1", "L2", "L3"))


def test_arm_com_has_the_largest_effect_of_the_centres_of_mass(oat_config4):
    """Section 4.1.6: 'adjusting the position of the Arm CoM results in the largest effect'."""
    trends = studies.trend_table(oat_config4)
    coms = trends[trends["group"] == "centre_of_mass"]
    assert coms["range"].idxmax() == "CoM3" and trends.loc["CoM3", "sign"] == 1


def test_trend_table_signs_and_ranges(oat_config4):
    trends = studies.trend_table(oat_config4, flat_threshold_pct=0.0)
    for name, row in trends.iterrows():
        part = oat_config4[oat_config4["variable"] == name][engine.MEASURES[0]]
        assert row["range"] == pytest.approx(part.max() - part.min())
        if row["monotonic"] and row["range"] > 0:
            assert row["sign"] == np.sign(row["high"] - row["low"])
    statements = thesis_ch4.thesis_trend_statements()
    assert set(statements.index) <= set(trends.index)
    assert set(statements["thesis_sign"]) <= {-1, 0, 1}


def test_time_responses_for_the_figures():
    cases = {
        "z": {"design": load_design(), "configuration": 1, "force_n": (0.0, 0.0, -10.0)},
        "x": {"design": load_design(), "configuration": 1, "force_n": (-10.0, 0.0, 0.0)},
    }
    frame = studies.displacement_responses(cases, components=("x", "z"), t_step_s=0.02)
    assert set(frame["case"]) == {"z", "x"} and set(frame["component"]) == {"x", "z"}
    held = frame[(frame["case"] == "z") & (frame["component"] == "z") & frame["time_s"].between(4.5, 4.96)]
    static = evaluate(load_design(), 1).static_deflection_mm
    # the held force gives the static deflection (magnitude) within 2 %
    assert np.abs(held["displacement_mm"]).max() == pytest.approx(static, rel=0.02)
    summary = studies.case_summary(cases)
    assert summary.loc["z", "objective_s_mm"] == pytest.approx(evaluate(load_design(), 1).objective_s_mm, rel=REL)


def test_subsets_of_the_combined_choices():
    """All 2^7 subsets; the empty one is the initial design, the full one the combined design."""
    subsets = thesis_ch4.combined_improvement_subsets()
    assert len(subsets) == 2**7
    assert np.all(np.diff(subsets["rms_difference"]) >= 0)
    empty = subsets[subsets["n_choices"] == 0].iloc[0]
    assert empty["change_pct"] == 0.0
    assert empty["mean_settling_time_s"] == pytest.approx(performance.mean_settling_time_s(), rel=REL)
    full = subsets[subsets["n_choices"] == 7].iloc[0]
    assert full["mean_settling_time_s"] == pytest.approx(
        performance.mean_settling_time_s(thesis_ch4.combined_improved_design()), rel=REL
    )


def test_configuration_mean_averages_the_configurations():
    study = studies.one_at_a_time(["CoM3"], 3, configurations=(1, 4), objective=False)
    mean = studies.configuration_mean(study)
    assert len(mean) == 3 and set(mean["configuration"]) == {"mean"}
    for row in mean.itertuples():
        part = study[(study["level"] == row.level)]
        assert row.settling_time_s == pytest.approx(part["settling_time_s"].mean())
    ranking = studies.oat_ranking(study, "settling_time_s", "mean")
    assert ranking.loc["CoM3", "range"] == pytest.approx(mean["settling_time_s"].max() - mean["settling_time_s"].min())


# --- what the library offers without the thesis --------------------------------------------


def test_misspelt_study_variable_gets_close_matches_not_a_list_of_44():
    with pytest.raises(ValueError, match="did you mean 'TAy'") as error:
        studies.study_levels("TAyy")
    assert len(str(error.value)) < 300
    with pytest.raises(ValueError, match="did you mean 'mass'"):
        studies.study_variables("masses")


@pytest.mark.parametrize("kind", ["horizontal", "vertical", "mass"])
def test_library_grid_is_the_thesis_grid(kind):
    """The library's default grid (0.10 m / 1 kg, five levels, about the design) is the grid of
    Tables 4.4, 4.5 and 4.7 (offsets to 1e-12), and numbers its trials as the thesis does."""
    rows, columns = thesis_ch4.thesis_redistribution_offsets(kind)
    assert studies.redistribution_offsets(kind) == pytest.approx(rows, abs=1e-12)
    assert studies.redistribution_offsets(kind) == pytest.approx(columns, abs=1e-12)
    labels, _ = studies.redistribution_table(kind)
    grid = thesis_ch4.thesis_redistribution_grid(kind)
    spec = studies.REDISTRIBUTIONS[kind]
    design = load_design()
    for quantity in (spec["row"], spec["column"]):
        offsets = grid.set_index("trial")[quantity] - np.median(np.unique(grid[quantity]))
        ours = labels.set_index("trial")[quantity] - studies.redistribution_quantity(design, quantity)
        assert np.allclose(ours.loc[offsets.index].to_numpy(), offsets.to_numpy(), atol=1e-12)
