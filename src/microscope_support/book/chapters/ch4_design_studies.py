"""Chapter 4 of the book (notebooks/ch4_design_studies.ipynb): its glue declarations and the
book-layer helpers only that chapter uses (its figures, tables and sentences).

The numbers come from the library (:mod:`microscope_support.studies`, the batch engine
:mod:`microscope_support.dynamics.engine`) and the thesis layer
(:mod:`microscope_support.thesis.ch4`); here they are put in words, tables and figures.
Each ``*_values`` function returns the glued values of one part of the chapter
(name -> value, the names of :data:`GLUED`); the captions and columns of its tables are
declared in ``ch4_design_studies_tables.yaml`` (:func:`~microscope_support.book.tables.declared_table`).
Where a question of the chapter has no answer for a design (a measure not defined, no valid
cell, a part switched off) the value is None or NaN, which
:class:`~microscope_support.book.glue.Chapter` glues as "not defined", and the sentences say
so in words.

Tables other pages may refer to: ``tab-ch4-table-4-4``, ``tab-ch4-table-4-5``,
``tab-ch4-table-4-7`` (the redistribution masks), ``tab-ch4-trends`` (section 4.1's
statements beside the model), ``tab-ch4-practical-ranges`` (section 4.3),
``tab-ch4-combined-choices``, ``tab-ch4-table-4-14``, ``tab-ch4-subsets`` (section 4.4),
``tab-ch4-optimum``, ``tab-ch4-optimum-constraints``, ``tab-ch4-optimisation-variants``,
``tab-ch4-sobol-settling``, ``tab-ch4-sobol-s``.
"""

from __future__ import annotations

from functools import partial

import numpy as np
import pandas as pd

from microscope_support.book.glance import Quantity, Row, declarations as glance_declarations, single_row
from microscope_support.book.glue import Declared, read_declarations
from microscope_support.book.tables import (
    MISSING,
    NOT_DEFINED,
    Column,
    declared_table,
    finite,
    format_value,
    words_list,
)
from microscope_support.design import Design, load_design
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.model.matrices import check_configurations
from microscope_support.plotting import COLUMN_IN, reading_size
from microscope_support.studies import optimisation, sweeps
from microscope_support.thesis import ch4 as thesis_ch4
from microscope_support.thesis.comparison import thesis_settling_times

# What other modules use (the glue declarations, the rows of "Results at a glance"); the
# notebook calls the rest by name: book internals, not API.
__all__ = ["GLUED", "GLANCE"]


#: Shown for a value of a part that a parameter switched off.
NOT_RUN = "not run"

GLUED: tuple[Declared, ...] = read_declarations("ch4_design_studies")  # book/chapters/ch4_design_studies.csv

#: Rows of the study figures: the measure and its axis label.
MEASURE_LABELS = {"objective_s_mm": "S [mm]", "settling_time_s": "$t_s$ [s]", "static_deflection_mm": "static [mm]"}
AXIS_COLOURS = ["tab:red", "tab:blue", "tab:purple", "black"]

#: Panels of the study figures: (title, variables).
LENGTH_PANELS = [("Base L1", ["L1"]), ("Support L2", ["L2"]), ("Arm L3", ["L3"]), ("Yoke L4", ["L4"])]
MASS_PANELS = [("link masses", ["M1", "M2", "M3", "M4"]), ("microscope", ["Mmic"])]
INERTIA_PANELS = [
    ("link 1", ["1-Ixx", "1-Iyy"]),
    ("link 2", ["2-Ixx", "2-Iyy"]),
    ("link 3", ["3-Ixx", "3-Iyy"]),
    ("link 4, microscope", ["4-Ixx", "4-Iyy", "Imic"]),
]
COM_PANELS = [("centres of mass", ["CoM1", "CoM2", "CoM3", "CoM4"])]

#: The variables section 4.1.2 says do "not show any correlation" with S, in words.
UNCORRELATED_MASSES = {"M1": "the Base", "M2": "the Support", "M4": "the Yoke", "Mmic": "the microscope"}

#: Axis names of the redistribution tables and figures, and the tables' names.
REDISTRIBUTION_AXES = {
    "horizontal": (
        "Arm $l_{a,x}$ [m]",
        "Support $l_{s,x}$",
        "m",
        "trial (Table 4.4 column by column)",
        "tab-ch4-table-4-4",
    ),
    "vertical": (
        "Support $l_{s,y}$ [m]",
        "Base $l_{b,y}$",
        "m",
        "trial (Table 4.5 column by column)",
        "tab-ch4-table-4-5",
    ),
    "mass": ("Arm [kg]", "Yoke", "kg", "trial (Table 4.7 column by column)", "tab-ch4-table-4-7"),
}

# --------------------------------------------------------------------------------------
# Words and numbers
# --------------------------------------------------------------------------------------


def _number(value):
    """``value`` as a float, or None where it is not defined."""
    return float(value) if finite(value) else None


def _integer(value):
    """``value`` as an int, or None where it is not defined."""
    return int(value) if finite(value) else None


def comma_list(items, empty: str = "none") -> str:
    """``["A", "B"]`` -> "A, B" (the glued lists of variable names); ``empty`` for none."""
    items = [str(i) for i in items]
    return ", ".join(items) if items else empty


def sign_word(sign, rising: str = "rises", falling: str = "falls", flat: str = "is flat") -> str:
    """The word of a trend's sign (+1, -1, 0); "not defined" for NaN."""
    if not finite(sign):
        return "not defined"
    return {1: rising, -1: falling, 0: flat}[int(sign)]


def thesis_style(value: float) -> str:
    """A value with Table 2.2's digits in the book's style: from 1000 on with up to four
    significant digits in powers of ten (Table 2.2's 5.55E+04 and 4.625E+03 read 5.55 × 10⁴
    and 4.625 × 10³), below it with three (0.45, 35)."""
    if not finite(value):
        return MISSING
    if abs(value) >= 1e3:
        mantissa = f"{value:.3e}".split("e")[0].rstrip("0").rstrip(".")
        digits = len(mantissa.lstrip("-").replace(".", ""))
        return format_value(float(value), f".{max(digits - 1, 1)}e")
    return format_value(float(value), ".3g")


def _idxmax(series: pd.Series):
    series = series.dropna()
    return None if series.empty else series.idxmax()


def _idxmin(series: pd.Series):
    series = series.dropna()
    return None if series.empty else series.idxmin()


# --------------------------------------------------------------------------------------
# The design of this build (issue: a book for every design the inputs allow)
# --------------------------------------------------------------------------------------


def chapter_design(reading: str = "literal", overrides: dict | None = None) -> Design:
    """The design of this build: Table 2.2 in ``reading`` with the PARAMS overrides."""
    return load_design(reading).with_values(overrides or {})


def sweep_configurations(configurations) -> tuple[int, ...]:
    """The configurations of the one-at-a-time study: those of the build plus 1 and 4 (the
    thesis's Figures 4.1 and 4.2)."""
    return tuple(sorted(set(check_configurations(configurations)) | {1, 4}))


def levels_per_variable(levels: int, yoke_length_levels: int) -> dict[str, int]:
    """Levels of each study variable: ``levels``, and ``yoke_length_levels`` for L4 (section
    4.1.1 uses nine for the Yoke length)."""
    return {**{name: levels for name in sweeps.study_variables().index}, "L4": yoke_length_levels}


def design_note(design: Design, configurations=None) -> str:
    """What this build's design is, and what about it the chapter's questions must meet
    (empty for the initial design when nothing about it is unusual).

    Names the variables changed from Table 2.2; says where a configuration's lowest mode is
    overdamped (eq. 1.4.1 and the chapter's first natural frequency then refer to the first
    underdamped mode, and the slow overdamped motion is not in the settling time), where
    the static deflection is so large that the small-rotation model is stretched, and where
    the release response does not settle within the 20 s that S sums over.
    """
    initial = load_design(design.reading)
    changes = design.changes()
    if changes:
        listed = words_list(
            f"{name} = {thesis_style(new)} (Table 2.2: {thesis_style(old)})" for name, (old, new) in changes.items()
        )
        sentences = [f"This build studies the design of Table 2.2 ({design.reading} reading) with {listed}."]
    else:
        sentences = []
    overdamped, other_overdamped, large, slow = [], [], [], []
    for c in check_configurations(configurations):
        r, r0 = evaluate(design, c), evaluate(initial, c)
        if r.first_mode > 0:
            overdamped.append((c, float(np.max(r.damping_ratios[: r.first_mode]))))
        elif np.any(r.damping_ratios >= 1):
            other_overdamped.append((c, int(np.sum(r.damping_ratios >= 1))))
        if abs(r.static_deflection_mm) > 10 * abs(r0.static_deflection_mm):
            large.append((c, r.static_deflection_mm, r0.static_deflection_mm))
        if not r.settling_time_s <= 15.0:
            slow.append((c, r.settling_time_s))
    if overdamped:
        cs = words_list(str(c) for c, _ in overdamped)
        zmax = max(z for _, z in overdamped)
        sentences.append(
            f"In configuration{'s' if len(overdamped) > 1 else ''} {cs} the lowest mode is overdamped "
            f"(damping ratio up to {zmax:.3g}): it creeps back without oscillating. The first natural "
            "frequency and the settling time of eq. 1.4.1 in this chapter are those of the first "
            "underdamped mode, as Adams lists the modes; they do not include that creep."
        )
    if other_overdamped:
        cs = words_list(f"{c} ({n} mode{'s' if n > 1 else ''})" for c, n in other_overdamped)
        sentences.append(
            f"Some modes are overdamped: they creep back without oscillating, in configuration"
            f"{'s' if len(other_overdamped) > 1 else ''} {cs}. The Adams listing has them too; the "
            "first mode, which eq. 1.4.1 and the chapter's first natural frequency use, is underdamped."
        )
    if large:
        c, value, value0 = max(large, key=lambda item: abs(item[1]))
        sentences.append(
            f"The static deflection of the microscope is up to {value:.4g} mm (configuration {c}; the "
            f"initial design: {value0:.3g} mm). The model is linear, for small joint rotations: for "
            "this design its numbers describe the linear model, not a stand one could build."
        )
    if slow:
        cs = words_list(str(c) for c, _ in slow)
        sentences.append(
            f"In configuration{'s' if len(slow) > 1 else ''} {cs} the settling time of eq. 1.4.1 exceeds "
            "the 15 s after the release that S sums over, so S covers only part of the motion."
        )
    # nothing to say of the initial design: no boilerplate sentence (issue 17)
    return " ".join(sentences)


# --------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------


#: pyplot at the reading size (100 dpi, 9 pt: shown unscaled in the text column), with a grid.
_plt = partial(reading_size, {"axes.grid": True, "grid.alpha": 0.3})


def study_figure(study: pd.DataFrame, panels, configuration: int = 4, x: str = "relative", thesis_s=None):
    """One column per panel (title, [variables]); rows S, settling time, static deflection,
    against the variable's value in % of the design's (``x="relative"``) or of the link
    length (``"absolute"``); a star at the thesis's initial S. Each column's legend stands
    above it, outside the axes, so that it covers no data (issue 17)."""
    plt = _plt()
    part = study[study["configuration"] == configuration]
    width = COLUMN_IN if len(panels) > 1 else 3.4
    fig, axes = plt.subplots(3, len(panels), figsize=(width, 7.0), sharex="col", squeeze=False)
    # fixed spacing (the page's bbox_inches="tight" trims the margins): a layout engine would
    # draw each 12-axes figure once more
    for j, (title, names) in enumerate(panels):
        for k, name in enumerate(names):
            rows = part[part["variable"] == name].sort_values("level")
            xs = 100 * rows["relative_value"] if x == "relative" else 100 * rows["value"]
            for i, measure in enumerate(MEASURE_LABELS):
                axes[i, j].plot(xs, rows[measure], "o-", ms=3, color=AXIS_COLOURS[k % 4], label=name)
        if thesis_s is not None and x == "relative":
            axes[0, j].plot([100], [thesis_s], "k*", ms=9, label="thesis")
        axes[0, j].legend(
            loc="lower center",
            bbox_to_anchor=(0.5, 1.0),
            ncol=2,
            title=title,
            frameon=False,
            handlelength=1.2,
            columnspacing=0.8,
            borderaxespad=0.2,
        )
        axes[2, j].set_xlabel("% of initial" if x == "relative" else "% of link length")
    for i, label in enumerate(MEASURE_LABELS.values()):
        axes[i, 0].set_ylabel(label)
    fig.subplots_adjust(
        left=0.1 if len(panels) > 1 else 0.25, right=0.98, bottom=0.07, top=0.86, wspace=0.45, hspace=0.12
    )
    return fig


def joint_panels(prefix: str) -> list:
    """Panels of the stiffness (``"T"``) or damping (``"z"``) study: one per joint O, A, B, C."""
    names = set(sweeps.study_variables().index)
    return [(f"joint {j}", [f"{prefix}{j}{a}" for a in "xyz" if f"{prefix}{j}{a}" in names]) for j in "OABC"]


def trial_figure(redistribution: pd.DataFrame, kind: str):
    """The 25 cells of a redistribution against their trial number; stars: the valid cells."""
    plt = _plt()
    r = redistribution.sort_values("trial")
    fig, axes = plt.subplots(1, 3, figsize=(7.6, 2.9), constrained_layout=True)
    for ax, measure in zip(axes, MEASURE_LABELS):
        ax.plot(r["trial"], r[measure], ".", color="0.6", label=f"all {len(r)} cells")
        valid = r[r["valid"]]
        ax.plot(valid["trial"], valid[measure], "b*", ms=9, label="valid (kept sum)")
        ax.set_ylabel(MEASURE_LABELS[measure])
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside upper center", ncol=2, frameon=False)
    fig.supxlabel(REDISTRIBUTION_AXES[kind][3], fontsize=9)
    return fig


def response_figure(cases: dict, component: str = "z", title: str | None = None):
    """The microscope's displacement in time for a few cases (:func:`sweeps.displacement_responses`)."""
    plt = _plt()
    frame = sweeps.displacement_responses(cases, components=(component,))
    fig, ax = plt.subplots(figsize=(7.6, 3.0), constrained_layout=True)
    _draw_cases(ax, frame)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"microscope {component} [mm]")
    if title:
        ax.set_title(title, fontsize=10)
    return fig


def configurations_figure(study: pd.DataFrame, configurations):
    """The Arm length study in each configuration (thesis Figure 4.14)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(7.6, 3.0), constrained_layout=True)
    arm = study[study["variable"] == "L3"]
    for c in configurations:
        part = arm[arm["configuration"] == c].sort_values("level")
        for ax, measure in zip(axes, MEASURE_LABELS):
            ax.plot(part["value"], part[measure], "o-", ms=3, label=f"configuration {c}")
    for ax, label in zip(axes, MEASURE_LABELS.values()):
        ax.set_xlabel("Arm length L3 [m]")
        ax.set_ylabel(label)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside upper center", ncol=3, frameon=False)
    return fig


def _draw_cases(ax, frame: pd.DataFrame):
    """The displacement of each case of ``frame`` (in its order) against time, with a legend."""
    for (label, part), style in zip(frame.groupby("case", sort=False), ["r-", "b:", "g--"]):
        ax.plot(part["time_s"], part["displacement_mm"], style, lw=1.2, label=label)
    ax.legend(loc="best")


def force_direction_figure(frame: pd.DataFrame):
    """Displacement measured in z (top) and x (bottom) for the force in z and in x."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(7.6, 5.0), sharex=True, constrained_layout=True)
    for ax, component in zip(axes, ("z", "x")):
        _draw_cases(ax, frame[frame["component"] == component])
        ax.set_ylabel(f"measured in {component} [mm]")
    axes[1].set_xlabel("time [s]")
    return fig


def optimisation_figure(optimum_performance: pd.DataFrame, combined: pd.DataFrame, configurations):
    """Settling time per configuration: initial, combined design of section 4.4, optimum;
    dashes: eq. 1.4.1 on the thesis's Tables 4.12 and 4.14."""
    plt = _plt()
    perf = optimum_performance.set_index("configuration")
    thesis_412 = thesis_settling_times("table_4_12_initial_performance").reindex(perf.index)
    thesis_414 = thesis_settling_times("table_4_14_improved_performance").reindex(perf.index)
    fig, ax = plt.subplots(figsize=(7.6, 3.4), constrained_layout=True)
    width = 0.27
    xs = np.arange(len(perf))
    ax.bar(xs - width, perf["initial_settling_time_s"], width, label="initial")
    ax.bar(xs, combined.reindex(perf.index)["settling_time_s"], width, label="combined (section 4.4)")
    ax.bar(xs + width, perf["settling_time_s"], width, label="optimum")
    ax.plot(xs, thesis_412["settling_time_s"], "k_", ms=14, mew=2, label="thesis, Table 4.12")
    ax.plot(xs, thesis_414["settling_time_s"], "r_", ms=14, mew=2, label="thesis, Table 4.14")
    ax.set_xticks(xs, [f"config. {c}" for c in perf.index])
    ax.set_ylabel("settling time [s]")
    fig.legend(loc="outside upper center", ncol=3, frameon=False)
    return fig


def sobol_figure(ts_table: pd.DataFrame, s_table: pd.DataFrame):
    """First-order and total indices of the twelve most influential variables."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 4.6), constrained_layout=True)
    for ax, (title, frame) in zip(
        axes, (("mean settling time, six configurations", ts_table), ("S, configuration 4", s_table))
    ):
        top = frame.head(12).iloc[::-1]
        ys = np.arange(len(top))
        ax.barh(ys + 0.2, top["ST"], 0.4, xerr=top["ST_conf"], label="$S_T$ (total)", color="tab:blue")
        ax.barh(ys - 0.2, top["S1"], 0.4, xerr=top["S1_conf"], label="$S_1$ (first order)", color="tab:orange")
        ax.set_yticks(ys, top.index)
        ax.set_xlabel("Sobol index")
        ax.set_title(title, fontsize=10)
        ax.legend(loc="lower right")
    return fig


def placeholder_figure(text: str = "not run (parameter)"):
    """A small figure saying why there is no figure."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(4, 1))
    ax.text(0.5, 0.5, text, ha="center", va="center")
    ax.set_axis_off()
    return fig


# --------------------------------------------------------------------------------------
# 4.1: the one-at-a-time study
# --------------------------------------------------------------------------------------


def initial_values(performance: pd.DataFrame, study: pd.DataFrame, levels: int) -> dict:
    """S in configurations 4 and 1 beside the thesis, and the size of the study."""
    thesis = thesis_ch4.thesis_scalars()
    return {
        "s_config4_mm": _number(performance.loc[4, "objective_s_mm"]),
        "s_config1_mm": _number(performance.loc[1, "objective_s_mm"]),
        "thesis_s_config4_mm": thesis["objective_s_config4_mm"],
        "thesis_s_config1_mm": thesis["objective_s_config1_mm"],
        "oat_designs": int(study[["variable", "level"]].drop_duplicates().shape[0]),
        "oat_configurations": int(study["configuration"].nunique()),
        "levels": int(levels),
    }


def trends(study: pd.DataFrame, configuration: int = 4) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The trend tables of S and of the settling time (:func:`sweeps.trend_table`)."""
    return (
        sweeps.trend_table(study, "objective_s_mm", configuration),
        sweeps.trend_table(study, "settling_time_s", configuration),
    )


def length_values(trends_s: pd.DataFrame, trends_t: pd.DataFrame) -> dict:
    """Section 4.1.1: the largest length effect and the Yoke length."""
    lengths = trends_s[trends_s["group"] == "length"]
    l4 = trends_s.loc["L4", "range_pct"]
    flat = sweeps.FLAT_THRESHOLD_PCT
    if not finite(l4):
        verdict = "not defined for every level"
    elif l4 < flat:
        verdict = f"under the {flat:.0f} % we count as flat, as the thesis says"
    elif l4 < 5 * flat:
        verdict = f"small but above the {flat:.0f} % we count as flat"
    else:
        verdict = f"well above the {flat:.0f} % we count as flat"
    return {
        "largest_length_effect": _idxmax(lengths["range"]),
        "l3_s_range_mm": _number(trends_s.loc["L3", "range"]),
        "l4_s_range_pct": _number(l4),
        "l4_s_verdict": verdict,
        "l4_ts_sign": _integer(trends_t.loc["L4", "sign"]),
        "l4_ts_trend": sign_word(trends_t.loc["L4", "sign"], "rises", "falls", "does not change"),
        "flat_threshold_pct": flat,
    }


def redistribution_values(studies: dict[str, pd.DataFrame]) -> dict:
    """Tables 4.4 and 4.5: valid cells, the masks against the thesis's, S and t_s of the valid cells."""
    matches = {kind: thesis_ch4.masks_match(study) for kind, study in studies.items()}
    differ = [thesis_ch4.REDISTRIBUTION_TABLES[k]["label"] for k, ok in matches.items() if not ok]
    values = {
        "masks_match_all": all(matches.values()),
        "masks_verdict": (
            "all three masks of this chapter (with Table 4.7 below) equal the thesis's"
            if not differ
            else f"the masks of {words_list(differ)} differ from the thesis's"
        ),
    }
    for kind, study in studies.items():
        values[f"n_valid_{kind}"] = int(study["valid"].sum())
    hv = studies["horizontal"][studies["horizontal"]["valid"]].sort_values("support_lsx_m")
    vv = studies["vertical"][studies["vertical"]["valid"]]
    spread = (
        (vv["objective_s_mm"].max() - vv["objective_s_mm"].min()) / vv["objective_s_mm"].mean() * 100
        if len(vv)
        else None
    )
    values.update(
        {
            "horizontal_s_longest_support_mm": _number(hv["objective_s_mm"].iloc[-1]) if len(hv) else None,
            "horizontal_s_shortest_support_mm": _number(hv["objective_s_mm"].iloc[0]) if len(hv) else None,
            "horizontal_ts_min_s": _number(hv["settling_time_s"].min()) if len(hv) else None,
            "horizontal_ts_max_s": _number(hv["settling_time_s"].max()) if len(hv) else None,
            "vertical_s_spread_pct": _number(spread),
        }
    )
    return values


def masks_table(study: pd.DataFrame, kind: str):
    """A thesis table of a redistribution (Table 4.4, 4.5 or 4.7) beside the model's valid cells."""
    row_axis, column_name, unit, _, name = REDISTRIBUTION_AXES[kind]
    frame = thesis_ch4.redistribution_masks(study, kind)
    columns = [Column("row", row_axis, lambda v: f"{v:g}")]
    columns += [Column(c, f"{column_name} = {c} {unit}") for c in frame.columns if c != "row"]
    align = ["left"] + ["center"] * (len(columns) - 1)
    label = thesis_ch4.REDISTRIBUTION_TABLES[kind]["label"]
    return table(name, frame, extra_columns=columns, align=align, label=label)


def mass_values(studies: dict[str, pd.DataFrame], trends_s: pd.DataFrame, design: Design) -> dict:
    """Section 4.1.2: the mass trends, the best Arm/Yoke split, the microscope mass and f1."""
    thesis = thesis_ch4.thesis_scalars()
    valid = studies["mass"][studies["mass"]["valid"]].set_index("trial")
    best = _idxmin(valid["objective_s_mm"])
    best_ts = _idxmin(valid["settling_time_s"])
    flat = [
        UNCORRELATED_MASSES[n]
        for n in UNCORRELATED_MASSES
        if finite(trends_s.loc[n, "range_pct"]) and trends_s.loc[n, "range_pct"] < sweeps.FLAT_THRESHOLD_PCT
    ]
    not_flat = [UNCORRELATED_MASSES[n] for n in UNCORRELATED_MASSES if UNCORRELATED_MASSES[n] not in flat]
    frequencies = thesis_ch4.microscope_mass_frequencies(design)
    return {
        "best_mass_split_arm_kg": _number(valid.loc[best, "arm_mass_kg"]) if best is not None else None,
        "best_mass_split_yoke_kg": _number(valid.loc[best, "yoke_mass_kg"]) if best is not None else None,
        "best_mass_split_ts_arm_kg": _number(valid.loc[best_ts, "arm_mass_kg"]) if best_ts is not None else None,
        "thesis_best_arm_kg": thesis["best_mass_redistribution_arm_kg"],
        "thesis_best_yoke_kg": thesis["best_mass_redistribution_yoke_kg"],
        "m3_s_range_pct": _number(trends_s.loc["M3", "range_pct"]),
        "m4_s_range_pct": _number(trends_s.loc["M4", "range_pct"]),
        "mmic_s_range_pct": _number(trends_s.loc["Mmic", "range_pct"]),
        "mass_flat_agree": words_list(flat, "none of them"),
        "mass_flat_differ": words_list(not_flat, "none of them"),
        "f1_mmic10_hz": _number(frequencies.loc[10.0, "f1_hz"]),
        "f1_mmic12_hz": _number(frequencies.loc[12.0, "f1_hz"]),
        "thesis_f1_mmic10_hz": float(frequencies.loc[10.0, "thesis_f1_hz"]),
        "thesis_f1_mmic12_hz": float(frequencies.loc[12.0, "thesis_f1_hz"]),
    }


#: The stiffness cases of Figures 4.8 and 4.9: the variable, its factor and that in words.
_STIFFNESS_CASES = (("TAy", 2.0, "doubled"), ("TBx", 0.5, "halved"))


def stiffness_cases(design: Design) -> tuple[dict, dict]:
    """The cases of Figures 4.8 and 4.9: TAy at the design's value and doubled, TBx at the
    design's value and halved (labels with the values as Table 2.2 prints them)."""
    return tuple(
        {
            f"{name} = {thesis_style(design[name])} (this design)": {"design": design},
            f"{name} = {thesis_style(factor * design[name])} ({word})": {
                "design": design.with_values(**{name: factor * design[name]})
            },
        }
        for name, factor, word in _STIFFNESS_CASES
    )


def stiffness_values(trends_s: pd.DataFrame, design: Design, tay_cases: dict, tbx_cases: dict) -> dict:
    """Section 4.1.3: the stiffness trends and the two response cases."""
    stiff = trends_s[trends_s["group"] == "stiffness"]
    values = {
        "stiffness_lower_s": comma_list(stiff.index[stiff["sign"] < 0]),
        "stiffness_higher_s": comma_list(stiff.index[stiff["sign"] > 0]),
        "stiffness_flat_s": comma_list(stiff.index[stiff["sign"] == 0]),
    }
    for name, factor, _ in _STIFFNESS_CASES:
        values[f"{name.lower()}_initial_text"] = thesis_style(design[name])
        values[f"{name.lower()}_changed_text"] = thesis_style(factor * design[name])
    for key, cases in (("tay", tay_cases), ("tbx", tbx_cases)):
        summary = sweeps.case_summary(cases)
        for measure, name in (("static_deflection_mm", "static"), ("objective_s_mm", "s"), ("settling_time_s", "ts")):
            values[f"{key}_{name}_initial_{'mm' if name != 'ts' else 's'}"] = _number(summary[measure].iloc[0])
            values[f"{key}_{name}_changed_{'mm' if name != 'ts' else 's'}"] = _number(summary[measure].iloc[1])
    s0, s1 = values["tbx_s_initial_mm"], values["tbx_s_changed_mm"]
    d0, d1 = values["tbx_static_initial_mm"], values["tbx_static_changed_mm"]
    if None in (s0, s1, d0, d1):
        values["tbx_verdict"] = "not defined for this design"
    else:
        s_word = "lowers" if s1 < s0 else "raises"
        d_word = "grows" if abs(d1) > abs(d0) else "shrinks"
        values["tbx_verdict"] = (
            f"judged by S alone a softer joint B {'looks better' if s1 < s0 else 'looks worse'} "
            f"(it {s_word} S), while the static deflection {d_word}"
        )
    return values


def damping_inertia_com_values(trends_s: pd.DataFrame) -> dict:
    """Sections 4.1.4-4.1.6: the dampings that lower S, the largest inertia effect, the CoMs."""
    named = set(thesis_ch4.thesis_trend_statements().index)
    damp = trends_s[trends_s["group"] == "damping"]
    lower = list(damp.index[damp["sign"] < 0])
    inertia = trends_s[trends_s["group"] == "inertia"]
    com = trends_s[trends_s["group"] == "centre_of_mass"]
    largest_inertia = _idxmax(inertia["range_pct"])
    return {
        "damping_lower_s": comma_list(lower),
        "damping_unnamed": comma_list([n for n in lower if n not in named]),
        "inertia_max_range_pct": _number(inertia["range_pct"].max()),
        "inertia_max_range_name": largest_inertia,
        "com_largest": _idxmax(com["range"]),
        "com3_s_low_mm": _number(com.loc["CoM3", "low"]),
        "com3_s_high_mm": _number(com.loc["CoM3", "high"]),
        "com4_sign": _integer(com.loc["CoM4", "sign"]),
        "com1_sign": _integer(com.loc["CoM1", "sign"]),
        "com4_trend": sign_word(com.loc["CoM4", "sign"], "raises", "lowers", "does not change"),
        "com1_trend": sign_word(com.loc["CoM1", "sign"], "raises", "lowers", "does not change"),
    }


#: A trend's sign in a table cell: "rises", "falls", "flat".
_sign_cell = partial(sign_word, flat="flat")

#: A table of the chapter as book/chapters/ch4_design_studies_tables.yaml declares it (the notebook shows a
#: frame that needs no words added with it directly).
table = partial(declared_table, "ch4_design_studies", formats={"thesis_style": thesis_style, "sign": _sign_cell})


def trend_values(comparison: pd.DataFrame) -> dict:
    """How many of section 4.1's statements the model agrees with (:func:`thesis_ch4.trend_comparison`)."""
    agrees = comparison["agrees"]
    return {
        "trend_agreements": int((agrees == 1).sum()),
        "trend_statements": int(len(comparison)),
        "trend_disagreements": comma_list(comparison.index[agrees == 0]),
    }


def trend_table(comparison: pd.DataFrame):
    """Section 4.1's statements on the trends beside the model's (tab-ch4-trends)."""
    frame = comparison.reset_index()
    frame["verdict"] = [("agrees" if a == 1 else "differs") if finite(a) else "not defined" for a in frame["agrees"]]
    return table("tab-ch4-trends", frame)


# --------------------------------------------------------------------------------------
# 4.2, 4.2.1
# --------------------------------------------------------------------------------------


def force_cases(design: Design) -> dict:
    """Section 4.2.1: the design's force magnitude in z and in x, configuration 1."""
    magnitude = design.force_magnitude_n
    return {
        "force in z": {"design": design, "configuration": 1, "force_n": (0.0, 0.0, -magnitude)},
        "force in x": {"design": design, "configuration": 1, "force_n": (-magnitude, 0.0, 0.0)},
    }


def force_direction_values(frame: pd.DataFrame) -> dict:
    """Largest amplitudes after the release (t > 5.01 s) and the held deflections (4.5-5 s)."""

    def largest(part):
        return part.groupby(["case", "component"])["displacement_mm"].apply(lambda u: float(np.abs(u).max()))

    amp = largest(frame[frame["time_s"] > 5.01])
    held = largest(frame[frame["time_s"].between(4.5, 5.0)])
    values = {
        "amp_fz_z_mm": amp[("force in z", "z")],
        "amp_fx_z_mm": amp[("force in x", "z")],
        "amp_fz_x_mm": amp[("force in z", "x")],
        "amp_fx_x_mm": amp[("force in x", "x")],
        "static_fx_x_mm": held[("force in x", "x")],
        "static_fz_z_mm": held[("force in z", "z")],
    }
    z_wins = values["amp_fz_z_mm"] > values["amp_fx_z_mm"] and values["amp_fz_x_mm"] > values["amp_fx_x_mm"]
    values["force_direction_verdict"] = (
        "as the thesis says, the force in z gives the larger vibrations in both directions"
        if z_wins
        else "unlike the thesis, the force in z does not give the larger vibrations in both directions"
    )
    return values


# --------------------------------------------------------------------------------------
# 4.3
# --------------------------------------------------------------------------------------


def practical_ranges_table():
    """Section 4.3's practical ranges (data/design_variables.csv) of the study variables."""
    variables = sweeps.study_variables()
    frame = variables[np.isfinite(variables["practical_min"].astype(float))].reset_index()
    frame["group_words"] = frame["group"].str.replace("_", " ")  # centre_of_mass -> centre of mass
    frame["unit_words"] = frame["unit"].replace({"1": "fraction of the length"}).str.replace("*", "·")
    frame["freedom"] = np.where(frame["practical_max"] > frame["practical_min"], "may change", "kept")
    return table("tab-ch4-practical-ranges", frame)


# --------------------------------------------------------------------------------------
# 4.4
# --------------------------------------------------------------------------------------


def subset_values(subsets: pd.DataFrame) -> dict:
    """Section 4.4: the subsets of the choices closest to Table 4.14."""
    full = subsets.loc[subsets["n_choices"] == subsets["n_choices"].max(), "rms_difference"]
    top = subsets.head(5)["change_pct"]
    return {
        "subset_all_rms": _number(full.iloc[0]),
        "subset_best": subsets["choices"].iloc[0] if finite(subsets["rms_difference"].iloc[0]) else None,
        "subset_best_rms": _number(subsets["rms_difference"].iloc[0]),
        "subset_best_change_pct": _number(subsets["change_pct"].iloc[0]),
        "subset_top5_min_pct": _number(top.min(skipna=False)),
        "subset_top5_max_pct": _number(top.max(skipna=False)),
    }


def subsets_table(subsets: pd.DataFrame, rows: int = 8):
    """The subsets of the choices closest to Table 4.14 (tab-ch4-subsets)."""
    return table("tab-ch4-subsets", subsets.head(rows), rows=rows)


# --------------------------------------------------------------------------------------
# The optimisation
# --------------------------------------------------------------------------------------


def _constraints_text(result) -> str:
    """The active constraints of an optimisation, "; "-separated (their names hold commas)."""
    return "; ".join(result.active_constraints()) or "none"


def optimisation_values(variants: dict, design: Design, configurations, combined_no_mass: pd.DataFrame) -> dict:
    """The optimum and its variants
    (:func:`~microscope_support.studies.optimisation.optimisation_variants`), the research goal
    of section 1.4; a variant that was not run reads "not run"."""
    opt = variants["opt"]
    goal = thesis_ch4.goal_reached(opt.change_pct)
    interior = opt.variables.index[opt.variables["active"] == ""]
    worthwhile = opt.variables.index[opt.variables["revert_change_s"] > 0.01]
    values = {
        "opt_mean_s": _number(opt.mean_settling_time_s),
        "opt_change_pct": _number(opt.change_pct),
        "opt_goal_reached": {True: "yes", False: "no", None: None}[goal],
        "opt_goal_verdict": {
            True: f"reaches the goal of −{thesis_ch4.research_goal_pct():.0f} %",
            False: f"falls short of the goal of −{thesis_ch4.research_goal_pct():.0f} %",
            None: "has no defined change to compare with the goal",
        }[goal],
        "opt_active_bounds": comma_list(opt.active_bounds()),
        "opt_interior": comma_list(interior),
        "opt_worthwhile": comma_list(worthwhile),
        "opt_active_constraints": _constraints_text(opt),
        **_relaxed_values(opt),
        "opt_start_spread_s": _number(
            opt.starts["mean_settling_time_s"].max() - opt.starts["mean_settling_time_s"].min()
        ),
        "opt_vs_combined_s": _number(opt.mean_settling_time_s - combined_no_mass["settling_time_s"].mean()),
    }
    values.update(_variant_values(variants))
    for m, change in optimisation.microscope_mass_changes_pct(design, opt.design, configurations).items():
        values[f"opt_at_{int(m)}kg_change_pct"] = _number(change)
    return values


def _relaxed_values(opt) -> dict:
    """What moves the optimum: the bound whose 10 % relaxation gains most while the point
    stays feasible, and whether the optimum is a corner of the box (every variable worth
    more than 0.01 s on a bound, no constraint active)."""
    table = opt.variables
    feasible = table[(table["relaxed_feasible"] == True) & table["relaxed_change_s"].notna()]  # noqa: E712
    worthwhile = table[table["revert_change_s"] > 0.01]
    corner = bool((worthwhile["active"] != "").all()) and not opt.active_constraints()
    if feasible.empty:
        best, gain = NOT_DEFINED, None
    else:
        name = feasible["relaxed_change_s"].idxmin()
        best, gain = f"{name} ({table.loc[name, 'active']} bound)", _number(feasible.loc[name, "relaxed_change_s"])
    return {
        "opt_relax_best": best,
        "opt_relax_best_s": gain,
        "opt_corner_short": "is a corner of the box, so its bounds set it" if corner else "is not a corner of the box",
        "opt_corner": (
            "a corner of the box: every variable that matters sits on a bound and no constraint is active, "
            "so the bounds, not the physics, set the optimum"
            if corner
            else "not a corner of the box: a variable that matters lies inside its range or a constraint is active"
        ),
    }


def _variant_values(variants: dict) -> dict:
    values = _not_computed("variants")
    values["variants_note"] = (
        "" if len(variants) > 1 else "(The variants were not run in this build: parameter optimisation_variants.)"
    )
    if "robust" in variants:
        values["robust_change_pct"] = _number(variants["robust"].change_pct)
    if "soft" in variants:
        soft = variants["soft"]
        values.update(soft_change_pct=_number(soft.change_pct), soft_active_constraints=_constraints_text(soft))
    if "mass" in variants:
        mass = variants["mass"]
        values.update(
            mass_change_pct=_number(mass.change_pct),
            mass_opt_total_kg=sweeps.total_mass_kg(mass.design),
            mass_opt_m3_kg=float(mass.design["M3"]),
            mass_opt_m4_kg=float(mass.design["M4"]),
        )
    return values


def optimisation_not_run() -> dict:
    """The optimisation's values when ``run_optimisation`` is off."""
    values = _not_computed("optimisation") | _not_computed("variants")
    values["variants_note"] = "(The optimisation was not run in this build: parameter run_optimisation.)"
    values["opt_goal_verdict"] = "was not computed in this build (parameter run_optimisation)"
    return values


def _not_computed(part: str, text: str = NOT_RUN) -> dict:
    """The values of the names :data:`GLUED` declares in ``part`` where that part was not
    computed: None for a number (glued as "not defined"), ``text`` for a text."""
    return {entry.name: text if entry.kind == "text" else None for entry in GLUED if entry.part == part}


_AT_BOUND = {"lower": "lower", "upper": "upper", "": "inside"}


def optimum_table(opt=None):
    """The optimum's variables, bounds and worth (tab-ch4-optimum)."""
    if opt is None:
        return table("tab-ch4-optimum", placeholder=_SWITCHED_OFF)
    frame = opt.variables.reset_index().rename(columns={"index": "name"})
    frame["at_bound"] = frame["active"].map(_AT_BOUND)
    frame["relaxed_ok"] = frame["relaxed_feasible"].map({True: "yes", False: "no"})
    return table("tab-ch4-optimum", frame)


def constraints_table(opt=None):
    """The optimum's constraints (tab-ch4-optimum-constraints)."""
    if opt is None:
        return table("tab-ch4-optimum-constraints", placeholder=_SWITCHED_OFF)
    frame = opt.constraints.reset_index()
    frame["kind_words"] = frame["kind"].map({"<=": "at most", "==": "equal"})
    frame["changeable"] = np.where(frame["can_change"], "can change it", "cannot change it")
    frame["state"] = np.where(frame["active"], "active", np.where(frame["can_change"], "inactive", "fixed"))
    return table("tab-ch4-optimum-constraints", frame)


def variants_table(results: dict | None = None):
    """The optimisation variants (tab-ch4-optimisation-variants)."""
    if results is None:
        return table("tab-ch4-optimisation-variants", placeholder=_SWITCHED_OFF)
    labels = {
        "opt": "practical ranges (microscope 10 kg)",
        "robust": "the same, averaged over 9 and 12 kg",
        "soft": "B and C stiffnesses may also fall (chapter 4 range)",
        "mass": "Arm and Yoke masses free on Table 4.7's grid",
    }
    frame = pd.DataFrame(
        [
            {"variant": labels[k], "change_pct": results[k].change_pct, "constraints": _constraints_text(results[k])}
            if k in results
            else {"variant": labels[k], "change_pct": None, "constraints": NOT_RUN}
            for k in labels
        ]
    )
    return table("tab-ch4-optimisation-variants", frame)


#: The placeholder of a table a parameter of this build switched off.
_SWITCHED_OFF = (NOT_RUN, " (Not run: switched off by a parameter of this build.)")


# --------------------------------------------------------------------------------------
# The Sobol analysis
# --------------------------------------------------------------------------------------


def run_sensitivity(n_samples: int, seed: int, design: Design, n_jobs: int = 1, **options):
    """The Sobol analysis of the chapter (:func:`sensitivity.model_sensitivity`, by default S
    in configuration 4; ``options`` passed on) and None; or None and the reason where it is not
    defined (a sampled design with a measure that is not defined)."""
    from microscope_support.studies import sensitivity

    options = {"objective_configuration": 4, **options}
    try:
        return sensitivity.model_sensitivity(n_samples, seed=seed, design=design, n_jobs=n_jobs, **options), None
    except ValueError as error:
        if "not finite" not in str(error):
            raise
        return None, (
            f"not defined for this design: {error} (a sampled design without an underdamped mode "
            "has no settling time of eq. 1.4.1)"
        )


def sobol_values(
    ts_table: pd.DataFrame | None,
    s_table: pd.DataFrame | None,
    sobol: dict | None,
    note: str | None = None,
    run: bool = True,
) -> dict:
    """The Sobol rankings in numbers and words; "not run"/"not defined" where there are none."""
    if ts_table is None:
        values = _not_computed("sobol", NOT_RUN if not run else "not defined")
        values["sobol_note"] = (
            "The analysis was switched off for this build (parameter run_sensitivity)."
            if not run
            else f"The analysis is {note}."
        )
        return values
    from microscope_support.studies.sensitivity import ranks_resolved

    first_s = s_table.index[0]
    interaction = _idxmax(ts_table["interaction"])
    return {
        "sobol_designs": sobol["n_designs"],
        "sobol_note": "",
        "sobol_top_ts": comma_list(ts_table.index[:3]),
        "sobol_top_s": comma_list(s_table.index[:3]),
        "sobol_first_ts": ts_table.index[0],
        "sobol_first_s": first_s,
        "arm_length_first_globally": "yes" if first_s == "L3" else "no",
        "arm_length_verdict": (
            "the Arm length leads here too"
            if first_s == "L3"
            else f"here the Arm length comes {_ordinal(list(s_table.index).index('L3') + 1)}"
        ),
        "sobol_first_ts_st": _number(ts_table["ST"].iloc[0]),
        "sobol_first_s_st": _number(s_table["ST"].iloc[0]),
        "sobol_resolved_ts": ranks_resolved(sobol["mean_settling_time_s"]),
        "sobol_resolved_s": ranks_resolved(sobol["objective_s_mm"]),
        "sobol_top10_sum_st": _number(ts_table.head(10)["ST"].sum()),
        "sobol_sum_s1_ts": _number(ts_table["S1"].sum()),
        "sobol_interaction_name": interaction,
        "sobol_interaction_value": _number(ts_table.loc[interaction, "interaction"]) if interaction else None,
        "oat_rank_of_sobol_first_ts": _integer(ts_table["oat_rank"].iloc[0]),
        "oat_first_ts": _idxmin(ts_table["oat_rank"]),
    }


def _plus_minus(value, half_width) -> str:
    """ "0.34 ± 0.05" kept on one line (no-break spaces)."""
    return f"{format_value(value, '.2f')}\u00a0±\u00a0{format_value(half_width, '.2f')}"


def _ordinal(n: int) -> str:
    if n in (1, 2, 3):
        return {1: "first", 2: "second", 3: "third"}[n]
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def sobol_table(
    ranked: pd.DataFrame | None,
    indices: pd.DataFrame | None,
    measure_words: str,
    name: str,
    oat_measure: str,
    rows: int = 15,
    run: bool = True,
):
    """The Sobol ranking beside the one-at-a-time ranking (``ranked``: compare_with_one_at_a_time;
    ``indices``: the ranked indices with ``separated_from_next``)."""
    oat_unit = "mm" if oat_measure == "objective_s_mm" else "s"
    fields = dict(measure_words=measure_words, rows=rows, oat_measure=oat_measure, oat_unit=oat_unit)
    if ranked is None:
        placeholder = _SWITCHED_OFF if not run else ("not defined", " (Not defined for this design.)")
        return table(name, placeholder=placeholder, **fields)
    frame = ranked.head(rows).reset_index().rename(columns={"index": "variable"})
    frame["group_words"] = frame["group"].str.replace("_", " ")  # centre_of_mass -> centre of mass
    frame["s1_text"] = [_plus_minus(a, b) for a, b in zip(frame["S1"], frame["S1_conf"])]
    frame["st_text"] = [_plus_minus(a, b) for a, b in zip(frame["ST"], frame["ST_conf"])]
    separated = indices["separated_from_next"].reindex(frame["variable"]).to_numpy()
    frame["separated"] = np.where(separated, "clear of it", "overlaps")
    frame["oat_rank"] = frame["oat_rank"].astype(int)
    return table(name, frame, **fields)


#: The two Sobol tables: the measure (key of the analysis), its words, the table, the
#: one-at-a-time measure.
_SOBOL_TABLES = (
    ("mean_settling_time_s", "Mean settling time over the configurations", "tab-ch4-sobol-settling", "settling_time_s"),
    ("objective_s_mm", "S in configuration 4", "tab-ch4-sobol-s", "objective_s_mm"),
)


def sobol_tables(ts_table, s_table, sobol: dict | None, run: bool = True) -> tuple:
    """The two Sobol tables (tab-ch4-sobol-settling, tab-ch4-sobol-s)."""
    return tuple(
        sobol_table(ranked, sobol and sobol[key], words, name, oat_measure, run=run)
        for ranked, (key, words, name, oat_measure) in zip((ts_table, s_table), _SOBOL_TABLES)
    )


def practical_sobol(n_samples: int, seed: int, design: Design, n_jobs: int = 1, study: dict | None = None):
    """The Sobol analysis of the mean settling time over section 4.3's practical ranges
    (:func:`sensitivity.model_sensitivity` with ``ranges="practical"``) beside the ranks over
    the chapter 4 ranges (``study``: :func:`run_sensitivity`'s result); None where not run."""
    if study is None:
        return None
    out, _ = run_sensitivity(n_samples, seed, design, n_jobs, objective_configuration=None, ranges="practical")
    if out is None:
        return None
    practical = out["mean_settling_time_s"]
    wide = study["mean_settling_time_s"]
    problem = out["problem"]
    bounds = dict(zip(problem["names"], problem["bounds"]))
    frame = practical.reset_index().rename(columns={"index": "variable"})
    frame["range_text"] = [f"{thesis_style(bounds[n][0])} to {thesis_style(bounds[n][1])}" for n in practical.index]
    frame["st_text"] = [_plus_minus(a, b) for a, b in zip(frame["ST"], frame["ST_conf"])]
    frame["study_rank"] = wide["rank"].reindex(practical.index).to_numpy()
    frame["study_st"] = wide["ST"].reindex(practical.index).to_numpy()
    return {"table": frame, "n_designs": out["n_designs"]}


def practical_sobol_values(result: dict | None) -> dict:
    """What changes in the ranking when only the practical ranges vary."""
    if result is None:
        return _not_computed("sobol_practical")
    frame = result["table"]
    return {
        "sobol_practical_top": comma_list(frame["variable"][:3]),
        "sobol_practical_first": frame["variable"].iloc[0],
        "sobol_practical_designs": int(result["n_designs"]),
    }


def practical_sobol_table(result: dict | None):
    """The Sobol ranking over the practical ranges beside the chapter 4 ranking
    (tab-ch4-sobol-practical)."""
    if result is None:
        return table("tab-ch4-sobol-practical", placeholder=(NOT_RUN, " (Not run in this build.)"))
    return table("tab-ch4-sobol-practical", result["table"])


def errata_values() -> dict:
    """The recomputations behind the chapter 4 errata (book/errata.md)."""
    values = thesis_ch4.errata_values()
    return {
        "erratum_eq441_printed_times_pct": values["eq441_printed_times_pct"],
        "erratum_eq441_unrounded_pct": values["eq441_unrounded_pct"],
    }


# ---------------------------------------------------------------------------- results at a glance
#: The chapter's rows of "Results at a glance" (book/results.md; :mod:`microscope_support.book.glance`).
#: One row for the thesis's headline -17.5 % (issue 17): the book's value is what the
#: recommendations of sections 4.1-4.3 give within their own limits.
GLANCE: tuple[Row, ...] = (
    single_row("mmic12", "f1_mmic12_hz", "first_frequency_mmic_12kg_config4_hz", ".2f", "relative", 2.5, "+.1f"),
    single_row(
        "t414-change", "combined_change_pct", "improved_settling_time_change_pct", ".1f", "absolute", 3.0, "+.1f"
    ),
    Row("optimisation", (Quantity(("opt_change_pct",), (), ".1f", "absolute"),), beyond=True),
    Row("sobol", (Quantity(("sobol_first_ts",), kind="text"),), beyond=True),
)
GLUED += glance_declarations(GLANCE)
