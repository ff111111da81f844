"""The measurement processing of thesis section 3.1 and Appendix E, on SYNTHETIC records.

The thesis measured the free vibration of the stand with a laser triangulation sensor
(optoNCDT ILD 1402-5, Appendix D) read by a 12-bit National Instruments DAQ at 1 kHz
(section 3.1), and processed the records with the Matlab m-file of Appendix E: stiffness
from stepped static loads (lines 28-68), a single-sided amplitude spectrum whose highest bin
is the eigenfrequency (lines 82-98), and an exponential envelope drawn with a damping value
typed in by hand (lines 100-111). The measured records are not available, so this module
records the model itself with a simulated sensor set up as section 3.1 describes
(:func:`laser_sensor`, :func:`release_record`, :func:`staircase_record`) and tabulates what
the script's way and the more robust estimators of :mod:`microscope_support.signals.laser`
recover against the model's known values (:func:`dynamic_estimator_table`,
:func:`release_estimator_table`, :func:`stiffness_estimator_table`). The records are
SYNTHETIC: made by the model, not measured.

Appendix E's script values are kept here (``SCRIPT_*``); those the data files hold
(``C_disp``, the offset, ``Fs``) are read from ``data/thesis/scalar_results.csv``.

Errata of section 3.1 and Appendix E
------------------------------------
1. Laser resolution (section 3.1). The thesis counts "2000 bits" between 0 and 10 V for a
   12-bit DAQ, hence 0.8 * 2000 = 1600 levels over the 5 mm range and 5 mm / 1600 =
   3.125 um ("3.1 um"). A 12-bit converter has 2**12 = 4096 levels; over a 0-10 V input
   range the 2-10 V sensor span holds 0.8 * 4096 = 3276.8 levels and the quantum is
   5 mm / 3276.8 = 1.53 um. The thesis's figure is recovered (3.05 um) only if the DAQ
   range was the bipolar -10..+10 V, which puts 2048 levels between 0 and 10 V. Either way
   the "bits" are levels (codes). See :func:`~.laser.laser_resolution_m`.
2. Voltage scale (Appendix E line 17). ``C_disp = 5/8.29`` mm/V = 0.6031 mm/V, while a 5 mm
   range over the 2-10 V output is 5 mm / 8 V = 0.625 mm/V; with the script's factor the
   displacements are 3.5 % smaller and the stiffnesses 3.6 % larger than with the nominal
   sensor scale. The offset 1.9115 V (line 18) likewise differs from the nominal 2 V
   start of the output. Neither number is explained in the thesis (they may come from a
   calibration that is not reported). See :func:`nominal_scale_m_per_v`.
3. Loads (Appendix E lines 44 and 67). The loads are typed as [2 4 6 8 10] N for masses of
   200 ... 1000 g (the variables ``d_200`` ... ``d_1000``); their weights are
   m * 9.81 m/s^2 = 1.962 ... 9.81 N, so every stiffness is 2 / 1.962 - 1 = 1.94 % too
   high. See :func:`script_load_bias`.
4. Damping (Appendix E lines 106-108). The envelope is ``B*exp(-zeta*omega_displ*t)`` with
   ``omega_displ`` the spectral peak in hertz (``f(index2)``), not in rad/s. A physical
   envelope is ``B*exp(-zeta_true*2*pi*f_n*t)``, so an envelope matched by eye gives
   ``zeta_true = zeta_script / (2*pi)`` (times sqrt(1 - zeta_true**2) when the peak sits
   at the damped frequency): the script's ``zeta = 0.16`` is a damping ratio of 2.55 %, not
   16 %. The 2.5 %-6.2 % range reported in section 3.1.2 is consistent with this
   conversion having been made, and the script's record is of the "straight" stand
   (configuration 4, directory ``straight S88``), whose model damping is 2.6 %, i.e. a
   script ``zeta`` of 2 pi 0.026 = 0.163. See
   :func:`~.laser.damping_ratio_from_envelope_zeta`.
5. Spectrum (Appendix E line 85). ``P2(1:L/2+1)`` is only a valid index for an even record
   length L; for odd L Matlab stops with a non-integer index error. The single-sided
   spectrum of an odd-length record has (L+1)/2 bins, all but DC doubled. See
   :func:`~.laser.single_sided_amplitude_spectrum`.
6. Time axis (Appendix E lines 22 and 76). ``t = linspace(0, L/1000, L)`` has the step
   L / (1000 (L-1)) instead of 1/Fs, i.e. a time axis stretched by L/(L-1) (0.01 % for a
   10 000-sample record, so harmless here), and hard-codes 1000 instead of ``Fs``.
7. Peak frequency resolution (Appendix E line 96). The highest bin is taken as the
   frequency, so the estimate lies on a grid Fs/L apart (0.083 Hz for a 12 s record, 2.8 %
   of 3 Hz) and within one bin of the spectral peak: 3.45 Hz comes out as 3.417 Hz (-1 %)
   on a 12 s record. Interpolating the peak, best after zero padding
   (:func:`~.laser.spectrum_peak_hz`), removes most of this bias.
8. Envelope with two modes (Appendix E line 101). ``B`` is the largest sample of the
   record, which includes every mode; with a second mode of 30 % amplitude the
   hand-matched envelope overstates the first mode's damping (3.3 % for 2.6 %,
   :func:`~.laser.hertz_envelope_damping`), while a band-passed log decrement does not.

Where an estimate cannot be made for a design (the record leaves the sensor's range, too
few cycles, no decay), its row is NaN and its ``note`` says why.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support._docstrings import COMMON_ENTRIES, shared_entries
from microscope_support.design import Design
from microscope_support.signals import laser
from microscope_support.signals.checks import integer_in, non_negative, positive
from microscope_support.signals.sensor import LaserSensor, damped_free_response
from microscope_support.signals.synthetic_records import (
    ReleaseRecord,
    SteppedLoadRecord,
    release_record as record_release,
    stepped_load_record,
)

__all__ = [
    "SCRIPT_LOADS_N",
    "SCRIPT_MASSES_KG",
    "SCRIPT_MATLAB_WINDOWS",
    "SCRIPT_ENVELOPE_ZETA",
    "SCRIPT_SCALE_M_PER_V",
    "SCRIPT_OFFSET_V",
    "SCRIPT_SAMPLING_HZ",
    "APPENDIX_D_RANGE_MM",
    "STAIRCASE_RAMP_S",
    "STAIRCASE_RAMP_DELAY_S",
    "STAIRCASE_TAIL_S",
    "SYNTHETIC_CONFIGURATION",
    "script_windows",
    "script_load_bias",
    "script_volts_to_displacement_m",
    "nominal_scale_m_per_v",
    "laser_sensor",
    "release_record",
    "staircase_record",
    "dynamic_estimator_table",
    "release_estimator_table",
    "single_mode_envelope_error_pp",
    "stiffness_estimator_table",
    "ESTIMATE_COLUMNS",
]

_documented = shared_entries(
    **COMMON_ENTRIES,
    configuration="configuration : int\n    A configuration of Table 2.1 (default 4).",
    sensor="sensor : LaserSensor, optional\n    The synthetic sensor (default :func:`laser_sensor`).",
    release_record="record : ReleaseRecord\n    A release record (:func:`release_record`).",
)

#: Appendix E lines 44 and 67: the loads as typed in the script [N].
SCRIPT_LOADS_N = (2.0, 4.0, 6.0, 8.0, 10.0)
#: Appendix E lines 37-41: the masses the loads stand for (d_200 ... d_1000) [kg].
SCRIPT_MASSES_KG = (0.2, 0.4, 0.6, 0.8, 1.0)
#: Appendix E lines 29-34: Matlab (1-based, inclusive) sample windows b:e; the first is the
#: rest window, the others one per load step.
SCRIPT_MATLAB_WINDOWS = ((1, 4500), (5500, 8100), (9300, 11700), (12700, 14500), (16400, 17800), (20080, 21620))
#: Appendix E line 106: the hand-typed envelope "damping" of the script.
SCRIPT_ENVELOPE_ZETA = 0.16
#: Appendix E line 17: the script's voltage-to-displacement factor, 5/8.29 mm/V, in m/V.
SCRIPT_SCALE_M_PER_V = data_files.scalar("laser_calibration_mm_per_v") * 1e-3
#: Appendix E line 18: the voltage subtracted before scaling [V].
SCRIPT_OFFSET_V = data_files.scalar("laser_offset_v")
#: Appendix E line 14: sampling frequency [Hz].
SCRIPT_SAMPLING_HZ = data_files.scalar("laser_sampling_hz")
#: Appendix D (Figure 7.5), datasheet of the ILD 1402-5: start and end of the measuring
#: range [mm]. Section 3.1 instead says 22.5-27.5 mm (``laser_window_*_mm``).
APPENDIX_D_RANGE_MM = (
    data_files.scalar("laser_datasheet_range_start_mm"),
    data_files.scalar("laser_datasheet_range_end_mm"),
)
#: Duration of the cubic ramp with which each mass is hung in the synthetic staircase [s]
#: (a choice: slow against the 0.33 s period, so that the stand hardly rings).
STAIRCASE_RAMP_S = 0.4
#: Time from the end of a window to the start of the next ramp [s] (a choice).
STAIRCASE_RAMP_DELAY_S = 0.1
#: Record kept after the last window of the staircase [s].
STAIRCASE_TAIL_S = 1.0
#: Configuration of the script's record: the "straight" stand (directory ``straight S88``).
SYNTHETIC_CONFIGURATION = 4

#: Columns of :func:`dynamic_estimator_table`.
ESTIMATE_COLUMNS = (
    "key",
    "estimator",
    "quantity",
    "source",
    "estimate",
    "truth",
    "unit",
    "error",
    "error_unit",
    "tolerance",
    "within_tolerance",
    "note",
)


def script_windows() -> tuple[tuple[int, int], ...]:
    """Appendix E's sample windows as Python ``[start, stop)`` (rest, then one per mass)."""
    return tuple(laser.matlab_window(b, e) for b, e in SCRIPT_MATLAB_WINDOWS)


def script_load_bias(gravity_m_per_s2: float = laser.GRAVITY_M_PER_S2) -> np.ndarray:
    """Relative stiffness error of Appendix E's typed loads, ``typed / true weight - 1``
    (erratum 3: +1.94 % for each step).

    Parameters
    ----------
    gravity_m_per_s2 : float
        Gravity of the true weights [m/s^2].
    """
    return laser.load_bias(SCRIPT_LOADS_N, SCRIPT_MASSES_KG, gravity_m_per_s2)


def script_volts_to_displacement_m(voltage_v) -> np.ndarray:
    """Appendix E lines 17-19: ``(x4 - 1.9115) * 5/8.29`` mm, here in metres.

    Parameters
    ----------
    voltage_v : array
        The laser's analogue output [V].
    """
    return laser.volts_to_displacement_m(voltage_v, SCRIPT_OFFSET_V, SCRIPT_SCALE_M_PER_V)


def _output_v() -> tuple[float, float]:
    return (data_files.scalar("laser_output_min_v"), data_files.scalar("laser_output_max_v"))


def nominal_scale_m_per_v() -> float:
    """The sensor's nominal scale: section 3.1's 5 mm range over its 2-10 V output [m/V]."""
    return laser.sensor_scale_m_per_v(data_files.scalar("laser_range_mm") * 1e-3, _output_v())


def laser_sensor(**overrides) -> LaserSensor:
    """The synthetic sensor as section 3.1 sets it up.

    The generator settings of ``data/synthetic_laser.csv`` (1 kHz, 3.1 um, 2 um noise, the
    seed); the rest position at the 25 mm stand-off, i.e. 2.5 mm into the 22.5-27.5 mm
    window of section 3.1; the 2-10 V analogue output of section 3.1. ``overrides``: any
    field of :class:`~microscope_support.signals.sensor.LaserSensor`.

    Parameters
    ----------
    **overrides
        Fields of :class:`~microscope_support.signals.sensor.LaserSensor` to change.
    """
    standoff_m = data_files.scalar("laser_standoff_mm") * 1e-3
    start_m = data_files.scalar("laser_window_start_mm") * 1e-3
    sensor = LaserSensor.from_data(equilibrium_in_range_m=standoff_m - start_m, output_v=_output_v())
    return sensor.with_settings(**overrides)


@_documented
def release_record(
    design: Design,
    configuration: int = SYNTHETIC_CONFIGURATION,
    duration_s: float | None = None,
    sensor: LaserSensor | None = None,
) -> ReleaseRecord:
    """The model's response to the thesis load (eq. 2.1.1), recorded by the synthetic laser.

    :func:`microscope_support.signals.synthetic_records.release_record` with the sensor of
    :func:`laser_sensor` and, by default, the record length of ``data/synthetic_laser.csv``.

    Parameters
    ----------
    design : Design
        The design recorded.
    %(configuration)s
    duration_s : float, optional
        Length of the record [s] (default ``data/synthetic_laser.csv``).
    %(sensor)s
    """
    sensor = laser_sensor() if sensor is None else sensor
    if duration_s is None:
        duration_s = data_files.synthetic_laser_parameters()["duration_s"]
    return record_release(design, configuration, sensor, duration_s)


@_documented
def staircase_record(
    design: Design, configuration: int = SYNTHETIC_CONFIGURATION, sensor: LaserSensor | None = None
) -> SteppedLoadRecord:
    """The model's response to Appendix E's stepped loads, recorded by the synthetic laser.

    The windows are those of Appendix E lines 29-34 (rest 1-4500, then one per mass of
    200 ... 1000 g); each 200 g is hung with a cubic ramp of :data:`STAIRCASE_RAMP_S`
    starting :data:`STAIRCASE_RAMP_DELAY_S` after the end of the previous window
    (:func:`microscope_support.signals.synthetic_records.stepped_load_record`).

    Parameters
    ----------
    design : Design
        The design recorded.
    %(configuration)s
    %(sensor)s
    """
    sensor = laser_sensor() if sensor is None else sensor
    return stepped_load_record(
        design,
        configuration,
        sensor,
        SCRIPT_MASSES_KG,
        script_windows(),
        ramp_s=STAIRCASE_RAMP_S,
        ramp_delay_s=STAIRCASE_RAMP_DELAY_S,
        tail_s=STAIRCASE_TAIL_S,
    )


def _estimate_row(
    key: str,
    estimator: str,
    quantity: str,
    estimate: float,
    truth: float,
    tolerance: float,
    source: str,
    note: str = "",
) -> dict:
    if quantity == "frequency":
        error, unit = (estimate / truth - 1) * 100, "%"
    else:
        error, unit = (estimate - truth) * 100, "pp"
    return {
        "key": key,
        "estimator": estimator,
        "quantity": quantity,
        "source": source,
        "estimate": estimate if quantity == "frequency" else estimate * 100,
        "truth": truth if quantity == "frequency" else truth * 100,
        "unit": "Hz" if quantity == "frequency" else "%",
        "error": error,
        "error_unit": unit,
        "tolerance": tolerance,
        "within_tolerance": bool(abs(error) <= tolerance),
        "note": note,
    }


def _attempt(estimate: Callable[[], object]):
    """(result, "") or (None, why) when the record does not allow the estimate."""
    try:
        return estimate(), ""
    except laser.EstimationError as error:
        return None, str(error)


#: The estimators of :func:`dynamic_estimator_table`: key, label, quantities, source.
_ESTIMATORS = (
    ("raw_bin", "spectrum: highest bin", ("frequency",), "Appendix E lines 95-97"),
    ("parabolic", "spectrum: parabolic peak", ("frequency",), "robust"),
    ("log_parabolic", "spectrum: log-parabolic peak", ("frequency",), "robust"),
    ("padded", "spectrum: log-parabolic, zero-padded x{padding}", ("frequency",), "robust"),
    ("envelope_literal", "envelope: script zeta read as damping ratio", ("damping",), "Appendix E lines 100-113"),
    ("envelope", "envelope: script zeta / 2 pi", ("damping",), "Appendix E, corrected"),
    ("logdec", "log decrement", ("frequency", "damping"), "robust"),
    ("fit1", "damped-sine fit, 1 mode", ("frequency", "damping"), "robust"),
    ("fitn", "damped-sine fit, {modes}", ("frequency", "damping"), "robust"),
)


def _check_truth(sampling_hz, natural_frequency_hz, damping_ratio) -> None:
    positive("sampling_hz", sampling_hz)
    positive("natural_frequency_hz", natural_frequency_hz)
    if not 0 <= float(damping_ratio) < 1:
        raise ValueError(f"damping_ratio must be in [0, 1), got {damping_ratio!r}")


@dataclass(frozen=True)
class _Options:
    """The options of the estimator tables (see :func:`dynamic_estimator_table`), checked."""

    padding_factor: int
    frequency_tolerance_pct: float
    damping_tolerance_pp: float
    n_fit_modes: int

    def __post_init__(self):
        non_negative("frequency_tolerance_pct", self.frequency_tolerance_pct)
        non_negative("damping_tolerance_pp", self.damping_tolerance_pp)
        integer_in("n_fit_modes", self.n_fit_modes, 1, 4)
        integer_in("padding_factor", self.padding_factor, 1, 1024)

    def label(self, label: str) -> str:
        """An estimator's label of :data:`_ESTIMATORS` with the padding and the modes filled in."""
        modes = f"{int(self.n_fit_modes)} mode" + ("s" if self.n_fit_modes > 1 else "")
        return label.format(padding=int(self.padding_factor), modes=modes)


def _not_defined_table(natural_frequency_hz, damping_ratio, options: _Options, note: str) -> pd.DataFrame:
    rows = []
    for key, label, quantities, source in _ESTIMATORS:
        label = options.label(label)
        for quantity in quantities:
            truth = natural_frequency_hz if quantity == "frequency" else damping_ratio
            tolerance = options.frequency_tolerance_pct if quantity == "frequency" else options.damping_tolerance_pp
            rows.append(_estimate_row(key, label, quantity, math.nan, truth, tolerance, source, note))
    return pd.DataFrame(rows, columns=list(ESTIMATE_COLUMNS))


def dynamic_estimator_table(
    signal_m,
    sampling_hz: float,
    natural_frequency_hz: float,
    damping_ratio: float,
    *,
    padding_factor: int = 8,
    frequency_tolerance_pct: float = 0.5,
    damping_tolerance_pp: float = 0.1,
    n_fit_modes: int = 2,
) -> pd.DataFrame:
    """What each estimator recovers from a free-decay record, against the known truth.

    Estimators (all on the record with its mean removed, as Appendix E line 73):

    * Appendix E's raw highest spectral bin (lines 95-97), the parabolic and log-parabolic
      interpolations of the peak, and the log-parabolic peak of the record zero-padded
      ``padding_factor`` times;
    * Appendix E's envelope ``B exp(-zeta f t)`` matched by least squares
      (:func:`~.laser.hertz_envelope_damping`): its ``zeta`` read literally as a damping
      ratio (as the script prints it) and converted (``zeta / 2 pi``);
    * the weighted logarithmic decrement over many cycles (frequency and damping);
    * the least-squares damped-sine fit with one and with ``n_fit_modes`` modes (keys
      ``fit1`` and ``fitn``; the mode nearest the truth is reported).

    Parameters
    ----------
    signal_m : array_like
        Free decay [m].
    natural_frequency_hz, damping_ratio : float
        The truth (the model's first mode); damping ratio in [0, 1).
    frequency_tolerance_pct, damping_tolerance_pp : float
        Tolerances stated in the table (%, percentage points), >= 0.
    sampling_hz : float
        Sampling rate [Hz].
    padding_factor : int
        Zero padding of the spectrum, as a multiple of the record's length.
    n_fit_modes : int
        Modes of the damped-sine fit.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`ESTIMATE_COLUMNS`: key (short name for glueing: raw_bin, parabolic,
        log_parabolic, padded, envelope_literal, envelope, logdec, fit1, fitn), estimator,
        quantity, source ("Appendix E ..." or "robust"), estimate, truth, unit (Hz or %),
        error, error_unit (% for frequencies, pp for damping ratios), tolerance,
        within_tolerance, note (why an estimate is NaN: the record does not allow it).
    """
    x = np.asarray(signal_m, float)
    _check_truth(sampling_hz, natural_frequency_hz, damping_ratio)
    options = _Options(padding_factor, frequency_tolerance_pct, damping_tolerance_pp, n_fit_modes)
    return _estimates(x, sampling_hz, natural_frequency_hz, damping_ratio, options)


def _estimates(signal_m, sampling_hz, natural_frequency_hz, damping_ratio, options: _Options) -> pd.DataFrame:
    """:func:`dynamic_estimator_table` of checked arguments."""
    x = np.asarray(signal_m, float)
    fs, f0, z0 = float(sampling_hz), float(natural_frequency_hz), float(damping_ratio)
    ft, zt = options.frequency_tolerance_pct, options.damping_tolerance_pp
    padding, modes = int(options.padding_factor), int(options.n_fit_modes)
    labels = {key: options.label(label) for key, label, *_ in _ESTIMATORS}
    rows = []

    def add(key, quantity, value, source, note=""):
        truth, tolerance = (f0, ft) if quantity == "frequency" else (z0, zt)
        rows.append(_estimate_row(key, labels[key], quantity, value, truth, tolerance, source, note))

    for key, interpolation, factor, source in (
        ("raw_bin", "none", 1, "Appendix E lines 95-97"),
        ("parabolic", "parabolic", 1, "robust"),
        ("log_parabolic", "log-parabolic", 1, "robust"),
        ("padded", "log-parabolic", padding, "robust"),
    ):
        add(key, "frequency", laser.spectrum_peak_hz(x, fs, interpolation, padding_factor=factor), source)
    envelope, why = _attempt(lambda: laser.hertz_envelope_damping(x, fs))
    add(
        "envelope_literal", "damping", envelope.envelope_zeta if envelope else math.nan, "Appendix E lines 100-113", why
    )
    add("envelope", "damping", envelope.damping_ratio if envelope else math.nan, "Appendix E, corrected", why)
    decrement, why = _attempt(lambda: laser.damping_from_log_decrement(x, fs))
    add("logdec", "frequency", decrement.natural_frequency_hz if decrement else math.nan, "robust", why)
    add("logdec", "damping", decrement.damping_ratio if decrement else math.nan, "robust", why)
    for key, n in (("fit1", 1), ("fitn", modes)):
        fit, why = _attempt(lambda n=n: laser.fit_damped_sines(x, fs, n_modes=n))
        k = int(np.argmin(np.abs(fit.natural_frequency_hz - f0))) if fit else 0
        add(key, "frequency", float(fit.natural_frequency_hz[k]) if fit else math.nan, "robust", why)
        add(key, "damping", float(fit.damping_ratio[k]) if fit else math.nan, "robust", why)
    return pd.DataFrame(rows, columns=list(ESTIMATE_COLUMNS))


def _clipping_note(fraction: float) -> str:
    return (
        f"{fraction * 100:.1f} % of the record's samples leave the sensor's measuring "
        "range: the sensor would have saturated, so the record is not one of the stand"
    )


@_documented
def release_estimator_table(
    record: ReleaseRecord,
    *,
    padding_factor: int = 8,
    frequency_tolerance_pct: float = 0.5,
    damping_tolerance_pp: float = 0.1,
    n_fit_modes: int = 2,
) -> pd.DataFrame:
    """:func:`dynamic_estimator_table` on the free decay of a release record, against the
    model's first mode; every estimate NaN (with the reason in ``note``) if the free decay
    leaves the sensor's measuring range.

    Parameters
    ----------
    %(release_record)s
    padding_factor : int
        Zero padding of the spectrum, as a multiple of the record's length.
    frequency_tolerance_pct : float
        Largest frequency error counted as recovered [%].
    damping_tolerance_pp : float
        Largest damping-ratio error counted as recovered [percentage points].
    n_fit_modes : int
        Modes of the damped-sine fit.
    """
    fs, f0, zeta = record.sensor.sampling_hz, record.natural_frequency_hz, record.damping_ratio
    _check_truth(fs, f0, zeta)
    options = _Options(padding_factor, frequency_tolerance_pct, damping_tolerance_pp, n_fit_modes)
    clipped = record.free_decay_clipped_fraction
    if clipped > 0:
        return _not_defined_table(f0, zeta, options, _clipping_note(clipped))
    return _estimates(record.free_decay_m, fs, f0, zeta, options)


@_documented
def single_mode_envelope_error_pp(record: ReleaseRecord) -> float:
    """Error [percentage points] of Appendix E's (corrected) envelope on a synthetic record
    of the first mode alone: same frequency, damping ratio, initial amplitude (the free
    decay's largest sample) and sensor as ``record``. NaN where it cannot be made.

    Parameters
    ----------
    %(release_record)s
    """
    decay = record.free_decay_m
    if record.free_decay_clipped_fraction > 0:
        return math.nan
    single = record.sensor.record(
        damped_free_response(record.free_decay_time_s, record.natural_frequency_hz, record.damping_ratio, decay.max())
    )
    envelope, _ = _attempt(lambda: laser.hertz_envelope_damping(single, record.sensor.sampling_hz))
    return (envelope.damping_ratio - record.damping_ratio) * 100 if envelope else math.nan


#: Rows of :func:`stiffness_estimator_table`: key, estimator, conversion, loads, attribute.
_STIFFNESS_ROWS = (
    ("script_kmean", "kmean (mean of per-step k)", "script", "typed", "mean_stiffness_n_per_m"),
    ("script_kmean2", "kmean2 (1 / mean compliance)", "script", "typed", "mean_compliance_stiffness_n_per_m"),
    ("script_ls", "least-squares line", "script", "typed", "least_squares_stiffness_n_per_m"),
    ("script_weights_kmean", "kmean (mean of per-step k)", "script", "weights", "mean_stiffness_n_per_m"),
    ("script_weights_ls", "least-squares line", "script", "weights", "least_squares_stiffness_n_per_m"),
    ("nominal_kmean", "kmean (mean of per-step k)", "nominal", "weights", "mean_stiffness_n_per_m"),
    ("nominal_ls", "least-squares line", "nominal", "weights", "least_squares_stiffness_n_per_m"),
)
#: How each run converts volts and which loads it divides by (the table's words).
_CONVERSIONS = {"script": "C_disp = 5/8.29 mm/V", "nominal": "nominal 0.625 mm/V"}
_LOADS = {"typed": "typed 2..10 N", "weights": "weights m g"}


def stiffness_estimator_table(record: SteppedLoadRecord, tolerance_pct: float = 0.5) -> pd.DataFrame:
    """Static stiffness from the synthetic staircase by Appendix E's way and the robust one.

    Rows: Appendix E as written (voltages converted with ``C_disp = 5/8.29`` mm/V and
    offset 1.9115 V, loads typed as 2 ... 10 N; ``kmean``, ``kmean2`` and the least-squares
    line), then the same with the true weights m g, then with the nominal sensor scale and
    true weights (``kmean`` and the least-squares line). Columns key, estimator,
    conversion, loads, estimate_n_per_m, truth_n_per_m, error_pct, tolerance_pct,
    within_tolerance, note (why an estimate is NaN); ``attrs["least_squares_offset_m"]``:
    the intercept of the nominal run's line [m] (NaN if not defined).

    Parameters
    ----------
    record : SteppedLoadRecord
        A staircase record (:func:`staircase_record`).
    tolerance_pct : float
        Largest stiffness error counted as recovered [%].
    """
    non_negative("tolerance_pct", tolerance_pct)
    rest, *load_windows = record.windows
    script_m = script_volts_to_displacement_m(record.voltage_v)
    displacements = {"script": script_m, "nominal": record.recorded_m}
    loads = {"typed": np.asarray(SCRIPT_LOADS_N, float), "weights": record.weights_n}
    truth = record.stiffness_n_per_m
    clipped = record.clipped_fraction
    runs = {}
    for conversion, load in {(c, l) for _, _, c, l, _ in _STIFFNESS_ROWS}:
        if clipped > 0:
            runs[(conversion, load)] = (None, _clipping_note(clipped))
        else:
            runs[(conversion, load)] = _attempt(
                lambda c=conversion, l=load: laser.stiffness_from_stepped_loads(
                    displacements[c], rest, load_windows, loads[l]
                )
            )
    rows = []
    for key, name, conversion, load, attribute in _STIFFNESS_ROWS:
        run, note = runs[(conversion, load)]
        value = getattr(run, attribute) if run else math.nan
        error = (value / truth - 1) * 100
        rows.append(
            {
                "key": key,
                "estimator": name,
                "conversion": _CONVERSIONS[conversion],
                "loads": _LOADS[load],
                "estimate_n_per_m": value,
                "truth_n_per_m": truth,
                "error_pct": error,
                "tolerance_pct": tolerance_pct,
                "within_tolerance": bool(abs(error) <= tolerance_pct),
                "note": note,
            }
        )
    table = pd.DataFrame(rows)
    nominal, _ = runs[("nominal", "weights")]
    table.attrs["least_squares_offset_m"] = nominal.least_squares_offset_m if nominal else math.nan
    return table
