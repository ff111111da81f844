"""A real optimisation of the stand (beyond the thesis, which did not run one, section 6.1).

Minimise the mean 2 % settling time (eq. 1.4.1) over the six configurations of Table 2.1
within the practical ranges of section 4.3 (``practical_min``/``practical_max`` of
``data/design_variables.csv``), under the constraints of section 2.1.6 and the
robustness requirement of section 1.4:

- eq. 2.1.3: total mass M1 + M2 + M3 + M4 + Mmic not above the initial total;
- eqs. 2.1.4 and 2.1.5: the microscope (point D) stays where it is (horizontal and
  vertical reach in configuration 4) -- automatically true while the lengths are fixed,
  imposed as equality constraints as soon as a length or the Support's inclination is free;
- "Robustness: A stiff structure" (section 1.4, and section 4.3 on joints B and C): the
  static deflection at the microscope in every configuration not above the initial one.

Free variables are the Table 4.2 variables with ``practical_min < practical_max``; the
others keep their value (the lengths and dampings have a practical range of one value;
masses and inertias have none in section 4.3). The microscope mass is not a design
choice (its modules set 9-12 kg, section 4.3): it is fixed at the design's value, or
treated as scenarios over which the objective is averaged (``microscope_masses_kg``).

Method: multi-start SLSQP (seeded Latin-hypercube starts plus the initial design) on the
variables scaled to [0, 1], with forward-difference gradients of the objective and all
constraints from one batch of evaluations; or, as a check, ``scipy.optimize.
differential_evolution`` with the same constraints.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import optimize
from scipy.stats import qmc

from microscope_support import design as design_module
from microscope_support.design import Design, DesignError, load_design
from microscope_support.dynamics import metrics
from microscope_support.dynamics.engine import check_parameter_rows, design_from_row, evaluate_rows
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.dynamics.performance import mean_settling_time_s
from microscope_support.model.matrices import check_configurations
from microscope_support import parallel
from microscope_support.studies.sweeps import (
    microscope_reach_m,
    redistribution_table,
    study_range,
    study_variables,
    total_mass_kg,
    with_ties,
)

__all__ = [
    "ACTIVE_TOLERANCE",
    "GEOMETRY_VARIABLES",
    "practical_bounds",
    "SettlingTimeProblem",
    "OptimisationResult",
    "minimise_settling_time",
    "variant_bounds",
    "optimisation_variants",
    "microscope_mass_changes_pct",
]

#: Relative tolerance for calling a bound or an inequality constraint active.
ACTIVE_TOLERANCE = 1e-4

#: Variables whose change moves point D (eqs. 2.1.4, 2.1.5).
GEOMETRY_VARIABLES = ("L1", "L2", "L3", "L4", "support_inclination")


def practical_bounds(
    design: Design | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    exclude: Sequence[str] = ("Mmic",),
) -> pd.DataFrame:
    """The free variables of the optimisation and their bounds.

    Parameters
    ----------
    design : Design, optional
        The initial design (default Table 2.2). A practical range that does not contain
        the design's value is widened to include it (noted in ``source``); given
        ``bounds`` must contain it.
    bounds : mapping name -> (low, high), optional
        Bounds that replace or add to the practical ranges (e.g. the Arm and Yoke masses
        of Table 4.7); names must be Table 4.2 variables (the leader of a tie).
    exclude : sequence of str
        Variables kept fixed although they have a range (default the microscope mass).

    Returns
    -------
    pandas.DataFrame
        Indexed by name: ``initial, lower, upper, source``.
    """
    design = design or load_design()
    table = study_variables()
    rows = {}
    for name, row in table.iterrows():
        low, high = row["practical_min"], row["practical_max"]
        if name in exclude or not (np.isfinite(low) and np.isfinite(high)) or not high > low:
            continue
        rows[name] = {"lower": float(low), "upper": float(high), "source": "section 4.3 (practical range)"}
    for name, pair in (bounds or {}).items():
        if name not in table.index:
            raise ValueError(
                f"bounds: {name!r} is not a Table 4.2 study variable (leader of a tie); allowed: {list(table.index)}"
            )
        try:
            low, high = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(f"bounds[{name!r}] = {pair!r} must be a pair (low, high)") from None
        if not (math.isfinite(low) and math.isfinite(high) and high > low):
            raise ValueError(f"bounds[{name!r}] = ({low}, {high}) must be finite with low < high")
        for value in (low, high):
            design.with_values({name: value})  # the design's own check of the value
        rows[name] = {"lower": low, "upper": high, "source": "given bounds"}
    frame = pd.DataFrame.from_dict(rows, orient="index")
    frame.index.name = "name"
    frame.insert(0, "initial", [design[n] for n in frame.index])
    outside = frame[(frame["initial"] < frame["lower"]) | (frame["initial"] > frame["upper"])]
    given = [n for n in outside.index if n in (bounds or {})]
    if given:
        raise ValueError(
            f"the initial design lies outside the given bounds of {given}: "
            f"{outside.loc[given, ['initial', 'lower', 'upper']].to_dict('index')}"
        )
    # A design with overrides may lie outside a practical range: widen that range to include
    # it, so that the initial design is a feasible start (and say so).
    for name in outside.index:
        frame.loc[name, "lower"] = min(frame.loc[name, "lower"], frame.loc[name, "initial"])
        frame.loc[name, "upper"] = max(frame.loc[name, "upper"], frame.loc[name, "initial"])
        frame.loc[name, "source"] += "; widened to include the design's value"
    return frame


class SettlingTimeProblem:
    """Mean settling time and constraints of a design as functions of scaled variables.

    ``x`` in [0, 1]^n maps to ``lower + x (upper - lower)``; tied variables follow. The
    ``*_batch`` methods take many points at once (rows of ``X``) and evaluate them with
    the vectorised engine (:func:`~.studies.evaluate_rows`).

    Parameters
    ----------
    design : Design, optional
        The initial design (default Table 2.2).
    configurations : sequence of int, optional
        Table 2.1 numbers the settling time is averaged over (default all).
    bounds : mapping of str to (float, float), optional
        (lower, upper) per free variable [SI] (default the practical ranges, :func:`practical_bounds`).
    microscope_masses_kg : sequence of float, optional
        Microscope masses [kg] the mean also runs over (default the design's Mmic).
    exclude : sequence of str
        Variables kept fixed (default Mmic).
    n_jobs : int
        joblib worker processes for the batches.
    client : dask.distributed.Client, optional
        Run the batches on this Dask cluster.
    chunk_size : int
        Designs per task.
    """

    def __init__(
        self,
        design: Design | None = None,
        configurations=None,
        bounds: Mapping[str, tuple[float, float]] | None = None,
        microscope_masses_kg: Sequence[float] | None = None,
        exclude: Sequence[str] = ("Mmic",),
        *,
        n_jobs: int = 1,
        client=None,
        chunk_size: int = parallel.DEFAULT_CHUNK_SIZE,
    ):
        parallel.executor_name(n_jobs, client)  # checks n_jobs and client
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
            raise ValueError(f"chunk_size = {chunk_size!r} must be a positive integer")
        self.n_jobs, self.client, self.chunk_size = n_jobs, client, int(chunk_size)
        self.design = design or load_design()
        self.configurations = check_configurations(configurations)
        self.bounds = practical_bounds(self.design, bounds, exclude)
        if self.bounds.empty:
            raise ValueError("no free variable: every practical range is a single value")
        self.names = tuple(self.bounds.index)
        self.lower = self.bounds["lower"].to_numpy()
        self.upper = self.bounds["upper"].to_numpy()
        if "Mmic" in self.names and microscope_masses_kg is not None:
            raise ValueError("Mmic cannot be both a free variable and a scenario")
        masses = (
            (self.design["Mmic"],) if microscope_masses_kg is None else tuple(float(m) for m in microscope_masses_kg)
        )
        if not masses:
            raise ValueError("microscope_masses_kg is empty")
        for m in masses:
            self.design.with_values(Mmic=m)  # the design's own check of the value
        self.microscope_masses_kg = masses
        self.initial_mass_kg = total_mass_kg(self.design)
        self.initial_reach_m = np.array(microscope_reach_m(self.design))
        followers = with_ties({n: 0.0 for n in self.names})
        self.moves_microscope = any(n in GEOMETRY_VARIABLES for n in followers)
        self._all_names = tuple(self.design.keys())
        self._base = self.design.as_series().to_numpy(dtype=float)
        self._targets = [[self._all_names.index(t) for t in with_ties({n: 0.0})] for n in self.names]
        self._mmic = self._all_names.index("Mmic")
        self.n_evaluations = 0
        x0 = self.scaled(self.initial_values())
        f0, static0 = self.measures_batch(x0[None, :])
        self.initial_static_mm = static0[0]
        self.initial_objective_s = float(f0[0])

    # --- mapping between scaled x and designs ---
    def initial_values(self) -> np.ndarray:
        return self.bounds["initial"].to_numpy()

    def scaled(self, values: np.ndarray) -> np.ndarray:
        """Scaled point x in [0, 1]^n of variable values.

        Parameters
        ----------
        values : (n,) array
            Values of the free variables (SI units).
        """
        return (np.asarray(values, dtype=float) - self.lower) / (self.upper - self.lower)

    def values(self, x: np.ndarray) -> np.ndarray:
        """Values of the free variables (SI units) at a scaled point.

        Parameters
        ----------
        x : (n,) array
            Scaled point (clipped to [0, 1]).
        """
        return self.lower + np.clip(np.asarray(x, dtype=float), 0.0, 1.0) * (self.upper - self.lower)

    def changes(self, x: np.ndarray) -> dict[str, float]:
        """The design changes (name -> value, tied variables included) at a scaled point.

        Parameters
        ----------
        x : (n,) array
            Scaled point.
        """
        return with_ties(dict(zip(self.names, self.values(x))))

    def rows(self, x_batch: np.ndarray, microscope_mass_kg: float | None = None) -> np.ndarray:
        """Full design rows (n, all variables) for scaled points (n, free variables).

        Parameters
        ----------
        x_batch : (m, n) array
            Scaled points, one per row.
        microscope_mass_kg : float, optional
            Mmic of the rows [kg] (default the design's).
        """
        x_batch = np.atleast_2d(x_batch)
        rows = np.tile(self._base, (x_batch.shape[0], 1))
        values = self.values(x_batch)
        for j, targets in enumerate(self._targets):
            for t in targets:
                rows[:, t] = values[:, j]
        if microscope_mass_kg is not None:
            rows[:, self._mmic] = microscope_mass_kg
        return rows

    def design_at(self, x: np.ndarray, microscope_mass_kg: float | None = None) -> Design:
        """The design at scaled point ``x``.

        Parameters
        ----------
        x : (n,) array
            Scaled point.
        microscope_mass_kg : float, optional
            Mmic of the design [kg] (default the design's).
        """
        row = self.rows(np.asarray(x)[None, :], microscope_mass_kg)
        check_parameter_rows(self._all_names, row, self.design.reading)
        return design_from_row(row[0], self.design.reading, self._all_names)

    # --- measures ---
    def measures_batch(self, x_batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(mean settling time [s] (n,), static deflection [mm] (n, configurations)) at the
        rows of ``x_batch``; the mean runs over configurations and microscope masses.

        Parameters
        ----------
        x_batch : (m, n) array
            Scaled points, one per row.
        """
        x_batch = np.atleast_2d(x_batch)
        n = x_batch.shape[0]
        rows = np.vstack([self.rows(x_batch, m) for m in self.microscope_masses_kg])
        # The batch (a population, a gradient stencil) in fixed chunks, whatever the executor:
        # serial, joblib and Dask runs then evaluate the same chunks and agree bit for bit.
        out = parallel.concatenate(
            parallel.map_chunks(
                evaluate_rows,
                parallel.split_rows(rows, self.chunk_size),
                args=(self._all_names, self.configurations, self.design.reading),
                kwargs={"objective": False},
                chunk_argument=1,
                n_jobs=self.n_jobs,
                client=self.client,
            )
        )
        times = out[:, :, 1].reshape(len(self.microscope_masses_kg), n, len(self.configurations))
        self.n_evaluations += rows.shape[0]
        return times.mean(axis=(0, 2)), out[:n, :, 4]

    def objective(self, x: np.ndarray) -> float:
        """Mean settling time [s] at a scaled point.

        Parameters
        ----------
        x : (n,) array
            Scaled point.
        """
        return float(self.measures_batch(np.asarray(x)[None, :])[0][0])

    def constraints_batch(self, x_batch: np.ndarray, static: np.ndarray) -> dict[str, np.ndarray]:
        """Inequality constraints (>= 0 feasible) and equality constraints (= 0), per row.

        ``mass``: (initial total - total) / initial total (eq. 2.1.3), (n, 1);
        ``static``: 1 - deflection / initial deflection, per configuration (section 1.4);
        ``reach``: (horizontal, vertical) position of D minus the initial [m] (eqs.
        2.1.4-5), (n, 2); computed from the kinematics only when a free variable can move D.

        Parameters
        ----------
        x_batch : (m, n) array
            Scaled points, one per row.
        static : (m, configurations) array
            Static deflections [mm] of the rows (:meth:`measures_batch`).
        """
        rows = self.rows(x_batch)
        masses = rows[:, [self._all_names.index(n) for n in ("M1", "M2", "M3", "M4", "Mmic")]].sum(axis=1)
        if self.moves_microscope:
            reach = (
                np.array([microscope_reach_m(design_from_row(r, self.design.reading, self._all_names)) for r in rows])
                - self.initial_reach_m
            )
        else:
            reach = np.zeros((rows.shape[0], 2))
        return {
            "mass": ((self.initial_mass_kg - masses) / self.initial_mass_kg)[:, None],
            "static": 1.0 - static / self.initial_static_mm,
            "reach": reach,
        }

    def constraint_values(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`constraints_batch` at one point.

        Parameters
        ----------
        x : (n,) array
            Scaled point.
        """
        x = np.asarray(x)[None, :]
        static = self.measures_batch(x)[1]
        return {k: v[0] for k, v in self.constraints_batch(x, static).items()}


@dataclass
class OptimisationResult:
    """Outcome of :func:`minimise_settling_time`.

    Attributes
    ----------
    design : Design
        The optimum (validated through ``Design.with_values``).
    variables : DataFrame
        Per free variable: ``initial, lower, upper, optimum, change_pct, active`` ("lower",
        "upper" or ""), ``revert_change_s``: how much the mean settling time rises if
        that variable alone goes back to its initial value, and, for a variable on a bound,
        ``relaxed_bound`` (that bound moved outward by 10 % of its value) and
        ``relaxed_change_s`` (the mean settling time's change [s] with the variable moved
        there, the others at the optimum; NaN where the relaxed bound leaves the model's
        allowed range) and ``relaxed_feasible`` (whether that point meets the constraints).
    constraints : DataFrame
        Per constraint: ``value, limit, slack, active`` (mass [kg], static deflection per
        configuration [mm], reach [m]).
    performance : DataFrame
        Per configuration (and microscope mass): initial and optimum settling time, first
        frequency, damping ratio, static deflection, from a fresh ``evaluate`` of both.
    initial_mean_settling_time_s, mean_settling_time_s, change_pct : float
    starts : DataFrame
        Every start: its objective, success and message.
    n_evaluations : int
        Designs evaluated (each in every configuration and microscope mass).
    seconds : float
        Wall time [s].
    method : str
        The optimiser (``"slsqp"`` or ``"differential_evolution"``).
    microscope_masses_kg : tuple of float
        The microscope masses [kg] the mean settling time ran over.
    """

    design: Design
    variables: pd.DataFrame
    constraints: pd.DataFrame
    performance: pd.DataFrame
    initial_mean_settling_time_s: float
    mean_settling_time_s: float
    change_pct: float
    starts: pd.DataFrame
    n_evaluations: int
    seconds: float
    method: str
    microscope_masses_kg: tuple = field(default_factory=tuple)

    def active_bounds(self) -> list[str]:
        return [f"{n} at {a} bound" for n, a in self.variables["active"].items() if a]

    def active_constraints(self) -> list[str]:
        """Constraints a free variable can change and that hold with equality at the optimum."""
        return list(self.constraints.index[self.constraints["active"]])


def _gradient_batch(problem: SettlingTimeProblem, x: np.ndarray, step: float):
    """Objective and constraint values at x and their forward differences, from one
    batch of len(x) + 1 evaluations."""
    steps = np.where(x + step <= 1.0, step, -step)
    points = np.vstack([x, x + np.diag(steps)])
    f, static = problem.measures_batch(points)
    g = problem.constraints_batch(points, static)
    grads_f = (f[1:] - f[0]) / steps
    g0 = {k: v[0] for k, v in g.items()}
    grads = {k: ((v[1:] - v[0]) / steps[:, None]).T for k, v in g.items()}
    return float(f[0]), g0, grads_f, grads


class _Memo:
    """Caches the batch of :func:`_gradient_batch` at the last x (SLSQP asks separately)."""

    def __init__(self, problem: SettlingTimeProblem, step: float):
        self.problem, self.step, self.x, self.batch = problem, step, None, None

    def get(self, x):
        if self.x is None or not np.array_equal(x, self.x):
            self.x = np.array(x, dtype=float)
            self.batch = _gradient_batch(self.problem, self.x, self.step)
        return self.batch


def _slsqp(problem: SettlingTimeProblem, x0: np.ndarray, step: float, max_iterations: int):
    memo = _Memo(problem, step)
    constraints = [
        {"type": "ineq", "fun": lambda x: memo.get(x)[1]["mass"], "jac": lambda x: memo.get(x)[3]["mass"]},
        {"type": "ineq", "fun": lambda x: memo.get(x)[1]["static"], "jac": lambda x: memo.get(x)[3]["static"]},
    ]
    if problem.moves_microscope:
        constraints.append(
            {"type": "eq", "fun": lambda x: memo.get(x)[1]["reach"], "jac": lambda x: memo.get(x)[3]["reach"]}
        )
    return optimize.minimize(
        lambda x: memo.get(x)[0],
        x0,
        jac=lambda x: memo.get(x)[2],
        method="SLSQP",
        bounds=[(0.0, 1.0)] * x0.size,
        constraints=constraints,
        options={"maxiter": max_iterations, "ftol": 1e-10},
    )


def _feasible(problem: SettlingTimeProblem, x: np.ndarray, tolerance: float = 1e-9) -> bool:
    g = problem.constraint_values(x)
    return bool(
        np.all(g["mass"] >= -tolerance) and np.all(g["static"] >= -tolerance) and np.all(np.abs(g["reach"]) <= 1e-9)
    )


def minimise_settling_time(
    design: Design | None = None,
    *,
    configurations=None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    microscope_masses_kg: Sequence[float] | None = None,
    method: str = "slsqp",
    n_starts: int = 6,
    seed: int = 20170302,
    max_iterations: int = 100,
    gradient_step: float = 1e-6,
    de_population: int = 8,
    de_max_generations: int = 60,
    n_jobs: int = 1,
    client=None,
    chunk_size: int = parallel.DEFAULT_CHUNK_SIZE,
) -> OptimisationResult:
    """Minimise the mean settling time within the practical ranges (module docstring).

    Parameters
    ----------
    design : Design, optional
        Initial design (default Table 2.2, literal reading); also the reference of the
        mass, reach and static-deflection constraints.
    configurations : sequence of int, optional
        Table 2.1 configurations averaged (default all six).
    bounds : mapping, optional
        Extra or replaced bounds (see :func:`practical_bounds`).
    microscope_masses_kg : sequence of float, optional
        Microscope-mass scenarios averaged in the objective (e.g. ``(9, 12)``, section
        4.3); default: the design's Mmic only.
    method : {"slsqp", "differential_evolution"}
    n_starts : int
        SLSQP starts: the initial design and ``n_starts - 1`` Latin-hypercube points.
    seed : int
        Seed of the starts (or of differential evolution).
    max_iterations, gradient_step : SLSQP settings (gradient step in scaled units).
    de_population, de_max_generations : differential-evolution settings.
    n_jobs, client : int, dask.distributed.Client, optional
        Where each batch of designs (a population of differential evolution, the
        finite-difference stencil of an SLSQP gradient) is evaluated: in this process, on
        ``n_jobs`` joblib processes or on a Dask cluster
        (:func:`microscope_support.parallel.map_chunks`). The result is the same,
        bit for bit.
    chunk_size : int
        Designs (times microscope masses) per task; a batch smaller than this is one task.
    """
    if method not in ("slsqp", "differential_evolution"):
        raise ValueError(f"method = {method!r} is not 'slsqp' or 'differential_evolution'")
    if isinstance(n_starts, bool) or not isinstance(n_starts, (int, np.integer)) or n_starts < 1:
        raise ValueError(f"n_starts = {n_starts!r} must be a positive integer")
    start_time = time.perf_counter()
    problem = SettlingTimeProblem(
        design, configurations, bounds, microscope_masses_kg, n_jobs=n_jobs, client=client, chunk_size=chunk_size
    )
    x_initial = problem.scaled(problem.initial_values())
    starts = []
    if method == "slsqp":
        points = [x_initial]
        if n_starts > 1:
            sampler = qmc.LatinHypercube(d=len(problem.names), seed=seed)
            points += list(sampler.random(n_starts - 1))
        best = None
        for k, x0 in enumerate(points):
            res = _slsqp(problem, x0, gradient_step, max_iterations)
            x = np.clip(res.x, 0.0, 1.0)
            feasible = _feasible(problem, x)
            f = problem.objective(x)
            starts.append(
                {
                    "start": k,
                    "from": "initial design" if k == 0 else "Latin hypercube",
                    "mean_settling_time_s": f,
                    "feasible": feasible,
                    "success": bool(res.success),
                    "iterations": int(res.nit),
                    "message": str(res.message),
                }
            )
            if feasible and (best is None or f < best[0]):
                best = (f, x)
        if best is None:
            best = (problem.initial_objective_s, x_initial)
        x_best = best[1]
    else:
        n_reach = 2 if problem.moves_microscope else 0
        n_ineq = 1 + len(problem.configurations)

        def objective(x):  # x: (d, S), vectorised
            return problem.measures_batch(np.asarray(x).T)[0]

        def con(x):
            xt = np.atleast_2d(np.asarray(x).T)
            g = problem.constraints_batch(xt, problem.measures_batch(xt)[1])
            parts = [g["mass"], g["static"]] + ([g["reach"]] if problem.moves_microscope else [])
            return np.hstack(parts).T

        lower = np.zeros(n_ineq + n_reach)
        upper = np.concatenate([np.full(n_ineq, np.inf), np.zeros(n_reach)])
        res = optimize.differential_evolution(
            objective,
            [(0.0, 1.0)] * len(problem.names),
            constraints=optimize.NonlinearConstraint(con, lower, upper),
            seed=seed,
            popsize=de_population,
            maxiter=de_max_generations,
            tol=1e-8,
            polish=False,
            init="latinhypercube",
            x0=x_initial,
            vectorized=True,
            updating="deferred",
        )
        x_best = np.clip(res.x, 0.0, 1.0)
        # polish with SLSQP from the evolution's best point
        polished = _slsqp(problem, x_best, gradient_step, max_iterations)
        x_polished = np.clip(polished.x, 0.0, 1.0)
        if _feasible(problem, x_polished) and problem.objective(x_polished) <= problem.objective(x_best):
            x_best = x_polished
        if not _feasible(problem, x_best):
            x_best = x_initial
        starts.append(
            {
                "start": 0,
                "from": "differential evolution + SLSQP polish",
                "mean_settling_time_s": problem.objective(x_best),
                "feasible": _feasible(problem, x_best),
                "success": bool(res.success),
                "iterations": int(res.nit),
                "message": str(res.message),
            }
        )
    seconds = time.perf_counter() - start_time
    return _report(problem, x_best, pd.DataFrame(starts), seconds, method)


#: How far :func:`_relaxed_bounds` moves an active bound: 10 % of its value.
BOUND_RELAXATION = 0.10


def _relaxed_bounds(problem: SettlingTimeProblem, values: np.ndarray, active: np.ndarray, f_optimum: float):
    """Per free variable: its active bound moved outward by :data:`BOUND_RELAXATION` of the
    bound's value, the change of the mean settling time [s] with that variable alone moved
    there (the others at the optimum), and whether that point still meets the mass,
    static-deflection and reach constraints; NaN (None) for a variable off its bounds, or
    for a relaxed bound outside the variable's allowed range (then no model answer exists).

    A first-order answer to "what moves the optimum": re-optimising with the wider bound can
    only do better, so the change is an upper bound of the new optimum's change."""
    bound = np.full(len(values), np.nan)
    for j, side in enumerate(active):
        if side:
            limit = problem.lower[j] if side == "lower" else problem.upper[j]
            bound[j] = (
                limit - BOUND_RELAXATION * abs(limit) if side == "lower" else limit + BOUND_RELAXATION * abs(limit)
            )
            try:
                problem.design.with_values({problem.names[j]: bound[j]})
            except DesignError:
                bound[j] = np.nan
    change = np.full(len(values), np.nan)
    feasible = np.full(len(values), None, dtype=object)
    moved = np.flatnonzero(np.isfinite(bound))
    if moved.size:
        # A relaxed bound lies beyond the scaled box (problem.rows clips): set the raw values.
        x_optimum = problem.scaled(values)[None, :]
        blocks = []
        for mass in problem.microscope_masses_kg:
            rows = np.repeat(problem.rows(x_optimum, mass), moved.size, axis=0)
            for k, column in enumerate(moved):
                rows[k, problem._targets[column]] = bound[column]
            blocks.append(rows)
        out = evaluate_rows(
            problem._all_names, np.vstack(blocks), problem.configurations, problem.design.reading, objective=False
        )
        shape = (len(problem.microscope_masses_kg), moved.size, len(problem.configurations))
        times = out[:, :, 1].reshape(shape).mean(axis=(0, 2))
        change[moved] = times - f_optimum
        # The constraints of section 2.1.6 and 1.4 at the moved points (first mass scenario).
        rows = blocks[0]
        masses = rows[:, [problem._all_names.index(n) for n in ("M1", "M2", "M3", "M4", "Mmic")]].sum(axis=1)
        ok = masses <= problem.initial_mass_kg * (1 + ACTIVE_TOLERANCE)
        ok &= np.all(out[: moved.size, :, 4] <= problem.initial_static_mm * (1 + ACTIVE_TOLERANCE), axis=1)
        if problem.moves_microscope:
            reach = [microscope_reach_m(design_from_row(r, problem.design.reading, problem._all_names)) for r in rows]
            ok &= np.all(np.abs(np.array(reach) - problem.initial_reach_m) <= 1e-9, axis=1)
        feasible[moved] = ok
    return bound, change, feasible


def _report(
    problem: SettlingTimeProblem, x: np.ndarray, starts: pd.DataFrame, seconds: float, method: str
) -> OptimisationResult:
    values = problem.values(x)
    # Re-validate the optimum through the public API and re-evaluate it from scratch.
    optimum = problem.design.with_values(problem.changes(x))
    span = problem.upper - problem.lower
    active = np.where(
        values - problem.lower <= ACTIVE_TOLERANCE * span,
        "lower",
        np.where(problem.upper - values <= ACTIVE_TOLERANCE * span, "upper", ""),
    )
    variables = problem.bounds.assign(optimum=[optimum[n] for n in problem.names])
    variables["change_pct"] = (variables["optimum"] / variables["initial"] - 1) * 100
    variables["active"] = active
    # What each choice is worth at the optimum: the mean settling time with that one
    # variable set back to its initial value (a bound of a variable without effect is
    # reached arbitrarily; this column shows which bounds matter).
    reverted = np.tile(x, (len(problem.names), 1))
    x_initial = problem.scaled(problem.initial_values())
    reverted[np.arange(len(problem.names)), np.arange(len(problem.names))] = x_initial
    f_reverted = problem.measures_batch(reverted)[0]
    f_optimum = problem.objective(x)
    variables["revert_change_s"] = f_reverted - f_optimum
    relaxed = _relaxed_bounds(problem, values, active, f_optimum)
    variables["relaxed_bound"], variables["relaxed_change_s"], variables["relaxed_feasible"] = relaxed

    rows = []
    for mass in problem.microscope_masses_kg:
        d0 = problem.design.with_values(Mmic=mass)
        d1 = optimum.with_values(Mmic=mass)
        for c in problem.configurations:
            r0, r1 = evaluate(d0, c), evaluate(d1, c)
            rows.append(
                {
                    "microscope_mass_kg": mass,
                    "configuration": c,
                    "initial_settling_time_s": r0.settling_time_s,
                    "settling_time_s": r1.settling_time_s,
                    "initial_first_frequency_hz": r0.first_frequency_hz,
                    "first_frequency_hz": r1.first_frequency_hz,
                    "initial_damping_ratio_pct": 100 * r0.first_damping_ratio,
                    "damping_ratio_pct": 100 * r1.first_damping_ratio,
                    "initial_static_deflection_mm": r0.static_deflection_mm,
                    "static_deflection_mm": r1.static_deflection_mm,
                }
            )
    performance = pd.DataFrame(rows)
    initial_mean = float(performance["initial_settling_time_s"].mean())
    optimum_mean = float(performance["settling_time_s"].mean())

    static = performance[performance["microscope_mass_kg"] == problem.microscope_masses_kg[0]]
    crow = [
        {
            "constraint": "total mass (eq. 2.1.3) [kg]",
            "value": total_mass_kg(optimum),
            "limit": problem.initial_mass_kg,
            "kind": "<=",
        }
    ]
    for c, value, limit in zip(
        static["configuration"], static["static_deflection_mm"], static["initial_static_deflection_mm"]
    ):
        crow.append(
            {"constraint": f"static deflection, configuration {c} [mm]", "value": value, "limit": limit, "kind": "<="}
        )
    reach = microscope_reach_m(optimum)
    for label, value, limit in zip(("horizontal", "vertical"), reach, problem.initial_reach_m):
        crow.append(
            {
                "constraint": f"{label} reach of D (eq. 2.1.{4 if label == 'horizontal' else 5}) [m]",
                "value": value,
                "limit": float(limit),
                "kind": "==",
            }
        )
    constraints = pd.DataFrame(crow).set_index("constraint")
    # Which constraints a free variable can change at all (the others hold by construction).
    free = set(with_ties({n: 0.0 for n in problem.names}))
    groups = design_module.variable_table()["group"]
    free_groups = {groups.get(n, "geometry") for n in free}
    can_mass = bool(free & {"M1", "M2", "M3", "M4", "Mmic"})
    can_static = bool(free_groups & {"stiffness", "length", "geometry"})
    constraints["can_change"] = [can_mass] + [can_static] * len(static) + [problem.moves_microscope] * 2
    constraints["slack"] = np.where(
        constraints["kind"] == "<=",
        constraints["limit"] - constraints["value"],
        -np.abs(constraints["limit"] - constraints["value"]),
    )
    constraints["active"] = constraints["can_change"] & np.where(
        constraints["kind"] == "==", True, constraints["slack"] <= ACTIVE_TOLERANCE * np.abs(constraints["limit"])
    )
    return OptimisationResult(
        design=optimum,
        variables=variables,
        constraints=constraints,
        performance=performance,
        initial_mean_settling_time_s=initial_mean,
        mean_settling_time_s=optimum_mean,
        change_pct=metrics.relative_change_pct(optimum_mean, initial_mean),
        starts=starts,
        n_evaluations=problem.n_evaluations,
        seconds=seconds,
        method=method,
        microscope_masses_kg=problem.microscope_masses_kg,
    )


def variant_bounds(design: Design) -> dict[str, dict[str, tuple[float, float]]]:
    """The bounds of the variants of :func:`optimisation_variants`.

    Parameters
    ----------
    design : Design
        The design the ranges are taken about.

    Returns
    -------
    dict
        ``"soft"``: the joint B and C stiffnesses over their study ranges
        (:func:`~microscope_support.studies.sweeps.study_range`, so they may also fall);
        ``"mass"``: the Arm and Yoke masses over the mass redistribution grid
        (:func:`~microscope_support.studies.sweeps.redistribution_table`, 1 kg steps about
        the design). Name -> (low, high).
    """
    soft = {n: study_range(n, design) for n in ("TBx", "TBy", "TBz", "TCx", "TCy", "TCz")}
    cells, _ = redistribution_table("mass", design)
    mass = {
        "M3": (cells["arm_mass_kg"].min(), cells["arm_mass_kg"].max()),
        "M4": (cells["yoke_mass_kg"].min(), cells["yoke_mass_kg"].max()),
    }
    return {"soft": soft, "mass": mass}


def optimisation_variants(
    design: Design, configurations, seed: int, optimum: OptimisationResult, run: bool = True
) -> dict[str, OptimisationResult]:
    """An optimum and its three variants, one SLSQP start each.

    Parameters
    ----------
    design : Design
        The initial design (as for :func:`minimise_settling_time`).
    configurations : sequence of int
        The configurations averaged.
    seed : int
        Seed of the starts.
    optimum : OptimisationResult
        The optimum over the practical ranges, returned as ``"opt"``.
    run : bool
        False: the optimum alone.

    Returns
    -------
    dict
        ``"opt"``: ``optimum``; ``"robust"``: the microscope mass a scenario (9 and 12 kg);
        ``"soft"`` and ``"mass"``: the bounds of :func:`variant_bounds`.
    """
    if not run:
        return {"opt": optimum}
    bounds = variant_bounds(design)

    def variant(**kwargs):
        return minimise_settling_time(design, configurations=configurations, n_starts=1, seed=seed, **kwargs)

    return {
        "opt": optimum,
        "robust": variant(microscope_masses_kg=(9.0, 12.0)),
        "soft": variant(bounds=bounds["soft"]),
        "mass": variant(bounds=bounds["mass"]),
    }


def microscope_mass_changes_pct(
    design: Design, optimum: Design, configurations, microscope_masses_kg: Sequence[float] = (9.0, 12.0)
) -> dict[float, float]:
    """The change of the mean settling time [%] from ``design`` to ``optimum`` with the
    microscope mass set to each of ``microscope_masses_kg`` (how an optimum for one mass
    fares at the others).

    Parameters
    ----------
    design, optimum : Design
        The initial and the optimised design.
    configurations : sequence of int
        The configurations averaged (eq. 1.4.1 on each,
        :func:`~microscope_support.dynamics.performance.mean_settling_time_s`).
    microscope_masses_kg : sequence of float
        The microscope masses [kg].

    Returns
    -------
    dict
        Microscope mass [kg] -> change [%] (negative: faster).
    """
    changes = {}
    for m in microscope_masses_kg:
        before = mean_settling_time_s(design.with_values(Mmic=m), configurations)
        after = mean_settling_time_s(optimum.with_values(Mmic=m), configurations)
        changes[float(m)] = metrics.relative_change_pct(after, before)
    return changes
