"""Argument checks shared by the signal-processing modules (one home for each).

Each check returns the cleaned value or raises :class:`ValueError` naming the parameter and
the values it allows. A record from which an estimate cannot be made (too few extrema, no
decay, no deflection) is not bad input: the estimators raise
:class:`microscope_support.signals.laser.EstimationError` for that.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = [
    "MIN_SIGNAL_SAMPLES",
    "positive",
    "non_negative",
    "signal_array",
    "value_span",
    "sample_window",
    "integer_in",
]

#: Minimum number of samples accepted by the spectral and damping estimators.
MIN_SIGNAL_SAMPLES = 16


def positive(name: str, value: float) -> float:
    """``value`` as a float if it is finite and > 0.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : float
        The value to check.
    """
    return _finite_from_zero(name, value, zero_allowed=False)


def non_negative(name: str, value: float) -> float:
    """``value`` as a float if it is finite and >= 0.

    Parameters
    ----------
    name, value
        As for :func:`positive`.
    """
    return _finite_from_zero(name, value, zero_allowed=True)


def _finite_from_zero(name: str, value: float, zero_allowed: bool) -> float:
    value = float(value)
    if not np.isfinite(value) or value < 0.0 or (value == 0.0 and not zero_allowed):
        raise ValueError(f"{name} must be a finite number {'>=' if zero_allowed else '>'} 0, got {value!r}")
    return value


def integer_in(name: str, value, low: int, high: int) -> int:
    """``value`` as an int if it is an integer in ``low..high``.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : int
        The value to check.
    low, high : int
        Allowed range, both included.
    """
    if isinstance(value, bool) or int(value) != value or not low <= value <= high:
        raise ValueError(f"{name} must be an integer in {low}..{high}, got {value!r}")
    return int(value)


def signal_array(name: str, values, min_samples: int = MIN_SIGNAL_SAMPLES) -> np.ndarray:
    """A one-dimensional, finite record of at least ``min_samples`` samples.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    values : array_like
        The record.
    min_samples : int
        Fewest samples accepted.
    """
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {array.shape}")
    if array.size < min_samples:
        raise ValueError(f"{name} must have at least {min_samples} samples, got {array.size}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must contain only finite values")
    return array


def value_span(name: str, span: Sequence[float]) -> tuple[float, float]:
    """A finite ``(low, high)`` pair with ``low < high``.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    span : (float, float)
        The pair to check.
    """
    low, high = (float(v) for v in span)
    if not (np.isfinite(low) and np.isfinite(high)) or high <= low:
        raise ValueError(f"{name} must be (low, high) with low < high, got {tuple(span)!r}")
    return low, high


def sample_window(name: str, window: Sequence[int], length: int) -> slice:
    """A half-open sample window ``(start, stop)`` inside a record of ``length`` samples.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    window : (int, int)
        Start and stop sample.
    length : int
        Samples in the record.
    """
    try:
        start, stop = (int(v) for v in window)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (start, stop) pair of sample indices, got {window!r}") from None
    if not 0 <= start < stop <= length:
        raise ValueError(f"{name} must satisfy 0 <= start < stop <= {length} (signal length), got {tuple(window)!r}")
    return slice(start, stop)
