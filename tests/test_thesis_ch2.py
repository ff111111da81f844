"""Chapter 2's thesis layer (microscope_support.thesis.ch2, readings, model_updating) and its
book tables (microscope_support.book.chapters.ch2_model), for the thesis's design and for
what-if designs (issue 13): a design with an overdamped mode in configuration 1
(TBx = 2000 N m/rad) and one far beyond the linear range (TAy = 1e-3 N m/rad, Mmic = 0.5 kg).
"""

import math
import re
import warnings

import numpy as np
import pytest

from microscope_support import data_files, evaluate, load_design
from microscope_support.book.chapters import ch2_model as book
from microscope_support.book.glue import NOT_DEFINED, declarations
from microscope_support.design import PracticalRangeWarning
from microscope_support.model.matrices import configuration_numbers
from microscope_support.thesis import ch2, readings
from microscope_support.thesis.model_updating import listing_comparison, pair_modes, unpaired_model_modes

OVERDAMPED = {"TBx": 2.0e3}
# Joint A nearly free: 1e-3 N m/rad; the force keeps it inside the linear range (0.07 rad).
EXTREME = {"TAy": 1.0e-3, "Mmic": 0.5, "Fz": -5.0e-5}


def _designs(overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        return {name: load_design(name).with_values(overrides) for name in ch2.READINGS}


# ------------------------------------------------------------------ Tables 2.1 and 2.2
def test_table_2_1_is_data_configurations_with_the_models_angles():
    table = ch2.table_2_1()
    stored = data_files.configurations_table()
    assert table["configuration"].tolist() == stored["number"].tolist() == list(configuration_numbers())
    assert np.array_equal(table["axis1_2_deg"], stored["axis1_2_deg"])
    assert np.array_equal(table["axis3_deg"], stored["axis3_deg"])
    # Table 2.2's axis1 = axis2 = -pi/2 is configuration 1: the model's angles are the negatives.
    assert np.allclose(table["model_axis1_2_deg"], -stored["axis1_2_deg"])
    assert np.allclose(table["model_axis3_deg"], stored["axis3_deg"])
    assert math.isclose(data_files.design_value("axis1"), math.radians(table.loc[0, "model_axis1_2_deg"]))


def test_table_2_2_holds_every_design_variable_with_its_value():
    table = ch2.table_2_2()
    stored = data_files.design_variables_table()
    assert len(table) == len(stored) == 60  # Table 2.2's 59 and the Support's inclination
    assert table["name"].tolist() == stored["name"].tolist()
    assert np.array_equal(table["value"], stored["value"])
    notes = " ".join(table["note"])
    # The notes say how a value is read; the data's bookkeeping stays out of the page.
    assert "tied_to" not in notes and "practical" not in notes and "study range" not in notes
    assert table.set_index("name").loc["L2", "note"].startswith("Table 2.2 prints 0.55")
    assert "N m s/rad" in table.set_index("name").loc["zAx", "note"]
    assert set(table["source"]) <= {"Table 2.2", "Table 2.2; section 4.1.1", "section 4.1.1"}


def test_table_2_2_markdown_prints_stiffnesses_as_table_2_2():
    text = book.table("tab-table-2-2", ch2.table_2_2()).data
    assert "| `TOx` | 2.78\u00a0×\u00a010⁵ | N m/rad |" in text
    assert "| `L2` | 0.5464 | m |" in text
    assert ":name: tab-table-2-2" in text


# ------------------------------------------------------------------ section 2.2, Table 4.12
def test_headline_thesis_values_come_from_data():
    frame = ch2.headline(load_design(), (1, 4))
    values = ch2.headline_values(frame)
    t412 = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    assert values["f1_config4_thesis"] == t412.loc[4, "first_frequency_hz"]
    assert values["zeta1_config1_thesis"] == t412.loc[1, "damping_ratio_pct"]
    assert values["static_config4_thesis"] == data_files.scalar("static_deflection_config4_mm")
    assert values["s_config1_thesis"] == data_files.scalar("objective_s_config1_mm")
    assert values["f1_config4_diff"] == pytest.approx((values["f1_config4_model"] / 3.01 - 1) * 100)
    assert set(values) <= set(declarations("ch2_model"))


def test_listing_of_the_thesis_design_pairs_all_twelve_modes():
    listing = ch2.mode_listing(_designs({}))
    assert len(listing) == 12 and listing["mode"].notna().all()
    assert (listing["literal_kind"] == "underdamped").all()
    updated = ch2.listing_values(listing, "updated")
    assert updated["listing_within_1pct_updated"] == 12
    assert updated["listing_max_pct_updated"] <= 1.0
    literal = ch2.listing_values(listing, "literal")
    assert literal["listing_worst_mode_literal"] == 7  # the Yoke-yaw mode the updated reading fixes
    assert "every mode of the model is underdamped" in ch2.listing_remark(listing).lower()


def test_pair_modes_leaves_reference_modes_without_a_counterpart():
    ref = np.array([1 + 10j, 1 + 20j, 1 + 30j])
    assert pair_modes(np.array([1.1 + 30j, 0.9 + 10.5j]), ref).tolist() == [1, -1, 0]
    assert pair_modes(np.array([]), ref).tolist() == [-1, -1, -1]


def test_overdamped_mode_is_listed_as_such_and_the_rest_compared():
    """TBx = 2000 N m/rad: one mode of configuration 1 is overdamped (issue 13)."""
    designs = _designs(OVERDAMPED)
    result = evaluate(designs["literal"], 1)
    overdamped = np.flatnonzero(result.damping_ratios >= 1)
    assert overdamped.size == 1
    extra = unpaired_model_modes(designs["literal"])
    assert extra["overdamped"].tolist() == [True]
    assert extra["model_mode"].tolist() == [overdamped[0] + 1]
    table = listing_comparison(designs["literal"])
    assert len(table) == 12 and table["model_frequency_hz"].isna().sum() == 1
    listing = ch2.mode_listing(designs)
    assert (listing["literal_kind"] == "overdamped").sum() == 1
    assert (listing["updated_kind"] == "overdamped").sum() == 1
    values = ch2.listing_values(listing, "literal")
    assert 0 <= values["listing_within_1pct_literal"] <= 11
    assert math.isfinite(values["listing_max_pct_literal"])
    remark = ch2.listing_remark(listing)
    lone = int(listing.loc[listing["literal_kind"] == "no counterpart", "mode"].iloc[0])
    assert "overdamped" in remark and f"mode {lone} has no underdamped counterpart" in remark
    text = book.listing_table(listing).data
    assert "(overdamped)" in text and NOT_DEFINED in text and "model only" in text
    assert "nan" not in text.lower()


@pytest.mark.parametrize("overrides", [OVERDAMPED, EXTREME], ids=["TBx", "TAy-Mmic"])
def test_every_chapter_2_table_builds_for_a_what_if_design(overrides):
    designs = _designs(overrides)
    design, other = designs["literal"], designs["updated"]
    frame = ch2.table_4_12(design, other)
    values = {**ch2.headline_values(ch2.headline(design)), **ch2.table_4_12_values(design, frame)}
    listing = ch2.mode_listing(designs)
    for reading in ch2.READINGS:
        values.update(ch2.listing_values(listing, reading))
    assert set(values) <= set(declarations("ch2_model"))
    shown = [
        book.headline_table(ch2.headline(design)),
        book.listing_table(listing),
        book.table_4_12_table(frame, "literal", "updated"),
        book.table("tab-settling-times", frame),
    ]
    for output in shown:
        assert "nan" not in output.data.lower() and "True" not in output.data
    if overrides is EXTREME:
        # The first mode of every configuration is an overdamped mechanism; eq. 1.4.1 uses the
        # first underdamped one; inside the linear range, the page has no warning box.
        assert all(evaluate(design, c).first_mode == 1 for c in configuration_numbers())
        assert book.design_warning(design) is None
        assert (listing["literal_kind"] == "overdamped").sum() == 1
    else:
        assert book.design_warning(design) is None


def test_table_4_12_and_the_mean_settling_time():
    design, other = load_design("literal"), load_design("updated")
    frame = ch2.table_4_12(design, other)
    assert frame["configuration"].tolist() == list(configuration_numbers())
    values = ch2.table_4_12_values(design, frame)
    assert values["mean_ts_thesis_printed"] == data_files.scalar("model_settling_time_s")
    # Eq. 1.4.1 on Table 4.12 gives the printed 6.42 s (to its rounding).
    assert values["mean_ts_thesis_recomputed"] == pytest.approx(6.42, abs=0.005)
    assert values["mean_ts_model"] == pytest.approx(frame["model_settling_time_s"].mean())
    assert values["t412_max_freq_pct"] == pytest.approx(frame["frequency_difference_pct"].abs().max())
    text = book.table_4_12_table(frame, "literal", "updated").data
    assert ":name: tab-table-4-12" in text and "Updated ζ1 (%)" in text and "Δζ1 (pp)" in text


def test_errata_recomputations():
    values = ch2.errata()
    assert values["erratum_held_force_n"] == pytest.approx(10.0)  # -Fz during the hold
    assert values["erratum_window_printed"] == pytest.approx(0.3)
    assert values["erratum_window_steps"] == 750
    # Section 4.1.1: 0.45 m horizontal and 0.31 m vertical.
    assert values["erratum_support_horizontal_m"] == pytest.approx(0.45, abs=5e-4)
    assert values["erratum_support_vertical_m"] == pytest.approx(0.31, abs=5e-4)


# ------------------------------------------------------------------ the model's variants
def test_evaluate_variant_keeps_evaluates_window_and_checks():
    design = load_design()
    chosen = readings.evaluate_variant(design, 4, None, t_end_s=30.0)
    assert chosen.t_end_s == 30.0 and chosen.t_step_s == evaluate(design, 4).t_step_s
    variant = readings.evaluate_variant(design, 4, {"support_inertia_frame": "support_yaw"}, t_end_s=30.0)
    assert variant.t_end_s == 30.0
    assert not np.allclose(variant.matrices.mass, chosen.matrices.mass)
    with pytest.raises(ValueError, match="t_end_s"):
        readings.evaluate_variant(design, 4, {"support_inertia_frame": "support_yaw"}, t_end_s=1.0)


def test_evidence_values_are_the_declared_ones():
    evidence = readings.variant_evidence(load_design())
    values = readings.evidence_values(evidence, load_design())
    declared = {name for name in declarations("ch2_model") if name.startswith("ev_")}
    assert set(values) == declared
    assert values["ev_frames_chosen_freq_pct"] < values["ev_frames_tilted_b_freq_pct"]
    assert values["ev_mode7_adams_hz"] == pytest.approx(100.5781)
    tables = book.evidence_tables(evidence)
    assert len(tables) == 7
    for label, output in tables.items():
        assert f":name: {label}" in output.data
        header = next(line for line in output.data.splitlines() if line.startswith("| "))
        assert not re.search(r"\b[a-z]+_[a-z_]+\b", header), header  # no snake_case headers
        assert "True" not in output.data and "False" not in output.data


def test_glue_declarations_are_unique_and_formatted():
    declared = declarations("ch2_model")
    for entry in declared.values():
        if entry.kind in ("number", "integer"):
            assert entry.format, entry.name
            format(1.0 if entry.kind == "number" else 1, entry.format)
        else:
            assert entry.format == "", entry.name


def test_the_page_warns_with_the_library_s_caveats_for_an_undamped_stand():
    """An undamped stand is inside the model's validity but never settles: chapter 2's box
    gives the library's caveat (microscope_support.validity), naming the variables."""
    undamped = {f"z{j}{a}": 0.0 for j in "OABC" for a in "xyz"}
    design = _designs(undamped)["literal"]
    warning = book.design_warning(design)
    assert warning is not None and "never settles" in warning.data and "zAy = 0" in warning.data
