"""The stand with a tuned mass damper (TMD): thesis section 5.2.1 in the multibody model.

The damper (:class:`~microscope_support.damper.parameters.TunedMassDamper`) is a point mass
``m2`` at the Yoke's centre of mass, moving relative to it along ``d`` directions
(``"horizontal"``, ``"force"`` or ``"3d"``), each with a spring ``k2`` and a viscous damper
``c2``. In the other directions the mass is carried rigidly by the Yoke; it adds no rotary
inertia.

Equations of motion
-------------------
With x = (q, u) (12 joint rotations [rad], then u [m]),

    M_ext = [[M + m2 J^T J, m2 J^T E], [m2 E^T J, m2 E^T E]],
    K_ext = diag(K, k2 1_d),   C_ext = diag(C, c2 1_d),

(``M_ext`` derived with sympy in :mod:`microscope_support.damper.derivation`, lambdified and
cached on disk like the stand's by :mod:`microscope_support.model.codegen`, keyed also by
that file), and a force f at the microscope enters as (J_mic^T f, 0).

With gravity off the static equilibrium under a force at the microscope has u = 0: the
damper does not change the static deflection (section 5.2 reports none either).

Settling time with a damper
---------------------------
With a TMD the modes near the first natural frequency come in pairs, and the first
(lowest) mode is not necessarily the slowest to decay. :class:`DamperResult` gives the
settling time by each definition of :mod:`microscope_support.dynamics.settling`
(``settling_time(definition)``, ``settling_times``) and the modes of the release response
(``release_modes``, ``release_table``); ``settling_time_s`` is the thesis's, eq. 1.4.1 with
the first mode.

Equivalent SDOF (section 5.1.1)
-------------------------------
:func:`stand_equivalent_sdof` (Rayleigh's effective mass from the model's static
deflections, eq. 5.1.5-5.1.8), :func:`modal_equivalent_sdof` (from the first mode) and
:func:`optimal_damper_table` (Abubakar and Farid's tuning of eq. 5.1.11-5.1.12 for any
SDOF, the form of Table 5.2).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property, cache
from pathlib import Path

import numpy as np
import pandas as pd

from microscope_support.damper import derivation as damper_derivation
from microscope_support.damper import two_mass as tmd
from microscope_support.damper.parameters import DIRECTIONS, DamperError, TunedMassDamper
from microscope_support.design import Design, load_design, practical_range, variable_table
from microscope_support.dynamics import analysis, settling
from microscope_support.dynamics.evaluation import Result, evaluate, force_vector
from microscope_support.model import codegen, naming
from microscope_support.model.loads import StepLoad
from microscope_support.model.matrices import POINTS, StandMatrices, check_configurations, stand_matrices

__all__ = [
    "DIRECTIONS",
    "DamperError",
    "TunedMassDamper",
    "SDOF_BODIES",
    "generated_damper_functions",
    "DamperMatrices",
    "damper_directions_in_yoke_frame",
    "damper_matrices",
    "DamperResult",
    "evaluate_with_damper",
    "stand_with_damper",
    "without_damper",
    "frequency_response_mm_per_n",
    "stand_equivalent_sdof",
    "modal_equivalent_sdof",
    "optimal_damper_table",
    "performance_table",
    "mean_settling_times",
    "microscope_mass_frequency_table",
    "module_masses_kg",
    "balance_payload_kg",
    "hardware_table",
]

_STAND_DOFS = len(naming.COORDINATES)
_YOKE_COM = POINTS.index("CoM Yoke")
#: Bodies of the Rayleigh sum of eq. 5.1.6, with their mass variables and CoM points.
SDOF_BODIES = (
    ("Base", "M1", "CoM Base"),
    ("Support", "M2", "CoM Support"),
    ("Arm", "M3", "CoM Arm"),
    ("Yoke", "M4", "CoM Yoke"),
    ("Microscope", "Mmic", "Microscope"),
)


# ------------------------------------------------------------------ generated functions
@cache
def generated_damper_functions(n_directions: int) -> dict:
    """Generated numeric functions of the stand with a d-direction damper (cached on disk
    by :mod:`~microscope_support.model.codegen`, keyed also by damper/derivation.py).

    Returns
    -------
    dict
        ``extended_mass_matrix(*parameters, m2, *d)`` -> (12 + d, 12 + d) and
        ``yoke_rotation(*parameters)`` -> (3, 3) (Yoke frame to world).
    """
    if n_directions not in (1, 2, 3):
        raise DamperError(f"n_directions = {n_directions!r} must be 1, 2 or 3")
    options = (
        n_directions,
        sorted(naming.JOINT_SPRING_FRAMES.items()),
        naming.SUPPORT_INERTIA_FRAME,
        naming.YOKE_ORIENTATION,
    )
    key = codegen.cache_key(options, [Path(damper_derivation.__file__)])
    path = codegen.cached_source(f"damper{n_directions}", key, lambda: damper_derivation.generated_source(n_directions))
    return codegen.compile_functions(path, ("extended_mass_matrix", "yoke_rotation"))


# --------------------------------------------------------------------------- matrices
@dataclass(frozen=True)
class DamperMatrices(StandMatrices):
    """Matrices of the stand with a damper: x = (q [rad] x 12, u [m] x d).

    ``point_jacobians`` are those of the stand's points padded with zeros for u (the
    damper mass is not one of ``POINTS``); ``damper_directions`` (3, d) are the world
    directions of u; ``damper`` the TMD; ``force_n`` the force at the microscope [N] the
    matrices were built for (it sets the directions of a ``"force"`` damper).

    Parameters
    ----------
    mass, stiffness, damping : (12 + d, 12 + d) array
        M, K and C of the stand with the damper (SI units).
    point_jacobians : (points, 3, 12 + d) array
        Displacement [m] of each stand point per unit coordinate (zeros for u).
    parameters, variant
        As in :class:`~microscope_support.model.matrices.StandMatrices`.
    damper : TunedMassDamper
        The damper.
    damper_directions : (3, d) array
        World directions of the damper's displacements u.
    yoke_com_jacobian : (3, 12) array
        Displacement [m] of the Yoke's centre of mass per unit joint rotation.
    force_n : (3,) array
        The held force at the microscope [N].
    """

    # Always given by damper_matrices(); None is only the dataclass default after the
    # StandMatrices fields (hence the ignores).
    damper: TunedMassDamper = None  # type: ignore[assignment]
    damper_directions: np.ndarray = None  # type: ignore[assignment]
    yoke_com_jacobian: np.ndarray = None  # type: ignore[assignment]
    force_n: np.ndarray = None  # type: ignore[assignment]

    @property
    def n_stand(self) -> int:
        return _STAND_DOFS

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """The 12 joint rotations (``Ox`` ... ``Cz``), then the damper's displacements u1 .. ud."""
        return tuple(naming.COORDINATES) + tuple(f"u{i + 1}" for i in range(self.mass.shape[0] - _STAND_DOFS))

    @property
    def damper_mass_jacobian(self) -> np.ndarray:
        """(3, 12 + d) velocity Jacobian of the damper mass [m/rad, 1]."""
        return np.hstack([self.yoke_com_jacobian[:, :_STAND_DOFS], self.damper_directions])

    def retuned(self, frequency_hz: float, damping_ratio: float) -> DamperMatrices:
        """The same stand and damper mass with another tuning (only K and C change).

        Parameters
        ----------
        frequency_hz, damping_ratio : float
            The new tuning, as for :meth:`TunedMassDamper.retuned`.
        """
        damper = self.damper.retuned(frequency_hz, damping_ratio)
        stiffness, damping = self.stiffness.copy(), self.damping.copy()
        idx = np.arange(_STAND_DOFS, self.mass.shape[0])
        stiffness[idx, idx] = damper.stiffness_n_per_m
        damping[idx, idx] = damper.damping_n_s_per_m
        return dataclasses.replace(self, stiffness=stiffness, damping=damping, damper=damper)


def damper_directions_in_yoke_frame(
    damper: TunedMassDamper, yoke_rotation: np.ndarray, force_n: np.ndarray
) -> np.ndarray:
    """(3, d) directions of the damper in the Yoke frame (see :data:`DIRECTIONS`).

    Parameters
    ----------
    damper : TunedMassDamper
        The damper (its ``directions``).
    yoke_rotation : (3, 3) array
        Rotation from the Yoke frame to the world.
    force_n : (3,) array
        The held force [N] (sets the direction of a ``"force"`` damper).
    """
    fixed = DIRECTIONS[damper.directions]
    if fixed is not None:
        return fixed
    direction = np.asarray(force_n, dtype=float) / np.linalg.norm(force_n)
    return (yoke_rotation.T @ direction).reshape(3, 1)


def damper_matrices(design: Design, configuration, damper: TunedMassDamper, force_n=None) -> DamperMatrices:
    """Mass, stiffness and damping matrices of the stand with a damper at the Yoke CoM.

    Parameters
    ----------
    design : Design
    configuration : int, mapping or None
        As for :func:`microscope_support.evaluate`.
    damper : TunedMassDamper
        Its mass must be > 0 (a zero mass leaves the extended mass matrix singular; use
        :func:`evaluate_with_damper`, which returns the bare stand for m2 = 0).
    force_n : (3,) array, optional
        Force at the microscope [N] (sets the direction of a ``"force"`` damper); default
        the design's.
    """
    if damper.mass_kg <= 0:
        raise DamperError(f"m2_kg = {damper.mass_kg:g}: damper_matrices needs m2_kg > 0 kg")
    stand = stand_matrices(design, configuration)
    functions = generated_damper_functions(damper.n_directions)
    rotation = np.asarray(functions["yoke_rotation"](*stand.parameters), dtype=float)
    force = force_vector(design, force_n)
    d = damper_directions_in_yoke_frame(damper, rotation, force)
    mass = np.asarray(functions["extended_mass_matrix"](*stand.parameters, damper.mass_kg, *d.ravel()), dtype=float)
    n, nd = _STAND_DOFS, d.shape[1]
    stiffness = np.zeros((n + nd, n + nd))
    damping = np.zeros((n + nd, n + nd))
    stiffness[:n, :n] = stand.stiffness
    damping[:n, :n] = stand.damping
    idx = np.arange(n, n + nd)
    stiffness[idx, idx] = damper.stiffness_n_per_m
    damping[idx, idx] = damper.damping_n_s_per_m
    jac = np.concatenate([stand.point_jacobians, np.zeros((len(POINTS), 3, nd))], axis=2)
    return DamperMatrices(
        mass,
        stiffness,
        damping,
        jac,
        stand.parameters,
        damper=damper,
        damper_directions=rotation @ d,
        yoke_com_jacobian=jac[_YOKE_COM],
        force_n=force,
    )


# --------------------------------------------------------------------------- results
class DamperResult(Result):
    """:class:`~microscope_support.dynamics.evaluation.Result` of the stand with a TMD.

    Everything of ``Result`` works on the extended model (frequencies and damping ratios
    of all 12 + d modes, static deflections, the exact response to eq. 2.1.1, S). Also:
    the settling-time definitions of :mod:`~microscope_support.dynamics.settling`
    (``settling_time(definition)``, ``settling_times``) and the modal table of the release
    response (``release_table``). ``settling_time_s`` is the thesis's: eq. 1.4.1 with the
    first mode.

    Parameters
    ----------
    design, configuration, matrices, force_n, load, t_end_s, t_step_s, velocity_measure
        As for :class:`~microscope_support.dynamics.evaluation.Result` (``matrices`` a
        :class:`DamperMatrices`).
    damper : TunedMassDamper
        The damper.
    measure_step_s : float
        Time step of the response on which the "measured" settling time is read [s].
    """

    def __init__(
        self,
        design,
        configuration,
        matrices,
        force_n,
        load,
        t_end_s,
        t_step_s,
        velocity_measure,
        damper: TunedMassDamper,
        measure_step_s: float = 0.002,
    ):
        super().__init__(design, configuration, matrices, force_n, load, t_end_s, t_step_s, velocity_measure)
        self.damper = damper
        self.measure_step_s = measure_step_s

    def __repr__(self) -> str:
        d = self.damper
        return (
            f"DamperResult(configuration={self.configuration!r}, m2={d.mass_kg:.3g} kg, "
            f"f2={d.frequency_hz:.3g} Hz, zeta2={d.damping_ratio:.3g}, {d.directions}, "
            f"f1={self.first_frequency_hz:.3f} Hz, zeta1={self.first_damping_ratio:.4f}, "
            f"t_s={self.settling_time_s:.2f} s)"
        )

    @property
    def has_damper(self) -> bool:
        return isinstance(self.matrices, DamperMatrices)

    def mode_shape_table(self) -> pd.DataFrame:
        """The complex mode shapes, labelled as :meth:`Result.mode_shape_table` but with the
        damper's displacements u1 .. ud [m per unit largest entry] below the 12 joint rotations
        (Result labels 12 rows only)."""
        if not self.has_damper:
            return super().mode_shape_table()
        frequencies, ratios, shapes = self.mode_shapes
        matrices: DamperMatrices = self.matrices  # type: ignore[assignment]  # a DamperResult's are
        table = pd.DataFrame(
            shapes,
            index=pd.Index(matrices.coordinate_names, name="coordinate"),
            columns=pd.Index(range(1, shapes.shape[1] + 1), name="mode"),
        )
        table.attrs.update(frequencies_hz=frequencies.tolist(), damping_ratios=ratios.tolist())
        return table

    @cached_property
    def release_modes(self) -> settling.ReleaseModes:
        """Modes of the microscope's displacement along the force after an ideal release."""
        return settling.result_release_modes(self)

    @cached_property
    def release_table(self) -> pd.DataFrame:
        """:func:`settling.release_table` of :attr:`release_modes` (one row per mode)."""
        return settling.release_table(self.release_modes)

    @cached_property
    def measured_response(self) -> analysis.Response:
        """Exact response to eq. 2.1.1 on a fine grid (``measure_step_s``)."""
        return self.response(self.time_grid(self.measure_step_s), relative=True)

    def stroke_mm(self, time_s=None) -> np.ndarray:
        """Peak travel of the damper mass relative to the Yoke [mm], per damper direction,
        under the load (hold, release and ringing; default the thesis's 20 s grid at
        ``measure_step_s``): the clearance the damper needs.

        With gravity off the held force leaves the damper at rest relative to the Yoke
        (module docstring), so the stroke is the dynamic travel after the release.

        Parameters
        ----------
        time_s : (N,) array, optional
            Output times [s], non-decreasing, from 0.

        Raises
        ------
        ValidityError
            Beyond the model's linear range (the stroke scales with the force).
        """
        self.require_linear_range()
        m = self.matrices
        n = _STAND_DOFS
        nd = m.mass.shape[0] - n
        select = np.zeros((nd, n + nd))
        select[np.arange(nd), n + np.arange(nd)] = 1.0
        t = self.time_grid(self.measure_step_s) if time_s is None else time_s
        load_vector = m.microscope_jacobian.T @ self.force_n
        response = analysis.load_response(m.mass, m.damping, m.stiffness, load_vector, select, self.load, t)
        return 1e3 * np.abs(response.displacement).max(axis=1)

    @property
    def release_time_s(self) -> float:
        """End of the release of eq. 2.1.1 [s] (the last breakpoint of the load)."""
        return settling.release_time_s(self)

    @property
    def first_mode_is_slowest(self) -> bool:
        """Whether the first mode is the slowest-decaying mode that reaches the 2 % band."""
        return settling.first_mode_is_slowest(self.release_table)

    def settling_time(self, definition: str = "first_mode") -> float:
        """2 % settling time [s] by one of :data:`settling.DEFINITIONS` (nan: not defined for
        this design, inf: does not settle; see :func:`settling.settling_time`).

        Parameters
        ----------
        definition : str
            One of :data:`settling.DEFINITIONS` (default ``"first_mode"``, eq. 1.4.1).
        """
        if definition not in settling.DEFINITIONS:
            raise DamperError(f"definition = {definition!r} is not one of {settling.DEFINITIONS}")
        if definition == "measured":
            return settling.settling_time(self, definition, response=self.measured_response)
        if definition == "first_mode":
            return settling.settling_time(self, definition)
        return settling.settling_time(self, definition, modes=self.release_modes)

    @cached_property
    def settling_times(self) -> dict:
        """Settling time [s] by every definition."""
        return {name: self.settling_time(name) for name in settling.DEFINITIONS}

    def summary(self) -> dict:
        out = super().summary()
        out.update(
            {"m2_kg": self.damper.mass_kg, "f2_hz": self.damper.frequency_hz, "zeta2": self.damper.damping_ratio}
        )
        return out


def evaluate_with_damper(
    design: Design | None = None,
    configuration=4,
    m2_kg: float = 3.22,
    f2_hz: float = 2.80,
    zeta2: float = 0.29,
    directions: str = "horizontal",
    *,
    force_n=None,
    load: StepLoad | None = None,
    t_end_s: float = 20.0,
    t_step_s: float = 0.02,
    velocity_measure: str = "force_direction",
    measure_step_s: float = 0.002,
) -> DamperResult:
    """Evaluate the stand with a TMD at the Yoke's centre of mass (defaults: the damper of
    Table 5.3, 3.22 kg, 2.80 Hz, zeta2 = 0.29; see also :func:`stand_with_damper`).

    Parameters
    ----------
    design : Design, optional
        Default :func:`load_design` (literal reading).
    configuration : int, mapping or None
        As for :func:`microscope_support.evaluate`.
    m2_kg : float
        Damper mass >= 0 [kg]; 0 gives the stand without a damper (same DOFs as ``evaluate``).
    f2_hz : float
        Damper frequency sqrt(k2/m2)/(2 pi) > 0 [Hz].
    zeta2 : float
        Damper damping ratio >= 0 (referred to f2).
    directions : {"horizontal", "force", "3d"}
        Directions of the damper's springs (:mod:`~microscope_support.damper.parameters`).
    force_n, load, t_end_s, t_step_s, velocity_measure
        As for :func:`microscope_support.evaluate`.
    measure_step_s : float
        Output step [s] of the response on which the settling time is measured, in (0, 0.02].

    Returns
    -------
    DamperResult
    """
    damper = TunedMassDamper(m2_kg, f2_hz, zeta2, directions)
    if not (math.isfinite(measure_step_s) and 0 < measure_step_s <= 0.02):
        raise DamperError(f"measure_step_s = {measure_step_s} must be in (0, 0.02] s")
    base = evaluate(
        design,
        configuration,
        force_n=force_n,
        load=load,
        t_end_s=t_end_s,
        t_step_s=t_step_s,
        velocity_measure=velocity_measure,
    )
    if damper.mass_kg == 0:
        matrices = base.matrices
    else:
        matrices = damper_matrices(base.design, configuration, damper, base.force_n)
    return DamperResult(
        base.design,
        configuration,
        matrices,
        base.force_n,
        base.load,
        t_end_s,
        t_step_s,
        velocity_measure,
        damper,
        measure_step_s,
    )


def stand_with_damper(design: Design | None, configuration, damper: TunedMassDamper | None, **kwargs) -> DamperResult:
    """Evaluate ``design`` in ``configuration`` with ``damper`` at the Yoke's centre of mass
    (None: the bare stand, as a :class:`DamperResult` with the same settling-time
    definitions); keywords as for :func:`evaluate_with_damper`.

    Parameters
    ----------
    design : Design or None
        The design (None: the thesis design).
    configuration : int or mapping
        A configuration of Table 2.1, or axis angles [rad].
    damper : TunedMassDamper or None
        The damper (None: the bare stand).
    **kwargs
        As for :func:`evaluate_with_damper` (``force_n``, ``load``, ``t_end_s``, ...).
    """
    if damper is None:
        return without_damper(design, configuration, **kwargs)
    if not isinstance(damper, TunedMassDamper):
        raise DamperError(f"damper must be a TunedMassDamper or None, got {type(damper).__name__}")
    return evaluate_with_damper(
        design, configuration, damper.mass_kg, damper.frequency_hz, damper.damping_ratio, damper.directions, **kwargs
    )


def without_damper(design: Design | None = None, configuration=4, **kwargs) -> DamperResult:
    """The bare stand as a :class:`DamperResult` (m2 = 0), for the same settling-time definitions.

    Parameters
    ----------
    design, configuration, **kwargs
        As for :func:`evaluate_with_damper`.
    """
    return evaluate_with_damper(design, configuration, 0.0, 1.0, 0.0, **kwargs)


# ------------------------------------------------------------------ frequency response
def frequency_response_mm_per_n(result: Result, frequencies_hz) -> np.ndarray:
    """Receptance |X/F| [mm/N] of the microscope along the force, force at the microscope.

    ``X/F = f^T J_mic (K - w^2 M + i w C)^-1 J_mic^T f`` with f the unit force direction;
    works for the stand (``Result``) and the stand with a damper (``DamperResult``).

    Parameters
    ----------
    result : Result
        An evaluated design (with or without a damper).
    frequencies_hz : array
        Excitation frequencies [Hz].
    """
    f = np.asarray(frequencies_hz, dtype=float)
    if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError("frequencies_hz must be a 1-D array of finite frequencies >= 0 Hz")
    m = result.matrices
    b = result.force_direction @ m.microscope_jacobian
    out = np.empty(f.size)
    for i, w in enumerate(2 * np.pi * f):
        dyn = m.stiffness - w**2 * m.mass + 1j * w * m.damping
        out[i] = abs(b @ np.linalg.solve(dyn, b))
    return out * 1e3


# --------------------------------------------------------------- equivalent SDOF (5.1.1)
def stand_equivalent_sdof(
    design: Design | None = None, configuration=4, damping_ratio: float | None = None, reference_point: str = "CoM Yoke"
) -> tuple[tmd.SdofSystem, pd.DataFrame]:
    """Equivalent SDOF of section 5.1.1 from the model's own static CoM deflections.

    Rayleigh's effective mass (eq. 5.1.5-5.1.6) with the z deflections of the five centres
    of mass under the design's force, k_eq = |Fz| / |delta_ref| (eq. 5.1.7) and
    f1 = sqrt(k_eq/m_eff)/(2 pi) (eq. 5.1.8).

    Parameters
    ----------
    damping_ratio : float, optional
        zeta1; default the model's first-mode damping ratio in that configuration.
    reference_point : str
        Where the damper sits (section 5.1.3: the Yoke's CoM).
    design : Design, optional
        The design (default: the thesis design).
    configuration : int or mapping
        A configuration of Table 2.1 (default 4), or axis angles [rad].

    Returns
    -------
    (SdofSystem, DataFrame)
        The system and the table of body, mass [kg], deflection [mm], (y_j/y_L)^2 m_j [kg].
    """
    result = evaluate(design, configuration)
    deflections = result.static_deflections_mm
    if reference_point not in deflections.index:
        raise DamperError(f"reference_point = {reference_point!r} is not one of {list(deflections.index)}")
    masses = np.array([result.design[var] for _, var, _ in SDOF_BODIES])
    z_mm = np.array([deflections.loc[point, "z"] for _, _, point in SDOF_BODIES])
    ref_mm = float(deflections.loc[reference_point, "z"])
    force = float(result.force_n[2])
    zeta1 = result.first_damping_ratio if damping_ratio is None else damping_ratio
    sdof = tmd.equivalent_sdof(masses, z_mm * 1e-3, ref_mm * 1e-3, force, zeta1)
    table = pd.DataFrame(
        {
            "body": [b for b, _, _ in SDOF_BODIES],
            "mass_kg": masses,
            "deflection_mm": np.abs(z_mm),
            "effective_mass_kg": masses * (z_mm / ref_mm) ** 2,
        }
    )
    return sdof, table


def modal_equivalent_sdof(
    design: Design | None = None, configuration=4, reference_point: str = "CoM Yoke", direction=(0.0, 0.0, 1.0)
) -> tmd.SdofSystem:
    """Equivalent SDOF from the first undamped mode instead of the static deflection.

    With phi the first mode of K phi = w^2 M phi and J_L the Jacobian of the reference
    point along ``direction``, m1 = phi^T M phi / (J_L phi)^2 and k1 = w^2 m1: the
    structure a damper at that point "sees" in that mode (exact for the two-mass
    model when the other modes are far). zeta1 is the first mode's damping ratio.
    Raises :class:`DamperError` if the first mode does not move the point along ``direction``.

    Parameters
    ----------
    design : Design, optional
        The design (default: the thesis design).
    configuration : int or mapping
        A configuration of Table 2.1 (default 4), or axis angles [rad].
    reference_point : str
        The point whose modal displacement defines the SDOF (default the Yoke's CoM).
    direction : sequence of 3 float
        Direction of that displacement (default z, the thesis's horizontal "Fz").
    """
    result = evaluate(design, configuration)
    if reference_point not in POINTS:
        raise DamperError(f"reference_point = {reference_point!r} is not one of {list(POINTS)}")
    from scipy.linalg import eigh

    m = result.matrices
    w2, phi = eigh(m.stiffness, m.mass)
    shape = phi[:, 0]
    e = np.asarray(direction, dtype=float)
    e = e / np.linalg.norm(e)
    participation = e @ m.point_jacobians[POINTS.index(reference_point)] @ shape
    if abs(participation) < 1e-12:
        raise DamperError(f"the first mode does not move {reference_point} along {tuple(e)}")
    mass = float(shape @ m.mass @ shape / participation**2)
    frequency = float(np.sqrt(w2[0]) / (2 * np.pi))
    return tmd.SdofSystem(mass, mass * (2 * np.pi * frequency) ** 2, frequency, result.first_damping_ratio)


def optimal_damper_table(sdof: tmd.SdofSystem, mass_ratios=(0.10, 0.05, 0.01)) -> pd.DataFrame:
    """The "optimal" dampers of an equivalent SDOF, in the form of Table 5.2: Abubakar and
    Farid's q (eq. 5.1.11) and zeta2 (eq. 5.1.12 with the correction outside the root; also
    as printed, and Den Hartog's eq. 5.1.10), m2 = mu m1, f2 = q f1, k2 = m2 (2 pi f2)^2.

    Parameters
    ----------
    sdof : SdofSystem
        The equivalent SDOF (m1 [kg], f1 [Hz], zeta1).
    mass_ratios : sequence of float
        Mass ratios mu = m2/m1 [-] (default 0.10, 0.05, 0.01, Table 5.2).
    """
    rows = []
    for mu in mass_ratios:
        opt = tmd.abubakar_farid_optimum(mu, sdof.damping_ratio, "table")
        printed = tmd.abubakar_farid_optimum(mu, sdof.damping_ratio, "as_printed")
        p = tmd.tmd_parameters(sdof.mass_kg, sdof.natural_frequency_hz, mu, opt.frequency_ratio, opt.damping_ratio)
        rows.append(
            {
                "mu": mu,
                "q_opt": opt.frequency_ratio,
                "m2_kg": p.mass_kg,
                "k2_n_per_m": p.stiffness_n_per_m,
                "f2_hz": p.frequency_hz,
                "zeta2_opt": opt.damping_ratio,
                "zeta2_eq_5_1_12_as_printed": printed.damping_ratio,
                "zeta2_den_hartog": tmd.den_hartog_optimum(mu).damping_ratio,
            }
        )
    return pd.DataFrame(rows)


# ------------------------------------------------------------------- per configuration
def performance_table(
    design: Design | None,
    damper: TunedMassDamper | None,
    configurations=None,
    definitions=settling.DEFINITIONS,
    **kwargs,
) -> pd.DataFrame:
    """Table 5.4-like table, one row per configuration (default: all of Table 2.1): first
    natural frequency [Hz], its damping ratio [%], the static deflection [mm], whether the
    first mode is the slowest participating one, and the settling time [s] by each
    definition (``settling_<name>_s``; nan/inf where not defined, see
    :func:`settling.settling_time`). ``damper=None``: without a damper.

    Parameters
    ----------
    design : Design or None
        The design (None: the thesis design).
    damper : TunedMassDamper or None
        The damper (None: the bare stand).
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    definitions : sequence of str
        Settling-time definitions (:data:`settling.DEFINITIONS`), one column each.
    **kwargs
        As for :func:`evaluate_with_damper`.
    """
    rows = []
    for c in check_configurations(configurations):
        r = stand_with_damper(design, c, damper, **kwargs)
        row = {
            "configuration": c,
            "first_frequency_hz": r.first_frequency_hz,
            "damping_ratio_pct": 100 * r.first_damping_ratio,
            "static_deflection_mm": r.static_deflection_mm,
            "first_mode_is_slowest": r.first_mode_is_slowest,
        }
        for name in definitions:
            row[f"settling_{name}_s"] = r.settling_time(name)
        rows.append(row)
    return pd.DataFrame(rows)


def mean_settling_times(table: pd.DataFrame, definitions=settling.DEFINITIONS) -> dict:
    """Mean settling time [s] over the rows of a :func:`performance_table`, by definition:
    nan if it is not defined in some configuration, inf if it does not settle in one.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`performance_table`.
    definitions : sequence of str
        Settling-time definitions whose means are taken.
    """
    return {name: float(table[f"settling_{name}_s"].mean(skipna=False)) for name in definitions}


def module_masses_kg() -> tuple[float, float, float]:
    """Microscope masses [kg] of the module range (section 4.3): the lower end of Mmic's
    practical range, its Table 2.2 value and the upper end (9, 10 and 12 kg; from
    data/design_variables.csv)."""
    limits = practical_range("Mmic")
    assert limits is not None  # Mmic has a practical range (data/design_variables.csv)
    low, high = limits
    return (low, float(variable_table().loc["Mmic", "value"]), high)


def microscope_mass_frequency_table(
    design: Design | None = None, configurations=None, microscope_masses_kg=None
) -> pd.DataFrame:
    """First natural frequency [Hz] of the stand (no damper) per configuration (rows, default
    all of Table 2.1) and microscope mass Mmic [kg] (columns, default
    :func:`module_masses_kg`): the module range of sections 4.3 and 5.2.

    Parameters
    ----------
    design : Design, optional
        The design (default: the thesis design); Mmic is replaced per column.
    configurations : sequence of int, optional
        Table 2.1 numbers (default all).
    microscope_masses_kg : sequence of float, optional
        Mmic values [kg] (default :func:`module_masses_kg`).
    """
    design = design or load_design()
    configurations = check_configurations(configurations)
    microscope_masses_kg = module_masses_kg() if microscope_masses_kg is None else microscope_masses_kg
    data = {
        m: [evaluate(design.with_values(Mmic=m), c).first_frequency_hz for c in configurations]
        for m in microscope_masses_kg
    }
    return pd.DataFrame(data, index=pd.Index(list(configurations), name="configuration"))


def balance_payload_kg(damper: TunedMassDamper, design: Design | None = None) -> dict:
    """What the damper's mass asks of the stand's weight balancing (section 1.4: "perfect
    balancing"; section 4.3: the microscope's modules give 9 to 12 kg).

    The damper sits at the Yoke, on the microscope's side of the balancing, so the balance
    must carry m2 on top of every microscope configuration.

    Parameters
    ----------
    damper : TunedMassDamper
    design : Design, optional
        Gives the microscope mass and its practical range (default Table 2.2).

    Returns
    -------
    dict
        ``microscope_range_kg`` (low, high) the balance covers today; ``with_damper_range_kg``
        (low + m2, high + m2); ``added_pct_of_microscope`` (m2 / Mmic [%]);
        ``added_pct_of_range`` (m2 over the width of the microscope range [%]: above 100 %
        the balance must cover a range it never met).
    """
    design = design or load_design()
    low, high = practical_range("Mmic") or (design["Mmic"], design["Mmic"])
    m2 = damper.mass_kg
    return {
        "microscope_range_kg": (low, high),
        "with_damper_range_kg": (low + m2, high + m2),
        "added_pct_of_microscope": 100.0 * m2 / design["Mmic"],
        "added_pct_of_range": 100.0 * m2 / (high - low) if high > low else math.inf,
    }


def hardware_table(dampers: dict, design: Design | None, configurations) -> pd.DataFrame:
    """What each damper asks of the hardware and of the stand: its spring and viscous damper
    per direction, its stroke and its mass on the weight balancing.

    Parameters
    ----------
    dampers : dict
        Label -> TunedMassDamper; None entries and massless dampers are skipped.
    design : Design or None
        The stand (None: Table 2.2).
    configurations : sequence of int
        The configurations over which the largest stroke is taken.

    Returns
    -------
    pandas.DataFrame
        One row per damper: ``damper`` (its label), ``m2_kg``, ``f2_hz``, ``zeta2``,
        ``k2_n_per_m`` and ``c2_n_s_per_m`` (per direction), ``stroke_mm`` (the damper mass's
        largest peak travel relative to the Yoke under eq. 2.1.1's load,
        :meth:`DamperResult.stroke_mm`) and ``stroke_configuration`` (where it is largest),
        ``payload_low_kg`` and ``payload_high_kg`` (the microscope range the balance must
        then carry) and ``added_pct_of_range`` (:func:`balance_payload_kg`).
    """
    rows = []
    for label, damper in dampers.items():
        if damper is None or damper.mass_kg <= 0:
            continue
        strokes = [stand_with_damper(design, c, damper).stroke_mm().max() for c in configurations]
        balance = balance_payload_kg(damper, design)
        rows.append(
            {
                "damper": label,
                "m2_kg": damper.mass_kg,
                "f2_hz": damper.frequency_hz,
                "zeta2": damper.damping_ratio,
                "k2_n_per_m": damper.stiffness_n_per_m,
                "c2_n_s_per_m": damper.damping_n_s_per_m,
                "stroke_mm": float(np.max(strokes)),
                "stroke_configuration": int(configurations[int(np.argmax(strokes))]),
                "payload_low_kg": balance["with_damper_range_kg"][0],
                "payload_high_kg": balance["with_damper_range_kg"][1],
                "added_pct_of_range": balance["added_pct_of_range"],
            }
        )
    return pd.DataFrame(rows)
