"""The batch engine: many designs, in many configurations, with the thesis's measures.

A *parameter table* holds one design per row and one column per design variable (SI
units, every name of :func:`~microscope_support.design.variable_names`).
:func:`evaluate_parameter_table` evaluates every row in every requested configuration of
Table 2.1 and returns a tidy table of :data:`MEASURES`; :func:`evaluate_rows` is the same
as a pure function of plain arrays (module level, so that a sweep can be split into
chunks and handed to worker processes unchanged).

The measures are those of :func:`~microscope_support.dynamics.evaluation.evaluate`: the
objective S of eq. 2.1.2, the 2 % settling time of eq. 1.4.1 from the first underdamped
mode, that mode's undamped natural frequency and damping ratio, and the static deflection
of the microscope along the held force. The vectorised kernel (:func:`batch_measures`)
computes them for a whole block of designs with stacked numpy arrays -- the generated
model functions compiled for arrays (:func:`vectorised_model`), one batched eigenvalue
problem, and S by modal superposition at only the output times S sums
(:func:`batch_objective_s_mm`). ``tests/test_studies.py`` checks every measure against
``evaluate()`` on random designs (to 1e-9 relative).

Where a measure is not defined for a design (no underdamped mode, so eq. 1.4.1 has no first
mode; a static deflection beyond the linear range, :mod:`microscope_support.validity`, for S
and the static deflection) the engine returns NaN for that row, never an exception: a book page shows it as
"not defined". Bad input (an unknown variable, a value outside its allowed range, a
configuration that is not in Table 2.1, a zero force) raises the package's own error,
naming the row, the variable and the allowed values.

:func:`release_objective_s_mm` is the same fast S for one
:class:`~microscope_support.dynamics.evaluation.Result`.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np
import pandas as pd

from microscope_support import design as design_module
from microscope_support.design import Design, DesignError, variable_names
from microscope_support.dynamics import analysis
from microscope_support.dynamics.analysis import ModelError
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.dynamics.objective import batch_objective_s_mm, objective_window_times, release_objective_s_mm
from microscope_support.model.matrices import check_configurations
from microscope_support.dynamics.findings import LINEAR_ROTATION_LIMIT_RAD

__all__ = [
    "MEASURES",
    "MEASURE_UNITS",
    "BATCH_SIZE_S",
    "check_parameter_rows",
    "design_from_row",
    "evaluate_rows",
    "evaluate_parameter_table",
    "release_objective_s_mm",
    "objective_window_times",
    "vectorised_model",
    "batch_measures",
    "batch_objective_s_mm",
]

#: Unit of each measure (the damping ratio is a fraction, not a percentage).
MEASURE_UNITS = {
    "objective_s_mm": "mm",
    "settling_time_s": "s",
    "first_frequency_hz": "Hz",
    "damping_ratio": "1",
    "static_deflection_mm": "mm",
}

#: The measures every evaluated design reports (one column each in the results), in order.
MEASURES = tuple(MEASURE_UNITS)

#: Designs per stacked evaluation of S (bounds the memory of the complex modal arrays).
BATCH_SIZE_S = 32

_RELATIVE_TRIANGLE_TOLERANCE = 1e-12


# --------------------------------------------------------------------------------------
# Checked rows
# --------------------------------------------------------------------------------------


def _inertia_triples(names: Sequence[str]) -> list[tuple[str, str, str]]:
    """The (Ixx, Iyy, Izz) columns of each link, from the variable names (``1-Ixx`` ...)."""
    column = set(names)
    return [
        (f"{body}-Ixx", f"{body}-Iyy", f"{body}-Izz")
        for body in sorted({n.split("-")[0] for n in names if n.endswith("-Ixx")})
        if {f"{body}-Iyy", f"{body}-Izz"} <= column
    ]


def _row_error(names: Sequence[str], row: np.ndarray, index: int, reading: str) -> DesignError:
    """The error :class:`Design` raises for one row, prefixed with the row number."""
    try:
        Design(dict(zip(names, (float(v) for v in row))), reading)
    except DesignError as error:
        return DesignError(f"parameter table row {index}: {error}")
    return DesignError(f"parameter table row {index} is not a valid design")


def check_parameter_rows(names: Sequence[str], values: np.ndarray, reading: str = "literal") -> None:
    """The checks of :class:`~microscope_support.design.Design`, vectorised over rows.

    Every variable must be a column (and no other name), every value inside its allowed
    range, and the principal inertias of each link must satisfy the triangle inequality.
    A row that fails is handed to ``Design`` itself, so a bad table raises the same
    :class:`~microscope_support.design.DesignError` (naming the variable, the value and
    the allowed range; a close match for a misspelt name) as ``Design`` would, prefixed
    with the row.

    Parameters
    ----------
    names : sequence of str
        Column names.
    values : (n, len(names)) array
        One design per row, SI units.
    reading : {"literal", "updated"}
        The reading the designs belong to.
    """
    names = tuple(names)
    values = np.atleast_2d(np.asarray(values, dtype=float))
    if values.shape[1] != len(names):
        raise DesignError(f"parameter table has {values.shape[1]} value columns for {len(names)} names")
    known = variable_names()
    unknown = [n for n in names if n not in known]
    if unknown:
        if values.shape[0]:
            raise _row_error(names, values[0], 0, reading)
        raise DesignError(f"unknown design variable(s) {unknown} in the parameter table")
    missing = [n for n in known if n not in names]
    if missing:
        raise DesignError(f"parameter table is missing variable(s) {missing}")
    bad = np.zeros(values.shape[0], dtype=bool)
    for j, name in enumerate(names):
        low, high, low_open, high_open, _ = design_module.allowed_range(name)
        column = values[:, j]
        ok = np.isfinite(column)
        ok &= (column > low) if low_open else (column >= low)
        ok &= (column < high) if high_open else (column <= high)
        bad |= ~ok
    position = {n: j for j, n in enumerate(names)}
    for triple in _inertia_triples(names):
        a, b, c = (values[:, position[n]] for n in triple)
        factor = 1 + _RELATIVE_TRIANGLE_TOLERANCE
        bad |= (a > (b + c) * factor) | (b > (a + c) * factor) | (c > (a + b) * factor)
    if np.any(bad):
        row = int(np.nonzero(bad)[0][0])
        raise _row_error(names, values[row], row, reading)


def design_from_row(values, reading: str = "literal", names: Sequence[str] | None = None) -> Design:
    """A validated :class:`~microscope_support.design.Design` of one row of a parameter table.

    Parameters
    ----------
    values : mapping name -> value, or sequence of values
        The row; a sequence needs ``names``.
    reading : {"literal", "updated"}
    names : sequence of str, optional
        Column names of a sequence ``values``.
    """
    if names is not None:
        values = dict(zip(names, values))
    return Design({name: float(values[name]) for name in variable_names()}, reading)


# --------------------------------------------------------------------------------------
# The batch kernel
# --------------------------------------------------------------------------------------
#
# The same computation as evaluate() (model.stand_matrices, analysis.state_matrix,
# Result's first underdamped mode, static deflection, and analysis.load_response for S),
# done for a whole block of designs with stacked numpy arrays.


def vectorised_model() -> dict:
    """The generated mass matrix and point Jacobians compiled for arrays of designs
    (:func:`~microscope_support.model.codegen.vectorised_functions`, cached)."""
    from microscope_support.model import codegen

    return codegen.vectorised_functions()


def batch_measures(
    functions: dict,
    names: Sequence[str],
    values: np.ndarray,
    configuration: int,
    with_s: bool,
    force_n,
    load,
    t_end_s: float = 20.0,
    t_step_s: float = 0.02,
) -> np.ndarray:
    """:data:`MEASURES` of one configuration for a block of designs, shape (n, len(MEASURES)).

    ``functions`` is :func:`vectorised_model`; ``values`` the checked rows (columns
    ``names``); ``with_s`` whether to compute S (else NaN); ``force_n`` the force at the
    microscope [N] (None: each row's Fx, Fy, Fz). Where the first underdamped mode is not
    defined (no underdamped mode) or not for eq. 1.4.1 (a damping ratio of 0), the settling
    time, frequency and damping ratio are NaN (S and the static deflection are still
    computed); :func:`evaluate_rows` evaluates those rows one by one.

    Parameters
    ----------
    functions : dict
        The generated numeric functions (:func:`~microscope_support.model.codegen.vectorised_functions`).
    names : sequence of str
        The design variables of the columns of ``values``.
    values : (n, len(names)) array
        The designs, one per row (SI units).
    configuration : int
        A configuration of Table 2.1.
    with_s : bool
        Compute S too.
    force_n : sequence of 3 float or None
        The held force [N] (None: each design's Fx, Fy, Fz).
    load : StepLoad
        The load factor over time.
    t_end_s, t_step_s : float
        End and output step of the simulated response [s].
    """
    from microscope_support.model.matrices import POINTS, configuration_angles
    from microscope_support.model.naming import DAMPING_NAMES, PARAMETER_NAMES, STIFFNESS_NAMES

    n = values.shape[0]
    column = {name: values[:, j] for j, name in enumerate(names)}
    angles = configuration_angles(configuration)
    params = [np.full(n, angles[p]) if p in angles else column[p] for p in PARAMETER_NAMES]
    mass = functions["mass_matrix"](*params)  # (n, 12, 12)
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
    modal = np.any(complex_, axis=1) & (zeta > 0) & (zeta < 1)
    if force_n is None:
        force = np.stack([column["Fx"], column["Fy"], column["Fz"]], axis=1)
    else:
        force = np.broadcast_to(np.asarray(force_n, dtype=float), (n, 3))
    norm = np.linalg.norm(force, axis=1)
    ok = norm > 0
    modal &= ok
    with np.errstate(divide="ignore", invalid="ignore"):
        out[:, 1] = np.where(modal, -np.log(0.02 * np.sqrt(1 - zeta**2)) / (zeta * wn), np.nan)
        out[:, 2] = np.where(modal, wn / (2 * np.pi), np.nan)
        out[:, 3] = np.where(modal, zeta, np.nan)
    direction = force / np.where(norm > 0, norm, 1.0)[:, None]
    load_vector = np.einsum("nij,ni->nj", jac, force)  # J^T F
    static_q = load_vector / k
    # The linear range (microscope_support.validity): beyond it S and the static deflection
    # are not defined (NaN); the modal measures do not depend on the force's size and stay.
    # (The peak of eq. 2.1.1's load factor is 1.)
    linear = ok & (np.max(np.abs(static_q), axis=1) <= LINEAR_ROTATION_LIMIT_RAD)
    out[:, 4] = np.where(linear, np.einsum("ni,nij,nj->n", direction, jac, static_q) * 1e3, np.nan)
    if with_s:
        assert vec is not None  # eig, not eigvals, when S is wanted
        output_row = np.einsum("ni,nij->nj", direction, jac)
        s = np.empty(n)
        for lo in range(0, n, BATCH_SIZE_S):
            sl = slice(lo, lo + BATCH_SIZE_S)
            s[sl] = batch_objective_s_mm(
                lam[sl], vec[sl], mass[sl], load_vector[sl], output_row[sl], load, t_end_s, t_step_s
            )
        out[:, 0] = np.where(linear, s, np.nan)
    out[~ok] = np.nan
    return out


def _check_force(names: Sequence[str], values: np.ndarray, force_n) -> None:
    if force_n is not None:
        force = np.asarray(force_n, dtype=float).reshape(-1)
        if force.shape != (3,) or not np.all(np.isfinite(force)) or not np.any(force):
            raise DesignError(f"force_n = {force_n!r} must be three finite components (Fx, Fy, Fz) in N, not all zero")
        return
    columns = [list(names).index(f) for f in ("Fx", "Fy", "Fz")]
    zero = ~np.any(values[:, columns] != 0, axis=1)
    if np.any(zero):
        row = int(np.nonzero(zero)[0][0])
        raise DesignError(
            f"parameter table row {row}: the force (Fx, Fy, Fz) is zero; give a non-zero force (or force_n) [N]"
        )


def _check_objective(objective, configurations) -> set:
    if isinstance(objective, (bool, np.bool_)):
        return set(configurations) if objective else set()
    try:
        chosen = {int(c) for c in objective}
    except TypeError:
        raise ValueError(
            f"objective = {objective!r} must be True, False or a collection of configuration numbers"
        ) from None
    check_configurations(tuple(chosen) or None)
    return chosen


def evaluate_rows(
    names: Sequence[str],
    values: np.ndarray,
    configurations=None,
    reading: str = "literal",
    objective=True,
    force_n: Sequence[float] | None = None,
    vectorised: bool = True,
) -> np.ndarray:
    """Evaluate designs given as rows of plain numbers: the pure kernel of the engine.

    Parameters
    ----------
    names : sequence of str
        Column names: every variable of :func:`~microscope_support.design.variable_names`.
    values : (n, len(names)) array
        One design per row, SI units.
    configurations : int or sequence of int, optional
        Table 2.1 numbers (default: all of ``data/configurations.csv``).
    reading : str
        Reading of the designs (``"literal"`` or ``"updated"``).
    objective : bool or collection of int
        Compute S (eq. 2.1.2), about 4x the cost of the modal measures; NaN where not
        computed. True: in every configuration; a collection: only in those configurations.
    force_n : (3,) sequence, optional
        Force at the microscope [N]; default each design's (Fx, Fy, Fz).
    vectorised : bool
        Evaluate the block with stacked arrays (default); False calls
        :func:`~microscope_support.dynamics.evaluation.evaluate` design by design (the
        reference). Rows the vectorised path cannot take are evaluated one by one.

    Returns
    -------
    (n, len(configurations), len(MEASURES)) array
        The measures of :data:`MEASURES` in that order; NaN where a measure is not defined
        for the design: without an underdamped mode eq. 1.4.1 has no first mode, so the
        settling time, frequency and damping ratio are NaN (with ``vectorised=True`` S and
        the static deflection are still given; the reference path gives NaN for them too).
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    names = tuple(names)
    configurations = check_configurations(configurations)
    check_parameter_rows(names, values, reading)
    _check_force(names, values, force_n)
    with_s = _check_objective(objective, configurations)
    out = np.full((values.shape[0], len(configurations), len(MEASURES)), np.nan)
    functions = vectorised_model() if vectorised else None
    if functions is not None:
        from microscope_support.model.loads import thesis_load

        load = thesis_load()
        for k, configuration in enumerate(configurations):
            try:
                out[:, k, :] = batch_measures(
                    functions, names, values, configuration, configuration in with_s, force_n, load
                )
            except ModelError:
                # One design of the block cannot be analysed in double precision: the block's
                # rows are evaluated one by one below (that design's row stays not defined).
                out[:, k, :] = np.nan
    todo = (
        np.nonzero(np.isnan(out[:, :, 1:]).any(axis=(1, 2)))[0] if functions is not None else np.arange(values.shape[0])
    )
    for i in todo:
        design = design_from_row(values[i], reading, names)
        for k, configuration in enumerate(configurations):
            if functions is not None and not np.isnan(out[i, k, 1:]).any():
                continue
            try:
                result = evaluate(design, configuration, force_n=force_n)
            except ModelError:
                # The design cannot be analysed in double precision: nothing is defined.
                out[i, k, :] = np.nan
                continue
            except DesignError:
                # The row was checked above: what evaluate() refuses here is a design
                # without an underdamped mode, for which eq. 1.4.1 is not defined; the
                # vectorised path's S and static deflection stay.
                out[i, k, 1:4] = np.nan
                continue
            out[i, k, 1] = result.settling_time_s
            out[i, k, 2] = result.first_frequency_hz
            out[i, k, 3] = result.first_damping_ratio
            if not result.within_linear_range:
                # S and the static deflection are not defined beyond the linear range.
                out[i, k, [0, 4]] = np.nan
                continue
            out[i, k, 4] = result.static_deflection_mm
            out[i, k, 0] = result.objective_s_mm if configuration in with_s else np.nan
    return out


def _show_progress(progress) -> bool:
    if progress is None or progress == "auto":
        return bool(getattr(sys.stderr, "isatty", lambda: False)())
    if isinstance(progress, bool):
        return progress
    raise ValueError(f"progress = {progress!r} must be True, False or 'auto' (on when stderr is a terminal)")


def _check_positive_int(name: str, value, allow_all: bool = False) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or value == 0
        or value < (-1 if allow_all else 1)
    ):
        raise ValueError(f"{name} = {value!r} must be a positive integer" + (" or -1 (all cores)" if allow_all else ""))
    return int(value)


def evaluate_parameter_table(
    parameters: pd.DataFrame,
    configurations=None,
    *,
    reading: str = "literal",
    objective=True,
    force_n: Sequence[float] | None = None,
    n_jobs: int = 1,
    chunk_size: int = 64,
    progress="auto",
    client=None,
) -> pd.DataFrame:
    """Evaluate every design (row) of a parameter table in every configuration.

    Parameters
    ----------
    parameters : pandas.DataFrame
        One row per design; columns: every design variable. Extra columns are not allowed
        (keep study labels in a separate frame).
    configurations : int or sequence of int, optional
        Table 2.1 numbers (default: all of ``data/configurations.csv``).
    reading : {"literal", "updated"}
    objective : bool or collection of int
        Compute S (eq. 2.1.2): in every configuration (True), none (False) or the
        configurations given. The modal measures cost ~0.2 ms a design and
        configuration, S about 0.6 ms more.
    force_n : (3,) sequence, optional
        Force at the microscope [N] (default the designs' Fx, Fy, Fz).
    n_jobs : int
        Worker processes (joblib); 1 runs in this process, -1 uses every core. Inside
        ``with joblib.parallel_config(backend="dask"):`` the joblib tasks go to Dask.
    chunk_size : int
        Designs per task (the same chunks for every executor, so the same results bit for
        bit; on a cluster use hundreds to thousands).
    client : dask.distributed.Client, optional
        Run the chunks on this Dask cluster (:func:`microscope_support.parallel.map_chunks`).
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
    n_jobs = _check_positive_int("n_jobs", n_jobs, allow_all=True)
    chunk_size = _check_positive_int("chunk_size", chunk_size)
    configurations = check_configurations(configurations)
    names = tuple(parameters.columns)
    values = parameters.to_numpy(dtype=float)
    check_parameter_rows(names, values, reading)
    _check_force(names, values, force_n)
    _check_objective(objective, configurations)
    show = _show_progress(progress)
    chunks = [values[i : i + chunk_size] for i in range(0, len(values), chunk_size)]
    from microscope_support.parallel import imap_chunks  # the executors (serial, joblib, Dask)

    results_iter = imap_chunks(
        evaluate_rows,
        chunks,
        args=(names, configurations, reading, objective, force_n),
        chunk_argument=1,
        n_jobs=n_jobs,
        client=client,
    )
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
