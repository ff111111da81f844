"""Identification of design changes from target first frequencies and damping ratios.

The inverse problem: given, per configuration, the first natural frequency and damping
ratio that a changed design is known to produce (to a printed precision), which bounded
changes of a base design reproduce them? The module is generic: it knows a base
:class:`~microscope_support.design.Design`, a list of :class:`Change` (each moves one or
more design variables linearly, within bounds and on a grid of "round" values) and the
:class:`Targets`; where the targets come from is the caller's business.

Residuals are scaled by the targets' precision: a residual of 1 is one unit of the last
printed digit, so a residual within +/- 0.5 rounds to the printed value.

- :class:`Problem`: the changes, the targets, a batch evaluation of many change vectors
  at once (the package's batch engine), scaled residuals, the scaled sensitivity matrix
  (central differences, one batch).
- :func:`least_squares_fit`: bounded nonlinear least squares
  (:func:`scipy.optimize.least_squares`, trust-region reflective) from several starts
  (the base design and seeded Latin-hypercube points).
- :func:`discrete_search`: the best combination of round values (the grids of the
  changes): a branch-and-bound enumeration of the whole grid on the model linearised at an
  anchor (exact for the linear model), the best candidates re-evaluated exactly, the
  linearisation moved to the best candidate until it stays.
- :func:`sensitivity_svd`: singular values and vectors of the scaled sensitivity matrix
  (changes measured in round steps): which combinations the targets determine and how well.
- :func:`line_profile`: the exact misfit along a direction (a poorly determined singular
  vector, say); :func:`change_profile`: the misfit with one change held at each of its
  round values and the others refitted.
- :func:`gauss_newton_refit`: a cheap bounded refit (one engine batch per iteration).
- :func:`screen_changes`: for each change, the misfit when it is the only change, and when
  it or a group of changes is held (at a forced value, or at zero) with the others refitted.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pandas as pd
from scipy.optimize import least_squares
from scipy.stats import qmc

from microscope_support.design import Design, variable_names
from microscope_support.model.matrices import check_configurations
from microscope_support.dynamics.engine import MEASURES, evaluate_rows

__all__ = [
    "Change",
    "Targets",
    "Problem",
    "Fit",
    "DiscreteResult",
    "relative_change",
    "offset_change",
    "least_squares_fit",
    "gauss_newton_refit",
    "discrete_search",
    "sensitivity_svd",
    "line_profile",
    "change_profile",
    "screen_changes",
    "ROUNDING_STD",
]

#: Standard deviation of a rounding error, in units of the last printed digit (uniform on
#: +/- 0.5): the noise a printed number carries even when the model is exact.
ROUNDING_STD = 1 / math.sqrt(12)

_FREQUENCY = MEASURES.index("first_frequency_hz")
_DAMPING = MEASURES.index("damping_ratio")
_SETTLING = MEASURES.index("settling_time_s")
_GRID_TOLERANCE = 1e-9


def _grid_values(lower: float, upper: float, step: float) -> tuple[float, ...]:
    """Whole multiples of ``step`` in [lower, upper] (zero is one of them when 0 is)."""
    first, last = math.ceil(lower / step - _GRID_TOLERANCE), math.floor(upper / step + _GRID_TOLERANCE)
    return tuple(round(k * step, 12) for k in range(first, last + 1))


@dataclass(frozen=True)
class Change:
    """One bounded change of a design: a parameter ``p`` (in ``unit``) that moves each of
    ``variables`` by ``p * per_unit`` (SI units of the variable); ``p = 0`` is the base
    design.

    ``lower``/``upper`` bound ``p``; ``step`` is one "round" step (the unit in which the
    sensitivity matrix is expressed); ``grid`` the round values of the discrete search
    (default: the whole multiples of ``step`` within the bounds). ``note`` says where the
    bounds come from.

    Parameters
    ----------
    label : str
        Name of the change.
    variables : tuple of str
        The design variables it moves.
    per_unit : tuple of float
        How far each variable moves per unit of ``p`` (SI units of the variable).
    lower, upper : float
        Bounds of ``p`` (in ``unit``).
    step : float
        One round step of ``p``.
    unit : str
        Unit of ``p``.
    grid : tuple of float
        Round values of the discrete search (default the multiples of ``step`` in the bounds).
    note : str
        Where the bounds come from.
    """

    label: str
    variables: tuple[str, ...]
    per_unit: tuple[float, ...]
    lower: float
    upper: float
    step: float
    unit: str = ""
    grid: tuple[float, ...] = ()
    note: str = ""

    def __post_init__(self):
        if not self.label:
            raise ValueError("a Change needs a label")
        if not self.variables or len(self.variables) != len(self.per_unit):
            raise ValueError(
                f"change {self.label!r}: variables {self.variables} and per_unit "
                f"{self.per_unit} must be non-empty and of equal length"
            )
        known = variable_names()
        for name in self.variables:
            if name not in known:
                raise ValueError(f"change {self.label!r}: {name!r} is not a design variable")
        if not all(math.isfinite(float(u)) and u != 0 for u in self.per_unit):
            raise ValueError(f"change {self.label!r}: per_unit {self.per_unit} must be finite and non-zero")
        if not (math.isfinite(self.lower) and math.isfinite(self.upper) and self.lower <= self.upper):
            raise ValueError(
                f"change {self.label!r}: bounds ({self.lower}, {self.upper}) must be finite with lower <= upper"
            )
        if not (math.isfinite(self.step) and self.step > 0):
            raise ValueError(f"change {self.label!r}: step = {self.step} must be > 0")
        grid = tuple(float(g) for g in self.grid) if self.grid else _grid_values(self.lower, self.upper, self.step)
        if not grid:
            raise ValueError(f"change {self.label!r}: no grid value within ({self.lower}, {self.upper})")
        outside = [g for g in grid if g < self.lower - _GRID_TOLERANCE or g > self.upper + _GRID_TOLERANCE]
        if outside:
            raise ValueError(
                f"change {self.label!r}: grid values {outside} lie outside the bounds ({self.lower}, {self.upper})"
            )
        object.__setattr__(self, "grid", tuple(sorted(set(grid))))
        object.__setattr__(self, "variables", tuple(self.variables))
        object.__setattr__(self, "per_unit", tuple(float(u) for u in self.per_unit))


def relative_change(
    design: Design,
    variable: str,
    lower_pct: float,
    upper_pct: float,
    step_pct: float = 10.0,
    followers: Sequence[str] = (),
    label: str | None = None,
    note: str = "",
) -> Change:
    """A change of ``variable`` in per cent of its value in ``design`` (``followers`` move
    by the same percentage of their own values).

    Parameters
    ----------
    design : Design
        The base design.
    variable : str
        The design variable changed.
    lower_pct, upper_pct : float
        Bounds of the change [% of the variable's value].
    step_pct : float
        One round step [%].
    followers : sequence of str
        Variables that move by the same percentage of their own values.
    label : str, optional
        Name of the change (default the variable's).
    note : str
        Where the bounds come from.
    """
    names = (variable, *followers)
    return Change(
        label or variable,
        names,
        tuple(design[n] / 100 for n in names),
        float(lower_pct),
        float(upper_pct),
        float(step_pct),
        "%",
        note=note,
    )


def offset_change(
    variable: str,
    lower: float,
    upper: float,
    step: float,
    unit: str,
    followers: Sequence[str] = (),
    per_unit: Sequence[float] | None = None,
    label: str | None = None,
    note: str = "",
) -> Change:
    """A change of ``variable`` by an amount in its own unit (``followers`` by
    ``per_unit`` times it; default the same amount).

    Parameters
    ----------
    variable : str
        The design variable changed.
    lower, upper : float
        Bounds of the change (in ``unit``).
    step : float
        One round step (in ``unit``).
    unit : str
        Unit of the change.
    followers : sequence of str
        Variables that move with it.
    per_unit : sequence of float, optional
        How far each of the variable and its followers move per unit of the change (default 1 each).
    label : str, optional
        Name of the change (default the variable's).
    note : str
        Where the bounds come from.
    """
    names = (variable, *followers)
    per_unit = tuple(per_unit) if per_unit is not None else (1.0,) * len(names)
    return Change(label or variable, names, per_unit, float(lower), float(upper), float(step), unit, note=note)


@dataclass(frozen=True)
class Targets:
    """Target first natural frequency [Hz] and damping ratio [%] per configuration, with
    the precision [Hz], [percentage points] that scales the residuals.

    Parameters
    ----------
    configurations : tuple of int
        Configurations of Table 2.1 with targets.
    first_frequency_hz : tuple of float
        Target first natural frequency per configuration [Hz].
    damping_ratio_pct : tuple of float
        Target damping ratio per configuration [%].
    frequency_precision_hz : float
        Precision that scales the frequency residuals [Hz].
    damping_precision_pp : float
        Precision that scales the damping residuals [percentage points].
    """

    configurations: tuple[int, ...]
    first_frequency_hz: tuple[float, ...]
    damping_ratio_pct: tuple[float, ...]
    frequency_precision_hz: float
    damping_precision_pp: float

    def __post_init__(self):
        configurations = check_configurations(self.configurations)
        n = len(configurations)
        if len(self.first_frequency_hz) != n or len(self.damping_ratio_pct) != n:
            raise ValueError(
                f"targets: {n} configurations but {len(self.first_frequency_hz)} frequencies and "
                f"{len(self.damping_ratio_pct)} damping ratios"
            )
        for name in ("frequency_precision_hz", "damping_precision_pp"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"targets: {name} = {value} must be > 0")
        values = np.r_[self.first_frequency_hz, self.damping_ratio_pct].astype(float)
        if not np.all(np.isfinite(values)) or np.any(values <= 0):
            raise ValueError("targets: frequencies and damping ratios must be finite and > 0")
        object.__setattr__(self, "configurations", tuple(configurations))
        object.__setattr__(self, "first_frequency_hz", tuple(float(v) for v in self.first_frequency_hz))
        object.__setattr__(self, "damping_ratio_pct", tuple(float(v) for v in self.damping_ratio_pct))

    @property
    def vector(self) -> np.ndarray:
        """Frequencies then damping ratios, (2 n,)."""
        return np.r_[self.first_frequency_hz, self.damping_ratio_pct]

    @property
    def precision(self) -> np.ndarray:
        """The precision of each entry of :attr:`vector`."""
        n = len(self.configurations)
        return np.r_[np.full(n, self.frequency_precision_hz), np.full(n, self.damping_precision_pp)]

    def entry_labels(self) -> list[tuple[str, int]]:
        """(quantity, configuration) of each entry of :attr:`vector`."""
        return [("first_frequency_hz", c) for c in self.configurations] + [
            ("damping_ratio_pct", c) for c in self.configurations
        ]


class Problem:
    """Bounded changes of ``design`` against ``targets``.

    A change vector ``p`` has one entry per change (in the change's unit); many vectors are
    evaluated at once as the rows of an array.

    Parameters
    ----------
    design : Design
        The base design (all changes zero).
    changes : sequence of Change
        The bounded changes fitted.
    targets : Targets
        The modal data to fit.
    """

    def __init__(self, design: Design, changes: Sequence[Change], targets: Targets):
        changes = tuple(changes)
        if not changes:
            raise ValueError("an identification needs at least one change")
        labels = [c.label for c in changes]
        if len(set(labels)) != len(labels):
            raise ValueError(f"change labels must be unique, got {labels}")
        moved = [v for c in changes for v in c.variables]
        if len(set(moved)) != len(moved):
            raise ValueError(f"two changes move the same design variable: {moved}")
        self.design = design
        self.changes = changes
        self.targets = targets
        self.names = variable_names()
        self._base = np.array([design[n] for n in self.names], dtype=float)
        index = {n: j for j, n in enumerate(self.names)}
        self._map = np.zeros((len(changes), len(self.names)))
        for i, change in enumerate(changes):
            for name, per_unit in zip(change.variables, change.per_unit):
                self._map[i, index[name]] = per_unit
        self.lower = np.array([c.lower for c in changes])
        self.upper = np.array([c.upper for c in changes])
        self.steps = np.array([c.step for c in changes])
        self.n_evaluations = 0

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(c.label for c in self.changes)

    def _rows(self, changes) -> np.ndarray:
        p = np.atleast_2d(np.asarray(changes, dtype=float))
        if p.shape[1] != len(self.changes):
            raise ValueError(f"a change vector has {len(self.changes)} entries ({self.labels}), got {p.shape[1]}")
        return p

    def check_bounds(self, changes) -> None:
        """Raise ValueError naming the change if any entry lies outside its bounds.

        Parameters
        ----------
        changes : array_like
            Change vectors, (k,) or (n, k).
        """
        p = self._rows(changes)
        bad = (p < self.lower - 1e-9 * self.steps) | (p > self.upper + 1e-9 * self.steps)
        if np.any(bad):
            row, j = map(int, np.argwhere(bad)[0])
            c = self.changes[j]
            raise ValueError(
                f"change {c.label!r} = {p[row, j]:.6g} {c.unit} is outside its bounds "
                f"{c.lower:g} .. {c.upper:g} {c.unit}"
            )

    def values(self, changes) -> np.ndarray:
        """Design-variable rows (n, len(variable_names())) of change vectors (n, k).

        Parameters
        ----------
        changes : array_like
            Change vectors, (k,) or (n, k).
        """
        return self._base + self._rows(changes) @ self._map

    def design_of(self, changes) -> Design:
        """The :class:`Design` of one change vector.

        Parameters
        ----------
        changes : array_like
            One change vector (k,).
        """
        p = self._rows(changes)
        if p.shape[0] != 1:
            raise ValueError("design_of takes one change vector")
        self.check_bounds(p)
        return Design(dict(zip(self.names, self.values(p)[0])), self.design.reading)

    def measures(self, changes) -> np.ndarray:
        """Engine measures (n, configurations, len(MEASURES)) of change vectors.

        Parameters
        ----------
        changes : array_like
            Change vectors, (k,) or (n, k).
        """
        p = self._rows(changes)
        self.n_evaluations += p.shape[0]
        return evaluate_rows(
            self.names, self.values(p), self.targets.configurations, self.design.reading, objective=False
        )

    def predict(self, changes) -> np.ndarray:
        """First frequencies [Hz] then damping ratios [%], (n, 2 configurations).

        Parameters
        ----------
        changes
            As for :meth:`measures`.
        """
        out = self.measures(changes)
        return np.concatenate([out[:, :, _FREQUENCY], 100 * out[:, :, _DAMPING]], axis=1)

    def residuals(self, changes) -> np.ndarray:
        """(model - target) / precision, (n, 2 configurations); NaN where the model has no
        underdamped first mode.

        Parameters
        ----------
        changes : array_like
            Change vectors, (k,) or (n, k).
        """
        return (self.predict(changes) - self.targets.vector) / self.targets.precision

    def cost(self, changes) -> np.ndarray:
        """Sum of squared scaled residuals of each change vector, (n,).

        Parameters
        ----------
        changes : array_like
            Change vectors, (k,) or (n, k).
        """
        return np.sum(self.residuals(changes) ** 2, axis=1)

    def residuals_and_jacobian(self, changes, free=None, fraction: float = 0.01):
        """Scaled residuals at one change vector and their forward-difference derivatives
        with respect to the ``free`` changes (default all; ``fraction`` of a step, backwards
        at an upper bound), from one batch: ((2 configurations,), (2 configurations, free)).

        Parameters
        ----------
        changes : array_like
            One change vector (k,).
        free : array of int or bool, optional
            The changes differentiated (default all).
        fraction : float
            Difference step as a fraction of each change's round step.
        """
        p = self._rows(changes)[0]
        free = np.ones(len(p), bool) if free is None else np.asarray(free, bool)
        idx = np.nonzero(free)[0]
        h = fraction * self.steps[idx]
        h = np.where(p[idx] + h > self.upper[idx], -h, h)
        rows = np.repeat(p[None, :], len(idx) + 1, axis=0)
        rows[1 + np.arange(len(idx)), idx] += h
        r = self.residuals(rows)
        return r[0], ((r[1:] - r[0]) / h[:, None]).T

    def jacobian(self, changes, fraction: float = 0.05) -> np.ndarray:
        """Scaled sensitivity matrix d residual / d change [per unit of each change],
        (2 configurations, k): central differences of ``fraction`` of a step (one-sided at
        a bound), all in one batch.

        Parameters
        ----------
        changes : array_like
            One change vector (k,).
        fraction : float
            Difference step as a fraction of each change's round step.
        """
        p = self._rows(changes)[0]
        h = fraction * self.steps
        up = np.minimum(p + h, self.upper)
        down = np.maximum(p - h, self.lower)
        down = np.where(up - down <= 0, p - h, down)  # a change whose bounds coincide
        k = len(p)
        rows = np.repeat(p[None, :], 2 * k, axis=0)
        rows[np.arange(k), np.arange(k)] = up
        rows[k + np.arange(k), np.arange(k)] = down
        r = self.predict(rows) / self.targets.precision
        return ((r[:k] - r[k:]) / (up - down)[:, None]).T


# --------------------------------------------------------------------------------------
# Continuous: multi-start bounded least squares
# --------------------------------------------------------------------------------------


@dataclass
class _ChangeVectorFit:
    """What a continuous (:class:`Fit`) and a discrete (:class:`DiscreteResult`)
    identification have in common: the best change vector, its scaled residuals and cost."""

    labels: tuple[str, ...]
    changes: np.ndarray
    residuals: np.ndarray
    cost: float

    def as_series(self) -> pd.Series:
        return pd.Series(self.changes, index=list(self.labels), name="change")


@dataclass
class Fit(_ChangeVectorFit):
    """A least-squares identification: the best change vector, its scaled residuals and
    cost (sum of squares), and one row per start (``starts``).

    Parameters
    ----------
    labels : tuple of str
        The changes' labels.
    changes : array
        The best change vector.
    residuals : array
        Its scaled residuals.
    cost : float
        Their sum of squares.
    starts : pandas.DataFrame
        One row per start.
    """

    starts: pd.DataFrame = field(repr=False)


def _start_points(problem: Problem, free: np.ndarray, starts: int, seed: int, base: np.ndarray) -> np.ndarray:
    points = [np.clip(base, problem.lower, problem.upper)]
    if starts > 1 and np.any(free):
        sample = qmc.LatinHypercube(d=int(np.sum(free)), seed=seed).random(starts - 1)
        lo, hi = problem.lower[free], problem.upper[free]
        for row in sample:
            point = points[0].copy()
            point[free] = lo + row * (hi - lo)
            points.append(point)
    return np.array(points)


def least_squares_fit(
    problem: Problem,
    starts: int = 8,
    seed: int = 0,
    fixed: Mapping[str, float] | None = None,
    initial: Sequence[float] | None = None,
    tolerance: float = 1e-8,
) -> Fit:
    """Bounded least squares of the scaled residuals from several starts.

    Parameters
    ----------
    starts : int
        Number of starts: ``initial`` (default the base design, ``p = 0``, clipped into the
        bounds) and ``starts - 1`` seeded Latin-hypercube points in the bounds.
    seed : int
        Seed of the Latin hypercube.
    fixed : mapping label -> value, optional
        Changes held at a value (not fitted).
    initial : sequence, optional
        The first start (all changes).
    tolerance : float
        ``ftol``, ``xtol`` and ``gtol`` of :func:`scipy.optimize.least_squares`.
    problem : Problem
        The identification problem.
    """
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 1:
        raise ValueError(f"starts = {starts!r} must be a positive integer")
    fixed = dict(fixed or {})
    unknown = [name for name in fixed if name not in problem.labels]
    if unknown:
        raise ValueError(f"fixed changes {unknown} are not among {problem.labels}")
    free = np.array([label not in fixed for label in problem.labels])
    base = np.zeros(len(problem.changes)) if initial is None else np.asarray(initial, dtype=float).copy()
    for j, label in enumerate(problem.labels):
        if label in fixed:
            base[j] = fixed[label]
    problem.check_bounds(np.where(free, np.clip(base, problem.lower, problem.upper), base))
    points = _start_points(problem, free, int(starts), seed, base)
    rows, best = [], None
    for i, x0 in enumerate(points):
        if not np.any(free):
            x, status, nfev = x0, 0, 0
        else:

            def full(q, x0=x0):
                p = x0.copy()
                p[free] = q
                return p

            cache: dict = {}

            def fun(q, cache=cache):  # this start's cache (bound now, not at call)
                # One batch per call: the point and its forward differences (the engine's
                # cost is mostly per call), so jac() at an accepted point is free.
                r, j = problem.residuals_and_jacobian(full(q), free)
                cache["x"], cache["jac"] = np.array(q), j
                return np.where(np.isfinite(r), r, 1e6)

            def jac(q, cache=cache):
                if "x" not in cache or not np.array_equal(cache["x"], q):
                    fun(q)
                return np.where(np.isfinite(cache["jac"]), cache["jac"], 0.0)

            lo, hi = problem.lower[free], problem.upper[free]
            tight = hi - lo <= 0
            lo, hi = np.where(tight, lo - 1e-12, lo), np.where(tight, hi + 1e-12, hi)
            solution = least_squares(
                fun,
                np.clip(x0[free], lo, hi),
                jac=jac,
                bounds=(lo, hi),
                method="trf",
                x_scale=problem.steps[free],
                ftol=tolerance,
                xtol=tolerance,
                gtol=tolerance,
                max_nfev=200,
            )
            x, status, nfev = (
                full(np.clip(solution.x, problem.lower[free], problem.upper[free])),
                solution.status,
                solution.nfev,
            )
        r = problem.residuals(x)[0]
        cost = float(np.sum(r**2))
        rows.append(
            {
                "start": i,
                **{f"start_{label}": v for label, v in zip(problem.labels, x0)},
                **dict(zip(problem.labels, x)),
                "cost": cost,
                "status": int(status),
                "evaluations": int(nfev),
            }
        )
        if best is None or cost < best[2]:
            best = (x, r, cost)
    assert best is not None  # starts >= 1
    return Fit(problem.labels, best[0], best[1], best[2], pd.DataFrame(rows))


# --------------------------------------------------------------------------------------
# Discrete: the best round changes
# --------------------------------------------------------------------------------------


def _best_on_grid(
    y: np.ndarray, jac: np.ndarray, grids: Sequence[np.ndarray], keep: int, max_changes: int | None = None
):
    """The ``keep`` grid points p (one value of each grid) with the least ||y + J p||^2,
    by depth-first branch and bound on the QR factors of J (exact for the linear model);
    with ``max_changes``, only points with at most that many non-zero entries.

    Returns [(cost, p), ...] sorted by cost.
    """
    m, k = jac.shape
    # Weakest columns first, so the strongest changes are assigned first (at the top of the
    # tree, where their R diagonal prunes most).
    order = np.argsort(np.linalg.norm(jac, axis=0) * np.array([np.ptp(g) for g in grids]), kind="stable")
    jac = jac[:, order]
    grids = [grids[j] for j in order]
    q, r = np.linalg.qr(jac, mode="complete")
    z = q.T @ y
    const = float(np.sum(z[k:] ** 2)) if m > k else 0.0
    rows = min(m, k)
    heap: list[tuple[float, int, tuple]] = []  # the best points so far, a max-heap by -cost
    counter = [0]
    choice = np.zeros(k)
    limit = k if max_changes is None else int(max_changes)
    diagonal = np.array([r[i, i] if i < rows else 0.0 for i in range(k)])
    nonzero = [np.abs(g) > _GRID_TOLERANCE for g in grids]

    def visit(level: int, partial: float, acc: np.ndarray, changed: int):
        # acc[i] = z_i + sum_{j > level} R_ij p_j: row ``level`` is complete once p_level is set
        values = grids[level]
        terms = (acc[level] + diagonal[level] * values) ** 2 if level < rows else np.zeros(len(values))
        costs = partial + terms
        allowed = (changed + nonzero[level]) <= limit
        bound = -heap[0][0] if len(heap) >= keep else math.inf
        if level == 0:  # the leaves, at once
            mask = allowed & (costs < bound)
            for idx in np.nonzero(mask)[0][np.argsort(costs[mask], kind="stable")]:
                if len(heap) >= keep and costs[idx] >= -heap[0][0]:
                    break
                choice[0] = values[idx]
                counter[0] += 1
                item = (-float(costs[idx]), counter[0], tuple(choice))
                if len(heap) < keep:
                    heapq.heappush(heap, item)
                else:
                    heapq.heappushpop(heap, item)
            return
        for idx in np.argsort(costs, kind="stable"):
            if costs[idx] >= (-heap[0][0] if len(heap) >= keep else math.inf):
                break
            if not allowed[idx]:
                continue
            choice[level] = values[idx]
            visit(level - 1, float(costs[idx]), acc + r[:, level] * values[idx], changed + int(nonzero[level][idx]))

    visit(k - 1, const, z.astype(float).copy(), 0)
    back = np.argsort(order)
    return sorted(((-c, np.array(p)[back]) for c, _, p in heap), key=lambda item: item[0])


@dataclass
class DiscreteResult(_ChangeVectorFit):
    """The best round change vector, its scaled residuals and cost; ``candidates``: the
    round candidates evaluated exactly in the last round, best first (changes, ``cost``,
    ``linear_cost`` = the linearised model's cost); ``frozen``: changes held at zero
    because no grid value moves the residuals by more than the freeze threshold.

    Parameters
    ----------
    labels : tuple of str
        The changes' labels.
    changes : array
        The best round change vector.
    residuals : array
        Its scaled residuals.
    cost : float
        Their sum of squares.
    candidates : pandas.DataFrame
        The candidates evaluated exactly in the last round, best first.
    frozen : tuple of str
        Changes held at zero (the targets cannot tell them from no change).
    rounds : int
        Rounds of linearisation used.
    """

    candidates: pd.DataFrame = field(repr=False)
    frozen: tuple[str, ...]
    rounds: int


def discrete_search(
    problem: Problem,
    anchor: npt.ArrayLike | None = None,
    keep: int = 200,
    max_rounds: int = 5,
    freeze_below: float = 0.5,
    max_changes: int | None = None,
) -> DiscreteResult:
    """The best combination of the changes' round values (``Change.grid``).

    The whole grid is enumerated by branch and bound on the residuals linearised at
    ``anchor`` (default the base design); the ``keep`` best candidates of the linear model
    are evaluated exactly; the linearisation moves to the best exact candidate and the
    search repeats until the best candidate stays (at most ``max_rounds``).

    A change whose every grid value moves the linearised residual vector by less than
    ``freeze_below`` (norm, in units of the precision) is held at zero (or at its grid value
    nearest zero): the targets cannot tell it from no change. It is listed in ``frozen``.

    ``max_changes`` limits the number of changes that are not zero (the best design with
    at most that many changes).

    Parameters
    ----------
    problem : Problem
        The identification problem.
    anchor : array_like, optional
        Where the residuals are first linearised (default the base design).
    keep : int
        Best candidates of the linear model evaluated exactly per round.
    max_rounds : int
        Rounds of linearisation at most.
    freeze_below : float
        Residual norm [precisions] below which a change is held at zero.
    max_changes : int, optional
        Most changes that are not zero.
    """
    if max_changes is not None and (
        isinstance(max_changes, bool) or not isinstance(max_changes, (int, np.integer)) or max_changes < 0
    ):
        raise ValueError(f"max_changes = {max_changes!r} must be None or an integer >= 0")
    if isinstance(keep, bool) or not isinstance(keep, (int, np.integer)) or keep < 1:
        raise ValueError(f"keep = {keep!r} must be a positive integer")
    k = len(problem.changes)
    anchor = np.zeros(k) if anchor is None else np.asarray(anchor, dtype=float)
    grids = [np.array(c.grid) for c in problem.changes]
    nearest_zero = np.array([g[np.argmin(np.abs(g))] for g in grids])
    jac = problem.jacobian(np.clip(anchor, problem.lower, problem.upper))
    reach = np.array(
        [np.max(np.abs(g - z)) * np.linalg.norm(jac[:, j]) for j, (g, z) in enumerate(zip(grids, nearest_zero))]
    )
    frozen = reach < freeze_below
    search_grids = [np.array([z]) if f else g for g, z, f in zip(grids, nearest_zero, frozen)]
    best_key, rounds, table = None, 0, None
    for rounds in range(1, max_rounds + 1):
        r0 = problem.residuals(anchor)[0]
        if rounds > 1:
            jac = problem.jacobian(anchor)
        y = r0 - jac @ anchor
        found = _best_on_grid(y, jac, search_grids, keep, max_changes)
        points = np.array([p for _, p in found])
        exact = problem.cost(points)
        exact = np.where(np.isfinite(exact), exact, np.inf)
        order = np.argsort(exact, kind="stable")
        table = pd.DataFrame(points[order], columns=list(problem.labels))
        table["cost"] = exact[order]
        table["linear_cost"] = np.array([c for c, _ in found])[order]
        key = tuple(np.round(points[order[0]], 9))
        if key == best_key:
            break
        best_key, anchor = key, points[order[0]]
    assert table is not None  # max_rounds >= 1
    best = table.iloc[0][list(problem.labels)].to_numpy(dtype=float)
    r = problem.residuals(best)[0]
    return DiscreteResult(
        problem.labels,
        best,
        r,
        float(np.sum(r**2)),
        table.reset_index(drop=True),
        tuple(label for label, f in zip(problem.labels, frozen) if f),
        rounds,
    )


# --------------------------------------------------------------------------------------
# Identifiability
# --------------------------------------------------------------------------------------


def sensitivity_svd(problem: Problem, changes: Sequence[float], noise: float = ROUNDING_STD):
    """Singular value decomposition of the scaled sensitivity matrix at ``changes``, with
    each change measured in its round step.

    Parameters
    ----------
    problem : Problem
        The identification problem.
    changes : sequence of float
        The change vector where the sensitivity is taken.
    noise : float
        Standard deviation of the errors of the targets [precisions] (default a rounding error).

    Returns
    -------
    values : pandas.DataFrame
        One row per singular direction (largest first): ``singular_value`` (residual norm,
        in units of the precision, that one round step along the direction moves),
        ``uncertainty_steps`` = noise / singular value (standard deviation of the
        estimate along the direction, in round steps, for independent errors of standard
        deviation ``noise`` in units of the precision; default a rounding error), and
        ``leading`` (the changes with the largest weights, as text).
    vectors : pandas.DataFrame
        The right singular vectors: one column per direction (``d1``, ``d2``, ...), one row
        per change; unit vectors in round steps, sign fixed so the largest weight is
        positive.
    """
    jac = problem.jacobian(changes) * problem.steps[None, :]
    _, s, vt = np.linalg.svd(jac, full_matrices=True)
    k = len(problem.changes)
    s = np.r_[s, np.zeros(k - len(s))] if len(s) < k else s
    vt = vt * np.sign(vt[np.arange(k), np.argmax(np.abs(vt), axis=1)])[:, None]
    names = [f"d{i + 1}" for i in range(k)]
    vectors = pd.DataFrame(vt.T, index=list(problem.labels), columns=names)

    def leading(v):
        order = np.argsort(-np.abs(v))
        parts = [f"{v[j]:+.2f} {problem.labels[j]}" for j in order[:3] if abs(v[j]) >= 0.2]
        return ", ".join(parts)

    with np.errstate(divide="ignore"):
        uncertainty = np.where(s > 0, noise / s, np.inf)
    values = pd.DataFrame(
        {"direction": names, "singular_value": s, "uncertainty_steps": uncertainty, "leading": [leading(v) for v in vt]}
    )
    return values, vectors


def line_profile(
    problem: Problem, changes: Sequence[float], direction: Sequence[float], offsets_steps: Sequence[float]
) -> pd.DataFrame:
    """The exact cost along ``changes + t * direction`` (direction in round steps, as the
    vectors of :func:`sensitivity_svd`), one row per ``t`` in ``offsets_steps``; points
    outside the bounds are reported with ``inside`` False and cost NaN.

    Parameters
    ----------
    problem : Problem
        The identification problem.
    changes : sequence of float
        The starting change vector.
    direction : sequence of float
        Direction of the line [round steps].
    offsets_steps : sequence of float
        Offsets ``t`` along it [round steps].
    """
    p = np.asarray(changes, dtype=float)
    d = np.asarray(direction, dtype=float) * problem.steps
    t = np.asarray(offsets_steps, dtype=float)
    points = p[None, :] + t[:, None] * d[None, :]
    inside = np.all((points >= problem.lower - 1e-12) & (points <= problem.upper + 1e-12), axis=1)
    cost = np.full(len(t), np.nan)
    if np.any(inside):
        cost[inside] = problem.cost(points[inside])
    frame = pd.DataFrame(points, columns=list(problem.labels))
    frame.insert(0, "offset_steps", t)
    frame["inside"] = inside
    frame["cost"] = cost
    return frame


def gauss_newton_refit(
    problem: Problem, start: npt.ArrayLike, fixed: Mapping[str, float] | None = None, iterations: int = 4
) -> tuple[np.ndarray, float]:
    """A bounded Gauss-Newton refit: the free changes re-solved by linear least squares
    within their bounds (:func:`scipy.optimize.lsq_linear`) on the residuals linearised at
    the current point, ``iterations`` times, keeping the best point by its *exact* cost.
    One engine batch per iteration, so it suits many small refits (screening); a converged
    refit agrees with :func:`least_squares_fit`, an unconverged one over-states the cost.

    Returns (changes, exact cost).

    Parameters
    ----------
    problem : Problem
        The identification problem.
    start : array_like
        The change vector to start from (k,).
    fixed : mapping of str to float, optional
        Changes held at a value (not refitted).
    iterations : int
        Linearised solves.
    """
    from scipy.optimize import lsq_linear

    fixed = dict(fixed or {})
    unknown = [name for name in fixed if name not in problem.labels]
    if unknown:
        raise ValueError(f"fixed changes {unknown} are not among {problem.labels}")
    free = np.array([label not in fixed for label in problem.labels])
    p = np.clip(np.asarray(start, dtype=float).copy(), problem.lower, problem.upper)
    for j, label in enumerate(problem.labels):
        if label in fixed:
            p[j] = fixed[label]
    problem.check_bounds(p)
    best_p, best_cost = p.copy(), math.inf
    for _ in range(max(1, int(iterations))):
        r, jac = problem.residuals_and_jacobian(p, free)
        cost = float(np.sum(r**2)) if np.all(np.isfinite(r)) else math.inf
        if not np.any(free):
            best_p, best_cost = p.copy(), cost
            break
        if cost >= best_cost:  # the step overshot: halve it
            p = best_p + 0.5 * (p - best_p)
            continue
        best_p, best_cost = p.copy(), cost
        scale = problem.steps[free]
        lo, hi = problem.lower[free], problem.upper[free]
        tight = hi - lo <= 0
        solution = lsq_linear(
            jac * scale,
            -(r - jac @ p[free]),
            bounds=(np.where(tight, lo - 1e-12, lo) / scale, np.where(tight, hi + 1e-12, hi) / scale),
        )
        p = p.copy()
        p[free] = np.clip(solution.x * scale, lo, hi)
    if not np.array_equal(p, best_p):
        final = float(problem.cost(p)[0])
        if final < best_cost:
            best_p, best_cost = p, final
    return best_p, best_cost


def change_profile(
    problem: Problem, anchor: npt.ArrayLike, label: str, values: npt.ArrayLike | None = None, iterations: int = 0
) -> pd.DataFrame:
    """The misfit profile of one change: held at each of ``values`` (default its grid), the
    other changes refitted, and the cost of each refitted point evaluated exactly.

    ``iterations = 0``: one bounded linear least-squares solve on the residuals linearised
    at ``anchor`` for every value (two engine batches in all; the exact cost of such a
    point is an upper bound of the profile, loose far from ``anchor``). ``iterations > 0``:
    each point refined by :func:`gauss_newton_refit`, walking outwards from the value
    nearest ``anchor`` and starting each point from its neighbour's solution.
    Columns: ``value``, ``cost`` and the refitted changes (one column per change).

    Parameters
    ----------
    problem : Problem
        The identification problem.
    anchor : array_like
        The change vector the profile starts from (a fit of all changes).
    label : str
        The change profiled.
    values : array_like, optional
        Its values (default its grid).
    iterations : int
        Gauss-Newton refits per point (0: the linearised refit only).
    """
    from scipy.optimize import lsq_linear

    if label not in problem.labels:
        raise ValueError(f"change {label!r} is not among {problem.labels}")
    j = problem.labels.index(label)
    anchor = np.asarray(anchor, dtype=float)
    values = np.asarray(problem.changes[j].grid if values is None else values, dtype=float)
    trial = np.repeat(anchor[None, :], len(values), axis=0)
    trial[:, j] = values
    problem.check_bounds(trial)
    if iterations > 0:
        points = np.empty_like(trial)
        costs = np.empty(len(values))
        start = int(np.argmin(np.abs(values - anchor[j])))
        for side in (range(start, len(values)), range(start - 1, -1, -1)):
            previous = anchor
            for k in side:
                point, cost = gauss_newton_refit(problem, previous, {label: float(values[k])}, iterations)
                points[k], costs[k], previous = point, cost, point
        frame = pd.DataFrame(points, columns=list(problem.labels))
        frame.insert(0, "value", values)
        frame.insert(1, "cost", costs)
        return frame
    r0, jac = problem.residuals_and_jacobian(anchor)
    free = np.arange(len(anchor)) != j
    scale = problem.steps[free]
    lo, hi = problem.lower[free], problem.upper[free]
    tight = hi - lo <= 0
    refitted: list[np.ndarray] = []
    for value in values:
        rhs = -(r0 + jac[:, j] * (value - anchor[j]) - jac[:, free] @ anchor[free])
        solution = lsq_linear(
            jac[:, free] * scale,
            rhs,
            bounds=(np.where(tight, lo - 1e-12, lo) / scale, np.where(tight, hi + 1e-12, hi) / scale),
        )
        point = anchor.copy()
        point[j] = value
        point[free] = np.clip(solution.x * scale, lo, hi)
        refitted.append(point)
    points = np.array(refitted)
    frame = pd.DataFrame(points, columns=list(problem.labels))
    frame.insert(0, "value", values)
    frame.insert(1, "cost", problem.cost(points))
    return frame


def screen_changes(
    problem: Problem,
    anchor: npt.ArrayLike,
    forced: Mapping[str, float] | None = None,
    groups: Mapping[str, Sequence[str]] | None = None,
    iterations: int = 4,
    alone: bool = True,
) -> pd.DataFrame:
    """Each change, and each group of changes, judged by itself.

    Rows of three kinds, each with the exact ``cost`` and ``cost_increase`` over the cost
    at ``anchor`` (a fit of all changes):

    - ``alone``: the change is the only change, at its best grid value (exact, all grid
      values in one batch): can this change alone explain the targets?
    - ``forced``: the change held at the value given in ``forced``, the others refitted
      (:func:`gauss_newton_refit` from ``anchor``): do the targets allow that value?
    - ``dropped``: every change of a group (``groups``: name -> labels) held at zero, the
      others refitted: do the targets need the group?

    Columns: kind, subject (a change's label or a group's name), held (the values held,
    as text), value (for ``alone`` and ``forced``), cost, cost_increase. ``alone=False``
    leaves the ``alone`` rows out (one batch less).

    Parameters
    ----------
    problem : Problem
        The identification problem.
    anchor : array_like
        A fit of all changes.
    forced : mapping of str to float, optional
        Changes held at these values for the ``forced`` rows.
    groups : mapping of str to sequence of str, optional
        Named groups of changes for the ``dropped`` rows.
    iterations : int
        Gauss-Newton refits of the ``forced`` and ``dropped`` rows.
    alone : bool
        Include the ``alone`` rows.
    """
    anchor = np.asarray(anchor, dtype=float)
    reference = float(problem.cost(anchor)[0])
    zeros = np.clip(0.0, problem.lower, problem.upper)
    rows = []
    points, owners = [], []
    for j, change in enumerate(problem.changes if alone else ()):
        for value in change.grid:
            p = zeros.copy()
            p[j] = value
            points.append(p)
            owners.append(j)
    costs = problem.cost(np.array(points)) if points else np.array([])
    owner_of = np.array(owners)
    for j, change in enumerate(problem.changes if alone else ()):
        mine = np.nonzero(owner_of == j)[0]
        best = mine[np.nanargmin(costs[mine])]
        rows.append(
            {
                "kind": "alone",
                "subject": change.label,
                "held": "the others at zero",
                "value": points[best][j],
                "cost": float(costs[best]),
            }
        )
    for label, value in (forced or {}).items():
        if label not in problem.labels:
            raise ValueError(f"forced change {label!r} is not among {problem.labels}")
        unit = problem.changes[problem.labels.index(label)].unit
        _, cost = gauss_newton_refit(problem, anchor, {label: float(value)}, iterations)
        rows.append(
            {
                "kind": "forced",
                "subject": label,
                "held": f"{label} = {value:g} {unit}".strip(),
                "value": float(value),
                "cost": cost,
            }
        )
    for name, labels in (groups or {}).items():
        unknown = [label for label in labels if label not in problem.labels]
        if unknown:
            raise ValueError(f"group {name!r}: changes {unknown} are not among {problem.labels}")
        held = {label: float(zeros[problem.labels.index(label)]) for label in labels}
        _, cost = gauss_newton_refit(problem, anchor, held, iterations)
        rows.append(
            {"kind": "dropped", "subject": name, "held": ", ".join(labels) + " at zero", "value": np.nan, "cost": cost}
        )
    frame = pd.DataFrame(rows)
    frame["cost_increase"] = frame["cost"] - reference
    return frame
