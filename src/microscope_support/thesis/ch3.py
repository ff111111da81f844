"""Thesis chapter 3 (validation against measurements): the numbers chapter 3 of the book glues.

Each function takes the frames and results of one step of the chapter
(:mod:`~microscope_support.thesis.static_equalisation` for section 3.1.1,
:mod:`~microscope_support.thesis.measured_dynamics` for section 3.1.2,
:mod:`~microscope_support.thesis.appendix_e` for Appendix E on synthetic records,
:mod:`~microscope_support.thesis.fumu_comparison` for section 3.2) and returns the thesis's
values beside the model's as ``{glue name: number}``, the names declared in
``book/chapters/ch3_validation.csv``. A value the design does not define is NaN or None
(glued as "not defined"); the sentences that say why are the book's
(:mod:`microscope_support.book.chapters.ch3_validation`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import pandas as pd

from microscope_support import data_files
from microscope_support._docstrings import shared_entries
from microscope_support.signals.synthetic_records import ReleaseRecord, SteppedLoadRecord
from microscope_support.thesis import appendix_e, fumu_comparison, static_equalisation

__all__ = [
    "static_point_values",
    "com_values",
    "compliance_values",
    "frequency_values",
    "damping_values",
    "sensor_values",
    "record_values",
    "stiffness_values",
    "estimator_values",
    "fumu_values",
]


_documented = shared_entries(
    reading='reading : str\n    The reading of the model compared ("literal" or "updated").',
    record="record : ReleaseRecord\n    The synthetic free decay (:func:`~microscope_support.thesis.appendix_e.release_record`).",
)


def _nan(value) -> float:
    return math.nan if value is None else float(value)


def _label_of(series: pd.Series, pick: str) -> str | None:
    """The index label of the smallest (``pick="idxmin"``) or largest value, None if all are NaN."""
    return str(getattr(series, pick)()) if series.notna().any() else None


@_documented
def static_point_values(points: pd.DataFrame, reading: str) -> dict:
    """Table 3.1 beside the model: the measured and the model's deflections by point, the
    load and the range of the ratio measured / model with its points.

    Parameters
    ----------
    points : pandas.DataFrame
        A table of :func:`~microscope_support.thesis.static_equalisation.static_point_table`.
    %(reading)s
    """
    by_point = points.set_index("point")
    ratios = by_point[f"ratio_{reading}"]
    values = {
        "t31_force_n": static_equalisation.table_3_1_force_n()[2],
        "static_ratio_min": ratios.min(),
        "static_ratio_max": ratios.max(),
        "static_ratio_min_point": _label_of(ratios, "idxmin"),
        "static_ratio_max_point": _label_of(ratios, "idxmax"),
    }
    for p, row in by_point.iterrows():
        values[f"t31_{p.lower()}_mm"] = row["measured_mm"]
        values[f"model_{p.lower()}_mm"] = row[f"model_{reading}_mm"]
    return values


@_documented
def com_values(com: pd.DataFrame, reading: str) -> dict:
    """Table 3.2 beside its recomputation from Table 3.1 and the model: the recomputation's
    differences, the model's differences from the thesis's model and the ratios measured /
    model (the book's and the thesis's).

    Parameters
    ----------
    com : pandas.DataFrame
        A table of :func:`~microscope_support.thesis.static_equalisation.com_table`.
    %(reading)s
    """
    by_body = com.set_index("body")
    others = by_body.drop(index="Support")
    ratio = by_body[f"ratio_{reading}"]
    support = by_body.loc["Support"]
    return {
        "com_recompute_max_other_mm": others["measured_difference_mm"].abs().max(),
        "com_recompute_support_mm": support["measured_difference_mm"],
        "com_model_diff_min_pct": by_body[f"model_{reading}_difference_pct"].min(),
        "com_model_diff_max_pct": by_body[f"model_{reading}_difference_pct"].max(),
        "com_model_microscope_mm": by_body.loc["Microscope", f"model_{reading}_mm"],
        "com_thesis_model_microscope_mm": by_body.loc["Microscope", "thesis_model_mm"],
        "com_ratio_min": ratio.min(),
        "com_ratio_max": ratio.max(),
        "com_ratio_max_body": _label_of(ratio, "idxmax"),
        "thesis_com_ratio_min": by_body["thesis_ratio"].min(),
        "thesis_com_ratio_max": by_body["thesis_ratio"].max(),
        "com_support_ratio_midpoint": support["recomputed_measured_mm"] / support[f"model_{reading}_mm"],
    }


def compliance_values(explanation: static_equalisation.ComplianceExplanation) -> dict:
    """The joint compliance that explains Table 3.1: the uniform factor and its stand beside
    the measured first frequency, the dynamic factor and the per-joint factors and play.

    Parameters
    ----------
    explanation : ComplianceExplanation
        The result of :func:`~microscope_support.thesis.static_equalisation.compliance_explanation`.
    """
    e = explanation
    values = {
        "uniform_factor": e.uniform_factor,
        "uniform_rms_mm": e.uniform_rms_residual_mm,
        "uniform_f1_hz": e.uniform_first_frequency_hz,
        "uniform_zeta_pct": e.uniform_damping_ratio * 100,
        "uniform_f1_vs_measured_pct": (e.uniform_first_frequency_hz / e.measured_first_frequency_hz - 1) * 100,
        "measured_f1_config4_hz": e.measured_first_frequency_hz,
        "model_f1_config4_hz": e.model_first_frequency_hz,
        "dynamic_factor": e.dynamic_factor,
        "static_dynamic_ratio": e.static_dynamic_ratio,
        "joint_f1_hz": _nan(e.joint_first_frequency_hz),
    }
    for joint, factor in e.joint_factors.items():
        values[f"joint_factor_{joint}"] = factor
        values[f"play_{joint}_mrad"] = e.joint_play_mrad[joint]
    return values


#: The glue names of the rows of :func:`~.measured_dynamics.frequency_table`, by mode and configuration.
_FREQUENCY_NAMES = {
    ("first mode", 4): "f1_config4",
    ("first mode", 1): "f1_config1",
    ("second mode", 4): "f2_config4",
    ("third mode", 4): "f3_config4",
}


def frequency_values(frequencies: pd.DataFrame) -> dict:
    """Section 3.1.2's measured frequencies beside the thesis's model and this one, with
    both models' errors (``<mode>_<column>``).

    Parameters
    ----------
    frequencies : pandas.DataFrame
        A table of :func:`~microscope_support.thesis.measured_dynamics.frequency_table`.
    """
    values = {}
    for row in frequencies.itertuples():
        key = _FREQUENCY_NAMES[(row.mode, row.configuration)]
        for column in ("measured_hz", "thesis_model_hz", "model_hz", "thesis_model_error_pct", "model_error_pct"):
            values[f"{key}_{column}"] = getattr(row, column)
    return values


def damping_values(summary: Mapping[str, float]) -> dict:
    """Section 3.1.2's damping ranges and settling times: the summary without the extremes of
    Table 4.12 (the chapter's figure shows those).

    Parameters
    ----------
    summary : mapping
        The result of :func:`~microscope_support.thesis.measured_dynamics.dynamic_summary`.
    """
    return {key: value for key, value in summary.items() if not key.startswith("table_4_12_")}


#: Glue names of the section 3.1 sensor and DAQ values and the thesis scalars they read.
_SENSOR_SCALARS = {
    "thesis_daq_levels": "daq_levels_0_to_10v",
    "thesis_resolution_um": "laser_resolution_um",
    "thesis_damping_config4_pct": "damping_ratio_config4_pct",
    **{
        key: key
        for key in (
            "laser_window_start_mm",
            "laser_window_end_mm",
            "laser_standoff_mm",
            "laser_offset_v",
            "laser_output_min_v",
            "laser_output_max_v",
            "load_ramp_end_s",
        )
    },
}


def sensor_values(errata: Mapping[str, float]) -> dict:
    """The sensor and the DAQ of section 3.1 as the thesis gives them, the errata of section
    3.1 and Appendix E (``erratum_<key>``) and the ranges of Appendix E's script.

    Parameters
    ----------
    errata : mapping
        The result of :func:`~microscope_support.thesis.ch3_errata.errata_values`.
    """
    values = {f"erratum_{key}": value for key, value in errata.items()}
    values.update({name: data_files.scalar(key) for name, key in _SENSOR_SCALARS.items()})
    values["appendix_e_zeta_script"] = appendix_e.SCRIPT_ENVELOPE_ZETA
    values["appendix_d_start_mm"], values["appendix_d_end_mm"] = appendix_e.APPENDIX_D_RANGE_MM
    return values


@_documented
def record_values(record: ReleaseRecord) -> dict:
    """The synthetic release record: its sensor, how much of it is clipped and its truth
    (the model's first mode).

    Parameters
    ----------
    %(record)s
    """
    return {
        "sampling_hz": record.sensor.sampling_hz,
        "equilibrium_in_range_mm": record.sensor.equilibrium_in_range_m * 1e3,
        "range_mm": record.sensor.range_m * 1e3,
        "clipped_pct": record.clipped_fraction * 100,
        "truth_frequency_hz": record.natural_frequency_hz,
        "truth_damping_pct": record.damping_ratio * 100,
        "record_samples": int(record.free_decay_m.size),
    }


def stiffness_values(staircase: SteppedLoadRecord, stiffness: pd.DataFrame) -> dict:
    """The synthetic staircase of Appendix E and what its stiffness estimators recover:
    the loads (as the script types them and as simulated), the truth, the script's estimate
    and its bias (an erratum) and each estimator's error.

    Parameters
    ----------
    staircase : SteppedLoadRecord
        The result of :func:`~microscope_support.thesis.appendix_e.staircase_record`.
    stiffness : pandas.DataFrame
        A table of :func:`~microscope_support.thesis.appendix_e.stiffness_estimator_table`.
    """
    by_key = stiffness.set_index("key")
    values = {
        "staircase_ramp_s": appendix_e.STAIRCASE_RAMP_S,
        "staircase_mass_min_kg": staircase.masses_kg.min(),
        "staircase_mass_max_kg": staircase.masses_kg.max(),
        "staircase_weight_min_n": staircase.weights_n.min(),
        "staircase_weight_max_n": staircase.weights_n.max(),
        "staircase_typed_min_n": min(appendix_e.SCRIPT_LOADS_N),
        "staircase_typed_max_n": max(appendix_e.SCRIPT_LOADS_N),
        "stiffness_truth_n_per_m": staircase.stiffness_n_per_m,
        "stiffness_script_n_per_m": by_key.loc["script_kmean", "estimate_n_per_m"],
        "erratum_stiffness_script_bias_pct": by_key.loc["script_kmean", "error_pct"],
        "stiffness_ls_offset_um": stiffness.attrs["least_squares_offset_m"] * 1e6,
        "stiffness_clipped_pct": staircase.clipped_fraction * 100,
    }
    for key, row in by_key.iterrows():
        values[f"stiffness_{key}_error_pct"] = row["error_pct"]
    return values


@_documented
def estimator_values(estimates: pd.DataFrame, record: ReleaseRecord) -> dict:
    """What the estimators recover from the synthetic free decay: each estimate and its
    error (``est_<key>_<quantity>_estimate``, ``_error``), how many of the robust and of the
    script's estimators are within their tolerance, and the errata of Appendix E's spectrum
    and envelope.

    Parameters
    ----------
    estimates : pandas.DataFrame
        A table of :func:`~microscope_support.thesis.appendix_e.release_estimator_table`.
    %(record)s
    """
    rows = estimates.set_index(["key", "quantity"])
    values = {}
    for (key, quantity), row in rows.iterrows():
        values[f"est_{key}_{quantity}_estimate"] = row["estimate"]
        values[f"est_{key}_{quantity}_error"] = row["error"]
    robust = estimates[estimates["source"] == "robust"]
    script = estimates[estimates["source"] != "robust"]
    values.update(
        {
            "robust_count": len(robust),
            "robust_within": int(robust["within_tolerance"].sum()),
            "script_count": len(script),
            "script_within": int(script["within_tolerance"].sum()),
            "erratum_raw_bin_width_hz": record.sensor.sampling_hz / record.free_decay_m.size,
            "erratum_raw_bin_error_pct": rows.loc[("raw_bin", "frequency"), "error"],
            "erratum_envelope_bias_pp": rows.loc[("envelope", "damping"), "error"],
            "erratum_envelope_literal_pct": rows.loc[("envelope_literal", "damping"), "estimate"],
            "est_envelope_single_mode_error": appendix_e.single_mode_envelope_error_pp(record),
        }
    )
    return values


#: The glue names of the FUMU methods whose frequency and damping ratio chapter 3 shows, and
#: their keys in :func:`~.fumu_comparison.fumu_method_table`.
_FUMU_METHODS = {
    "eq_3_2_2": "eq_3_2_2_exact",
    "laser_fit": "eq_3_2_2_laser_fit",
    "laser_logdec": "eq_3_2_2_laser_logdec",
    "matlab_printed": "matlab_printed",
    "adams": "adams",
}


def fumu_values(readings: pd.DataFrame, methods: pd.DataFrame) -> dict:
    """Section 3.2: Table 3.3 as printed, how many of its candidate readings round to its
    natural frequency, and the FUMU's frequency and damping ratio by each method.

    Parameters
    ----------
    readings : pandas.DataFrame
        A table of :func:`~microscope_support.thesis.fumu_comparison.fumu_reading_table`.
    methods : pandas.DataFrame
        A table of :func:`~microscope_support.thesis.fumu_comparison.fumu_method_table`.
    """
    table_3_3 = fumu_comparison.table_3_3()
    by_key = methods.set_index("key")
    values = {
        "fumu_measured_hz": table_3_3["f_n"],
        "fumu_measured_pct": table_3_3["zeta"],
        "fumu_k_rot_printed": table_3_3["k_rot"],
        "fumu_m_end_printed_kg": table_3_3["M_end"],
        "fumu_first_row_kg": table_3_3["M_first_row"],
        "fumu_reading_count": len(readings),
        "fumu_rounding_count": int(readings["rounds_to_printed"].sum()),
        "fumu_eq_3_2_1_hz": by_key.loc["eq_3_2_1", "frequency_hz"],
        "fumu_linear_hz": by_key.loc["linear", "frequency_hz"],
        "fumu_adams_error_pct": by_key.loc["adams", "frequency_error_pct"],
    }
    for name, key in _FUMU_METHODS.items():  # frequency and damping ratio of each
        values[f"fumu_{name}_hz"] = by_key.loc[key, "frequency_hz"]
        values[f"fumu_{name}_pct"] = by_key.loc[key, "damping_pct"]
    return values
