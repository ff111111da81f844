"""Dynamic validation of thesis section 3.1.2: the measured frequencies and damping beside
the model.

Section 3.1.2 compares the first natural frequency measured on the real stand in
configurations 4 and 1 (and the second and third in configuration 4) with the thesis's
model (Table 4.12), gives the range of the measured and the modelled damping ratios over
the configurations and the mean 2 % settling time of eq. 1.4.1. This module sets this
model beside them: :func:`frequency_table`, :func:`damping_table` (per configuration,
beside Table 4.12) and :func:`dynamic_summary` (the ranges and means).

A mode the design does not have (fewer underdamped modes than the row asks for) gives NaN.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support.design import Design
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.dynamics.performance import configuration_performance, mean_settling_time_s
from microscope_support.model.matrices import check_configurations
from microscope_support.thesis import comparison

__all__ = ["FREQUENCY_ROWS", "underdamped_frequencies_hz", "frequency_table", "damping_table", "dynamic_summary"]

#: Rows of the frequency comparison: (label, configuration, mode number, measured key,
#: thesis-model key) in data/thesis/scalar_results.csv.
FREQUENCY_ROWS = (
    ("first mode", 4, 1, "measured_first_frequency_config4_hz", "first_frequency_config4_hz"),
    ("first mode", 1, 1, "measured_first_frequency_config1_hz", "first_frequency_config1_hz"),
    ("second mode", 4, 2, "measured_second_frequency_config4_hz", "model_second_frequency_config4_hz"),
    ("third mode", 4, 3, "measured_third_frequency_config4_hz", "model_third_frequency_config4_hz"),
)


def underdamped_frequencies_hz(design: Design, configuration: int) -> np.ndarray:
    """Undamped natural frequencies [Hz] of the model's underdamped modes, ascending.

    Parameters
    ----------
    design : Design
        The design.
    configuration : int
        A configuration of Table 2.1.
    """
    result = evaluate(design, check_configurations(configuration)[0])
    return result.frequencies_hz[result.damping_ratios < 1]


def frequency_table(design: Design) -> pd.DataFrame:
    """Section 3.1.2's measured and modelled frequencies beside this model.

    Columns: mode, configuration, measured_hz, thesis_model_hz, model_hz,
    thesis_model_error_pct and model_error_pct (each against the measurement), and
    model_vs_thesis_model_pct. ``model_hz`` is NaN where the design has fewer underdamped
    modes than the row's mode number.

    Parameters
    ----------
    design : Design
        The design.
    """
    rows = []
    for label, configuration, mode, measured_key, model_key in FREQUENCY_ROWS:
        measured = data_files.scalar(measured_key)
        thesis_model = data_files.scalar(model_key)
        frequencies = underdamped_frequencies_hz(design, configuration)
        model = float(frequencies[mode - 1]) if mode <= frequencies.size else math.nan
        rows.append(
            {
                "mode": label,
                "configuration": configuration,
                "measured_hz": measured,
                "thesis_model_hz": thesis_model,
                "model_hz": model,
                "thesis_model_error_pct": (thesis_model / measured - 1) * 100,
                "model_error_pct": (model / measured - 1) * 100,
                "model_vs_thesis_model_pct": (model / thesis_model - 1) * 100,
            }
        )
    return pd.DataFrame(rows)


def damping_table(design: Design) -> pd.DataFrame:
    """First-mode damping ratio and settling time per configuration beside Table 4.12.

    Columns: configuration, thesis_damping_pct, model_damping_pct, damping_difference_pp,
    thesis_settling_time_s (eq. 1.4.1 on Table 4.12,
    :func:`~microscope_support.thesis.comparison.thesis_settling_times`),
    model_settling_time_s (:func:`~microscope_support.dynamics.performance.configuration_performance`).

    Parameters
    ----------
    design : Design
        The design.
    """
    thesis = comparison.thesis_settling_times("table_4_12_initial_performance")
    model = configuration_performance(design, list(thesis.index), objective=False)
    return pd.DataFrame(
        {
            "configuration": [int(c) for c in thesis.index],
            "thesis_damping_pct": thesis["damping_ratio_pct"].to_numpy(float),
            "model_damping_pct": model["damping_ratio_pct"].to_numpy(float),
            "damping_difference_pp": (model["damping_ratio_pct"] - thesis["damping_ratio_pct"]).to_numpy(float),
            "thesis_settling_time_s": thesis["settling_time_s"].to_numpy(float),
            "model_settling_time_s": model["settling_time_s"].to_numpy(float),
        }
    )


def dynamic_summary(design: Design) -> dict[str, float]:
    """The section 3.1.2 ranges and means: thesis values and this model's.

    Keys: measured/thesis-model/model damping min and max [%] (and the configurations of
    the model's), the extremes of Table 4.12, measured and thesis settling time [s],
    thesis_settling_recomputed_s (eq. 1.4.1 on Table 4.12,
    :func:`~microscope_support.thesis.comparison.thesis_mean_settling_time`),
    model_settling_time_s (mean over the six configurations,
    :func:`~microscope_support.dynamics.performance.mean_settling_time_s`) and
    model_settling_vs_measured_pct.

    Parameters
    ----------
    design : Design
        The design.
    """
    damping = damping_table(design)
    measured_ts = data_files.scalar("measured_settling_time_s")
    model_ts = mean_settling_time_s(design)
    return {
        "measured_damping_min_pct": data_files.scalar("measured_damping_ratio_min_pct"),
        "measured_damping_max_pct": data_files.scalar("measured_damping_ratio_max_pct"),
        "thesis_model_damping_min_pct": data_files.scalar("model_damping_ratio_min_pct"),
        "thesis_model_damping_max_pct": data_files.scalar("model_damping_ratio_max_pct"),
        "table_4_12_damping_min_pct": float(damping["thesis_damping_pct"].min()),
        "table_4_12_damping_max_pct": float(damping["thesis_damping_pct"].max()),
        "model_damping_min_pct": float(damping["model_damping_pct"].min()),
        "model_damping_max_pct": float(damping["model_damping_pct"].max()),
        "model_damping_min_configuration": int(damping.loc[damping["model_damping_pct"].idxmin(), "configuration"]),
        "model_damping_max_configuration": int(damping.loc[damping["model_damping_pct"].idxmax(), "configuration"]),
        "measured_settling_time_s": measured_ts,
        "thesis_settling_time_s": data_files.scalar("model_settling_time_s"),
        "thesis_settling_recomputed_s": comparison.thesis_mean_settling_time(),
        "model_settling_time_s": model_ts,
        "model_settling_vs_measured_pct": (model_ts / measured_ts - 1) * 100,
    }
