"""Design studies: one-at-a-time sweeps, redistributions, and the trends they show.

A study is a *parameter table* (one row per design, see :func:`parameter_table`)
evaluated by the batch engine :mod:`microscope_support.dynamics.engine`, with labels that
say what each row varies. Two kinds (thesis chapter 4):

- :func:`one_at_a_time`: each design variable varied alone over its study range, the
  other variables at the design's values (sections 4.1.1-4.1.6, 4.2);
- :func:`redistribution_study`: two quantities traded on a grid of offsets (Arm and
  Support horizontal lengths, Base and Support vertical lengths, Arm and Yoke masses,
  section 4.1.1 and 4.1.2); ``valid`` marks the cells that keep the design's total mass
  (eq. 2.1.3) and the position of point D in configuration 4 (eqs. 2.1.4 and 2.1.5).

Variables and ranges come from ``data/design_variables.csv``:

- the study variables (the 44 of Table 4.2, :func:`study_variables`); a variable tied to
  another (``TOz`` to ``TOx``, ``zOz`` to ``zOx``, ``1-Izz`` to ``1-Ixx``, ...) moves with
  it (:func:`with_ties`);
- levels: ``study_mode`` ``relative`` (-20 % .. +20 % of the design's value for
  stiffnesses, dampings, masses, lengths and inertias) or ``absolute`` (10 % .. 90 % of
  the link length for the centres of mass), five levels by default.

:func:`trend_table` summarises a one-at-a-time study per variable (range and sign of the
trend of a measure); :func:`oat_ranking` ranks the variables by it. The thesis's own
statements on the trends, and its tables of the redistributions, are compared in
:mod:`microscope_support.thesis.ch4` (this module does not read ``data/thesis``).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support import design as design_module
from microscope_support.design import Design, DesignError, load_design
from microscope_support.dynamics.engine import MEASURES, check_parameter_rows, design_from_row, evaluate_parameter_table
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.model.matrices import POINTS, check_configurations, stand_matrices

__all__ = [
    "STUDY_COLUMNS",
    "STUDY_GROUPS",
    "MASS_TOLERANCE_KG",
    "POSITION_TOLERANCE_M",
    "REACH_CONFIGURATION",
    "REDISTRIBUTIONS",
    "QUANTITIES",
    "FLAT_THRESHOLD_PCT",
    "tied_followers",
    "with_ties",
    "study_variables",
    "check_study_variable",
    "study_range",
    "study_levels",
    "parameter_table",
    "total_mass_kg",
    "microscope_reach_m",
    "keeps_mass_and_position",
    "one_at_a_time_table",
    "one_at_a_time",
    "support_horizontal_length_m",
    "support_vertical_length_m",
    "redistribution_quantity",
    "redistribution_changes",
    "redistribution_offsets",
    "redistribution_table",
    "redistribution_study",
    "redistribution_matrix",
    "configuration_mean",
    "trend_table",
    "oat_ranking",
    "displacement_responses",
    "case_summary",
]

#: Columns of a one-at-a-time study (:func:`one_at_a_time`).
STUDY_COLUMNS = ("variable", "level", "value", "relative_value", "configuration") + MEASURES + ("valid",)

#: Groups of Table 4.2, in the thesis's order (one column of Table 4.2 each).
STUDY_GROUPS = ("length", "mass", "stiffness", "damping", "inertia", "centre_of_mass")

#: Tolerances of the ``valid`` rule: total mass [kg] and position of point D [m].
MASS_TOLERANCE_KG = 1e-9
POSITION_TOLERANCE_M = 1e-9

#: The configuration in which eqs. 2.1.4 and 2.1.5 (horizontal and vertical reach) are
#: written: the straight configuration, where section 4.1.1 computes l_s,x = L2 cos(0.6032).
REACH_CONFIGURATION = 4

#: A variable whose measure spans less than this share of its mean over the levels [%]
#: counts as flat in :func:`trend_table` (sign 0).
FLAT_THRESHOLD_PCT = 1.0


# --------------------------------------------------------------------------------------
# Variables, ranges, ties
# --------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def _ties() -> dict[str, str]:
    return data_files.tied_variables()


def tied_followers(name: str) -> tuple[str, ...]:
    """Variables that Table 4.2 sets equal to ``name`` (``"TOx"`` -> ``("TOz",)``).

    Parameters
    ----------
    name : str
        A study variable of Table 4.2.
    """
    return tuple(follower for follower, leader in _ties().items() if leader == name)


@lru_cache(maxsize=1)
def _study_variable_frame() -> pd.DataFrame:
    table = design_module.variable_table()
    rows = table[table["study_mode"].isin(["relative", "absolute"]) & ~table.index.isin(list(_ties()))]
    out = rows[
        ["group", "element", "unit", "value", "study_mode", "study_min", "study_max", "practical_min", "practical_max"]
    ].copy()
    out["tied"] = [tied_followers(name) for name in out.index]
    order = {g: i for i, g in enumerate(STUDY_GROUPS)}
    out["_order"] = out["group"].map(order)
    out = out.sort_values("_order", kind="stable").drop(columns="_order")
    out.index.name = "name"
    return out


def study_variables(group: str | None = None) -> pd.DataFrame:
    """The design variables of the one-at-a-time studies (Table 4.2) with their ranges.

    Parameters
    ----------
    group : str, optional
        One of :data:`STUDY_GROUPS` to select one column of Table 4.2.

    Returns
    -------
    pandas.DataFrame
        Indexed by name; columns ``group, element, unit, value`` (initial, SI),
        ``study_mode`` (``relative``: study_min/max = 0.8/1.2 x value; ``absolute``:
        0.1..0.9 of the link length), ``study_min, study_max`` (for the initial design),
        ``practical_min, practical_max`` (section 4.3; NaN where the thesis gives none) and
        ``tied`` (the variables that move with it).
    """
    table = _study_variable_frame()
    if group is None:
        return table.copy()
    if group not in STUDY_GROUPS:
        close = difflib.get_close_matches(str(group), STUDY_GROUPS, n=2, cutoff=0.5)
        hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
        raise ValueError(f"group = {group!r} is not one of {STUDY_GROUPS}{hint}")
    return table[table["group"] == group].copy()


def check_study_variable(name: str) -> str:
    """``name`` if it is a study variable; else a ValueError saying why, with the closest
    study variables for a misspelt name (a tied follower names its leader).

    Parameters
    ----------
    name : str
        The name to check.
    """
    table = _study_variable_frame()
    if name in table.index:
        return name
    if name in _ties():
        raise ValueError(
            f"variable = {name!r} is tied to {_ties()[name]!r} (Table 4.2): vary "
            f"{_ties()[name]!r}, it moves {name!r} with it"
        )
    close = difflib.get_close_matches(str(name), list(table.index), n=3, cutoff=0.5)
    hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
    groups = ", ".join(STUDY_GROUPS)
    raise ValueError(
        f"variable = {name!r} is not one of the {len(table)} study variables of "
        f"Table 4.2{hint} (study_variables() lists them, by group: {groups})"
    )


def study_range(name: str, design: Design | None = None) -> tuple[float, float]:
    """(low, high) of a variable's study range for ``design``.

    A relative range (-20 % .. +20 %) is taken about the design's own value, so a
    design with overrides is studied about its own values; an absolute range (CoM,
    10 % .. 90 %) is the same for every design.

    Parameters
    ----------
    name : str
        A study variable of Table 4.2.
    design : Design, optional
        Centre of a relative range (default Table 2.2).
    """
    check_study_variable(name)
    row = _study_variable_frame().loc[name]
    if row["study_mode"] == "absolute":
        return float(row["study_min"]), float(row["study_max"])
    value = (design or load_design())[name]
    return value * row["study_min"] / row["value"], value * row["study_max"] / row["value"]


def study_levels(name: str, levels: int = 5, design: Design | None = None) -> np.ndarray:
    """``levels`` equally spaced values over the study range of ``name`` (SI units).

    Parameters
    ----------
    name : str
        A variable of :func:`study_variables`.
    levels : int
        Number of levels, 2..101 (the thesis uses 5; 9 for the Yoke length, section 4.1.1).
    design : Design, optional
        Centre of a relative range (default Table 2.2).
    """
    if isinstance(levels, bool) or not isinstance(levels, (int, np.integer)) or not 2 <= levels <= 101:
        raise ValueError(f"levels = {levels!r} must be an integer in 2..101")
    low, high = study_range(name, design)
    return np.linspace(low, high, int(levels))


def with_ties(changes: Mapping[str, float]) -> dict[str, float]:
    """``changes`` with every tied variable of Table 4.2 set equal to its leader.

    ``{"TOx": 3e5}`` -> ``{"TOx": 3e5, "TOz": 3e5}``. Giving a follower (``TOz``)
    without its leader raises ValueError: the ties are the thesis's hypotheses.

    Parameters
    ----------
    changes : mapping of str to float
        Design changes (name -> value, SI units).
    """
    out = dict(changes)
    for follower, leader in _ties().items():
        if follower in changes and leader not in changes:
            raise ValueError(f"{follower!r} is tied to {leader!r} (Table 4.2 hypotheses); change {leader!r} instead")
        if leader in changes:
            out[follower] = changes[leader]
    return out


def parameter_table(changes: Iterable[Mapping[str, float]], design: Design | None = None) -> pd.DataFrame:
    """A parameter table: the design with each set of ``changes`` applied (ties included).

    Parameters
    ----------
    changes : iterable of mappings
        One mapping (variable -> value, SI) per design; Table 4.2's ties are applied.
    design : Design, optional
        The base design (default :func:`~microscope_support.design.load_design`).

    Returns
    -------
    pandas.DataFrame
        One row per mapping, one column per design variable, for
        :func:`~microscope_support.dynamics.engine.evaluate_parameter_table`.
    """
    design = design or load_design()
    base = design.as_series()
    rows = []
    for change in changes:
        row = base.copy()
        for name, value in with_ties(change).items():
            if name not in row.index:
                design[name]  # raises the design's error, with close matches
            row[name] = value
        rows.append(row.to_numpy(dtype=float))
    return pd.DataFrame(np.array(rows).reshape(len(rows), len(base)), columns=base.index)


# --------------------------------------------------------------------------------------
# The constraints of section 2.1.6 (used for ``valid`` and by the optimiser)
# --------------------------------------------------------------------------------------


def total_mass_kg(values: Mapping[str, float]) -> float:
    """M1 + M2 + M3 + M4 + Mmic [kg], the left side of eq. 2.1.3.

    Parameters
    ----------
    values : mapping of str to float
        A design (or its values by name) [kg].
    """
    return float(sum(values[n] for n in ("M1", "M2", "M3", "M4", "Mmic")))


def microscope_reach_m(design: Design) -> tuple[float, float]:
    """(horizontal, vertical) position [m] of point D relative to O in configuration 4.

    Eqs. 2.1.4 and 2.1.5: L_h = L2,x + L3,x and L_v = L1,y + L2,y + L3,y + L4,y,
    taken from the model's own kinematics (the horizontal distance from the vertical
    axis through O, and the height of D).

    Parameters
    ----------
    design : Design
        The design.
    """
    points = stand_matrices(design, REACH_CONFIGURATION).point_positions()
    x, y, z = points[POINTS.index("D")]
    return float(math.hypot(x, z)), float(y)


def keeps_mass_and_position(designs: Sequence[Design], reference: Design) -> np.ndarray:
    """Whether each design keeps the reference's total mass and point D (configuration 4).

    Parameters
    ----------
    designs : sequence of Design
        The designs to check.
    reference : Design
        The design whose total mass and point D they should keep.
    """
    mass0 = total_mass_kg(reference)
    reach0 = np.array(microscope_reach_m(reference))
    out = np.empty(len(designs), dtype=bool)
    for i, d in enumerate(designs):
        same_mass = abs(total_mass_kg(d) - mass0) <= MASS_TOLERANCE_KG
        same_place = np.all(np.abs(np.array(microscope_reach_m(d)) - reach0) <= POSITION_TOLERANCE_M)
        out[i] = bool(same_mass and same_place)
    return out


def _valid_column(parameters: pd.DataFrame, reference: Design, physical: np.ndarray | None = None) -> np.ndarray:
    """``valid`` of every row; a row that is no physical design (``physical`` False) is not valid."""
    names = tuple(parameters.columns)
    physical = np.ones(len(parameters), dtype=bool) if physical is None else physical
    out = np.zeros(len(parameters), dtype=bool)
    rows = parameters.to_numpy(dtype=float)[physical]
    if len(rows):
        out[physical] = keeps_mass_and_position(
            [design_from_row(row, reference.reading, names) for row in rows], reference
        )
    return out


# --------------------------------------------------------------------------------------
# One-at-a-time studies (sections 4.1.1-4.1.6, 4.2)
# --------------------------------------------------------------------------------------


def one_at_a_time_table(
    variables: Sequence[str] | None = None, levels: int | Mapping[str, int] = 5, design: Design | None = None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Labels and parameter table of a one-at-a-time study.

    Parameters
    ----------
    variables : sequence of str, optional
        Variables of :func:`study_variables` (default all 44 of Table 4.2).
    levels : int or mapping
        Levels per variable (default 5); a mapping gives them per variable.
    design : Design, optional
        The design studied (default Table 2.2).

    Returns
    -------
    labels : pandas.DataFrame
        ``variable, level`` (1..levels), ``value`` (SI) and ``relative_value``
        (value / the design's value), one row per design.
    parameters : pandas.DataFrame
        The matching parameter table (same index).
    """
    design = design or load_design()
    if variables is None:
        variables = list(study_variables().index)
    elif isinstance(variables, str):
        variables = [variables]
    if isinstance(levels, Mapping):
        for name in levels:
            check_study_variable(name)
    labels, changes = [], []
    for name in variables:
        check_study_variable(name)
        n = levels.get(name, 5) if isinstance(levels, Mapping) else levels
        levels_of_name = study_levels(name, n, design)
        if design[name] == 0 and not np.any(levels_of_name):
            raise DesignError(
                f"{name} = 0 in this design, so its study range (a fraction of the "
                f"value) is empty: give {name} a non-zero value or leave it out of the study"
            )
        for k, value in enumerate(levels_of_name, start=1):
            # relative to the design's value; not defined (NaN) where that value is 0
            relative = float(value / design[name]) if design[name] != 0 else math.nan
            labels.append({"variable": name, "level": k, "value": float(value), "relative_value": relative})
            changes.append({name: float(value)})
    return pd.DataFrame(labels), parameter_table(changes, design)


def one_at_a_time(
    variables: Sequence[str] | None = None,
    levels: int | Mapping[str, int] = 5,
    configurations=(REACH_CONFIGURATION,),
    design: Design | None = None,
    *,
    objective=True,
    force_n: Sequence[float] | None = None,
    n_jobs: int = 1,
    client=None,
    progress="auto",
) -> pd.DataFrame:
    """A one-at-a-time design study: each variable varied alone over its study range.

    Parameters
    ----------
    variables : sequence of str, optional
        Variables of :func:`study_variables` (default all 44 of Table 4.2).
    levels : int or mapping
        Levels per variable (default 5, section 4.1); a mapping gives them per variable
        (missing ones 5).
    configurations : int or sequence of int, optional
        Table 2.1 numbers (default 4, the straight configuration of section 4.1; None: all).
    design : Design, optional
        The design studied (default Table 2.2).
    objective : bool or collection of int
        Compute S; False leaves ``objective_s_mm`` NaN (about 4x faster).
    force_n, n_jobs, progress, client
        See :func:`~microscope_support.dynamics.engine.evaluate_parameter_table`.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`STUDY_COLUMNS`, one row per variable, level and configuration; a
        measure that is not defined for a design (no underdamped mode) is NaN.
    """
    design = design or load_design()
    labels, parameters = one_at_a_time_table(variables, levels, design)
    physical = _physical_rows(parameters, design.reading)
    results = evaluate_parameter_table(
        parameters[physical],
        configurations,
        reading=design.reading,
        objective=objective,
        force_n=force_n,
        n_jobs=n_jobs,
        client=client,
        progress=progress,
    )
    if not physical.all():
        # A level that is no physical design (e.g. principal inertias of a link that violate
        # the triangle inequality) is not defined: NaN measures, the study goes on.
        missing = pd.DataFrame(
            {"design": np.repeat(parameters.index[~physical].to_numpy(), len(check_configurations(configurations)))}
        )
        missing["configuration"] = np.tile(check_configurations(configurations), int((~physical).sum()))
        results = pd.concat([results, missing], ignore_index=True)
        order = {label: k for k, label in enumerate(parameters.index)}
        results = results.sort_values(
            ["design", "configuration"], key=lambda c: c.map(order) if c.name == "design" else c, kind="stable"
        ).reset_index(drop=True)
    return _labelled(labels.assign(valid=_valid_column(parameters, design, physical)), results)[list(STUDY_COLUMNS)]


def _labelled(labels: pd.DataFrame, results: pd.DataFrame) -> pd.DataFrame:
    """Each row of ``results`` (one per design and configuration) after the labels of its design."""
    frame = labels.loc[results["design"].to_numpy()].reset_index(drop=True)
    return pd.concat([frame, results.drop(columns="design").reset_index(drop=True)], axis=1)


def _physical_rows(parameters: pd.DataFrame, reading: str) -> np.ndarray:
    """Boolean mask of the rows of a parameter table that are designs ``Design`` accepts."""
    names, values = tuple(parameters.columns), parameters.to_numpy(dtype=float)
    mask = np.ones(len(values), dtype=bool)
    for i, row in enumerate(values):
        try:
            check_parameter_rows(names, row[None, :], reading)
        except DesignError:
            mask[i] = False
    return mask


# --------------------------------------------------------------------------------------
# Redistributions (section 4.1.1 lengths, section 4.1.2 masses)
# --------------------------------------------------------------------------------------

#: Each redistribution: the quantity of the grid's rows and of its columns (rows and
#: columns as the thesis prints Tables 4.4, 4.5 and 4.7), and the default step and
#: number of levels of each (sections 4.1.1 and 4.1.2: 0.10 m; 1 kg; five levels).
REDISTRIBUTIONS = {
    "horizontal": {
        "row": "arm_lax_m",
        "column": "support_lsx_m",
        "step": 0.10,
        "levels": 5,
        "what": "horizontal lengths of the Arm and of the Support (section 4.1.1)",
    },
    "vertical": {
        "row": "support_lsy_m",
        "column": "base_lby_m",
        "step": 0.10,
        "levels": 5,
        "what": "vertical lengths of the Support and of the Base (section 4.1.1)",
    },
    "mass": {
        "row": "arm_mass_kg",
        "column": "yoke_mass_kg",
        "step": 1.0,
        "levels": 5,
        "what": "masses of the Arm and of the Yoke (section 4.1.2)",
    },
}

#: What each redistribution quantity is, with its unit.
QUANTITIES = {
    "arm_lax_m": "horizontal length of the Arm l_a,x = L3 [m]",
    "support_lsx_m": "horizontal part of the Support l_s,x = L2 cos(inclination) [m]",
    "support_lsy_m": "vertical part of the Support l_s,y = L2 sin(inclination) [m]",
    "base_lby_m": "length of the Base l_b,y = L1 [m]",
    "arm_mass_kg": "mass of the Arm M3 [kg]",
    "yoke_mass_kg": "mass of the Yoke M4 [kg]",
}


def _check_kind(kind: str) -> dict:
    if kind not in REDISTRIBUTIONS:
        close = difflib.get_close_matches(str(kind), list(REDISTRIBUTIONS), n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"kind = {kind!r} is not one of {list(REDISTRIBUTIONS)}{hint}")
    return REDISTRIBUTIONS[kind]


def support_horizontal_length_m(design: Design) -> float:
    """l_s,x = L2 cos(support_inclination) [m] (section 4.1.1: 0.5464 cos(0.6032) = 0.45 m).

    Parameters
    ----------
    design : Design
        The design.
    """
    return design["L2"] * math.cos(design["support_inclination"])


def support_vertical_length_m(design: Design) -> float:
    """l_s,y = L2 sin(support_inclination) [m] (section 4.1.1: 0.31 m).

    Parameters
    ----------
    design : Design
        The design.
    """
    return design["L2"] * math.sin(design["support_inclination"])


def redistribution_quantity(design: Design, quantity: str) -> float:
    """The value of a redistribution quantity (:data:`QUANTITIES`) for a design.

    Parameters
    ----------
    design : Design
        The design.
    quantity : str
        One of :data:`QUANTITIES`.
    """
    values = {
        "arm_lax_m": lambda: design["L3"],  # the Arm is horizontal in configuration 4
        "support_lsx_m": lambda: support_horizontal_length_m(design),
        "support_lsy_m": lambda: support_vertical_length_m(design),
        "base_lby_m": lambda: design["L1"],
        "arm_mass_kg": lambda: design["M3"],
        "yoke_mass_kg": lambda: design["M4"],
    }
    if quantity not in values:
        raise ValueError(f"quantity = {quantity!r} is not one of {list(values)}")
    return float(values[quantity]())


def redistribution_changes(quantity_values: Mapping[str, float], design: Design) -> dict[str, float]:
    """Design variables for given horizontal/vertical lengths or masses.

    A changed Support part keeps the other part: L2 = hypot(l_s,x, l_s,y) and
    support_inclination = atan2(l_s,y, l_s,x).

    Parameters
    ----------
    quantity_values : mapping of str to float
        Quantities of :data:`QUANTITIES` -> new values [m or kg].
    design : Design
        The design the other variables come from.
    """
    for quantity in quantity_values:
        if quantity not in QUANTITIES:
            raise ValueError(f"quantity = {quantity!r} is not one of {list(QUANTITIES)}")
    changes: dict[str, float] = {}
    lsx = quantity_values.get("support_lsx_m", support_horizontal_length_m(design))
    lsy = quantity_values.get("support_lsy_m", support_vertical_length_m(design))
    if "support_lsx_m" in quantity_values or "support_lsy_m" in quantity_values:
        if not (lsx > 0 and lsy > 0):
            raise ValueError(f"Support parts l_s,x = {lsx:.4g} m and l_s,y = {lsy:.4g} m must both be > 0")
        changes["L2"] = math.hypot(lsx, lsy)
        changes["support_inclination"] = math.atan2(lsy, lsx)
    mapping = {"arm_lax_m": "L3", "base_lby_m": "L1", "arm_mass_kg": "M3", "yoke_mass_kg": "M4"}
    for quantity, name in mapping.items():
        if quantity in quantity_values:
            changes[name] = float(quantity_values[quantity])
    return changes


def redistribution_offsets(kind: str, step: float | None = None, levels: int | None = None) -> np.ndarray:
    """The offsets of a redistribution grid from the design's own values, centred on 0:
    ``step * (k - (levels - 1) / 2)``, k = 0 .. levels - 1 (default: :data:`REDISTRIBUTIONS`).

    Parameters
    ----------
    kind : str
        ``"horizontal"``, ``"vertical"`` or ``"mass"`` (:data:`REDISTRIBUTIONS`).
    step : float, optional
        Spacing of the grid [m or kg] (default the thesis's).
    levels : int, optional
        Grid points, 2..21 (default the thesis's).
    """
    spec = _check_kind(kind)
    step = spec["step"] if step is None else float(step)
    levels = spec["levels"] if levels is None else levels
    if isinstance(levels, bool) or not isinstance(levels, (int, np.integer)) or not 2 <= levels <= 21:
        raise ValueError(f"levels = {levels!r} must be an integer in 2..21")
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"step = {step!r} must be a positive number")
    return step * (np.arange(int(levels)) - (int(levels) - 1) / 2)


def redistribution_table(
    kind: str, design: Design | None = None, row_offsets=None, column_offsets=None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Labels and parameter table of a redistribution study.

    The grid is every pair of a row offset and a column offset, applied to the design's
    own values of the two quantities (so the centre cell, offsets 0 and 0, is exactly the
    design). Trials are numbered column by column, rows and columns in ascending order
    ("read column by column from top left to bottom right", section 4.1.1): trial =
    (column index) x (number of rows) + (row index) + 1.

    Parameters
    ----------
    kind : {"horizontal", "vertical", "mass"}
        See :data:`REDISTRIBUTIONS`.
    design : Design, optional
    row_offsets, column_offsets : sequence of float, optional
        Offsets of the two quantities from the design's values (default
        :func:`redistribution_offsets`).

    Returns
    -------
    labels : pandas.DataFrame
        ``trial``, ``row_index``, ``column_index``, ``row_offset``, ``column_offset`` and the
        two quantities (named as in :data:`QUANTITIES`, e.g. ``arm_lax_m``), one row per cell.
    parameters : pandas.DataFrame
    """
    spec = _check_kind(kind)
    design = design or load_design()
    rows = np.sort(np.asarray(redistribution_offsets(kind) if row_offsets is None else row_offsets, dtype=float))
    columns = np.sort(
        np.asarray(redistribution_offsets(kind) if column_offsets is None else column_offsets, dtype=float)
    )
    row_q, col_q = spec["row"], spec["column"]
    base = {q: redistribution_quantity(design, q) for q in (row_q, col_q)}
    labels, changes = [], []
    for c, column_offset in enumerate(columns):
        for r, row_offset in enumerate(rows):
            quantities = {row_q: base[row_q] + row_offset, col_q: base[col_q] + column_offset}
            labels.append(
                {
                    "trial": c * len(rows) + r + 1,
                    "row_index": r,
                    "column_index": c,
                    "row_offset": float(row_offset),
                    "column_offset": float(column_offset),
                    row_q: quantities[row_q],
                    col_q: quantities[col_q],
                }
            )
            changes.append(redistribution_changes(quantities, design))
    return pd.DataFrame(labels), parameter_table(changes, design)


def redistribution_study(
    kind: str,
    configurations=(REACH_CONFIGURATION,),
    design: Design | None = None,
    *,
    row_offsets=None,
    column_offsets=None,
    objective=True,
    n_jobs: int = 1,
    client=None,
    progress="auto",
) -> pd.DataFrame:
    """A redistribution (``"horizontal"``, ``"vertical"`` or ``"mass"``), every cell evaluated.

    Parameters
    ----------
    kind : str
        ``"horizontal"``, ``"vertical"`` or ``"mass"`` (:data:`REDISTRIBUTIONS`).
    configurations : int or sequence of int
        Table 2.1 numbers (default 4).
    design : Design, optional
        The design studied (default Table 2.2).
    row_offsets, column_offsets : sequence of float, optional
        Offsets of the grid's rows and columns from the design's values [m or kg]
        (default :func:`redistribution_offsets`).
    objective : bool or collection of int
        Compute S; False leaves ``objective_s_mm`` NaN.
    n_jobs, client, progress
        See :func:`~microscope_support.dynamics.engine.evaluate_parameter_table`.

    Returns
    -------
    pandas.DataFrame
        The labels of :func:`redistribution_table`, ``configuration``, :data:`MEASURES`
        and ``valid`` (the design keeps the total mass and point D, see the module
        docstring), one row per cell and configuration.
    """
    design = design or load_design()
    labels, parameters = redistribution_table(kind, design, row_offsets, column_offsets)
    results = evaluate_parameter_table(
        parameters,
        configurations,
        reading=design.reading,
        objective=objective,
        n_jobs=n_jobs,
        client=client,
        progress=progress,
    )
    return _labelled(labels.assign(valid=_valid_column(parameters, design)), results)


def redistribution_matrix(
    study: pd.DataFrame, kind: str, value: str = "valid", configuration: int | None = None
) -> pd.DataFrame:
    """A redistribution study laid out as its grid: rows the row quantity, columns the
    column quantity (both ascending, as the thesis prints Tables 4.4, 4.5 and 4.7).

    ``value`` is a column of the study (``valid``, ``objective_s_mm``, ...); the index and
    the columns are the quantities' values (rounded to 1e-9).

    Parameters
    ----------
    study : pandas.DataFrame
        A :func:`redistribution_study`.
    kind : str
        Its kind (``"horizontal"``, ``"vertical"`` or ``"mass"``).
    value : str
        The column shown in the cells (default ``"valid"``).
    configuration : int, optional
        The configuration shown (needed when the study has several).
    """
    spec = _check_kind(kind)
    frame = study if configuration is None else study[study["configuration"] == configuration]
    frame = frame.drop_duplicates("trial")
    matrix = frame.pivot(index="row_index", columns="column_index", values=value)
    rows = frame.drop_duplicates("row_index").set_index("row_index")[spec["row"]].round(9)
    columns = frame.drop_duplicates("column_index").set_index("column_index")[spec["column"]].round(9)
    matrix.index = pd.Index(rows.loc[matrix.index].to_numpy(), name=spec["row"])
    matrix.columns = pd.Index(columns.loc[matrix.columns].to_numpy(), name=spec["column"])
    return matrix


# --------------------------------------------------------------------------------------
# Trends of a one-at-a-time study
# --------------------------------------------------------------------------------------


def configuration_mean(study: pd.DataFrame) -> pd.DataFrame:
    """A one-at-a-time study averaged over its configurations (``configuration`` = "mean");
    the mean settling time over the six configurations is the measure of section 4.4.
    A level with a measure not defined in some configuration has a NaN mean.

    Parameters
    ----------
    study : pandas.DataFrame
        A one-at-a-time study (:func:`one_at_a_time`).
    """
    keys = ["variable", "level", "value", "relative_value"]
    grouped = study.groupby(keys, sort=False)
    means = grouped[list(MEASURES)].mean()
    undefined = study[list(MEASURES)].isna().groupby([study[k] for k in keys], sort=False).any()
    frame = means.mask(undefined.loc[means.index].to_numpy()).reset_index()
    frame["valid"] = grouped["valid"].all().to_numpy()
    frame.insert(4, "configuration", "mean")
    return frame[list(STUDY_COLUMNS)]


def trend_table(
    study: pd.DataFrame,
    measure: str = "objective_s_mm",
    configuration: int | str = 4,
    flat_threshold_pct: float = FLAT_THRESHOLD_PCT,
) -> pd.DataFrame:
    """Per variable of a one-at-a-time study: the range and the sign of the trend of a measure.

    ``configuration`` selects one configuration of the study, or ``"mean"`` the average
    over all of its configurations (:func:`configuration_mean`).

    The sign is that of the least-squares slope of the measure against the variable's
    relative value; a variable whose measure spans less than ``flat_threshold_pct`` of
    its mean over the levels counts as flat (sign 0), the reading of the thesis's
    "does not show any correlation". Levels where the measure is not defined (NaN) are
    left out; a variable with fewer than two defined levels has NaN range and sign.

    Parameters
    ----------
    study : pandas.DataFrame
        A one-at-a-time study (:func:`one_at_a_time`).
    measure : str
        A measure column (default ``"objective_s_mm"``).
    configuration : int or "mean"
        The configuration read (default 4; "mean": over all, :func:`configuration_mean`).
    flat_threshold_pct : float
        Span [% of the mean] below which a trend counts as flat.

    Returns
    -------
    pandas.DataFrame
        Indexed by variable: ``group``, ``low, high`` (the measure at the first and last
        defined level), ``range`` (max - min), ``range_pct`` (of the mean), ``sign`` (-1,
        0, +1), ``monotonic`` (every step has the sign of the slope, or flat) and
        ``defined_levels``.
    """
    if measure not in MEASURES:
        raise ValueError(f"measure = {measure!r} is not one of {MEASURES}")
    if not flat_threshold_pct >= 0:
        raise ValueError(f"flat_threshold_pct = {flat_threshold_pct} must be >= 0")
    frame = configuration_mean(study) if configuration == "mean" else study[study["configuration"] == configuration]
    if frame.empty:
        raise ValueError(f"the study has no rows for configuration {configuration!r}")
    rows = []
    groups = _study_variable_frame()["group"]
    for name, part in frame.groupby("variable", sort=False):
        part = part.sort_values("level")
        part = part[np.isfinite(part[measure].to_numpy(dtype=float))]
        row = {
            "variable": name,
            "group": groups.get(name, ""),
            "low": math.nan,
            "high": math.nan,
            "range": math.nan,
            "range_pct": math.nan,
            "sign": math.nan,
            "monotonic": False,
            "defined_levels": len(part),
        }
        if len(part) >= 2:
            x = part["relative_value"].to_numpy(dtype=float)
            y = part[measure].to_numpy(dtype=float)
            spread = float(np.max(y) - np.min(y))
            mean = float(np.mean(np.abs(y)))
            range_pct = spread / mean * 100 if mean > 0 else 0.0
            slope = float(np.polyfit(x, y, 1)[0])
            sign = 0 if range_pct < flat_threshold_pct else int(np.sign(slope))
            steps = np.sign(np.diff(y))
            row.update(
                low=float(y[0]),
                high=float(y[-1]),
                range=spread,
                range_pct=range_pct,
                sign=sign,
                monotonic=bool(sign == 0 or np.all(steps == sign)),
            )
        rows.append(row)
    return pd.DataFrame(rows).set_index("variable")


def oat_ranking(study: pd.DataFrame, measure: str = "objective_s_mm", configuration: int | str = 4) -> pd.DataFrame:
    """Variables ranked by the range of a measure over their one-at-a-time levels (1 = largest;
    variables without a defined range last).

    Parameters
    ----------
    study, measure, configuration
        As for :func:`trend_table`.
    """
    table = trend_table(study, measure, configuration)[["group", "range", "range_pct", "sign"]]
    table = table.sort_values("range", ascending=False, na_position="last")
    table["rank"] = np.arange(1, len(table) + 1)
    return table


# --------------------------------------------------------------------------------------
# Time responses of a few cases (for figures)
# --------------------------------------------------------------------------------------

_COMPONENTS = {"x": 0, "y": 1, "z": 2}


def displacement_responses(cases: Mapping[str, Mapping], components=("z",), t_step_s: float = 0.01) -> pd.DataFrame:
    """Microscope displacement [mm] in time for a few cases, for plotting.

    Parameters
    ----------
    cases : mapping label -> dict
        Each dict has ``design`` (Design) and optionally ``configuration`` (default 4)
        and ``force_n`` (default the design's force).
    components : sequence of {"x", "y", "z", "force"}
        World components of the displacement (``force``: along the applied force).
    t_step_s : float
        Output step [s].

    Returns
    -------
    pandas.DataFrame
        Columns ``case, component, time_s, displacement_mm``.
    """
    for component in components:
        if component != "force" and component not in _COMPONENTS:
            raise ValueError(f"component = {component!r} is not one of x, y, z, force")
    frames = []
    for label, case in cases.items():
        result = evaluate(case["design"], case.get("configuration", 4), force_n=case.get("force_n"))
        response = result.response(result.time_grid(t_step_s))
        for component in components:
            if component == "force":
                u = result.force_direction @ response.displacement
            else:
                u = response.displacement[_COMPONENTS[component]]
            frames.append(
                pd.DataFrame(
                    {"case": label, "component": component, "time_s": response.time_s, "displacement_mm": u * 1e3}
                )
            )
    return pd.concat(frames, ignore_index=True)


def case_summary(cases: Mapping[str, Mapping]) -> pd.DataFrame:
    """S, settling time, first frequency, damping ratio and static deflection of each case
    of :func:`displacement_responses` (indexed by label).

    Parameters
    ----------
    cases : mapping
        Label -> case of :func:`displacement_responses`.
    """
    rows = []
    for label, case in cases.items():
        r = evaluate(case["design"], case.get("configuration", 4), force_n=case.get("force_n"))
        rows.append(
            {
                "case": label,
                "objective_s_mm": r.objective_s_mm,
                "settling_time_s": r.settling_time_s,
                "first_frequency_hz": r.first_frequency_hz,
                "damping_ratio": r.first_damping_ratio,
                "static_deflection_mm": r.static_deflection_mm,
            }
        )
    return pd.DataFrame(rows).set_index("case")
