"""Model results beside the thesis's values, with the differences (for the book's tables)."""

from __future__ import annotations

import math

import pandas as pd

from microscope_support import data_files
from microscope_support.dynamics import metrics
from microscope_support.design import Design
from microscope_support.dynamics.evaluation import evaluate

__all__ = ["headline_table", "thesis_settling_times", "thesis_mean_settling_time", "change_pct"]

_S_KEYS = {1: "objective_s_config1_mm", 4: "objective_s_config4_mm"}
_STATIC_KEYS = {1: "static_deflection_config1_mm", 4: "static_deflection_config4_mm"}


def headline_table(design: Design, configurations=(1, 4)) -> pd.DataFrame:
    """First frequency, damping ratio, settling time, static deflection and S per
    configuration, beside the thesis (Table 4.12, sections 2.2 and 4.1; the thesis's
    settling time is eq. 1.4.1 applied to its own Table 4.12 values).

    Columns: key, configuration, quantity, unit, thesis, model, difference, difference_unit,
    source. ``key`` is a short identifier for glueing, e.g. ``f1_config4``.

    Parameters
    ----------
    design : Design
        The design.
    configurations : sequence of int
        Configurations of Table 2.1 (default 1 and 4).
    """
    table = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    settling = thesis_settling_times(table)
    rows = []
    for c in configurations:
        r = evaluate(design, c)
        f_t, z_t = table.loc[c, "first_frequency_hz"], table.loc[c, "damping_ratio_pct"]
        ts_t = settling.loc[c, "settling_time_s"]

        def add(key, quantity, unit, thesis, model, relative=True, source="Table 4.12", c=c):
            diff = (model / thesis - 1) * 100 if relative else model - thesis
            rows.append(
                {
                    "key": f"{key}_config{c}",
                    "configuration": c,
                    "quantity": quantity,
                    "unit": unit,
                    "thesis": thesis,
                    "model": model,
                    "difference": diff,
                    "difference_unit": "%" if relative else "pp",
                    "source": source,
                }
            )

        add("f1", "first natural frequency", "Hz", f_t, r.first_frequency_hz)
        add("zeta1", "damping ratio of the first mode", "%", z_t, r.first_damping_ratio * 100, relative=False)
        add("ts", "2 % settling time of eq. 1.4.1", "s", ts_t, r.settling_time_s, source="eq. 1.4.1 on Table 4.12")
        if c in _STATIC_KEYS:
            # At D, where the microscope is mounted (its centre of mass in the literal reading).
            add(
                "static",
                "static deflection of the microscope at D",
                "mm",
                data_files.scalar(_STATIC_KEYS[c]),
                float(r.static_deflections_mm.loc["D", "along_force"]),
                source="section 2.2",
            )
            add(
                "s",
                "objective S of eq. 2.1.2",
                "mm",
                data_files.scalar(_S_KEYS[c]),
                r.objective_s_mm,
                source="section 2.2" if c == 1 else "section 4.1",
            )
    return pd.DataFrame(rows)


def thesis_settling_times(
    table="table_4_12_initial_performance", frequency: str = "first_frequency_hz", damping: str = "damping_ratio_pct"
) -> pd.DataFrame:
    """Eq. 1.4.1 applied to a thesis table of first frequencies [Hz] and damping ratios [%]
    (a ``data/thesis`` table name such as ``table_4_12_initial_performance`` or
    ``table_4_14_improved_performance``, or a frame with a ``configuration`` column or
    index): the one implementation of the thesis's own settling times. Indexed by
    configuration; columns first_frequency_hz, damping_ratio_pct, settling_time_s.

    Parameters
    ----------
    table : str or pandas.DataFrame
        A ``data/thesis`` table name, or a frame with a ``configuration`` column or index.
    frequency : str
        Its column of first frequencies [Hz].
    damping : str
        Its column of damping ratios [%].
    """
    frame = data_files.read_table(table) if isinstance(table, str) else table
    if "configuration" in frame.columns:
        frame = frame.set_index("configuration")
    out = pd.DataFrame(
        {"first_frequency_hz": frame[frequency].astype(float), "damping_ratio_pct": frame[damping].astype(float)}
    )
    out["settling_time_s"] = [
        metrics.settling_time(2 * math.pi * f, z / 100)
        for f, z in zip(out["first_frequency_hz"], out["damping_ratio_pct"])
    ]
    return out


def thesis_mean_settling_time(table="table_4_12_initial_performance", **columns) -> float:
    """The thesis's mean settling time recomputed with eq. 1.4.1 from a table of first
    frequencies and damping ratios (Table 4.12: 6.42 s printed; Table 4.14: 5.29 s); see
    :func:`thesis_settling_times` for ``table`` and ``columns``.

    Parameters
    ----------
    table : str or pandas.DataFrame
        As for :func:`thesis_settling_times`.
    **columns
        ``frequency`` and ``damping`` column names, as for :func:`thesis_settling_times`.
    """
    return float(thesis_settling_times(table, **columns)["settling_time_s"].mean())


def change_pct(new: float, old: float) -> float:
    """Relative change of eq. 1.4.2 [%] (:func:`~microscope_support.dynamics.metrics.relative_change_pct`),
    NaN where either value is not defined or ``old`` is zero.

    Parameters
    ----------
    new, old : float
        The new and the reference value.
    """
    if not (math.isfinite(new) and math.isfinite(old)) or old == 0:
        return math.nan
    return metrics.relative_change_pct(new, old)
