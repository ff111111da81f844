"""Tests of microscope_support.signals.fumu (the one-link physics of thesis section 3.2, eqs.
3.2.1 and 3.2.2) with Table 3.3 as microscope_support.thesis.fumu_comparison reads it.

Thesis values come from data/thesis/table_3_3_fumu.csv, section_3_2_fumu_mode_listing.csv
and scalar_results.csv. Tolerances:
* a reading reproduces a printed frequency if it rounds to it: within 0.005 Hz of 5.35 Hz;
* the integrated eq. 3.2.2 agrees with the analytical frequency within 1e-5 (relative) and
  returns the damping ratio it was given within 0.002 percentage points (fit) / 0.01 (log
  decrement); through the synthetic laser within 0.5 % and 0.05 percentage points.
"""

from __future__ import annotations

import numpy as np
import pytest

from microscope_support.signals import fumu
from microscope_support.signals import laser as measurement
from microscope_support.signals.sensor import synthetic_laser_signal
from microscope_support.thesis import fumu_comparison
from microscope_support.data_files import read_table, scalar, synthetic_laser_parameters

PRINTED_ROUNDING_HZ = 0.005

TABLE = fumu_comparison.table_3_3()
LASER = synthetic_laser_parameters()


@pytest.fixture(scope="module")
def reading():
    return fumu_comparison.table_3_3_parameters()


@pytest.fixture(scope="module")
def simulation(reading):
    return fumu.simulate_eq_3_2_2(reading, duration_s=LASER["duration_s"], sampling_hz=LASER["sampling_hz"])


def test_first_row_as_end_mass_reproduces_5_35_hz(reading):
    frequency = fumu.natural_frequency_eq_3_2_1_hz(TABLE["M_first_row"], TABLE["m_arm"], TABLE["L"], TABLE["k_transl"])
    assert abs(frequency - TABLE["f_n"]) <= PRINTED_ROUNDING_HZ
    assert abs(frequency - scalar("fumu_analytical_frequency_hz")) <= PRINTED_ROUNDING_HZ
    # the rotational form k_rot = k L^2, J = (m/3 + M) L^2 is eq. 3.2.1 times L / L
    assert reading.natural_frequency_hz == pytest.approx(frequency, rel=1e-12)


def test_printed_end_mass_does_not_reproduce_5_35_hz():
    frequency = fumu.natural_frequency_eq_3_2_1_hz(TABLE["M_end"], TABLE["m_arm"], TABLE["L"], TABLE["k_transl"])
    assert frequency - TABLE["f_n"] > 0.5  # 6.185 Hz
    with_arm = fumu.natural_frequency_eq_3_2_1_hz(
        TABLE["M_end"] + TABLE["m_arm"], TABLE["m_arm"], TABLE["L"], TABLE["k_transl"]
    )
    assert with_arm - TABLE["f_n"] > 0.5  # 5.968 Hz


def test_only_the_inverted_gravity_form_with_26_8_kg_rounds_to_5_35_hz():
    matches = [
        row
        for row in fumu_comparison.table_3_3_readings()
        if abs(row["natural_frequency_hz"] - TABLE["f_n"]) <= PRINTED_ROUNDING_HZ
    ]
    assert len(matches) == 1
    assert matches[0]["end_mass_kg"] == TABLE["M_first_row"]
    assert matches[0]["gravity_model"] == "inverted"


def test_rotational_stiffness_matches_table_3_3(reading):
    # k_rot = 31250 * 0.70**2 = 15312.5 N m/rad, printed as 15312
    assert abs(reading.rotational_stiffness_nm_per_rad - TABLE["k_rot"]) <= 0.5


def test_reading_is_within_0_2_percent_of_the_adams_listing(reading):
    adams = read_table("section_3_2_fumu_mode_listing").iloc[0]
    assert reading.natural_frequency_hz == pytest.approx(adams["undamped_natural_frequency_hz"], rel=2e-3)


def test_integrated_eq_3_2_2_matches_the_analytical_frequency_and_damping(reading, simulation):
    estimates = fumu.estimate_from_record(simulation.tip_deflection_m, LASER["sampling_hz"])
    assert estimates.fit_natural_frequency_hz == pytest.approx(reading.natural_frequency_hz, rel=1e-5)
    assert abs(estimates.fit_damping_ratio - reading.damping_ratio) <= 2e-5
    assert estimates.log_decrement_natural_frequency_hz == pytest.approx(reading.natural_frequency_hz, rel=1e-5)
    assert abs(estimates.log_decrement_damping_ratio - reading.damping_ratio) <= 1e-4
    # the damping ratio put in is Table 3.3's measured 0.54 %
    assert reading.damping_ratio == pytest.approx(TABLE["zeta"] / 100)


def test_matlab_3_35_hz_is_not_what_eq_3_2_2_gives(simulation):
    """Eq. 3.2.2 oscillates at 5.35 Hz with Table 3.3's parameters: 3.35 Hz is a typo."""
    estimates = fumu.estimate_from_record(simulation.tip_deflection_m, LASER["sampling_hz"])
    assert abs(estimates.fit_natural_frequency_hz - scalar("fumu_analytical_frequency_hz")) <= PRINTED_ROUNDING_HZ
    assert abs(estimates.fit_natural_frequency_hz - scalar("fumu_matlab_frequency_hz")) > 1.5
    # the Matlab damping ratio, 0.55 %, is Table 3.3's 0.54 % within printing and method
    assert abs(estimates.fit_damping_ratio * 100 - scalar("fumu_matlab_damping_ratio_pct")) <= 0.015


def test_small_angle_linear_and_nonlinear_gravity_agree(reading):
    linear = fumu.simulate_eq_3_2_2(reading, duration_s=2.0, nonlinear_gravity=False)
    nonlinear = fumu.simulate_eq_3_2_2(reading, duration_s=2.0)
    scale = np.max(np.abs(linear.angle_rad))
    np.testing.assert_allclose(nonlinear.angle_rad, linear.angle_rad, atol=1e-6 * scale)


def test_gravity_models_order_the_frequencies(reading):
    frequencies = {
        model: fumu_comparison.table_3_3_parameters(gravity_model=model).natural_frequency_hz
        for model in fumu.GRAVITY_MODELS
    }
    assert frequencies["inverted"] < frequencies["none"] < frequencies["hanging"]
    horizontal = np.sqrt(TABLE["k_transl"] / (TABLE["m_arm"] / 3 + TABLE["M_first_row"]))
    assert frequencies["none"] == pytest.approx(horizontal / (2 * np.pi), rel=1e-12)
    for model in ("none", "hanging"):
        parameters = fumu_comparison.table_3_3_parameters(gravity_model=model)
        record = fumu.simulate_eq_3_2_2(parameters, duration_s=6.0)
        fit = measurement.fit_damped_sines(record.tip_deflection_m, 1000.0)
        assert fit.natural_frequency_hz[0] == pytest.approx(frequencies[model], rel=1e-5)


def test_estimators_through_the_synthetic_laser(reading, simulation):
    record = synthetic_laser_signal(simulation.tip_deflection_m)
    estimates = fumu.estimate_from_record(record, LASER["sampling_hz"])
    for frequency in (
        estimates.spectrum_peak_interpolated_hz,
        estimates.log_decrement_natural_frequency_hz,
        estimates.fit_natural_frequency_hz,
    ):
        assert frequency == pytest.approx(reading.natural_frequency_hz, rel=0.005)
    for zeta in (estimates.log_decrement_damping_ratio, estimates.fit_damping_ratio):
        assert abs(zeta - reading.damping_ratio) <= 5e-4
    assert abs(estimates.spectrum_peak_raw_hz - reading.natural_frequency_hz) <= LASER["sampling_hz"] / record.size


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: fumu.natural_frequency_eq_3_2_1_hz(-1.0, 1.5, 0.7, 31250), "end_mass_kg"),
        (lambda: fumu.natural_frequency_eq_3_2_1_hz(26.8, -1.5, 0.7, 31250), "arm_mass_kg"),
        (lambda: fumu.natural_frequency_eq_3_2_1_hz(26.8, 1.5, 0.0, 31250), "arm_length_m"),
        (lambda: fumu.natural_frequency_eq_3_2_1_hz(26.8, 1.5, 0.7, 100.0), "translational_stiffness_n_per_m"),
        (lambda: fumu.natural_frequency_eq_3_2_1_hz(26.8, 1.5, 0.7, 31250, -9.81), "gravity_m_per_s2"),
        (lambda: fumu_comparison.table_3_3_parameters(damping_ratio=1.0), "damping_ratio"),
        (lambda: fumu_comparison.table_3_3_parameters(gravity_model="sideways"), "gravity_model"),
        (
            lambda: fumu_comparison.table_3_3_parameters(translational_stiffness_n_per_m=100.0),
            "translational_stiffness_n_per_m",
        ),
        (lambda: fumu_comparison.table_3_3_parameters(end_mass_row="M_total"), "end_mass_row"),
        (
            lambda: fumu.simulate_eq_3_2_2(fumu_comparison.table_3_3_parameters(), initial_angle_rad=0.0),
            "initial_angle_rad",
        ),
        (lambda: fumu.simulate_eq_3_2_2(fumu_comparison.table_3_3_parameters(), duration_s=-1), "duration_s"),
        (lambda: fumu.simulate_eq_3_2_2(fumu_comparison.table_3_3_parameters(), sampling_hz=0), "sampling_hz"),
        (lambda: fumu.simulate_eq_3_2_2("not parameters"), "parameters"),
    ],
)
def test_bad_input_raises_value_error_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()
