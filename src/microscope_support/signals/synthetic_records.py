"""SYNTHETIC laser records of the stand, made by the model (not measurements).

To show what a processing of laser records recovers, and where it errs, the book records
the model's own response with a simulated sensor (:class:`~.sensor.LaserSensor`): then
the frequency, damping ratio and stiffness the estimators should find are known exactly.

* :func:`release_record`: the microscope's displacement along z under a step-and-release
  load (default the load of eq. 2.1.1, :func:`~microscope_support.model.loads.thesis_load`),
  through the sensor; the free decay after the release is what a free-vibration test
  records.
* :func:`stepped_load_record`: calibration masses hung at the microscope one after
  another (each with a smooth ramp between given sample windows), through the sensor and
  turned into the sensor's analogue output; what a static stiffness test records.

Both report what fraction of the record leaves the sensor's measuring range: a clipped
record is not a record of the stand.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from microscope_support.design import Design
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.model.loads import StepLoad
from microscope_support.model.matrices import check_configurations
from microscope_support.signals.checks import positive
from microscope_support.signals.laser import GRAVITY_M_PER_S2, weight_n
from microscope_support.signals.sensor import LaserSensor

__all__ = ["ReleaseRecord", "release_record", "SteppedLoadRecord", "stepped_load_record", "RELEASE_DURATION_RANGE_S"]

#: Free decay after the release that :func:`release_record` accepts [s].
RELEASE_DURATION_RANGE_S = (2.0, 120.0)


def _sensor(sensor) -> LaserSensor:
    if not isinstance(sensor, LaserSensor):
        raise ValueError(f"sensor must be a LaserSensor, got {type(sensor).__name__}")
    return sensor


@dataclass(frozen=True)
class ReleaseRecord:
    """A SYNTHETIC laser record of the microscope released from a held load.

    Attributes
    ----------
    time_s : ndarray
        Sample times from 0 [s] (the load ramps from 0 s and is released at the end of its
        last step).
    model_m : ndarray
        The model's z displacement of the microscope [m] (exact linear response).
    recorded_m : ndarray
        The same through the sensor [m].
    release_index : int
        First sample at or after the end of the release (the free decay).
    natural_frequency_hz, damping_ratio : float
        The model's first underdamped mode: the truth the estimators should recover.
    frequencies_hz, damping_ratios : ndarray
        All of the model's underdamped modes.
    sensor : LaserSensor
    """

    time_s: np.ndarray
    model_m: np.ndarray
    recorded_m: np.ndarray
    release_index: int
    natural_frequency_hz: float
    damping_ratio: float
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    sensor: LaserSensor

    @property
    def free_decay_m(self) -> np.ndarray:
        """The recorded free decay after the release [m] (before its mean is removed)."""
        return self.recorded_m[self.release_index :]

    @property
    def free_decay_time_s(self) -> np.ndarray:
        """Time from the release [s], ``0, 1/Fs, ...``."""
        n = self.recorded_m.size - self.release_index
        return np.arange(n) / self.sensor.sampling_hz

    @property
    def clipped_fraction(self) -> float:
        """Fraction of the record's samples outside the sensor's measuring range."""
        return self.sensor.clipped_fraction(self.model_m)

    @property
    def free_decay_clipped_fraction(self) -> float:
        """Fraction of the free decay's samples outside the sensor's measuring range."""
        return self.sensor.clipped_fraction(self.model_m[self.release_index :])


def release_record(
    design: Design, configuration: int, sensor: LaserSensor, duration_s: float, load: StepLoad | None = None
) -> ReleaseRecord:
    """The model's response to a step-and-release load, recorded by ``sensor``.

    ``evaluate(design, configuration, load=load)`` with the design's force, run until
    ``duration_s`` after the release (the last breakpoint of ``load``), sampled at the
    sensor's rate; the z displacement of the microscope, then :meth:`LaserSensor.record`.

    Parameters
    ----------
    configuration : int
        A configuration of ``data/configurations.csv``.
    sensor : LaserSensor
    duration_s : float
        Free decay after the release [s], in :data:`RELEASE_DURATION_RANGE_S`.
    load : StepLoad, optional
        Default: the load of eq. 2.1.1 (:func:`~microscope_support.model.loads.thesis_load`).
    design : Design
        The design whose response is recorded.
    """
    configuration = check_configurations(configuration)[0]
    sensor = _sensor(sensor)
    duration_s = float(duration_s)
    low, high = RELEASE_DURATION_RANGE_S
    if not low <= duration_s <= high:
        raise ValueError(f"duration_s must be in {low:g}..{high:g} s, got {duration_s!r}")
    dt = 1.0 / sensor.sampling_hz
    if load is None:
        from microscope_support.model.loads import thesis_load

        load = thesis_load()
    release_end_s = float(load.segments()[0][-1])
    n_release = int(round(release_end_s / dt))
    n_total = n_release + int(round(duration_s / dt))
    result = evaluate(design, configuration, load=load, t_end_s=n_total * dt)
    time_s = np.arange(n_total + 1) * dt
    model = result.response(time_s).displacement[2]
    underdamped = result.damping_ratios < 1
    # an undamped stand's damping ratios come out as round-off of either sign: 0
    ratios = np.where(np.abs(result.damping_ratios) < 1e-12, 0.0, result.damping_ratios)
    return ReleaseRecord(
        time_s=time_s,
        model_m=model,
        recorded_m=sensor.record(model),
        release_index=n_release,
        natural_frequency_hz=result.first_frequency_hz,
        damping_ratio=float(ratios[result.first_mode]),
        frequencies_hz=result.frequencies_hz[underdamped],
        damping_ratios=ratios[underdamped],
        sensor=sensor,
    )


@dataclass(frozen=True)
class SteppedLoadRecord:
    """A SYNTHETIC laser record of calibration masses hung at the microscope in steps.

    Attributes
    ----------
    time_s : ndarray
        Sample times [s].
    load_n : ndarray
        The hung weight [N] (masses times g, in steps).
    model_m : ndarray
        The model's z deflection of the microscope [m] (exact dynamic response to the hung
        weights, downwards positive).
    recorded_m : ndarray
        Through the sensor [m].
    voltage_v : ndarray
        The sensor's analogue output [V].
    windows : tuple of (int, int)
        Python sample windows ``[start, stop)``: rest, then one per mass.
    masses_kg, weights_n : ndarray
        The masses and their weights m g [N].
    compliance_m_per_n : float
        The model's static compliance at the microscope in z [m/N] (the truth).
    sensor : LaserSensor
    """

    time_s: np.ndarray
    load_n: np.ndarray
    model_m: np.ndarray
    recorded_m: np.ndarray
    voltage_v: np.ndarray
    windows: tuple
    masses_kg: np.ndarray
    weights_n: np.ndarray
    compliance_m_per_n: float
    sensor: LaserSensor

    @property
    def stiffness_n_per_m(self) -> float:
        """``1 / compliance`` [N/m]: the stiffness the estimators should recover."""
        return 1.0 / self.compliance_m_per_n

    @property
    def clipped_fraction(self) -> float:
        """Fraction of the record's samples outside the sensor's measuring range."""
        return self.sensor.clipped_fraction(self.model_m)


def stepped_load_record(
    design: Design,
    configuration: int,
    sensor: LaserSensor,
    masses_kg: Sequence[float],
    windows: Sequence[Sequence[int]],
    *,
    ramp_s: float,
    ramp_delay_s: float,
    tail_s: float,
    gravity_m_per_s2: float = GRAVITY_M_PER_S2,
) -> SteppedLoadRecord:
    """The model's response to masses hung one after another, recorded by ``sensor``.

    ``windows`` are the sample windows of the record (rest, then one per mass; Python
    ``[start, stop)``, increasing). Each mass step is hung with a cubic (Adams STEP) ramp
    of ``ramp_s`` starting ``ramp_delay_s`` after the end of the previous window, as a
    downward force at the microscope; the model's exact response to this load (all modes)
    is sampled at the sensor's rate until ``tail_s`` after the last window, recorded, and
    turned into the sensor's analogue output (:meth:`LaserSensor.voltage_v`).

    Parameters
    ----------
    masses_kg : sequence of float
        Total hung mass after each step [kg], > 0 (e.g. 0.2, 0.4, ... 1.0).
    windows : sequence of (int, int)
        ``len(masses_kg) + 1`` windows.
    ramp_s, ramp_delay_s, tail_s : float
        Ramp duration, delay after a window and record kept after the last window [s];
        the ramp must end before the next window starts.
    design : Design
        The design whose response is recorded.
    configuration : int
        A configuration of Table 2.1.
    sensor : LaserSensor
        The simulated sensor that records it.
    gravity_m_per_s2 : float
        Gravity that turns the masses into forces [m/s^2].
    """
    configuration = check_configurations(configuration)[0]
    sensor = _sensor(sensor)
    fs = sensor.sampling_hz
    masses = np.asarray(masses_kg, float)
    weights = weight_n(masses, gravity_m_per_s2)
    windows = tuple((int(a), int(b)) for a, b in windows)
    if len(windows) != masses.size + 1:
        raise ValueError(
            f"windows must hold a rest window and one per mass: {len(windows)} windows for {masses.size} masses"
        )
    flat = np.array(windows).ravel()
    if flat[0] < 0 or np.any(np.diff(flat) <= 0):
        raise ValueError(f"windows must be increasing, non-overlapping [start, stop) pairs, got {windows!r}")
    ramp_s = positive("ramp_s", ramp_s)
    ramp_delay_s = positive("ramp_delay_s", ramp_delay_s)
    tail_s = positive("tail_s", tail_s)
    steps = np.diff(np.concatenate([[0.0], weights]))
    terms = []
    for (_, previous_stop), (next_start, _), step in zip(windows[:-1], windows[1:], steps):
        start_s = previous_stop / fs + ramp_delay_s
        end_s = start_s + ramp_s
        if end_s >= next_start / fs:
            raise ValueError(
                f"the ramp ({ramp_delay_s:g} s after a window, {ramp_s:g} s long) does not fit between the windows"
            )
        terms.append((1.0, start_s, 0.0, end_s, float(step)))
    load = StepLoad(tuple(terms))
    n = windows[-1][1] + int(round(tail_s * fs))
    time_s = np.arange(n) / fs
    down = np.array([0.0, 0.0, -1.0])
    result = evaluate(design, configuration, force_n=down, load=load, t_end_s=time_s[-1])
    model = -result.response(time_s).displacement[2]  # downwards positive
    compliance = -float(result.static_deflections_mm.loc["Microscope", "z"]) * 1e-3
    recorded = sensor.record(model)
    return SteppedLoadRecord(
        time_s=time_s,
        load_n=load(time_s),
        model_m=model,
        recorded_m=recorded,
        voltage_v=sensor.voltage_v(recorded),
        windows=windows,
        masses_kg=masses,
        weights_n=weights,
        compliance_m_per_n=compliance,
        sensor=sensor,
    )
