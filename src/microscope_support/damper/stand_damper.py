"""The stand with a tuned mass damper (TMD): thesis section 5.2.1 in the multibody model.

The damper
----------
Section 5.2.1 models the TMD as "a sphere fixed to a translational spring-damper module at
the position of the CoM of the Yoke". Here it is a point mass ``m2`` [kg] whose absolute
position is

    r_2 = r_Yoke-CoM(q) + E u,

with ``u`` (d entries, [m]) its displacement relative to the Yoke's centre of mass along
the d orthonormal directions ``E = R_Yoke D`` (``D`` the directions in the Yoke frame,
``R_Yoke`` the Yoke's orientation), each resisted by a spring ``k2 = m2 (2 pi f2)**2``
[N/m] and a viscous damper ``c2 = 2 zeta2 m2 (2 pi f2)`` [N s/m] (``zeta2`` referred to
the damper's own frequency, as in Tables 5.2 and 5.3). In the other directions the mass
is carried rigidly by the Yoke. The mass adds no rotary inertia (a point mass).

Directions (``directions=``):

``"horizontal"`` (default)
    Two DOFs along the Yoke frame's x and z axes. The Yoke hangs vertically whatever the
    configuration (the parallelogram, section 2.1.2), so these span the horizontal plane
    in every configuration. Section 5.1.3: "the largest vibrations were measured in the
    horizontal plane, one wants to keep the TMD in this direction too", and the damper it
    proposes is a ring around the Yoke on flexures, which is the same in every
    horizontal direction (isotropic): equal k2 and c2 along x and z.
``"force"``
    One DOF along the applied force (world z for the thesis's Fz): a damper along the
    direction of the excitation only, e.g. a linear guide.
``"3d"``
    Three DOFs (Yoke x, y, z), for comparison: the vertical direction is tuned too.

Equations of motion
-------------------
With x = (q, u) (12 joint rotations [rad], then u [m]) and J the 3x12 velocity Jacobian
of the Yoke's centre of mass (:func:`derivation.point_jacobian`), the kinetic energy
1/2 q'^T M q' + 1/2 m2 |J q' + E u'|^2 gives

    M_ext = [[M + m2 J^T J, m2 J^T E], [m2 E^T J, m2 E^T E]],
    K_ext = diag(K, k2 1_d),   C_ext = diag(C, c2 1_d),

and a force f at the microscope enters as (J_mic^T f, 0). ``M_ext`` is derived with sympy
(symbolic in every design variable, the configuration angles, ``m2`` and the components
of ``D``), lambdified and cached on disk like :mod:`microscope_support.model.codegen` (own cache
file, keyed by a hash of this file, derivation.py and the sympy version).

With gravity off the static equilibrium under a force at the microscope has u = 0: the
damper does not change the static deflection (section 5.2 reports none either).

Settling time with a damper
---------------------------
With a TMD the modes near the first natural frequency come in pairs, and the first
(lowest) mode is not necessarily the slowest to decay. :class:`DamperResult` offers
(see :data:`SETTLING_TIME_DEFINITIONS`):

``"first_mode"``  eq. 1.4.1 with the first underdamped mode (what the thesis does for
    Table 5.4 and the 1.45 s mean); this is ``settling_time_s``.
``"least_damped_participating"``  eq. 1.4.1 with the mode of smallest damping ratio among
    those whose amplitude in the microscope's release response is at least the 2 % band.
``"slowest_participating"``  eq. 1.4.1 with the participating mode of smallest decay rate
    zeta * omega_n (the slowest envelope).
``"envelope"``  the time after which the analytic envelope of the microscope's free
    release response, |sum_j c_j exp(lambda_j t)| / |x0|, stays below 2 %. For one mode
    this is exactly eq. 1.4.1; for many it accounts for every mode's real amplitude and
    for beating, it bounds the response (|x(t)| <= envelope) and it is continuous in the
    damper's parameters. This is the definition used for the robust design.
``"measured"``  read off the simulated response to eq. 2.1.1 (microscope displacement
    along the force) with :func:`metrics.measured_settling_time`.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

from microscope_support.dynamics import analysis
from microscope_support.model import codegen
from microscope_support import data_files
from microscope_support.model import derivation
from microscope_support.dynamics import metrics
from microscope_support.damper import two_mass as tmd
from microscope_support.design import Design, load_design
from microscope_support.dynamics.evaluation import Result, evaluate, _force_vector
from microscope_support.model.loads import StepLoad
from microscope_support.model.matrices import POINTS, StandMatrices, stand_matrices

#: Allowed ``directions`` and the damper's directions in the Yoke frame (None: along the force).
DIRECTIONS = {
    "horizontal": np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]),
    "force": None,
    "3d": np.eye(3),
}

#: Names accepted by :meth:`DamperResult.settling_time`.
SETTLING_TIME_DEFINITIONS = ("first_mode", "least_damped_participating", "slowest_participating",
                             "envelope", "measured")

#: The 2 % band of eq. 1.4.1 (scalar ``settling_band_fraction`` of the thesis).
BAND = 0.02

_STAND_DOFS = len(derivation.COORDINATES)
_MIC = POINTS.index("Microscope")
_YOKE_COM = POINTS.index("CoM Yoke")
#: Bodies of the Rayleigh sum of eq. 5.1.6, with their mass variables and CoM points.
SDOF_BODIES = (("Base", "M1", "CoM Base"), ("Support", "M2", "CoM Support"), ("Arm", "M3", "CoM Arm"),
               ("Yoke", "M4", "CoM Yoke"), ("Microscope", "Mmic", "Microscope"))


class DamperError(ValueError):
    """A tuned-mass-damper parameter is missing or outside its allowed range."""


# ----------------------------------------------------------------------------- parameters
def _finite(name: str, value, unit: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise DamperError(f"{name} must be a number [{unit}], got {value!r}") from None
    if not math.isfinite(value):
        raise DamperError(f"{name} = {value} is not finite")
    return value


@dataclass(frozen=True)
class TunedMassDamper:
    """A TMD: mass, tuning frequency, damping ratio and directions.

    Attributes
    ----------
    mass_kg : float
        ``m2`` >= 0 [kg]; 0 means no damper.
    frequency_hz : float
        ``f2 = sqrt(k2/m2)/(2 pi)`` > 0 [Hz] (printed as "omega_2 [Hz]" in Tables 5.2-5.3).
    damping_ratio : float
        ``zeta2 = c2/(2 m2 2 pi f2)`` >= 0.
    directions : {"horizontal", "force", "3d"}
        See the module docstring.
    """

    mass_kg: float
    frequency_hz: float
    damping_ratio: float
    directions: str = "horizontal"

    def __post_init__(self):
        m2 = _finite("m2_kg", self.mass_kg, "kg")
        if m2 < 0:
            raise DamperError(f"m2_kg = {m2:g} is out of range; allowed: m2_kg >= 0 kg (0 = no damper)")
        f2 = _finite("f2_hz", self.frequency_hz, "Hz")
        if f2 <= 0:
            raise DamperError(f"f2_hz = {f2:g} is out of range; allowed: f2_hz > 0 Hz")
        zeta2 = _finite("zeta2", self.damping_ratio, "-")
        if zeta2 < 0:
            raise DamperError(f"zeta2 = {zeta2:g} is out of range; allowed: zeta2 >= 0")
        if not isinstance(self.directions, str) or self.directions not in DIRECTIONS:
            raise DamperError(f"directions = {self.directions!r} is not one of {tuple(DIRECTIONS)}")
        object.__setattr__(self, "mass_kg", m2)
        object.__setattr__(self, "frequency_hz", f2)
        object.__setattr__(self, "damping_ratio", zeta2)

    @property
    def stiffness_n_per_m(self) -> float:
        """``k2 = m2 (2 pi f2)**2`` [N/m] per direction."""
        return self.mass_kg * (2 * math.pi * self.frequency_hz) ** 2

    @property
    def damping_n_s_per_m(self) -> float:
        """``c2 = 2 zeta2 m2 (2 pi f2)`` [N s/m] per direction."""
        return 2 * self.damping_ratio * self.mass_kg * 2 * math.pi * self.frequency_hz

    @property
    def n_directions(self) -> int:
        return 1 if DIRECTIONS[self.directions] is None else DIRECTIONS[self.directions].shape[1]

    def retuned(self, frequency_hz: float | None = None, damping_ratio: float | None = None) -> "TunedMassDamper":
        """The same damper with another frequency and/or damping ratio."""
        return dataclasses.replace(
            self, frequency_hz=self.frequency_hz if frequency_hz is None else frequency_hz,
            damping_ratio=self.damping_ratio if damping_ratio is None else damping_ratio)


def thesis_optimal_damper(mu: float, directions: str = "horizontal") -> TunedMassDamper:
    """The "optimal" TMD of Table 5.2 as printed (m2, omega2 [Hz], zeta2_opt) for mu = 0.10, 0.05, 0.01."""
    table = data_files.read_table("table_5_2_optimal_tmd")
    row = table[np.isclose(table["mu"], mu)]
    if row.empty:
        raise DamperError(f"mu = {mu!r} is not a column of Table 5.2; allowed: {sorted(table['mu'])}")
    row = row.iloc[0]
    return TunedMassDamper(float(row["m2_kg"]), float(row["omega2_hz"]), float(row["zeta2_opt"]), directions)


def thesis_practical_damper(directions: str = "horizontal") -> TunedMassDamper:
    """The "practical" TMD of Table 5.3 (m2 = 3.22 kg, f2 = 2.80 Hz, zeta2 = 0.29)."""
    row = data_files.read_table("table_5_3_practical_tmd").iloc[0]
    return TunedMassDamper(float(row["m2_kg"]), float(row["omega2_hz"]), float(row["zeta2"]), directions)


# ------------------------------------------------------------------ symbolic derivation
M2_SYMBOL_NAME = "m2"


def _direction_symbol_names(n_directions: int) -> tuple[str, ...]:
    return tuple(f"d{i}{j}" for i in range(3) for j in range(n_directions))


def derive_extended_mass_matrix(n_directions: int):
    """Symbolic extended mass matrix (12 + d square) of the stand with a damper at the Yoke CoM.

    Returns
    -------
    (sympy.Matrix, tuple of symbols)
        ``M_ext`` and its arguments: ``derivation.PARAMETER_NAMES`` symbols, ``m2`` and the
        components ``d_ij`` of ``D`` (row-major, directions in the Yoke frame).
    """
    import sympy as sp

    if n_directions not in (1, 2, 3):
        raise DamperError(f"n_directions = {n_directions!r} must be 1, 2 or 3")
    s = derivation.SYMBOLS
    model = derivation.derive()
    fr = derivation.frames(s)
    pts = derivation.points(s, fr)
    axes = derivation.spring_axes(fr)
    jac = derivation.point_jacobian("CoM Yoke", pts, axes)               # 3 x 12
    m2 = sp.Symbol(M2_SYMBOL_NAME, nonnegative=True)
    d_symbols = [sp.Symbol(n, real=True) for n in _direction_symbol_names(n_directions)]
    d = sp.Matrix(3, n_directions, d_symbols)
    e = fr["yoke"] * d                                                    # world directions
    coupling = m2 * (jac.T * e)
    mass = sp.BlockMatrix([[model["mass_matrix"] + m2 * (jac.T * jac), coupling],
                           [coupling.T, m2 * (e.T * e)]]).as_explicit()
    return mass, tuple(model["parameters"]) + (m2,) + tuple(d_symbols)


def _generate_source(n_directions: int) -> str:
    mass, args = derive_extended_mass_matrix(n_directions)
    yoke = derivation.frames(derivation.SYMBOLS)["yoke"]
    return codegen.lambdify_source(
        {"extended_mass_matrix": (args, mass),
         "yoke_rotation": (args[:len(derivation.PARAMETER_NAMES)], yoke)},
        "Generated by microscope_support.damper.stand_damper from derivation.py")


@lru_cache(maxsize=None)
def generated_damper_functions(n_directions: int) -> dict:
    """Generated numeric functions of the stand with a d-direction damper (cached on disk
    by :mod:`~microscope_support.model.codegen`, keyed also by this file).

    Returns
    -------
    dict
        ``extended_mass_matrix(*parameters, m2, *d)`` -> (12 + d, 12 + d) and
        ``yoke_rotation(*parameters)`` -> (3, 3) (Yoke frame to world).
    """
    if n_directions not in (1, 2, 3):
        raise DamperError(f"n_directions = {n_directions!r} must be 1, 2 or 3")
    options = (n_directions, sorted(derivation.JOINT_SPRING_FRAMES.items()),
               derivation.SUPPORT_INERTIA_FRAME, derivation.YOKE_ORIENTATION)
    path = codegen.cached_source(f"damper{n_directions}", codegen.cache_key(options, [Path(__file__)]),
                                 lambda: _generate_source(n_directions))
    return codegen.compile_functions(path, ("extended_mass_matrix", "yoke_rotation"))


# --------------------------------------------------------------------------- matrices
@dataclass(frozen=True)
class DamperMatrices(StandMatrices):
    """Matrices of the stand with a damper: x = (q [rad] x 12, u [m] x d).

    ``point_jacobians`` are those of the stand's points padded with zeros for u (the
    damper mass is not one of ``POINTS``); ``damper_directions`` (3, d) are the world
    directions of u; ``damper`` the TMD.
    """

    damper: TunedMassDamper = None
    damper_directions: np.ndarray = None
    yoke_com_jacobian: np.ndarray = None

    @property
    def n_stand(self) -> int:
        return _STAND_DOFS

    @property
    def damper_mass_jacobian(self) -> np.ndarray:
        """(3, 12 + d) velocity Jacobian of the damper mass [m/rad, 1]."""
        return np.hstack([self.yoke_com_jacobian[:, :_STAND_DOFS], self.damper_directions])

    def retuned(self, frequency_hz: float, damping_ratio: float) -> "DamperMatrices":
        """The same stand and damper mass with another tuning (only K and C change)."""
        damper = self.damper.retuned(frequency_hz, damping_ratio)
        n = _STAND_DOFS
        stiffness, damping = self.stiffness.copy(), self.damping.copy()
        idx = np.arange(n, self.mass.shape[0])
        stiffness[idx, idx] = damper.stiffness_n_per_m
        damping[idx, idx] = damper.damping_n_s_per_m
        return dataclasses.replace(self, stiffness=stiffness, damping=damping, damper=damper)


def damper_directions_in_yoke_frame(damper: TunedMassDamper, yoke_rotation: np.ndarray,
                                    force_n: np.ndarray) -> np.ndarray:
    """(3, d) directions of the damper in the Yoke frame (see :data:`DIRECTIONS`)."""
    fixed = DIRECTIONS[damper.directions]
    if fixed is not None:
        return fixed
    direction = np.asarray(force_n, dtype=float) / np.linalg.norm(force_n)
    return (yoke_rotation.T @ direction).reshape(3, 1)


def damper_matrices(design: Design, configuration, damper: TunedMassDamper,
                    force_n=None) -> DamperMatrices:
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
        Force at the microscope [N] (only for ``directions="force"``); default the design's.
    """
    if damper.mass_kg <= 0:
        raise DamperError(f"m2_kg = {damper.mass_kg:g}: damper_matrices needs m2_kg > 0 kg")
    stand = stand_matrices(design, configuration)
    functions = generated_damper_functions(damper.n_directions)
    rotation = np.asarray(functions["yoke_rotation"](*stand.parameters), dtype=float)
    force = _force_vector(design, force_n)
    d = damper_directions_in_yoke_frame(damper, rotation, force)
    mass = np.asarray(functions["extended_mass_matrix"](*stand.parameters, damper.mass_kg,
                                                        *d.ravel()), dtype=float)
    n, nd = _STAND_DOFS, d.shape[1]
    stiffness = np.zeros((n + nd, n + nd))
    damping = np.zeros((n + nd, n + nd))
    stiffness[:n, :n] = stand.stiffness
    damping[:n, :n] = stand.damping
    idx = np.arange(n, n + nd)
    stiffness[idx, idx] = damper.stiffness_n_per_m
    damping[idx, idx] = damper.damping_n_s_per_m
    jac = np.concatenate([stand.point_jacobians, np.zeros((len(POINTS), 3, nd))], axis=2)
    return DamperMatrices(mass, stiffness, damping, jac, stand.parameters, damper=damper,
                          damper_directions=rotation @ d, yoke_com_jacobian=jac[_YOKE_COM])


# ------------------------------------------------------------------- release response
@dataclass(frozen=True)
class ReleaseModes:
    """Modal form of the microscope's free response after an ideal release.

    From rest in the static equilibrium under the force, the displacement along the force
    is ``x(t) = Re(sum_j c_j exp(lambda_j t))`` (one entry per complex-conjugate pair, with
    weight 2, and per real eigenvalue).

    Attributes
    ----------
    eigenvalues : (m,) complex [1/s]
    amplitudes : (m,) complex [m]  (the c_j)
    initial_displacement_m : float  x(0), the static deflection along the force
    """

    eigenvalues: np.ndarray
    amplitudes: np.ndarray
    initial_displacement_m: float

    @property
    def relative_amplitudes(self) -> np.ndarray:
        """|c_j| / |x0|: the envelope amplitude of each mode relative to the release amplitude."""
        return np.abs(self.amplitudes) / abs(self.initial_displacement_m)

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues) / (2 * math.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        return -self.eigenvalues.real / np.abs(self.eigenvalues)

    @property
    def decay_rates_per_s(self) -> np.ndarray:
        """zeta omega_n = -Re(lambda) [1/s]."""
        return -self.eigenvalues.real

    def envelope(self, time_s) -> np.ndarray:
        """Analytic envelope |sum_j c_j exp(lambda_j t)| / |x0| (>= |x(t)|/|x0|)."""
        t = np.asarray(time_s, dtype=float)
        return np.abs(np.exp(np.outer(t, self.eigenvalues)) @ self.amplitudes) / abs(self.initial_displacement_m)

    def displacement(self, time_s) -> np.ndarray:
        """x(t) [m]."""
        t = np.asarray(time_s, dtype=float)
        return (np.exp(np.outer(t, self.eigenvalues)) @ self.amplitudes).real


def release_modes(mass, damping, stiffness, static_state, output_row) -> ReleaseModes:
    """Modes of the free response from rest at ``static_state`` seen through ``output_row``.

    Parameters
    ----------
    mass, damping, stiffness : (n, n) arrays
    static_state : (n,) array  generalised displacements at release (velocities zero)
    output_row : (n,) array    the output y = output_row @ q (e.g. f_hat^T J_mic)
    """
    return release_modes_of_state_matrix(analysis.state_matrix(mass, damping, stiffness), static_state, output_row)


def release_modes_of_state_matrix(state, static_state, output_row) -> ReleaseModes:
    """:func:`release_modes` from the first-order state matrix (2n x 2n) directly."""
    n = state.shape[0] // 2
    lam, vec = np.linalg.eig(state)
    eta0 = np.linalg.solve(vec, np.concatenate([static_state, np.zeros(n)]))
    contribution = (output_row @ vec[:n]) * eta0
    tol = 1e-9 * np.maximum(1.0, np.abs(lam))
    upper = lam.imag > tol
    real = np.abs(lam.imag) <= tol
    keep = upper | real
    weight = np.where(upper, 2.0, 1.0)
    x0 = float(output_row @ static_state)
    order = np.argsort(np.abs(lam[keep]))
    return ReleaseModes(lam[keep][order], (contribution * weight)[keep][order], x0)


def envelope_bound_time(modes: ReleaseModes, band: float = BAND) -> float:
    """Time [s] after which sum_j |c_j| exp(-sigma_j t) / |x0| <= band: an upper bound of
    the envelope settling time (the envelope never exceeds this sum). inf if a mode with a
    non-zero amplitude does not decay."""
    a = modes.relative_amplitudes
    sigma = modes.decay_rates_per_s
    keep = a > 0
    a, sigma = a[keep], sigma[keep]
    if a.sum() <= band:
        return 0.0
    if np.any(sigma <= 0):
        return math.inf
    # Each term is <= band / N after log(N a_j / band) / sigma_j: a closed-form bound,
    # tightened on a grid (the sum is decreasing in t, so the first grid time below the
    # band is still a bound).
    loose = float(np.max(np.log(a.size * a / band).clip(min=0.0) / sigma))
    grid = np.linspace(0.0, loose, 401)
    total = np.exp(-np.outer(grid, sigma)) @ a
    below = np.nonzero(total <= band)[0]
    # The loose bound itself is a bound even when rounding puts the sum there just above.
    return float(grid[below[0]]) if below.size else loose


def significant_modes(modes: ReleaseModes, band: float = BAND, fraction: float = 0.01) -> ReleaseModes:
    """The modes without the smallest ones whose amplitudes sum to at most ``fraction * band``
    (they cannot move the envelope by more than that)."""
    a = modes.relative_amplitudes
    order = np.argsort(a)
    dropped = np.cumsum(a[order]) <= fraction * band
    keep = np.sort(order[~dropped])
    return ReleaseModes(modes.eigenvalues[keep], modes.amplitudes[keep], modes.initial_displacement_m)


def envelope_settling_time(modes: ReleaseModes, band: float = BAND, time_step_s: float = 0.02) -> float:
    """Time [s] after which the analytic envelope of the release response stays below ``band``.

    The modes whose amplitudes sum to less than 1 % of the band are left out
    (:func:`significant_modes`). The envelope is sampled every ``time_step_s`` from 0 to
    :func:`envelope_bound_time` (after which it cannot exceed the band); the last
    down-crossing of the band is then located by Brent's method (xtol 1e-9 s) between the
    last sample above the band and the next. For a single underdamped mode this is
    eq. 1.4.1 exactly.
    """
    modes = significant_modes(modes, band)
    horizon = envelope_bound_time(modes, band)
    if horizon == 0.0:
        return 0.0
    if not math.isfinite(horizon):
        return math.inf
    t = np.arange(0.0, horizon + time_step_s, time_step_s)
    env = modes.envelope(t)
    above = np.nonzero(env > band)[0]
    if above.size == 0:
        return 0.0
    last = above[-1]
    if last == t.size - 1:                    # cannot happen beyond the bound; be safe
        return float(t[last])
    from scipy.optimize import brentq

    return float(brentq(lambda x: float(modes.envelope([x])[0]) - band, t[last], t[last + 1], xtol=1e-9))


def settling_time_from_mode(modes: ReleaseModes, index: int) -> float:
    """Eq. 1.4.1 with mode ``index`` of ``modes`` (inf for a mode that does not decay)."""
    zeta = float(modes.damping_ratios[index])
    if not 0 < zeta < 1:
        return 0.0 if zeta >= 1 else math.inf
    return metrics.settling_time(2 * math.pi * float(modes.natural_frequencies_hz[index]), zeta)


# --------------------------------------------------------------------------- results
class DamperResult(Result):
    """:class:`~microscope_support.evaluation.Result` of the stand with a TMD.

    Everything of ``Result`` works on the extended model (frequencies and damping ratios
    of all 12 + d modes, static deflections, the exact response to eq. 2.1.1, S). Also:
    the settling-time definitions of the module docstring (``settling_time(definition)``,
    ``settling_times``) and the modal table of the release response (``release_table``).
    ``settling_time_s`` is the thesis's: eq. 1.4.1 with the first mode.
    """

    def __init__(self, design, configuration, matrices, force_n, load, t_end_s, t_step_s,
                 velocity_measure, damper: TunedMassDamper, measure_step_s: float = 0.002):
        super().__init__(design, configuration, matrices, force_n, load, t_end_s, t_step_s, velocity_measure)
        self.damper = damper
        self.measure_step_s = measure_step_s

    def __repr__(self) -> str:
        d = self.damper
        return (f"DamperResult(configuration={self.configuration!r}, m2={d.mass_kg:.3g} kg, "
                f"f2={d.frequency_hz:.3g} Hz, zeta2={d.damping_ratio:.3g}, {d.directions}, "
                f"f1={self.first_frequency_hz:.3f} Hz, zeta1={self.first_damping_ratio:.4f}, "
                f"t_s={self.settling_time_s:.2f} s)")

    @property
    def has_damper(self) -> bool:
        return isinstance(self.matrices, DamperMatrices)

    @cached_property
    def release_modes(self) -> ReleaseModes:
        """Modes of the microscope's displacement along the force after an ideal release."""
        m = self.matrices
        return release_modes(m.mass, m.damping, m.stiffness, self._static_q,
                             self.force_direction @ m.microscope_jacobian)

    @cached_property
    def release_table(self) -> pd.DataFrame:
        """One row per mode: frequency [Hz], damping ratio, decay rate [1/s], relative
        amplitude in the release response, participating (amplitude >= 2 %), eq. 1.4.1 time."""
        r = self.release_modes
        return pd.DataFrame({
            "frequency_hz": r.natural_frequencies_hz,
            "damping_ratio": r.damping_ratios,
            "decay_rate_per_s": r.decay_rates_per_s,
            "relative_amplitude": r.relative_amplitudes,
            "participating": r.relative_amplitudes >= BAND,
            "eq_1_4_1_s": [settling_time_from_mode(r, i) for i in range(r.eigenvalues.size)],
        })

    def _participating_mode(self, key: str) -> int:
        table = self.release_table
        candidates = table[table["participating"] & (table["damping_ratio"] < 1)]
        if candidates.empty:
            raise DamperError("no underdamped mode has an amplitude above the 2 % band")
        return int(candidates[key].idxmin())

    @cached_property
    def measured_response(self) -> analysis.Response:
        """Exact response to eq. 2.1.1 on a fine grid (``measure_step_s``)."""
        return self.response(self.time_grid(self.measure_step_s))

    @property
    def release_time_s(self) -> float:
        """End of the release of eq. 2.1.1 [s] (the last breakpoint of the load)."""
        breaks, _ = self.load.segments()
        return float(breaks[-1])

    def settling_time(self, definition: str = "first_mode") -> float:
        """2 % settling time [s] by one of :data:`SETTLING_TIME_DEFINITIONS`."""
        if definition == "first_mode":
            return self.settling_time_s
        if definition == "least_damped_participating":
            return float(self.release_table.loc[self._participating_mode("damping_ratio"), "eq_1_4_1_s"])
        if definition == "slowest_participating":
            return float(self.release_table.loc[self._participating_mode("decay_rate_per_s"), "eq_1_4_1_s"])
        if definition == "envelope":
            return envelope_settling_time(self.release_modes)
        if definition == "measured":
            r = self.measured_response
            return metrics.measured_settling_time(r.time_s, self.force_direction @ r.displacement,
                                                  self.release_time_s, BAND)
        raise DamperError(f"definition = {definition!r} is not one of {SETTLING_TIME_DEFINITIONS}")

    @cached_property
    def settling_times(self) -> dict:
        """Settling time [s] by every definition."""
        return {name: self.settling_time(name) for name in SETTLING_TIME_DEFINITIONS}

    def summary(self) -> dict:
        out = super().summary()
        out.update({"m2_kg": self.damper.mass_kg, "f2_hz": self.damper.frequency_hz,
                    "zeta2": self.damper.damping_ratio})
        return out


def evaluate_with_damper(design: Design | None = None, configuration=4, m2_kg: float = 3.22,
                         f2_hz: float = 2.80, zeta2: float = 0.29, directions: str = "horizontal", *,
                         force_n=None, load: StepLoad | None = None, t_end_s: float = 20.0,
                         t_step_s: float = 0.02, velocity_measure: str = "force_direction",
                         measure_step_s: float = 0.002) -> DamperResult:
    """Evaluate the stand with a TMD at the Yoke's centre of mass (defaults: Table 5.3).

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
        Directions of the damper's springs (module docstring).
    force_n, load, t_end_s, t_step_s, velocity_measure
        As for :func:`microscope_support.evaluate`.
    measure_step_s : float
        Output step [s] of the response on which the settling time is measured.

    Returns
    -------
    DamperResult
    """
    damper = TunedMassDamper(m2_kg, f2_hz, zeta2, directions)
    if not (math.isfinite(measure_step_s) and 0 < measure_step_s <= 0.02):
        raise DamperError(f"measure_step_s = {measure_step_s} must be in (0, 0.02] s")
    base = evaluate(design, configuration, force_n=force_n, load=load, t_end_s=t_end_s,
                    t_step_s=t_step_s, velocity_measure=velocity_measure)
    if damper.mass_kg == 0:
        matrices = base.matrices
    else:
        matrices = damper_matrices(base.design, configuration, damper, base.force_n)
    return DamperResult(base.design, configuration, matrices, base.force_n, base.load, t_end_s,
                        t_step_s, velocity_measure, damper, measure_step_s)


def without_damper(design: Design | None = None, configuration=4, **kwargs) -> DamperResult:
    """The bare stand as a :class:`DamperResult` (m2 = 0), for the same settling-time definitions."""
    return evaluate_with_damper(design, configuration, 0.0, 1.0, 0.0, **kwargs)


# ------------------------------------------------------------------ frequency response
def frequency_response_mm_per_n(result: Result, frequencies_hz) -> np.ndarray:
    """Receptance |X/F| [mm/N] of the microscope along the force, force at the microscope.

    ``X/F = f^T J_mic (K - w^2 M + i w C)^-1 J_mic^T f`` with f the unit force direction;
    works for the stand (``Result``) and the stand with a damper (``DamperResult``).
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
def stand_equivalent_sdof(design: Design | None = None, configuration=4, damping_ratio: float | None = None,
                          reference_point: str = "CoM Yoke") -> tuple[tmd.SdofSystem, pd.DataFrame]:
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
    table = pd.DataFrame({"body": [b for b, _, _ in SDOF_BODIES], "mass_kg": masses,
                          "deflection_mm": np.abs(z_mm),
                          "effective_mass_kg": masses * (z_mm / ref_mm) ** 2})
    return sdof, table


def modal_equivalent_sdof(design: Design | None = None, configuration=4, reference_point: str = "CoM Yoke",
                          direction=(0.0, 0.0, 1.0)) -> tmd.SdofSystem:
    """Equivalent SDOF from the first undamped mode instead of the static deflection.

    With phi the first mode of K phi = w^2 M phi and J_L the Jacobian of the reference
    point along ``direction``, m1 = phi^T M phi / (J_L phi)^2 and k1 = w^2 m1: the
    structure a damper at that point "sees" in that mode (exact for the two-mass
    model when the other modes are far). zeta1 is the first mode's damping ratio.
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


def thesis_equivalent_sdof() -> tmd.SdofSystem:
    """Equivalent SDOF from the thesis's own numbers: Table 3.2 modelled deflections (with the
    unrounded 9.2E-03 mm of the Base, eq. 5.1.6), Table 2.2 masses, zeta1 = 2.6 %."""
    table = data_files.read_table("table_3_2_com_deflection")
    deflections = table["modelled_mm"].to_numpy(dtype=float).copy()
    deflections[list(table["body"]).index("Base")] = data_files.scalar("base_com_deflection_model_config4_mm")
    masses = np.array([data_files.design_value(var) for _, var, _ in SDOF_BODIES])
    yoke = float(table.loc[table["body"] == "Yoke", "modelled_mm"].iloc[0])
    return tmd.equivalent_sdof(masses, deflections * 1e-3, yoke * 1e-3, float(table["force_z_n"].iloc[0]),
                               data_files.scalar("damping_ratio_config4_pct") / 100)


def optimal_damper_table(sdof: tmd.SdofSystem, mass_ratios=(0.10, 0.05, 0.01)) -> pd.DataFrame:
    """Table 5.2 for an equivalent SDOF: Abubakar-Farid q (eq. 5.1.11) and zeta2 (eq. 5.1.12
    with the correction outside the root, which reproduces the table; also as printed and
    Den Hartog eq. 5.1.10), m2 = mu m1, f2 = q f1, k2 = m2 (2 pi f2)^2."""
    rows = []
    for mu in mass_ratios:
        opt = tmd.abubakar_farid_optimum(mu, sdof.damping_ratio, "table")
        printed = tmd.abubakar_farid_optimum(mu, sdof.damping_ratio, "as_printed")
        p = tmd.tmd_parameters(sdof.mass_kg, sdof.natural_frequency_hz, mu, opt.frequency_ratio, opt.damping_ratio)
        rows.append({"mu": mu, "q_opt": opt.frequency_ratio, "m2_kg": p.mass_kg,
                     "k2_n_per_m": p.stiffness_n_per_m, "f2_hz": p.frequency_hz,
                     "zeta2_opt": opt.damping_ratio, "zeta2_eq_5_1_12_as_printed": printed.damping_ratio,
                     "zeta2_den_hartog": tmd.den_hartog_optimum(mu).damping_ratio})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ tables of chapter 5
def performance_table(design: Design | None, damper: TunedMassDamper | None, configurations=(1, 2, 3, 4, 5, 6),
                      definitions=SETTLING_TIME_DEFINITIONS, **kwargs) -> pd.DataFrame:
    """Table 5.4-like table: first natural frequency [Hz], its damping ratio [%] and the settling
    times [s] by each definition, per configuration (``damper=None``: without a damper)."""
    rows = []
    for c in configurations:
        if damper is None:
            r = without_damper(design, c, **kwargs)
        else:
            r = evaluate_with_damper(design, c, damper.mass_kg, damper.frequency_hz, damper.damping_ratio,
                                     damper.directions, **kwargs)
        row = {"configuration": c, "first_frequency_hz": r.first_frequency_hz,
               "damping_ratio_pct": 100 * r.first_damping_ratio,
               "static_deflection_mm": r.static_deflection_mm}
        for name in definitions:
            row[f"settling_{name}_s"] = r.settling_time(name)
        rows.append(row)
    return pd.DataFrame(rows)


def thesis_mean_settling_time(table: pd.DataFrame, frequency="first_frequency_hz",
                              damping="damping_ratio_pct") -> float:
    """Mean over rows of eq. 1.4.1 from a table's frequency [Hz] and damping ratio [%] columns
    (how the thesis gets 6.42 s from Table 4.12 and 1.45 s from Table 5.4)."""
    return float(np.mean([metrics.settling_time(2 * math.pi * f, z / 100)
                          for f, z in zip(table[frequency], table[damping])]))


def microscope_mass_frequency_table(design: Design | None = None, configurations=(1, 2, 3, 4, 5, 6),
                                    microscope_masses_kg=(9.0, 10.0, 12.0)) -> pd.DataFrame:
    """First natural frequency [Hz] of the stand (no damper) per configuration (rows) and
    microscope mass Mmic [kg] (columns): the module range of sections 4.3 and 5.2."""
    design = design or load_design()
    data = {m: [evaluate(design.with_values(Mmic=m), c).first_frequency_hz for c in configurations]
            for m in microscope_masses_kg}
    return pd.DataFrame(data, index=pd.Index(list(configurations), name="configuration"))


# ------------------------------------------------- the line diagram of Appendix A / Fig 5.2
def added_damping_over_range(f2_hz: float, zeta2: float, f1_range_hz, mu: float = 0.10,
                             zeta1_values=(0.0,), definitions=tmd.ADDED_DAMPING_DEFINITIONS,
                             threshold: float = 0.06, points: int = 2001) -> pd.DataFrame:
    """Check a claim like section 5.2's "at least 6 % added damping over 2.67-3.69 Hz".

    The two-mass added damping (:func:`tmd.added_damping`) along the line zeta2 of the
    diagram for structure frequencies f1 in ``f1_range_hz`` (q = f2/f1).

    Returns
    -------
    DataFrame
        One row per (definition, zeta1): q range, the minimum added damping over the
        range and the f1 [Hz] where it occurs, whether it is >= ``threshold``, and the
        f1 interval [Hz] around the best q over which it is >= ``threshold``.
    """
    f_lo, f_hi = sorted(float(f) for f in f1_range_hz)
    if not (0 < f_lo < f_hi and math.isfinite(f_hi)):
        raise DamperError(f"f1_range_hz = {f1_range_hz!r} must be two finite frequencies > 0 Hz")
    f1 = np.linspace(f_lo, f_hi, points)
    wide = np.linspace(0.5 * f_lo, 2.0 * f_hi, 8 * points)
    rows = []
    for definition in definitions:
        for zeta1 in zeta1_values:
            added = tmd.added_damping(f2_hz / f1, zeta2, mu, zeta1, definition)
            added_wide = tmd.added_damping(f2_hz / wide, zeta2, mu, zeta1, definition)
            ok = added_wide >= threshold
            best = int(np.argmax(added_wide))
            if ok[best]:
                lo = best
                while lo > 0 and ok[lo - 1]:
                    lo -= 1
                hi = best
                while hi < ok.size - 1 and ok[hi + 1]:
                    hi += 1
                covered = (float(wide[lo]), float(wide[hi]))
            else:
                covered = (math.nan, math.nan)
            i = int(np.argmin(added))
            rows.append({"definition": definition, "zeta1": float(zeta1), "q_min": f2_hz / f_hi,
                         "q_max": f2_hz / f_lo, "min_added_damping": float(added[i]),
                         "f1_at_min_hz": float(f1[i]), "holds": bool(added[i] >= threshold),
                         "f1_covered_low_hz": covered[0], "f1_covered_high_hz": covered[1]})
    return pd.DataFrame(rows)


# ------------------------------------------------------------- chapter 5 comparison tables
def _diff_pct(model: float, thesis: float) -> float:
    return (model - thesis) / thesis * 100.0 if thesis else math.nan


def table_5_1_comparison(design: Design | None = None) -> pd.DataFrame:
    """Table 5.1 beside the SDOF recomputed from the thesis's numbers (Table 3.2), from the
    model's own deflections (configuration 4; differences in %) and from the model's first
    mode (:func:`modal_equivalent_sdof`)."""
    thesis = data_files.read_table("table_5_1_sdof").set_index("quantity")["value"].astype(float)
    from_numbers = thesis_equivalent_sdof()
    model, _ = stand_equivalent_sdof(design, 4)
    modal = modal_equivalent_sdof(design, 4)
    rows = []
    for key, label, unit, attr in (("m1", "m1 (eq. 5.1.6)", "kg", "mass_kg"),
                                   ("k1", "k1 (eq. 5.1.7)", "N/m", "stiffness_n_per_m"),
                                   ("omega1", "f1 (eq. 5.1.8)", "Hz", "natural_frequency_hz"),
                                   ("zeta1", "zeta1", "-", "damping_ratio")):
        m = getattr(model, attr)
        rows.append({"quantity": label, "unit": unit, "thesis": thesis[key],
                     "from Table 3.2": getattr(from_numbers, attr), "model": m,
                     "model diff [%]": _diff_pct(m, thesis[key]), "model, first mode": getattr(modal, attr)})
    return pd.DataFrame(rows)


def optimal_damper(mu: float, directions: str = "horizontal") -> TunedMassDamper:
    """The "optimal" damper of a mass ratio: Table 5.2 as printed for mu = 0.10, 0.05, 0.01,
    else Abubakar-Farid on the thesis's SDOF (which reproduces Table 5.2 to its rounding)."""
    try:
        return thesis_optimal_damper(mu, directions)
    except DamperError:
        row = optimal_damper_table(thesis_equivalent_sdof(), (mu,)).iloc[0]
        return TunedMassDamper(float(row["m2_kg"]), float(row["f2_hz"]), float(row["zeta2_opt"]), directions)


def table_5_2_comparison(design: Design | None = None, mass_ratios=(0.10, 0.05, 0.01)) -> pd.DataFrame:
    """Table 5.2 (NaN where the thesis has no column) beside Abubakar-Farid on the thesis's SDOF
    and on the model's SDOF, one row per (mu, quantity)."""
    thesis = data_files.read_table("table_5_2_optimal_tmd").set_index("mu")
    from_numbers = optimal_damper_table(thesis_equivalent_sdof(), mass_ratios).set_index("mu")
    model = optimal_damper_table(stand_equivalent_sdof(design, 4)[0], mass_ratios).set_index("mu")
    rows = []
    for mu in mass_ratios:
        match = thesis.index[np.isclose(thesis.index, mu)]
        for label, ours, theirs in (("q_opt [-]", "q_opt", "q_opt"), ("m2 [kg]", "m2_kg", "m2_kg"),
                                    ("k2 [N/m]", "k2_n_per_m", "k2_n_per_m"), ("f2 [Hz]", "f2_hz", "omega2_hz"),
                                    ("zeta2_opt [-]", "zeta2_opt", "zeta2_opt"),
                                    ("zeta2, eq. 5.1.12 as printed", "zeta2_eq_5_1_12_as_printed", None),
                                    ("zeta2, Den Hartog eq. 5.1.10", "zeta2_den_hartog", None)):
            t = float(thesis.loc[match[0], theirs]) if (len(match) and theirs) else math.nan
            rows.append({"mu": mu, "quantity": label, "thesis": t, "from Table 5.1": from_numbers.loc[mu, ours],
                         "model": model.loc[mu, ours],
                         "from Table 5.1 diff [%]": _diff_pct(from_numbers.loc[mu, ours], t)})
    return pd.DataFrame(rows)


def table_5_4_comparison(design: Design | None, damper: TunedMassDamper, configurations=(1, 2, 3, 4, 5, 6)
                         ) -> pd.DataFrame:
    """Table 5.4 beside the model with ``damper``: first natural frequency [Hz] and its damping
    ratio [%], differences in Hz and percentage points."""
    thesis = data_files.read_table("table_5_4_tmd_performance").set_index("configuration")
    ours = performance_table(design, damper, configurations, definitions=()).set_index("configuration")
    out = pd.DataFrame({
        "configuration": list(configurations),
        "thesis f1 [Hz]": [thesis.loc[c, "first_frequency_hz"] for c in configurations],
        "model f1 [Hz]": ours["first_frequency_hz"].to_numpy(),
        "thesis zeta [%]": [thesis.loc[c, "damping_ratio_pct"] for c in configurations],
        "model zeta [%]": ours["damping_ratio_pct"].to_numpy(),
    })
    out["f1 diff [Hz]"] = out["model f1 [Hz]"] - out["thesis f1 [Hz]"]
    out["zeta diff [pp]"] = out["model zeta [%]"] - out["thesis zeta [%]"]
    return out


#: Thesis means of eq. 1.4.1 over the six configurations (scalar_results keys), by damper name.
THESIS_MEAN_SETTLING_KEYS = {"none": "model_settling_time_s", "practical": "tmd_practical_settling_time_s",
                             "optimal mu=0.05": "tmd_optimal_mu005_settling_time_s",
                             "optimal mu=0.01": "tmd_optimal_mu001_settling_time_s"}


def mean_settling_table(tables: dict) -> pd.DataFrame:
    """Mean settling time [s] over the configurations by every definition, per damper.

    Parameters
    ----------
    tables : dict
        Damper name -> :func:`performance_table` (all definitions); the name ``"none"`` is
        the bare stand, against which the reductions [%] are computed.
    """
    bare = tables["none"]
    rows = []
    for name, table in tables.items():
        key = THESIS_MEAN_SETTLING_KEYS.get(name)
        row = {"damper": name, "thesis (eq. 1.4.1, first mode)": data_files.scalar(key) if key else math.nan}
        for d in SETTLING_TIME_DEFINITIONS:
            row[d] = float(table[f"settling_{d}_s"].mean())
        for d in ("first_mode", "measured"):
            row[f"reduction {d} [%]"] = metrics.relative_change_pct(row[d], float(bare[f"settling_{d}_s"].mean()))
        rows.append(row)
    return pd.DataFrame(rows)
