"""Thesis chapter 2 (the simulated model and the initial system): each table beside the model's.

The only home of what chapter 2 of the thesis prints about its model and the model's answer:

- Table 2.1 (the six configurations, ``data/configurations.csv``) with the model's angles;
- Table 2.2 (the design variables, ``data/design_variables.csv``) with the notes on how the
  model reads each, and the two readings of what Table 2.2 leaves open
  (``data/model_readings.csv``);
- section 2.2: the first mode, static deflection and objective S of configurations 1 and 4
  (:func:`headline`), the twelve-mode listing of configuration 1 beside the model's modes
  in both readings (:func:`mode_listing`), overdamped modes listed as such;
- Table 4.12 (first mode of the six configurations; its one home in the book is chapter 2)
  and the mean 2 % settling time of section 3.1.2 (:func:`table_4_12`);
- the fit of the updated reading (:func:`updated_reading_fit`) and the recomputations
  behind chapter 2's errata (:func:`errata`).

Every function returns display-ready data (the thesis value beside the model's, with the
difference; numbers, not text); :mod:`microscope_support.book.chapters.ch2_model` formats
them. A value that a design does not define (an Adams mode with no counterpart, a settling
time of a mode that never settles) is NaN, which the book shows as "not defined".
"""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support.design import READINGS, Design, load_design, reading_table, variables
from microscope_support.dynamics.performance import mean_settling_time_s
from microscope_support.model.loads import literal_bracket
from microscope_support.model.matrices import check_configurations, configuration_angles
from microscope_support.thesis import comparison
from microscope_support.thesis.ch4 import initial_performance
from microscope_support.thesis.model_updating import (
    fit_updated_reading,
    listing_comparison,
    unpaired_model_modes,
)

__all__ = [
    "READINGS",
    "table_2_1",
    "thesis_static_deflections_mm",
    "table_2_2",
    "reading_parameters",
    "headline",
    "headline_values",
    "mode_listing",
    "listing_values",
    "listing_remark",
    "table_4_12",
    "table_4_12_values",
    "updated_reading_fit",
    "errata",
]


# ------------------------------------------------------------------ Tables 2.1 and 2.2
def table_2_1() -> pd.DataFrame:
    """Table 2.1: the six configurations, with the angles the model uses.

    Columns: configuration, name, axis1_2_deg, axis3_deg (as printed), model_axis1_2_deg,
    model_axis3_deg (the angles of :func:`~microscope_support.model.matrices.configuration_angles`:
    Table 2.2's initial axis1 = axis2 = -pi/2 is configuration 1, so the model's axes 1 and
    2 are the negatives of Table 2.1's).
    """
    table = data_files.configurations_table()
    rows = []
    for row in table.itertuples():
        c = check_configurations(int(row.number))[0]
        angles = configuration_angles(c)
        rows.append(
            {
                "configuration": c,
                "name": row.name,
                "axis1_2_deg": float(row.axis1_2_deg),
                "axis3_deg": float(row.axis3_deg),
                "model_axis1_2_deg": math.degrees(angles["axis1"]),
                "model_axis3_deg": math.degrees(angles["axis3"]),
            }
        )
    return pd.DataFrame(rows)


#: Units of data/design_variables.csv in words.
_UNITS = {
    "N*m/rad": "N m/rad",
    "N*m*s/rad": "N m s/rad",
    "kg*m^2": "kg m²",
    "kg": "kg",
    "m": "m",
    "N": "N",
    "rad": "rad",
    "1": "fraction of the link",
}

#: Rewrites of the data's notes for the page (the data's notes are written for maintainers).
_NOTE_REWRITES = (
    (re.compile(r"^tied_to=(\S+)$"), r"equal to \1"),
    (re.compile(r"^read as N\*m\*s/rad, see book/model-readings\.md$"), "read as N m s/rad ({ref}`model-readings`)"),
    (re.compile(r"^configuration variable$"), "set by the configuration (Table 2.1)"),
    (
        re.compile(r"^stored as a fraction of the link length measured from the link's proximal joint \(reading\)$"),
        "stored as a fraction of the link length, measured from the link's proximal joint",
    ),
    (re.compile(r"-pi/2"), "−π/2"),
    (re.compile(r"\*"), " "),
)
#: Parts of the notes that are about chapter 4's ranges or the data's bookkeeping, not the value.
_NOTE_DROPPED = re.compile(
    r"^section 4\.3|practical range|practical_max|study range|^Table 4\.2 hypothesis: axis variables"
    r"|element left empty|^not studied separately"
)


def _reading_note(note) -> str:
    """The parts of a design variable's note that say how the model reads its value."""
    parts = [p.strip() for p in str(note if isinstance(note, str) else "").split(";")]
    kept = []
    for part in parts:
        if not part or _NOTE_DROPPED.search(part):
            continue
        for pattern, replacement in _NOTE_REWRITES:
            part = pattern.sub(replacement, part)
        kept.append(part)
    return "; ".join(kept)


def _thesis_source(source) -> str:
    """Where the value comes from (the parts of the data's source that are not chapter 4's ranges)."""
    kept = []
    for part in (p.strip() for p in str(source).split(";")):
        where, _, why = part.partition(" (")
        if why and "range" in why and "value" not in why:
            continue
        if where and where not in kept:
            kept.append(where)
    return "; ".join(kept)


def _what(row) -> str:
    """A design variable in a few words: "stiffness, joint O about x", "mass of the Arm", ..."""
    axis = row.name[-1] if row.name[-1] in "xyz" else ""
    element = row.element if isinstance(row.element, str) else ""
    if row.group in ("stiffness", "damping"):
        return f"{row.group}, joint {element} about {axis}"
    if row.group in ("mass", "length"):
        return f"{row.group} of the {element}" if element != "Microscope" else f"{row.group} of the microscope"
    if row.group == "inertia":
        body = "the microscope" if element == "Microscope" else f"the {element}"
        return f"inertia of {body}" + (f" about {row.name[-1]}" if row.name[-2:] in ("xx", "yy", "zz") else "")
    if row.group == "force":
        return f"force at the microscope along {axis}"
    if row.group == "angle":
        return f"axis {row.name[-1]} angle"
    if row.group == "centre_of_mass":
        return f"centre of mass of the {element}, along the link"
    return str(row.description)


def table_2_2() -> pd.DataFrame:
    """Table 2.2: every design variable of the model with its initial value (SI).

    The 59 variables of Table 2.2 and the Support's inclination of section 4.1.1, from
    ``data/design_variables.csv``. Columns: name, value (the model's, SI), unit (in words),
    description, what (the description in a few words), group, source (where the thesis
    gives the value), note (how the model reads it; empty where it is taken as printed).
    """
    table = data_files.design_variables_table()
    return pd.DataFrame(
        {
            "name": table["name"],
            "value": table["value"].astype(float),
            "unit": [_UNITS.get(u, u) for u in table["unit"]],
            "description": table["description"],
            "what": [_what(row) for row in table.itertuples()],
            "group": table["group"],
            "source": [_thesis_source(s) for s in table["source"]],
            "note": [_reading_note(n) for n in table["note"]],
        }
    )


def reading_parameters() -> pd.DataFrame:
    """What Table 2.2 leaves open and the two readings' values (``data/model_readings.csv``).

    One row per parameter. Columns: name, description, unit (in words), literal, updated
    (values, SI), updated_status ("thesis" or "fitted"), note (of the updated reading).
    """
    table = reading_table()
    described = variables()["description"]
    literal = load_design("literal")
    rows = []
    for name in dict.fromkeys(table["name"]):
        updated = table[(table["name"] == name) & (table["reading"] == "updated")]
        unit = table.loc[table["name"] == name, "unit"].iloc[0]
        rows.append(
            {
                "name": name,
                "description": described.get(name, ""),
                "unit": _UNITS.get(unit, unit),
                "literal": float(literal[name]),
                "updated": float(updated["value"].iloc[0]) if len(updated) else float(literal[name]),
                "updated_status": updated["status"].iloc[0] if len(updated) else "thesis",
                "note": str(updated["note"].iloc[0]) if len(updated) else "",
            }
        )
    frame = pd.DataFrame(rows)
    frame["unit"] = frame["unit"].replace({"fraction of the link": "–"})
    return frame


# ------------------------------------------------------------------ section 2.2
def thesis_static_deflections_mm() -> dict:
    """The static displacement of the microscope [mm] the thesis gives, by configuration
    (section 2.2: 1.02 mm in configuration 1, 1.22 mm in configuration 4)."""
    return {1: data_files.scalar("static_deflection_config1_mm"), 4: data_files.scalar("static_deflection_config4_mm")}


def headline(design: Design, configurations=(1, 4)) -> pd.DataFrame:
    """The initial design beside the thesis for configurations 1 and 4 (section 2.2,
    Table 4.12): :func:`~microscope_support.thesis.comparison.headline_table`, with
    ``decimals``, the thesis's precision of each quantity (as printed).

    Parameters
    ----------
    design : Design
        The design (the thesis's, in a reading).
    configurations : sequence of int
        Configurations of Table 2.1 (default 1 and 4).
    """
    frame = comparison.headline_table(design, check_configurations(configurations))
    decimals = {"f1": 2, "zeta1": 1, "ts": 2, "static": 2, "s": 2}
    frame["decimals"] = [decimals[key.rsplit("_", 1)[0]] for key in frame["key"]]
    return frame


def headline_values(frame: pd.DataFrame) -> dict:
    """Glue values of :func:`headline`: ``<key>_model``, ``<key>_thesis``, ``<key>_diff``.

    Parameters
    ----------
    frame : pandas.DataFrame
        A table of :func:`headline`.
    """
    values = {}
    for row in frame.itertuples():
        values[f"{row.key}_model"] = float(row.model)
        values[f"{row.key}_thesis"] = float(row.thesis)
        values[f"{row.key}_diff"] = float(row.difference)
    return values


def mode_listing(designs: dict) -> pd.DataFrame:
    """The twelve modes Adams lists for configuration 1 (section 2.2) beside the model's modes
    in each reading (``designs``: reading -> Design), paired by nearest eigenvalue.

    One row per Adams mode (``mode`` = Adams's number, listed by damped frequency), then one
    row per model mode that no Adams mode is paired with (an overdamped mode of a what-if
    design; ``mode`` NaN). Columns: mode, adams_frequency_hz, adams_damping_pct and, per
    reading ``r``: ``r_frequency_hz``, ``r_difference_pct``, ``r_damping_pct``,
    ``r_damping_difference_pp``, ``r_kind`` ("underdamped", "overdamped", or "no
    counterpart" where the model has none).

    Parameters
    ----------
    designs : dict
        Reading -> Design.
    """
    frames = {reading: listing_comparison(design) for reading, design in designs.items()}
    first = next(iter(frames.values()))
    out = first[["mode", "adams_frequency_hz", "adams_damping_pct"]].astype(float).copy()
    for reading, table in frames.items():
        out[f"{reading}_frequency_hz"] = table["model_frequency_hz"].to_numpy()
        out[f"{reading}_difference_pct"] = table["frequency_difference_pct"].to_numpy()
        out[f"{reading}_damping_pct"] = table["model_damping_pct"].to_numpy()
        out[f"{reading}_damping_difference_pp"] = table["damping_difference_pp"].to_numpy()
        out[f"{reading}_kind"] = np.where(table["model_frequency_hz"].notna(), "underdamped", "no counterpart")
    extra = []
    for reading, design in designs.items():
        for row in unpaired_model_modes(design).itertuples():
            entry = {
                "mode": math.nan,
                "adams_frequency_hz": math.nan,
                "adams_damping_pct": math.nan,
                "model_mode": int(row.model_mode),
            }
            for other in designs:
                entry.update(
                    {
                        f"{other}_frequency_hz": math.nan,
                        f"{other}_difference_pct": math.nan,
                        f"{other}_damping_pct": math.nan,
                        f"{other}_damping_difference_pp": math.nan,
                        f"{other}_kind": "",
                    }
                )
            entry.update(
                {
                    f"{reading}_frequency_hz": row.model_frequency_hz,
                    f"{reading}_damping_pct": row.model_damping_pct,
                    f"{reading}_kind": "overdamped" if row.overdamped else "underdamped",
                }
            )
            extra.append(entry)
    if extra:
        out = pd.concat([out, pd.DataFrame(extra).drop(columns="model_mode")], ignore_index=True)
    return out


def listing_values(listing: pd.DataFrame, reading: str) -> dict:
    """Glue values of one reading of :func:`mode_listing` (``listing_*_<reading>``): the
    largest frequency difference of Adams's modes 1-3 [%], how many of the 12 are within 1 %
    in frequency and within 0.5 pp in damping, the largest difference [%] and its mode.
    Only the modes with a counterpart are compared; NaN where none has one.

    Parameters
    ----------
    listing : pandas.DataFrame
        A table of :func:`mode_listing`.
    reading : str
        The reading whose values are glued.
    """
    adams = listing[listing["mode"].notna()]
    diff = adams[f"{reading}_difference_pct"].abs()
    first3 = diff[adams["mode"] <= 3]
    worst = diff.idxmax() if diff.notna().any() else None
    return {
        f"listing_first3_max_pct_{reading}": float(first3.max()) if first3.notna().any() else math.nan,
        f"listing_within_1pct_{reading}": int((diff <= 1).sum()),
        f"listing_damping_within_half_pp_{reading}": int(
            (adams[f"{reading}_damping_difference_pp"].abs() <= 0.5).sum()
        ),
        f"listing_max_pct_{reading}": float(diff.max()) if worst is not None else math.nan,
        f"listing_worst_mode_{reading}": int(adams.loc[worst, "mode"]) if worst is not None else None,
    }


def _count_word(n: int) -> str:
    return ("no", "one", "two", "three", "four", "five", "six")[n] if n < 7 else str(n)


def listing_remark(listing: pd.DataFrame, readings=READINGS) -> str:
    """One sentence on the modes the listing cannot pair: which model modes are overdamped
    and which Adams modes have no counterpart, per reading (or that every mode pairs).

    Parameters
    ----------
    listing : pandas.DataFrame
        A table of :func:`mode_listing`.
    readings : sequence of str
        The readings described.
    """
    parts = []
    for reading in readings:
        over = listing[listing[f"{reading}_kind"] == "overdamped"]
        lone = listing[(listing[f"{reading}_kind"] == "no counterpart") & listing["mode"].notna()]
        if over.empty and lone.empty:
            continue
        text = f"in the {reading} reading"
        if not over.empty:
            described = ", ".join(
                f"{f:.3g} Hz with a damping ratio of {z / 100:.3g}"
                for f, z in zip(over[f"{reading}_frequency_hz"], over[f"{reading}_damping_pct"])
            )
            noun = "mode is" if len(over) == 1 else "modes are"
            text += f" {_count_word(len(over))} {noun} overdamped ({described})"
        if not lone.empty:
            numbers = ", ".join(str(int(m)) for m in lone["mode"])
            noun = "mode" if len(lone) == 1 else "modes"
            text += (
                " and" if not over.empty else ""
            ) + f" Adams's {noun} {numbers} {'has' if len(lone) == 1 else 'have'} no underdamped counterpart"
        parts.append(text)
    if not parts:
        return (
            "Every mode of the model is underdamped in both readings, as every mode Adams lists is, "
            "so each of Adams's twelve modes has its counterpart."
        )
    sentence = "; ".join(parts)
    return (
        sentence[0].upper() + sentence[1:] + ". The overdamped modes are listed as such below Adams's "
        "modes (an overdamped mode has no damped frequency to pair by), and only the modes that exist "
        "in both are compared."
    )


# ------------------------------------------------------------------ Table 4.12
def table_4_12(design: Design, other: Design | None = None) -> pd.DataFrame:
    """Table 4.12 beside the model: first natural frequency and damping ratio of the six
    configurations (eq. 1.4.1's first underdamped mode), with the axis angles of Table 2.1
    and, if ``other`` is given, the same for another design (the other reading).

    Columns: configuration, axis1_2_deg, axis3_deg, thesis_frequency_hz, model_frequency_hz,
    frequency_difference_pct, thesis_damping_pct, model_damping_pct, damping_difference_pp,
    thesis_settling_time_s (eq. 1.4.1 on the thesis's values), model_settling_time_s,
    settling_time_difference_pct [, other_frequency_hz, other_damping_pct].

    Parameters
    ----------
    design : Design
        The design.
    other : Design, optional
        Another design shown beside it (the other reading).
    """
    names = {
        "thesis_f1_hz": "thesis_frequency_hz",
        "f1_hz": "model_frequency_hz",
        "f1_difference_pct": "frequency_difference_pct",
        "thesis_zeta_pct": "thesis_damping_pct",
        "zeta_pct": "model_damping_pct",
        "zeta_difference_pp": "damping_difference_pp",
        "thesis_settling_time_s": "thesis_settling_time_s",
        "settling_time_s": "model_settling_time_s",
    }
    frame = initial_performance(design, objective=False)[list(names)].rename(columns=names)
    thesis = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    frame.insert(0, "axis1_2_deg", thesis.loc[frame.index, "axis1_2_deg"].to_numpy(float))
    frame.insert(1, "axis3_deg", thesis.loc[frame.index, "axis3_deg"].to_numpy(float))
    frame = frame.rename_axis("configuration").reset_index()
    frame["settling_time_difference_pct"] = (frame["model_settling_time_s"] / frame["thesis_settling_time_s"] - 1) * 100
    if other is not None:
        second = initial_performance(other, objective=False)
        frame["other_frequency_hz"] = second["f1_hz"].to_numpy()
        frame["other_damping_pct"] = second["zeta_pct"].to_numpy()
    return frame


def table_4_12_values(design: Design, frame: pd.DataFrame) -> dict:
    """Glue values of :func:`table_4_12`: the largest differences over the six configurations
    and the mean 2 % settling time, the model's and the thesis's (printed in section 3.1.2
    and recomputed with eq. 1.4.1 on Table 4.12).

    Parameters
    ----------
    design : Design
        The design of the table.
    frame : pandas.DataFrame
        A table of :func:`table_4_12`.
    """
    return {
        "t412_max_freq_pct": float(frame["frequency_difference_pct"].abs().max()),
        "t412_max_damp_pp": float(frame["damping_difference_pp"].abs().max()),
        "mean_ts_model": float(mean_settling_time_s(design)),
        "mean_ts_thesis_printed": data_files.scalar("model_settling_time_s"),
        "mean_ts_thesis_recomputed": comparison.thesis_mean_settling_time(),
    }


# ------------------------------------------------------------------ the updated reading, errata
def updated_reading_fit() -> dict:
    """The least-squares fit of the updated reading
    (:func:`~microscope_support.thesis.model_updating.fit_updated_reading`), as glue values:
    the microscope's offset below D [mm], its principal inertias [kg m^2] and the weighted
    squared residual before and after."""
    fit = fit_updated_reading()
    v = fit.values
    return {
        "fit_mic_offset_mm": v["mic_offset"] * 1e3,
        "fit_imic": v["Imic"],
        "fit_imic_x": v["Imic"] * v["mic_inertia_ratio_x"],
        "fit_imic_z": v["Imic"] * v["mic_inertia_ratio_z"],
        "fit_cost": fit.cost,
        "fit_initial_cost": fit.initial_cost,
    }


def errata() -> dict:
    """The thesis's own arithmetic of chapter 2, recomputed (book/errata.md, chapter 2):
    the force held by eq. 2.1.1 [N], eq. 2.1.2's printed window 3/4 t_end t_step and the
    window of the text's "from 5 till 20 seconds" in output steps, and section 4.1.1's
    Support length split into its horizontal and vertical parts [m]."""
    t_end, t_step = data_files.scalar("simulation_t_end_s"), data_files.scalar("simulation_t_step_s")
    design = load_design()
    l2, incline = float(design["L2"]), float(design["support_inclination"])
    return {
        "erratum_held_force_n": float(data_files.design_value("Fz") * literal_bracket()(4.5)),
        "erratum_window_printed": 0.75 * t_end * t_step,
        "erratum_window_steps": int(round(0.75 * t_end / t_step)),
        "erratum_support_horizontal_m": l2 * math.cos(incline),
        "erratum_support_vertical_m": l2 * math.sin(incline),
    }
