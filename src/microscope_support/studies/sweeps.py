"""Design studies of chapter 4: one-at-a-time sweeps, redistributions and their tables.

The engine has three layers:

1. A *parameter table*: one row per design, one column per design variable (SI units,
   the names of ``data/design_variables.csv``). :func:`one_at_a_time_table` and
   :func:`redistribution_table` build the tables of the thesis's studies.
2. :func:`evaluate_parameter_table`: every row in every requested configuration. It is a
   pure function of the table (the work is done by :func:`evaluate_rows`, a module-level
   function of plain arrays), so a sweep can be split into chunks and handed to
   ``joblib`` unchanged (``n_jobs``).
3. The studies, :func:`one_at_a_time` and :func:`redistribution_study`, which return a
   tidy :class:`pandas.DataFrame` with the columns of :data:`STUDY_COLUMNS`.

Variables and ranges follow the thesis:

- the 44 variables of Table 4.2 (:func:`study_variables`); a variable that Table 4.2 ties
  to another (``TOz`` to ``TOx``, ``zOz`` to ``zOx``, ``1-Izz`` to ``1-Ixx``, ...) moves
  with it (:func:`with_ties`);
- levels: -20 % .. +20 % of the value for stiffnesses, dampings, masses, lengths and
  inertias (sections 4.1.1-4.1.5), 10 % .. 90 % of the link length for the centres of
  mass (section 4.1.6), five levels by default;
- the redistributions of Tables 4.4, 4.5 (horizontal and vertical lengths, section 4.1.1)
  and 4.7 (Arm and Yoke mass, section 4.1.2) on the grids of those tables.

``valid`` marks a design that keeps the initial design's total mass (eq. 2.1.3) and the
position of point D (the microscope) in configuration 4 (eqs. 2.1.4 and 2.1.5) -- the
rule of the redistributions ("as long as the sum stays equal", section 4.1.1; "only the
diagonal terms contain an overall mass equal to the original mass", section 4.1.2).
"""
from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache

import numpy as np
import pandas as pd

from microscope_support.dynamics import analysis
from microscope_support import data_files
from microscope_support.dynamics import metrics
from microscope_support import design as design_module
from microscope_support.design import Design, DesignError, load_design, variable_names
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.model.matrices import configuration_numbers, stand_matrices

#: The measures every evaluated design reports (one column each in the results).
MEASURES = ("objective_s_mm", "settling_time_s", "first_frequency_hz", "damping_ratio",
            "static_deflection_mm")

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


# --------------------------------------------------------------------------------------
# Variables, ranges, ties
# --------------------------------------------------------------------------------------

@lru_cache(maxsize=1)
def _ties() -> dict[str, str]:
    return data_files.tied_variables()


def tied_followers(name: str) -> tuple[str, ...]:
    """Variables that Table 4.2 sets equal to ``name`` (``"TOx"`` -> ``("TOz",)``)."""
    return tuple(follower for follower, leader in _ties().items() if leader == name)


@lru_cache(maxsize=1)
def _study_variable_frame() -> pd.DataFrame:
    table = design_module.variable_table()
    rows = table[table["study_mode"].isin(["relative", "absolute"]) & ~table.index.isin(list(_ties()))]
    out = rows[["group", "element", "unit", "value", "study_mode", "study_min", "study_max",
                "practical_min", "practical_max"]].copy()
    out["tied"] = [tied_followers(name) for name in out.index]
    order = {g: i for i, g in enumerate(STUDY_GROUPS)}
    out["_order"] = out["group"].map(order)
    out = out.sort_values("_order", kind="stable").drop(columns="_order")
    out.index.name = "name"
    return out


def study_variables(group: str | None = None) -> pd.DataFrame:
    """The 44 design variables of Table 4.2 with their chapter 4 study ranges.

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
        raise ValueError(f"group = {group!r} is not one of {STUDY_GROUPS}")
    return table[table["group"] == group].copy()


def _check_study_variable(name: str) -> None:
    table = _study_variable_frame()
    if name in table.index:
        return
    if name in _ties():
        raise ValueError(f"variable = {name!r} is tied to {_ties()[name]!r} (Table 4.2): vary "
                         f"{_ties()[name]!r}, it moves {name!r} with it")
    raise ValueError(f"variable = {name!r} is not one of the {len(table)} study variables of "
                     f"Table 4.2: {list(table.index)}")


def study_range(name: str, design: Design | None = None) -> tuple[float, float]:
    """(low, high) of a variable's chapter 4 study range for ``design``.

    A relative range (-20 % .. +20 %) is taken about the design's own value, so a
    design with overrides is studied about its own values; an absolute range (CoM,
    10 % .. 90 %) is the same for every design.
    """
    _check_study_variable(name)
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
    """
    if isinstance(levels, bool) or not isinstance(levels, (int, np.integer)) or not 2 <= levels <= 101:
        raise ValueError(f"levels = {levels!r} must be an integer in 2..101")
    low, high = study_range(name, design)
    return np.linspace(low, high, int(levels))


def with_ties(changes: Mapping[str, float]) -> dict[str, float]:
    """``changes`` with every tied variable of Table 4.2 set equal to its leader.

    ``{"TOx": 3e5}`` -> ``{"TOx": 3e5, "TOz": 3e5}``. Giving a follower (``TOz``)
    without its leader raises ValueError: the ties are the thesis's hypotheses.
    """
    out = dict(changes)
    for follower, leader in _ties().items():
        if follower in changes and leader not in changes:
            raise ValueError(f"{follower!r} is tied to {leader!r} (Table 4.2 hypotheses); "
                             f"change {leader!r} instead")
        if leader in changes:
            out[follower] = changes[leader]
    return out


# --------------------------------------------------------------------------------------
# Fast, validated designs from a parameter table
# --------------------------------------------------------------------------------------

def _check_rows(names: Sequence[str], values: np.ndarray) -> None:
    """The checks of :class:`Design` (value ranges, inertia triangle inequality), vectorised.

    A value outside its range is handed to the design module's own check, so a bad table
    raises the same :class:`~.design.DesignError` (naming the variable, the value and the
    allowed range) as ``Design`` would, prefixed with the row.
    """
    known = variable_names()
    for name in names:
        if name not in known:
            raise design_module._unknown(name)
    missing = [n for n in known if n not in names]
    if missing:
        raise DesignError(f"parameter table is missing variable(s) {missing}")
    for j, name in enumerate(names):
        low, high, low_open, high_open, _ = design_module.allowed_range(name)
        column = values[:, j]
        ok = np.isfinite(column)
        ok &= (column > low) if low_open else (column >= low)
        ok &= (column < high) if high_open else (column <= high)
        if not np.all(ok):
            row = int(np.nonzero(~ok)[0][0])
            try:
                design_module._check_value(name, column[row])
            except DesignError as error:
                raise DesignError(f"parameter table row {row}: {error}") from None
            raise DesignError(f"parameter table row {row}: design variable {name!r} = "
                              f"{column[row]!r} is out of range")
    column = {n: j for j, n in enumerate(names)}
    for body, triple in design_module._INERTIA_TRIPLES.items():
        a, b, c = (values[:, column[n]] for n in triple)
        bad = (a > (b + c) * (1 + 1e-12)) | (b > (a + c) * (1 + 1e-12)) | (c > (a + b) * (1 + 1e-12))
        if np.any(bad):
            row = int(np.nonzero(bad)[0][0])
            raise DesignError(f"parameter table row {row}: principal inertias of link {body} "
                              f"{dict(zip(triple, (a[row], b[row], c[row])))} violate the triangle "
                              "inequality (each must be <= the sum of the other two)")


def _checked_design(values: dict[str, float], reading: str) -> Design:
    """A :class:`Design` of one row of a parameter table (validated again: ~40 us)."""
    return Design({name: float(values[name]) for name in variable_names()}, reading)


def objective_s_mm(result) -> float:
    """S of eq. 2.1.2 [mm] of an :func:`~.evaluation.evaluate` result, computed with only
    what S needs: the velocity along the force at the last N = 3/4 t_end / t_step output
    times. Equal to ``result.objective_s_mm`` (which computes the full x, y, z response
    on the whole grid) up to rounding."""
    if result.velocity_measure != "force_direction":
        return result.objective_s_mm
    m = result.matrices
    n_window = int(round(0.75 * result.t_end_s / result.t_step_s))
    time_s = result.time_grid()[-n_window:]
    output = (result.force_direction @ m.microscope_jacobian)[None, :]
    response = analysis.load_response(m.mass, m.damping, m.stiffness,
                                      m.microscope_jacobian.T @ result.force_n, output,
                                      result.load, time_s)
    return metrics.objective_s(time_s, response.velocity[0], result.t_end_s, result.t_step_s) * 1e3


def _configurations(configurations) -> tuple:
    if isinstance(configurations, (int, np.integer)) and not isinstance(configurations, bool):
        configurations = (configurations,)
    configurations = tuple(configurations)
    if not configurations:
        raise ValueError("configurations is empty: give one or more of Table 2.1's numbers 1-6")
    allowed = configuration_numbers()
    for c in configurations:
        if isinstance(c, bool) or not isinstance(c, (int, np.integer)) or int(c) not in allowed:
            raise ValueError(f"configuration {c!r} is not one of {list(allowed)} (Table 2.1)")
    return tuple(int(c) for c in configurations)


# --- the batch kernel ------------------------------------------------------------------
#
# The same computation as evaluate() (model.stand_matrices, analysis.state_matrix,
# Result's first underdamped mode, static deflection, and analysis.load_response for S),
# done for a whole block of designs with stacked numpy arrays: the generated model
# functions compiled with numpy's ufuncs (codegen.vectorised_functions) take arrays.
# tests/test_studies.py checks every measure against evaluate() on random designs.

def _vectorised_model():
    """The generated mass matrix and point Jacobians taking arrays of designs."""
    from microscope_support.model import codegen

    return codegen.vectorised_functions()


def _batch_objective_s_mm(lam, vec, mass, load_vector, output_row, load, t_end_s, t_step_s):
    """S of eq. 2.1.2 [mm] for a block: the velocity along the force (output_row @ q')
    at the last N output times, by :func:`analysis.modal_superposition` on the stack."""
    n, m = lam.shape
    dof = mass.shape[-1]
    b = np.concatenate([np.zeros((n, dof)), np.linalg.solve(mass, load_vector[..., None])[..., 0]], axis=1)
    beta = np.linalg.solve(vec, b[..., None].astype(complex))[..., 0]          # (n, m)
    c_out = np.einsum("nj,nji->ni", output_row, vec[:, dof:, :])                  # (n, m)
    # A real output: keep one mode of each conjugate pair with weight 2 (real modes with
    # weight 1) and take the real part, as analysis.load_response does.
    weight = np.where(lam.imag > 0, 2.0, np.where(lam.imag == 0, 1.0, 0.0))
    order = np.argsort(weight == 0, axis=1, kind="stable")
    idx = order[:, :int(np.max(np.sum(weight > 0, axis=1)))]
    lam = np.take_along_axis(lam, idx, axis=1)
    beta = np.take_along_axis(beta, idx, axis=1)
    c_out = np.take_along_axis(c_out, idx, axis=1) * np.take_along_axis(weight, idx, axis=1)
    n_window = int(round(0.75 * t_end_s / t_step_s))
    n_grid = int(round(t_end_s / t_step_s))
    t = np.linspace(0.0, n_grid * t_step_s, n_grid + 1)[-n_window:]
    velocity = analysis.modal_superposition(lam, beta, c_out[:, None, :], load, t)[:, 0, :]
    return np.sum(np.abs(velocity) * t_end_s, axis=1) / n_window * 1e3


def _batch_block(functions, names, values, configuration, with_s: bool, force_n, load,
                 t_end_s=20.0, t_step_s=0.02) -> np.ndarray:
    """Measures of one configuration for a block of designs, (n, len(MEASURES));
    rows the vectorised path cannot take (no underdamped mode, zero damping) are NaN."""
    from microscope_support.model.matrices import POINTS, configuration_angles
    from microscope_support.model.naming import DAMPING_NAMES, PARAMETER_NAMES, STIFFNESS_NAMES

    n = values.shape[0]
    column = {name: values[:, j] for j, name in enumerate(names)}
    angles = configuration_angles(configuration)
    params = [np.full(n, angles[p]) if p in angles else column[p] for p in PARAMETER_NAMES]
    mass = functions["mass_matrix"](*params)                                     # (n, 12, 12)
    dof = mass.shape[-1]
    jac = functions["point_jacobians"](*params).reshape(n, len(POINTS), 3, dof)[:, POINTS.index("Microscope")]
    k = np.stack([column[s] for s in STIFFNESS_NAMES], axis=1)
    c = np.stack([column[s] for s in DAMPING_NAMES], axis=1)
    eye = np.eye(dof)
    a = analysis.state_matrix(mass, c[:, None, :] * eye, k[:, None, :] * eye)
    if with_s:
        lam, vec = np.linalg.eig(a)
    else:
        lam, vec = np.linalg.eigvals(a), None
    out = np.full((n, len(MEASURES)), np.nan)
    size = np.abs(lam)
    complex_ = lam.imag > 1e-9 * np.maximum(1.0, size)
    wn_all = np.where(complex_, size, np.inf)
    first = np.argmin(wn_all, axis=1)
    wn = size[np.arange(n), first]
    zeta = -lam.real[np.arange(n), first] / wn
    ok = np.any(complex_, axis=1) & (zeta > 0) & (zeta < 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        out[:, 1] = np.where(ok, -np.log(0.02 * np.sqrt(1 - zeta**2)) / (zeta * wn), np.nan)
    out[:, 2] = np.where(ok, wn / (2 * np.pi), np.nan)
    out[:, 3] = np.where(ok, zeta, np.nan)
    if force_n is None:
        force = np.stack([column["Fx"], column["Fy"], column["Fz"]], axis=1)
    else:
        force = np.broadcast_to(np.asarray(force_n, dtype=float), (n, 3))
    norm = np.linalg.norm(force, axis=1)
    ok &= norm > 0
    direction = force / np.where(norm > 0, norm, 1.0)[:, None]
    load_vector = np.einsum("nij,ni->nj", jac, force)                            # J^T F
    static_q = load_vector / k
    out[:, 4] = np.where(ok, np.einsum("ni,nij,nj->n", direction, jac, static_q) * 1e3, np.nan)
    if with_s:
        output_row = np.einsum("ni,nij->nj", direction, jac)
        s = np.empty(n)
        for lo in range(0, n, 32):
            sl = slice(lo, lo + 32)
            s[sl] = _batch_objective_s_mm(lam[sl], vec[sl], mass[sl], load_vector[sl], output_row[sl],
                                          load, t_end_s, t_step_s)
        out[:, 0] = np.where(ok, s, np.nan)
    out[~ok] = np.nan
    return out


def evaluate_rows(names: Sequence[str], values: np.ndarray, configurations: Sequence[int],
                  reading: str = "literal", objective=True,
                  force_n: Sequence[float] | None = None, vectorised: bool = True) -> np.ndarray:
    """Evaluate designs given as rows of plain numbers: the pure kernel of the engine.

    Parameters
    ----------
    names : sequence of str
        Column names: every variable of :func:`~.design.variable_names`.
    values : (n, len(names)) array
        One design per row, SI units.
    configurations : sequence of int
        Table 2.1 numbers.
    reading : str
        Reading of the designs (``"literal"`` or ``"updated"``).
    objective : bool or collection of int
        Compute S (eq. 2.1.2), about 4x the cost of the modal measures; NaN where not
        computed. True: in every configuration; a collection: only in those configurations.
    force_n : (3,) sequence, optional
        Force at the microscope [N]; default each design's (Fx, Fy, Fz).
    vectorised : bool
        Evaluate the block with stacked arrays (default); False calls
        :func:`~.evaluation.evaluate` design by design (the reference). Rows the
        vectorised path cannot take are evaluated one by one, which raises evaluate()'s
        error where there is one.

    Returns
    -------
    (n, len(configurations), len(MEASURES)) array
        The measures of :data:`MEASURES` in that order.
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    names = tuple(names)
    _check_rows(names, values)
    if isinstance(objective, bool):
        with_s = set(configurations) if objective else set()
    else:
        with_s = {int(c) for c in objective}
    out = np.full((values.shape[0], len(configurations), len(MEASURES)), np.nan)
    functions = _vectorised_model() if vectorised else None
    if functions is not None:
        from microscope_support.model.loads import thesis_load

        load = thesis_load()
        for k, configuration in enumerate(configurations):
            out[:, k, :] = _batch_block(functions, names, values, configuration, configuration in with_s,
                                        force_n, load)
    todo = np.nonzero(np.isnan(out[:, :, 1:]).any(axis=(1, 2)))[0] if functions is not None \
        else np.arange(values.shape[0])
    for i in todo:
        design = _checked_design(dict(zip(names, values[i])), reading)
        for k, configuration in enumerate(configurations):
            result = evaluate(design, configuration, force_n=force_n)
            out[i, k, 1] = result.settling_time_s
            out[i, k, 2] = result.first_frequency_hz
            out[i, k, 3] = result.first_damping_ratio
            out[i, k, 4] = result.static_deflection_mm
            out[i, k, 0] = objective_s_mm(result) if configuration in with_s else np.nan
    return out


def _show_progress(progress) -> bool:
    if progress is None or progress == "auto":
        return bool(getattr(sys.stderr, "isatty", lambda: False)())
    if isinstance(progress, bool):
        return progress
    raise ValueError(f"progress = {progress!r} must be True, False or 'auto' (on when stderr is a terminal)")


def evaluate_parameter_table(parameters: pd.DataFrame, configurations=(4,), *,
                             reading: str = "literal", objective: bool = True,
                             force_n: Sequence[float] | None = None, n_jobs: int = 1,
                             chunk_size: int = 64, progress="auto") -> pd.DataFrame:
    """Evaluate every design (row) of a parameter table in every configuration.

    Parameters
    ----------
    parameters : pandas.DataFrame
        One row per design; columns: every design variable (as :func:`parameter_table`
        returns). Extra columns are not allowed (keep study labels in a separate frame).
    configurations : int or sequence of int
        Table 2.1 numbers 1-6.
    reading : {"literal", "updated"}
    objective : bool or collection of int
        Compute S (eq. 2.1.2): in every configuration (True), none (False) or the
        configurations given. The modal measures cost ~0.2 ms a design and
        configuration, S about 0.6 ms more.
    force_n : (3,) sequence, optional
        Force at the microscope [N] (default the designs' Fx, Fy, Fz).
    n_jobs : int
        Worker processes (joblib); 1 runs in this process.
    chunk_size : int
        Designs per task.
    progress : bool or "auto"
        Show a tqdm progress bar; "auto": only when stderr is a terminal (so it stays quiet
        inside the book).

    Returns
    -------
    pandas.DataFrame
        Columns ``design`` (the row label of ``parameters``), ``configuration`` and
        :data:`MEASURES`; one row per design and configuration, designs in table order.
    """
    if reading not in design_module.READINGS:
        raise ValueError(f"reading = {reading!r} is not one of {design_module.READINGS}")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0 or n_jobs < -1:
        raise ValueError(f"n_jobs = {n_jobs!r} must be a positive integer or -1 (all cores)")
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size = {chunk_size!r} must be a positive integer")
    configurations = _configurations(configurations)
    names = tuple(parameters.columns)
    values = parameters.to_numpy(dtype=float)
    _check_rows(names, values)
    chunks = [values[i:i + chunk_size] for i in range(0, len(values), chunk_size)]
    show = _show_progress(progress)
    if n_jobs == 1:
        results_iter = (evaluate_rows(names, chunk, configurations, reading, objective, force_n)
                        for chunk in chunks)
    else:
        from joblib import Parallel, delayed
        results_iter = Parallel(n_jobs=n_jobs, return_as="generator")(
            delayed(evaluate_rows)(names, chunk, configurations, reading, objective, force_n)
            for chunk in chunks)
    if show:
        from tqdm.auto import tqdm
        results_iter = tqdm(results_iter, total=len(chunks), desc=f"{len(values)} designs", unit="chunk")
    blocks = list(results_iter)
    results = np.concatenate(blocks, axis=0) if blocks else np.empty((0, len(configurations), len(MEASURES)))
    n, c = results.shape[0], len(configurations)
    frame = pd.DataFrame(results.reshape(n * c, len(MEASURES)), columns=list(MEASURES))
    frame.insert(0, "configuration", np.tile(configurations, n))
    frame.insert(0, "design", np.repeat(parameters.index.to_numpy(), c))
    return frame


def parameter_table(changes: Iterable[Mapping[str, float]], design: Design | None = None) -> pd.DataFrame:
    """A parameter table: the design with each set of ``changes`` applied (ties included).

    Parameters
    ----------
    changes : iterable of mappings
        One mapping (variable -> value, SI) per design; Table 4.2's ties are applied.
    design : Design, optional
        The base design (default :func:`~.design.load_design`).
    """
    base = (design or load_design()).as_series()
    rows = []
    for change in changes:
        row = base.copy()
        for name, value in with_ties(change).items():
            if name not in row.index:
                raise design_module._unknown(name)
            row[name] = value
        rows.append(row.to_numpy(dtype=float))
    return pd.DataFrame(np.array(rows).reshape(len(rows), len(base)), columns=base.index)


# --------------------------------------------------------------------------------------
# The constraints of section 2.1.6 (used for ``valid`` and by the optimiser)
# --------------------------------------------------------------------------------------

def total_mass_kg(values: Mapping[str, float]) -> float:
    """M1 + M2 + M3 + M4 + Mmic [kg], the left side of eq. 2.1.3."""
    return float(sum(values[n] for n in ("M1", "M2", "M3", "M4", "Mmic")))


def microscope_reach_m(design: Design) -> tuple[float, float]:
    """(horizontal, vertical) position [m] of point D relative to O in configuration 4.

    Eqs. 2.1.4 and 2.1.5: L_h = L2,x + L3,x and L_v = L1,y + L2,y + L3,y + L4,y,
    taken from the model's own kinematics (the horizontal distance from the vertical
    axis through O, and the height of D).
    """
    points = stand_matrices(design, REACH_CONFIGURATION).point_positions()
    from microscope_support.model.matrices import POINTS
    x, y, z = points[POINTS.index("D")]
    return float(math.hypot(x, z)), float(y)


def keeps_mass_and_position(designs: Sequence[Design], reference: Design) -> np.ndarray:
    """Whether each design keeps the reference's total mass and point D (configuration 4)."""
    mass0 = total_mass_kg(reference)
    reach0 = np.array(microscope_reach_m(reference))
    out = np.empty(len(designs), dtype=bool)
    for i, d in enumerate(designs):
        same_mass = abs(total_mass_kg(d) - mass0) <= MASS_TOLERANCE_KG
        same_place = np.all(np.abs(np.array(microscope_reach_m(d)) - reach0) <= POSITION_TOLERANCE_M)
        out[i] = bool(same_mass and same_place)
    return out


def _valid_column(parameters: pd.DataFrame, reference: Design) -> np.ndarray:
    names = tuple(parameters.columns)
    values = parameters.to_numpy(dtype=float)
    designs = [_checked_design(dict(zip(names, row)), reference.reading) for row in values]
    return keeps_mass_and_position(designs, reference)


# --------------------------------------------------------------------------------------
# One-at-a-time studies (sections 4.1.1-4.1.6, 4.2)
# --------------------------------------------------------------------------------------

def one_at_a_time_table(variables: Sequence[str] | None = None, levels: int | Mapping[str, int] = 5,
                        design: Design | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Labels and parameter table of a one-at-a-time study.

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
    labels, changes = [], []
    for name in variables:
        _check_study_variable(name)
        n = levels.get(name, 5) if isinstance(levels, Mapping) else levels
        for k, value in enumerate(study_levels(name, n, design), start=1):
            labels.append({"variable": name, "level": k, "value": float(value),
                           "relative_value": float(value / design[name])})
            changes.append({name: float(value)})
    return pd.DataFrame(labels), parameter_table(changes, design)


def one_at_a_time(variables: Sequence[str] | None = None, levels: int | Mapping[str, int] = 5,
                  configurations=(4,), design: Design | None = None, *, objective: bool = True,
                  force_n: Sequence[float] | None = None, n_jobs: int = 1, progress="auto") -> pd.DataFrame:
    """A design study of chapter 4: each variable varied alone over its study range.

    Parameters
    ----------
    variables : sequence of str, optional
        Variables of Table 4.2 (default all 44, :func:`study_variables`).
    levels : int or mapping
        Levels per variable (default 5, section 4.1); a mapping gives them per variable
        (missing ones 5).
    configurations : int or sequence of int
        Table 2.1 numbers (default 4, the straight configuration of section 4.1).
    design : Design, optional
        The design studied (default Table 2.2).
    objective : bool
        Compute S; False leaves ``objective_s_mm`` NaN (about 4x faster).
    force_n, n_jobs, progress
        See :func:`evaluate_parameter_table`.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`STUDY_COLUMNS`, one row per variable, level and configuration.
    """
    design = design or load_design()
    labels, parameters = one_at_a_time_table(variables, levels, design)
    results = evaluate_parameter_table(parameters, configurations, reading=design.reading,
                                       objective=objective, force_n=force_n, n_jobs=n_jobs,
                                       progress=progress)
    labels = labels.assign(valid=_valid_column(parameters, design))
    frame = labels.loc[results["design"].to_numpy()].reset_index(drop=True)
    frame = pd.concat([frame, results.drop(columns="design").reset_index(drop=True)], axis=1)
    return frame[list(STUDY_COLUMNS)]


# --------------------------------------------------------------------------------------
# Redistributions (Tables 4.4, 4.5, 4.7)
# --------------------------------------------------------------------------------------

#: For each redistribution: the thesis table, its (row, column) coordinates in the table,
#: and the quantity each coordinate is. Rows and columns as printed in the thesis.
REDISTRIBUTIONS = {
    "horizontal": {"table": "table_4_4_horizontal_redistribution", "row": "arm_lax_m",
                   "column": "support_lsx_m", "source": "Table 4.4 (section 4.1.1)"},
    "vertical": {"table": "table_4_5_vertical_redistribution", "row": "support_lsy_m",
                 "column": "base_lby_m", "source": "Table 4.5 (section 4.1.1)"},
    "mass": {"table": "table_4_7_mass_redistribution", "row": "arm_mass_kg",
             "column": "yoke_mass_kg", "source": "Table 4.7 (section 4.1.2)"},
}


def support_horizontal_length_m(design: Design) -> float:
    """l_s,x = L2 cos(support_inclination) [m] (section 4.1.1: 0.5464 cos(0.6032) = 0.45 m)."""
    return design["L2"] * math.cos(design["support_inclination"])


def support_vertical_length_m(design: Design) -> float:
    """l_s,y = L2 sin(support_inclination) [m] (section 4.1.1: 0.31 m)."""
    return design["L2"] * math.sin(design["support_inclination"])


def _coordinate_values(design: Design, quantity: str) -> float:
    return {
        "arm_lax_m": design["L3"],                    # the Arm is horizontal in configuration 4
        "support_lsx_m": support_horizontal_length_m(design),
        "support_lsy_m": support_vertical_length_m(design),
        "base_lby_m": design["L1"],
        "arm_mass_kg": design["M3"],
        "yoke_mass_kg": design["M4"],
    }[quantity]


def _design_changes(quantity_values: Mapping[str, float], design: Design) -> dict[str, float]:
    """Design variables for given horizontal/vertical lengths or masses.

    A changed Support part keeps the other part: L2 = hypot(l_s,x, l_s,y) and
    support_inclination = atan2(l_s,y, l_s,x).
    """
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


def thesis_redistribution_grid(kind: str) -> pd.DataFrame:
    """The thesis's table of a redistribution (``"horizontal"``, ``"vertical"``, ``"mass"``),
    with the trial number of Figures 4.3, 4.4 and 4.6 ("read column by column from top
    left to bottom right", section 4.1.1): trial = 5 x (column index) + row index + 1."""
    if kind not in REDISTRIBUTIONS:
        raise ValueError(f"kind = {kind!r} is not one of {list(REDISTRIBUTIONS)}")
    spec = REDISTRIBUTIONS[kind]
    table = data_files.read_table(spec["table"])
    rows = np.sort(table[spec["row"]].unique())
    columns = np.sort(table[spec["column"]].unique())
    r = np.searchsorted(rows, table[spec["row"]].to_numpy())
    c = np.searchsorted(columns, table[spec["column"]].to_numpy())
    table = table.assign(row_index=r, column_index=c, trial=c * len(rows) + r + 1)
    return table.sort_values("trial").reset_index(drop=True)


def redistribution_table(kind: str, design: Design | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Labels and parameter table of a redistribution study on the thesis's grid.

    The grid is the thesis table's, taken as offsets from its centre cell and applied to
    the design's own values (so the centre is exactly the design): Table 4.4 steps the
    Support's horizontal part and the Arm by 0.10 m, Table 4.5 the Base and the Support's
    vertical part by 0.10 m, Table 4.7 the Arm and Yoke masses by 1 kg.

    Returns
    -------
    labels : pandas.DataFrame
        ``trial``, the two coordinates in the design's values (named as in the thesis
        table, e.g. ``arm_lax_m``, ``support_lsx_m``), the thesis's printed coordinates
        (``thesis_<name>``) and ``thesis_valid`` (the "x" of the table).
    parameters : pandas.DataFrame
    """
    design = design or load_design()
    spec = REDISTRIBUTIONS[kind] if kind in REDISTRIBUTIONS else None
    grid = thesis_redistribution_grid(kind)
    row_q, col_q = spec["row"], spec["column"]
    centre = {q: float(np.median(np.unique(grid[q]))) for q in (row_q, col_q)}
    labels, changes = [], []
    for item in grid.itertuples():
        quantities = {q: _coordinate_values(design, q) + (getattr(item, q) - centre[q]) for q in (row_q, col_q)}
        labels.append({"trial": int(item.trial), row_q: quantities[row_q], col_q: quantities[col_q],
                       f"thesis_{row_q}": getattr(item, row_q), f"thesis_{col_q}": getattr(item, col_q),
                       "thesis_valid": bool(item.valid)})
        changes.append(_design_changes(quantities, design))
    return pd.DataFrame(labels), parameter_table(changes, design)


def redistribution_study(kind: str, configurations=(4,), design: Design | None = None, *,
                         objective: bool = True, n_jobs: int = 1, progress="auto") -> pd.DataFrame:
    """A redistribution of Tables 4.4 (``"horizontal"``), 4.5 (``"vertical"``) or 4.7
    (``"mass"``), every cell evaluated.

    Returns
    -------
    pandas.DataFrame
        The labels of :func:`redistribution_table`, ``configuration``, :data:`MEASURES`
        and ``valid`` (the design keeps the total mass and point D, see the module
        docstring), one row per cell and configuration.
    """
    design = design or load_design()
    labels, parameters = redistribution_table(kind, design)
    results = evaluate_parameter_table(parameters, configurations, reading=design.reading,
                                       objective=objective, n_jobs=n_jobs, progress=progress)
    labels = labels.assign(valid=_valid_column(parameters, design))
    frame = labels.loc[results["design"].to_numpy()].reset_index(drop=True)
    return pd.concat([frame, results.drop(columns="design").reset_index(drop=True)], axis=1)


def redistribution_matrix(study: pd.DataFrame, kind: str, value: str = "valid",
                          configuration: int | None = None) -> pd.DataFrame:
    """A redistribution study laid out as the thesis's table (rows and columns as printed).

    ``value`` is a column of the study (``valid``, ``thesis_valid``, ``objective_s_mm``, ...).
    """
    spec = REDISTRIBUTIONS[kind]
    frame = study if configuration is None else study[study["configuration"] == configuration]
    frame = frame.drop_duplicates("trial")
    return frame.pivot(index=f"thesis_{spec['row']}", columns=f"thesis_{spec['column']}", values=value)


# --------------------------------------------------------------------------------------
# The thesis's statements on the trends, and ours
# --------------------------------------------------------------------------------------

#: What chapter 4 says about the sign of dS/d(variable) in configuration 4 (+1: S rises
#: with the variable, -1: S falls, 0: "no correlation"/"not much effect"), with the
#: sentence it is read from. Variables the text does not name are absent.
THESIS_TREND_STATEMENTS = (
    ("L1", +1, "4.1.1", "the total displacement increases when the length of the Base, the Support and the Arm is increased"),
    ("L2", +1, "4.1.1", "the total displacement increases when the length of the Base, the Support and the Arm is increased"),
    ("L3", +1, "4.1.1", "The effect is the greatest for adjustments of the length of the Arm."),
    ("L4", 0, "4.1.1", "The total displacement does not show any correlation with altering the length of the Yoke."),
    ("M1", 0, "4.1.2", "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope."),
    ("M2", 0, "4.1.2", "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope."),
    ("M3", +1, "4.1.2", "the total displacement increases when the mass of the Arm is increased"),
    ("M4", 0, "4.1.2", "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope."),
    ("Mmic", 0, "4.1.2", "The total displacement does not show any correlation with altering the mass of the Base, Support, Yoke and Microscope."),
    ("TOx", -1, "4.1.3", "Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a lower total displacement"),
    ("TOy", -1, "4.1.3", "Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a lower total displacement"),
    ("TAy", -1, "4.1.3", "Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a lower total displacement"),
    ("TBx", +1, "4.1.3", "Adjustments to the design variables TBx and TCx show the opposite effect: A lower stiffness improves the system"),
    ("TCx", +1, "4.1.3", "Adjustments to the design variables TBx and TCx show the opposite effect: A lower stiffness improves the system"),
    ("zOx", 0, "4.1.4", "The damping coefficients in joint O do not show much effect on the behaviour of the system"),
    ("zOy", 0, "4.1.4", "The damping coefficients in joint O do not show much effect on the behaviour of the system"),
    ("zAy", -1, "4.1.4", "Design variables zAy, zBy and zCx show that with a higher damping coefficient a lower total displacement is achieved."),
    ("zBy", -1, "4.1.4", "Design variables zAy, zBy and zCx show that with a higher damping coefficient a lower total displacement is achieved."),
    ("zCx", -1, "4.1.4", "Design variables zAy, zBy and zCx show that with a higher damping coefficient a lower total displacement is achieved."),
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
    ("CoM3", +1, "4.1.6", "adjusting the position of the Arm CoM results in the largest effect: Closer to the base lead to a lower total displacement"),
    ("CoM4", -1, "4.1.6", "More mass closer to the microscope leads to a slightly lower total displacement."),
)


def thesis_trend_statements() -> pd.DataFrame:
    """:data:`THESIS_TREND_STATEMENTS` as a table indexed by variable."""
    return pd.DataFrame(THESIS_TREND_STATEMENTS,
                        columns=["variable", "thesis_sign", "section", "thesis_statement"]).set_index("variable")


def configuration_mean(study: pd.DataFrame) -> pd.DataFrame:
    """A one-at-a-time study averaged over its configurations (``configuration`` = "mean");
    the mean settling time over the six configurations is the measure of section 4.4."""
    keys = ["variable", "level", "value", "relative_value"]
    frame = study.groupby(keys, sort=False)[list(MEASURES)].mean().reset_index()
    frame["valid"] = study.groupby(keys, sort=False)["valid"].all().to_numpy()
    frame.insert(4, "configuration", "mean")
    return frame[list(STUDY_COLUMNS)]


def trend_table(study: pd.DataFrame, measure: str = "objective_s_mm", configuration: int | str = 4,
                flat_threshold_pct: float = 1.0) -> pd.DataFrame:
    """Per variable of a one-at-a-time study: the range and the sign of the trend of a measure.

    ``configuration`` selects one configuration of the study, or ``"mean"`` the average
    over all of its configurations (:func:`configuration_mean`).

    The sign is that of the least-squares slope of the measure against the variable's
    relative value; a variable whose measure spans less than ``flat_threshold_pct`` of
    its mean over the levels counts as flat (sign 0), the reading of the thesis's
    "does not show any correlation".

    Returns
    -------
    pandas.DataFrame
        Indexed by variable: ``group``, ``low, high`` (the measure at the first and last
        level), ``range`` (max - min), ``range_pct`` (of the mean), ``sign`` (-1, 0, +1),
        ``monotonic`` (every step has the sign of the slope, or flat), and where the
        thesis has a statement ``thesis_sign``, ``agrees``, ``section``, ``thesis_statement``.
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
        x = part["relative_value"].to_numpy()
        y = part[measure].to_numpy()
        spread = float(np.max(y) - np.min(y))
        range_pct = spread / float(np.mean(np.abs(y))) * 100 if np.mean(np.abs(y)) > 0 else 0.0
        slope = float(np.polyfit(x, y, 1)[0]) if len(x) > 1 else 0.0
        sign = 0 if range_pct < flat_threshold_pct else int(np.sign(slope))
        steps = np.sign(np.diff(y))
        monotonic = bool(sign == 0 or np.all(steps == sign))
        rows.append({"variable": name, "group": groups.get(name, ""), "low": float(y[0]),
                     "high": float(y[-1]), "range": spread, "range_pct": range_pct,
                     "sign": sign, "monotonic": monotonic})
    table = pd.DataFrame(rows).set_index("variable")
    statements = thesis_trend_statements()
    table = table.join(statements, how="left")
    table["agrees"] = np.where(table["thesis_sign"].isna(), np.nan,
                               (table["thesis_sign"] == table["sign"]).astype(float))
    return table


def oat_ranking(study: pd.DataFrame, measure: str = "objective_s_mm", configuration: int | str = 4) -> pd.DataFrame:
    """Variables ranked by the range of a measure over their one-at-a-time levels (1 = largest)."""
    table = trend_table(study, measure, configuration)[["group", "range", "range_pct", "sign"]]
    table = table.sort_values("range", ascending=False)
    table["rank"] = np.arange(1, len(table) + 1)
    return table


# --------------------------------------------------------------------------------------
# Performance over the configurations, and the combined improvement of section 4.4
# --------------------------------------------------------------------------------------

def configuration_performance(design: Design | None = None, configurations=None, *,
                              objective: bool = True) -> pd.DataFrame:
    """Table 4.12 for a design: first frequency, damping ratio, settling time (eq. 1.4.1),
    static deflection and S in each configuration (indexed by configuration)."""
    design = design or load_design()
    configurations = _configurations(configuration_numbers() if configurations is None else configurations)
    rows = []
    for c in configurations:
        r = evaluate(design, c)
        rows.append({"configuration": c, "first_frequency_hz": r.first_frequency_hz,
                     "damping_ratio_pct": 100 * r.first_damping_ratio,
                     "settling_time_s": r.settling_time_s,
                     "static_deflection_mm": r.static_deflection_mm,
                     "objective_s_mm": objective_s_mm(r) if objective else np.nan})
    return pd.DataFrame(rows).set_index("configuration")


def mean_settling_time_s(design: Design | None = None, configurations=None) -> float:
    """Mean 2 % settling time (eq. 1.4.1) over the configurations (default all six), the
    measure of sections 3.1.2 and 4.4 (6.42 s for the thesis's initial model)."""
    design = design or load_design()
    configurations = _configurations(configuration_numbers() if configurations is None else configurations)
    return float(np.mean([evaluate(design, c).settling_time_s for c in configurations]))


def thesis_settling_times(table: str) -> pd.DataFrame:
    """Eq. 1.4.1 applied to a thesis table of first frequencies and damping ratios
    (``table_4_12_initial_performance``, ``table_4_14_improved_performance``, ...)."""
    frame = data_files.read_table(table).set_index("configuration")
    frame = frame[["first_frequency_hz", "damping_ratio_pct"]].copy()
    frame["settling_time_s"] = [metrics.settling_time(2 * math.pi * f, z / 100)
                                for f, z in zip(frame["first_frequency_hz"], frame["damping_ratio_pct"])]
    return frame


def _practical(name: str, side: str) -> float:
    row = design_module.variable_table().loc[name]
    value = row[f"practical_{side}"]
    if not np.isfinite(value):
        raise ValueError(f"{name} has no practical_{side} in data/design_variables.csv")
    return float(value)


def combined_improvement_choices(design: Design | None = None,
                                 mass_redistribution: bool = True) -> pd.DataFrame:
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
        practical bounds are those of data/design_variables.csv.
    mass_redistribution : bool
        Include the Arm/Yoke split of Figure 4.6 (36/6 kg). It keeps the total mass but
        adds 1 kg to the Arm, against "the Arm should have a mass as low as possible"
        (4.3); section 4.3 gives no mass range, so it is a choice either way.
    """
    design = design or load_design()
    rows = []

    def add(name, value, rule, source, quote):
        rows.append({"variable": name, "initial": design[name], "new": float(value), "rule": rule,
                     "source": source, "quote": quote})

    stiff_quote = ("Design variables TOx, TOy and TAy behave as expected: A higher stiffness results in a "
                   "lower total displacement (4.1.3); Performance improvements can be made effectively if "
                   "the bending stiffness in joint O and A are increased (4.3)")
    # A choice never moves a variable against its rule (a design with overrides may already
    # lie beyond the practical bound).
    for name in ("TOx", "TOy", "TAy"):
        add(name, max(_practical(name, "max"), design[name]), "practical maximum (+20 %)", "4.1.3, 4.3", stiff_quote)
    add("CoM1", min(_practical("CoM1", "min"), design["CoM1"]), "practical minimum", "4.1.6, 4.3",
        "The same counts for the CoM of the Base (closer to the base: lower S); a feasible range is 25%")
    add("CoM3", min(_practical("CoM3", "min"), design["CoM3"]), "practical minimum", "4.1.6, 4.3",
        "Closer to the base lead to a lower total displacement of the microscope; a feasible range is 25%")
    add("CoM4", max(_practical("CoM4", "max"), design["CoM4"]), "practical maximum", "4.1.6, 4.3",
        "More mass closer to the microscope leads to a slightly lower total displacement; a feasible range is 25%")
    if mass_redistribution:
        arm = data_files.scalar("best_mass_redistribution_arm_kg")
        yoke = data_files.scalar("best_mass_redistribution_yoke_kg")
        shift = arm - data_files.design_value("M3")
        add("M3", design["M3"] + shift, "Arm/Yoke split of Figure 4.6", "4.1.2",
            "the ideal mass distribution is the situation with masses of the Arm and Yoke respectively 36 kg and 6 kg")
        add("M4", design["M4"] + (yoke - data_files.design_value("M4")), "Arm/Yoke split of Figure 4.6", "4.1.2",
            "the ideal mass distribution is the situation with masses of the Arm and Yoke respectively 36 kg and 6 kg")
    return pd.DataFrame(rows).set_index("variable")


def combined_improved_design(design: Design | None = None, mass_redistribution: bool = True) -> Design:
    """The design of :func:`combined_improvement_choices` (ties of Table 4.2 applied)."""
    design = design or load_design()
    choices = combined_improvement_choices(design, mass_redistribution)
    return design.with_values(with_ties(choices["new"].to_dict()))


def combined_improvement_subsets(design: Design | None = None, configurations=None) -> pd.DataFrame:
    """Every subset of the choices of :func:`combined_improvement_choices` against Table 4.14.

    The thesis does not say which values its improved design used. For each subset of the
    choices (TOx with TOz, TOy, TAy, CoM1, CoM3, CoM4, the Arm/Yoke split) this evaluates
    the design and compares its rise of the first frequency [%] and of the damping ratio
    [percentage points] per configuration with the thesis's rise from Table 4.12 to Table
    4.14 (differences of rises, so the model's offset from Adams cancels to first order).

    Returns
    -------
    pandas.DataFrame
        One row per subset, sorted by ``rms_difference`` (the root mean square of the
        frequency-rise and damping-rise differences over the configurations, in % and pp):
        ``choices`` (the variables changed), ``n_choices`` (of the seven; the Arm/Yoke split
        is one), ``mean_settling_time_s``,
        ``change_pct`` (against the design), ``rms_frequency_rise_difference_pct``,
        ``rms_damping_rise_difference_pp``, ``rms_difference``.
    """
    import itertools

    design = design or load_design()
    configurations = _configurations(configuration_numbers() if configurations is None else configurations)
    choices = combined_improvement_choices(design, mass_redistribution=True)
    groups = [("TOx",), ("TOy",), ("TAy",), ("CoM1",), ("CoM3",), ("CoM4",), ("M3", "M4")]
    before = data_files.read_table("table_4_12_initial_performance").set_index("configuration").loc[list(configurations)]
    after = data_files.read_table("table_4_14_improved_performance").set_index("configuration").loc[list(configurations)]
    thesis_f = (after["first_frequency_hz"] / before["first_frequency_hz"] - 1).to_numpy() * 100
    thesis_z = (after["damping_ratio_pct"] - before["damping_ratio_pct"]).to_numpy()
    subsets, sizes, changes = [], [], []
    for k in range(len(groups) + 1):
        for subset in itertools.combinations(groups, k):
            names = [n for group in subset for n in group]
            subsets.append(tuple(names))
            sizes.append(k)
            changes.append({n: choices.loc[n, "new"] for n in names})
    table = parameter_table(changes, design)
    out = evaluate_rows(tuple(table.columns), table.to_numpy(), configurations, design.reading, objective=False)
    f, z, ts = out[:, :, 2], out[:, :, 3] * 100, out[:, :, 1]
    f_rise = (f / f[0] - 1) * 100
    z_rise = z - z[0]
    rms_f = np.sqrt(np.mean((f_rise - thesis_f) ** 2, axis=1))
    rms_z = np.sqrt(np.mean((z_rise - thesis_z) ** 2, axis=1))
    frame = pd.DataFrame({"choices": [", ".join(s) if s else "(none)" for s in subsets],
                          "n_choices": sizes,
                          "mean_settling_time_s": ts.mean(axis=1),
                          "change_pct": (ts.mean(axis=1) / ts[0].mean() - 1) * 100,
                          "rms_frequency_rise_difference_pct": rms_f,
                          "rms_damping_rise_difference_pp": rms_z,
                          "rms_difference": np.sqrt((rms_f**2 + rms_z**2) / 2)})
    return frame.sort_values("rms_difference").reset_index(drop=True)


# --------------------------------------------------------------------------------------
# Time responses for the figures (4.8, 4.9, 4.15, 4.16)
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
    frames = []
    for label, case in cases.items():
        result = evaluate(case["design"], case.get("configuration", 4), force_n=case.get("force_n"))
        response = result.response(result.time_grid(t_step_s))
        for component in components:
            if component == "force":
                u = result.force_direction @ response.displacement
            elif component in _COMPONENTS:
                u = response.displacement[_COMPONENTS[component]]
            else:
                raise ValueError(f"component = {component!r} is not one of x, y, z, force")
            frames.append(pd.DataFrame({"case": label, "component": component,
                                        "time_s": response.time_s, "displacement_mm": u * 1e3}))
    return pd.concat(frames, ignore_index=True)


def case_summary(cases: Mapping[str, Mapping]) -> pd.DataFrame:
    """S, settling time, first frequency, damping ratio and static deflection of each case
    of :func:`displacement_responses` (indexed by label)."""
    rows = []
    for label, case in cases.items():
        r = evaluate(case["design"], case.get("configuration", 4), force_n=case.get("force_n"))
        rows.append({"case": label, "objective_s_mm": objective_s_mm(r), "settling_time_s": r.settling_time_s,
                     "first_frequency_hz": r.first_frequency_hz, "damping_ratio": r.first_damping_ratio,
                     "static_deflection_mm": r.static_deflection_mm})
    return pd.DataFrame(rows).set_index("case")
