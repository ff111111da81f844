"""Acceptance of the stand model against the thesis's own model results (data/thesis).

Tolerances are those of the model issue: Table 4.12 first frequency within 2.5 % and
damping within 0.5 percentage points; configuration 4's second and third frequencies
within 3 %; configuration 1's modes 1-3 within 3 %; static deflections and Table 3.2's
modelled CoM deflections within 8 %; S within 8 %.
"""

import numpy as np
import pytest

from microscope_support import evaluate, load_design
from microscope_support import data_files
from microscope_support.thesis.model_updating import configuration_comparison, listing_comparison

READINGS = ["literal", "updated"]


@pytest.fixture(scope="module", params=READINGS)
def design(request):
    return load_design(request.param)


def test_table_4_12_first_mode_all_configurations(design):
    table = configuration_comparison(design)
    assert len(table) == 6
    assert np.all(np.abs(table["frequency_difference_pct"]) <= 2.5), table
    assert np.all(np.abs(table["damping_difference_pp"]) <= 0.5), table


def test_configuration_4_second_and_third_modes(design):
    result = evaluate(design, 4)
    for mode, key in ((1, "model_second_frequency_config4_hz"), (2, "model_third_frequency_config4_hz")):
        thesis = data_files.scalar(key)
        assert result.frequencies_hz[mode] == pytest.approx(thesis, rel=0.03), key


def test_configuration_1_listing_first_three_modes(design):
    table = listing_comparison(design)
    assert len(table) == 12
    first_three = table[table["mode"] <= 3]
    assert np.all(np.abs(first_three["frequency_difference_pct"]) <= 3.0), first_three


def test_updated_reading_listing_quality():
    """The fitted reading: all 12 modes of configuration 1 within 1 % in frequency and
    0.5 percentage points in damping (the model issue's goal)."""
    table = listing_comparison(load_design("updated"))
    assert np.all(np.abs(table["frequency_difference_pct"]) <= 1.0), table
    assert np.all(np.abs(table["damping_difference_pp"]) <= 0.5), table


@pytest.mark.parametrize(
    "configuration, key", [(4, "static_deflection_config4_mm"), (1, "static_deflection_config1_mm")]
)
def test_updated_reading_static_deflection_at_d(configuration, key):
    """The updated reading reads the thesis's microscope deflection at D (within 2 %)."""
    from microscope_support.thesis.model_updating import static_deflection_at_d_mm

    assert static_deflection_at_d_mm(load_design("updated"), configuration) == pytest.approx(
        data_files.scalar(key), rel=0.02
    )


def test_stored_updated_reading_is_the_fit():
    """data/model_readings.csv holds what fit_updated_reading computes (to its rounding)."""
    from microscope_support.thesis.model_updating import fit_updated_reading

    fit = fit_updated_reading()
    stored = load_design("updated")
    for name, value in fit.values.items():
        assert stored[name] == pytest.approx(value, rel=2e-3), name
    assert fit.cost < 0.01 * fit.initial_cost


def test_literal_reading_misses_mode_7_as_the_text_implies():
    """Table 2.2's Imic = 0.1 kg m^2 puts the Yoke-yaw mode near 64 Hz, not Adams's 100.6 Hz:
    the evidence for fitting the microscope's effective inertia (book/model-readings.md)."""
    table = listing_comparison(load_design("literal")).set_index("mode")
    assert table.loc[7, "frequency_difference_pct"] < -30
    assert abs(listing_comparison(load_design("updated")).set_index("mode").loc[7, "frequency_difference_pct"]) < 1


@pytest.mark.parametrize(
    "configuration, key", [(4, "static_deflection_config4_mm"), (1, "static_deflection_config1_mm")]
)
def test_static_deflection_of_the_microscope(design, configuration, key):
    result = evaluate(design, configuration)
    assert result.static_deflection_mm == pytest.approx(data_files.scalar(key), rel=0.08)


@pytest.mark.parametrize("body", ["Arm", "Yoke"])
def test_table_3_2_modelled_com_deflections(design, body):
    table = data_files.read_table("table_3_2_com_deflection").set_index("body")
    result = evaluate(design, 4)
    model = abs(result.static_deflections_mm.loc[f"CoM {body}", "z"])
    assert model == pytest.approx(table.loc[body, "modelled_mm"], rel=0.08)


@pytest.mark.parametrize("configuration, key", [(4, "objective_s_config4_mm"), (1, "objective_s_config1_mm")])
def test_objective_s(design, configuration, key):
    result = evaluate(design, configuration)
    assert result.objective_s_mm == pytest.approx(data_files.scalar(key), rel=0.08)


def test_objective_s_is_four_thirds_of_the_travelled_distance():
    """Eq. 2.1.2 as Adams evaluates it is t_end/(t_end - 5 s) = 4/3 times the plain
    integral of |v| from 5 s to 20 s (up to the Riemann sum on the 0.02 s grid)."""
    result = evaluate(load_design(), 4)
    assert result.objective_s_mm == pytest.approx(4 / 3 * result.travelled_distance_mm, rel=0.01)
