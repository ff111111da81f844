"""Tests of the thesis layer of chapter 3: microscope_support.thesis.static_equalisation
(section 3.1.1), .measured_dynamics (section 3.1.2), .appendix_e (Appendix E on synthetic
records), .fumu_comparison (section 3.2) and .ch3_errata.

Thesis values come from data/thesis/ (Tables 3.1-3.3, 4.12, the FUMU listing and
scalar_results.csv). Tolerances, stated per test:

* printed values are rounded: a recomputation "reproduces" a printed number if it lies within
  half a unit of its last digit (plus 1e-9);
* the model against the thesis's model: first frequencies within 2.5 %, the other two within
  2 % / 3 %, damping ratios within 0.3 percentage points, static deflections within 10 %
  (the tolerances of the model's acceptance tests, widened for the smallest deflections);
* the estimators on the synthetic records: frequencies within 0.5 %, damping ratios within
  0.1 percentage points, stiffness within 0.5 % (the notebook's defaults);
* exact identities (scaling laws, linear solves) to 1e-9 relative.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from microscope_support import evaluate, load_design
from microscope_support.design import PracticalRangeWarning
from microscope_support.signals import fumu
from microscope_support.signals import laser as measurement
from microscope_support.thesis import appendix_e, ch3, ch3_errata, fumu_comparison, measured_dynamics
from microscope_support.thesis import static_equalisation as statics
from microscope_support.data_files import read_table, scalar, synthetic_laser_parameters

from microscope_support.book.parameters import chapter_model, read_notebook_parameters

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "ch3_validation.ipynb"
HALF_UNIT_2DP = 0.005 + 1e-9
TABLE_3_1 = read_table("table_3_1_measured_deflection").set_index("point")["deflection_mm"]
TABLE_3_2 = read_table("table_3_2_com_deflection").set_index("body")


@pytest.fixture(scope="module")
def design():
    return load_design("literal")


@pytest.fixture(scope="module")
def explanation(design):
    return statics.compliance_explanation(design)


@pytest.fixture(scope="module")
def record(design):
    return appendix_e.release_record(design, 4)


@pytest.fixture(scope="module")
def staircase(design):
    return appendix_e.staircase_record(design, 4)


# ------------------------------------------------------------------ static (section 3.1.1)
def test_point_table_holds_table_3_1_and_two_to_three_times_the_model(design):
    table = statics.static_point_table({"literal": design}).set_index("point")
    assert table["measured_mm"].to_dict() == pytest.approx(TABLE_3_1.to_dict(), abs=0)
    # section 3.1.1: "about two to three times higher" (1.9 allows the "about" at A)
    assert table["ratio_literal"].between(1.9, 3.0).all(), table


def test_table_3_2_measured_column_recomputed_from_table_3_1(design):
    table = statics.com_table({"literal": design}).set_index("body")
    difference = (table["recomputed_measured_mm"] - table["thesis_measured_mm"]).abs()
    for body in ("Base", "Arm", "Yoke"):
        assert difference[body] <= HALF_UNIT_2DP, body
    # erratum: the printed 0.39 mm is not the midpoint 0.295 mm of A and B
    assert table.loc["Support", "recomputed_measured_mm"] == pytest.approx(
        (TABLE_3_1["A"] + TABLE_3_1["B"]) / 2, abs=1e-12
    )
    assert difference["Support"] > 0.09
    # Table 3.2's microscope (2.63) is one unit below D of Table 3.1 (2.64)
    assert difference["Microscope"] == pytest.approx(0.01, abs=1e-9)


def test_model_centre_of_mass_deflections_beside_the_thesis_model(design):
    table = statics.com_table({"literal": design}).set_index("body")
    model = table["model_literal_mm"]
    # Base: eq. 5.1.6 gives the unrounded modelled value 9.2e-3 mm (Table 3.2 prints 0.01)
    assert model["Base"] == pytest.approx(scalar("base_com_deflection_model_config4_mm"), rel=0.05)
    for body in ("Support", "Arm", "Yoke", "Microscope"):
        assert model[body] == pytest.approx(table.loc[body, "thesis_model_mm"], rel=0.10), body


def test_joint_contributions_add_up_to_the_model_deflection(design):
    contributions = statics.joint_contributions_mm(design)
    model = statics.model_deflections_mm(design, statics.TABLE_3_1_POINTS)
    assert contributions.sum(axis=1).to_numpy() == pytest.approx(model.to_numpy(), rel=1e-10)
    # A moves only through joint O, B through O and A, C through O, A and B
    upper = contributions.to_numpy()[np.triu_indices(4, k=1)]
    assert np.all(np.abs(upper) < 1e-12)


def test_uniform_compliance_factor_scales_every_deflection_and_minimises_the_residual(design, explanation):
    s = explanation.uniform_factor
    scaled = statics.model_deflections_mm(statics.uniform_scaled_design(design, s), statics.TABLE_3_1_POINTS)
    base = statics.model_deflections_mm(design, statics.TABLE_3_1_POINTS)
    assert scaled.to_numpy() == pytest.approx(s * base.to_numpy(), rel=1e-9)
    measured = TABLE_3_1.loc[list(statics.TABLE_3_1_POINTS)].to_numpy()

    def residual(factor):
        return float(np.sum((measured - factor * base.to_numpy()) ** 2))

    assert residual(s) < residual(s * 1.001) and residual(s) < residual(s / 1.001)
    assert 2.0 <= s <= 3.0  # the thesis's "two to three times"


def test_joint_factors_reproduce_table_3_1_exactly(design, explanation):
    softened = statics.scaled_stiffness_design(design, explanation.joint_factors)
    deflections = statics.model_deflections_mm(softened, statics.TABLE_3_1_POINTS)
    assert deflections.to_numpy() == pytest.approx(TABLE_3_1.loc[list(statics.TABLE_3_1_POINTS)].to_numpy(), rel=1e-9)
    assert explanation.joint_first_frequency_hz == pytest.approx(evaluate(softened, 4).first_frequency_hz, rel=1e-12)


def test_static_and_dynamic_measurements_need_different_compliances(design, explanation):
    measured_hz = scalar("measured_first_frequency_config4_hz")
    at_dynamic = evaluate(statics.uniform_scaled_design(design, explanation.dynamic_factor), 4)
    assert at_dynamic.first_frequency_hz == pytest.approx(measured_hz, abs=1e-8)
    # the frequency of a uniformly softened stand falls about as 1/sqrt(s) (damping shifts it a little)
    assert explanation.uniform_first_frequency_hz * math.sqrt(explanation.uniform_factor) == pytest.approx(
        explanation.model_first_frequency_hz, rel=0.01
    )
    # the finding: the static factor would put the first mode far below the measured 3.08 Hz
    assert explanation.uniform_first_frequency_hz < 0.75 * measured_hz
    assert explanation.static_dynamic_ratio > 2.0


# ----------------------------------------------------------------- dynamic (section 3.1.2)
def test_frequency_table_against_section_3_1_2(design):
    table = measured_dynamics.frequency_table(design)
    assert table["measured_hz"].tolist() == [
        scalar("measured_first_frequency_config4_hz"),
        scalar("measured_first_frequency_config1_hz"),
        scalar("measured_second_frequency_config4_hz"),
        scalar("measured_third_frequency_config4_hz"),
    ]
    relative = (table["model_hz"] / table["thesis_model_hz"] - 1).abs().tolist()
    assert relative[0] <= 0.025 and relative[1] <= 0.025
    assert relative[2] <= 0.02 and relative[3] <= 0.03


def test_dynamic_summary_ranges_and_settling_times(design):
    summary = measured_dynamics.dynamic_summary(design)
    # section 3.1.2: the thesis's model ranges over exactly the extremes of Table 4.12
    assert summary["table_4_12_damping_min_pct"] == summary["thesis_model_damping_min_pct"]
    assert summary["table_4_12_damping_max_pct"] == summary["thesis_model_damping_max_pct"]
    assert summary["model_damping_min_pct"] == pytest.approx(summary["thesis_model_damping_min_pct"], abs=0.3)
    assert summary["model_damping_max_pct"] == pytest.approx(summary["thesis_model_damping_max_pct"], abs=0.3)
    # eq. 1.4.1 on Table 4.12 reproduces the printed 6.42 s (half a unit of the last digit)
    assert abs(summary["thesis_settling_recomputed_s"] - scalar("model_settling_time_s")) <= HALF_UNIT_2DP
    assert summary["model_settling_time_s"] == pytest.approx(scalar("model_settling_time_s"), rel=0.05)


# -------------------------------------------------------------- synthetic records (App. E)
def test_release_record_is_deterministic_quantised_and_starts_at_the_release(design, record):
    again = appendix_e.release_record(design, 4)
    assert np.array_equal(record.recorded_m, again.recorded_m)
    settings = record.sensor
    levels = (record.recorded_m + settings.equilibrium_in_range_m) / settings.resolution_m
    assert np.allclose(levels, np.round(levels), atol=1e-6)
    assert record.time_s[record.release_index] == pytest.approx(scalar("load_release_end_s"), abs=1e-12)
    laser = synthetic_laser_parameters()
    assert record.free_decay_m.size == int(round(laser["duration_s"] * laser["sampling_hz"])) + 1
    result = evaluate(design, 4)
    assert record.natural_frequency_hz == pytest.approx(result.first_frequency_hz, rel=1e-12)
    assert settings.clipped_fraction(record.model_m) == 0.0
    # the stand-off of section 3.1 (25 mm) is 2.5 mm into the 22.5-27.5 mm window
    assert settings.equilibrium_in_range_m == pytest.approx(
        (scalar("laser_standoff_mm") - scalar("laser_window_start_mm")) * 1e-3, abs=1e-15
    )


def test_estimators_on_the_synthetic_decay(record):
    table = appendix_e.dynamic_estimator_table(
        record.free_decay_m, record.sensor.sampling_hz, record.natural_frequency_hz, record.damping_ratio
    )
    robust = table[table["source"] == "robust"]
    assert robust["within_tolerance"].all(), robust
    rows = table.set_index(["key", "quantity"])
    bin_hz = record.sensor.sampling_hz / record.free_decay_m.size
    raw = rows.loc[("raw_bin", "frequency"), "estimate"]
    assert abs(raw - record.natural_frequency_hz) <= bin_hz
    assert (raw / bin_hz) == pytest.approx(round(raw / bin_hz), abs=1e-9)  # on the bin grid
    literal = rows.loc[("envelope_literal", "damping"), "estimate"] / 100
    assert rows.loc[("envelope", "damping"), "estimate"] / 100 == pytest.approx(
        measurement.damping_ratio_from_envelope_zeta(literal), rel=1e-12
    )
    # read literally, the script's zeta is several times the damping ratio
    assert literal > 5 * record.damping_ratio


def test_staircase_stiffness_errors_are_the_two_appendix_e_errata(staircase):
    result = evaluate(load_design("literal"), 4)
    compliance = abs(result.static_deflections_mm.loc["Microscope", "z"]) / abs(result.design["Fz"]) * 1e-3
    assert staircase.compliance_m_per_n == pytest.approx(compliance, rel=1e-12)
    table = appendix_e.stiffness_estimator_table(staircase).set_index("key")
    nominal = table.loc[["nominal_kmean", "nominal_ls"]]
    assert nominal["within_tolerance"].all(), nominal
    load_bias = float(np.mean(appendix_e.script_load_bias()))
    scale_bias = appendix_e.nominal_scale_m_per_v() / appendix_e.SCRIPT_SCALE_M_PER_V - 1
    expected = ((1 + load_bias) * (1 + scale_bias) - 1) * 100
    assert table.loc["script_kmean", "error_pct"] == pytest.approx(expected, abs=0.05)
    assert table.loc["script_weights_kmean", "error_pct"] == pytest.approx(scale_bias * 100, abs=0.05)


# ---------------------------------------------------------------------- FUMU (section 3.2)
def test_fumu_methods_against_section_3_2():
    table = fumu_comparison.fumu_method_table().set_index("key")
    printed = fumu_comparison.table_3_3()["f_n"]
    for key in ("eq_3_2_1", "linear", "eq_3_2_2_exact", "eq_3_2_2_laser_fit"):
        assert abs(table.loc[key, "frequency_hz"] - printed) <= HALF_UNIT_2DP, key
    assert table.loc["eq_3_2_2_exact", "frequency_hz"] == pytest.approx(table.loc["eq_3_2_1", "frequency_hz"], rel=1e-5)
    listing = read_table("section_3_2_fumu_mode_listing").iloc[0]
    assert table.loc["adams", "frequency_hz"] == listing["undamped_natural_frequency_hz"]
    assert table.loc["eq_3_2_2_laser_fit", "damping_pct"] == pytest.approx(
        fumu_comparison.table_3_3()["zeta"], abs=0.05
    )
    # the printed Matlab 3.35 Hz is not what eq. 3.2.2 gives
    assert abs(table.loc["matlab_printed", "frequency_hz"] - table.loc["eq_3_2_2_exact", "frequency_hz"]) > 1.9


def test_only_the_26_8_kg_reading_rounds_to_5_35_hz():
    readings = fumu_comparison.fumu_reading_table()
    rounding = readings[readings["rounds_to_printed"]]
    assert len(rounding) == 1
    assert rounding.iloc[0]["end_mass_kg"] == fumu_comparison.table_3_3()["M_first_row"]
    low, high = fumu_comparison.end_mass_interval_kg()
    assert low < fumu_comparison.table_3_3()["M_first_row"] < high
    for mass, inside in ((low + 1e-6, True), (high - 1e-6, True), (low - 1e-3, False), (high + 1e-3, False)):
        table = fumu_comparison.table_3_3()
        f = fumu.natural_frequency_eq_3_2_1_hz(mass, table["m_arm"], table["L"], table["k_transl"])
        assert (round(f, 2) == table["f_n"]) is inside


# ---------------------------------------------------------------------------------- errata
def test_errata_values():
    values = ch3_errata.errata_values()
    assert values["dac_levels"] == 2**12
    # the thesis's arithmetic (5 mm / 1600) and the bipolar reading both print as 3.1 um
    assert abs(values["resolution_thesis_um"] - scalar("laser_resolution_um")) <= 0.05 + 1e-9
    assert abs(values["resolution_bipolar_um"] - scalar("laser_resolution_um")) <= 0.05 + 1e-9
    assert values["resolution_um"] == pytest.approx(values["resolution_bipolar_um"] / 2, rel=1e-12)
    assert values["support_midpoint_mm"] == pytest.approx((TABLE_3_1["A"] + TABLE_3_1["B"]) / 2, abs=1e-12)
    assert values["support_printed_mm"] == TABLE_3_2.loc["Support", "measured_mm"]
    assert abs(values["fumu_k_rot_nm_per_rad"] - fumu_comparison.table_3_3()["k_rot"]) <= 0.5 + 1e-9
    assert abs(values["fumu_matlab_hz"] - scalar("fumu_analytical_frequency_hz")) <= HALF_UNIT_2DP
    assert values["envelope_zeta_pct"] == pytest.approx(100 * appendix_e.SCRIPT_ENVELOPE_ZETA / (2 * np.pi), rel=0.001)
    assert values["d_beyond_half_range_mm"] == pytest.approx(TABLE_3_1["D"] - scalar("laser_range_mm") / 2, abs=1e-12)
    assert values["matlab_half_index"] != int(values["matlab_half_index"])  # odd record length
    table = ch3_errata.errata_table(values)
    assert set(table["key"]) <= set(values)


# ------------------------------------------------------- the chapter's glued values (ch3)
def test_static_point_and_com_values_hold_tables_3_1_and_3_2(design):
    designs = {"literal": design, "updated": load_design("updated")}
    points = statics.static_point_table(designs)
    values = ch3.static_point_values(points, "literal")
    for point, measured in TABLE_3_1.items():
        assert values[f"t31_{point.lower()}_mm"] == measured  # as printed
    ratios = {p: values[f"t31_{p.lower()}_mm"] / values[f"model_{p.lower()}_mm"] for p in TABLE_3_1.index}
    assert values["static_ratio_min"] == pytest.approx(min(ratios.values()), rel=1e-9)
    assert values["static_ratio_max"] == pytest.approx(max(ratios.values()), rel=1e-9)
    assert values["static_ratio_max_point"] == max(ratios, key=ratios.get)
    com = ch3.com_values(statics.com_table(designs), "literal")
    bodies = list(statics.TABLE_3_2_POINTS)
    ratio = TABLE_3_2.loc[bodies, "measured_mm"] / TABLE_3_2.loc[bodies, "modelled_mm"]  # the thesis's own
    assert com["thesis_com_ratio_min"] == pytest.approx(ratio.min(), rel=1e-9)
    assert com["thesis_com_ratio_max"] == pytest.approx(ratio.max(), rel=1e-9)
    assert com["com_thesis_model_microscope_mm"] == TABLE_3_2.loc["Microscope", "modelled_mm"]


def test_compliance_and_dynamic_values_beside_section_3_1_2(design, explanation):
    values = ch3.compliance_values(explanation)
    measured = scalar("measured_first_frequency_config4_hz")
    assert values["measured_f1_config4_hz"] == measured
    assert values["uniform_f1_vs_measured_pct"] == pytest.approx(
        (values["uniform_f1_hz"] / measured - 1) * 100, rel=1e-9
    )
    assert {f"joint_factor_{j}" for j in explanation.joint_factors} <= set(values)
    frequencies = ch3.frequency_values(measured_dynamics.frequency_table(design))
    assert frequencies["f1_config4_measured_hz"] == measured
    assert frequencies["f3_config4_measured_hz"] == scalar("measured_third_frequency_config4_hz")
    damping = ch3.damping_values(measured_dynamics.dynamic_summary(design))
    assert damping["measured_damping_min_pct"] == scalar("measured_damping_ratio_min_pct")
    assert damping["thesis_settling_time_s"] == scalar("model_settling_time_s")
    assert not any(key.startswith("table_4_12_") for key in damping)  # the figure's, not glued


def test_sensor_record_and_estimator_values_of_appendix_e(record, staircase):
    errata = ch3_errata.errata_values(record_length=record.free_decay_m.size)
    sensor = ch3.sensor_values(errata)
    assert sensor["thesis_resolution_um"] == scalar("laser_resolution_um")
    assert sensor["laser_standoff_mm"] == scalar("laser_standoff_mm")
    assert {f"erratum_{key}" for key in errata} <= set(sensor)
    values = ch3.record_values(record)
    assert values["truth_frequency_hz"] == record.natural_frequency_hz
    assert values["clipped_pct"] == 0.0  # the thesis's design stays in the sensor's range
    estimates = appendix_e.release_estimator_table(record)
    est = ch3.estimator_values(estimates, record)
    assert est["robust_within"] == est["robust_count"] > 0  # within the stated tolerances
    assert est["erratum_raw_bin_width_hz"] == pytest.approx(
        record.sensor.sampling_hz / record.free_decay_m.size, rel=1e-12
    )
    assert abs(est["erratum_raw_bin_error_pct"]) > 0  # the highest bin misses the truth
    stiffness = ch3.stiffness_values(staircase, appendix_e.stiffness_estimator_table(staircase))
    assert stiffness["staircase_typed_max_n"] == max(appendix_e.SCRIPT_LOADS_N)
    assert stiffness["erratum_stiffness_script_bias_pct"] == stiffness["stiffness_script_kmean_error_pct"]


def test_fumu_values_against_table_3_3():
    values = ch3.fumu_values(fumu_comparison.fumu_reading_table(), fumu_comparison.fumu_method_table())
    printed = fumu_comparison.table_3_3()
    assert values["fumu_measured_hz"] == printed["f_n"]
    assert values["fumu_rounding_count"] == 1  # only the 26.8 kg reading
    # the thesis's eq. 3.2.1 value, within half a unit of its last printed digit
    assert abs(values["fumu_eq_3_2_1_hz"] - scalar("fumu_analytical_frequency_hz")) <= HALF_UNIT_2DP
    assert (
        values["fumu_adams_hz"] == read_table("section_3_2_fumu_mode_listing").iloc[0]["undamped_natural_frequency_hz"]
    )


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "call",
    [
        lambda d: statics.model_deflections_mm(d, ["A"], configuration=0),
        lambda d: statics.model_deflections_mm(d, ["Z"]),
        lambda d: statics.scaled_stiffness_design(d, {"X": 2.0}),
        lambda d: statics.scaled_stiffness_design(d, {"A": -1.0}),
        lambda d: statics.uniform_scaled_design(d, 0.0),
        lambda d: appendix_e.release_record(d, 4, duration_s=1.0),
        lambda d: appendix_e.laser_sensor(sampling=1.0),
        lambda d: appendix_e.dynamic_estimator_table(np.zeros(100), 1000.0, 3.0, 0.02, damping_tolerance_pp=-1),
        lambda d: appendix_e.dynamic_estimator_table(np.zeros(100), 1000.0, 3.0, 1.5),
        lambda d: ch3_errata.errata_values(record_length=1),
        lambda d: fumu_comparison.end_mass_interval_kg(decimals=9),
    ],
)
def test_bad_input_raises_value_error(design, call):
    with pytest.raises(ValueError):
        call(design)


def test_bad_input_messages_name_the_parameter(design):
    with pytest.raises(ValueError, match="configuration"):
        statics.compliance_explanation(design, configuration=7)
    with pytest.raises(ValueError, match="duration_s"):
        appendix_e.release_record(design, 4, duration_s=500.0)


# ------------------------------------------------------------------------------ notebook
def test_notebook_defaults_are_the_stored_generator_settings():
    assert read_notebook_parameters(NOTEBOOK) is chapter_model("ch3_validation")  # its cell is the model's
    parameters = chapter_model("ch3_validation")().model_dump()
    laser = synthetic_laser_parameters()
    assert parameters["synthetic_noise_std_um"] == pytest.approx(laser["noise_std_m"] * 1e6, rel=1e-12)
    assert parameters["synthetic_resolution_um"] == pytest.approx(laser["resolution_m"] * 1e6, rel=1e-12)
    assert parameters["synthetic_resolution_um"] == scalar("laser_resolution_um")
    assert parameters["synthetic_duration_s"] == laser["duration_s"]
    assert parameters["seed"] == laser["seed"]
    assert parameters["design_overrides"] == {}


# ------------------------------------------------------------- designs the chapter may meet
# Issue 13: every design inside the allowed ranges gives an answer or says why there is none
# (NaN / None with a reason), never a numpy or linear-algebra error.
@pytest.fixture(scope="module")
def soft_joint_a():
    """TAy = 300 N m/rad (joint A soft about the vertical) and a 0.5 kg microscope:
    the thesis load moves the microscope far beyond the laser's 5 mm range."""
    with pytest.warns(PracticalRangeWarning, match="TAy"):
        return load_design("literal").with_values({"TAy": 300.0, "Mmic": 0.5})  # 0.045 rad under 10 N: linear


def test_a_stand_that_leaves_the_sensor_range_has_no_estimates(soft_joint_a):
    record = appendix_e.release_record(soft_joint_a, 4, duration_s=4.0)
    assert record.free_decay_clipped_fraction > 0.5
    estimates = appendix_e.release_estimator_table(record, padding_factor=2)
    assert estimates["estimate"].isna().all() and not estimates["within_tolerance"].any()
    assert estimates["note"].str.contains("measuring range").all()
    assert math.isnan(appendix_e.single_mode_envelope_error_pp(record))
    stiffness = appendix_e.stiffness_estimator_table(appendix_e.staircase_record(soft_joint_a, 4))
    assert stiffness["estimate_n_per_m"].isna().all()
    assert stiffness["note"].str.contains("saturated").all()
    assert math.isnan(stiffness.attrs["least_squares_offset_m"])
    # the statics still have answers: the model deflects far more than Table 3.1
    explanation = statics.compliance_explanation(soft_joint_a)
    assert 0 < explanation.uniform_factor < 0.1  # the model deflects over ten times Table 3.1
    assert math.isfinite(explanation.dynamic_factor) and explanation.dynamic_reason == ""


def test_a_negative_joint_factor_means_no_softened_stand():
    """TBx = 2000 N m/rad (chapter 4 studies TBx/2): joint C would need a negative compliance
    to give Table 3.1, so no softened stand exists and the reason names the joint."""
    with pytest.warns(PracticalRangeWarning, match="TBx"):
        design = load_design("literal").with_values({"TBx": 2.0e3})
    explanation = statics.compliance_explanation(design)
    assert explanation.joint_factors["C"] < 0
    assert explanation.joint_first_frequency_hz is None
    assert "joint C" in explanation.joint_reason and "not positive" in explanation.joint_reason


def test_no_measured_frequency_means_no_dynamic_factor(design):
    explanation = statics.compliance_explanation(design, configuration=2)
    assert math.isnan(explanation.dynamic_factor) and math.isnan(explanation.static_dynamic_ratio)
    assert "configuration 2" in explanation.dynamic_reason


def test_an_undamped_stand_is_estimated_not_refused():
    """All joint dampers at zero: the truth is a damping ratio of 0 (not round-off below it);
    the estimators run and the spectral and fit frequencies stay within tolerance."""
    names = [f"z{joint}{axis}" for joint in "OABC" for axis in "xyz"]
    with pytest.warns(PracticalRangeWarning, match="zOx"):
        design = load_design("literal").with_values({n: 0.0 for n in names})
    record = appendix_e.release_record(design, 4, duration_s=4.0)
    assert record.damping_ratio == 0.0
    estimates = appendix_e.release_estimator_table(record, padding_factor=4)
    rows = estimates.set_index(["key", "quantity"])
    assert abs(rows.loc[("fitn", "frequency"), "error"]) <= 0.5
    assert abs(rows.loc[("fitn", "damping"), "error"]) <= 0.1
