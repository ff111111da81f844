"""Thesis chapter 5 (the tuned mass damper): each table and claim beside the model's.

The only home of what chapter 5 of the thesis prints: Tables 5.1-5.4 (``data/thesis``), the
"optimal" and "practical" dampers of Tables 5.2 and 5.3, the frequency range of section 5.2,
the "at least 6 % added damping" and "8 % at q = 0.89" claims of Figure 5.2, the mean
settling times of eq. 5.2.1, and the recomputations behind the chapter's errata. The damper
model itself is :mod:`microscope_support.damper` (library, no thesis data).

Every function returns display-ready data (thesis value beside the model's, with the
difference); the book formats it.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support.damper import stand_damper as dm
from microscope_support.damper import two_mass as tmd
from microscope_support.damper.parameters import DamperError, TunedMassDamper
from microscope_support.design import Design
from microscope_support.model.matrices import check_configurations
from microscope_support.thesis.comparison import change_pct, thesis_mean_settling_time

__all__ = [
    "SDOF_CONFIGURATION",
    "FIGURE_5_5_CONFIGURATIONS",
    "THESIS_MASS_RATIOS",
    "THESIS_MEAN_SETTLING_KEYS",
    "practical_mass_ratio",
    "table_5_1_values",
    "practical_damper",
    "table_5_2_damper",
    "optimal_damper",
    "thesis_equivalent_sdof",
    "omega1_rad_s",
    "table_5_1",
    "table_5_2",
    "frequency_range_hz",
    "module_frequency_table",
    "line_diagram_mass_ratio",
    "added_damping_claim",
    "six_percent_check",
    "green_point",
    "green_point_added_damping",
    "line_diagram",
    "table_5_4",
    "thesis_mean_settling_times",
    "mean_settling_table",
    "errata",
]

#: The configuration of the equivalent SDOF and the "optimal" damper (section 5.1.1: nr. 4).
SDOF_CONFIGURATION = 4
#: The mass ratios of Table 5.2's columns.
THESIS_MASS_RATIOS = (0.10, 0.05, 0.01)
#: The configurations of Figure 5.5 (a) and (b) (Figure 5.4 is the first).
FIGURE_5_5_CONFIGURATIONS = (4, 1)
#: Thesis means of eq. 1.4.1 over the six configurations (scalar_results keys), by damper name.
THESIS_MEAN_SETTLING_KEYS = {
    "none": "model_settling_time_s",
    "practical": "tmd_practical_settling_time_s",
    "optimal mu=0.05": "tmd_optimal_mu005_settling_time_s",
    "optimal mu=0.01": "tmd_optimal_mu001_settling_time_s",
}


def _diff_pct(model: float, thesis: float) -> float:
    return (model - thesis) / thesis * 100.0 if thesis and math.isfinite(thesis) else math.nan


# ------------------------------------------------------------------ the thesis's dampers
def table_5_1_values() -> pd.Series:
    """Table 5.1 as printed: m1 [kg], k1 [N/m], omega1 (a frequency in Hz), zeta1."""
    return data_files.read_table("table_5_1_sdof").set_index("quantity")["value"].astype(float)


def practical_damper(directions: str = "horizontal") -> TunedMassDamper:
    """The "practical" TMD of Table 5.3 (m2 = 3.22 kg, f2 = 2.80 Hz, zeta2 = 0.29).

    Parameters
    ----------
    directions : str
        The damper's directions (:data:`~microscope_support.damper.parameters.DIRECTIONS`).
    """
    row = data_files.read_table("table_5_3_practical_tmd").iloc[0]
    return TunedMassDamper(float(row["m2_kg"]), float(row["omega2_hz"]), float(row["zeta2"]), directions)


def practical_mass_ratio() -> float:
    """The mass ratio of the practical damper of Table 5.3 (and of Table 5.2's first column): 0.10."""
    return float(data_files.read_table("table_5_3_practical_tmd").iloc[0]["mu"])


def table_5_2_damper(mu: float, directions: str = "horizontal") -> TunedMassDamper:
    """The "optimal" TMD of Table 5.2 as printed (m2, omega2 [Hz], zeta2_opt) for one of its
    columns, mu = 0.10, 0.05 or 0.01 (a :class:`DamperError` names the allowed values).

    Parameters
    ----------
    mu : float
        Mass ratio m2/m1: 0.10, 0.05 or 0.01.
    directions : str
        The damper's directions (:data:`~microscope_support.damper.parameters.DIRECTIONS`).
    """
    table = data_files.read_table("table_5_2_optimal_tmd")
    row = table[np.isclose(table["mu"], mu)]
    if row.empty:
        raise DamperError(f"mu = {mu!r} is not a column of Table 5.2; allowed: {sorted(table['mu'])}")
    row = row.iloc[0]
    return TunedMassDamper(float(row["m2_kg"]), float(row["omega2_hz"]), float(row["zeta2_opt"]), directions)


def thesis_equivalent_sdof() -> tmd.SdofSystem:
    """Equivalent SDOF from the thesis's own numbers: Table 3.2 modelled deflections (with the
    unrounded 9.2E-03 mm of the Base, eq. 5.1.6), Table 2.2 masses, zeta1 = 2.6 %."""
    table = data_files.read_table("table_3_2_com_deflection")
    deflections = table["modelled_mm"].to_numpy(dtype=float).copy()
    deflections[list(table["body"]).index("Base")] = data_files.scalar("base_com_deflection_model_config4_mm")
    masses = np.array([data_files.design_value(var) for _, var, _ in dm.SDOF_BODIES])
    yoke = float(table.loc[table["body"] == "Yoke", "modelled_mm"].iloc[0])
    return tmd.equivalent_sdof(
        masses,
        deflections * 1e-3,
        yoke * 1e-3,
        float(table["force_z_n"].iloc[0]),
        data_files.scalar("damping_ratio_config4_pct") / 100,
    )


def optimal_damper(mu: float, directions: str = "horizontal") -> TunedMassDamper:
    """The "optimal" damper of a mass ratio: Table 5.2 as printed for mu = 0.10, 0.05, 0.01,
    else Abubakar and Farid on the thesis's SDOF (which reproduces Table 5.2 to its rounding).

    Parameters
    ----------
    mu : float
        Mass ratio m2/m1 [-].
    directions : str
        The damper's directions (:data:`~microscope_support.damper.parameters.DIRECTIONS`).
    """
    try:
        return table_5_2_damper(mu, directions)
    except DamperError:
        row = dm.optimal_damper_table(thesis_equivalent_sdof(), (mu,)).iloc[0]
        return TunedMassDamper(float(row["m2_kg"]), float(row["f2_hz"]), float(row["zeta2_opt"]), directions)


def omega1_rad_s() -> float:
    """sqrt(k1/m1) of Table 5.1 [rad/s]: what eq. 5.1.8's "omega_1 = 2.89 Hz" computes."""
    t51 = table_5_1_values()
    return float(math.sqrt(t51["k1"] / t51["m1"]))


# ----------------------------------------------------------------- Tables 5.1 and 5.2
def table_5_1(design: Design | None = None) -> pd.DataFrame:
    """Table 5.1 beside the SDOF recomputed from the thesis's numbers (Table 3.2), from the
    model's own deflections (configuration 4; difference in %) and from the model's first
    mode (:func:`stand_damper.modal_equivalent_sdof`; NaN where the first mode does not move
    the Yoke's centre of mass along z).

    Columns: key (m1, k1, omega1, zeta1), quantity, unit, thesis, from_numbers, model,
    model_diff_pct, modal.

    Parameters
    ----------
    design : Design, optional
        The design (default Table 2.2).
    """
    thesis = table_5_1_values()
    from_numbers = thesis_equivalent_sdof()
    model, _ = dm.stand_equivalent_sdof(design, SDOF_CONFIGURATION)
    try:
        modal = dm.modal_equivalent_sdof(design, SDOF_CONFIGURATION)
    except DamperError:
        modal = None
    rows = []
    for key, label, unit, attr in (
        ("m1", "Effective mass m1, eq. 5.1.6", "kg", "mass_kg"),
        ("k1", "Stiffness k1, eq. 5.1.7", "N/m", "stiffness_n_per_m"),
        ("omega1", "Frequency f1, eq. 5.1.8", "Hz", "natural_frequency_hz"),
        ("zeta1", "Damping ratio ζ1", "–", "damping_ratio"),
    ):
        m = getattr(model, attr)
        rows.append(
            {
                "key": key,
                "quantity": label,
                "unit": unit,
                "thesis": thesis[key],
                "from_numbers": getattr(from_numbers, attr),
                "model": m,
                "model_diff_pct": _diff_pct(m, thesis[key]),
                "modal": math.nan if modal is None else getattr(modal, attr),
            }
        )
    return pd.DataFrame(rows)


#: Rows of :func:`table_5_2`: key, quantity, the model column, the thesis column (None: not printed).
_TABLE_5_2_ROWS = (
    ("q_opt", "Optimal frequency ratio q", "q_opt", "q_opt"),
    ("m2", "Mass m2 (kg)", "m2_kg", "m2_kg"),
    ("k2", "Stiffness k2 (N/m)", "k2_n_per_m", "k2_n_per_m"),
    ("f2", "Frequency f2 (Hz)", "f2_hz", "omega2_hz"),
    ("zeta2_opt", "Optimal damping ratio ζ2", "zeta2_opt", "zeta2_opt"),
    ("zeta2_printed", "ζ2 by eq. 5.1.12 as printed", "zeta2_eq_5_1_12_as_printed", None),
    ("zeta2_den_hartog", "ζ2 by Den Hartog, eq. 5.1.10", "zeta2_den_hartog", None),
)


def table_5_2(design: Design | None = None, mass_ratios=THESIS_MASS_RATIOS) -> pd.DataFrame:
    """Table 5.2 (NaN where the thesis has no column or row) beside Abubakar and Farid on the
    thesis's SDOF and on the model's SDOF, one row per (mu, quantity).

    Columns: mu, key, quantity, thesis, from_numbers, from_numbers_diff_pct, model.

    Parameters
    ----------
    design : Design, optional
        The design (default Table 2.2).
    mass_ratios : sequence of float
        Mass ratios m2/m1 (default those of Table 5.2).
    """
    thesis = data_files.read_table("table_5_2_optimal_tmd").set_index("mu")
    from_numbers = dm.optimal_damper_table(thesis_equivalent_sdof(), mass_ratios).set_index("mu")
    model = dm.optimal_damper_table(dm.stand_equivalent_sdof(design, SDOF_CONFIGURATION)[0], mass_ratios).set_index(
        "mu"
    )
    rows = []
    for mu in mass_ratios:
        match = thesis.index[np.isclose(thesis.index, mu)]
        for key, label, ours, theirs in _TABLE_5_2_ROWS:
            t = float(thesis.loc[match[0], theirs]) if (len(match) and theirs) else math.nan
            rows.append(
                {
                    "mu": mu,
                    "key": key,
                    "quantity": label,
                    "thesis": t,
                    "from_numbers": float(from_numbers.loc[mu, ours]),
                    "from_numbers_diff_pct": _diff_pct(from_numbers.loc[mu, ours], t),
                    "model": float(model.loc[mu, ours]),
                }
            )
    return pd.DataFrame(rows)


# ------------------------------------------------- section 5.2: range and line diagram
def frequency_range_hz() -> tuple[float, float]:
    """Section 5.2's lowest and highest first natural frequency over the configurations and
    microscope modules (2.67 and 3.69 Hz)."""
    return data_files.scalar("tmd_lowest_frequency_hz"), data_files.scalar("tmd_highest_frequency_hz")


def module_frequency_table(design: Design | None = None, configurations=None, microscope_masses_kg=()) -> pd.DataFrame:
    """First natural frequency [Hz] per configuration (rows) and microscope mass (columns:
    ``microscope_masses_kg`` and always section 5.2's 9, 10 and 12 kg, the module range of
    :func:`stand_damper.module_masses_kg`), beside Table 4.12's 10 kg value (column
    ``thesis``); indexed by configuration.

    Parameters
    ----------
    design : Design, optional
        The design (default Table 2.2); Mmic is replaced per column.
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    microscope_masses_kg : sequence of float
        Further microscope masses [kg].
    """
    masses = sorted(set(float(m) for m in microscope_masses_kg) | set(dm.module_masses_kg()))
    table = dm.microscope_mass_frequency_table(design, configurations, masses)
    thesis = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    table.insert(0, "thesis", thesis.loc[list(table.index), "first_frequency_hz"].to_numpy(dtype=float))
    return table


def line_diagram_mass_ratio() -> float:
    """The mass ratio of Flow Engineering's line diagram (Appendix A, Figure 5.2): 0.10."""
    return data_files.scalar("tmd_bierum_diagram_mu")


def added_damping_claim() -> float:
    """Section 5.2's guaranteed added damping over the whole range, as a ratio (0.06)."""
    return data_files.scalar("tmd_bierum_min_added_damping_pct") / 100


def six_percent_check(zeta1_model: float) -> pd.DataFrame:
    """Section 5.2's "an added damping of at least 6 % over the whole range" for the practical
    damper (Table 5.3) on the line diagram (mu = 0.10) over 2.67-3.69 Hz, with zeta1 = 0
    (the diagram) and the model's ``zeta1_model``, by both definitions of added damping
    (:func:`two_mass.added_damping_over_range`).

    Parameters
    ----------
    zeta1_model : float
        The model's first-mode damping ratio [-].
    """
    practical = practical_damper()
    return tmd.added_damping_over_range(
        practical.frequency_hz,
        practical.damping_ratio,
        frequency_range_hz(),
        line_diagram_mass_ratio(),
        (0.0, float(zeta1_model)),
        threshold=added_damping_claim(),
    )


def green_point() -> float:
    """The frequency ratio of Figure 5.2's green point, q = 0.89."""
    return data_files.scalar("tmd_bierum_green_point_q")


def green_point_added_damping(zeta1: float = 0.0) -> dict:
    """Added damping [%] of the practical damper at the green point, by definition (the
    thesis reads 8 % off the diagram).

    Parameters
    ----------
    zeta1 : float
        Damping ratio of the structure [-] (default 0, the diagram's).
    """
    practical = practical_damper()
    return {
        definition: 100
        * float(tmd.added_damping(green_point(), practical.damping_ratio, line_diagram_mass_ratio(), zeta1, definition))
        for definition in tmd.ADDED_DAMPING_DEFINITIONS
    }


def line_diagram(zeta1_values, zeta2_values=(0.10, 0.15, 0.20, 0.25, 0.29, 0.35, 0.45), q_values=None) -> pd.DataFrame:
    """The line diagram of Appendix A recomputed (:func:`two_mass.added_damping_table` with
    the diagram's mass ratio), by default with the practical damper's line zeta2 = 0.29.

    Parameters
    ----------
    zeta1_values : sequence of float
        Structure damping ratios [-].
    zeta2_values : sequence of float
        Absorber damping ratios of the lines [-].
    q_values : array, optional
        Frequency ratios f2/f1 (default 281 points over 0.6..1.3).
    """
    q_values = np.linspace(0.6, 1.3, 281) if q_values is None else q_values
    return tmd.added_damping_table(line_diagram_mass_ratio(), zeta1_values, zeta2_values, q_values)


# ---------------------------------------------------------------------- Table 5.4
def table_5_4(design: Design | None, damper: TunedMassDamper, configurations=None) -> pd.DataFrame:
    """Table 5.4 beside the model with ``damper``: first natural frequency [Hz] and its damping
    ratio [%], differences in Hz and percentage points, per configuration (default all).

    Columns: configuration, thesis_f1_hz, model_f1_hz, f1_diff_hz, thesis_zeta_pct,
    model_zeta_pct, zeta_diff_pp.

    Parameters
    ----------
    design : Design or None
        The design (None: Table 2.2).
    damper : TunedMassDamper
        The damper.
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    """
    configurations = check_configurations(configurations)
    thesis = data_files.read_table("table_5_4_tmd_performance").set_index("configuration")
    ours = dm.performance_table(design, damper, configurations, definitions=()).set_index("configuration")
    out = pd.DataFrame(
        {
            "configuration": list(configurations),
            "thesis_f1_hz": [float(thesis.loc[c, "first_frequency_hz"]) for c in configurations],
            "model_f1_hz": ours["first_frequency_hz"].to_numpy(),
            "thesis_zeta_pct": [float(thesis.loc[c, "damping_ratio_pct"]) for c in configurations],
            "model_zeta_pct": ours["damping_ratio_pct"].to_numpy(),
        }
    )
    out["f1_diff_hz"] = out["model_f1_hz"] - out["thesis_f1_hz"]
    out["zeta_diff_pp"] = out["model_zeta_pct"] - out["thesis_zeta_pct"]
    return out


def thesis_mean_settling_times() -> dict:
    """The thesis's mean settling times [s] (eq. 1.4.1 on the first mode) by damper name, and
    the 1.45 s of the practical damper recomputed from Table 5.4 (``"practical, from Table 5.4"``)."""
    out = {name: data_files.scalar(key) for name, key in THESIS_MEAN_SETTLING_KEYS.items()}
    out["practical, from Table 5.4"] = thesis_mean_settling_time("table_5_4_tmd_performance")
    return out


def mean_settling_table(tables: dict) -> pd.DataFrame:
    """Mean settling time [s] over the configurations by every definition, per damper, beside
    the thesis's (eq. 1.4.1, first mode; NaN where the thesis gives none).

    Parameters
    ----------
    tables : dict
        Damper name -> :func:`stand_damper.performance_table` (all definitions); the name
        ``"none"`` is the bare stand, against which the reductions [%] are computed.

    Returns
    -------
    DataFrame
        One row per damper: damper, thesis, one column per definition (nan: not defined in
        some configuration, inf: does not settle), reduction_first_mode_pct,
        reduction_measured_pct.
    """
    bare = dm.mean_settling_times(tables["none"])
    thesis = thesis_mean_settling_times()
    rows = []
    for name, table in tables.items():
        row = {"damper": name, "thesis": thesis.get(name, math.nan)}
        row.update(dm.mean_settling_times(table))
        for d in ("first_mode", "measured"):
            row[f"reduction_{d}_pct"] = change_pct(row[d], bare[d])
        rows.append(row)
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------- errata
def errata() -> dict:
    """The recomputations behind chapter 5's errata (book/errata.md), by glue name.

    ``erratum_omega1_rad_s``: sqrt(k1/m1) of Table 5.1 (eq. 5.1.8 prints 2.89 "Hz");
    ``erratum_k1_n_per_m``: |Fz| / 0.94 mm (eq. 5.1.7 prints 10639 N/m);
    ``erratum_zeta2_as_printed_mu<mu>`` and ``erratum_zeta2_outside_mu<mu>``: eq. 5.1.12 as
    printed and with the correction outside the root, for Table 5.2's mass ratios;
    ``erratum_f2_unrounded_hz`` and ``erratum_k2_unrounded_n_per_m``: the mu = 0.10 tuning
    unrounded (Table 5.2 prints 2.59 Hz and 853 N/m);
    ``erratum_mu005_reduction_pct`` beside ``erratum_mu005_reduction_printed_pct``:
    (6.42 - 2.26)/6.42 and the printed 65.8 %.
    """
    t51 = table_5_1_values()
    t32 = data_files.read_table("table_3_2_com_deflection").set_index("body")
    out = {
        "erratum_omega1_rad_s": omega1_rad_s(),
        "erratum_k1_n_per_m": float(abs(t32["force_z_n"].iloc[0]) / (t32.loc["Yoke", "modelled_mm"] * 1e-3)),
    }
    for mu in THESIS_MASS_RATIOS:
        tag = f"{round(mu * 100):03d}"
        out[f"erratum_zeta2_as_printed_mu{tag}"] = tmd.abubakar_farid_optimum(
            mu, t51["zeta1"], "as_printed"
        ).damping_ratio
        out[f"erratum_zeta2_outside_mu{tag}"] = tmd.abubakar_farid_optimum(mu, t51["zeta1"], "table").damping_ratio
    q = tmd.abubakar_farid_optimum(0.10, t51["zeta1"]).frequency_ratio
    f1 = tmd.natural_frequency_hz(t51["k1"], t51["m1"])
    out["erratum_f2_unrounded_hz"] = float(q * f1)
    out["erratum_k2_unrounded_n_per_m"] = float(0.10 * t51["m1"] * (2 * math.pi * q * f1) ** 2)
    before = data_files.scalar("model_settling_time_s")
    out["erratum_mu005_reduction_pct"] = float(
        (before - data_files.scalar("tmd_optimal_mu005_settling_time_s")) / before * 100
    )
    out["erratum_mu005_reduction_printed_pct"] = float(
        data_files.scalar("tmd_optimal_mu005_settling_time_reduction_pct")
    )
    return out
