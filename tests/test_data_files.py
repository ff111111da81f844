"""Internal-consistency checks of the CSV files in data/ and of the loader.

Every number compared here is read from data/; tolerances are stated next to each check and
follow from the number of digits the thesis prints (half a unit, or one unit, of the last
printed digit).
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pandas as pd
import pytest

from microscope_support import data_files as df

G_M_PER_S2 = 9.81  # standard gravity for eq. 3.2.1 (the thesis writes g without a value)

TABLE_2_2_NAMES = (
    [f"T{j}{a}" for j in "OABC" for a in "xyz"]
    + [f"z{j}{a}" for j in "OABC" for a in "xyz"]
    + ["M1", "M2", "M3", "M4", "Mmic", "L1", "L2", "L3", "L4", "Fx", "Fy", "Fz"]
    + [f"{i}-I{a}{a}" for i in range(1, 5) for a in "xyz"]
    + ["Imic"]
    + [f"axis{i}" for i in range(1, 7)]
    + [f"CoM{i}" for i in range(1, 5)]
)
GROUPS = {"stiffness", "damping", "mass", "length", "force", "inertia", "angle", "centre_of_mass", "geometry"}
ELEMENTS = {"O", "A", "B", "C", "Base", "Support", "Arm", "Yoke", "Microscope"}


@pytest.fixture(scope="module")
def dv() -> pd.DataFrame:
    return df.design_variables_table().set_index("name")


def all_csv_files():
    root = df.data_dir()
    return sorted(root.glob("*.csv")) + sorted((root / "thesis").glob("*.csv"))


# --- design_variables.csv ---------------------------------------------------------------


def test_every_table_2_2_name_present_exactly_once():
    table = df.design_variables_table()
    counts = table["name"].value_counts()
    assert len(TABLE_2_2_NAMES) == df.scalar("design_variable_count")
    for name in TABLE_2_2_NAMES:
        assert counts.get(name, 0) == 1, name
    extra = table.loc[~table["name"].isin(TABLE_2_2_NAMES)]
    assert set(extra["group"]) == {"geometry"}
    assert list(extra["name"]) == ["support_inclination"]


def test_vocabularies_values_units_sources(dv):
    assert set(dv["group"]) <= GROUPS
    assert set(dv["study_mode"]) <= {"relative", "absolute", "none"}
    assert np.isfinite(dv["value"]).all()
    assert dv["unit"].notna().all() and (dv["unit"].str.strip() != "").all()
    assert dv["source"].notna().all() and (dv["source"].str.strip() != "").all()
    # elements: joints or bodies; only the axis angles have none (the thesis does not map axes to joints)
    with_element = dv.loc[dv["group"] != "angle", "element"]
    assert set(with_element) <= ELEMENTS
    assert dv.loc[dv["group"] == "angle", "element"].isna().all()


def test_damping_unit_and_reading_note(dv):
    damping = dv[dv["group"] == "damping"]
    assert len(damping) == 12
    assert (damping["unit"] == "N*m*s/rad").all()
    assert damping["note"].str.contains("labelled Ns/m in Table 2.2").all()


def test_study_ranges_match_chapter_4_and_contain_value(dv):
    for name, row in dv.iterrows():
        v = row["value"]
        if row["study_mode"] == "relative":  # sections 4.1.1-4.1.5: -20 % .. +20 %
            assert row["study_min"] == pytest.approx(min(0.8 * v, 1.2 * v), rel=1e-12), name
            assert row["study_max"] == pytest.approx(max(0.8 * v, 1.2 * v), rel=1e-12), name
        elif row["study_mode"] == "absolute":  # section 4.1.6: 10 % .. 90 %
            assert (row["study_min"], row["study_max"]) == (0.1, 0.9), name
        else:
            assert math.isnan(row["study_min"]) and math.isnan(row["study_max"]), name
            continue
        assert row["study_min"] <= v <= row["study_max"], name
    modes = dv.groupby("group")["study_mode"].agg(set).to_dict()
    for group in ("stiffness", "damping", "mass", "length", "inertia"):
        assert modes[group] == {"relative"}, group
    assert modes["centre_of_mass"] == {"absolute"}
    assert modes["force"] == modes["angle"] == {"none"}


def test_practical_ranges_contain_value(dv):
    given = dv.dropna(subset=["practical_min", "practical_max"], how="all")
    assert given[["practical_min", "practical_max"]].notna().all().all()  # both or neither
    for name, row in given.iterrows():
        assert row["practical_min"] - 1e-12 <= row["value"] <= row["practical_max"] + 1e-12, name
    for name, row in dv[dv["practical_min"].isna()].iterrows():
        assert "no" in row["note"] or "not" in row["note"], f"{name}: empty practical range must be explained"
    assert (dv.loc["Mmic", "practical_min"], dv.loc["Mmic", "practical_max"]) == (9.0, 12.0)


def test_tied_variables_equal_their_partner_and_44_remain(dv):
    ties = df.tied_variables()
    assert ties == {"TOz": "TOx", "zOz": "zOx", "1-Izz": "1-Ixx", "2-Izz": "2-Ixx", "3-Izz": "3-Iyy", "4-Izz": "4-Ixx"}
    for name, partner in ties.items():
        assert dv.loc[name, "value"] == dv.loc[partner, "value"], name
        assert dv.loc[name, "group"] == dv.loc[partner, "group"], name
        for column in ("study_min", "study_max", "practical_min", "practical_max"):
            a, b = dv.loc[name, column], dv.loc[partner, column]
            assert (math.isnan(a) and math.isnan(b)) or a == b, (name, column)
    table_2_2 = dv.loc[TABLE_2_2_NAMES]
    not_studied = table_2_2["group"].isin(["force", "angle"]) | table_2_2.index.isin(list(ties))
    assert (~not_studied).sum() == df.scalar("parametric_variable_count")


def test_support_length_and_inclination_reproduce_section_4_1_1(dv):
    length, incl = dv.loc["L2", "value"], dv.loc["support_inclination", "value"]
    half_unit = 0.005 + 1e-12  # values printed with two decimals
    assert round(length, 2) == 0.55  # Table 2.2 prints 0.55
    assert abs(length * math.cos(incl) - df.scalar("support_horizontal_length_config4_m")) <= half_unit
    assert abs(length * math.sin(incl) - df.scalar("support_vertical_length_config4_m")) <= half_unit


def test_axis_ranges_cover_initial_values_and_configurations(dv):
    configurations = df.configurations_table()
    assert list(configurations["number"]) == [1, 2, 3, 4, 5, 6]
    for axis in ("axis1", "axis2"):
        lo, hi = dv.loc[axis, "practical_min"], dv.loc[axis, "practical_max"]
        for deg in configurations["axis1_2_deg"]:
            assert lo <= math.radians(deg) <= hi and lo <= -math.radians(deg) <= hi
    lo, hi = dv.loc["axis3", "practical_min"], dv.loc["axis3", "practical_max"]
    tol = 1e-12  # configuration 3 and 6 sit exactly on the -20 degree limit of Table 4.13
    assert all(lo - tol <= math.radians(d) <= hi + tol for d in configurations["axis3_deg"])
    assert dv.loc["axis1", "value"] == dv.loc["axis2", "value"] == -math.pi / 2


# --- all CSV files ----------------------------------------------------------------------


@pytest.mark.parametrize("path", all_csv_files(), ids=lambda p: p.name)
def test_every_row_has_a_source_and_a_unit(path):
    table = pd.read_csv(path)
    assert len(table) > 0
    assert "source" in table.columns
    assert table["source"].notna().all() and (table["source"].astype(str).str.strip() != "").all()
    if "unit" in table.columns:
        assert table["unit"].notna().all() and (table["unit"].astype(str).str.strip() != "").all()
    if "value" in table.columns:
        assert np.isfinite(table["value"].astype(float)).all()


def test_scalar_keys_unique_and_suffix_matches_unit():
    table = df.scalar_table()
    assert table["key"].is_unique
    suffix_unit = {
        "_mm_per_v": "mm/V",
        "_hz": "Hz",
        "_mm": "mm",
        "_m": "m",
        "_s": "s",
        "_pct": "%",
        "_kg": "kg",
        "_um": "um",
        "_v": "V",
    }
    for key, unit in zip(table["key"], table["unit"]):
        for suffix, expected in suffix_unit.items():
            if key.endswith(suffix):
                assert unit == expected, key
                break


# --- configuration performance tables ---------------------------------------------------


@pytest.mark.parametrize(
    "name", ["table_4_12_initial_performance", "table_4_14_improved_performance", "table_5_4_tmd_performance"]
)
def test_performance_tables_use_table_2_1_configurations(name):
    table = df.read_table(name)
    configurations = df.configurations_table()
    assert list(table["configuration"]) == list(configurations["number"])
    assert list(table["axis1_2_deg"]) == list(configurations["axis1_2_deg"])
    assert list(table["axis3_deg"]) == list(configurations["axis3_deg"])
    assert (table["first_frequency_hz"] > 0).all() and (table["damping_ratio_pct"] > 0).all()


def test_text_quotes_agree_with_table_4_12():
    t412 = df.read_table("table_4_12_initial_performance").set_index("configuration")
    assert t412.loc[1, "first_frequency_hz"] == df.scalar("first_frequency_config1_hz")
    assert t412.loc[1, "damping_ratio_pct"] == df.scalar("damping_ratio_config1_pct")
    assert t412.loc[4, "first_frequency_hz"] == df.scalar("first_frequency_config4_hz")
    assert t412.loc[4, "damping_ratio_pct"] == df.scalar("damping_ratio_config4_pct")
    assert t412["damping_ratio_pct"].min() == df.scalar("model_damping_ratio_min_pct")
    assert t412["damping_ratio_pct"].max() == df.scalar("model_damping_ratio_max_pct")
    # section 5.2: a lighter microscope raises the highest, a heavier one lowers the lowest frequency
    assert df.scalar("tmd_highest_frequency_hz") > t412.loc[2, "first_frequency_hz"] == t412["first_frequency_hz"].max()
    assert df.scalar("tmd_lowest_frequency_hz") < t412.loc[6, "first_frequency_hz"] == t412["first_frequency_hz"].min()


def test_settling_time_changes_follow_from_printed_times():
    # each time is printed to 0.01 s, so (t - t0)/t0 in percent is uncertain by about 0.15 points
    tol_pct = 0.15
    t0 = df.scalar("model_settling_time_s")
    change = lambda t: 100 * (t - t0) / t0  # noqa: E731
    assert (
        abs(change(df.scalar("improved_settling_time_s")) - df.scalar("improved_settling_time_change_pct")) <= tol_pct
    )
    assert (
        abs(change(df.scalar("tmd_practical_settling_time_s")) - df.scalar("tmd_practical_settling_time_change_pct"))
        <= tol_pct
    )
    assert (
        abs(
            -change(df.scalar("tmd_optimal_mu001_settling_time_s"))
            - df.scalar("tmd_optimal_mu001_settling_time_reduction_pct")
        )
        <= tol_pct
    )
    # known inconsistency (errata): 2.26 s gives 64.8 %, the thesis prints 65.8 %
    mu005 = -change(df.scalar("tmd_optimal_mu005_settling_time_s"))
    assert abs(mu005 - df.scalar("tmd_optimal_mu005_settling_time_reduction_pct")) > tol_pct
    note = df.scalar_table().set_index("key").loc["tmd_optimal_mu005_settling_time_reduction_pct", "note"]
    assert "does not follow" in note


# --- re-distribution grids (Tables 4.4, 4.5, 4.7) ----------------------------------------


def _grid_centre_check(name, row_col, col_col, row_centre, col_centre, step):
    table = df.read_table(name)
    rows, cols = sorted(table[row_col].unique()), sorted(table[col_col].unique())
    assert len(table) == 25 and len(rows) == len(cols) == 5  # "In total, 25 combinations"
    assert table["valid"].isin([0, 1]).all() and table["valid"].sum() == 5  # "only 5 of them are valid"
    assert np.allclose(np.diff(rows), step) and np.allclose(np.diff(cols), step)
    assert abs(rows[2] - row_centre) <= 0.005 + 1e-12 and abs(cols[2] - col_centre) <= 0.005 + 1e-12
    total = rows[2] + cols[2]
    same_sum = np.isclose(table[row_col] + table[col_col], total, atol=1e-9)
    assert (same_sum == table["valid"].astype(bool)).all()  # valid exactly where the sum is kept


def test_table_4_4_horizontal_redistribution_keeps_sum(dv):
    support_x = dv.loc["L2", "value"] * math.cos(dv.loc["support_inclination", "value"])
    _grid_centre_check(
        "table_4_4_horizontal_redistribution",
        "arm_lax_m",
        "support_lsx_m",
        dv.loc["L3", "value"],
        support_x,
        df.scalar("length_redistribution_step_m"),
    )


def test_table_4_5_vertical_redistribution_keeps_sum(dv):
    support_y = dv.loc["L2", "value"] * math.sin(dv.loc["support_inclination", "value"])
    _grid_centre_check(
        "table_4_5_vertical_redistribution",
        "support_lsy_m",
        "base_lby_m",
        support_y,
        dv.loc["L1", "value"],
        df.scalar("length_redistribution_step_m"),
    )


def test_table_4_7_mass_redistribution_keeps_sum(dv):
    _grid_centre_check(
        "table_4_7_mass_redistribution",
        "arm_mass_kg",
        "yoke_mass_kg",
        dv.loc["M3", "value"],
        dv.loc["M4", "value"],
        1.0,
    )
    best = df.scalar("best_mass_redistribution_arm_kg") + df.scalar("best_mass_redistribution_yoke_kg")
    assert best == dv.loc["M3", "value"] + dv.loc["M4", "value"]


# --- Adams mode listings ----------------------------------------------------------------


@pytest.mark.parametrize("name", ["section_2_2_mode_listing_config1", "section_3_2_fumu_mode_listing"])
def test_mode_listing_is_self_consistent(name):
    modes = df.read_table(name)
    # printed with 7 significant digits: relative rounding 5e-7 per number, allow 2e-6
    fn = np.hypot(modes["real_hz"], modes["imag_hz"])
    assert np.allclose(fn, modes["undamped_natural_frequency_hz"], rtol=2e-6, atol=0)
    assert np.allclose(-modes["real_hz"] / fn, modes["damping_ratio"], rtol=2e-6, atol=0)
    assert (np.diff(modes["imag_hz"]) > 0).all()  # Adams sorts by damped frequency


def test_mode_1_listing_matches_quoted_config1_values():
    mode1 = df.read_table("section_2_2_mode_listing_config1").iloc[0]
    assert round(mode1["undamped_natural_frequency_hz"], 2) == df.scalar("first_frequency_config1_hz")
    assert round(100 * mode1["damping_ratio"], 1) == df.scalar("damping_ratio_config1_pct")


# --- chapter 3: FUMU and static deflections --------------------------------------------


def _eq_3_2_1_hz(k_trans, length, m_arm, m_end):
    omega2 = (k_trans * length - m_arm * G_M_PER_S2 / 2 - m_end * G_M_PER_S2) / (m_arm * length / 3 + m_end * length)
    return math.sqrt(omega2) / (2 * math.pi)


def test_table_3_3_reading_of_the_garbled_mass():
    t = df.read_table("table_3_3_fumu").set_index("quantity")["value"]
    assert abs(t["k_rot"] - t["k_transl"] * t["L"] ** 2) <= 1.0  # k_rot printed without its .5
    f_printed = df.scalar("fumu_analytical_frequency_hz")
    assert f_printed == t["f_n"]
    # the 26.8 kg of the garbled first row reproduces 5.35 Hz (half a unit of 0.01 Hz) ...
    assert abs(_eq_3_2_1_hz(t["k_transl"], t["L"], t["m_arm"], t["M_first_row"]) - f_printed) <= 0.005
    # ... while the printed M_end = 20.0 kg does not (6.18 Hz)
    assert abs(_eq_3_2_1_hz(t["k_transl"], t["L"], t["m_arm"], t["M_end"]) - f_printed) > 0.5
    adams = df.read_table("section_3_2_fumu_mode_listing").iloc[0]
    assert abs(adams["undamped_natural_frequency_hz"] - f_printed) <= 0.01
    assert round(100 * adams["damping_ratio"], 2) == t["zeta"]


def test_table_3_2_measured_com_deflection_from_table_3_1(dv):
    joints = df.read_table("table_3_1_measured_deflection").set_index("point")["deflection_mm"]
    t32 = df.read_table("table_3_2_com_deflection").set_index("body")
    ends = {
        "Base": (0.0, joints["A"]),
        "Support": (joints["A"], joints["B"]),
        "Arm": (joints["B"], joints["C"]),
        "Yoke": (joints["C"], joints["D"]),
    }
    com = {"Base": "CoM1", "Support": "CoM2", "Arm": "CoM3", "Yoke": "CoM4"}
    tol = 0.01 + 1e-9  # one unit of the last printed digit (inputs and result are rounded)
    for body, (lo, hi) in ends.items():
        interpolated = lo + dv.loc[com[body], "value"] * (hi - lo)
        if body == "Support":  # documented inconsistency: 0.295 mm expected, 0.39 mm printed
            assert abs(interpolated - t32.loc[body, "measured_mm"]) > tol
            assert "inconsistent" in t32.loc[body, "note"]
        else:
            assert abs(interpolated - t32.loc[body, "measured_mm"]) <= tol, body
    assert abs(joints["D"] - t32.loc["Microscope", "measured_mm"]) <= tol
    assert t32.loc["Microscope", "modelled_mm"] == df.scalar("static_deflection_config4_mm")
    assert round(df.scalar("base_com_deflection_model_config4_mm"), 2) == t32.loc["Base", "modelled_mm"]


# --- chapter 5: SDOF and TMD tables ------------------------------------------------------


@pytest.fixture(scope="module")
def sdof() -> pd.Series:
    return df.read_table("table_5_1_sdof").set_index("quantity")["value"]


def test_table_5_1_follows_from_table_3_2_and_2_2(dv, sdof):
    t32 = df.read_table("table_3_2_com_deflection").set_index("body")["modelled_mm"].copy()
    t32["Base"] = df.scalar("base_com_deflection_model_config4_mm")  # eq. 5.1.6 uses the unrounded value
    masses = {"Base": "M1", "Support": "M2", "Arm": "M3", "Yoke": "M4", "Microscope": "Mmic"}
    y_l = t32["Yoke"]
    m_eff = sum(dv.loc[m, "value"] * (t32[body] / y_l) ** 2 for body, m in masses.items())  # eq. 5.1.6
    assert abs(m_eff - sdof["m1"]) <= 0.05  # printed 32.2
    k_eq = abs(dv.loc["Fz", "value"]) / (y_l * 1e-3)  # eq. 5.1.7
    assert abs(k_eq - sdof["k1"]) <= 60.0  # 0.94 mm printed to +/-0.005 mm -> +/-57 N/m
    assert abs(math.sqrt(sdof["k1"] / sdof["m1"]) / (2 * math.pi) - sdof["omega1"]) <= 0.005
    assert sdof["zeta1"] == pytest.approx(df.scalar("damping_ratio_config4_pct") / 100, rel=1e-12)


def _k2_tolerance(m2, omega2_hz):
    # omega2 printed to 0.01 Hz (+/-0.005) and k2 to 1 N/m (+/-0.5)
    return m2 * (2 * math.pi) ** 2 * 2 * omega2_hz * 0.005 + 0.5


def test_table_5_2_mass_and_stiffness(sdof):
    t = df.read_table("table_5_2_optimal_tmd")
    assert list(t["mu"]) == [0.10, 0.05, 0.01]
    for _, row in t.iterrows():
        assert row["m2_kg"] == pytest.approx(row["mu"] * sdof["m1"], rel=1e-9)
        k2 = row["m2_kg"] * (2 * math.pi * row["omega2_hz"]) ** 2
        assert abs(k2 - row["k2_n_per_m"]) <= _k2_tolerance(row["m2_kg"], row["omega2_hz"]), row["mu"]
        # omega2 = q_opt*omega1: q printed to 0.001 and omega2 to 0.01
        assert abs(row["q_opt"] * sdof["omega1"] - row["omega2_hz"]) <= 0.005 + 0.0005 * sdof["omega1"]


def test_table_5_3_mass_and_stiffness(sdof):
    row = df.read_table("table_5_3_practical_tmd").iloc[0]
    assert row["mu"] == df.scalar("tmd_bierum_diagram_mu")
    assert row["m2_kg"] == pytest.approx(row["mu"] * sdof["m1"], rel=1e-9)
    k2 = row["m2_kg"] * (2 * math.pi * row["omega2_hz"]) ** 2
    assert abs(k2 - row["k2_n_per_m"]) <= _k2_tolerance(row["m2_kg"], row["omega2_hz"])
    f1 = row["omega2_hz"] / df.scalar("tmd_bierum_green_point_q")
    assert abs(f1 - df.scalar("tmd_bierum_green_point_f1_hz")) <= 0.005


# --- simulation script, load function, laser --------------------------------------------


def test_simulation_and_load_times_are_ordered():
    t_end, t_step = df.scalar("simulation_t_end_s"), df.scalar("simulation_t_step_s")
    times = [
        df.scalar(k) for k in ("load_ramp_start_s", "load_ramp_end_s", "load_release_start_s", "load_release_end_s")
    ]
    assert times == sorted(times) and times[-1] < t_end
    assert float(t_end / t_step).is_integer()
    assert df.scalar("objective_window_start_s") == t_end - 0.75 * t_end == times[2]


def test_laser_resolution_and_synthetic_parameters():
    span_fraction = (df.scalar("laser_output_max_v") - df.scalar("laser_output_min_v")) / 10.0
    assert df.scalar("daq_levels_2_to_10v") == span_fraction * df.scalar("daq_levels_0_to_10v")
    resolution_um = 1e3 * df.scalar("laser_range_mm") / df.scalar("daq_levels_2_to_10v")
    assert abs(resolution_um - df.scalar("laser_resolution_um")) <= 0.05  # printed 3.1
    assert df.scalar("laser_window_end_mm") - df.scalar("laser_window_start_mm") == df.scalar("laser_range_mm")
    p = df.synthetic_laser_parameters()
    assert p["sampling_hz"] == df.scalar("laser_sampling_hz")
    assert p["resolution_m"] == pytest.approx(1e-6 * df.scalar("laser_resolution_um"), rel=1e-12)
    assert p["range_m"] == pytest.approx(1e-3 * df.scalar("laser_range_mm"), rel=1e-12)
    assert p["noise_std_m"] > 0 and p["duration_s"] > 0 and float(p["seed"]).is_integer()


# --- loader behaviour -------------------------------------------------------------------


def test_scalar_unknown_key_names_key_and_close_matches():
    with pytest.raises(KeyError) as excinfo:
        df.scalar("objective_s_config_4_mm")
    message = str(excinfo.value)
    assert "objective_s_config_4_mm" in message and "objective_s_config4_mm" in message


def test_design_value_and_read_table_errors():
    assert df.design_value("L2") == 0.5464
    with pytest.raises(KeyError, match="TOX"):
        df.design_value("TOX")
    with pytest.raises(ValueError, match="table_4_13"):
        df.read_table("table_4_13_joint_ranges")
    assert df.read_table("table_5_1_sdof.csv").equals(df.read_table("table_5_1_sdof"))


def test_data_dir_override(tmp_path, monkeypatch):
    copy = tmp_path / "data"
    shutil.copytree(df.data_dir(), copy)
    table = pd.read_csv(copy / "thesis" / "scalar_results.csv")
    table.loc[table["key"] == "objective_s_config4_mm", "value"] = 1.5
    table.to_csv(copy / "thesis" / "scalar_results.csv", index=False)
    monkeypatch.setenv(df.DATA_ENV_VAR, str(copy))
    assert df.data_dir() == copy.resolve()
    assert df.scalar("objective_s_config4_mm") == 1.5
    monkeypatch.setenv(df.DATA_ENV_VAR, str(tmp_path / "missing"))
    with pytest.raises(FileNotFoundError, match="missing"):
        df.data_dir()


def test_data_location_in_a_checkout_and_its_error(monkeypatch, tmp_path):
    """In a checkout (editable install) the data are the top-level data/ folder; an installed
    wheel carries them as package data (tests/test_wheel.py checks that side)."""
    monkeypatch.delenv(df.DATA_ENV_VAR, raising=False)
    assert df.installed_data_dir() is None
    assert df.data_dir() == df.CHECKOUT_DATA_DIR == df.DEFAULT_DATA_DIR
    assert (df.data_dir() / "design_variables.csv").is_file()
    monkeypatch.setattr(df, "CHECKOUT_DATA_DIR", tmp_path / "nowhere")
    with pytest.raises(
        FileNotFoundError,
        match=r"from the default location\) does not exist; the package was "
        r"installed without its data",
    ):
        df.data_dir()
