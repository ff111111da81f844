"""A design over the configurations of Table 2.1: the per-configuration measures and their mean.

The one home of "Table 4.12 for a design" (first frequency, damping ratio, settling time,
static deflection and S per configuration) and of the mean 2 % settling time (eq. 1.4.1
averaged over the configurations, the measure of sections 3.1.2 and 4.4).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from microscope_support.design import Design, load_design
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.model.matrices import check_configurations

__all__ = ["configuration_performance", "mean_settling_time_s"]


def configuration_performance(
    design: Design | None = None, configurations=None, *, objective: bool = True
) -> pd.DataFrame:
    """First frequency [Hz], damping ratio [%], settling time (eq. 1.4.1) [s], static
    deflection [mm] and S (eq. 2.1.2) [mm] of ``design`` in each configuration (default: all
    of Table 2.1), indexed by configuration. ``objective=False`` skips S (NaN).

    Parameters
    ----------
    design : Design, optional
        The design (default: Table 2.2, :func:`~microscope_support.design.load_design`).
    configurations : sequence of int, optional
        Configurations of Table 2.1 (default all six).
    objective : bool
        Compute S (default True); False leaves it NaN.
    """
    design = design or load_design()
    rows = []
    for c in check_configurations(configurations):
        r = evaluate(design, c)
        rows.append(
            {
                "configuration": c,
                "first_frequency_hz": r.first_frequency_hz,
                "damping_ratio_pct": 100 * r.first_damping_ratio,
                "settling_time_s": r.settling_time_s,
                "static_deflection_mm": r.static_deflection_mm,
                "objective_s_mm": r.objective_s_mm if objective else np.nan,
            }
        )
    return pd.DataFrame(rows).set_index("configuration")


def mean_settling_time_s(design: Design | None = None, configurations=None) -> float:
    """Mean 2 % settling time [s] (eq. 1.4.1) over the configurations (default all of
    Table 2.1), the measure of sections 3.1.2 and 4.4.

    Parameters
    ----------
    design : Design, optional
        The design (default: Table 2.2).
    configurations : sequence of int, optional
        Configurations of Table 2.1 (default all six).
    """
    design = design or load_design()
    return float(np.mean([evaluate(design, c).settling_time_s for c in check_configurations(configurations)]))
