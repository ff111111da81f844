"""The two-dimensional Arm test module "FUMU" (thesis section 3.2, Table 3.3).

The FUMU is one Arm link on a pivot with an end mass; its measured first eigenfrequency
and damping ratio are 5.35 Hz and 0.54 % (Table 3.3). Section 3.2 compares three models
with it: the analytical frequency of eq. 3.2.1, the one-degree-of-freedom equation of
motion eq. 3.2.2 integrated with ODE45 ("3.35 Hz and 0.55 %") and an Adams model
(5.358616 Hz, 0.5387 %). This module implements the first two.

Equation 3.2.1 as printed::

    omega_n = sqrt((k_trans*L - m_arm*g/2 - M_end*g) / (m_arm*L/3 + M_end*L))   [rad/s]

Units: numerator N (k L: N/m * m; m g: kg m/s^2), denominator kg m, so omega_n^2 is in
1/s^2: the equation is dimensionally consistent. It is the rotational form

    omega_n^2 = (k_rot - (m_arm/2 + M_end) g L) / (m_arm L^2/3 + M_end L^2),
    k_rot = k_trans L^2,

with a common factor L cancelled: a translational spring k_trans at the tip acts as the
torsional stiffness k_rot = 31250 * 0.70^2 = 15312.5 N m/rad (Table 3.3 prints 15312), the
denominator is the moment of inertia about the pivot of a uniform arm plus a point end
mass, and the gravity terms are the (destabilising) gravity stiffness of an arm standing
above its pivot (inverted pendulum). For an arm in the horizontal plane or hanging below
the pivot gravity would instead not enter, or enter with a plus sign; see
:data:`GRAVITY_MODELS`. The printed (minus) form is the thesis's and the default.

The values of Table 3.3 and the reading of its garbled first row are in the thesis layer,
:mod:`microscope_support.thesis.fumu_comparison`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from microscope_support.signals import laser
from microscope_support.signals.checks import non_negative, positive

__all__ = [
    "GRAVITY_MODELS",
    "gravity_sign",
    "natural_frequency_eq_3_2_1_hz",
    "FumuParameters",
    "linear_modes",
    "FumuSimulation",
    "simulate_eq_3_2_2",
    "FumuEstimates",
    "estimate_from_record",
]

#: Sign of the gravity stiffness: "inverted" = eq. 3.2.1 as printed (minus), "none" =
#: arm moving in a horizontal plane, "hanging" = arm below the pivot (plus).
GRAVITY_MODELS = {"inverted": -1.0, "none": 0.0, "hanging": 1.0}


def gravity_sign(gravity_model: str) -> float:
    """The sign s of the gravity stiffness for a :data:`GRAVITY_MODELS` name.

    Parameters
    ----------
    gravity_model : str
        One of :data:`GRAVITY_MODELS` (``"inverted"``, ``"none"``, ``"hanging"``).
    """
    if gravity_model not in GRAVITY_MODELS:
        raise ValueError(f"gravity_model must be one of {tuple(GRAVITY_MODELS)}, got {gravity_model!r}")
    return GRAVITY_MODELS[gravity_model]


def natural_frequency_eq_3_2_1_hz(
    end_mass_kg: float,
    arm_mass_kg: float,
    arm_length_m: float,
    translational_stiffness_n_per_m: float,
    gravity_m_per_s2: float = laser.GRAVITY_M_PER_S2,
) -> float:
    """Eq. 3.2.1 exactly as printed, converted to hertz (``omega_n / 2 pi``).

    ``omega_n = sqrt((k L - m g/2 - M g) / (m L/3 + M L))``.

    Parameters
    ----------
    end_mass_kg : float
        ``M_end`` [kg], > 0.
    arm_mass_kg : float
        ``m_arm`` [kg], >= 0.
    arm_length_m : float
        ``L`` [m], > 0.
    translational_stiffness_n_per_m : float
        ``k_trans`` [N/m], > 0.
    gravity_m_per_s2 : float
        ``g`` [m/s^2], >= 0 (thesis: 9.81).

    Raises
    ------
    ValueError
        For invalid inputs, or when the gravity terms exceed ``k L`` (no oscillation).
    """
    big_m = positive("end_mass_kg", end_mass_kg)
    small_m = non_negative("arm_mass_kg", arm_mass_kg)
    length = positive("arm_length_m", arm_length_m)
    k = positive("translational_stiffness_n_per_m", translational_stiffness_n_per_m)
    g = non_negative("gravity_m_per_s2", gravity_m_per_s2)
    numerator = k * length - small_m * g / 2 - big_m * g
    if numerator <= 0.0:
        raise ValueError(
            "translational_stiffness_n_per_m * arm_length_m must exceed "
            f"(arm_mass_kg/2 + end_mass_kg) * g = {small_m * g / 2 + big_m * g:g}"
            f" N for eq. 3.2.1 to oscillate, got {k * length:g} N"
        )
    return float(np.sqrt(numerator / (small_m * length / 3 + big_m * length)) / (2 * np.pi))


@dataclass(frozen=True)
class FumuParameters:
    """Parameters of the one-link FUMU model (SI units).

    Attributes
    ----------
    end_mass_kg : float
        Point mass at the tip [kg].
    arm_mass_kg : float
        Mass of the uniform arm [kg].
    arm_length_m : float
        Pivot-to-tip length [m].
    translational_stiffness_n_per_m : float
        Tip spring [N/m]; acts as the torsional stiffness ``k L^2``.
    damping_ratio : float
        Damping ratio of the rotation, in [0, 1).
    gravity_m_per_s2 : float
        Gravity [m/s^2].
    gravity_model : str
        One of :data:`GRAVITY_MODELS` ("inverted" = eq. 3.2.1 as printed).
    """

    end_mass_kg: float
    arm_mass_kg: float
    arm_length_m: float
    translational_stiffness_n_per_m: float
    damping_ratio: float
    gravity_m_per_s2: float = laser.GRAVITY_M_PER_S2
    gravity_model: str = "inverted"

    def __post_init__(self) -> None:
        positive("end_mass_kg", self.end_mass_kg)
        non_negative("arm_mass_kg", self.arm_mass_kg)
        positive("arm_length_m", self.arm_length_m)
        positive("translational_stiffness_n_per_m", self.translational_stiffness_n_per_m)
        non_negative("gravity_m_per_s2", self.gravity_m_per_s2)
        gravity_sign(self.gravity_model)
        if not 0.0 <= float(self.damping_ratio) < 1.0:
            raise ValueError(f"damping_ratio must be in [0, 1), got {self.damping_ratio!r}")
        if self.effective_stiffness_nm_per_rad <= 0.0:
            raise ValueError(
                "translational_stiffness_n_per_m is too small: the gravity "
                "stiffness exceeds k_rot, so the link does not oscillate"
            )

    @property
    def rotational_stiffness_nm_per_rad(self) -> float:
        """``k_rot = k_trans L^2`` [N m/rad] (Table 3.3: 15312)."""
        return self.translational_stiffness_n_per_m * self.arm_length_m**2

    @property
    def inertia_about_pivot_kg_m2(self) -> float:
        """``J_tot = m_arm L^2 / 3 + M_end L^2`` [kg m^2]."""
        return (self.arm_mass_kg / 3 + self.end_mass_kg) * self.arm_length_m**2

    @property
    def gravity_moment_nm(self) -> float:
        """``(m_arm/2 + M_end) g L`` [N m]: the gravity moment of the arm at 90 degrees."""
        return (self.arm_mass_kg / 2 + self.end_mass_kg) * self.gravity_m_per_s2 * self.arm_length_m

    @property
    def effective_stiffness_nm_per_rad(self) -> float:
        """``k_rot + s * gravity_moment`` with s = -1, 0, +1 by ``gravity_model``."""
        return self.rotational_stiffness_nm_per_rad + gravity_sign(self.gravity_model) * self.gravity_moment_nm

    @property
    def natural_frequency_hz(self) -> float:
        """``sqrt(k_eff / J_tot) / 2 pi`` [Hz]; equals eq. 3.2.1 for "inverted"."""
        return float(np.sqrt(self.effective_stiffness_nm_per_rad / self.inertia_about_pivot_kg_m2) / (2 * np.pi))

    @property
    def damping_nms_per_rad(self) -> float:
        """``c = 2 zeta sqrt(k_eff J_tot)`` [N m s/rad]."""
        return 2.0 * self.damping_ratio * np.sqrt(self.effective_stiffness_nm_per_rad * self.inertia_about_pivot_kg_m2)


def linear_modes(parameters: FumuParameters) -> tuple[float, float]:
    """Undamped natural frequency [Hz] and damping ratio of the linearised single link.

    Eigenvalues of ``[[0, 1], [-k_eff/J, -c/J]]`` (eq. 3.2.2 linearised about rest).

    Parameters
    ----------
    parameters : FumuParameters
        The single link's mass, length, stiffness and damping.
    """
    k = parameters.effective_stiffness_nm_per_rad
    j = parameters.inertia_about_pivot_kg_m2
    c = parameters.damping_nms_per_rad
    lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-k / j, -c / j]]))
    lam = lam[np.argmax(lam.imag)]
    return float(abs(lam) / (2 * np.pi)), float(-lam.real / abs(lam))


@dataclass(frozen=True)
class FumuSimulation:
    """Result of :func:`simulate_eq_3_2_2`.

    Attributes
    ----------
    time_s : ndarray
        Output times [s] (uniform, ``1/sampling_hz`` apart).
    angle_rad : ndarray
        Rotation of the arm from equilibrium [rad].
    tip_deflection_m : ndarray
        ``L sin(theta)`` [m], what a laser at the tip would see.
    """

    time_s: np.ndarray
    angle_rad: np.ndarray
    tip_deflection_m: np.ndarray


def simulate_eq_3_2_2(
    parameters: FumuParameters,
    initial_angle_rad: float = 1.0e-3,
    duration_s: float = 12.0,
    sampling_hz: float = 1000.0,
    nonlinear_gravity: bool = True,
    rtol: float = 1e-10,
    atol: float = 1e-14,
) -> FumuSimulation:
    """Integrate eq. 3.2.2, ``theta'' = (-c theta' + T_tot) / J_tot``, from rest.

    ``T_tot = -k_rot theta - s G sin(theta)`` with ``G`` =
    :attr:`FumuParameters.gravity_moment_nm` and ``s`` the gravity sign of
    :data:`GRAVITY_MODELS` (-1 for the inverted arm of eq. 3.2.1, whose gravity moment
    pushes it away from equilibrium; ``- s G theta`` if ``nonlinear_gravity`` is False),
    so that small oscillations have the stiffness ``k_rot + s G`` of eq. 3.2.1; ``c`` from
    the damping ratio
    (:attr:`FumuParameters.damping_nms_per_rad`). Integrated with ``scipy.integrate.
    solve_ivp`` (DOP853, the high-order relative of Matlab's ODE45) at tight tolerances;
    the output is sampled at ``sampling_hz`` like the laser record.

    Parameters
    ----------
    parameters : FumuParameters
        The link.
    initial_angle_rad : float
        Initial rotation [rad], ``0 < |theta_0| <= 0.1`` (small oscillations).
    duration_s : float
        Length of the record [s], > 0.
    sampling_hz : float
        Output sampling frequency [Hz], > 0.
    nonlinear_gravity : bool
        Use ``sin(theta)`` in the gravity moment (otherwise its linearisation).
    rtol, atol : float
        Solver tolerances, > 0.
    """
    if not isinstance(parameters, FumuParameters):
        raise ValueError(f"parameters must be a FumuParameters, got {type(parameters)!r}")
    theta0 = float(initial_angle_rad)
    if not np.isfinite(theta0) or not 0.0 < abs(theta0) <= 0.1:
        raise ValueError(f"initial_angle_rad must satisfy 0 < |theta0| <= 0.1 rad, got {initial_angle_rad!r}")
    duration_s = positive("duration_s", duration_s)
    sampling_hz = positive("sampling_hz", sampling_hz)
    rtol = positive("rtol", rtol)
    atol = positive("atol", atol)
    k_rot = parameters.rotational_stiffness_nm_per_rad
    # restoring moment -(k_rot + s G) theta: the gravity moment is -s G sin(theta)
    gravity = -gravity_sign(parameters.gravity_model) * parameters.gravity_moment_nm
    inertia = parameters.inertia_about_pivot_kg_m2
    damping = parameters.damping_nms_per_rad

    def rhs(_t: float, state: np.ndarray) -> list[float]:
        theta, rate = state
        gravity_moment = gravity * (np.sin(theta) if nonlinear_gravity else theta)
        total_moment = -k_rot * theta + gravity_moment
        return [rate, (-damping * rate + total_moment) / inertia]

    time_s = np.arange(int(round(duration_s * sampling_hz)) + 1) / sampling_hz
    solution = solve_ivp(rhs, (0.0, time_s[-1]), [theta0, 0.0], method="DOP853", t_eval=time_s, rtol=rtol, atol=atol)
    if not solution.success:  # pragma: no cover - DOP853 does not fail on this problem
        raise RuntimeError(f"eq. 3.2.2 integration failed: {solution.message}")
    angle = solution.y[0]
    return FumuSimulation(time_s=time_s, angle_rad=angle, tip_deflection_m=parameters.arm_length_m * np.sin(angle))


@dataclass(frozen=True)
class FumuEstimates:
    """Frequency and damping of a FUMU record by the estimators of :mod:`.laser`.

    Attributes
    ----------
    spectrum_peak_raw_hz, spectrum_peak_interpolated_hz : float
        The spectrum's highest bin, and the peak interpolated between bins [Hz].
    log_decrement_natural_frequency_hz, log_decrement_damping_ratio : float
        Natural frequency [Hz] and damping ratio [-] from the logarithmic decrement.
    fit_natural_frequency_hz, fit_damping_ratio : float
        Natural frequency [Hz] and damping ratio [-] of the damped-sine fit.
    """

    spectrum_peak_raw_hz: float
    spectrum_peak_interpolated_hz: float
    log_decrement_natural_frequency_hz: float
    log_decrement_damping_ratio: float
    fit_natural_frequency_hz: float
    fit_damping_ratio: float


def estimate_from_record(tip_deflection_m, sampling_hz: float) -> FumuEstimates:
    """Apply the spectral, log-decrement and damped-sine estimators to a record.

    Parameters
    ----------
    tip_deflection_m : array
        The record of the tip's deflection [m].
    sampling_hz : float
        Sampling rate [Hz].
    """
    x = np.asarray(tip_deflection_m, dtype=float)
    fit = laser.fit_damped_sines(x, sampling_hz, n_modes=1)
    log_decrement = laser.damping_from_log_decrement(x, sampling_hz)
    return FumuEstimates(
        spectrum_peak_raw_hz=laser.spectrum_peak_hz(x, sampling_hz, "none"),
        spectrum_peak_interpolated_hz=laser.spectrum_peak_hz(x, sampling_hz, "log-parabolic"),
        log_decrement_natural_frequency_hz=log_decrement.natural_frequency_hz,
        log_decrement_damping_ratio=log_decrement.damping_ratio,
        fit_natural_frequency_hz=float(fit.natural_frequency_hz[0]),
        fit_damping_ratio=float(fit.damping_ratio[0]),
    )
