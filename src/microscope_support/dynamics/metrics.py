"""Performance measures of the thesis: settling time (eq. 1.4.1), the objective S
(eq. 2.1.2) and the relative change (eq. 1.4.2)."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "MeasureError",
    "settling_time",
    "relative_change_pct",
    "objective_s",
    "travelled_distance",
    "measured_settling_time",
]


class MeasureError(ValueError):
    """An argument of a performance measure is outside its allowed range (the measure is not
    defined for it: eq. 1.4.1 for a damping ratio outside (0, 1), eq. 1.4.2 for a zero
    reference, ...)."""


def settling_time(natural_frequency_rad_s: float, damping_ratio: float) -> float:
    """2 % settling time [s] of eq. 1.4.1: t_s = -ln(0.02 sqrt(1 - zeta^2)) / (zeta omega_n).

    Parameters
    ----------
    natural_frequency_rad_s : float
        Undamped natural frequency omega_n [rad/s] (> 0).
    damping_ratio : float
        0 < zeta < 1.
    """
    if not (math.isfinite(natural_frequency_rad_s) and natural_frequency_rad_s > 0):
        raise MeasureError(f"natural_frequency_rad_s = {natural_frequency_rad_s} must be > 0")
    if not (0 < damping_ratio < 1):
        raise MeasureError(f"damping_ratio = {damping_ratio} must be in (0, 1) for eq. 1.4.1")
    return -math.log(0.02 * math.sqrt(1 - damping_ratio**2)) / (damping_ratio * natural_frequency_rad_s)


def relative_change_pct(new: float, old: float) -> float:
    """Relative change of eq. 1.4.2 [%]: (new - old)/old * 100.

    Parameters
    ----------
    new : float
        The new value.
    old : float
        The reference value (not zero).
    """
    if old == 0 or not math.isfinite(old):
        raise MeasureError(f"old = {old} must be finite and non-zero")
    return (new - old) / old * 100.0


def objective_s(time_s, speed, t_end_s: float = 20.0, t_step_s: float = 0.02) -> float:
    """The objective S of eq. 2.1.2 as Adams computes it, in the unit of ``speed`` times s.

    Eq. 2.1.2 reads S = SUM(LAST_N(ABS(v) * t_end, N)) / N. Its window N is printed as
    3/4 * t_end * t_step (= 0.3, not a count); the text says the sum covers the
    oscillating part "from 5 seconds till 20 seconds", i.e. the last 3/4 of the run, so
    N = 3/4 * t_end / t_step = 750 output steps. Then

        S = t_end * mean(|v|) over the last N samples = (t_end / (t_end - 5 s)) * int |v| dt
          = 4/3 * (distance travelled by the microscope from 5 s to 20 s)

    up to the Riemann-sum error. :func:`travelled_distance` gives the plain integral.

    Parameters
    ----------
    time_s : (N,) array
        Output times, spaced ``t_step_s`` and ending at ``t_end_s``.
    speed : (N,) array
        The velocity measure whose absolute value is summed.
    t_end_s : float
        End of the window [s] (default 20 s, eq. 2.1.2).
    t_step_s : float
        Output step of the Riemann sum [s] (default 0.02 s, Adams's).
    """
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(speed, dtype=float)
    n_window = int(round(0.75 * t_end_s / t_step_s))
    if t.shape != v.shape or t.size < n_window:
        raise MeasureError(
            f"need at least N = {n_window} samples of time and speed of equal shape, got {t.shape} and {v.shape}"
        )
    return float(np.sum(np.abs(v[-n_window:]) * t_end_s) / n_window)


def travelled_distance(time_s, speed, t_from_s: float = 5.0) -> float:
    """The plain integral of |v| dt from ``t_from_s`` to the end (trapezoidal rule).

    Parameters
    ----------
    time_s : array
        Sample times [s], increasing.
    speed : array
        Speed |v| at those times (its unit gives the result's, times s).
    t_from_s : float
        Start of the integral [s] (default 5 s, the release).
    """
    t = np.asarray(time_s, dtype=float)
    v = np.abs(np.asarray(speed, dtype=float))
    keep = t >= t_from_s
    return float(np.trapezoid(v[keep], t[keep]))


def measured_settling_time(time_s, displacement, t_release_s: float, band: float = 0.02) -> float:
    """Settling time [s] read off a response: the time after release after which the
    displacement stays within ``band`` of its amplitude at release.

    Returns ``inf`` if it is still outside the band at the last sample.

    Parameters
    ----------
    time_s : array
        Sample times [s], increasing.
    displacement : array
        The response at those times (any unit).
    t_release_s : float
        Time of the release [s].
    band : float
        Settling band as a fraction of the amplitude at release (default 0.02, 2 %).
    """
    t = np.asarray(time_s, dtype=float)
    x = np.asarray(displacement, dtype=float)
    after = t >= t_release_s
    if not after.any():
        raise MeasureError(f"no samples after t_release_s = {t_release_s}")
    t, x = t[after], x[after]
    amplitude = abs(x[0])
    if amplitude == 0:
        raise MeasureError("displacement at release is zero: nothing to settle")
    outside = np.nonzero(np.abs(x) > band * amplitude)[0]
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last == t.size - 1:
        return math.inf
    return float(t[last + 1] - t_release_s)
