"""The Arm test module "FUMU" of thesis section 3.2: Table 3.3 beside the models.

Section 3.2 measured one Arm link on a pivot with an end mass (5.35 Hz, 0.54 %, Table 3.3)
and compares three models with it: eq. 3.2.1, eq. 3.2.2 integrated with ODE45 ("3.35 Hz
and 0.55 %") and an Adams listing (5.358616 Hz, 0.5387 %). The physics is in
:mod:`microscope_support.signals.fumu`; this module reads Table 3.3 and sets each model
beside the measurement (:func:`fumu_method_table`), and tests the readings of its garbled
first row (:func:`table_3_3_readings`, :func:`fumu_reading_table`,
:func:`end_mass_interval_kg`).

Reading of the garbled Table 3.3
--------------------------------
The first row of Table 3.3 came out of the PDF conversion as "M. 26 8 kg" (label and
decimal point lost), next to "M_end 20.0 kg". Evidence from the numbers (g = 9.81 m/s^2,
m_arm = 1.5 kg, L = 0.70 m, k_trans = 31250 N/m), computed by :func:`table_3_3_readings`:

* eq. 3.2.1 with M_end = 20.0 kg gives 6.185 Hz, not 5.35 Hz;
* with M_end + m_arm = 21.5 kg: 5.968 Hz;
* with 26.8 kg as the end mass: 5.351 Hz, which rounds to the printed 5.35 Hz (only end
  masses between 26.76 and 26.86 kg do) and lies 0.14 % below Adams's 5.3586 Hz;
* without the gravity terms 26.8 kg gives 5.385 Hz, with them added (hanging arm)
  5.418 Hz.
* reading 26.8 kg as a counterweight M_c on a lever L_c behind the pivot (20 kg at the
  tip), ``(k L^2 - g (m L/2 + M L - M_c L_c)) / (m L^2/3 + M L^2 + M_c L_c^2)
  = (2 pi 5.35 Hz)^2`` needs L_c = 0.36 m, a length the thesis does not give.

So the first row is read as the end mass that eq. 3.2.1 was evaluated with, 26.8 kg
(plausibly the 20.0 kg end weight plus 6.8 kg of end hardware; the thesis does not say).
The Matlab result "3.35 Hz" is read as a typo for 5.35 Hz: eq. 3.2.2 with the same
parameters oscillates at the eq. 3.2.1 frequency (5.351 Hz,
:func:`~microscope_support.signals.fumu.simulate_eq_3_2_2`), the text says all three
methods match the 5.35 Hz measurement, and 3.35 Hz is the measured 90-degree frequency of
section 3.1.2, two paragraphs earlier.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pandas as pd
from scipy import optimize

from microscope_support import data_files
from microscope_support.signals import fumu, laser
from microscope_support.signals.checks import integer_in
from microscope_support.signals.sensor import LaserSensor

__all__ = [
    "END_MASS_ROWS",
    "table_3_3",
    "table_3_3_parameters",
    "table_3_3_readings",
    "eq_3_2_2_record",
    "fumu_method_table",
    "fumu_reading_table",
    "end_mass_interval_kg",
]

#: The rows of Table 3.3 that can be the end mass: the garbled first row and M_end.
END_MASS_ROWS = ("M_first_row", "M_end")


def table_3_3() -> dict[str, float]:
    """Table 3.3 as ``{quantity: value}`` in the units of ``table_3_3_fumu.csv``."""
    table = data_files.read_table("table_3_3_fumu")
    return {str(q): float(v) for q, v in zip(table["quantity"], table["value"])}


def table_3_3_parameters(end_mass_row: str = "M_first_row", **overrides) -> fumu.FumuParameters:
    """The FUMU's parameters from Table 3.3.

    Parameters
    ----------
    end_mass_row : {"M_first_row", "M_end"}
        Which Table 3.3 row is the end mass: the garbled first row (26.8 kg, the reading
        that reproduces 5.35 Hz) or the printed ``M_end`` (20.0 kg).
    **overrides
        Any field of :class:`~microscope_support.signals.fumu.FumuParameters` to replace.
    """
    if end_mass_row not in END_MASS_ROWS:
        raise ValueError(f"end_mass_row must be one of {END_MASS_ROWS}, got {end_mass_row!r}")
    table = table_3_3()
    parameters = fumu.FumuParameters(
        end_mass_kg=table[end_mass_row],
        arm_mass_kg=table["m_arm"],
        arm_length_m=table["L"],
        translational_stiffness_n_per_m=table["k_transl"],
        damping_ratio=table["zeta"] / 100.0,
    )
    return replace(parameters, **overrides)


def table_3_3_readings(gravity_m_per_s2: float = laser.GRAVITY_M_PER_S2) -> list[dict[str, object]]:
    """Natural frequency of each reading of Table 3.3 (end mass x gravity model).

    Parameters
    ----------
    gravity_m_per_s2 : float
        Gravity [m/s^2].

    Returns
    -------
    list of dict
        Keys ``reading``, ``end_mass_kg``, ``gravity_model``, ``natural_frequency_hz``.
        End masses: the first row (26.8 kg), ``M_end`` (20.0 kg), ``M_end + m_arm``
        (21.5 kg).
    """
    table = table_3_3()
    masses = {
        "first row (M = 26.8 kg) as end mass": table["M_first_row"],
        "M_end as printed": table["M_end"],
        "M_end + m_arm": table["M_end"] + table["m_arm"],
    }
    rows = []
    for reading, mass in masses.items():
        for model in fumu.GRAVITY_MODELS:
            parameters = table_3_3_parameters(end_mass_kg=mass, gravity_m_per_s2=gravity_m_per_s2, gravity_model=model)
            rows.append(
                {
                    "reading": reading,
                    "end_mass_kg": mass,
                    "gravity_model": model,
                    "natural_frequency_hz": parameters.natural_frequency_hz,
                }
            )
    return rows


@lru_cache(maxsize=8)
def eq_3_2_2_record(parameters: fumu.FumuParameters, duration_s: float, sampling_hz: float) -> fumu.FumuSimulation:
    """Eq. 3.2.2 integrated (:func:`~microscope_support.signals.fumu.simulate_eq_3_2_2`),
    kept for the errata and the method table (the same record is asked for twice)."""
    return fumu.simulate_eq_3_2_2(parameters, duration_s=float(duration_s), sampling_hz=float(sampling_hz))


def fumu_method_table(duration_s: float | None = None, sensor: LaserSensor | None = None) -> pd.DataFrame:
    """Section 3.2: the FUMU measurement beside the analytical, numerical and Adams models.

    Rows: the measurement (Table 3.3), eq. 3.2.1 with the 26.8 kg reading, the linearised
    link (eigenvalues), eq. 3.2.2 integrated for ``duration_s`` (damped-sine fit of the
    exact record, and of the record through the SYNTHETIC laser ``sensor``), the thesis's
    Matlab result as printed, and the Adams listing. Columns key (measurement, eq_3_2_1,
    linear, eq_3_2_2_exact, eq_3_2_2_laser_fit, eq_3_2_2_laser_logdec, matlab_printed,
    adams), method, source, frequency_hz, damping_pct, frequency_error_pct (against the
    measured 5.35 Hz), damping_error_pp. Defaults: the record length of
    ``data/synthetic_laser.csv`` and the sensor of
    :func:`microscope_support.thesis.appendix_e.laser_sensor`.

    Parameters
    ----------
    duration_s : float, optional
        Length of the integrated record [s] (default ``data/synthetic_laser.csv``).
    sensor : LaserSensor, optional
        The synthetic laser (default :func:`~microscope_support.thesis.appendix_e.laser_sensor`).
    """
    if sensor is None:
        from microscope_support.thesis.appendix_e import laser_sensor

        sensor = laser_sensor()
    if duration_s is None:
        duration_s = data_files.synthetic_laser_parameters()["duration_s"]
    table = table_3_3()
    parameters = table_3_3_parameters()
    simulation = eq_3_2_2_record(parameters, float(duration_s), sensor.sampling_hz)
    exact_fit = laser.fit_damped_sines(simulation.tip_deflection_m, sensor.sampling_hz)
    recorded = fumu.estimate_from_record(sensor.record(simulation.tip_deflection_m), sensor.sampling_hz)
    linear_hz, linear_zeta = fumu.linear_modes(parameters)
    adams = data_files.read_table("section_3_2_fumu_mode_listing").iloc[0]
    measured_hz, measured_pct = table["f_n"], table["zeta"]
    rows = [
        ("measurement", "measurement", "Table 3.3", measured_hz, measured_pct),
        (
            "eq_3_2_1",
            f"eq. 3.2.1 (end mass {table['M_first_row']:g} kg)",
            "this book",
            fumu.natural_frequency_eq_3_2_1_hz(table["M_first_row"], table["m_arm"], table["L"], table["k_transl"]),
            math.nan,
        ),
        (
            "linear",
            "linearised link (eigenvalues; damping ratio is an input)",
            "this book",
            linear_hz,
            linear_zeta * 100,
        ),
        (
            "eq_3_2_2_exact",
            "eq. 3.2.2 integrated, fit of the exact record",
            "this book",
            float(exact_fit.natural_frequency_hz[0]),
            float(exact_fit.damping_ratio[0]) * 100,
        ),
        (
            "eq_3_2_2_laser_fit",
            "eq. 3.2.2 integrated, SYNTHETIC laser record, fit",
            "this book",
            recorded.fit_natural_frequency_hz,
            recorded.fit_damping_ratio * 100,
        ),
        (
            "eq_3_2_2_laser_logdec",
            "eq. 3.2.2 integrated, SYNTHETIC laser record, log decrement",
            "this book",
            recorded.log_decrement_natural_frequency_hz,
            recorded.log_decrement_damping_ratio * 100,
        ),
        (
            "matlab_printed",
            "Matlab ODE45 (as printed)",
            "section 3.2",
            data_files.scalar("fumu_matlab_frequency_hz"),
            data_files.scalar("fumu_matlab_damping_ratio_pct"),
        ),
        (
            "adams",
            "Adams",
            "section 3.2 listing",
            float(adams["undamped_natural_frequency_hz"]),
            float(adams["damping_ratio"]) * 100,
        ),
    ]
    out = pd.DataFrame(rows, columns=["key", "method", "source", "frequency_hz", "damping_pct"])
    out["frequency_error_pct"] = (out["frequency_hz"] / measured_hz - 1) * 100
    out["damping_error_pp"] = out["damping_pct"] - measured_pct
    return out


def fumu_reading_table() -> pd.DataFrame:
    """Candidate readings of the garbled Table 3.3 and the frequency each gives.

    :func:`table_3_3_readings` (three end masses x three gravity forms) with the
    difference to the printed 5.35 Hz and whether it rounds to it (to the printed two
    decimals).
    """
    printed = table_3_3()["f_n"]
    table = pd.DataFrame(table_3_3_readings())
    table["difference_hz"] = table["natural_frequency_hz"] - printed
    table["rounds_to_printed"] = np.round(table["natural_frequency_hz"], 2) == round(printed, 2)
    return table


def end_mass_interval_kg(decimals: int = 2) -> tuple[float, float]:
    """End masses [kg] for which eq. 3.2.1 rounds to Table 3.3's printed f_n.

    Solves eq. 3.2.1 for f_n -+ half a unit of the last printed decimal (the frequency
    falls with the end mass).

    Parameters
    ----------
    decimals : int
        Decimals of Table 3.3's printed frequency.
    """
    decimals = integer_in("decimals", decimals, 0, 6)
    table = table_3_3()
    half = 0.5 * 10.0 ** (-decimals)

    def mass_for(frequency_hz: float) -> float:
        return optimize.brentq(
            lambda m: (
                fumu.natural_frequency_eq_3_2_1_hz(m, table["m_arm"], table["L"], table["k_transl"]) - frequency_hz
            ),
            1.0,
            200.0,
            xtol=1e-12,
        )

    return mass_for(table["f_n"] + half), mass_for(table["f_n"] - half)
