"""``evaluate``: one design in one configuration, with the thesis's measures.

>>> from microscope_support import load_design, evaluate
>>> result = evaluate(load_design(), configuration=4)
>>> round(float(result.frequencies_hz[0]), 2)
3.04

The cheap results (modes' frequencies and damping ratios, static deflection, settling
time) are computed at once; mode shapes, the time response and S only when asked for.
"""

from __future__ import annotations

import math
from functools import cached_property, lru_cache

import numpy as np
import pandas as pd

from microscope_support.dynamics import analysis
from microscope_support.dynamics import findings as validity
from microscope_support.dynamics import metrics, objective
from microscope_support.design import Design, DesignError, load_design
from microscope_support.model.loads import StepLoad, thesis_load
from microscope_support.model.matrices import POINTS, StandMatrices, stand_matrices
from microscope_support.model.naming import COORDINATES

__all__ = ["VELOCITY_MEASURES", "force_vector", "Result", "evaluate"]

#: Velocity measures for S: the component along the force, or the speed (magnitude).
VELOCITY_MEASURES = ("force_direction", "magnitude")

_FORCE_NAMES = ("Fx", "Fy", "Fz")


@lru_cache(maxsize=1)
def _thesis_load() -> StepLoad:
    """The default load (eq. 2.1.1), built once: a StepLoad is immutable."""
    return thesis_load()


def force_vector(design: Design, force_n) -> np.ndarray:
    """The held force at the microscope [N], (3,): the design's ``Fx, Fy, Fz`` unless
    ``force_n`` is given; a zero or non-finite force is refused.

    Parameters
    ----------
    design : Design
        The design (its Fx, Fy, Fz).
    force_n : sequence of 3 float or None
        The held force [N] instead of the design's.
    """
    if force_n is None:
        force = np.array(design.values_of(_FORCE_NAMES), dtype=float)
    else:
        force = np.asarray(force_n, dtype=float).reshape(-1)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise DesignError(f"force_n must be three finite components (Fx, Fy, Fz) in N, got {force_n!r}")
    if not np.count_nonzero(force):
        raise validity.ValidityError([validity.zero_force_finding()])
    return force


class Result:
    """Results of :func:`evaluate` for one design in one configuration.

    SI units unless the name says otherwise. Axes are those of the thesis's Adams model:
    x and z horizontal, **y vertical (up)**; the thesis's load "Fz" is therefore a
    horizontal force (see README.md, "Axes").

    Attributes
    ----------
    design : Design
        The design evaluated.
    configuration : int, mapping or None
        As passed to :func:`evaluate` (1-6: Table 2.1).
    frequencies_hz : (n,) ndarray
        Undamped natural frequency [Hz] of every mode, ascending (overdamped modes included).
    damping_ratios : (n,) ndarray
        Damping ratio of the same modes (>= 1 for an overdamped mode).
    first_mode : int
        Index in ``frequencies_hz`` of the first underdamped mode, the one eq. 1.4.1 uses.
    first_frequency_hz, first_damping_ratio : float
        Frequency [Hz] and damping ratio of that mode (the thesis's f1 and zeta1).
    static_deflection_mm : float
        Static deflection [mm] of the microscope along the force, under ``force_n``.
    settling_time_s : float
        2 % settling time [s] of eq. 1.4.1 from the first underdamped mode.
    objective_s_mm : float
        The objective S of eq. 2.1.2 [mm] (computed on first use: the exact time response).
    force_n : (3,) ndarray
        Held force at the microscope (Fx, Fy, Fz) [N]; ``force_direction`` its unit vector.
    eigenvalues : (2n,) ndarray
        Eigenvalues of the state matrix [1/s].
    matrices : StandMatrices
        Mass, damping, stiffness matrices and the point Jacobians.
    t_end_s, t_step_s : float
        Simulated time and output step of S [s].

    Tables: :attr:`modes` (every mode as Adams lists it), :attr:`static_deflections_mm`
    (every point), :meth:`mode_shape_table` (mode shapes by coordinate),
    :meth:`mode_displacements` (a mode by point and axis); :meth:`summary` and
    :meth:`to_frame` give the headline numbers; :meth:`response` the time response.
    """

    def __init__(
        self,
        design: Design,
        configuration,
        matrices: StandMatrices,
        force_n,
        load: StepLoad,
        t_end_s: float,
        t_step_s: float,
        velocity_measure: str,
    ):
        """Analyse a design (use :func:`evaluate`, which checks the arguments first).

        Parameters
        ----------
        design : Design
            The design.
        configuration : int, mapping or None
            As for :func:`evaluate`.
        matrices : StandMatrices
            Its matrices in that configuration.
        force_n : (3,) array
            The held force at the microscope [N].
        load : StepLoad
            The load factor over time (eq. 2.1.1).
        t_end_s, t_step_s : float
            End and output step of the simulated response [s].
        velocity_measure : str
            The velocity S sums (:data:`VELOCITY_MEASURES`).
        """
        self.design = design
        self.configuration = configuration
        self.matrices = matrices
        self.force_n = force_n
        self.load = load
        self.t_end_s = t_end_s
        self.t_step_s = t_step_s
        self.velocity_measure = velocity_measure
        m = matrices
        n_stand = len(COORDINATES)
        # The stand's K and C are diagonal in joint coordinates (with a damper too): then one
        # LU solve gives A, and a Cholesky factorisation proves the mass matrix positive
        # definite and well conditioned (analysis.diagonal_state_matrix).
        a = None
        if isinstance(m, StandMatrices):
            stiffness_diagonal = m.stiffness.diagonal()
            damping_diagonal = m.damping.diagonal()
            if np.count_nonzero(m.stiffness) == np.count_nonzero(stiffness_diagonal) and np.count_nonzero(
                m.damping
            ) == np.count_nonzero(damping_diagonal):
                a = analysis.diagonal_state_matrix(m.mass, damping_diagonal, stiffness_diagonal)
        if a is None:
            # No quick proof: the exact checks decide (eigenvalues of M, its condition).
            mass_eigenvalues = analysis.check_mass_matrix(m.mass)  # ModelError: beyond double precision
            findings = validity.mass_matrix_findings(m.mass, configuration, mass_eigenvalues)
            validity.raise_errors(findings)
            a = analysis.state_matrix(m.mass, m.damping, m.stiffness, check=False)  # checked above
        else:
            # M is positive definite (Cholesky) with cond(M) <= MAX_MASS_CONDITION: the mass
            # matrix part of the validity check (findings.mass_matrix_findings) has passed.
            findings = []
        microscope_jacobian = m.microscope_jacobian
        #: (n,) coordinates of the static equilibrium under the held force (joint rotations
        #: [rad], then any damper displacements; K is diagonal, so q = K^-1 J_mic^T F).
        self.static_coordinates = static = (microscope_jacobian.T @ force_n) / m.stiffness.diagonal()
        # The linear range under the largest force the load applies (its factor peaks at a
        # breakpoint: each STEP blend is monotone), 1 x force_n for eq. 2.1.1.
        peak = max(1.0, load.peak())
        if peak == 1.0:
            findings += validity.static_findings(design, configuration, static[:n_stand], force_n)
        else:
            findings += validity.static_findings(
                design, configuration, peak * static[:n_stand], peak * np.asarray(force_n, dtype=float)
            )
        #: Eigenvalues of the state matrix [1/s] (undamped, C = 0: with their real parts,
        #: which are rounding, set to 0; :func:`~.analysis.undamped_eigenvalues`).
        self.eigenvalues = analysis.eigenvalues(a, overwrite_a=True)  # a is ours: LAPACK may overwrite it
        if not np.count_nonzero(m.damping):
            self.eigenvalues = analysis.undamped_eigenvalues(self.eigenvalues)
        f, z, _, _ = analysis.modal_properties(self.eigenvalues)
        #: Undamped natural frequencies [Hz] of all modes, ascending (an array, not the mode
        #: numbering: mode k is row k of :attr:`modes`).
        self.frequencies_hz = f
        #: Damping ratios of the same modes.
        self.damping_ratios = z
        # math.sqrt of the dot product is np.linalg.norm's own formula for a vector.
        direction = force_n / math.sqrt(float(force_n @ force_n))
        self.force_direction = direction
        self._static_deflection_mm = float(direction @ (microscope_jacobian @ static)) * 1e3
        underdamped = z < 1
        first = int(underdamped.argmax()) if np.count_nonzero(underdamped) else None
        #: 2 % settling time [s] of eq. 1.4.1 from the first mode (inf for an undamped mode,
        #: which never settles).
        self.settling_time_s = math.inf
        if first is not None and z[first] > 1e-12:
            self.settling_time_s = metrics.settling_time(2 * math.pi * float(f[first]), float(z[first]))
        findings += validity.modal_findings(
            configuration, z, first, self.settling_time_s, t_end_s - load.release_time_s()
        )
        validity.raise_errors(findings)
        assert first is not None  # no underdamped mode is an error, raised above
        #: Index of the first (lowest-frequency, underdamped) mode in frequencies_hz.
        self.first_mode = first
        #: What the validity check found (:mod:`microscope_support.validity`): warnings, and
        #: errors of scope "force" (raised when a force-dependent quantity is asked for).
        self.findings = tuple(findings)

    @property
    def warnings(self) -> tuple[str, ...]:
        """The validity check's caveats for this result, in words (empty: none): its
        warnings and, beyond the linear range, why the force-dependent quantities raise."""
        return tuple(f.message for f in self.findings if f.severity == validity.WARNING or f.scope == "force")

    @property
    def within_linear_range(self) -> bool:
        """Whether the static deflection under the load stays inside the linear range
        (:data:`~microscope_support.validity.LINEAR_ROTATION_LIMIT_RAD`); if not, the static
        deflections, the response and S raise :class:`~microscope_support.validity.ValidityError`."""
        return not any(f.kind == "linear_range" for f in self.findings)

    def require_linear_range(self) -> None:
        """Raise :class:`~microscope_support.validity.ValidityError` if the design is beyond
        the linear range under its load (what the force-dependent quantities call)."""
        validity.raise_errors(self.findings, scopes=("force",))

    @property
    def static_deflection_mm(self) -> float:
        """Static deflection [mm] of the microscope along the force, under force_n."""
        self.require_linear_range()
        return self._static_deflection_mm

    @property
    def settled_in_objective_window(self) -> bool:
        """Whether the response settles (eq. 1.4.1) inside the window S of eq. 2.1.2 sums."""
        return not any(f.kind in ("undamped", "not_settled_in_window") for f in self.findings)

    def __repr__(self) -> str:
        overdamped = self.first_mode
        note = f", {overdamped} overdamped mode(s) below it" if overdamped else ""
        static = (
            f"static={self._static_deflection_mm:.3f} mm"
            if self.within_linear_range
            else "static: beyond the linear range"
        )
        return (
            f"Result(configuration={self.configuration!r}, f1={self.first_frequency_hz:.3f} Hz, "
            f"zeta1={self.first_damping_ratio:.4f}{note}, {static}, "
            f"t_s={self.settling_time_s:.2f} s)"
        )

    @property
    def first_frequency_hz(self) -> float:
        """Undamped natural frequency [Hz] of the first underdamped mode (the thesis's f1)."""
        return float(self.frequencies_hz[self.first_mode])

    @property
    def first_damping_ratio(self) -> float:
        """Damping ratio of the first underdamped mode (the thesis's zeta1)."""
        return float(self.damping_ratios[self.first_mode])

    @cached_property
    def modes(self) -> pd.DataFrame:
        """All modes as Adams lists them (sorted by damped frequency, section 2.2)."""
        return analysis.adams_mode_table(self.eigenvalues)

    @cached_property
    def mode_shapes(self):
        """(frequencies_hz, damping_ratios, shapes): shapes (n_dof, n_modes) complex
        coordinates of every mode, in the numbering of :attr:`modes` (Adams's order, by
        damped frequency), normalised to a largest entry of 1."""
        m = self.matrices
        return analysis.adams_mode_shapes(m.mass, m.damping, m.stiffness)

    def mode_shape_table(self) -> pd.DataFrame:
        """The complex mode shapes of :attr:`mode_shapes`, labelled.

        Rows: the 12 joint rotations (``Ox`` ... ``Cz``: joint, then axis; rad per unit
        of the largest entry). Columns: every mode, numbered 1, 2, ... as in :attr:`modes`
        (Adams's order, by damped frequency; an overdamped mode's column is its slower
        real motion); ``frame.attrs`` holds ``frequencies_hz`` and ``damping_ratios``.
        """
        frequencies, ratios, shapes = self.mode_shapes
        names = getattr(self.matrices, "coordinate_names", COORDINATES)
        table = pd.DataFrame(
            shapes,
            index=pd.Index(names, name="coordinate"),
            columns=pd.Index(range(1, shapes.shape[1] + 1), name="mode"),
        )
        table.attrs["frequencies_hz"] = frequencies.tolist()
        table.attrs["damping_ratios"] = ratios.tolist()
        return table

    def check_mode(self, mode: int) -> int:
        """``mode`` as a mode number of :attr:`modes` (1-based, Adams's order), or a
        :class:`~microscope_support.design.DesignError` naming the allowed numbers.

        Parameters
        ----------
        mode : int
            The mode number asked for.
        """
        count = len(self.modes)
        if isinstance(mode, bool) or not isinstance(mode, (int, np.integer)) or not 1 <= mode <= count:
            raise DesignError(
                f"mode = {mode!r} is not a mode number; allowed: an integer 1..{count} "
                f"(the rows of Result.modes, Adams's order)"
            )
        return int(mode)

    def mode_displacements(self, mode: int = 1) -> pd.DataFrame:
        """Displacement pattern of one mode at every point (rows: POINTS; columns x, y, z).

        Parameters
        ----------
        mode : int
            Mode number as in :attr:`modes` and :meth:`mode_shape_table` (Adams's order).

        Returns
        -------
        pandas.DataFrame
            Real displacement [m per unit largest rotation] at the phase of the largest entry.
        """
        _, _, shapes = self.mode_shapes
        u = np.einsum("pij,j->pi", self.matrices.point_jacobians, shapes[:, self.check_mode(mode) - 1]).real
        return pd.DataFrame(u, index=pd.Index(list(POINTS), name="point"), columns=["x", "y", "z"])

    @cached_property
    def static_deflections_mm(self) -> pd.DataFrame:
        """Static displacement [mm] of every point (rows POINTS; columns x, y, z, along_force)."""
        self.require_linear_range()
        u = np.einsum("pij,j->pi", self.matrices.point_jacobians, self.static_coordinates) * 1e3
        table = pd.DataFrame(u, index=list(POINTS), columns=["x", "y", "z"])
        table["along_force"] = u @ self.force_direction
        return table

    def time_grid(self, t_step_s: float | None = None) -> np.ndarray:
        """Output times 0, dt, ..., t_end [s].

        Parameters
        ----------
        t_step_s : float, optional
            Output step [s] (default the result's ``t_step_s``).
        """
        dt = self.t_step_s if t_step_s is None else t_step_s
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"t_step_s = {dt} must be > 0")
        n = int(round(self.t_end_s / dt))
        return np.linspace(0.0, n * dt, n + 1)

    def response(self, time_s=None, *, relative: bool = False) -> analysis.Response:
        """Exact response of the microscope (x, y, z displacement [m] and velocity [m/s])
        to force_n * load(t) at the output times (default: the thesis grid).

        Parameters
        ----------
        time_s : (N,) array, optional
            Output times [s], non-decreasing, from 0.
        relative : bool
            Allow the response beyond the linear range, for measures relative to the release
            amplitude only (a settling time): its shape does not depend on the force's size.
            Default False: beyond the linear range it raises ``ValidityError``.

        Returns
        -------
        analysis.Response
        """
        if not relative:
            self.require_linear_range()
        m = self.matrices
        t = self.time_grid() if time_s is None else time_s
        load_vector = m.microscope_jacobian.T @ self.force_n
        return analysis.load_response(m.mass, m.damping, m.stiffness, load_vector, m.microscope_jacobian, self.load, t)

    def velocity_for_objective(self, response: analysis.Response) -> np.ndarray:
        """The velocity S sums: along the force, or the speed (``velocity_measure``).

        Parameters
        ----------
        response : Response
            A response of this result (:meth:`response`).
        """
        if self.velocity_measure == "magnitude":
            return np.linalg.norm(response.velocity, axis=0)
        return self.force_direction @ response.velocity

    @cached_property
    def objective_s_mm(self) -> float:
        """The objective S of eq. 2.1.2 [mm] on the thesis's output grid (computed by
        :func:`microscope_support.dynamics.objective.release_objective_s_mm`, the one
        implementation: only the window S sums and only the velocity it uses)."""
        self.require_linear_range()
        return objective.release_objective_s_mm(self)

    @cached_property
    def travelled_distance_mm(self) -> float:
        """The plain integral of |v| dt from 5 s to t_end [mm] (compare S = 4/3 of it)."""
        r = self.response(self.time_grid(1e-3))
        return metrics.travelled_distance(r.time_s, self.velocity_for_objective(r)) * 1e3

    def summary(self) -> dict:
        """The headline numbers as a flat dict (for tables): f1 [Hz], zeta1, static
        deflection [mm], settling time [s] and the objective S [mm]."""
        return {
            "first_frequency_hz": float(self.first_frequency_hz),
            "damping_ratio": float(self.first_damping_ratio),
            "static_deflection_mm": float(self.static_deflection_mm),
            "settling_time_s": float(self.settling_time_s),
            "objective_s_mm": float(self.objective_s_mm),
        }

    def to_frame(self) -> pd.DataFrame:
        """:meth:`summary` as a one-row DataFrame indexed by configuration.

        ``pd.concat([evaluate(design, c).to_frame() for c in range(1, 7)])`` is the table of
        the six configurations.
        """
        key = self.configuration if isinstance(self.configuration, (int, np.integer)) else str(self.configuration)
        return pd.DataFrame([self.summary()], index=pd.Index([key], name="configuration"))


def evaluate(
    design: Design | None = None,
    configuration=4,
    *,
    force_n=None,
    load: StepLoad | None = None,
    t_end_s: float = 20.0,
    t_step_s: float = 0.02,
    velocity_measure: str = "force_direction",
) -> Result:
    """Evaluate one design in one configuration.

    Parameters
    ----------
    design : Design, optional
        Default: :func:`load_design` (Table 2.2, literal reading).
    configuration : int, mapping or None
        1-6 (Table 2.1), or a mapping of axis angles [rad] (``{"axis1": ..., "axis3": ...}``),
        or None to keep the design's own axis angles.
    force_n : (3,) array, optional
        Constant term of the force at the microscope [N]; default the design's
        (Fx, Fy, Fz) = (0, 0, -10) N.
    load : StepLoad, optional
        Load factor in time; default :func:`~.loads.thesis_load` (eq. 2.1.1).
    t_end_s, t_step_s : float
        Simulated time and output step for S (section 2.1.7: 20 s and 0.02 s).
    velocity_measure : {"force_direction", "magnitude"}
        Which velocity of the microscope S sums (book/model-readings.md).

    Returns
    -------
    Result

    Raises
    ------
    ValidityError
        If the design is outside what the linear model can answer
        (:mod:`microscope_support.validity`: a mass matrix that is not positive definite, a
        zero force, a static deflection beyond the linear range, no underdamped mode).
        A :class:`~microscope_support.design.DesignError`, like every bad argument.

    Warns
    -----
    ValidityWarning
        If the model answers with a caveat (an undamped first mode; a response that has not
        settled inside S's window); the messages stay on ``result.warnings``.
    """
    if design is None:
        design = load_design()
    if not isinstance(design, Design):
        raise DesignError(f"design must be a Design (from load_design()), got {type(design).__name__}")
    if velocity_measure not in VELOCITY_MEASURES:
        raise DesignError(f"velocity_measure {velocity_measure!r} is not one of {VELOCITY_MEASURES}")
    if not (math.isfinite(t_end_s) and t_end_s > 5.01):
        raise DesignError(f"t_end_s = {t_end_s} must be finite and > 5.01 s (after the release)")
    if not (math.isfinite(t_step_s) and 0 < t_step_s <= t_end_s / 4):
        raise DesignError(f"t_step_s = {t_step_s} must be in (0, t_end_s/4]")
    matrices = stand_matrices(design, configuration)
    result = Result(
        design,
        configuration,
        matrices,
        force_vector(design, force_n),
        load or _thesis_load(),
        t_end_s,
        t_step_s,
        velocity_measure,
    )
    if result.findings and validity.called_from_outside():
        validity.emit(result.findings, stacklevel=3)
    return result
