"""Thesis chapter 4 (parametric analysis) beside the model.

The library runs the studies (:mod:`microscope_support.studies.sweeps`, the batch engine
:mod:`microscope_support.dynamics.engine`); this module holds what is the thesis's own:

- the grids and "x" marks of Tables 4.4, 4.5 and 4.7 (:func:`thesis_redistribution_grid`)
  and the redistributions on those grids with the thesis's marks beside the model's
  (:func:`redistribution_study`, :func:`redistribution_masks`);
- the statements of section 4.1 on the sign of each trend (:data:`THESIS_TREND_STATEMENTS`)
  beside the model's trends (:func:`trend_comparison`);
- Table 4.12 beside the model for a design (:func:`initial_performance`) and Table 4.14
  beside a combined design (:func:`improved_performance`);
- the combined improvement of section 4.4, reconstructed from the sentences of sections 4.1
  and 4.3 (:func:`combined_improvement_choices`, :func:`combined_improved_design`) and
  every subset of its choices against Table 4.14 (:func:`combined_improvement_subsets`);
- the research goal of section 1.4 (:func:`research_goal_pct`, :func:`goal_reached`) and the
  recomputations behind the chapter 4 errata (:func:`errata_values`).

This is the only chapter 4 code that reads ``data/thesis``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support.design import Design, load_design, variable_table
from microscope_support.dynamics import metrics
from microscope_support.dynamics.engine import evaluate_rows
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.dynamics.performance import configuration_performance
from microscope_support.model.matrices import check_configurations
from microscope_support.studies import sweeps
from microscope_support.thesis.comparison import change_pct, thesis_mean_settling_time, thesis_settling_times

__all__ = [
    "REDISTRIBUTION_TABLES",
    "THESIS_TREND_STATEMENTS",
    "COMBINED_CHOICE_GROUPS",
    "thesis_redistribution_grid",
    "thesis_redistribution_offsets",
    "redistribution_study",
    "redistribution_masks",
    "masks_match",
    "thesis_trend_statements",
    "trend_comparison",
    "initial_performance",
    "improved_performance",
    "baseline_mean_settling",
    "combined_mean_settling",
    "THESIS_SCALARS",
    "thesis_scalars",
    "combined_improvement_choices",
    "combined_improved_design",
    "combined_improvement_subsets",
    "research_goal_pct",
    "goal_reached",
    "microscope_mass_frequencies",
    "errata_values",
]

INITIAL_TABLE = "table_4_12_initial_performance"
IMPROVED_TABLE = "table_4_14_improved_performance"

#: The thesis table of each redistribution of :data:`~microscope_support.studies.sweeps.REDISTRIBUTIONS`
#: (its coordinates are the library's quantities, as printed).
REDISTRIBUTION_TABLES = {
    "horizontal": {
        "table": "table_4_4_horizontal_redistribution",
        "label": "Table 4.4",
        "figure": "Figure 4.3",
        "section": "4.1.1",
    },
    "vertical": {
        "table": "table_4_5_vertical_redistribution",
        "label": "Table 4.5",
        "figure": "Figure 4.4",
        "section": "4.1.1",
    },
    "mass": {
        "table": "table_4_7_mass_redistribution",
        "label": "Table 4.7",
        "figure": "Figure 4.6",
        "section": "4.1.2",
    },
}


# --------------------------------------------------------------------------------------
# Tables 4.4, 4.5 and 4.7
# --------------------------------------------------------------------------------------


def _kind(kind: str) -> tuple[dict, dict]:
    if kind not in REDISTRIBUTION_TABLES:
        raise ValueError(f"kind = {kind!r} is not one of {list(REDISTRIBUTION_TABLES)}")
    return sweeps.REDISTRIBUTIONS[kind], REDISTRIBUTION_TABLES[kind]


def thesis_redistribution_grid(kind: str) -> pd.DataFrame:
    """The thesis's table of a redistribution (``"horizontal"``: Table 4.4, ``"vertical"``:
    Table 4.5, ``"mass"``: Table 4.7), with the trial number of Figures 4.3, 4.4 and 4.6
    ("read column by column from top left to bottom right", section 4.1.1): trial =
    5 x (column index) + row index + 1, and ``valid`` (1 for the printed "x").

    Parameters
    ----------
    kind : {"horizontal", "vertical", "mass"}
        The redistribution.
    """
    spec, source = _kind(kind)
    table = data_files.read_table(source["table"])
    rows = np.sort(table[spec["row"]].unique())
    columns = np.sort(table[spec["column"]].unique())
    r = np.searchsorted(rows, table[spec["row"]].to_numpy())
    c = np.searchsorted(columns, table[spec["column"]].to_numpy())
    table = table.assign(row_index=r, column_index=c, trial=c * len(rows) + r + 1)
    return table.sort_values("trial").reset_index(drop=True)


def thesis_redistribution_offsets(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """The offsets of the thesis's grid from its centre cell (rows, columns): Table 4.4 and
    4.5 step by 0.10 m, Table 4.7 by 1 kg, five levels each.

    Parameters
    ----------
    kind : {"horizontal", "vertical", "mass"}
        The redistribution.
    """
    spec, _ = _kind(kind)
    grid = thesis_redistribution_grid(kind)
    out = []
    for quantity in (spec["row"], spec["column"]):
        values = np.unique(grid[quantity].to_numpy(dtype=float))
        out.append(values - float(np.median(values)))
    return out[0], out[1]


def redistribution_study(
    kind: str,
    configurations=(sweeps.REACH_CONFIGURATION,),
    design: Design | None = None,
    *,
    objective=True,
    n_jobs: int = 1,
    progress="auto",
) -> pd.DataFrame:
    """A redistribution on the thesis's grid, applied to the design's own values (the centre
    cell is the design), with the thesis's printed coordinates (``thesis_<quantity>``) and
    its "x" (``thesis_valid``) beside the model's ``valid``.

    See :func:`~microscope_support.studies.sweeps.redistribution_study` for the other columns.

    Parameters
    ----------
    kind : {"horizontal", "vertical", "mass"}
        The redistribution.
    configurations : int or sequence of int
        Table 2.1 numbers (default 4).
    design : Design, optional
        The design (default Table 2.2).
    objective : bool or collection of int
        Compute S; False leaves it NaN.
    n_jobs : int
        joblib worker processes.
    progress : bool or "auto"
        Show a progress bar ("auto": only on a terminal).
    """
    spec, _ = _kind(kind)
    rows, columns = thesis_redistribution_offsets(kind)
    study = sweeps.redistribution_study(
        kind,
        configurations,
        design,
        row_offsets=rows,
        column_offsets=columns,
        objective=objective,
        n_jobs=n_jobs,
        progress=progress,
    )
    grid = thesis_redistribution_grid(kind).set_index("trial")
    for quantity in (spec["row"], spec["column"]):
        study[f"thesis_{quantity}"] = grid.loc[study["trial"], quantity].to_numpy()
    study["thesis_valid"] = grid.loc[study["trial"], "valid"].to_numpy().astype(bool)
    return study


def masks_match(study: pd.DataFrame) -> bool:
    """Whether the model's valid cells of a :func:`redistribution_study` are the thesis's.

    Parameters
    ----------
    study : pandas.DataFrame
        A :func:`redistribution_study`.
    """
    return bool((study["valid"] == study["thesis_valid"]).all())


def redistribution_masks(study: pd.DataFrame, kind: str) -> pd.DataFrame:
    """Display frame of a redistribution's marks: one row per row coordinate of the thesis's
    table (as printed), one column per column coordinate (named by its printed value), each
    cell "thesis mark / model mark" ("x" valid, "–" not).

    Parameters
    ----------
    study : pandas.DataFrame
        A :func:`redistribution_study`.
    kind : {"horizontal", "vertical", "mass"}
        Its kind.
    """
    spec, _ = _kind(kind)
    frame = study.drop_duplicates("trial")
    mark = {True: "x", False: "–"}
    cells = [f"{mark[bool(t)]} / {mark[bool(m)]}" for t, m in zip(frame["thesis_valid"], frame["valid"])]
    frame = frame.assign(cell=cells)
    table = frame.pivot(index=f"thesis_{spec['row']}", columns=f"thesis_{spec['column']}", values="cell")
    table.columns = [f"{c:g}" for c in table.columns]
    return table.reset_index().rename(columns={f"thesis_{spec['row']}": "row"})


# --------------------------------------------------------------------------------------
# The thesis's statements on the trends (section 4.1)
# --------------------------------------------------------------------------------------

#: What chapter 4 says about the sign of dS/d(variable) in configuration 4 (+1: S rises
#: with the variable, -1: S falls, 0: "no correlation"/"not much effect"), with the
#: sentence it is read from. Variables the text does not name are absent.
THESIS_TREND_STATEMENTS = (
    (
        "L1",
        +1,
        "4.1.1",
        "the total displacement increases when the length of the Base, the Support and the Arm is increased",
    ),
    (
        "L2",
        +1,
        "4.1.1",
        "the total displacement increases when the length of the Base, the Support and the Arm is increased",
    ),
    ("L3", +1, "4.1.1", "The effect is the greatest for adjustments of the length of the Arm."),
    ("L4", 0, "4.1.1", "The total displacement does not show any correlation with altering the length of the Yoke."),
    (
        "M1",
        0,
        "4.1.2",
        "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope.",
    ),
    (
        "M2",
        0,
        "4.1.2",
        "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope.",
    ),
    ("M3", +1, "4.1.2", "the total displacement increases when the mass of the Arm is increased"),
    (
        "M4",
        0,
        "4.1.2",
        "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope.",
    ),
    (
        "Mmic",
        0,
        "4.1.2",
        "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope.",
    ),
    (
        "TOx",
        -1,
        "4.1.3",
        "Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a lower total displacement",
    ),
    (
        "TOy",
        -1,
        "4.1.3",
        "Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a lower total displacement",
    ),
    (
        "TAy",
        -1,
        "4.1.3",
        "Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a lower total displacement",
    ),
    (
        "TBx",
        +1,
        "4.1.3",
        "Adjustments to the design variables TBx and TCx show the opposite effect: A lower stiffness improves the system",
    ),
    (
        "TCx",
        +1,
        "4.1.3",
        "Adjustments to the design variables TBx and TCx show the opposite effect: A lower stiffness improves the system",
    ),
    ("zOx", 0, "4.1.4", "The damping coefficients in joint O do not show much effect on the behaviour of the system"),
    ("zOy", 0, "4.1.4", "The damping coefficients in joint O do not show much effect on the behaviour of the system"),
    (
        "zAy",
        -1,
        "4.1.4",
        "Design variables zAy, zBy and zCx show that with a higher damping coefficient a lower total displacement is achieved.",
    ),
    (
        "zBy",
        -1,
        "4.1.4",
        "Design variables zAy, zBy and zCx show that with a higher damping coefficient a lower total displacement is achieved.",
    ),
    (
        "zCx",
        -1,
        "4.1.4",
        "Design variables zAy, zBy and zCx show that with a higher damping coefficient a lower total displacement is achieved.",
    ),
    ("1-Ixx", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("1-Iyy", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("2-Ixx", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("2-Iyy", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("3-Ixx", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("3-Iyy", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("4-Ixx", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("4-Iyy", 0, "4.1.5", "none of the inertias really affects the performance of the system"),
    ("Imic", 0, "4.1.5", "The five varied inertias of the microscope lie in a completely horizontal line"),
    ("CoM1", +1, "4.1.6", "The same counts for the CoM of the Base."),
    (
        "CoM3",
        +1,
        "4.1.6",
        "adjusting the position of the Arm CoM results in the largest effect: Closer to the base lead to a lower total displacement",
    ),
    ("CoM4", -1, "4.1.6", "More mass closer to the microscope leads to a slightly lower total displacement."),
)


def thesis_trend_statements() -> pd.DataFrame:
    """:data:`THESIS_TREND_STATEMENTS` as a table indexed by variable (columns
    ``thesis_sign, section, thesis_statement``)."""
    return pd.DataFrame(
        THESIS_TREND_STATEMENTS, columns=["variable", "thesis_sign", "section", "thesis_statement"]
    ).set_index("variable")


def trend_comparison(
    study: pd.DataFrame, configuration: int = 4, flat_threshold_pct: float = sweeps.FLAT_THRESHOLD_PCT
) -> pd.DataFrame:
    """Each statement of section 4.1 beside the model's trend in a one-at-a-time study.

    Parameters
    ----------
    study : pandas.DataFrame
        A one-at-a-time study (:func:`~microscope_support.studies.sweeps.one_at_a_time`).
    configuration : int or "mean"
        The configuration read (default 4).
    flat_threshold_pct : float
        Span [% of the mean] below which a trend counts as flat.

    Returns
    -------
    pandas.DataFrame
        Indexed by variable, in the thesis's order: ``section``, ``thesis_statement``,
        ``thesis_sign``, the model's ``s_sign`` and ``s_range_pct`` (the trend of S,
        :func:`~microscope_support.studies.sweeps.trend_table`), ``ts_sign`` (of the
        settling time) and ``agrees`` (the signs of S agree; NaN where the model's sign is
        not defined).
    """
    statements = thesis_trend_statements()
    s = sweeps.trend_table(study, "objective_s_mm", configuration, flat_threshold_pct)
    ts = sweeps.trend_table(study, "settling_time_s", configuration, flat_threshold_pct)
    names = [n for n in statements.index if n in s.index]
    out = statements.loc[names, ["section", "thesis_statement", "thesis_sign"]].copy()
    out["s_sign"] = s.loc[names, "sign"].to_numpy(dtype=float)
    out["s_range_pct"] = s.loc[names, "range_pct"].to_numpy(dtype=float)
    out["ts_sign"] = ts.loc[names, "sign"].to_numpy(dtype=float)
    out["agrees"] = np.where(np.isnan(out["s_sign"]), np.nan, (out["s_sign"] == out["thesis_sign"]).astype(float))
    return out


# --------------------------------------------------------------------------------------
# Tables 4.12 and 4.14 beside the model
# --------------------------------------------------------------------------------------


def _thesis_performance(table: str, configurations) -> pd.DataFrame:
    frame = thesis_settling_times(table)
    return frame.loc[[c for c in configurations if c in frame.index]]


def initial_performance(design: Design | None = None, configurations=None, *, objective: bool = True) -> pd.DataFrame:
    """Table 4.12 beside the model for a design, per configuration.

    Columns: ``thesis_f1_hz``, ``f1_hz``, ``f1_difference_pct``, ``thesis_zeta_pct``,
    ``zeta_pct``, ``zeta_difference_pp``, ``thesis_settling_time_s`` (eq. 1.4.1 on the
    thesis's values), ``settling_time_s``, ``static_deflection_mm``, ``objective_s_mm``.

    Parameters
    ----------
    design : Design, optional
        The design (default Table 2.2).
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    objective : bool
        Compute S (False: NaN).
    """
    configurations = check_configurations(configurations)
    model = configuration_performance(design or load_design(), configurations, objective=objective)
    return _beside(model, _thesis_performance(INITIAL_TABLE, configurations))


def _beside(model: pd.DataFrame, thesis: pd.DataFrame) -> pd.DataFrame:
    thesis = thesis.reindex(model.index)
    out = pd.DataFrame(index=model.index)
    out["thesis_f1_hz"] = thesis["first_frequency_hz"]
    out["f1_hz"] = model["first_frequency_hz"]
    out["f1_difference_pct"] = (out["f1_hz"] / out["thesis_f1_hz"] - 1) * 100
    out["thesis_zeta_pct"] = thesis["damping_ratio_pct"]
    out["zeta_pct"] = model["damping_ratio_pct"]
    out["zeta_difference_pp"] = out["zeta_pct"] - out["thesis_zeta_pct"]
    out["thesis_settling_time_s"] = thesis["settling_time_s"]
    out["settling_time_s"] = model["settling_time_s"]
    out["static_deflection_mm"] = model["static_deflection_mm"]
    out["objective_s_mm"] = model["objective_s_mm"]
    return out


def improved_performance(
    improved: Design, design: Design | None = None, configurations=None, initial: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Table 4.14 beside an improved design, per configuration, with the rise of the first
    frequency from Table 4.12 to Table 4.14 beside the model's rise from ``design`` to
    ``improved`` (``thesis_f1_rise_pct``, ``f1_rise_pct``).

    ``initial`` may pass :func:`initial_performance` of ``design`` (not recomputed).

    Parameters
    ----------
    improved : Design
        The improved design.
    design : Design, optional
        The initial design (default Table 2.2).
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    initial : pandas.DataFrame, optional
        :func:`initial_performance` of ``design`` if already computed.
    """
    configurations = check_configurations(configurations)
    model = configuration_performance(improved, configurations, objective=False)
    out = _beside(model, _thesis_performance(IMPROVED_TABLE, configurations))
    before = initial if initial is not None else initial_performance(design, configurations, objective=False)
    before = before.reindex(out.index)
    out["thesis_f1_rise_pct"] = (out["thesis_f1_hz"] / before["thesis_f1_hz"] - 1) * 100
    out["f1_rise_pct"] = (out["f1_hz"] / before["f1_hz"] - 1) * 100
    return out


def baseline_mean_settling(initial: pd.DataFrame, configurations=None) -> dict[str, float]:
    """Section 4.2: the model's mean settling time over the configurations beside the thesis's.

    Parameters
    ----------
    initial : pandas.DataFrame
        :func:`initial_performance` of the design, every configuration.
    configurations : sequence of int, optional
        The configurations whose first frequencies are compared (default all).

    Returns
    -------
    dict
        ``baseline_mean_settling_time_s`` (the model, every configuration of ``initial``),
        ``thesis_baseline_mean_settling_time_s`` (eq. 1.4.1 on Table 4.12),
        ``thesis_printed_mean_settling_time_s`` (6.42 s as printed),
        ``measured_mean_settling_time_s`` (6.69 s, section 3.1.2), ``baseline_vs_thesis_pct``
        (the model against the printed 6.42 s) and ``max_f1_diff_pct`` (the largest
        difference of the first frequency from Table 4.12 over ``configurations``); NaN
        where not defined.
    """
    thesis = thesis_scalars()
    mean = float(initial["settling_time_s"].mean(skipna=False))
    chosen = initial.loc[list(check_configurations(configurations))]
    return {
        "baseline_mean_settling_time_s": mean,
        "thesis_baseline_mean_settling_time_s": thesis_mean_settling_time(INITIAL_TABLE),
        "thesis_printed_mean_settling_time_s": thesis["model_settling_time_s"],
        "measured_mean_settling_time_s": thesis["measured_settling_time_s"],
        "baseline_vs_thesis_pct": change_pct(mean, thesis["model_settling_time_s"]),
        "max_f1_diff_pct": float(chosen["f1_difference_pct"].abs().max(skipna=False)),
    }


def combined_mean_settling(
    initial: pd.DataFrame, improved: pd.DataFrame, improved_no_mass: pd.DataFrame, configurations=None
) -> dict[str, float]:
    """Section 4.4: the mean settling times before and after the combined improvement beside
    eq. 4.4.1 and Table 4.14.

    Parameters
    ----------
    initial : pandas.DataFrame
        :func:`initial_performance` of the initial design.
    improved, improved_no_mass : pandas.DataFrame
        :func:`improved_performance` of the combined design with and without the Arm/Yoke
        split, over ``configurations``.
    configurations : sequence of int, optional
        The configurations averaged (default all).

    Returns
    -------
    dict
        ``model_mean_before_s`` and ``combined_mean_s`` (the model before and after),
        ``combined_change_pct`` and ``combined_no_mass_change_pct`` (eq. 4.4.1 on the model,
        with and without the split), ``thesis_combined_mean_s`` (5.29 s) and
        ``thesis_combined_change_pct`` (-17.5 %) as printed, ``thesis_414_mean_s`` (eq.
        1.4.1 on Table 4.14's rows of ``configurations``) and
        ``combined_static_change_config4_pct`` (the static deflection's change in
        configuration 4; NaN where configuration 4 is not among ``configurations``); NaN
        where not defined.
    """
    thesis = thesis_scalars()
    configurations = check_configurations(configurations)
    before = float(initial.loc[list(configurations), "settling_time_s"].mean(skipna=False))
    after = float(improved["settling_time_s"].mean(skipna=False))
    after_no_mass = float(improved_no_mass["settling_time_s"].mean(skipna=False))
    static = math.nan
    if 4 in configurations:
        static = change_pct(improved.loc[4, "static_deflection_mm"], initial.loc[4, "static_deflection_mm"])
    return {
        "model_mean_before_s": before,
        "combined_mean_s": after,
        "combined_change_pct": change_pct(after, before),
        "combined_no_mass_change_pct": change_pct(after_no_mass, before),
        "thesis_combined_mean_s": thesis["improved_settling_time_s"],
        "thesis_combined_change_pct": thesis["improved_settling_time_change_pct"],
        "thesis_414_mean_s": float(improved["thesis_settling_time_s"].mean()),
        "combined_static_change_config4_pct": static,
    }


# --------------------------------------------------------------------------------------
# The combined improvement of section 4.4
# --------------------------------------------------------------------------------------

#: The choices of :func:`combined_improvement_choices` as they are switched on and off by
#: :func:`combined_improvement_subsets` (the Arm/Yoke split is one choice).
COMBINED_CHOICE_GROUPS = (("TOx",), ("TOy",), ("TAy",), ("CoM1",), ("CoM3",), ("CoM4",), ("M3", "M4"))

_STIFF_QUOTE = (
    "Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a "
    "lower total displacement (4.1.3); Performance improvements can be made effectively if "
    "the bending stiffness in joint O and A are increased (4.3)"
)
_SPLIT_QUOTE = (
    "the ideal mass distribution is the situation with masses of the Arm and Yoke respectively 36 kg and 6 kg"
)


def _practical(name: str, side: str) -> float:
    value = variable_table().loc[name, f"practical_{side}"]
    if not np.isfinite(value):
        raise ValueError(f"{name} has no practical_{side} in data/design_variables.csv")
    return float(value)


def combined_improvement_choices(design: Design | None = None, mass_redistribution: bool = True) -> pd.DataFrame:
    """The combined improved design of section 4.4, reconstructed choice by choice.

    Section 4.4 "combin[es] the separate improvements found with the experiments and
    respect[s] the valid ranges" of section 4.3 but does not list the new values. Each
    row is one choice: the variable, its initial and new value, the rule and the sentence
    it follows. Variables not listed keep their value: the lengths ("The lengths will
    therefore not be adjusted", 4.3), the dampings ("will not be treated further", 4.3),
    the stiffnesses of joints B and C ("cannot be lowered", 4.3; raising TBx and TCx
    worsens S, 4.1.3), the inertias ("did not show much effect", 4.3) and the microscope
    mass (a range of 9-12 kg set by its modules, not a design choice, 4.3).

    Parameters
    ----------
    design : Design, optional
        Starting design (default Table 2.2); relative choices scale its values, the
        practical bounds are those of data/design_variables.csv. A choice never moves a
        variable against its rule (a design with overrides may already lie beyond the
        practical bound).
    mass_redistribution : bool
        Include the Arm/Yoke split of Figure 4.6 (36/6 kg), as a shift of the design's own
        masses. It keeps the total mass but adds 1 kg to the Arm, against "the Arm should
        have a mass as low as possible" (4.3); section 4.3 gives no mass range, so it is a
        choice either way.

    Returns
    -------
    pandas.DataFrame
        Indexed by variable: ``initial, new, rule, source, quote``.
    """
    design = design or load_design()
    rows = []

    def add(name, value, rule, source, quote):
        rows.append(
            {
                "variable": name,
                "initial": design[name],
                "new": float(value),
                "rule": rule,
                "source": source,
                "quote": quote,
            }
        )

    for name in ("TOx", "TOy", "TAy"):
        add(name, max(_practical(name, "max"), design[name]), "practical maximum (+20 %)", "4.1.3, 4.3", _STIFF_QUOTE)
    add(
        "CoM1",
        min(_practical("CoM1", "min"), design["CoM1"]),
        "practical minimum",
        "4.1.6, 4.3",
        "The same counts for the CoM of the Base (closer to the base: lower S); a feasible range is 25%",
    )
    add(
        "CoM3",
        min(_practical("CoM3", "min"), design["CoM3"]),
        "practical minimum",
        "4.1.6, 4.3",
        "Closer to the base lead to a lower total displacement of the microscope; a feasible range is 25%",
    )
    add(
        "CoM4",
        max(_practical("CoM4", "max"), design["CoM4"]),
        "practical maximum",
        "4.1.6, 4.3",
        "More mass closer to the microscope leads to a slightly lower total displacement; a feasible range is 25%",
    )
    if mass_redistribution:
        arm = data_files.scalar("best_mass_redistribution_arm_kg")
        yoke = data_files.scalar("best_mass_redistribution_yoke_kg")
        add(
            "M3",
            design["M3"] + (arm - data_files.design_value("M3")),
            "Arm/Yoke split of Figure 4.6",
            "4.1.2",
            _SPLIT_QUOTE,
        )
        add(
            "M4",
            design["M4"] + (yoke - data_files.design_value("M4")),
            "Arm/Yoke split of Figure 4.6",
            "4.1.2",
            _SPLIT_QUOTE,
        )
    return pd.DataFrame(rows).set_index("variable")


def combined_improved_design(design: Design | None = None, mass_redistribution: bool = True) -> Design:
    """The design of :func:`combined_improvement_choices` (ties of Table 4.2 applied).

    Parameters
    ----------
    design : Design, optional
        The initial design (default Table 2.2).
    mass_redistribution : bool
        Include the mass redistribution choice (:func:`combined_improvement_choices`).
    """
    design = design or load_design()
    choices = combined_improvement_choices(design, mass_redistribution)
    return design.with_values(sweeps.with_ties(choices["new"].to_dict()))


def combined_improvement_subsets(design: Design | None = None, configurations=None) -> pd.DataFrame:
    """Every subset of the choices of :func:`combined_improvement_choices` against Table 4.14.

    The thesis does not say which values its improved design used. For each subset of the
    choices (:data:`COMBINED_CHOICE_GROUPS`) this evaluates the design and compares its rise
    of the first frequency [%] and of the damping ratio [percentage points] per configuration
    with the thesis's rise from Table 4.12 to Table 4.14 (differences of rises, so the
    model's offset from Adams cancels to first order).

    Parameters
    ----------
    design : Design, optional
        The initial design (default Table 2.2).
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).

    Returns
    -------
    pandas.DataFrame
        One row per subset, sorted by ``rms_difference`` (the root mean square of the
        frequency-rise and damping-rise differences over the configurations, in % and pp):
        ``choices`` (the variables changed), ``n_choices`` (of the seven; the Arm/Yoke split
        is one), ``mean_settling_time_s``, ``change_pct`` (against the design),
        ``rms_frequency_rise_difference_pct``, ``rms_damping_rise_difference_pp``,
        ``rms_difference``. A subset with a measure not defined in some configuration has
        NaN differences and sorts last.
    """
    design = design or load_design()
    configurations = check_configurations(configurations)
    choices = combined_improvement_choices(design, mass_redistribution=True)
    before = data_files.read_table(INITIAL_TABLE).set_index("configuration").loc[list(configurations)]
    after = data_files.read_table(IMPROVED_TABLE).set_index("configuration").loc[list(configurations)]
    thesis_f = (after["first_frequency_hz"] / before["first_frequency_hz"] - 1).to_numpy() * 100
    thesis_z = (after["damping_ratio_pct"] - before["damping_ratio_pct"]).to_numpy()
    subsets, sizes, changes = [], [], []
    for k in range(len(COMBINED_CHOICE_GROUPS) + 1):
        for subset in itertools.combinations(COMBINED_CHOICE_GROUPS, k):
            names = [n for group in subset for n in group]
            subsets.append(tuple(names))
            sizes.append(k)
            changes.append({n: choices.loc[n, "new"] for n in names})
    table = sweeps.parameter_table(changes, design)
    out = evaluate_rows(tuple(table.columns), table.to_numpy(), configurations, design.reading, objective=False)
    f, z, ts = out[:, :, 2], out[:, :, 3] * 100, out[:, :, 1]
    f_rise = (f / f[0] - 1) * 100
    z_rise = z - z[0]
    rms_f = np.sqrt(np.mean((f_rise - thesis_f) ** 2, axis=1))
    rms_z = np.sqrt(np.mean((z_rise - thesis_z) ** 2, axis=1))
    mean_ts = ts.mean(axis=1)
    frame = pd.DataFrame(
        {
            "choices": [", ".join(s) if s else "(none)" for s in subsets],
            "n_choices": sizes,
            "mean_settling_time_s": mean_ts,
            "change_pct": (mean_ts / mean_ts[0] - 1) * 100,
            "rms_frequency_rise_difference_pct": rms_f,
            "rms_damping_rise_difference_pp": rms_z,
            "rms_difference": np.sqrt((rms_f**2 + rms_z**2) / 2),
        }
    )
    return frame.sort_values("rms_difference", na_position="last").reset_index(drop=True)


# --------------------------------------------------------------------------------------
# The research goal, section 4.1.2's frequencies, the errata
# --------------------------------------------------------------------------------------

#: The thesis's chapter 4 numbers of ``data/thesis/scalar_results.csv`` that the book quotes.
THESIS_SCALARS = (
    "objective_s_config4_mm",
    "objective_s_config1_mm",
    "best_mass_redistribution_arm_kg",
    "best_mass_redistribution_yoke_kg",
    "model_settling_time_s",
    "measured_settling_time_s",
    "improved_settling_time_s",
    "improved_settling_time_change_pct",
    "settling_time_reduction_goal_pct",
)


def thesis_scalars() -> dict[str, float]:
    """The thesis's numbers of :data:`THESIS_SCALARS`: S in configurations 4 and 1 (sections
    4.1 and 2.2), the ideal Arm/Yoke split of Figure 4.6, the mean settling times of the model
    (6.42 s), of the measured stand (6.69 s, section 3.1.2) and of the improved design (5.29 s),
    the change of eq. 4.4.1 (-17.5 %) and the research goal of section 1.4 (20 %)."""
    return {key: float(data_files.scalar(key)) for key in THESIS_SCALARS}


def research_goal_pct() -> float:
    """The research goal of section 1.4: reduce the mean settling time by this much [%] (20)."""
    return float(data_files.scalar("settling_time_reduction_goal_pct"))


def goal_reached(change_pct: float) -> bool | None:
    """Whether a change of the mean settling time [%] reaches the goal of section 1.4
    (None where the change is not defined).

    Parameters
    ----------
    change_pct : float
        Change of the mean settling time [%] (negative: faster).
    """
    if change_pct is None or not np.isfinite(change_pct):
        return None
    return bool(change_pct <= -research_goal_pct())


def microscope_mass_frequencies(design: Design | None = None, configuration: int = 4) -> pd.DataFrame:
    """Section 4.1.2: the first natural frequency with a 10 kg and a 12 kg microscope, the
    model's (the design with that Mmic) beside the thesis's 3.01 Hz and 2.89 Hz.

    Returns a frame indexed by the microscope mass [kg] with ``thesis_f1_hz`` and ``f1_hz``.

    Parameters
    ----------
    design : Design, optional
        The design (default Table 2.2); Mmic is replaced.
    configuration : int
        A configuration of Table 2.1 (default 4).
    """
    design = design or load_design()
    thesis = {
        10.0: data_files.scalar("first_frequency_config4_hz"),
        12.0: data_files.scalar("first_frequency_mmic_12kg_config4_hz"),
    }
    rows = []
    for mass, value in thesis.items():
        result = evaluate(design.with_values(Mmic=mass), configuration)
        rows.append({"microscope_mass_kg": mass, "thesis_f1_hz": value, "f1_hz": result.first_frequency_hz})
    return pd.DataFrame(rows).set_index("microscope_mass_kg")


def errata_values() -> dict[str, float]:
    """The recomputations behind the chapter 4 errata (book/errata.md): eq. 4.4.1 with the
    printed mean settling times (``eq441_printed_times_pct``) and with eq. 1.4.1 on Tables
    4.12 and 4.14 unrounded (``eq441_unrounded_pct``), against the printed -17.5 %."""
    before, after = data_files.scalar("model_settling_time_s"), data_files.scalar("improved_settling_time_s")
    return {
        "eq441_printed_times_pct": float(metrics.relative_change_pct(after, before)),
        "eq441_unrounded_pct": float(
            metrics.relative_change_pct(
                thesis_mean_settling_time(IMPROVED_TABLE), thesis_mean_settling_time(INITIAL_TABLE)
            )
        ),
    }
