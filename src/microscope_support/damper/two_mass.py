"""Two-mass tuned-mass-damper (TMD) theory of thesis chapter 5.

Everything here is the single-degree-of-freedom (SDOF) structure plus one absorber
("two-mass system") of sections 5.1-5.2 and Appendix A; the 12-DOF model lives elsewhere.

Notation (thesis section 5.1)
-----------------------------
Structure (primary, index 1): mass ``m1`` [kg], stiffness ``k1`` [N/m], damping ratio
``zeta1`` [-], natural angular frequency ``omega1 = sqrt(k1/m1)`` [rad/s],
``f1 = omega1/(2 pi)`` [Hz].
Absorber (TMD, index 2): ``m2 = mu*m1``, ``f2 = q*f1``, ``k2 = m2*(2 pi f2)**2``,
``c2 = 2*zeta2*m2*(2 pi f2)``; ``zeta2`` is the damping ratio of the absorber referred
to its *own* frequency (the convention of eq. 5.1.10 and Table 5.2).

Dimensionless two-mass system
-----------------------------
With time scaled by ``1/omega1`` and displacements by ``F/k1``, the characteristic
polynomial of ``M x'' + C x' + K x = 0`` divided by ``m1*m2*omega1**4`` is::

    P(s) = (s**2 + 2 zeta1 s + 1)(s**2 + a s + b) + mu (a s + b) s**2,
    a = 2 zeta2 q,  b = q**2,

i.e. ``s**4 + (a(1+mu) + 2 zeta1) s**3 + (1 + b(1+mu) + 2 zeta1 a) s**2
+ (a + 2 zeta1 b) s + b``. Its roots are the eigenvalues divided by ``omega1``.
The primary receptance for a harmonic force on ``m1`` at ``r = Omega/omega1`` is::

    X1 k1 / F = (b - r**2 + i a r) / P(i r).

Added damping (Appendix A, Figure 5.2)
--------------------------------------
Two definitions are implemented (see :func:`added_damping`):

``"eigenvalue"``
    smallest modal damping ratio ``-Re(lambda)/|lambda|`` over the four eigenvalues of
    the coupled system, minus ``zeta1``. The least-damped mode governs the decay of a
    free vibration and hence the settling time of eq. 1.4.1 (both modes lie near
    ``omega1``, so a smaller ratio also means a slower decay rate). A real (overdamped)
    eigenvalue has ratio 1, so it never sets the minimum while a complex mode exists.
    The alternative, the damping of the "structure" mode (larger primary participation),
    was rejected: near optimal tuning both modes participate about equally (they
    coalesce at the maximum-damping optimum), so the label is ill-defined exactly where
    the diagram matters, and the other mode would still govern the decay.
``"amplification"``
    ``zeta_eq = 1/(2 A)`` with ``A = max_r |X1 k1/F|`` the peak dynamic amplification
    (H-infinity norm) of the structure, minus ``zeta1``: the damping of an SDOF whose
    resonance peak ``1/(2 zeta)`` equals ``A``.

The two differ substantially and are maximised by different tunings. For ``mu = 0.1``,
``zeta1 = 0``: at the H-infinity optimum (q = 0.909, zeta2 = 0.185) they give 9.6 %
(eigenvalue) and 10.9 % (amplification); at the maximum-damping optimum (q = 0.909,
zeta2 = 0.302) 15.8 % and 7.8 %; on the thesis's line zeta2 = 0.29 at q = 0.89, 12.4 %
and 8.1 %. The thesis's reading of Figure 5.2 (8 % at q = 0.89) matches the
amplification definition.

Whether a damper adds at least a given damping over a range of structure frequencies (the
claim of section 5.2 read off Figure 5.2) is :func:`added_damping_over_range`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pandas as pd
from scipy import optimize

__all__ = [
    "ADDED_DAMPING_DEFINITIONS",
    "SdofSystem",
    "TmdOptimum",
    "TmdParameters",
    "rayleigh_effective_mass",
    "equivalent_stiffness",
    "natural_angular_frequency_rad_s",
    "natural_frequency_hz",
    "equivalent_sdof",
    "den_hartog_optimum",
    "abubakar_farid_optimum",
    "optimum_damping_ratio_candidates",
    "tmd_parameters",
    "characteristic_polynomial",
    "eigenvalues",
    "modal_damping_ratios",
    "minimum_modal_damping_ratio",
    "receptance",
    "peak_amplification",
    "added_damping",
    "h_infinity_optimum",
    "maximum_damping_optimum",
    "best_frequency_ratio",
    "added_damping_table",
    "added_damping_over_range",
]

AddedDampingDefinition = Literal["eigenvalue", "amplification"]
ADDED_DAMPING_DEFINITIONS: tuple[str, ...] = ("eigenvalue", "amplification")


# --------------------------------------------------------------------------- validation
def _checked(
    name: str,
    value,
    *,
    lower: float = -np.inf,
    upper: float = np.inf,
    lower_inclusive: bool = True,
    upper_inclusive: bool = True,
) -> np.ndarray:
    """Return ``value`` as a float array after checking it is finite and in range.

    Raises
    ------
    ValueError
        Naming ``name``, the offending value and the allowed range.
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a real number or array of numbers, got {value!r}") from error
    left = "[" if lower_inclusive else "("
    right = "]" if upper_inclusive else ")"
    allowed = f"{left}{lower:g}, {upper:g}{right}"
    bad = ~np.isfinite(array)
    bad |= (array < lower) if lower_inclusive else (array <= lower)
    bad |= (array > upper) if upper_inclusive else (array >= upper)
    if np.any(bad):
        offending = array[bad] if array.ndim else array
        first = float(np.ravel(offending)[0])
        raise ValueError(f"{name} = {first!r} is outside the allowed range {allowed} (finite values only)")
    return array


def _mass_ratio(mu) -> np.ndarray:
    return _checked("mu (mass ratio m2/m1)", mu, lower=0.0, upper=1.0, lower_inclusive=False)


def _structure_damping(zeta1) -> np.ndarray:
    return _checked("zeta1 (structure damping ratio)", zeta1, lower=0.0, upper=1.0, upper_inclusive=False)


def _absorber_damping(zeta2) -> np.ndarray:
    return _checked("zeta2 (absorber damping ratio)", zeta2, lower=0.0)


def _frequency_ratio(q) -> np.ndarray:
    return _checked("q (frequency ratio f2/f1)", q, lower=0.0, lower_inclusive=False)


# --------------------------------------------------------------- equivalent SDOF, 5.1.1
@dataclass(frozen=True)
class SdofSystem:
    """Equivalent single-degree-of-freedom structure (thesis Table 5.1).

    Attributes
    ----------
    mass_kg : float
        Effective (Rayleigh) mass ``m1`` at the reference point, eq. 5.1.5-5.1.6.
    stiffness_n_per_m : float
        Equivalent stiffness ``k1``, eq. 5.1.7.
    natural_frequency_hz : float
        ``sqrt(k1/m1)/(2 pi)``; eq. 5.1.8 writes this as "omega_1 = 2.89 Hz".
    damping_ratio : float
        Structural damping ratio ``zeta1`` [-].
    """

    mass_kg: float
    stiffness_n_per_m: float
    natural_frequency_hz: float
    damping_ratio: float

    @property
    def natural_angular_frequency_rad_s(self) -> float:
        """``sqrt(k1/m1)`` in rad/s."""
        return 2.0 * np.pi * self.natural_frequency_hz


def rayleigh_effective_mass(masses_kg, deflections_m, reference_deflection_m) -> float:
    """Effective mass of lumped bodies at a reference point (eq. 5.1.5 summed, eq. 5.1.6).

    ``m_eff = sum_j m_j (y_j / y_L)**2``: Rayleigh's equality of maximum kinetic and
    potential energy for a mode shape approximated by the static deflection ``y_j``.

    Parameters
    ----------
    masses_kg : array_like
        Mass of each body [kg], all > 0.
    deflections_m : array_like
        Deflection of each body's centre of mass [m] (same shape as ``masses_kg``).
        Any common unit works, since only ratios enter.
    reference_deflection_m : float
        Deflection ``y_L`` at the point where the TMD is attached [m], nonzero.

    Returns
    -------
    float
        Effective mass [kg].
    """
    masses = _checked("masses_kg", masses_kg, lower=0.0, lower_inclusive=False)
    deflections = _checked("deflections_m", deflections_m)
    reference = _checked("reference_deflection_m", reference_deflection_m)
    if masses.shape != deflections.shape or masses.ndim != 1:
        raise ValueError(
            f"masses_kg and deflections_m must be 1-D of equal length, got shapes {masses.shape} and {deflections.shape}"
        )
    if reference.ndim != 0 or reference == 0.0:
        raise ValueError(f"reference_deflection_m = {reference!r} must be a single nonzero number")
    return float(np.sum(masses * (deflections / reference) ** 2))


def equivalent_stiffness(force_n, deflection_m) -> float:
    """Equivalent static stiffness ``k = |F| / |delta|`` [N/m] (eq. 5.1.7).

    Parameters
    ----------
    force_n : float
        Static force [N], nonzero (its sign is irrelevant, e.g. ``Fz = -10 N``).
    deflection_m : float
        Deflection in the direction of the force at the reference point [m], nonzero.
    """
    force = _checked("force_n", force_n)
    deflection = _checked("deflection_m", deflection_m)
    if force.ndim or deflection.ndim or force == 0.0 or deflection == 0.0:
        raise ValueError(f"force_n = {force!r} and deflection_m = {deflection!r} must be single nonzero numbers")
    return float(abs(force) / abs(deflection))


def natural_angular_frequency_rad_s(stiffness_n_per_m, mass_kg) -> float:
    """Undamped natural angular frequency ``sqrt(k/m)`` [rad/s].

    Parameters
    ----------
    stiffness_n_per_m : float
        Stiffness k [N/m], > 0.
    mass_kg : float
        Mass m [kg], > 0.
    """
    k = _checked("stiffness_n_per_m", stiffness_n_per_m, lower=0.0, lower_inclusive=False)
    m = _checked("mass_kg", mass_kg, lower=0.0, lower_inclusive=False)
    return float(np.sqrt(k / m))


def natural_frequency_hz(stiffness_n_per_m, mass_kg) -> float:
    """Undamped natural frequency ``sqrt(k/m)/(2 pi)`` [Hz].

    Eq. 5.1.8 prints ``omega_1 = sqrt(k_eq/m_eff) = 2.89 Hz``: ``sqrt(10639/32.2)`` is
    18.18 rad/s, which is 2.89 Hz only after division by ``2 pi``. So the thesis's
    "omega_1" is the frequency in Hz, ``f1``, and this function is the one that
    reproduces Table 5.1.

    Parameters
    ----------
    stiffness_n_per_m, mass_kg : float
        As for :func:`natural_angular_frequency_rad_s`.
    """
    return natural_angular_frequency_rad_s(stiffness_n_per_m, mass_kg) / (2.0 * np.pi)


def equivalent_sdof(
    masses_kg,
    deflections_m,
    reference_deflection_m,
    force_n,
    damping_ratio,
) -> SdofSystem:
    """Equivalent SDOF structure of section 5.1.1 (Table 5.1).

    Parameters
    ----------
    masses_kg, deflections_m, reference_deflection_m
        See :func:`rayleigh_effective_mass`.
    force_n : float
        Static force that produced the deflections [N] (eq. 5.1.7).
    damping_ratio : float
        Structural damping ratio ``zeta1`` in [0, 1).
    """
    mass = rayleigh_effective_mass(masses_kg, deflections_m, reference_deflection_m)
    stiffness = equivalent_stiffness(force_n, reference_deflection_m)
    zeta1 = float(_structure_damping(damping_ratio))
    return SdofSystem(mass, stiffness, natural_frequency_hz(stiffness, mass), zeta1)


# ------------------------------------------------------------ optimum formulas, 5.1.2
@dataclass(frozen=True)
class TmdOptimum:
    """Tuning of a TMD.

    Attributes
    ----------
    frequency_ratio : float
        ``q = f2/f1`` [-].
    damping_ratio : float
        ``zeta2`` of the absorber, referred to its own frequency [-].
    objective : float or None
        Value of the criterion at the optimum when found numerically: the peak
        amplification ``max |X1 k1/F|`` for :func:`h_infinity_optimum`, the smallest modal
        damping ratio for :func:`maximum_damping_optimum`; ``None`` for closed forms.
    """

    frequency_ratio: float
    damping_ratio: float
    objective: float | None = None


def den_hartog_optimum(mu) -> TmdOptimum:
    """Den Hartog's optimum for an undamped structure (eq. 5.1.9 and 5.1.10).

    ``q = 1/(1+mu)`` (equal fixed points) and ``zeta2 = sqrt(3 mu / (8 (1+mu)))``
    (Brock's average of the damping ratios that put a horizontal tangent at either fixed
    point). The damping is an approximation of the exact H-infinity optimum; see
    :func:`h_infinity_optimum`.

    Parameters
    ----------
    mu : float
        Mass ratio ``m2/m1`` in (0, 1].
    """
    mu = float(_mass_ratio(mu))
    return TmdOptimum(1.0 / (1.0 + mu), float(np.sqrt(3.0 * mu / (8.0 * (1.0 + mu)))))


def abubakar_farid_optimum(
    mu,
    zeta1,
    damping_formula: Literal["table", "as_printed"] = "table",
) -> TmdOptimum:
    """Optimum for a damped structure after Abubakar & Farid (thesis ref. [17]).

    Frequency ratio, eq. 5.1.11::

        q = (1/(1+mu)) * (1 - 1.5906 zeta1 sqrt(mu/(1+mu)))

    Damping ratio, two readings:

    ``"table"`` (default)
        ``zeta2 = sqrt(3 mu/(8(1+mu))) + 0.1616 zeta1/(1+mu)``: the correction term
        *outside* the square root. This reproduces all three ``zeta_2opt`` of Table 5.2
        (0.188, 0.138, 0.065 with ``zeta1 = 0.026``) to the printed three decimals.
    ``"as_printed"``
        ``zeta2 = sqrt(3 mu/(8(1+mu)) + 0.1616 zeta1/(1+mu))``, eq. 5.1.12 exactly as the
        thesis prints it; it gives 0.195, 0.148, 0.089 instead, i.e. it is not what
        produced Table 5.2.

    Parameters
    ----------
    mu : float
        Mass ratio in (0, 1].
    zeta1 : float
        Structural damping ratio in [0, 1).
    damping_formula : {"table", "as_printed"}
        Which reading of eq. 5.1.12 to use.
    """
    mu = float(_mass_ratio(mu))
    zeta1 = float(_structure_damping(zeta1))
    q = (1.0 / (1.0 + mu)) * (1.0 - 1.5906 * zeta1 * np.sqrt(mu / (1.0 + mu)))
    if damping_formula == "table":
        zeta2 = np.sqrt(3.0 * mu / (8.0 * (1.0 + mu))) + 0.1616 * zeta1 / (1.0 + mu)
    elif damping_formula == "as_printed":
        zeta2 = np.sqrt(3.0 * mu / (8.0 * (1.0 + mu)) + 0.1616 * zeta1 / (1.0 + mu))
    else:
        raise ValueError(f"damping_formula = {damping_formula!r} must be 'table' or 'as_printed'")
    return TmdOptimum(float(q), float(zeta2))


def optimum_damping_ratio_candidates(mu, zeta1) -> dict[str, float]:
    """Candidate formulas for Table 5.2's ``zeta_2opt`` (the erratum investigation).

    Parameters
    ----------
    mu : float
        Mass ratio m2/m1 [-].
    zeta1 : float
        Damping ratio of the structure [-].

    Returns
    -------
    dict
        ``"den_hartog"`` eq. 5.1.10; ``"den_hartog_primary_frequency"``
        ``sqrt(3 mu/(8 (1+mu)**3))`` (Den Hartog's ``c/(2 m2 omega1)``, damping referred to
        the structure frequency); ``"eq_5_1_12_as_printed"``; ``"abubakar_farid_additive"``
        (correction term outside the root); ``"h_infinity_numerical"`` (exact optimum of
        :func:`h_infinity_optimum`); ``"maximum_damping_numerical"``
        (:func:`maximum_damping_optimum`).
    """
    mu_value = float(_mass_ratio(mu))
    zeta1_value = float(_structure_damping(zeta1))
    return {
        "den_hartog": den_hartog_optimum(mu_value).damping_ratio,
        "den_hartog_primary_frequency": float(np.sqrt(3.0 * mu_value / (8.0 * (1.0 + mu_value) ** 3))),
        "eq_5_1_12_as_printed": abubakar_farid_optimum(mu_value, zeta1_value, "as_printed").damping_ratio,
        "abubakar_farid_additive": abubakar_farid_optimum(mu_value, zeta1_value, "table").damping_ratio,
        "h_infinity_numerical": h_infinity_optimum(mu_value, zeta1_value).damping_ratio,
        "maximum_damping_numerical": maximum_damping_optimum(mu_value, zeta1_value).damping_ratio,
    }


@dataclass(frozen=True)
class TmdParameters:
    """Physical TMD parameters (rows of Tables 5.2 and 5.3).

    Attributes
    ----------
    mass_kg : float
        ``m2 = mu m1``.
    stiffness_n_per_m : float
        ``k2 = m2 (2 pi f2)**2``.
    frequency_hz : float
        ``f2 = q f1`` (printed as "omega_2 [Hz]" in the thesis).
    damping_ratio : float
        ``zeta2``.
    damping_n_s_per_m : float
        Viscous coefficient ``c2 = 2 zeta2 m2 (2 pi f2)``.
    """

    mass_kg: float
    stiffness_n_per_m: float
    frequency_hz: float
    damping_ratio: float
    damping_n_s_per_m: float


def tmd_parameters(structure_mass_kg, structure_frequency_hz, mu, q, zeta2) -> TmdParameters:
    """Physical absorber parameters from the dimensionless tuning (section 5.1.2).

    Parameters
    ----------
    structure_mass_kg : float
        ``m1`` [kg] > 0.
    structure_frequency_hz : float
        ``f1`` [Hz] > 0.
    mu, q, zeta2 : float
        Mass ratio in (0, 1], frequency ratio > 0, absorber damping ratio >= 0.
    """
    m1 = float(_checked("structure_mass_kg", structure_mass_kg, lower=0.0, lower_inclusive=False))
    f1 = float(_checked("structure_frequency_hz", structure_frequency_hz, lower=0.0, lower_inclusive=False))
    mu = float(_mass_ratio(mu))
    q = float(_frequency_ratio(q))
    zeta2 = float(_absorber_damping(zeta2))
    m2 = mu * m1
    f2 = q * f1
    omega2 = 2.0 * np.pi * f2
    return TmdParameters(m2, m2 * omega2**2, f2, zeta2, 2.0 * zeta2 * m2 * omega2)


# ------------------------------------------------------------- two-mass system dynamics
def _parameters(q, zeta2, mu, zeta1):
    q = _frequency_ratio(q)
    zeta2 = _absorber_damping(zeta2)
    mu = _mass_ratio(mu)
    zeta1 = _structure_damping(zeta1)
    return np.broadcast_arrays(q, zeta2, mu, zeta1)


def characteristic_polynomial(q, zeta2, mu, zeta1) -> np.ndarray:
    """Coefficients of the dimensionless characteristic polynomial ``P(s)``.

    Parameters
    ----------
    q, zeta2, mu, zeta1 : array_like
        Frequency ratio (> 0), absorber damping ratio (>= 0), mass ratio (0, 1],
        structure damping ratio [0, 1); broadcast together.

    Returns
    -------
    numpy.ndarray
        Shape ``broadcast_shape + (5,)``, coefficients in *descending* powers
        ``[1, c3, c2, c1, c0]`` of ``s = lambda/omega1`` (module docstring).
    """
    q, zeta2, mu, zeta1 = _parameters(q, zeta2, mu, zeta1)
    a = 2.0 * zeta2 * q
    b = q**2
    return np.stack(
        [
            np.ones_like(q),
            a * (1.0 + mu) + 2.0 * zeta1,
            1.0 + b * (1.0 + mu) + 2.0 * zeta1 * a,
            a + 2.0 * zeta1 * b,
            b,
        ],
        axis=-1,
    )


def _companion_roots(descending: np.ndarray) -> np.ndarray:
    """Roots of monic-normalised stacked polynomials via companion-matrix eigenvalues."""
    coefficients = descending[..., 1:] / descending[..., :1]
    degree = coefficients.shape[-1]
    companion = np.zeros(coefficients.shape[:-1] + (degree, degree))
    companion[..., 0, :] = -coefficients
    companion[..., np.arange(1, degree), np.arange(degree - 1)] = 1.0
    return np.linalg.eigvals(companion)


def eigenvalues(q, zeta2, mu, zeta1) -> np.ndarray:
    """Eigenvalues of the two-mass system divided by ``omega1``.

    Parameters
    ----------
    q : float or array
        Frequency ratio f2/f1 [-].
    zeta2 : float or array
        Damping ratio of the absorber [-].
    mu : float or array
        Mass ratio m2/m1 [-].
    zeta1 : float or array
        Damping ratio of the structure [-].

    Returns
    -------
    numpy.ndarray
        Complex, shape ``broadcast_shape + (4,)``, in no particular order.
    """
    return _companion_roots(characteristic_polynomial(q, zeta2, mu, zeta1))


def modal_damping_ratios(q, zeta2, mu, zeta1) -> np.ndarray:
    """``-Re(lambda)/|lambda|`` of each of the four eigenvalues (shape ``... + (4,)``).

    Complex-conjugate pairs give the same ratio twice; real (overdamped) roots give 1.

    Parameters
    ----------
    q, zeta2, mu, zeta1 : float or array
        Frequency ratio f2/f1, absorber damping ratio, mass ratio m2/m1 and structure damping
        ratio [-] (broadcast together).
    """
    roots = eigenvalues(q, zeta2, mu, zeta1)
    return -roots.real / np.abs(roots)


def minimum_modal_damping_ratio(q, zeta2, mu, zeta1) -> np.ndarray:
    """Damping ratio of the least-damped mode of the two-mass system.

    Parameters
    ----------
    q, zeta2, mu, zeta1 : float or array
        Frequency ratio f2/f1, absorber damping ratio, mass ratio m2/m1 and structure damping
        ratio [-] (broadcast together).
    """
    return np.min(modal_damping_ratios(q, zeta2, mu, zeta1), axis=-1)


def receptance(r, q, zeta2, mu, zeta1) -> np.ndarray:
    """Complex primary amplification ``X1 k1 / F`` at frequency ratio ``r = Omega/omega1``.

    Parameters
    ----------
    r : array_like
        Forcing frequency over ``omega1`` (>= 0), broadcast with the other arguments.
    q, zeta2, mu, zeta1 : float or array
        Frequency ratio f2/f1, absorber damping ratio, mass ratio m2/m1 and structure damping
        ratio [-] (broadcast together).
    """
    r = _checked("r (forcing frequency ratio)", r, lower=0.0)
    q, zeta2, mu, zeta1 = _parameters(q, zeta2, mu, zeta1)
    s = 1j * r
    a = 2.0 * zeta2 * q
    b = q**2
    polynomial = (s**2 + 2.0 * zeta1 * s + 1.0) * (s**2 + a * s + b) + mu * (a * s + b) * s**2
    return (b + a * s + s**2) / polynomial


def _polymul(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Product of stacked polynomials in ascending-power coefficient arrays."""
    shape = np.broadcast_shapes(first.shape[:-1], second.shape[:-1])
    out = np.zeros(shape + (first.shape[-1] + second.shape[-1] - 1,))
    for i in range(first.shape[-1]):
        out[..., i : i + second.shape[-1]] += first[..., i : i + 1] * second
    return out


def _polyadd(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Sum of stacked polynomials in ascending-power coefficient arrays."""
    length = max(first.shape[-1], second.shape[-1])
    pad = lambda p: np.concatenate([p, np.zeros(p.shape[:-1] + (length - p.shape[-1],))], axis=-1)  # noqa: E731
    return pad(first) + pad(second)


def _polyval_ascending(coefficients: np.ndarray, x: np.ndarray) -> np.ndarray:
    result = np.zeros(np.broadcast_shapes(coefficients.shape[:-1], x.shape), dtype=np.result_type(coefficients, x))
    for index in range(coefficients.shape[-1] - 1, -1, -1):
        result = result * x + coefficients[..., index]
    return result


def peak_amplification(q, zeta2, mu, zeta1) -> np.ndarray:
    """H-infinity norm ``max_r |X1 k1 / F|`` of the structure's receptance.

    Exact (no frequency grid): with ``x = r**2``, ``|X1 k1/F|**2 = N(x)/D(x)`` where
    ``N = (b - x)**2 + a**2 x`` and ``D = (x**2 - c2 x + c0)**2 + x (c1 - c3 x)**2``.
    All stationary points are roots of the quintic ``N' D - N D'``; ``N/D`` is evaluated
    at ``x = 0`` and at the real part of every root with positive real part. Any such
    evaluation is a value of the response, and the true maximiser is among them, so the
    maximum of the evaluations is the peak. Fully vectorised.

    Parameters
    ----------
    q, zeta2, mu, zeta1 : float or array
        Frequency ratio f2/f1, absorber damping ratio, mass ratio m2/m1 and structure damping
        ratio [-] (broadcast together).

    Returns
    -------
    numpy.ndarray
        Peak amplification (``inf`` for an undamped resonance).
    """
    coefficients = characteristic_polynomial(q, zeta2, mu, zeta1)
    _, c3, c2, c1, c0 = np.moveaxis(coefficients, -1, 0)
    q, zeta2, mu, zeta1 = _parameters(q, zeta2, mu, zeta1)
    a = 2.0 * zeta2 * q
    b = q**2
    one = np.ones_like(b)
    numerator = np.stack([b**2, a**2 - 2.0 * b, one], axis=-1)  # ascending powers of x
    real_part = np.stack([c0, -c2, one], axis=-1)
    imaginary_factor = np.stack([c1, -c3], axis=-1)
    x_polynomial = np.stack([np.zeros_like(b), one], axis=-1)
    denominator = _polyadd(
        _polymul(real_part, real_part), _polymul(x_polynomial, _polymul(imaginary_factor, imaginary_factor))
    )
    d_numerator = numerator[..., 1:] * np.arange(1, numerator.shape[-1])
    d_denominator = denominator[..., 1:] * np.arange(1, denominator.shape[-1])
    stationary = _polyadd(_polymul(d_numerator, denominator), -_polymul(numerator, d_denominator))  # degree 5
    roots = _companion_roots(stationary[..., ::-1]).real
    candidates = np.concatenate([np.zeros(roots.shape[:-1] + (1,)), np.where(roots > 0.0, roots, 0.0)], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        squared = _polyval_ascending(numerator[..., None, :], candidates) / _polyval_ascending(
            denominator[..., None, :], candidates
        )
    squared = np.where(np.isnan(squared), np.inf, squared)
    return np.sqrt(np.max(squared, axis=-1))


def added_damping(
    q,
    zeta2,
    mu,
    zeta1,
    definition: AddedDampingDefinition = "eigenvalue",
) -> np.ndarray:
    """Damping added to the structure by the TMD (the quantity of Appendix A / Fig. 5.2).

    Parameters
    ----------
    q : array_like
        Frequency ratio ``f2/f1`` > 0.
    zeta2 : array_like
        Absorber damping ratio >= 0.
    mu : array_like
        Mass ratio in (0, 1].
    zeta1 : array_like
        Structural damping ratio in [0, 1).
    definition : {"eigenvalue", "amplification"}
        ``"eigenvalue"``: ``min -Re(lambda)/|lambda| - zeta1`` over the coupled system's
        eigenvalues (least-damped mode, which governs settling).
        ``"amplification"``: ``1/(2 max_r |X1 k1/F|) - zeta1`` (the SDOF with the same
        resonance peak ``1/(2 zeta_eq)``). Note that for the bare structure
        ``1/(2 peak) = zeta1 sqrt(1 - zeta1**2)``, so with ``zeta1 = 0.026`` a detuned
        absorber gives an "added damping" of about ``-9e-6`` by this definition.

    Returns
    -------
    numpy.ndarray
        Added damping ratio [-], broadcast shape of the inputs.
    """
    if definition == "eigenvalue":
        total = minimum_modal_damping_ratio(q, zeta2, mu, zeta1)
    elif definition == "amplification":
        total = 0.5 / peak_amplification(q, zeta2, mu, zeta1)
    else:
        raise ValueError(f"definition = {definition!r} must be one of {ADDED_DAMPING_DEFINITIONS}")
    return total - np.broadcast_to(_structure_damping(zeta1), np.shape(total))


# ----------------------------------------------------------------- numerical optima
def h_infinity_optimum(mu, zeta1, start: TmdOptimum | None = None) -> TmdOptimum:
    """Numerical H-infinity optimum: minimise ``max_r |X1 k1/F|`` over ``(q, zeta2)``.

    The peak is computed exactly by :func:`peak_amplification`; the outer minimisation is
    Nelder-Mead from Abubakar & Farid's tuning (Den Hartog's for ``zeta1 = 0``), with
    tolerances 1e-10 on ``(q, zeta2)`` and 1e-10 relative on the peak, at most 3000
    evaluations (tighter tolerances cannot be met in double precision for small ``mu``;
    the result is then still converged to better than 1e-7). The optimum is non-smooth
    (two equal peaks), which Nelder-Mead handles.

    For ``zeta1 = 0`` the result is the exact solution of Nishihara & Asami (2002):
    ``q`` agrees with Den Hartog's ``1/(1+mu)`` to about 3e-5 and ``zeta2`` is
    slightly above eq. 5.1.10 (0.1855 vs 0.1846 for ``mu = 0.1``); the peak is just above
    Den Hartog's fixed-point height ``sqrt(1 + 2/mu)``.

    Parameters
    ----------
    mu, zeta1 : float
        As for :func:`abubakar_farid_optimum`.
    start : TmdOptimum, optional
        Starting tuning; default :func:`abubakar_farid_optimum`.
    """
    mu_value = float(_mass_ratio(mu))
    zeta1_value = float(_structure_damping(zeta1))
    if start is None:
        start = abubakar_farid_optimum(mu_value, zeta1_value)

    def objective(x: np.ndarray) -> float:
        q, zeta2 = x
        if q <= 0.0 or zeta2 < 0.0:
            return np.inf
        return float(peak_amplification(q, zeta2, mu_value, zeta1_value))

    x0 = np.array([start.frequency_ratio, start.damping_ratio])
    result = optimize.minimize(
        objective,
        x0=x0,
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-10 * objective(x0), "maxfev": 3000},
    )
    q, zeta2 = result.x
    return TmdOptimum(float(q), float(zeta2), float(result.fun))


def _double_root_residual(x: np.ndarray, mu: float, zeta1: float) -> list[float]:
    """Coefficients of ``P(s) - (s**2 + 2 z w s + w**2)**2`` for ``x = (q, zeta2, z, w)``."""
    q, zeta2, z, w = x
    a = 2.0 * zeta2 * q
    b = q**2
    return [
        a * (1.0 + mu) + 2.0 * zeta1 - 4.0 * z * w,
        1.0 + b * (1.0 + mu) + 2.0 * zeta1 * a - (2.0 + 4.0 * z**2) * w**2,
        a + 2.0 * zeta1 * b - 4.0 * z * w**3,
        b - w**4,
    ]


def maximum_damping_optimum(mu, zeta1) -> TmdOptimum:
    """ "Maximum added damping" optimum: maximise the least modal damping ratio.

    Maximises ``min(-Re(lambda)/|lambda|)`` over ``(q, zeta2)`` in three steps:

    1. a 131 x 121 grid over ``q`` in [0.2, 1.5] and ``zeta2`` in [0, 1.2];
    2. Nelder-Mead from the best grid point (tolerances 1e-10, at most 2000 evaluations);
    3. the coalescence point where the two complex eigenvalue pairs coincide,
       ``P(s) = (s**2 + 2 z w s + w**2)**2`` (both modes then have damping ``z``; moving
       away splits them so that one loses damping), solved for ``(q, zeta2, z, w)`` with
       ``scipy.optimize.fsolve`` (xtol 1e-13) from the Nelder-Mead point and from the
       ``zeta1 = 0`` closed form ``q = 1/(1+mu)``, ``zeta2 = sqrt(mu/(1+mu))``,
       ``z = sqrt(mu)/2``.

    The best admissible candidate is returned. Usually (e.g. ``mu = 0.1``, ``zeta1``
    up to 0.1) the optimum is the coalescence point, which step 3 finds to machine
    precision; Nelder-Mead alone converges poorly there because the criterion has a
    square-root cusp. For ``zeta1 = 0`` it is exactly the closed form above with modal
    damping ``sqrt(mu)/2``.

    Parameters
    ----------
    mu : float
        Mass ratio in (0, 1].
    zeta1 : float
        Structural damping ratio in [0, 1).

    Returns
    -------
    TmdOptimum
        ``objective`` is the least modal damping ratio (total, not minus ``zeta1``).
    """
    mu_value = float(_mass_ratio(mu))
    zeta1_value = float(_structure_damping(zeta1))

    def criterion(q, zeta2) -> np.ndarray:
        return minimum_modal_damping_ratio(q, zeta2, mu_value, zeta1_value)

    q_grid, zeta2_grid = np.meshgrid(np.linspace(0.2, 1.5, 131), np.linspace(0.0, 1.2, 121), indexing="ij")
    values = criterion(q_grid, zeta2_grid)
    best = np.unravel_index(int(np.argmax(values)), values.shape)
    x0 = np.array([q_grid[best], zeta2_grid[best]])

    def negative(x: np.ndarray) -> float:
        return np.inf if x[0] <= 0.0 or x[1] < 0.0 else -float(criterion(x[0], x[1]))

    searched = optimize.minimize(
        negative, x0=x0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-10, "maxfev": 2000}
    )
    candidates = [(float(-searched.fun), float(searched.x[0]), float(searched.x[1]))]
    closed_form = [
        1.0 / (1.0 + mu_value),
        np.sqrt(mu_value / (1.0 + mu_value)),
        np.sqrt(mu_value) / 2.0,
        1.0 / np.sqrt(1.0 + mu_value),
    ]
    from_search = [searched.x[0], searched.x[1], -searched.fun, np.sqrt(searched.x[0])]
    for guess in (closed_form, from_search):
        solution, _, status, _ = optimize.fsolve(
            _double_root_residual, guess, args=(mu_value, zeta1_value), xtol=1e-13, full_output=True
        )
        q, zeta2, _, w = solution
        residual = np.max(np.abs(_double_root_residual(solution, mu_value, zeta1_value)))
        if status == 1 and residual < 1e-10 and q > 0.0 and zeta2 >= 0.0 and w > 0.0:
            candidates.append((float(criterion(q, zeta2)), float(q), float(zeta2)))
    objective, q, zeta2 = max(candidates)
    return TmdOptimum(q, zeta2, objective)


def best_frequency_ratio(
    zeta2,
    mu,
    zeta1,
    definition: AddedDampingDefinition = "eigenvalue",
    bounds: tuple[float, float] = (0.5, 1.5),
) -> tuple[float, float]:
    """Frequency ratio that maximises the added damping for a fixed absorber damping.

    A grid of 2001 points over ``bounds`` locates the maximum, which is then refined
    with bounded ``scipy.optimize.minimize_scalar`` (xatol 1e-10) on the neighbouring
    grid interval.

    Parameters
    ----------
    zeta2 : float
        Damping ratio of the absorber [-].
    mu : float
        Mass ratio m2/m1 [-].
    zeta1 : float
        Damping ratio of the structure [-].
    definition : {"eigenvalue", "amplification"}
        The added-damping definition (:func:`added_damping`).
    bounds : (float, float)
        Range of frequency ratios q = f2/f1 searched.

    Returns
    -------
    tuple of float
        ``(q_best, added_damping_at_q_best)``.
    """
    lower, upper = (float(_frequency_ratio(bound)) for bound in bounds)
    if not lower < upper:
        raise ValueError(f"bounds = {bounds!r} must satisfy 0 < lower < upper")
    grid = np.linspace(lower, upper, 2001)
    values = added_damping(grid, zeta2, mu, zeta1, definition)
    index = int(np.argmax(values))
    low, high = grid[max(index - 1, 0)], grid[min(index + 1, grid.size - 1)]
    result = optimize.minimize_scalar(
        lambda q: -float(added_damping(q, zeta2, mu, zeta1, definition)),
        bounds=(low, high),
        method="bounded",
        options={"xatol": 1e-10},
    )
    return float(result.x), float(-result.fun)


# --------------------------------------------------------------------- line diagram
def added_damping_table(
    mu: float = 0.10,
    zeta1_values=(0.0, 0.026),
    zeta2_values=(0.05, 0.10, 0.15, 0.20, 0.25, 0.29, 0.35),
    q_values=None,
    definitions=ADDED_DAMPING_DEFINITIONS,
) -> pd.DataFrame:
    """Tidy table of added damping for a line diagram (Appendix A, Figure 5.2).

    One row per ``(definition, zeta1, zeta2, q)``.

    Parameters
    ----------
    mu : float
        Mass ratio, default 0.10 as in Appendix A.
    zeta1_values : sequence of float
        Structural damping ratios; Appendix A uses 0, the model has 0.026.
    zeta2_values : sequence of float
        Absorber damping ratios (one line each).
    q_values : array_like, optional
        Frequency ratios; default 141 points from 0.6 to 1.3.
    definitions : sequence of str
        Subset of ``("eigenvalue", "amplification")``.

    Returns
    -------
    pandas.DataFrame
        Columns ``definition, mu, zeta1, zeta2, q, added_damping``.
    """
    if q_values is None:
        q_values = np.linspace(0.6, 1.3, 141)
    q_values = _frequency_ratio(q_values)
    zeta2_array = _absorber_damping(zeta2_values)
    frames = []
    for definition in definitions:
        for zeta1 in zeta1_values:
            grid = added_damping(q_values[None, :], zeta2_array[:, None], mu, zeta1, definition)
            zeta2_grid, q_grid = np.meshgrid(zeta2_array, q_values, indexing="ij")
            frames.append(
                pd.DataFrame(
                    {
                        "definition": definition,
                        "mu": float(mu),
                        "zeta1": float(zeta1),
                        "zeta2": zeta2_grid.ravel(),
                        "q": q_grid.ravel(),
                        "added_damping": grid.ravel(),
                    }
                )
            )
    return pd.concat(frames, ignore_index=True)


def added_damping_over_range(
    f2_hz: float,
    zeta2: float,
    f1_range_hz,
    mu: float = 0.10,
    zeta1_values=(0.0,),
    definitions=ADDED_DAMPING_DEFINITIONS,
    threshold: float = 0.06,
    points: int = 2001,
) -> pd.DataFrame:
    """Check a claim like section 5.2's "at least 6 % added damping over 2.67-3.69 Hz".

    The added damping (:func:`added_damping`) of an absorber tuned to ``f2_hz`` with
    damping ratio ``zeta2`` (a line of constant zeta2 in the diagram) for structure
    frequencies f1 in ``f1_range_hz`` (q = f2/f1), sampled at ``points`` frequencies.

    Parameters
    ----------
    f2_hz : float
        Tuning frequency of the absorber [Hz].
    zeta2 : float
        Damping ratio of the absorber [-].
    f1_range_hz : (float, float)
        Range of structure frequencies f1 [Hz].
    mu : float
        Mass ratio m2/m1 [-] (default 0.10).
    zeta1_values : sequence of float
        Structure damping ratios [-], one row each.
    definitions : sequence of str
        Added-damping definitions (:data:`ADDED_DAMPING_DEFINITIONS`), one row each.
    threshold : float
        Added damping the claim asks for [-] (default 0.06).
    points : int
        Structure frequencies sampled over the range.

    Returns
    -------
    pandas.DataFrame
        One row per (definition, zeta1): q range (``q_min``, ``q_max``), the minimum added
        damping over the range (``min_added_damping``) and the f1 [Hz] where it occurs
        (``f1_at_min_hz``), whether it is >= ``threshold`` (``holds``), and the f1 interval
        [Hz] around the best q over which it is >= ``threshold`` (``f1_covered_low_hz``,
        ``f1_covered_high_hz``; NaN if it is nowhere).
    """
    try:
        f_lo, f_hi = sorted(float(f) for f in f1_range_hz)
    except (TypeError, ValueError):
        raise ValueError(f"f1_range_hz = {f1_range_hz!r} must be two frequencies > 0 Hz") from None
    if not (0 < f_lo < f_hi and math.isfinite(f_hi)):
        raise ValueError(f"f1_range_hz = {f1_range_hz!r} must be two finite frequencies > 0 Hz")
    f1 = np.linspace(f_lo, f_hi, points)
    wide = np.linspace(0.5 * f_lo, 2.0 * f_hi, 8 * points)
    rows = []
    for definition in definitions:
        for zeta1 in zeta1_values:
            added = added_damping(f2_hz / f1, zeta2, mu, zeta1, definition)
            added_wide = added_damping(f2_hz / wide, zeta2, mu, zeta1, definition)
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
            rows.append(
                {
                    "definition": definition,
                    "zeta1": float(zeta1),
                    "q_min": f2_hz / f_hi,
                    "q_max": f2_hz / f_lo,
                    "min_added_damping": float(added[i]),
                    "f1_at_min_hz": float(f1[i]),
                    "holds": bool(added[i] >= threshold),
                    "f1_covered_low_hz": covered[0],
                    "f1_covered_high_hz": covered[1],
                }
            )
    return pd.DataFrame(rows)
