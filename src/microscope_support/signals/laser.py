"""Processing of laser displacement records: stiffness, spectrum, frequency and damping.

A laser triangulation sensor read by a DAQ records the displacement of a vibrating
structure. This module turns each step of processing such a record into a tested function
in SI units (metres, seconds, hertz, newtons):

* the sensor and DAQ arithmetic: converter levels (:func:`daq_levels`), the displacement
  quantum (:func:`laser_resolution_m`), the nominal volts-to-metres scale
  (:func:`sensor_scale_m_per_v`) and a conversion with a given offset and scale
  (:func:`volts_to_displacement_m`);
* stiffness from stepped static loads (:func:`stiffness_from_stepped_loads`): the mean
  level in a sample window per load against a rest window, per step, as means and as a
  least-squares line whose intercept separates a rest-level error (or play) from the
  compliance;
* a single-sided amplitude spectrum and its peak, raw or interpolated, with zero padding
  (:func:`single_sided_amplitude_spectrum`, :func:`spectrum_peak_hz`,
  :func:`spectrum_peaks_hz`);
* damping: an exponential envelope whose decay rate is a factor times the spectral peak in
  hertz, matched to the maxima (:func:`hertz_envelope_damping`, the way the thesis's
  Appendix E script draws it), the logarithmic decrement over many cycles
  (:func:`damping_from_log_decrement`) and a least-squares damped-sine fit of one or more
  modes (:func:`fit_damped_sines`).

Bad arguments raise :class:`ValueError` naming the parameter; a record from which an
estimate cannot be made (too few extrema, no decay, no deflection) raises
:class:`EstimationError` saying why. Synthetic records to test these on are made by
:mod:`microscope_support.signals.sensor` and
:mod:`microscope_support.signals.synthetic_records`. What the thesis's own script does with
these steps, and its errata, is in :mod:`microscope_support.thesis.appendix_e`.
"""

from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Sequence

import numpy as np
from scipy import optimize, signal as sps

from microscope_support.signals.checks import non_negative, positive, sample_window, signal_array, value_span

#: Standard gravity as the thesis uses it [m/s^2].
GRAVITY_M_PER_S2 = 9.81

__all__ = [
    "GRAVITY_M_PER_S2",
    "EstimationError",
    "daq_levels",
    "laser_resolution_m",
    "sensor_scale_m_per_v",
    "weight_n",
    "load_bias",
    "volts_to_displacement_m",
    "matlab_window",
    "SteppedLoadStiffness",
    "stiffness_from_stepped_loads",
    "single_sided_amplitude_spectrum",
    "spectrum_peak_hz",
    "spectrum_peaks_hz",
    "hertz_envelope",
    "damping_ratio_from_envelope_zeta",
    "envelope_zeta_for_damping_ratio",
    "HertzEnvelope",
    "hertz_envelope_damping",
    "LogDecrementResult",
    "bandpass",
    "damping_from_log_decrement",
    "DampedSineFit",
    "fit_damped_sines",
]


class EstimationError(ValueError):
    """A record from which the estimate asked for cannot be made (too few extrema, no
    decay, no deflection, too few spectral peaks); the message says why."""


_INTERPOLATIONS = ("none", "parabolic", "log-parabolic")


# --------------------------------------------------------------------------------------
# sensor and DAQ arithmetic
# --------------------------------------------------------------------------------------
def daq_levels(bits: int) -> int:
    """Number of codes of an analogue-to-digital converter with ``bits`` bits (2**bits).

    Parameters
    ----------
    bits : int
        Resolution of the converter [bits].

    Raises
    ------
    ValueError
        If ``bits`` is not an integer between 1 and 32.
    """
    if int(bits) != bits or not 1 <= bits <= 32:
        raise ValueError(f"bits must be an integer in 1..32, got {bits!r}")
    return 2 ** int(bits)


def laser_resolution_m(
    measuring_range_m: float,
    sensor_output_v: Sequence[float],
    daq_levels_in_input_range: float,
    daq_input_range_v: Sequence[float],
) -> float:
    """Displacement quantum of the laser sensor read through a DAQ [m].

    The sensor maps its measuring range linearly onto the output span ``sensor_output_v``;
    the DAQ divides its input range into ``daq_levels_in_input_range`` equal codes. The
    sensor span then holds ``levels * span / input range`` codes and the quantum is
    ``measuring_range_m`` divided by that number.

    Section 3.1 of the thesis: 5 mm range, 2-10 V output, "2000 bits between 0 and 10 V",
    so ``laser_resolution_m(5e-3, (2, 10), 2000, (0, 10))`` = 5 mm / 1600 = 3.125e-6 m
    ("3.1 um"). A 12-bit DAQ has 4096 codes: over 0-10 V this gives 5 mm / 3276.8 =
    1.526e-6 m; over -10..+10 V, 5 mm / 1638.4 = 3.052e-6 m.

    Parameters
    ----------
    measuring_range_m : float
        Measuring range of the sensor [m], > 0 (ILD 1402-5: 5 mm).
    sensor_output_v : (float, float)
        Output voltages at the start and end of the range [V], start < end.
    daq_levels_in_input_range : float
        Number of DAQ codes over ``daq_input_range_v``, > 0 (2**bits for a full-range ADC).
    daq_input_range_v : (float, float)
        Input range of the DAQ [V]; must contain ``sensor_output_v``.

    Returns
    -------
    float
        Quantum of the measured distance [m].
    """
    measuring_range_m = positive("measuring_range_m", measuring_range_m)
    levels = positive("daq_levels_in_input_range", daq_levels_in_input_range)
    out_low, out_high = value_span("sensor_output_v", sensor_output_v)
    in_low, in_high = value_span("daq_input_range_v", daq_input_range_v)
    if out_low < in_low or out_high > in_high:
        raise ValueError(
            f"sensor_output_v {tuple(sensor_output_v)!r} must lie inside daq_input_range_v {tuple(daq_input_range_v)!r}"
        )
    levels_in_span = levels * (out_high - out_low) / (in_high - in_low)
    return measuring_range_m / levels_in_span


def sensor_scale_m_per_v(measuring_range_m: float, sensor_output_v: Sequence[float]) -> float:
    """Nominal displacement per volt of an analogue laser output [m/V].

    5 mm over 2-10 V gives 0.625e-3 m/V (the thesis's Appendix E uses 5 mm / 8.29 V
    instead; :mod:`microscope_support.thesis.appendix_e`).

    Parameters
    ----------
    measuring_range_m : float
        Measuring range of the sensor [m].
    sensor_output_v : (float, float)
        Output voltage at the two ends of the range [V].
    """
    measuring_range_m = positive("measuring_range_m", measuring_range_m)
    low, high = value_span("sensor_output_v", sensor_output_v)
    return measuring_range_m / (high - low)


def weight_n(mass_kg, gravity_m_per_s2: float = GRAVITY_M_PER_S2) -> np.ndarray:
    """Weight of calibration masses [N] (mass times gravity).

    Parameters
    ----------
    mass_kg : float or array
        Masses [kg].
    gravity_m_per_s2 : float
        Gravity [m/s^2].
    """
    gravity_m_per_s2 = positive("gravity_m_per_s2", gravity_m_per_s2)
    mass = np.asarray(mass_kg, dtype=float)
    if np.any(~np.isfinite(mass)) or np.any(mass <= 0.0):
        raise ValueError(f"mass_kg must be finite and > 0, got {mass_kg!r}")
    return mass * gravity_m_per_s2


def load_bias(typed_loads_n, masses_kg, gravity_m_per_s2: float = GRAVITY_M_PER_S2) -> np.ndarray:
    """Relative stiffness error of loads typed in newtons for calibration masses,
    ``typed / (m g) - 1`` per load.

    The thesis's Appendix E divides by [2 4 6 8 10] N for masses of 0.2 ... 1.0 kg whose
    weights are 1.962 ... 9.81 N (g = 9.81 m/s^2): each stiffness is 2 / 1.962 - 1 =
    +1.94 % high.

    Parameters
    ----------
    typed_loads_n : array
        Loads as typed [N].
    masses_kg : array
        The calibration masses they stand for [kg].
    gravity_m_per_s2 : float
        Gravity [m/s^2].
    """
    typed = np.asarray(typed_loads_n, dtype=float)
    weights = weight_n(masses_kg, gravity_m_per_s2)
    if typed.shape != weights.shape or np.any(~np.isfinite(typed)):
        raise ValueError(
            f"typed_loads_n must hold one finite load per mass, got {typed_loads_n!r} for masses {masses_kg!r}"
        )
    return typed / weights - 1.0


def volts_to_displacement_m(voltage_v, offset_v: float, scale_m_per_v: float) -> np.ndarray:
    """``(voltage - offset) * scale`` [m]: a sensor's analogue output as a displacement.

    The thesis's Appendix E (lines 17-19) does ``(x4 - 1.9115) * 5/8.29`` mm.

    Parameters
    ----------
    voltage_v : array
        The sensor's output [V].
    offset_v : float
        Output at zero displacement [V].
    scale_m_per_v : float
        Displacement per volt [m/V].
    """
    scale_m_per_v = positive("scale_m_per_v", scale_m_per_v)
    offset_v = float(offset_v)
    if not np.isfinite(offset_v):
        raise ValueError(f"offset_v must be finite, got {offset_v!r}")
    return (np.asarray(voltage_v, dtype=float) - offset_v) * scale_m_per_v


def matlab_window(begin: int, end: int) -> tuple[int, int]:
    """Convert a Matlab window ``x(b:e)`` (1-based, inclusive) to Python ``[b-1, e)``.

    Parameters
    ----------
    begin, end : int
        Matlab's first and last sample (1-based, inclusive).
    """
    if int(begin) != begin or int(end) != end or not 1 <= begin <= end:
        raise ValueError(f"begin, end must be integers with 1 <= begin <= end, got {begin!r}, {end!r}")
    return int(begin) - 1, int(end)


# --------------------------------------------------------------------------------------
# stiffness from stepped loads
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SteppedLoadStiffness:
    """Result of :func:`stiffness_from_stepped_loads` (SI units).

    Attributes
    ----------
    loads_n : ndarray
        The static loads [N].
    deflections_m : ndarray
        ``|mean(load window) - mean(rest window)|`` for each load [m].
    stiffness_per_step_n_per_m : ndarray
        ``loads_n / deflections_m`` [N/m] (Appendix E's ``k``).
    mean_stiffness_n_per_m : float
        Arithmetic mean of the per-step stiffnesses (Appendix E's ``kmean``).
    mean_compliance_stiffness_n_per_m : float
        Inverse of the mean compliance ``1 / mean(d / F)`` (Appendix E's ``kmean2``).
    least_squares_stiffness_n_per_m : float
        ``1 / c`` from the least-squares line ``d = c F + d0``: uses all steps, and a
        constant error of the rest level (``d0``) does not bias it.
    least_squares_offset_m : float
        The intercept ``d0`` of that line [m].
    """

    loads_n: np.ndarray
    deflections_m: np.ndarray
    stiffness_per_step_n_per_m: np.ndarray
    mean_stiffness_n_per_m: float
    mean_compliance_stiffness_n_per_m: float
    least_squares_stiffness_n_per_m: float
    least_squares_offset_m: float


def stiffness_from_stepped_loads(
    displacement_m, rest_window: Sequence[int], load_windows: Sequence[Sequence[int]], loads_n
) -> SteppedLoadStiffness:
    """Static stiffness from a record with stepped loads (thesis Appendix E lines 28-68).

    Parameters
    ----------
    displacement_m : array_like
        Displacement record [m].
    rest_window : (int, int)
        Python half-open sample window ``[start, stop)`` of the unloaded rest level
        (Appendix E: ``b1:e1``; convert Matlab windows with :func:`matlab_window`).
    load_windows : sequence of (int, int)
        One window per load step.
    loads_n : array_like
        The load of each step [N], > 0, same length as ``load_windows`` (for calibration
        masses, their weights :func:`weight_n`).

    Returns
    -------
    SteppedLoadStiffness
        Per-step stiffness, the two means of Appendix E and the least-squares stiffness.

    Raises
    ------
    EstimationError
        If a load window shows no deflection, or the deflections do not grow with the
        loads (e.g. a record clipped at the end of the sensor's range).
    """
    x = signal_array("displacement_m", displacement_m, min_samples=2)
    loads = np.asarray(loads_n, dtype=float).ravel()
    if loads.size < 1 or np.any(~np.isfinite(loads)) or np.any(loads <= 0.0):
        raise ValueError(f"loads_n must be one or more finite loads > 0 N, got {loads_n!r}")
    if len(load_windows) != loads.size:
        raise ValueError(
            f"load_windows must have one window per load: {len(load_windows)} windows for {loads.size} loads"
        )
    rest = x[sample_window("rest_window", rest_window, x.size)].mean()
    deflections = np.array(
        [abs(x[sample_window(f"load_windows[{i}]", w, x.size)].mean() - rest) for i, w in enumerate(load_windows)]
    )
    if np.any(deflections <= 0.0):
        raise EstimationError(
            "displacement_m shows no deflection for at least one load "
            "window (check load_windows, or whether the record is clipped)"
        )
    stiffness = loads / deflections
    if loads.size >= 2 and np.ptp(loads) > 0.0:
        compliance, offset = np.polyfit(loads, deflections, 1)
    else:  # one distinct load: the line must go through the origin
        compliance, offset = float(np.sum(loads * deflections) / np.sum(loads**2)), 0.0
    # A flat record (clipped) fits a slope of rounding size, of either sign: not growing.
    if compliance <= 1e-9 * float(np.max(deflections)) / float(np.max(loads)):
        raise EstimationError(
            "the deflections do not grow with loads_n (least-squares "
            f"compliance {float(compliance):.3g} m/N); is the record clipped "
            "at the end of the sensor's range?"
        )
    return SteppedLoadStiffness(
        loads_n=loads,
        deflections_m=deflections,
        stiffness_per_step_n_per_m=stiffness,
        mean_stiffness_n_per_m=float(stiffness.mean()),
        mean_compliance_stiffness_n_per_m=float(1.0 / np.mean(deflections / loads)),
        least_squares_stiffness_n_per_m=float(1.0 / compliance),
        least_squares_offset_m=float(offset),
    )


# --------------------------------------------------------------------------------------
# spectrum
# --------------------------------------------------------------------------------------
def single_sided_amplitude_spectrum(signal_m, sampling_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum as in the thesis's Appendix E lines 83-88.

    ``P2 = |fft(y)/L|``; ``P1 = P2(1:L/2+1)``; ``P1(2:end-1) = 2*P1(2:end-1)``;
    ``f = Fs*(0:L/2)/L``. For an even length this is reproduced exactly. For an odd length
    (where the Matlab index L/2+1 is not an integer) the spectrum has
    ``(L+1)/2`` bins and every bin but DC is doubled, since there is no Nyquist bin.
    A sinusoid of amplitude A that falls on a bin shows as A.

    Parameters
    ----------
    signal_m : array_like
        Uniformly sampled signal (no mean removal is done here; Appendix E subtracts the
        record mean first, line 73).
    sampling_hz : float
        Sampling frequency [Hz], > 0.

    Returns
    -------
    frequency_hz, amplitude : ndarray
        Bin frequencies ``k * Fs / L`` [Hz] and single-sided amplitudes (signal units).
    """
    x = signal_array("signal_m", signal_m, min_samples=2)
    sampling_hz = positive("sampling_hz", sampling_hz)
    n = x.size
    amplitude = np.abs(np.fft.rfft(x)) / n  # = P2(1 : floor(L/2)+1)
    if n % 2 == 0:
        amplitude[1:-1] *= 2.0  # DC and Nyquist stay single
    else:
        amplitude[1:] *= 2.0  # no Nyquist bin for odd L
    frequency_hz = sampling_hz * np.arange(amplitude.size) / n
    return frequency_hz, amplitude


def _interpolated_peak(index: int, amplitude: np.ndarray, interpolation: str) -> float:
    """Fractional bin offset in (-0.5, 0.5) of a peak by a three-point parabola."""
    if interpolation == "none" or index == 0 or index == amplitude.size - 1:
        return 0.0
    a, b, c = amplitude[index - 1], amplitude[index], amplitude[index + 1]
    if interpolation == "log-parabolic":
        tiny = np.finfo(float).tiny
        a, b, c = np.log(max(a, tiny)), np.log(max(b, tiny)), np.log(max(c, tiny))
    denominator = a - 2.0 * b + c
    if denominator >= 0.0:  # flat or not a maximum: keep the bin
        return 0.0
    return float(np.clip(0.5 * (a - c) / denominator, -0.5, 0.5))


def _check_peak_options(interpolation: str, padding_factor) -> None:
    if interpolation not in _INTERPOLATIONS:
        raise ValueError(f"interpolation must be one of {_INTERPOLATIONS}, got {interpolation!r}")
    if int(padding_factor) != padding_factor or not 1 <= padding_factor <= 1024:
        raise ValueError(f"padding_factor must be an integer in 1..1024, got {padding_factor!r}")


def spectrum_peak_hz(
    signal_m,
    sampling_hz: float,
    interpolation: str = "parabolic",
    frequency_range_hz: Sequence[float] | None = None,
    remove_mean: bool = True,
    padding_factor: int = 1,
) -> float:
    """Frequency of the highest peak of the single-sided amplitude spectrum [Hz].

    With ``interpolation="none"`` this is Appendix E's estimate (lines 96-97: the bin with
    the largest amplitude), quantised to ``sampling_hz / L`` so that its error against the
    peak of the underlying continuous spectrum is bounded by one bin, ``Fs/L``
    (half a bin for a steady sinusoid). ``"parabolic"`` fits a parabola through the peak bin
    and its two neighbours; ``"log-parabolic"`` does so on the logarithm of the amplitude
    (exact for a Gaussian peak).

    For a free decay ``A exp(-zeta w_n t) cos(w_d t)`` the continuous amplitude spectrum peaks
    near the damped frequency, within a fraction ``zeta**2`` of the undamped natural
    frequency (0.13 % for zeta = 3.6 %).

    Parameters
    ----------
    signal_m : array_like
        Uniformly sampled record, at least :data:`MIN_SIGNAL_SAMPLES` samples.
    sampling_hz : float
        Sampling frequency [Hz], > 0.
    interpolation : {"none", "parabolic", "log-parabolic"}
        Peak interpolation.
    frequency_range_hz : (float, float), optional
        Search only bins in ``[low, high]`` Hz. Default: all bins above DC.
    remove_mean : bool
        Subtract the record mean first, as Appendix E line 73 does.
    padding_factor : int
        Zero-pad the record to ``padding_factor`` times its length before the FFT (>= 1;
        1 = Appendix E). Padding samples the same spectrum more densely; with a factor of
        8 and interpolation the peak of the record's spectrum is found to a small fraction
        of ``Fs/L``. Without padding, three-point interpolation can still be biased by up
        to about 0.2 bins for a lightly damped record that has not decayed by its end (the
        peak is then neither parabolic nor Gaussian): 0.7 % at 2 Hz on a 12 s record.

    Returns
    -------
    float
        Peak frequency [Hz].
    """
    _check_peak_options(interpolation, padding_factor)
    x = signal_array("signal_m", signal_m)
    if remove_mean:
        x = x - x.mean()
    if padding_factor > 1:
        x = np.concatenate([x, np.zeros((int(padding_factor) - 1) * x.size)])
    frequency_hz, amplitude = single_sided_amplitude_spectrum(x, sampling_hz)
    if frequency_range_hz is None:
        candidates = np.arange(1, amplitude.size)
    else:
        low, high = value_span("frequency_range_hz", frequency_range_hz)
        candidates = np.flatnonzero((frequency_hz >= low) & (frequency_hz <= high))
        if candidates.size == 0:
            raise ValueError(
                f"frequency_range_hz {tuple(frequency_range_hz)!r} contains "
                f"no spectral bin (bins 0..{frequency_hz[-1]:g} Hz, "
                f"step {frequency_hz[1]:g} Hz)"
            )
    index = int(candidates[np.argmax(amplitude[candidates])])
    bin_hz = sampling_hz / x.size
    return float((index + _interpolated_peak(index, amplitude, interpolation)) * bin_hz)


def spectrum_peaks_hz(
    signal_m,
    sampling_hz: float,
    n_peaks: int,
    interpolation: str = "log-parabolic",
    frequency_range_hz: Sequence[float] | None = None,
    min_separation_hz: float | None = None,
    padding_factor: int = 8,
) -> np.ndarray:
    """Frequencies of the ``n_peaks`` highest local maxima of the spectrum [Hz].

    Used to start multi-mode fits; the record (mean removed) is zero-padded to
    ``padding_factor`` times its length, and peaks closer than ``min_separation_hz``
    (default four bins of the unpadded record, ``4 Fs/L``) to a higher one are skipped.
    Returned in descending order of amplitude.

    Parameters
    ----------
    signal_m : array
        The record [m].
    sampling_hz : float
        Sampling rate [Hz].
    n_peaks : int
        Peaks wanted (>= 1).
    interpolation : {"none", "parabolic", "log-parabolic"}
        How a peak is placed between bins.
    frequency_range_hz : (float, float), optional
        Only peaks in this band [Hz].
    min_separation_hz : float, optional
        Closest accepted distance to a higher peak [Hz] (default four bins).
    padding_factor : int
        Zero padding, as a multiple of the record's length (1..1024).
    """
    if int(n_peaks) != n_peaks or n_peaks < 1:
        raise ValueError(f"n_peaks must be an integer >= 1, got {n_peaks!r}")
    _check_peak_options(interpolation, padding_factor)
    x = signal_array("signal_m", signal_m)
    separation = (
        4 * sampling_hz / x.size if min_separation_hz is None else positive("min_separation_hz", min_separation_hz)
    )
    x = np.concatenate([x - x.mean(), np.zeros((int(padding_factor) - 1) * x.size)])
    frequency_hz, amplitude = single_sided_amplitude_spectrum(x, sampling_hz)
    bin_hz = sampling_hz / x.size
    low, high = (
        (bin_hz / 2, np.inf) if frequency_range_hz is None else value_span("frequency_range_hz", frequency_range_hz)
    )
    maxima, _ = sps.find_peaks(amplitude)
    maxima = maxima[(frequency_hz[maxima] >= low) & (frequency_hz[maxima] <= high)]
    chosen: list[float] = []
    for index in maxima[np.argsort(amplitude[maxima])[::-1]]:
        f = (index + _interpolated_peak(int(index), amplitude, interpolation)) * bin_hz
        if all(abs(f - other) >= separation for other in chosen):
            chosen.append(float(f))
        if len(chosen) == n_peaks:
            break
    if len(chosen) < n_peaks:
        raise EstimationError(
            f"n_peaks={n_peaks} but the spectrum has only {len(chosen)} separated local maxima in the search range"
        )
    return np.array(chosen)


# --------------------------------------------------------------------------------------
# damping: an envelope whose rate is a factor times the peak frequency in hertz
# --------------------------------------------------------------------------------------
def hertz_envelope(time_s, initial_amplitude_m: float, envelope_zeta: float, peak_frequency_hz: float) -> np.ndarray:
    """``B exp(-envelope_zeta f_peak t)`` with ``f_peak`` in hertz.

    The thesis's Appendix E draws this curve (line 108, ``fit = B*exp(-zeta*omega_displ*t)``
    with ``omega_displ`` the spectral peak in hertz), so its ``zeta`` is not a damping
    ratio; see :func:`damping_ratio_from_envelope_zeta`.

    Parameters
    ----------
    time_s : array
        Times [s].
    initial_amplitude_m : float
        Envelope at t = 0, B [m].
    envelope_zeta : float
        The thesis's decay parameter [-] (decay rate envelope_zeta * f_peak [1/s]).
    peak_frequency_hz : float
        Frequency of the spectrum's peak, f_peak [Hz].
    """
    t = np.asarray(time_s, dtype=float)
    non_negative("envelope_zeta", envelope_zeta)
    positive("peak_frequency_hz", peak_frequency_hz)
    return float(initial_amplitude_m) * np.exp(-envelope_zeta * peak_frequency_hz * t)


def damping_ratio_from_envelope_zeta(envelope_zeta: float, peak_at_damped_frequency: bool = True) -> float:
    """Physical damping ratio of a decay matched by :func:`hertz_envelope`.

    The envelope decays at the rate ``envelope_zeta * f_peak`` [1/s]; a free decay decays
    at ``zeta * omega_n = zeta * 2 pi f_n``. Equal rates give
    ``zeta = envelope_zeta * f_peak / (2 pi f_n)``. With the peak at the damped frequency
    ``f_peak = f_n sqrt(1 - zeta**2)`` this is ``zeta / sqrt(1 - zeta**2) = a`` with
    ``a = envelope_zeta / (2 pi)``, i.e. ``zeta = a / sqrt(1 + a**2)``; with
    ``peak_at_damped_frequency=False`` (``f_peak = f_n``) simply ``zeta = a``.
    An envelope ``zeta`` of 0.16 is a damping ratio of 0.02546 (2.55 %), not 16 %.

    Parameters
    ----------
    envelope_zeta : float
        The decay parameter of :func:`hertz_envelope` [-].
    peak_at_damped_frequency : bool
        The peak is at the damped frequency (True) or at the natural one.
    """
    a = non_negative("envelope_zeta", envelope_zeta) / (2.0 * np.pi)
    return float(a / np.sqrt(1.0 + a * a)) if peak_at_damped_frequency else float(a)


def envelope_zeta_for_damping_ratio(damping_ratio: float, peak_at_damped_frequency: bool = True) -> float:
    """The ``envelope_zeta`` of :func:`hertz_envelope` that matches a decay of
    ``damping_ratio``.

    Inverse of :func:`damping_ratio_from_envelope_zeta`: ``2 pi zeta / sqrt(1 - zeta^2)``
    (or ``2 pi zeta``), e.g. 2.6 % -> 0.1635.

    Parameters
    ----------
    damping_ratio : float
        The physical damping ratio [-].
    peak_at_damped_frequency : bool
        The peak is at the damped frequency (True) or at the natural one.
    """
    zeta = float(damping_ratio)
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"damping_ratio must be in [0, 1), got {damping_ratio!r}")
    return float(2 * np.pi * zeta / np.sqrt(1 - zeta * zeta)) if peak_at_damped_frequency else float(2 * np.pi * zeta)


@dataclass(frozen=True)
class HertzEnvelope:
    """Result of :func:`hertz_envelope_damping`.

    Attributes
    ----------
    envelope_zeta : float
        The ``envelope_zeta`` of :func:`hertz_envelope` that best matches the maxima (what
        one would type into the thesis's Appendix E, its ``zeta``).
    damping_ratio : float
        The physical damping ratio it stands for, about ``envelope_zeta / (2 pi)``
        (:func:`damping_ratio_from_envelope_zeta`).
    peak_frequency_hz : float
        The raw highest spectral bin [Hz] (Appendix E's ``omega_displ``).
    initial_amplitude_m : float
        The largest sample of the mean-removed record [m] (Appendix E's ``B``).
    """

    envelope_zeta: float
    damping_ratio: float
    peak_frequency_hz: float
    initial_amplitude_m: float


def hertz_envelope_damping(signal_m, sampling_hz: float) -> HertzEnvelope:
    """The envelope method of the thesis's Appendix E, with the matching by least squares.

    As in Appendix E lines 71-111: the record mean is removed, ``B`` is the largest sample,
    the peak frequency the raw highest spectral bin in hertz, and the envelope
    ``B exp(-zeta f_peak t)`` starts at ``t = 0``. Instead of typing ``zeta`` until the
    curve lies on the peaks, ``zeta`` is chosen to minimise the squared distance between
    the envelope and the maxima (``scipy.optimize.minimize_scalar``); the damping ratio is
    then about ``zeta / (2 pi)`` (:func:`damping_ratio_from_envelope_zeta`).

    Parameters
    ----------
    signal_m : array
        A free-decay record [m].
    sampling_hz : float
        Sampling rate [Hz].

    Raises
    ------
    EstimationError
        If the record has fewer than 3 maxima.
    """
    x = signal_array("signal_m", signal_m)
    sampling_hz = positive("sampling_hz", sampling_hz)
    y = x - x.mean()
    peak_hz = spectrum_peak_hz(y, sampling_hz, interpolation="none", remove_mean=False)
    b = float(y.max())
    maxima, _ = sps.find_peaks(y, distance=max(1, int(0.6 * sampling_hz / peak_hz)))
    if maxima.size < 3:
        raise EstimationError(f"signal_m has only {maxima.size} maxima; at least 3 are needed for an envelope")
    t = maxima / sampling_hz
    values = y[maxima]

    def mismatch(envelope_zeta: float) -> float:
        return float(np.sum((values - b * np.exp(-envelope_zeta * peak_hz * t)) ** 2))

    best = optimize.minimize_scalar(mismatch, bounds=(0.0, 20.0), method="bounded", options={"xatol": 1e-7})
    envelope_zeta = float(best.x)
    return HertzEnvelope(
        envelope_zeta=envelope_zeta,
        damping_ratio=damping_ratio_from_envelope_zeta(envelope_zeta),
        peak_frequency_hz=peak_hz,
        initial_amplitude_m=b,
    )


# --------------------------------------------------------------------------------------
# damping: logarithmic decrement over many cycles
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LogDecrementResult:
    """Result of :func:`damping_from_log_decrement`.

    Attributes
    ----------
    damping_ratio : float
        ``delta / sqrt(4 pi^2 + delta^2)``.
    logarithmic_decrement : float
        ``delta = ln(x_i / x_{i+1})`` per full cycle, from the regression.
    decay_rate_per_s : float
        ``sigma = zeta * omega_n`` [1/s].
    damped_frequency_hz, natural_frequency_hz : float
        From the regression of extremum times on half-cycle numbers [Hz].
    extremum_times_s, extremum_amplitudes_m : ndarray
        The extrema used (maxima and minima, amplitudes as absolute values).
    cycle_numbers : ndarray
        Cycle number of each extremum counted from the first one used (extrema of the
        opposite sign to the first one sit at half-integers).
    """

    damping_ratio: float
    logarithmic_decrement: float
    decay_rate_per_s: float
    damped_frequency_hz: float
    natural_frequency_hz: float
    extremum_times_s: np.ndarray
    extremum_amplitudes_m: np.ndarray
    cycle_numbers: np.ndarray


def bandpass(signal_m, sampling_hz: float, band_hz: Sequence[float], order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth band-pass (``scipy.signal.sosfiltfilt``).

    A free decay ``exp(-sigma t) cos(w_d t)`` inside the pass band keeps its decay rate and
    frequency (the filter multiplies it by H(-sigma + i w_d)) away from the record ends.

    Parameters
    ----------
    signal_m : array
        The record [m].
    sampling_hz : float
        Sampling rate [Hz].
    band_hz : (float, float)
        Pass band [Hz], below the Nyquist frequency.
    order : int
        Order of the Butterworth filter.
    """
    x = signal_array("signal_m", signal_m)
    sampling_hz = positive("sampling_hz", sampling_hz)
    low, high = value_span("band_hz", band_hz)
    if low <= 0.0 or high >= sampling_hz / 2:
        raise ValueError(
            f"band_hz must satisfy 0 < low < high < sampling_hz/2 = {sampling_hz / 2:g} Hz, got {tuple(band_hz)!r}"
        )
    if int(order) != order or order < 1:
        raise ValueError(f"order must be an integer >= 1, got {order!r}")
    sos = sps.butter(int(order), [low, high], btype="bandpass", fs=sampling_hz, output="sos")
    return sps.sosfiltfilt(sos, x)


def _local_extremum(x: np.ndarray, index: int, omega_per_sample: float, half_width: int) -> tuple[float, float] | None:
    """Position and amplitude of an extremum from a local sinusoid fit.

    Over the half period ``index +- half_width`` samples, ``x ~ a cos(w k) + b sin(w k)``
    (``k`` relative to ``index``, ``w`` the expected frequency) is solved by linear least
    squares; the amplitude is ``hypot(a, b)`` and the extremum lies at
    ``index + atan2(b, a) / w``. Using the whole half period averages noise and
    quantisation; the envelope's decay across the window biases all amplitudes by the same
    factor, which cancels in the decrement. None if the window leaves the record or the
    fitted sinusoid has no maximum near ``index`` (a noise peak).
    """
    start, stop = index - half_width, index + half_width + 1
    if start < 0 or stop > x.size:
        return None
    k = np.arange(-half_width, half_width + 1) * omega_per_sample
    basis = np.column_stack([np.cos(k), np.sin(k)])
    (a, b), *_ = np.linalg.lstsq(basis, x[start:stop], rcond=None)
    if a <= 0.0:
        return None
    return float(index + np.arctan2(b, a) / omega_per_sample), float(np.hypot(a, b))


def damping_from_log_decrement(
    signal_m,
    sampling_hz: float,
    *,
    regress_on: str = "time",
    band_hz: Sequence[float] | None = None,
    frequency_hz: float | None = None,
    max_amplitude_fraction: float = 1.0,
    min_amplitude_fraction: float = 0.05,
    skip_cycles: float | None = None,
    refine_extrema: bool = True,
) -> LogDecrementResult:
    """Damping ratio from the logarithmic decrement over many cycles.

    The record mean is removed (Appendix E line 73), optionally the record is band-passed
    around one mode, and the maxima and minima are located (``scipy.signal.find_peaks``
    with a minimum spacing of 0.6 periods of the spectral peak). Each extremum is refined by
    a least-squares sinusoid over the half period around it (:func:`_local_extremum`),
    which averages noise and quantisation; extrema closer than a quarter period to the
    record ends, and noise peaks where the local sinusoid has no extremum, are dropped.
    Using maxima and minima together cancels a residual offset to first order. The
    extrema between ``max_amplitude_fraction`` and ``min_amplitude_fraction`` of the largest
    one (after ``skip_cycles`` cycles, up to the first one below the lower limit) are kept,
    and ``ln|x_i|`` is regressed, weighted by ``|x_i|`` (additive noise of constant
    standard deviation s gives ``ln|x_i|`` the standard deviation ``s/|x_i|``),

    * on the extremum time (``regress_on="time"``): slope ``-sigma``, and
      ``delta = sigma T_d`` with ``T_d`` from the regression of the times on the half-cycle
      numbers, or
    * on the cycle number (``regress_on="cycle"``): slope ``-delta`` directly.

    Then ``zeta = delta / sqrt(4 pi^2 + delta^2)``.

    Parameters
    ----------
    signal_m : array_like
        Free-decay record, at least :data:`MIN_SIGNAL_SAMPLES` samples.
    sampling_hz : float
        Sampling frequency [Hz], > 0.
    regress_on : {"time", "cycle"}
        Regressor of ``ln|x_i|``.
    band_hz : (float, float), optional
        Band-pass the record first (:func:`bandpass`) to isolate one mode.
    frequency_hz : float, optional
        Expected oscillation frequency [Hz] (sets the peak spacing and refinement window;
        the half-cycle count between neighbouring extrema is rounded from it); default:
        the spectral peak (log-parabolic interpolation, zero-padded 8 times).
    max_amplitude_fraction, min_amplitude_fraction : float
        Amplitude window of the extrema kept, ``0 < min < max <= 1``.
    skip_cycles : float, optional
        Ignore extrema during the first ``skip_cycles`` periods, >= 0. Default: 0 without
        ``band_hz``; with it, the periods in four time constants of the band-pass's
        slowest pole, ``4 / (pi B sin(pi/8))`` for the 4th-order Butterworth of bandwidth
        ``B`` [Hz]: the filter's start-up transient would otherwise bias the decrement
        (+0.15 percentage points seen at 3.01 Hz / 2.6 % with a 0.75-1.2 f band and 2
        skipped cycles; within 0.04 after 8).
    refine_extrema : bool
        Refine each extremum with the local sinusoid fit (otherwise take the raw sample,
        as one would read peaks off a plot).

    Returns
    -------
    LogDecrementResult
    """
    if regress_on not in ("time", "cycle"):
        raise ValueError(f"regress_on must be 'time' or 'cycle', got {regress_on!r}")
    x = signal_array("signal_m", signal_m)
    sampling_hz = positive("sampling_hz", sampling_hz)
    if not 0.0 < min_amplitude_fraction < max_amplitude_fraction <= 1.0:
        raise ValueError(
            "amplitude fractions must satisfy 0 < min_amplitude_fraction < "
            f"max_amplitude_fraction <= 1, got {min_amplitude_fraction!r}, "
            f"{max_amplitude_fraction!r}"
        )
    x = x - x.mean()
    if band_hz is not None:
        x = bandpass(x, sampling_hz, band_hz)
    if frequency_hz is None:
        frequency_hz = spectrum_peak_hz(x, sampling_hz, "log-parabolic", frequency_range_hz=band_hz, padding_factor=8)
    frequency_hz = positive("frequency_hz", frequency_hz)
    if frequency_hz >= sampling_hz / 2:
        raise ValueError(f"frequency_hz must be below sampling_hz/2 = {sampling_hz / 2:g} Hz, got {frequency_hz!r}")
    if skip_cycles is None:
        if band_hz is None:
            skip_cycles = 0.0
        else:
            bandwidth_hz = float(band_hz[1]) - float(band_hz[0])
            skip_cycles = 4.0 * frequency_hz / (np.pi * bandwidth_hz * np.sin(np.pi / 8))
    skip_cycles = non_negative("skip_cycles", skip_cycles)
    period_samples = sampling_hz / frequency_hz
    distance = max(1, int(0.6 * period_samples))
    half_width = max(1, int(round(period_samples / 4)))
    omega_per_sample = 2.0 * np.pi / period_samples
    maxima, _ = sps.find_peaks(x, distance=distance)
    minima, _ = sps.find_peaks(-x, distance=distance)
    indices = np.concatenate([maxima, minima])
    signs = np.concatenate([np.ones(maxima.size), -np.ones(minima.size)])
    order = np.argsort(indices)
    indices, signs = indices[order], signs[order]
    found_times: list[float] = []
    found_amplitudes: list[float] = []
    kept_signs: list[float] = []
    for index, sign in zip(indices, signs):
        if refine_extrema:
            refined = _local_extremum(sign * x, int(index), omega_per_sample, half_width)
            if refined is None:
                continue
            position, value = refined
        else:
            position, value = float(index), float(sign * x[index])
        found_times.append(position / sampling_hz)
        found_amplitudes.append(value)
        kept_signs.append(sign)
    times, amplitudes, signs = np.array(found_times), np.array(found_amplitudes), np.array(kept_signs)
    keep = (times >= skip_cycles / frequency_hz) & (amplitudes > 0)
    times, amplitudes, signs = times[keep], amplitudes[keep], signs[keep]
    if amplitudes.size:
        largest = amplitudes.max()
        start = int(np.argmax(amplitudes <= max_amplitude_fraction * largest))
        below = np.flatnonzero(amplitudes[start:] < min_amplitude_fraction * largest)
        stop = start + (int(below[0]) if below.size else amplitudes.size - start)
        times, amplitudes, signs = times[start:stop], amplitudes[start:stop], signs[start:stop]
    if amplitudes.size < 4:
        raise EstimationError(
            f"signal_m has only {amplitudes.size} usable extrema between "
            f"{min_amplitude_fraction:g} and {max_amplitude_fraction:g} of the "
            "largest one; at least 4 are needed (longer record, lower "
            "min_amplitude_fraction or a band_hz around the mode)"
        )
    steps = np.rint(np.diff(times) * 2.0 * frequency_hz)
    half_cycles = np.concatenate([[0.0], np.cumsum(steps)])
    if np.any(steps <= 0):
        raise EstimationError(
            "extrema are not separated by half periods of frequency_hz "
            f"= {frequency_hz:g} Hz; give band_hz or frequency_hz"
        )
    cycles = half_cycles / 2.0
    period_s = 2.0 * np.polyfit(half_cycles, times, 1)[0]
    log_amplitude = np.log(amplitudes)
    # weighted least squares: additive noise of std s gives ln|x_i| the std s/|x_i|
    weights = amplitudes / amplitudes.max()
    if regress_on == "time":
        sigma = -np.polyfit(times, log_amplitude, 1, w=weights)[0]
        delta = sigma * period_s
    else:
        delta = -np.polyfit(cycles, log_amplitude, 1, w=weights)[0]
        sigma = delta / period_s
    if delta <= 0.0:
        raise EstimationError(f"the extrema of signal_m do not decay (logarithmic decrement {delta:.3g} <= 0)")
    zeta = delta / np.sqrt(4.0 * np.pi**2 + delta**2)
    damped_hz = 1.0 / period_s
    return LogDecrementResult(
        damping_ratio=float(zeta),
        logarithmic_decrement=float(delta),
        decay_rate_per_s=float(sigma),
        damped_frequency_hz=float(damped_hz),
        natural_frequency_hz=float(damped_hz / np.sqrt(1.0 - zeta**2)),
        extremum_times_s=times,
        extremum_amplitudes_m=amplitudes,
        cycle_numbers=cycles,
    )


# --------------------------------------------------------------------------------------
# damping: least-squares damped-sine fit
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DampedSineFit:
    """Result of :func:`fit_damped_sines`; arrays hold one entry per mode.

    The fitted model is ``offset + sum_k A_k exp(-zeta_k w_k t) cos(w_k sqrt(1-zeta_k^2) t
    + phi_k)`` with ``w_k = 2 pi f_k`` and ``t = 0`` at the first sample.

    Parameters
    ----------
    natural_frequency_hz : array
        Natural frequency f_k of each mode [Hz].
    damping_ratio : array
        Damping ratio zeta_k of each mode [-].
    amplitude_m : array
        Amplitude A_k of each mode [m].
    phase_rad : array
        Phase phi_k of each mode [rad].
    offset_m : float
        Constant offset [m].
    residual_rms_m : float
        RMS of the fit's residual [m].
    """

    natural_frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    amplitude_m: np.ndarray
    phase_rad: np.ndarray
    offset_m: float
    residual_rms_m: float

    @property
    def damped_frequency_hz(self) -> np.ndarray:
        """``f_n sqrt(1 - zeta^2)`` per mode [Hz]."""
        return self.natural_frequency_hz * np.sqrt(1.0 - self.damping_ratio**2)


def _mode_basis(t: np.ndarray, frequency_hz: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    columns = [np.ones_like(t)]
    for f, z in zip(frequency_hz, zeta):
        omega = 2.0 * np.pi * f
        decay = np.exp(-z * omega * t)
        omega_d = omega * np.sqrt(1.0 - z * z)
        columns += [decay * np.cos(omega_d * t), decay * np.sin(omega_d * t)]
    return np.column_stack(columns)


def fit_damped_sines(
    signal_m,
    sampling_hz: float,
    n_modes: int = 1,
    *,
    initial_frequency_hz: Sequence[float] | None = None,
    initial_damping_ratio: Sequence[float] | None = None,
    frequency_range_hz: Sequence[float] | None = None,
) -> DampedSineFit:
    """Least-squares fit of ``n_modes`` exponentially damped sinusoids plus an offset.

    Variable projection: for trial natural frequencies and damping ratios the amplitudes,
    phases and offset enter linearly and are solved by linear least squares, and
    ``scipy.optimize.least_squares`` (trust-region reflective, bounded) adjusts only the
    ``2 n_modes`` nonlinear parameters. Starting values: the ``n_modes`` highest spectral
    peaks (:func:`spectrum_peaks_hz`) and, per mode, the logarithmic decrement of the
    record band-passed to +-25 % around the peak (falling back to 2 %).

    Parameters
    ----------
    signal_m : array_like
        Free-decay record, at least :data:`MIN_SIGNAL_SAMPLES` samples.
    sampling_hz : float
        Sampling frequency [Hz], > 0.
    n_modes : int
        Number of damped sinusoids, >= 1.
    initial_frequency_hz, initial_damping_ratio : sequence of float, optional
        Starting values (one per mode) instead of the automatic ones.
    frequency_range_hz : (float, float), optional
        Spectral search range for the automatic starting frequencies.

    Returns
    -------
    DampedSineFit
        Modes sorted by natural frequency.
    """
    x = signal_array("signal_m", signal_m)
    sampling_hz = positive("sampling_hz", sampling_hz)
    if int(n_modes) != n_modes or n_modes < 1:
        raise ValueError(f"n_modes must be an integer >= 1, got {n_modes!r}")
    n_modes = int(n_modes)
    nyquist = sampling_hz / 2
    if initial_frequency_hz is None:
        f0 = spectrum_peaks_hz(x, sampling_hz, n_modes, frequency_range_hz=frequency_range_hz)
    else:
        f0 = np.asarray(initial_frequency_hz, dtype=float).ravel()
        if f0.size != n_modes or np.any(~(f0 > 0)) or np.any(f0 >= nyquist):
            raise ValueError(
                f"initial_frequency_hz must hold {n_modes} frequencies in "
                f"(0, {nyquist:g}) Hz, got {initial_frequency_hz!r}"
            )
    if initial_damping_ratio is None:
        z0_list: list[float] = []
        for f in f0:
            band = (0.75 * f, min(1.25 * f, 0.95 * nyquist))
            try:
                z = damping_from_log_decrement(
                    x, sampling_hz, band_hz=band, frequency_hz=f, min_amplitude_fraction=0.1
                ).damping_ratio
            except EstimationError:
                z = 0.02
            z0_list.append(float(np.clip(z, 1e-4, 0.5)))
        z0 = np.array(z0_list)
    else:
        z0 = np.asarray(initial_damping_ratio, dtype=float).ravel()
        if z0.size != n_modes or np.any(~((z0 > 0) & (z0 < 1))):
            raise ValueError(
                f"initial_damping_ratio must hold {n_modes} values in (0, 1), got {initial_damping_ratio!r}"
            )
    t = np.arange(x.size) / sampling_hz
    scale = float(np.max(np.abs(x - x.mean()))) or 1.0
    y = x / scale

    def residual(p: np.ndarray) -> np.ndarray:
        basis = _mode_basis(t, p[:n_modes], p[n_modes:])
        coefficients, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return basis @ coefficients - y

    p0 = np.concatenate([f0, z0])
    lower = np.concatenate([np.full(n_modes, 1e-6), np.full(n_modes, 1e-6)])
    upper = np.concatenate([np.full(n_modes, nyquist), np.full(n_modes, 0.95)])
    p0 = np.clip(p0, lower * 1.0001, upper * 0.9999)
    solution = optimize.least_squares(
        residual, p0, bounds=(lower, upper), x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000
    )
    frequency, zeta = solution.x[:n_modes], solution.x[n_modes:]
    basis = _mode_basis(t, frequency, zeta)
    coefficients, *_ = np.linalg.lstsq(basis, y, rcond=None)
    coefficients = coefficients * scale
    cos_part, sin_part = coefficients[1::2], coefficients[2::2]
    amplitude = np.hypot(cos_part, sin_part)
    phase = np.arctan2(-sin_part, cos_part)
    order = np.argsort(frequency)
    return DampedSineFit(
        natural_frequency_hz=frequency[order],
        damping_ratio=zeta[order],
        amplitude_m=amplitude[order],
        phase_rad=phase[order],
        offset_m=float(coefficients[0]),
        residual_rms_m=float(np.sqrt(np.mean(solution.fun**2)) * scale),
    )
