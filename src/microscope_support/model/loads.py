"""Time functions of the applied load, as Adams defines them.

The thesis loads the microscope with eq. 2.1.1,

    F(t) = F_i [STEP(t, 0, 1, 4, 0) - STEP(t, 5, 1, 5.01, 0)],

where Adams' STEP(x, x0, h0, x1, h1) is h0 before x0, h1 after x1 and the cubic
h0 + (h1 - h0) d^2 (3 - 2 d), d = (x - x0)/(x1 - x0), in between. Read literally the bracket
is 0 at t = 0, -1 from 4 s to 5 s and 0 again after 5.01 s (:func:`literal_bracket`), so the
held force would be -F_i = +10 N. The thesis's words say the force held is "Fz = -10 N"
(sections 2.2 and 4.1), and the package's one sign convention is that ``force_n`` (the
design's Fx, Fy, Fz) **is the held force**: :func:`thesis_load` is the bracket's negative,
0 -> 1 -> 0, so that the plateau of ``Result.response`` equals
``Result.static_deflections_mm``. Only the sign of the response depends on this; no measure
does (book/model-readings.md).

A load is a sum of STEP terms, hence a piecewise cubic polynomial; the response of the
linear model to it is computed exactly (:mod:`microscope_support.dynamics.analysis`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["adams_step", "StepLoad", "literal_bracket", "thesis_load"]


def adams_step(x, x0: float, h0: float, x1: float, h1: float):
    """Adams' STEP function (cubic blend from h0 at x0 to h1 at x1).

    Parameters
    ----------
    x : float or array
        The independent variable (time [s]).
    x0, h0 : float
        Start of the blend and the value before it.
    x1, h1 : float
        End of the blend and the value after it.
    """
    if not x1 > x0:
        raise ValueError(f"STEP needs x1 > x0, got x0={x0}, x1={x1}")
    d = np.clip((np.asarray(x, dtype=float) - x0) / (x1 - x0), 0.0, 1.0)
    return h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d)


@dataclass(frozen=True)
class StepLoad:
    """A load factor that is a signed sum of Adams STEP terms.

    Attributes
    ----------
    terms : tuple of (sign, x0, h0, x1, h1)
    """

    terms: tuple

    def __call__(self, t):
        return sum(sign * adams_step(t, x0, h0, x1, h1) for sign, x0, h0, x1, h1 in self.terms)

    def peak(self) -> float:
        """Largest |load factor| at any time: at a breakpoint, since every STEP blend is
        monotone between its breakpoints."""
        return _peak(self.terms)

    def release_time_s(self) -> float:
        """The last breakpoint [s]: after it the load is constant (for eq. 2.1.1, 5.01 s)."""
        return _last_breakpoint(self.terms)

    def segments(self):
        """Piecewise-polynomial form.

        Returns
        -------
        breakpoints : (n + 1,) array [s]
            Segment k is [breakpoints[k], breakpoints[k+1]); the first starts at
            -inf in principle (the load is constant there) and the last runs to +inf.
        coefficients : (n + 1, 4) array
            Row k: coefficients a0..a3 of the load in local time tau = t - breakpoints[k]
            on segment k; row n is the constant value after the last breakpoint.
        """
        breaks = np.unique(np.concatenate([[x0, x1] for _, x0, _, x1, _ in self.terms]))
        coefficients = np.zeros((len(breaks), 4))
        for k, start in enumerate(breaks):
            end = breaks[k + 1] if k + 1 < len(breaks) else np.inf
            for sign, x0, h0, x1, h1 in self.terms:
                if end <= x0:  # before the term starts: constant h0
                    coefficients[k, 0] += sign * h0
                elif start >= x1:  # after it ends: constant h1
                    coefficients[k, 0] += sign * h1
                else:  # the cubic, re-expanded about `start`
                    width, dh, s = x1 - x0, h1 - h0, start - x0
                    a2, a3 = 3 * dh / width**2, -2 * dh / width**3
                    coefficients[k] += sign * np.array(
                        [h0 + a2 * s**2 + a3 * s**3, 2 * a2 * s + 3 * a3 * s**2, a2 + 3 * a3 * s, a3]
                    )
        return breaks, coefficients

    def initial_value(self) -> float:
        """Load factor before the first breakpoint."""
        return float(sum(sign * h0 for sign, _, h0, _, _ in self.terms))


def literal_bracket(ramp_end_s: float = 4.0, release_start_s: float = 5.0, release_end_s: float = 5.01) -> StepLoad:
    """The bracket of eq. 2.1.1 as printed, STEP(t,0,1,4,0) - STEP(t,5,1,5.01,0): 0, then -1
    while held, then 0 (the thesis layer's erratum on the sign uses it).

    Parameters
    ----------
    ramp_end_s : float
        End of the ramp from 0 to the full force [s] (eq. 2.1.1: 4 s).
    release_start_s : float
        Start of the release [s] (5 s).
    release_end_s : float
        End of the release [s] (5.01 s).
    """
    if not 0 < ramp_end_s <= release_start_s < release_end_s:
        raise ValueError(
            "need 0 < ramp_end_s <= release_start_s < release_end_s, got "
            f"{ramp_end_s}, {release_start_s}, {release_end_s}"
        )
    return StepLoad(((1.0, 0.0, 1.0, ramp_end_s, 0.0), (-1.0, release_start_s, 1.0, release_end_s, 0.0)))


def thesis_load(ramp_end_s: float = 4.0, release_start_s: float = 5.0, release_end_s: float = 5.01) -> StepLoad:
    """The load factor of eq. 2.1.1 with the held force as the design's force: the negated
    bracket -STEP(t,0,1,4,0) + STEP(t,5,1,5.01,0), which is 0 at t = 0, ramps to 1 by 4 s,
    holds 1 until 5 s and is 0 after 5.01 s (module docstring).

    Parameters
    ----------
    ramp_end_s, release_start_s, release_end_s : float
        As for :func:`literal_bracket`.
    """
    bracket = literal_bracket(ramp_end_s, release_start_s, release_end_s)
    return StepLoad(tuple((-sign, x0, h0, x1, h1) for sign, x0, h0, x1, h1 in bracket.terms))


@lru_cache(maxsize=64)
def _peak(terms: tuple) -> float:
    load = StepLoad(terms)
    breaks, _ = load.segments()
    return float(np.max(np.abs(load(breaks))))


@lru_cache(maxsize=64)
def _last_breakpoint(terms: tuple) -> float:
    return float(max(max(x0, x1) for _, x0, _, x1, _ in terms))
