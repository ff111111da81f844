"""Tests of microscope_support.signals.laser and .sensor (the laser processing and the
simulated sensor), with the script values of thesis Appendix E
(microscope_support.thesis.appendix_e) where the tests check the thesis's arithmetic.

Synthetic records use the generator settings of data/synthetic_laser.csv (1 kHz, 3.1 um
quantum, 2 um noise, 12 s, fixed seed) and the frequencies / damping ratios the thesis
reports for the stand model (data/thesis/scalar_results.csv: configuration 1 3.45 Hz /
3.6 %, configuration 4 3.01 Hz / 2.6 %, second modelled mode 4.43 Hz) and the second mode
of the section 2.2 listing (4.93 Hz, 1.87 %).

Tolerances (stated once here, used below):
* frequency with peak interpolation or fit: within 0.5 % of the natural frequency;
* damping ratio by log decrement, damped-sine fit or the corrected Appendix E envelope on a
  single mode: within 0.2 percentage points;
* Appendix E's raw-bin frequency: within one bin, Fs/L, of the damped frequency;
* stiffness from stepped loads: within 1 % of the true stiffness.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from microscope_support.signals import laser as m
from microscope_support.signals.sensor import damped_free_response, synthetic_laser_signal
from microscope_support.thesis import appendix_e
from microscope_support.data_files import read_table, scalar, synthetic_laser_parameters

FREQUENCY_TOLERANCE = 0.005  # relative
DAMPING_TOLERANCE = 0.002  # absolute (0.2 percentage points)
STIFFNESS_TOLERANCE = 0.01  # relative

LASER = synthetic_laser_parameters()
FS = LASER["sampling_hz"]
TIME_S = np.arange(int(round(LASER["duration_s"] * FS))) / FS


def _mode_listing_second_mode():
    listing = read_table("section_2_2_mode_listing_config1")
    row = listing.loc[listing["mode"] == 2].iloc[0]
    return float(row["undamped_natural_frequency_hz"]), float(row["damping_ratio"])


F2_LISTING, Z2_LISTING = _mode_listing_second_mode()

#: (natural frequencies [Hz], damping ratios, amplitudes [m]); the first mode is the target.
CASES = {
    "config4": ((scalar("first_frequency_config4_hz"),), (scalar("damping_ratio_config4_pct") / 100,), (1.0e-3,)),
    "config1": ((scalar("first_frequency_config1_hz"),), (scalar("damping_ratio_config1_pct") / 100,), (1.0e-3,)),
    "mode_4_43": ((scalar("model_second_frequency_config4_hz"),), (Z2_LISTING,), (1.0e-3,)),
    "config4_two_modes": (
        (scalar("first_frequency_config4_hz"), scalar("model_second_frequency_config4_hz")),
        (scalar("damping_ratio_config4_pct") / 100, Z2_LISTING),
        (1.0e-3, 0.3e-3),
    ),
    "config1_two_modes": (
        (scalar("first_frequency_config1_hz"), F2_LISTING),
        (scalar("damping_ratio_config1_pct") / 100, Z2_LISTING),
        (1.0e-3, 0.3e-3),
    ),
}


def _record(case: str) -> tuple[np.ndarray, float, float, int]:
    frequencies, ratios, amplitudes = CASES[case]
    clean = damped_free_response(TIME_S, frequencies, ratios, amplitudes)
    return synthetic_laser_signal(clean), frequencies[0], ratios[0], len(frequencies)


def _band(case: str):
    frequencies = CASES[case][0]
    return (0.75 * frequencies[0], 1.2 * frequencies[0]) if len(frequencies) > 1 else None


# ------------------------------------------------------------------ section 3.1 arithmetic
def test_thesis_laser_resolution_arithmetic_reproduces_3_1_um():
    resolution = m.laser_resolution_m(
        scalar("laser_range_mm") * 1e-3,
        (scalar("laser_output_min_v"), scalar("laser_output_max_v")),
        scalar("daq_levels_0_to_10v"),
        (0.0, 10.0),
    )
    # 5 mm / (0.8 * 2000) = 3.125 um, printed to two digits as 3.1 um
    assert resolution == pytest.approx(5e-3 / 1600)
    assert abs(resolution * 1e6 - scalar("laser_resolution_um")) <= 0.05


def test_twelve_bit_daq_resolution_erratum():
    levels = m.daq_levels(12)
    assert levels == 4096
    unipolar = m.laser_resolution_m(5e-3, (2.0, 10.0), levels, (0.0, 10.0))
    bipolar = m.laser_resolution_m(5e-3, (2.0, 10.0), levels, (-10.0, 10.0))
    # 0.8 * 4096 = 3276.8 levels over 5 mm: half the thesis's quantum
    assert unipolar == pytest.approx(5e-3 / 3276.8)
    assert unipolar < 0.5 * scalar("laser_resolution_um") * 1e-6
    # a bipolar +-10 V range puts 2048 levels in 0..10 V: 3.05 um, which also prints as 3.1
    assert round(bipolar * 1e6, 1) == scalar("laser_resolution_um")


def test_appendix_e_voltage_scale_differs_from_nominal_sensor_scale():
    nominal = m.sensor_scale_m_per_v(5e-3, (2.0, 10.0))
    assert nominal == pytest.approx(0.625e-3)
    # the data file holds Appendix E line 17's C_disp = 5/8.29 mm/V
    assert appendix_e.SCRIPT_SCALE_M_PER_V == pytest.approx(5.0e-3 / 8.29, rel=1e-15)
    # displacements 3.5 % smaller, stiffnesses 3.6 % larger than with the nominal scale
    assert appendix_e.SCRIPT_SCALE_M_PER_V / nominal - 1 == pytest.approx(8 / 8.29 - 1)
    assert nominal / appendix_e.SCRIPT_SCALE_M_PER_V - 1 > 0.035


def test_appendix_e_volts_to_displacement():
    volts = np.array([appendix_e.SCRIPT_OFFSET_V, appendix_e.SCRIPT_OFFSET_V + 8.29])
    assert appendix_e.script_volts_to_displacement_m(volts) == pytest.approx([0.0, 5e-3])


def test_appendix_e_loads_overstate_the_weights_by_1_94_percent():
    bias = appendix_e.script_load_bias()
    assert bias == pytest.approx(np.full(5, 2 / (0.2 * 9.81) - 1))
    assert np.all((bias > 0.019) & (bias < 0.020))


def test_appendix_e_windows_convert_to_increasing_python_windows():
    windows = [m.matlab_window(b, e) for b, e in appendix_e.SCRIPT_MATLAB_WINDOWS]
    assert windows[0] == (0, 4500)
    flat = np.array(windows).ravel()
    assert np.all(np.diff(flat) > 0)
    with pytest.raises(ValueError, match="begin"):
        m.matlab_window(0, 10)


# ------------------------------------------------------------------ stiffness
def _stepped_load_record(stiffness_n_per_m: float, loads_n: np.ndarray):
    """Rest, then load steps, each with a damped transient (3 Hz, 20 %) that has decayed to
    5e-4 of the step when its averaging window starts 2 s after the step."""
    fs = FS
    step_s, hold_s = 1.0, 3.0
    pieces, windows, level = [np.zeros(int(4 * fs))], [], 0.0
    rest_window = (0, int(4 * fs))
    start = rest_window[1]
    for load in loads_n:
        target = load / stiffness_n_per_m
        t = np.arange(int((step_s + hold_s) * fs)) / fs
        transient = damped_free_response(t, [3.0], [0.2], [level - target])
        pieces.append(target + transient)
        windows.append((start + int(2.0 * fs), start + int((step_s + hold_s) * fs)))
        start += t.size
        level = target
    return np.concatenate(pieces), rest_window, windows


def test_stiffness_from_stepped_loads_recovers_known_stiffness():
    table = read_table("table_3_1_measured_deflection")
    tip = table.loc[table["point"] == "D"].iloc[0]
    k_true = abs(tip["force_z_n"]) / (tip["deflection_mm"] * 1e-3)  # Table 3.1: 3788 N/m
    weights = m.weight_n(appendix_e.SCRIPT_MASSES_KG)
    clean, rest, windows = _stepped_load_record(k_true, weights)
    # 9.81 N / 3788 N/m = 2.59 mm exceeds the 2.5 mm half range: set the sensor 1 mm
    # from the start of its range so that the whole deflection fits
    record = synthetic_laser_signal(clean, equilibrium_in_range_m=1e-3)
    result = m.stiffness_from_stepped_loads(record, rest, windows, weights)
    assert result.stiffness_per_step_n_per_m == pytest.approx(np.full(5, k_true), rel=STIFFNESS_TOLERANCE)
    for k in (
        result.mean_stiffness_n_per_m,
        result.mean_compliance_stiffness_n_per_m,
        result.least_squares_stiffness_n_per_m,
    ):
        assert k == pytest.approx(k_true, rel=STIFFNESS_TOLERANCE)
    # Appendix E's typed loads [2 4 6 8 10] N carry the +1.94 % bias into k
    typed = m.stiffness_from_stepped_loads(record, rest, windows, appendix_e.SCRIPT_LOADS_N)
    assert typed.mean_stiffness_n_per_m / result.mean_stiffness_n_per_m - 1 == pytest.approx(
        appendix_e.script_load_bias().mean(), rel=1e-9
    )


def test_mid_range_sensor_clips_the_largest_table_3_1_deflection():
    """At mid-range (25 mm in a 22.5-27.5 mm window) only +-2.5 mm fit: Table 3.1's 2.64 mm
    tip deflection at 10 N would saturate and the last step's stiffness come out high."""
    table = read_table("table_3_1_measured_deflection")
    tip = table.loc[table["point"] == "D"].iloc[0]
    assert tip["deflection_mm"] * 1e-3 > LASER["range_m"] / 2
    k_true = abs(tip["force_z_n"]) / (tip["deflection_mm"] * 1e-3)
    weights = m.weight_n(appendix_e.SCRIPT_MASSES_KG)
    clean, rest, windows = _stepped_load_record(k_true, weights)
    result = m.stiffness_from_stepped_loads(synthetic_laser_signal(clean), rest, windows, weights)
    assert result.deflections_m[-1] == pytest.approx(LASER["range_m"] / 2, abs=3 * LASER["resolution_m"])
    assert result.stiffness_per_step_n_per_m[-1] / k_true - 1 > STIFFNESS_TOLERANCE


def test_least_squares_stiffness_is_immune_to_a_rest_level_error():
    k_true = 4000.0
    loads = np.array([2.0, 4.0, 6.0, 8.0, 10.0])
    clean, rest, windows = _stepped_load_record(k_true, loads)
    shifted = clean.copy()
    shifted[rest[0] : rest[1]] -= 50e-6  # rest level misread by 50 um
    result = m.stiffness_from_stepped_loads(shifted, rest, windows, loads)
    assert result.least_squares_stiffness_n_per_m == pytest.approx(k_true, rel=1e-6)
    assert result.least_squares_offset_m == pytest.approx(50e-6, abs=0.1e-6)
    assert abs(result.mean_stiffness_n_per_m / k_true - 1) > 0.02


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(rest_window=(0, 10**9)), "rest_window"),
        (dict(load_windows=[(5, 2)]), r"load_windows\[0\]"),
        (dict(loads_n=[-1.0]), "loads_n"),
        (dict(loads_n=[1.0, 2.0]), "load_windows"),
    ],
)
def test_stiffness_input_errors_name_the_parameter(kwargs, name):
    arguments = dict(
        displacement_m=np.r_[np.zeros(50), np.ones(50)], rest_window=(0, 50), load_windows=[(60, 100)], loads_n=[1.0]
    )
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=name):
        m.stiffness_from_stepped_loads(**arguments)


# ------------------------------------------------------------------ spectrum
def _matlab_single_sided(y: np.ndarray, fs: float):
    """Appendix E lines 83-88 transcribed literally (valid for even L only)."""
    n = y.size
    p2 = np.abs(np.fft.fft(y) / n)
    p1 = p2[: n // 2 + 1].copy()
    p1[1:-1] = 2 * p1[1:-1]
    return fs * np.arange(n // 2 + 1) / n, p1


def test_spectrum_equals_appendix_e_for_even_length():
    record, *_ = _record("config4_two_modes")
    assert record.size % 2 == 0
    frequency, amplitude = m.single_sided_amplitude_spectrum(record, FS)
    expected_frequency, expected_amplitude = _matlab_single_sided(record, FS)
    np.testing.assert_allclose(frequency, expected_frequency, rtol=0, atol=1e-12)
    np.testing.assert_allclose(amplitude, expected_amplitude, rtol=1e-12, atol=1e-18)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(n=st.integers(min_value=16, max_value=401), data=st.data())
def test_spectrum_amplitude_of_an_on_bin_sinusoid_for_odd_and_even_lengths(n, data):
    k = data.draw(st.integers(min_value=1, max_value=(n - 1) // 2))
    amplitude = data.draw(st.floats(min_value=1e-6, max_value=1.0))
    phase = data.draw(st.floats(min_value=-np.pi, max_value=np.pi))
    offset = data.draw(st.floats(min_value=-1.0, max_value=1.0))
    fs = 1000.0
    t = np.arange(n) / fs
    x = offset + amplitude * np.cos(2 * np.pi * k * fs / n * t + phase)
    frequency, spectrum = m.single_sided_amplitude_spectrum(x, fs)
    assert spectrum.size == n // 2 + 1
    assert frequency[k] == pytest.approx(k * fs / n)
    assert spectrum[k] == pytest.approx(amplitude, rel=1e-9, abs=1e-12)
    assert spectrum[0] == pytest.approx(abs(offset), rel=1e-9, abs=1e-12)
    others = np.delete(spectrum, [0, k])
    assert np.all(others <= 1e-9 * (amplitude + abs(offset)) + 1e-12)


@pytest.mark.parametrize("case", sorted(CASES))
def test_spectrum_peak_interpolated_within_tolerance_and_raw_bin_within_one_bin(case):
    record, f_n, zeta, _ = _record(case)
    bin_hz = FS / record.size
    raw = m.spectrum_peak_hz(record, FS, interpolation="none")
    f_d = f_n * np.sqrt(1 - zeta**2)
    assert abs(raw - f_d) <= bin_hz
    for interpolation in ("parabolic", "log-parabolic"):
        estimate = m.spectrum_peak_hz(record, FS, interpolation=interpolation)
        assert estimate == pytest.approx(f_n, rel=FREQUENCY_TOLERANCE)
        assert abs(estimate - f_n) < abs(raw - f_n)


def test_raw_bin_bias_exceeds_the_interpolation_tolerance_for_3_45_hz():
    """Appendix E's raw bin misses 3.45 Hz by 1 % on a 12 s record (bin 0.083 Hz)."""
    record, f_n, _, _ = _record("config1")
    raw = m.spectrum_peak_hz(record, FS, interpolation="none")
    assert abs(raw / f_n - 1) > FREQUENCY_TOLERANCE
    assert abs(raw - f_n) <= FS / record.size


def test_spectrum_peaks_finds_both_modes():
    record, *_ = _record("config4_two_modes")
    peaks = m.spectrum_peaks_hz(record, FS, 2)
    assert np.sort(peaks) == pytest.approx(CASES["config4_two_modes"][0], rel=FREQUENCY_TOLERANCE)


# ------------------------------------------------------------------ damping
@pytest.mark.parametrize("regress_on", ["time", "cycle"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_log_decrement_recovers_damping(case, regress_on):
    record, f_n, zeta, _ = _record(case)
    band = _band(case)
    result = m.damping_from_log_decrement(record, FS, regress_on=regress_on, band_hz=band)
    assert abs(result.damping_ratio - zeta) <= DAMPING_TOLERANCE
    assert result.natural_frequency_hz == pytest.approx(f_n, rel=FREQUENCY_TOLERANCE)
    assert result.extremum_times_s.size >= 10


@pytest.mark.parametrize("case", sorted(CASES))
def test_damped_sine_fit_recovers_every_mode(case):
    record, *_ = _record(case)
    frequencies, ratios, amplitudes = CASES[case]
    fit = m.fit_damped_sines(record, FS, n_modes=len(frequencies))
    order = np.argsort(frequencies)
    assert fit.natural_frequency_hz == pytest.approx(np.array(frequencies)[order], rel=FREQUENCY_TOLERANCE)
    assert np.all(np.abs(fit.damping_ratio - np.array(ratios)[order]) <= DAMPING_TOLERANCE)
    assert fit.amplitude_m == pytest.approx(np.array(amplitudes)[order], rel=0.01)
    # residual = noise and quantisation only: sqrt(noise^2 + q^2/12)
    expected_rms = np.hypot(LASER["noise_std_m"], LASER["resolution_m"] / np.sqrt(12))
    assert fit.residual_rms_m == pytest.approx(expected_rms, rel=0.1)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    frequency=st.floats(min_value=2.0, max_value=8.0),
    zeta=st.floats(min_value=0.005, max_value=0.06),
    amplitude=st.floats(min_value=0.3e-3, max_value=2.0e-3),
    phase=st.floats(min_value=-np.pi, max_value=np.pi),
    seed=st.integers(min_value=0, max_value=2**31),
)
def test_estimators_recover_random_single_modes(frequency, zeta, amplitude, phase, seed):
    clean = damped_free_response(TIME_S, [frequency], [zeta], [amplitude], [phase])
    record = synthetic_laser_signal(clean, seed=seed)
    fit = m.fit_damped_sines(record, FS)
    assert fit.natural_frequency_hz[0] == pytest.approx(frequency, rel=FREQUENCY_TOLERANCE)
    assert abs(fit.damping_ratio[0] - zeta) <= DAMPING_TOLERANCE
    for regress_on in ("time", "cycle"):
        log_decrement = m.damping_from_log_decrement(record, FS, regress_on=regress_on)
        assert abs(log_decrement.damping_ratio - zeta) <= DAMPING_TOLERANCE


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    frequency=st.floats(min_value=2.0, max_value=8.0),
    zeta=st.floats(min_value=0.005, max_value=0.04),
    amplitude=st.floats(min_value=0.3e-3, max_value=2.0e-3),
    phase=st.floats(min_value=-np.pi, max_value=np.pi),
    seed=st.integers(min_value=0, max_value=2**31),
)
def test_spectral_peak_on_random_single_modes(frequency, zeta, amplitude, phase, seed):
    """Up to zeta = 4 %; beyond, the peak of a free decay's spectrum itself moves from f_n
    by up to about zeta**2 and a short-lived record adds noise (0.9 % seen at 8 Hz, 6 %)."""
    clean = damped_free_response(TIME_S, [frequency], [zeta], [amplitude], [phase])
    record = synthetic_laser_signal(clean, seed=seed)
    assert m.spectrum_peak_hz(record, FS, "log-parabolic", padding_factor=8) == pytest.approx(
        frequency, rel=FREQUENCY_TOLERANCE
    )
    raw = m.spectrum_peak_hz(record, FS, "none")
    assert abs(raw - frequency * np.sqrt(1 - zeta**2)) <= FS / record.size


def test_appendix_e_zeta_0_16_is_a_damping_ratio_of_2_55_percent():
    zeta = m.damping_ratio_from_envelope_zeta(appendix_e.SCRIPT_ENVELOPE_ZETA)
    assert zeta == pytest.approx(0.16 / (2 * np.pi), rel=1e-3)
    low, high = (scalar("measured_damping_ratio_min_pct") / 100, scalar("measured_damping_ratio_max_pct") / 100)
    assert low <= zeta <= high  # the reported range holds 2.55 %
    assert not low <= appendix_e.SCRIPT_ENVELOPE_ZETA <= high  # read as 16 % it would not
    assert m.envelope_zeta_for_damping_ratio(zeta) == pytest.approx(0.16, rel=1e-12)


@pytest.mark.parametrize("case", ["config4", "config1", "mode_4_43"])
def test_appendix_e_envelope_matched_on_one_mode_gives_zeta_times_2_pi(case):
    record, f_n, zeta, _ = _record(case)
    envelope = m.hertz_envelope_damping(record, FS)
    assert abs(envelope.damping_ratio - zeta) <= DAMPING_TOLERANCE
    assert envelope.envelope_zeta / zeta == pytest.approx(2 * np.pi, rel=0.02)
    assert envelope.peak_frequency_hz == pytest.approx(m.spectrum_peak_hz(record, FS, "none"))
    curve = m.hertz_envelope(TIME_S, envelope.initial_amplitude_m, envelope.envelope_zeta, envelope.peak_frequency_hz)
    decay = np.exp(-zeta * 2 * np.pi * f_n * TIME_S)
    np.testing.assert_allclose(curve / envelope.initial_amplitude_m, decay, atol=0.01)


def test_appendix_e_envelope_is_biased_by_a_second_mode():
    record, _, zeta, _ = _record("config4_two_modes")
    envelope = m.hertz_envelope_damping(record, FS)
    log_decrement = m.damping_from_log_decrement(record, FS, band_hz=_band("config4_two_modes"))
    assert abs(envelope.damping_ratio - zeta) > DAMPING_TOLERANCE
    assert abs(log_decrement.damping_ratio - zeta) < abs(envelope.damping_ratio - zeta)


# ------------------------------------------------------------------ synthetic records
def test_synthetic_laser_signal_quantises_clips_and_repeats():
    x = np.linspace(-4e-3, 4e-3, 2001)
    y = synthetic_laser_signal(x)
    again = synthetic_laser_signal(x)
    np.testing.assert_array_equal(y, again)
    assert not np.array_equal(y, synthetic_laser_signal(x, seed=1))
    half_range = LASER["range_m"] / 2
    reading = y + half_range
    levels = reading / LASER["resolution_m"]
    np.testing.assert_allclose(levels, np.rint(levels), atol=1e-6)
    assert reading.min() >= 0.0 and reading.max() <= LASER["range_m"]
    assert y.min() == pytest.approx(-half_range)
    assert y.max() == pytest.approx(
        np.floor(LASER["range_m"] / LASER["resolution_m"]) * LASER["resolution_m"] - half_range
    )


def test_synthetic_laser_signal_noise_level_and_exact_passthrough():
    x = np.zeros(20000)
    noisy = synthetic_laser_signal(x, resolution_m=0.0)
    assert noisy.std() == pytest.approx(LASER["noise_std_m"], rel=0.03)
    x = 1e-3 * np.sin(np.linspace(0, 20, 1000))
    np.testing.assert_allclose(synthetic_laser_signal(x, resolution_m=0.0, noise_std_m=0.0), x, rtol=0, atol=1e-18)


# ------------------------------------------------------------------ input validation
@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: m.single_sided_amplitude_spectrum(np.ones(64), 0.0), "sampling_hz"),
        (lambda: m.single_sided_amplitude_spectrum(np.ones((4, 4)), 1000.0), "signal_m"),
        (lambda: m.spectrum_peak_hz(np.ones(8), 1000.0), "signal_m"),
        (lambda: m.spectrum_peak_hz(np.ones(64), 1000.0, "cubic"), "interpolation"),
        (lambda: m.spectrum_peak_hz(np.r_[np.ones(63), np.nan], 1000.0), "signal_m"),
        (lambda: m.spectrum_peak_hz(np.ones(64), 1000.0, frequency_range_hz=(5, 1)), "frequency_range_hz"),
        (lambda: m.spectrum_peak_hz(np.ones(64), 1000.0, padding_factor=0), "padding_factor"),
        (lambda: m.damping_from_log_decrement(np.ones(64), -1.0), "sampling_hz"),
        (lambda: m.damping_from_log_decrement(np.ones(64), 1000.0, regress_on="peaks"), "regress_on"),
        (
            lambda: m.damping_from_log_decrement(
                np.random.default_rng(0).normal(size=64), 1000.0, min_amplitude_fraction=2.0
            ),
            "min_amplitude_fraction",
        ),
        (lambda: m.bandpass(np.ones(64), 1000.0, (1.0, 600.0)), "band_hz"),
        (lambda: m.fit_damped_sines(np.ones(64), 1000.0, n_modes=0), "n_modes"),
        (lambda: m.fit_damped_sines(np.ones(64), 1000.0, initial_frequency_hz=[900.0]), "initial_frequency_hz"),
        (lambda: synthetic_laser_signal(np.zeros(8), resolution_m=-1e-6), "resolution_m"),
        (lambda: synthetic_laser_signal(np.zeros(8), noise_std_m=-1.0), "noise_std_m"),
        (lambda: synthetic_laser_signal(np.zeros(8), range_m=0.0), "range_m"),
        (lambda: synthetic_laser_signal(np.zeros(8), equilibrium_in_range_m=1.0), "equilibrium_in_range_m"),
        (lambda: synthetic_laser_signal(np.zeros(8), seed=-3), "seed"),
        (lambda: damped_free_response(np.arange(8.0), [3.0], [1.2], [1.0]), "damping_ratios"),
        (lambda: damped_free_response(np.arange(8.0), [-3.0], [0.1], [1.0]), "natural_frequencies_hz"),
        (lambda: m.laser_resolution_m(5e-3, (2, 10), 4096, (0, 5)), "daq_input_range_v"),
        (lambda: m.laser_resolution_m(-5e-3, (2, 10), 4096, (0, 10)), "measuring_range_m"),
        (lambda: m.load_bias([2.0, 4.0], [0.2]), "typed_loads_n"),
        (lambda: m.volts_to_displacement_m([1.0], float("nan"), 1e-3), "offset_v"),
        (lambda: m.daq_levels(12.5), "bits"),
        (lambda: m.weight_n([0.2, -1.0]), "mass_kg"),
        (lambda: m.damping_ratio_from_envelope_zeta(-0.1), "envelope_zeta"),
    ],
)
def test_bad_input_raises_value_error_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_log_decrement_refuses_a_record_without_enough_extrema():
    t = np.arange(300) / FS
    with pytest.raises(m.EstimationError, match="extrema"):
        m.damping_from_log_decrement(np.cos(2 * np.pi * 3.0 * t), FS, frequency_hz=3.0)


def test_estimators_say_why_a_record_gives_no_estimate():
    """A record that does not allow an estimate raises EstimationError (a ValueError) with
    the cause, not a numpy error: no decay, too few maxima, a clipped staircase."""
    t = np.arange(4000) / FS
    steady = np.cos(2 * np.pi * 3.0 * t)
    with pytest.raises(m.EstimationError, match="do not decay"):
        m.damping_from_log_decrement(steady * (1 + t), FS, frequency_hz=3.0)
    with pytest.raises(m.EstimationError, match="maxima"):
        m.hertz_envelope_damping(np.r_[np.zeros(40), 1.0, np.zeros(40)], FS)
    saturated = np.r_[np.zeros(100), np.full(100, 2.5e-3), np.full(100, 2.5e-3)]
    with pytest.raises(m.EstimationError, match="clipped"):
        m.stiffness_from_stepped_loads(saturated, (0, 100), [(100, 200), (200, 300)], [1.0, 2.0])
    assert issubclass(m.EstimationError, ValueError)
