"""The errata of thesis chapter 3 and Appendix E, recomputed from the thesis's own numbers.

:func:`errata_values` computes the value behind each erratum of section 3.1, Tables
3.1-3.3 and the script of Appendix E (the errata are explained in the module docstrings of
:mod:`microscope_support.thesis.appendix_e` and
:mod:`microscope_support.thesis.fumu_comparison`); :func:`errata_table` lays them out as
where, what is printed, what follows, the unit and a note. The chapter 3 notebook glues each
value as ``erratum_<key>``; the book's errata page shows them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import pandas as pd

from microscope_support import data_files
from microscope_support.signals import fumu, laser
from microscope_support.thesis import appendix_e
from microscope_support.thesis.fumu_comparison import (
    end_mass_interval_kg,
    eq_3_2_2_record,
    table_3_3,
    table_3_3_parameters,
)
from microscope_support.thesis.static_equalisation import measured_point_deflections_mm

__all__ = ["errata_values", "errata_table"]


def errata_values(record_length: int | None = None) -> dict[str, float]:
    """The recomputed value behind each chapter 3 / Appendix E erratum.

    Parameters
    ----------
    record_length : int, optional
        Length L of a free-decay record (for the Appendix E index ``L/2+1`` and the
        time-axis stretch ``L/(L-1)``); default 12 s at 1 kHz after the release plus one
        sample, as :func:`microscope_support.thesis.appendix_e.release_record` makes it.

    Returns
    -------
    dict of str to float
        Keys (units in the names): dac_levels, resolution_um,
        resolution_bipolar_um, resolution_thesis_um, cdisp_mm_per_v,
        cdisp_script_mm_per_v, cdisp_stiffness_bias_pct, cdisp_displacement_bias_pct,
        offset_difference_v, load_bias_pct, envelope_zeta_pct, envelope_zeta_config4_script,
        matlab_half_index, time_axis_stretch_pct, support_midpoint_mm,
        support_printed_mm, microscope_minus_d_mm, d_beyond_half_range_mm,
        standoff_margin_section_3_1_mm, standoff_margin_appendix_d_mm, fumu_matlab_hz,
        fumu_m_end_hz, fumu_k_rot_nm_per_rad, fumu_end_mass_low_kg, fumu_end_mass_high_kg.
    """
    stored = data_files.synthetic_laser_parameters()
    if record_length is None:
        record_length = int(round(stored["duration_s"] * stored["sampling_hz"])) + 1
    if isinstance(record_length, bool) or int(record_length) != record_length or record_length < 2:
        raise ValueError(f"record_length must be an integer >= 2, got {record_length!r}")
    range_m = data_files.scalar("laser_range_mm") * 1e-3
    output_v = (data_files.scalar("laser_output_min_v"), data_files.scalar("laser_output_max_v"))
    levels = laser.daq_levels(12)
    nominal = laser.sensor_scale_m_per_v(range_m, output_v)
    script = appendix_e.SCRIPT_SCALE_M_PER_V
    points = measured_point_deflections_mm()
    support_midpoint = 0.5 * (points["A"] + points["B"])
    com = data_files.read_table("table_3_2_com_deflection").set_index("body")
    standoff = data_files.scalar("laser_standoff_mm")
    window = (data_files.scalar("laser_window_start_mm"), data_files.scalar("laser_window_end_mm"))
    datasheet = appendix_e.APPENDIX_D_RANGE_MM
    table = table_3_3()
    parameters = table_3_3_parameters()
    simulation = eq_3_2_2_record(parameters, stored["duration_s"], stored["sampling_hz"])
    low_kg, high_kg = end_mass_interval_kg()
    return {
        "dac_levels": float(levels),
        "resolution_um": laser.laser_resolution_m(range_m, output_v, levels, (0.0, 10.0)) * 1e6,
        "resolution_bipolar_um": laser.laser_resolution_m(range_m, output_v, levels, (-10.0, 10.0)) * 1e6,
        "resolution_thesis_um": laser.laser_resolution_m(
            range_m, output_v, data_files.scalar("daq_levels_0_to_10v"), (0.0, 10.0)
        )
        * 1e6,
        "cdisp_mm_per_v": nominal * 1e3,
        "cdisp_script_mm_per_v": script * 1e3,
        "cdisp_stiffness_bias_pct": (nominal / script - 1) * 100,
        "cdisp_displacement_bias_pct": (script / nominal - 1) * 100,
        "offset_difference_v": appendix_e.SCRIPT_OFFSET_V - output_v[0],
        "load_bias_pct": float(appendix_e.script_load_bias().mean() * 100),
        "envelope_zeta_pct": laser.damping_ratio_from_envelope_zeta(appendix_e.SCRIPT_ENVELOPE_ZETA) * 100,
        "envelope_zeta_config4_script": laser.envelope_zeta_for_damping_ratio(
            data_files.scalar("damping_ratio_config4_pct") / 100
        ),
        "matlab_half_index": record_length / 2 + 1,
        "time_axis_stretch_pct": (record_length / (record_length - 1) - 1) * 100,
        "support_midpoint_mm": float(support_midpoint),
        "support_printed_mm": float(com.loc["Support", "measured_mm"]),
        "microscope_minus_d_mm": float(com.loc["Microscope", "measured_mm"] - points["D"]),
        "d_beyond_half_range_mm": float(points["D"] - data_files.scalar("laser_range_mm") / 2),
        "standoff_margin_section_3_1_mm": float(min(standoff - window[0], window[1] - standoff)),
        "standoff_margin_appendix_d_mm": float(min(standoff - datasheet[0], datasheet[1] - standoff)),
        "fumu_matlab_hz": float(
            laser.fit_damped_sines(simulation.tip_deflection_m, stored["sampling_hz"]).natural_frequency_hz[0]
        ),
        "fumu_m_end_hz": fumu.natural_frequency_eq_3_2_1_hz(
            table["M_end"], table["m_arm"], table["L"], table["k_transl"]
        ),
        "fumu_k_rot_nm_per_rad": parameters.rotational_stiffness_nm_per_rad,
        "fumu_end_mass_low_kg": low_kg,
        "fumu_end_mass_high_kg": high_kg,
    }


def errata_table(values: Mapping[str, float] | None = None) -> pd.DataFrame:
    """The chapter 3 / Appendix E errata: where, what is printed, what follows.

    Parameters
    ----------
    values : mapping, optional
        :func:`errata_values` (computed if not given).

    Returns
    -------
    pandas.DataFrame
        Columns key (the :func:`errata_values` key; the notebook glues it as
        ``erratum_<key>``; not for display), location, printed (NaN where the thesis
        prints no number), recomputed, unit, note.
    """
    v = errata_values() if values is None else values
    s = data_files.scalar
    fumu_table = table_3_3()
    points = measured_point_deflections_mm()
    microscope_printed = float(
        data_files.read_table("table_3_2_com_deflection").set_index("body").loc["Microscope", "measured_mm"]
    )
    rows = [
        (
            "dac_levels",
            "section 3.1",
            s("daq_levels_0_to_10v"),
            v["dac_levels"],
            "levels",
            "'2000 bits' for a 12-bit DAQ: 2**12 levels",
        ),
        (
            "resolution_um",
            "section 3.1",
            s("laser_resolution_um"),
            v["resolution_um"],
            "µm",
            "4096 levels over a 0-10 V input",
        ),
        (
            "resolution_bipolar_um",
            "section 3.1",
            s("laser_resolution_um"),
            v["resolution_bipolar_um"],
            "µm",
            "4096 levels over a -10..+10 V input",
        ),
        (
            "standoff_margin_appendix_d_mm",
            "section 3.1 / Appendix D",
            v["standoff_margin_section_3_1_mm"],
            v["standoff_margin_appendix_d_mm"],
            "mm",
            "margin of the 25 mm stand-off to the range ends: section 3.1's 22.5-27.5 mm "
            "window vs the datasheet's 20-25 mm",
        ),
        (
            "d_beyond_half_range_mm",
            "Table 3.1 / section 3.1",
            points["D"],
            v["d_beyond_half_range_mm"],
            "mm",
            "Table 3.1's deflection at D exceeds the half range (sensor at mid-range) by this",
        ),
        (
            "cdisp_stiffness_bias_pct",
            "Appendix E line 17",
            v["cdisp_script_mm_per_v"],
            v["cdisp_stiffness_bias_pct"],
            "%",
            "C_disp = 5/8.29 mm/V vs 5 mm / 8 V = 0.625 mm/V: stiffness bias",
        ),
        (
            "offset_difference_v",
            "Appendix E line 18",
            appendix_e.SCRIPT_OFFSET_V,
            v["offset_difference_v"],
            "V",
            "offset 1.9115 V vs the nominal 2 V output start",
        ),
        (
            "load_bias_pct",
            "Appendix E lines 44, 67",
            appendix_e.SCRIPT_LOADS_N[0],
            v["load_bias_pct"],
            "%",
            "loads typed 2..10 N for 0.2..1.0 kg (1.962..9.81 N)",
        ),
        (
            "envelope_zeta_pct",
            "Appendix E lines 106-108",
            appendix_e.SCRIPT_ENVELOPE_ZETA,
            v["envelope_zeta_pct"],
            "%",
            "zeta multiplies the peak frequency in Hz: a damping ratio of zeta/2pi",
        ),
        (
            "matlab_half_index",
            "Appendix E line 85",
            math.nan,
            v["matlab_half_index"],
            "index",
            "P2(1:L/2+1) is not an integer index for an odd record length L",
        ),
        (
            "time_axis_stretch_pct",
            "Appendix E lines 22, 76",
            math.nan,
            v["time_axis_stretch_pct"],
            "%",
            "linspace(0, L/1000, L) has the step L/(1000(L-1))",
        ),
        (
            "support_midpoint_mm",
            "Table 3.2",
            v["support_printed_mm"],
            v["support_midpoint_mm"],
            "mm",
            "CoM Support: midpoint of A and B of Table 3.1",
        ),
        (
            "microscope_minus_d_mm",
            "Table 3.2",
            microscope_printed,
            v["microscope_minus_d_mm"],
            "mm",
            "CoM Microscope (at D) minus Table 3.1's D",
        ),
        (
            "fumu_matlab_hz",
            "section 3.2",
            s("fumu_matlab_frequency_hz"),
            v["fumu_matlab_hz"],
            "Hz",
            "eq. 3.2.2 integrated: the printed 3.35 Hz reads as 5.35 Hz",
        ),
        (
            "fumu_m_end_hz",
            "Table 3.3",
            fumu_table["f_n"],
            v["fumu_m_end_hz"],
            "Hz",
            "eq. 3.2.1 with the printed end mass of 20.0 kg; 26.8 kg (garbled first row) gives the printed frequency",
        ),
        (
            "fumu_k_rot_nm_per_rad",
            "Table 3.3",
            fumu_table["k_rot"],
            v["fumu_k_rot_nm_per_rad"],
            "N m/rad",
            "rotational stiffness = translational stiffness × L²",
        ),
    ]
    return pd.DataFrame(rows, columns=["key", "location", "printed", "recomputed", "unit", "note"])
