"""A simulated laser displacement sensor and DAQ, and synthetic free-decay signals.

The records the thesis measured are not available, so the book makes SYNTHETIC ones: a
displacement (a model's response sampled at the DAQ rate, or a sum of damped modes from
:func:`damped_free_response`) is put through :func:`synthetic_laser_signal`, which adds
white noise, clips to the measuring range and quantises as a laser triangulation sensor
read by a DAQ would. :class:`LaserSensor` holds one sensor's settings and records
displacements with them. A given seed gives identical records on every run.

The default settings are those of ``data/synthetic_laser.csv`` (generator settings, not
measurements; :func:`microscope_support.data_files.synthetic_laser_parameters`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from microscope_support.signals.checks import non_negative, positive, signal_array, value_span

__all__ = ["LaserSensor", "synthetic_laser_signal", "damped_free_response"]


def damped_free_response(time_s, natural_frequencies_hz, damping_ratios, amplitudes_m, phases_rad=None) -> np.ndarray:
    """Sum of damped free vibrations ``A_k exp(-zeta_k w_k t) cos(w_dk t + phi_k)`` [m].

    Parameters
    ----------
    time_s : array_like
        Sample times [s], >= 0.
    natural_frequencies_hz : array_like
        Undamped natural frequency of each mode [Hz], > 0.
    damping_ratios : array_like
        Damping ratio of each mode, in [0, 1).
    amplitudes_m : array_like
        Initial amplitude of each mode [m].
    phases_rad : array_like, optional
        Phase of each mode [rad]; default 0 (a release from a static deflection).
    """
    t = np.asarray(time_s, dtype=float)
    if np.any(~np.isfinite(t)) or np.any(t < 0):
        raise ValueError("time_s must be finite and >= 0")
    f = np.atleast_1d(np.asarray(natural_frequencies_hz, dtype=float))
    z = np.atleast_1d(np.asarray(damping_ratios, dtype=float))
    a = np.atleast_1d(np.asarray(amplitudes_m, dtype=float))
    p = np.zeros_like(f) if phases_rad is None else np.atleast_1d(np.asarray(phases_rad, dtype=float))
    if not f.shape == z.shape == a.shape == p.shape or f.ndim != 1:
        raise ValueError(
            "natural_frequencies_hz, damping_ratios, amplitudes_m and phases_rad must have the same length"
        )
    if np.any(~(f > 0)) or np.any(~np.isfinite(f)):
        raise ValueError(f"natural_frequencies_hz must be finite and > 0, got {f.tolist()}")
    if np.any(~((z >= 0) & (z < 1))):
        raise ValueError(f"damping_ratios must be in [0, 1), got {z.tolist()}")
    omega = 2 * np.pi * f
    response = np.zeros_like(t)
    for w, zeta, amplitude, phase in zip(omega, z, a, p):
        response += amplitude * np.exp(-zeta * w * t) * np.cos(w * np.sqrt(1 - zeta**2) * t + phase)
    return response


def synthetic_laser_signal(
    displacement_m,
    *,
    resolution_m: float | None = None,
    noise_std_m: float | None = None,
    seed: int | None = None,
    range_m: float | None = None,
    equilibrium_in_range_m: float | None = None,
) -> np.ndarray:
    """What a laser sensor and DAQ would record for a given displacement [m].

    The displacement (any array, e.g. a model's response sampled at the DAQ rate) is placed
    at ``equilibrium_in_range_m`` inside the measuring range (default: mid-range), white
    Gaussian noise of standard deviation ``noise_std_m`` is added
    (``numpy.random.default_rng(seed)``, so a given seed gives identical records), the
    reading is clipped to ``[0, range_m]`` (sensor/DAQ saturation) and quantised to
    multiples of ``resolution_m`` counted from the start of the range (the DAQ). The
    equilibrium position is subtracted again, so the result is a displacement comparable
    with the input.

    Parameters
    ----------
    displacement_m : array_like
        Displacement samples [m] (one-dimensional, finite).
    resolution_m : float, optional
        Quantum [m], >= 0 (0: no quantisation).
    noise_std_m : float, optional
        Standard deviation of the sensor noise [m], >= 0.
    seed : int, optional
        Seed of the noise generator, an integer >= 0.
    range_m : float, optional
        Measuring range [m], > 0.
    equilibrium_in_range_m : float, optional
        Position of the zero displacement inside the range [m], in [0, range_m];
        default ``range_m / 2``.

    Arguments left as None (but the equilibrium) are taken from
    ``data/synthetic_laser.csv``, where the generator's settings are stored once with
    their sources.

    Returns
    -------
    ndarray
        Recorded displacement [m].
    """
    x = signal_array("displacement_m", displacement_m, min_samples=1)
    if None in (resolution_m, noise_std_m, seed, range_m):
        from microscope_support.data_files import synthetic_laser_parameters

        stored = synthetic_laser_parameters()
        resolution_m = stored["resolution_m"] if resolution_m is None else resolution_m
        noise_std_m = stored["noise_std_m"] if noise_std_m is None else noise_std_m
        seed = int(stored["seed"]) if seed is None else seed
        range_m = stored["range_m"] if range_m is None else range_m
    assert resolution_m is not None and noise_std_m is not None and seed is not None and range_m is not None
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    resolution_m = non_negative("resolution_m", resolution_m)
    noise_std_m = non_negative("noise_std_m", noise_std_m)
    range_m = positive("range_m", range_m)
    if resolution_m > range_m:
        raise ValueError(f"resolution_m must be <= range_m = {range_m!r}, got {resolution_m!r}")
    zero = range_m / 2 if equilibrium_in_range_m is None else float(equilibrium_in_range_m)
    if not 0.0 <= zero <= range_m:
        raise ValueError(f"equilibrium_in_range_m must be in [0, {range_m!r}] m, got {equilibrium_in_range_m!r}")
    rng = np.random.default_rng(int(seed))
    reading = zero + x
    if noise_std_m > 0:
        reading = reading + rng.normal(0.0, noise_std_m, size=x.size)
    reading = np.clip(reading, 0.0, range_m)
    if resolution_m > 0:
        top = np.floor(range_m / resolution_m) * resolution_m
        reading = np.minimum(np.rint(reading / resolution_m) * resolution_m, top)
    return reading - zero


@dataclass(frozen=True)
class LaserSensor:
    """Settings of a simulated laser displacement sensor and its DAQ (SI units).

    Attributes
    ----------
    sampling_hz : float
        DAQ rate [Hz], > 0.
    resolution_m, noise_std_m : float
        Quantum and white-noise standard deviation [m], >= 0.
    range_m : float
        Measuring range [m], > 0.
    seed : int
        Seed of the noise, >= 0.
    equilibrium_in_range_m : float
        Where the structure's rest position lies inside the measuring range [m], in
        ``[0, range_m]``.
    output_v : (float, float) or None
        Analogue output [V] at the start and end of the range (for :meth:`voltage_v`);
        None if the sensor's output is not needed.
    """

    sampling_hz: float
    resolution_m: float
    noise_std_m: float
    range_m: float
    seed: int
    equilibrium_in_range_m: float
    output_v: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        positive("sampling_hz", self.sampling_hz)
        non_negative("resolution_m", self.resolution_m)
        non_negative("noise_std_m", self.noise_std_m)
        range_m = positive("range_m", self.range_m)
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        if not 0.0 <= float(self.equilibrium_in_range_m) <= range_m:
            raise ValueError(
                f"equilibrium_in_range_m must be in [0, {range_m!r}] m, got {self.equilibrium_in_range_m!r}"
            )
        if self.output_v is not None:
            value_span("output_v", self.output_v)

    @classmethod
    def from_data(cls, **overrides) -> LaserSensor:
        """The generator settings of ``data/synthetic_laser.csv`` (mid-range rest position,
        no analogue output), with any field of :class:`LaserSensor` overridden.

        Parameters
        ----------
        **overrides
            Fields of :class:`LaserSensor` to set instead of the stored values.
        """
        from microscope_support.data_files import synthetic_laser_parameters

        stored = synthetic_laser_parameters()
        values: dict[str, Any] = dict(
            sampling_hz=stored["sampling_hz"],
            resolution_m=stored["resolution_m"],
            noise_std_m=stored["noise_std_m"],
            range_m=stored["range_m"],
            seed=int(stored["seed"]),
            equilibrium_in_range_m=stored["range_m"] / 2,
        )
        return cls(**values).with_settings(**overrides)

    def with_settings(self, **changes) -> LaserSensor:
        """A copy with some settings changed (unknown names are refused, naming them).

        Parameters
        ----------
        **changes
            Fields of :class:`LaserSensor` to change.
        """
        allowed = [f.name for f in fields(self)]
        unknown = sorted(set(changes) - set(allowed))
        if unknown:
            raise ValueError(f"unknown laser settings {unknown}; allowed: {allowed}")
        return replace(self, **changes)

    def record(self, displacement_m) -> np.ndarray:
        """What the sensor would record for ``displacement_m`` [m] (noise, clipping,
        quantisation: :func:`synthetic_laser_signal`).

        Parameters
        ----------
        displacement_m : array
            The true displacement [m].
        """
        return synthetic_laser_signal(
            displacement_m,
            resolution_m=self.resolution_m,
            noise_std_m=self.noise_std_m,
            seed=int(self.seed),
            range_m=self.range_m,
            equilibrium_in_range_m=self.equilibrium_in_range_m,
        )

    def clipped_fraction(self, displacement_m) -> float:
        """Fraction of samples whose noiseless reading lies outside the measuring range
        (where :meth:`record` saturates).

        Parameters
        ----------
        displacement_m : array
            The true displacement [m].
        """
        reading = self.equilibrium_in_range_m + np.asarray(displacement_m, float)
        return float(np.mean((reading < 0.0) | (reading > self.range_m)))

    def voltage_v(self, recorded_m) -> np.ndarray:
        """The sensor's analogue output [V] for a recorded displacement: ``output_v``
        spread linearly over the measuring range.

        Parameters
        ----------
        recorded_m : array
            A recorded displacement [m] (:meth:`record`).
        """
        if self.output_v is None:
            raise ValueError("this LaserSensor has no output_v: give the analogue output span (start, end) [V]")
        low, high = value_span("output_v", self.output_v)
        scale = self.range_m / (high - low)
        return low + (self.equilibrium_in_range_m + np.asarray(recorded_m, float)) / scale
