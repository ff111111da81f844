"""A tuned mass damper designed for the worst case (beyond the thesis).

The thesis tunes its "optimal" TMD (Table 5.2) to one equivalent SDOF (configuration 4,
Mmic = 10 kg) and its "practical" TMD (Table 5.3) by eye on a two-mass line diagram
(section 5.2, Figure 5.2) for the range of first frequencies 2.67-3.69 Hz that the six
configurations and the microscope's modules (Mmic 9-12 kg, section 4.3) span. Here the
damper's frequency f2 and damping ratio zeta2 are chosen on the full multibody model
(:mod:`microscope_support.damper.stand_damper`) to minimise the *worst-case* settling time over all
those cases, for a given damper mass m2 = mu m1 (m1 the model's own effective mass,
eq. 5.1.6).

Worst-case settling time
------------------------
For each case (configuration, Mmic) the settling time is the **envelope settling time**
of :func:`microscope_support.dynamics.settling.envelope_settling_time`: the time after which the analytic envelope of
the microscope's free release response (displacement along the force, from the static
deflection) stays below 2 % of its initial value. Why this one:

- it is eq. 1.4.1 exactly when a single mode is excited, so it generalises the thesis's
  measure instead of replacing it;
- with a TMD two or three modes share the response and the first mode is not always the
  slowest (nor the most visible at the microscope); the envelope uses every mode with
  its real amplitude, so no mode has to be picked;
- it bounds the response (|x(t)| <= envelope), so it is never shorter than the settling
  time measured on the response (checked: :func:`case_table` reports both);
- unlike the measured time, which jumps by half a period whenever a peak crosses the
  band, it is continuous in (f2, zeta2), which a minimax optimiser needs.

The worst case is the maximum over the cases; the optimum is found by a grid over the
bounds followed by a bounded Nelder-Mead from the best grid points (deterministic), or by
seeded differential evolution.

Chunking
--------
The cases are a grid of plain values, :func:`case_grid` (configuration, Mmic), and
:func:`evaluate_case_grid` is a module-level pure function of plain inputs (a design, the
damper mass, a list of tunings and a list of cases) returning the settling time of every
(tuning, case): a parallel executor can split the cases (or the tunings) into chunks, run
each chunk anywhere and concatenate the results (along the case axis, or the tuning axis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import optimize

from microscope_support.damper import stand_damper as dm
from microscope_support.damper.parameters import TunedMassDamper
from microscope_support.design import Design, DesignError, load_design
from microscope_support.dynamics import analysis, settling
from microscope_support.model.matrices import check_configurations
from microscope_support import parallel

__all__ = [
    "F2_BOUNDS_HZ",
    "ZETA2_BOUNDS",
    "OPTIMISATION_METHODS",
    "RobustCase",
    "case_grid",
    "robust_cases",
    "evaluate_case_grid",
    "tuning_settling_times",
    "case_settling_times",
    "worst_case_settling_time",
    "RobustDesign",
    "robust_damper",
    "robust_designs",
    "case_table",
    "tradeoff",
    "tradeoff_table",
    "sensitivity_map",
    "comparison_table",
]

#: Default search bounds: f2 [Hz] and zeta2.
F2_BOUNDS_HZ = (1.8, 4.0)
ZETA2_BOUNDS = (0.005, 0.6)
OPTIMISATION_METHODS = ("grid-nelder-mead", "differential-evolution")

# (tuning, case) pairs per stacked eigenvalue problem (bounds the memory of the stack).
_PAIRS_PER_BLOCK = 512


@dataclass(frozen=True)
class RobustCase:
    """One stand case with a damper of fixed mass: configuration and microscope mass.

    ``matrices`` holds the extended matrices for some tuning. Retuning changes only the
    damper's k2 and c2, so the first-order state matrix is affine in them:
    A(k2, c2) = A0 - k2 P_k - c2 P_c, with A0 the state matrix without the damper's spring
    and damper and P_k, P_c the columns of M_ext^-1 they act through (precomputed).

    Parameters
    ----------
    configuration : int
        A configuration of Table 2.1.
    microscope_mass_kg : float
        The microscope mass Mmic of this case [kg].
    matrices : DamperMatrices
        The stand with the damper mass in this case.
    static_state : array
        The static equilibrium under the held force, as a state (q, q') [rad, rad/s; m, m/s].
    output_row : array
        Maps the state to the microscope's displacement along the force [m].
    """

    configuration: int
    microscope_mass_kg: float
    matrices: dm.DamperMatrices
    static_state: np.ndarray
    output_row: np.ndarray
    # Set in __post_init__ (None only as the dataclass default, hence the ignores).
    _state0: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]
    _spring: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]
    _dashpot: np.ndarray = field(default=None, repr=False)  # type: ignore[arg-type]

    def __post_init__(self):
        m = self.matrices
        n, idx = m.mass.shape[0], np.arange(m.n_stand, m.mass.shape[0])
        stiffness, damping = m.stiffness.copy(), m.damping.copy()
        stiffness[idx, idx] = 0.0
        damping[idx, idx] = 0.0
        state0 = analysis.state_matrix(m.mass, damping, stiffness)
        columns = np.linalg.solve(m.mass, np.eye(n)[:, idx])  # M^-1 e_i, i in idx
        spring = np.zeros((2 * n, 2 * n))
        dashpot = np.zeros((2 * n, 2 * n))
        spring[n:, idx] = columns
        dashpot[n:, n + idx] = columns
        object.__setattr__(self, "_state0", state0)
        object.__setattr__(self, "_spring", spring)
        object.__setattr__(self, "_dashpot", dashpot)

    def state_matrix(self, frequency_hz: float, damping_ratio: float) -> np.ndarray:
        """First-order state matrix with the damper tuned to (f2 [Hz], zeta2).

        Parameters
        ----------
        frequency_hz : float
            Tuning frequency f2 [Hz].
        damping_ratio : float
            Damping ratio zeta2 [-].
        """
        damper = self.matrices.damper.retuned(frequency_hz, damping_ratio)
        return self._state0 - damper.stiffness_n_per_m * self._spring - damper.damping_n_s_per_m * self._dashpot

    def release_modes(self, frequency_hz: float, damping_ratio: float) -> settling.ReleaseModes:
        """The modes of this case's release response with the damper tuned to (f2, zeta2).

        Parameters
        ----------
        frequency_hz, damping_ratio : float
            The tuning, as for :meth:`state_matrix`.
        """
        return settling.release_modes_of_state_matrix(
            self.state_matrix(frequency_hz, damping_ratio), self.static_state, self.output_row
        )

    def settling_time(self, frequency_hz: float, damping_ratio: float) -> float:
        """Envelope settling time [s] of this case with the damper tuned to (f2, zeta2).

        Parameters
        ----------
        frequency_hz, damping_ratio : float
            The tuning, as for :meth:`state_matrix`.
        """
        return settling.envelope_settling_time(self.release_modes(frequency_hz, damping_ratio))


def _checked_list(name: str, values, low: float, high: float) -> tuple:
    try:
        items = tuple(values)
    except TypeError:
        raise ValueError(f"{name} must be a sequence, got {values!r}") from None
    if not items:
        raise ValueError(f"{name} must not be empty")
    out = []
    for v in items:
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{name} entry {v!r} must be a number") from None
        if not (math.isfinite(f) and low <= f <= high):
            raise ValueError(f"{name} entry {v!r} is out of range; allowed: {low:g}..{high:g}")
        out.append(f)
    return tuple(out)


def _configurations(configurations) -> tuple[int, ...]:
    try:
        return check_configurations(configurations)
    except DesignError as error:
        raise DesignError(f"configurations = {configurations!r}: {error}") from None


def case_grid(configurations=None, microscope_masses_kg=None) -> tuple:
    """The cases of the worst case, (configuration, Mmic [kg]) for every microscope mass and
    configuration (default: all of Table 2.1, and the module range of section 4.3,
    :func:`stand_damper.module_masses_kg`, 9, 10 and 12 kg; masses each in 1..50 kg), in that
    order (masses outer).

    Parameters
    ----------
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    microscope_masses_kg : sequence of float, optional
        Mmic values [kg], each in 1..50 (default the module range, 9, 10 and 12 kg).
    """
    configurations = _configurations(configurations)
    microscope_masses_kg = dm.module_masses_kg() if microscope_masses_kg is None else microscope_masses_kg
    masses = _checked_list("microscope_masses_kg", microscope_masses_kg, 1.0, 50.0)
    return tuple((c, m) for m in masses for c in configurations)


def _checked_cases(cases) -> tuple:
    try:
        cases = tuple((c, m) for c, m in cases)
    except (TypeError, ValueError):
        raise ValueError(f"cases = {cases!r} must be pairs (configuration, Mmic [kg])") from None
    if not cases:
        raise ValueError("cases must not be empty")
    _configurations([c for c, _ in cases])
    _checked_list("microscope_masses_kg", [m for _, m in cases], 1.0, 50.0)
    return tuple((int(c), float(m)) for c, m in cases)


def robust_cases(
    design: Design | None = None,
    m2_kg: float = 3.0,
    configurations=None,
    microscope_masses_kg=None,
    directions: str = "horizontal",
    force_n=None,
    cases=None,
) -> list[RobustCase]:
    """The cases of the worst case with their matrices: every configuration with every
    microscope mass (:func:`case_grid`), or the given ``cases``.

    Parameters
    ----------
    design : Design, optional
        Default the thesis design (literal reading); Mmic is replaced per case.
    m2_kg : float
        Damper mass > 0 [kg].
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    microscope_masses_kg : sequence of float
        Mmic values [kg], each in 1..50 (section 4.3: 9-12 kg).
    cases : sequence of (configuration, Mmic), optional
        Instead of the grid of ``configurations`` and ``microscope_masses_kg``.
    directions : str
        The damper's directions (:data:`~microscope_support.damper.parameters.DIRECTIONS`).
    force_n : sequence of 3 float, optional
        The held force at the microscope [N] (default the design's Fx, Fy, Fz).
    """
    design = design or load_design()
    cases = case_grid(configurations, microscope_masses_kg) if cases is None else _checked_cases(cases)
    damper = TunedMassDamper(m2_kg, 3.0, 0.1, directions)
    if damper.mass_kg <= 0:
        raise ValueError(f"m2_kg = {m2_kg!r} is out of range; allowed: m2_kg > 0 kg")
    out = []
    for c, mass in cases:
        d = design if design["Mmic"] == mass else design.with_values(Mmic=mass)
        m = dm.damper_matrices(d, c, damper, force_n)
        direction = m.force_n / np.linalg.norm(m.force_n)
        static = (m.microscope_jacobian.T @ m.force_n) / np.diag(m.stiffness)
        out.append(RobustCase(c, mass, m, static, direction @ m.microscope_jacobian))
    return out


def tuning_settling_times(cases: list[RobustCase], tunings) -> np.ndarray:
    """Envelope settling time [s] of every case for every tuning (f2 [Hz], zeta2):
    shape (len(tunings), len(cases)).

    The state matrices of a block of (tuning, case) pairs go to one stacked eigenvalue
    problem (:func:`settling.release_modes_of_state_matrices`): the same numbers as
    :meth:`RobustCase.settling_time` pair by pair, bit for bit, at a fraction of the cost.

    Parameters
    ----------
    cases : list of RobustCase
        The cases (:func:`robust_cases`).
    tunings : (n, 2) array
        Rows of (f2 [Hz], zeta2 [-]).
    """
    tunings = list(tunings)
    out = np.empty((len(tunings), len(cases)))
    if not tunings or not cases:
        return out
    shapes = {case._state0.shape for case in cases}
    if len(shapes) != 1:  # cases of different sizes: one stack per case
        for j, case in enumerate(cases):
            out[:, j] = tuning_settling_times([case], tunings)[:, 0]
        return out
    # One stacked eigenvalue problem for a block of (tuning, case) pairs: the same numbers
    # as case.settling_time one pair at a time (numpy hands each matrix of a stack to the
    # same LAPACK routine), without the per-pair overhead.
    state0 = np.stack([case._state0 for case in cases])
    spring = np.stack([case._spring for case in cases])
    dashpot = np.stack([case._dashpot for case in cases])
    static = np.stack([case.static_state for case in cases])
    rows = np.stack([case.output_row for case in cases])
    block = max(1, _PAIRS_PER_BLOCK // len(cases))
    for lo in range(0, len(tunings), block):
        chunk = tunings[lo : lo + block]
        k2 = np.empty((len(chunk), len(cases)))
        c2 = np.empty((len(chunk), len(cases)))
        for i, (f2, zeta2) in enumerate(chunk):
            for j, case in enumerate(cases):
                damper = case.matrices.damper.retuned(f2, zeta2)
                k2[i, j], c2[i, j] = damper.stiffness_n_per_m, damper.damping_n_s_per_m
        states = state0 - k2[..., None, None] * spring - c2[..., None, None] * dashpot
        size = states.shape[-1]
        modes = settling.release_modes_of_state_matrices(
            states.reshape(-1, size, size),
            np.broadcast_to(static, (len(chunk), *static.shape)).reshape(-1, static.shape[-1]),
            np.broadcast_to(rows, (len(chunk), *rows.shape)).reshape(-1, rows.shape[-1]),
        )
        out[lo : lo + len(chunk)] = np.array([settling.envelope_settling_time(m) for m in modes]).reshape(
            len(chunk), len(cases)
        )
    return out


def evaluate_case_grid(
    design: Design | None, m2_kg: float, tunings, cases, directions: str = "horizontal", force_n=None
) -> np.ndarray:
    """Envelope settling time [s] of each case for each damper tuning: a pure function of
    plain inputs, for chunked or parallel evaluation.

    Parameters
    ----------
    design : Design or None
        The stand (None: the thesis design); Mmic is replaced per case.
    m2_kg : float
        Damper mass > 0 [kg].
    tunings : sequence of (f2 [Hz], zeta2)
    cases : sequence of (configuration, Mmic [kg])
        E.g. :func:`case_grid` or a chunk of it.
    directions : str
        The damper's directions.
    force_n : sequence of 3 float, optional
        The held force at the microscope [N] (default the design's Fx, Fy, Fz).

    Returns
    -------
    numpy.ndarray
        Shape (len(tunings), len(cases)); chunks of the cases concatenate along axis 1,
        chunks of the tunings along axis 0.
    """
    tunings = [(float(f2), float(zeta2)) for f2, zeta2 in tunings]
    return tuning_settling_times(
        robust_cases(design, m2_kg, directions=directions, force_n=force_n, cases=cases), tunings
    )


def case_settling_times(cases: list[RobustCase], frequency_hz: float, damping_ratio: float) -> np.ndarray:
    """Envelope settling time [s] of every case for one tuning.

    Parameters
    ----------
    cases : list of RobustCase
        The cases (:func:`robust_cases`).
    frequency_hz : float
        Tuning frequency f2 [Hz].
    damping_ratio : float
        Damping ratio zeta2 [-].
    """
    return tuning_settling_times(cases, [(frequency_hz, damping_ratio)])[0]


def worst_case_settling_time(cases: list[RobustCase], frequency_hz: float, damping_ratio: float) -> float:
    """Largest envelope settling time [s] over the cases.

    Parameters
    ----------
    cases, frequency_hz, damping_ratio
        As for :func:`case_settling_times`.
    """
    return float(np.max(case_settling_times(cases, frequency_hz, damping_ratio)))


@dataclass(frozen=True)
class RobustDesign:
    """Result of :func:`robust_damper` (the same inputs give the same result).

    Attributes
    ----------
    mass_ratio : float                mu = m2 / m1
    structure_mass_kg : float         m1 (the model's effective mass)
    damper : TunedMassDamper          the optimum (m2, f2, zeta2, directions)
    worst_case_s : float              worst-case envelope settling time [s]
    case_settling_times_s : tuple     per case, in the order of ``cases``
    cases : tuple of (configuration, Mmic)
    evaluations : int                 worst-case evaluations used
    method : str
    grid : dict                       f2_hz, zeta2 and worst_case_s of the initial grid
    """

    mass_ratio: float
    structure_mass_kg: float
    damper: TunedMassDamper
    worst_case_s: float
    case_settling_times_s: tuple
    cases: tuple
    evaluations: int
    method: str
    grid: dict = field(default_factory=dict, repr=False)

    @property
    def worst_case(self) -> tuple:
        """(configuration, Mmic) of the worst case."""
        return self.cases[int(np.argmax(self.case_settling_times_s))]


def robust_damper(
    mu: float,
    design: Design | None = None,
    m1_kg: float | None = None,
    configurations=None,
    microscope_masses_kg=None,
    directions: str = "horizontal",
    f2_bounds_hz=F2_BOUNDS_HZ,
    zeta2_bounds=ZETA2_BOUNDS,
    grid_size=(9, 7),
    max_evaluations: int = 150,
    method: str = "grid-nelder-mead",
    seed: int = 0,
    cases: list[RobustCase] | None = None,
    n_jobs: int = 1,
    client=None,
) -> RobustDesign:
    """The damper tuning (f2, zeta2) of minimum worst-case settling time for a mass ratio.

    Parameters
    ----------
    mu : float
        Mass ratio m2/m1 in (0, 1].
    design : Design, optional
        Default the thesis design (literal reading).
    m1_kg : float, optional
        Effective mass; default the model's own (:func:`stand_damper.stand_equivalent_sdof`,
        configuration 4 with the design's Mmic).
    configurations, microscope_masses_kg, directions
        The cases (see :func:`robust_cases`; default all configurations).
    f2_bounds_hz, zeta2_bounds : (low, high)
        Search bounds.
    grid_size : (n_f2, n_zeta2)
        Points of the initial grid (method "grid-nelder-mead"), each >= 2.
    max_evaluations : int
        Evaluations of the worst case allowed to the local (Nelder-Mead) search, or to
        differential evolution in total (approximately).
    method : {"grid-nelder-mead", "differential-evolution"}
    seed : int
        Seed of differential evolution (the grid method is deterministic).
    cases : list of RobustCase, optional
        Precomputed cases (must have m2 = mu m1).
    n_jobs, client : int, dask.distributed.Client, optional
        Where the initial grid (every tuning against every case, the bulk of the work) is
        evaluated: in this process, on ``n_jobs`` joblib processes or on a Dask cluster
        (:func:`microscope_support.parallel.map_chunks`), one chunk of tunings per
        worker; the result is the same, bit for bit. The local search that follows is
        sequential (each step depends on the last) and runs here.
    """
    if not (isinstance(mu, (int, float)) and math.isfinite(mu) and 0 < mu <= 1):
        raise ValueError(f"mu = {mu!r} is out of range; allowed: 0 < mu <= 1")
    if method not in OPTIMISATION_METHODS:
        raise ValueError(f"method = {method!r} is not one of {OPTIMISATION_METHODS}")
    (f_lo, f_hi), (z_lo, z_hi) = (
        _bounds("f2_bounds_hz", f2_bounds_hz, 0.0),
        _bounds("zeta2_bounds", zeta2_bounds, 0.0),
    )
    design = design or load_design()
    if m1_kg is None:
        m1_kg = dm.stand_equivalent_sdof(design, 4)[0].mass_kg
    m2 = mu * m1_kg
    if cases is None:
        cases = robust_cases(design, m2, configurations, microscope_masses_kg, directions)
    evaluations = 0
    scale = np.array([f_hi - f_lo, z_hi - z_lo])
    low = np.array([f_lo, z_lo])

    def objective(x_unit: np.ndarray) -> float:
        nonlocal evaluations
        evaluations += 1
        f2, zeta2 = low + np.clip(x_unit, 0.0, 1.0) * scale
        return worst_case_settling_time(cases, f2, zeta2)

    grid = {}
    if method == "grid-nelder-mead":
        n_f, n_z = (int(n) for n in grid_size)
        if n_f < 2 or n_z < 2:
            raise ValueError(f"grid_size = {grid_size!r}: each entry must be >= 2")
        uf, uz = np.linspace(0, 1, n_f), np.linspace(0, 1, n_z)
        tunings = [tuple(low + np.array([a, b]) * scale) for a in uf for b in uz]
        workers = parallel.n_workers(n_jobs, client)
        chunks = parallel.split_rows(tunings, max(1, math.ceil(len(tunings) / workers)))
        values = parallel.concatenate(
            parallel.map_chunks(
                tuning_settling_times, chunks, args=(cases,), chunk_argument=1, n_jobs=n_jobs, client=client
            )
        )
        values = values.max(axis=1).reshape(n_f, n_z)  # the worst case of each tuning
        evaluations += len(tunings)
        grid = {"f2_hz": low[0] + uf * scale[0], "zeta2": low[1] + uz * scale[1], "worst_case_s": values}
        best = None
        # Nelder-Mead from the two best grid points (a minimax surface can have two valleys).
        for flat in np.argsort(values, axis=None)[:2]:
            i, j = np.unravel_index(flat, values.shape)
            x0 = np.array([uf[i], uz[j]])
            res = optimize.minimize(
                objective,
                x0,
                method="Nelder-Mead",
                bounds=[(0, 1), (0, 1)],
                options={
                    "maxfev": max_evaluations // 2,
                    "xatol": 1e-4,
                    "fatol": 1e-4,
                    "initial_simplex": [x0, x0 + [0.5 / (n_f - 1), 0], x0 + [0, 0.5 / (n_z - 1)]],
                },
            )
            if best is None or res.fun < best.fun:
                best = res
        assert best is not None
        x_best = best.x
    else:
        res = optimize.differential_evolution(
            objective,
            [(0, 1), (0, 1)],
            seed=seed,
            popsize=8,
            maxiter=max(1, max_evaluations // 16),
            tol=1e-4,
            polish=False,
            init="sobol",
        )
        x_best = res.x
    f2, zeta2 = low + np.clip(x_best, 0, 1) * scale
    times = case_settling_times(cases, f2, zeta2)
    return RobustDesign(
        mu,
        float(m1_kg),
        TunedMassDamper(m2, float(f2), float(zeta2), directions),
        float(times.max()),
        tuple(float(t) for t in times),
        tuple((c.configuration, c.microscope_mass_kg) for c in cases),
        evaluations,
        method,
        grid,
    )


def _bounds(name: str, bounds, minimum: float) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {bounds!r} must be two numbers (low, high)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and minimum < lo < hi):
        raise ValueError(f"{name} = {bounds!r} is out of range; allowed: {minimum:g} < low < high, finite")
    return lo, hi


def robust_designs(mass_ratios, design: Design | None = None, **kwargs) -> dict:
    """:func:`robust_damper` for each mass ratio (sorted, duplicates once): mu -> RobustDesign.

    Parameters
    ----------
    mass_ratios : sequence of float
        Mass ratios mu = m2/m1 [-].
    design : Design, optional
        Default the thesis design.
    **kwargs
        Passed to :func:`robust_damper`.
    """
    design = design or load_design()
    if "m1_kg" not in kwargs or kwargs["m1_kg"] is None:
        kwargs["m1_kg"] = dm.stand_equivalent_sdof(design, 4)[0].mass_kg
    return {float(mu): robust_damper(float(mu), design, **kwargs) for mu in sorted(set(mass_ratios))}


def case_table(
    damper: TunedMassDamper | None, design: Design | None = None, configurations=None, microscope_masses_kg=None
) -> pd.DataFrame:
    """Every case re-evaluated with :func:`stand_damper.stand_with_damper` (``None``: no
    damper): first frequency and damping, and the settling time by every definition,
    including the envelope time (the robust objective) and the time measured on the response.

    Parameters
    ----------
    damper : TunedMassDamper or None
        The damper (None: the bare stand).
    design : Design, optional
        Default the thesis design; Mmic is replaced per case.
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    microscope_masses_kg : sequence of float, optional
        Mmic values [kg] (default the module range).
    """
    design = design or load_design()
    rows = []
    for c, mass in case_grid(configurations, microscope_masses_kg):
        d = design if design["Mmic"] == mass else design.with_values(Mmic=mass)
        r = dm.stand_with_damper(d, c, damper)
        row = {
            "configuration": c,
            "microscope_mass_kg": mass,
            "first_frequency_hz": r.first_frequency_hz,
            "damping_ratio_pct": 100 * r.first_damping_ratio,
        }
        row.update({f"settling_{k}_s": v for k, v in r.settling_times.items()})
        rows.append(row)
    return pd.DataFrame(rows)


def tradeoff(mass_ratios, design: Design | None = None, **kwargs) -> pd.DataFrame:
    """Robust design for each mass ratio, as :func:`tradeoff_table`.

    Parameters
    ----------
    mass_ratios, design, **kwargs
        As for :func:`robust_designs`.
    """
    return tradeoff_table(robust_designs(mass_ratios, design, **kwargs))


def tradeoff_table(designs: dict, window_s: float | None = None) -> pd.DataFrame:
    """One row per robust design: mu, m2 [kg], f2 [Hz], zeta2, worst-case settling time [s]
    (``inf`` beyond ``window_s`` if given; by default not capped: the settling time is
    followed as long as the design needs), the worst case (configuration, Mmic [kg]) and the
    worst-case evaluations used (no timings: the same inputs give the same table).

    Parameters
    ----------
    designs : dict
        mu -> RobustDesign (:func:`robust_designs`).
    window_s : float, optional
        If given, a worst case beyond this time after the release [s] is ``inf`` (e.g.
        :func:`settling.default_window_s`); default not capped.
    """
    window_s = math.inf if window_s is None else float(window_s)
    rows = []
    for mu, r in sorted(designs.items()):
        c, mass = r.worst_case
        rows.append(
            {
                "mu": mu,
                "m2_kg": r.damper.mass_kg,
                "f2_hz": r.damper.frequency_hz,
                "zeta2": r.damper.damping_ratio,
                "worst_case_s": settling.within_window(r.worst_case_s, window_s),
                "worst_configuration": c,
                "worst_microscope_mass_kg": mass,
                "evaluations": r.evaluations,
            }
        )
    columns = [
        "mu",
        "m2_kg",
        "f2_hz",
        "zeta2",
        "worst_case_s",
        "worst_configuration",
        "worst_microscope_mass_kg",
        "evaluations",
    ]
    return pd.DataFrame(rows, columns=columns)


def sensitivity_map(
    damper: TunedMassDamper,
    f2_shifts_pct,
    zeta2_factors,
    design: Design | None = None,
    configurations=None,
    microscope_masses_kg=None,
    cases: list[RobustCase] | None = None,
    window_s: float | None = None,
) -> pd.DataFrame:
    """Worst-case envelope settling time [s] of a detuned or degraded damper.

    Parameters
    ----------
    damper : TunedMassDamper
        The nominal damper.
    f2_shifts_pct : sequence of float
        Frequency shifts [%] of f2 (e.g. -20..20), each > -100.
    zeta2_factors : sequence of float
        Remaining fraction of zeta2 (e.g. 0.1..1 for a leaking viscous damper), each >= 0.

    window_s : float, optional
        If given, a worst case beyond this time after the release [s] is ``inf`` (e.g.
        :func:`settling.default_window_s`, the thesis's 14.99 s); default not capped.
    design, configurations, microscope_masses_kg
        The cases, as for :func:`case_table`.
    cases : list of RobustCase, optional
        Cases already built (instead of the three above).

    Returns
    -------
    DataFrame
        Index: zeta2 factor, columns: f2 shift [%], values: worst-case settling time [s].
    """
    window_s = math.inf if window_s is None else float(window_s)
    shifts = _checked_list("f2_shifts_pct", f2_shifts_pct, -99.0, 1000.0)
    factors = _checked_list("zeta2_factors", zeta2_factors, 0.0, 100.0)
    if cases is None:
        cases = robust_cases(design, damper.mass_kg, configurations, microscope_masses_kg, damper.directions)
    tunings = [(damper.frequency_hz * (1 + s / 100), damper.damping_ratio * k) for k in factors for s in shifts]
    worst = tuning_settling_times(cases, tunings).max(axis=1).reshape(len(factors), len(shifts))
    worst = np.where(worst <= window_s, worst, np.inf)
    return pd.DataFrame(
        worst, index=pd.Index(factors, name="zeta2_factor"), columns=pd.Index(shifts, name="f2_shift_pct")
    )


def comparison_table(
    dampers: dict, design: Design | None = None, configurations=None, microscope_masses_kg=None
) -> tuple[pd.DataFrame, dict]:
    """Worst and mean settling times of named dampers over all cases, re-evaluated.

    Parameters
    ----------
    dampers : dict
        Name -> TunedMassDamper (None: no damper).
    design, configurations, microscope_masses_kg
        The cases, as for :func:`case_table`.

    Returns
    -------
    (DataFrame, dict)
        One row per damper: ``damper`` (its name), ``m2_kg``, ``f2_hz``, ``zeta2`` (NaN
        without a damper), ``worst_envelope_s`` and ``worst_measured_s`` (the worst envelope
        and measured settling times over the cases), ``worst_configuration`` and
        ``worst_microscope_mass_kg`` (the case of the worst envelope time) and
        ``mean_envelope_s``; and the per-case tables (:func:`case_table`) by name.
    """
    rows, tables = [], {}
    for name, damper in dampers.items():
        table = case_table(damper, design, configurations, microscope_masses_kg)
        tables[name] = table
        worst = table.loc[table["settling_envelope_s"].idxmax()]
        rows.append(
            {
                "damper": name,
                "m2_kg": 0.0 if damper is None else damper.mass_kg,
                "f2_hz": math.nan if damper is None else damper.frequency_hz,
                "zeta2": math.nan if damper is None else damper.damping_ratio,
                "worst_envelope_s": float(table["settling_envelope_s"].max()),
                "worst_measured_s": float(table["settling_measured_s"].max()),
                "worst_configuration": int(worst["configuration"]),
                "worst_microscope_mass_kg": float(worst["microscope_mass_kg"]),
                "mean_envelope_s": float(table["settling_envelope_s"].mean()),
            }
        )
    return pd.DataFrame(rows), tables
