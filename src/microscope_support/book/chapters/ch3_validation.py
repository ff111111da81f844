"""Chapter 3 of the book (notebooks/ch3_validation.ipynb): its glue declarations, its
sentences, its tables and its figures.

The computations are in the thesis layer (:mod:`microscope_support.thesis.static_equalisation`,
:mod:`~microscope_support.thesis.measured_dynamics`, :mod:`~microscope_support.thesis.appendix_e`,
:mod:`~microscope_support.thesis.fumu_comparison`, :mod:`~microscope_support.thesis.ch3_errata`),
and so are the numbers the chapter glues (:mod:`microscope_support.thesis.ch3`); this module
turns their results into what the page shows:

* ``GLUED``: every name the chapter glues (its table ``ch3_validation.csv``), with its unit, the format the pages use and what
  it is (:mod:`microscope_support.book.glue`);
* the sentences where the page says in words why a value is not defined, as ``{name: text}``
  for :meth:`~microscope_support.book.glue.Chapter.glue_many`;
* ``*_table`` functions: the chapter's numbered tables, declared in ``ch3_validation_tables.yaml``
  (:func:`microscope_support.book.tables.declared_table`);
* ``*_figure`` functions: its figures (glued with ``Chapter.glue_figure``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from contextlib import suppress
from dataclasses import replace
from functools import partial

import numpy as np
import pandas as pd

from microscope_support.book.glance import Quantity, Row, declarations as glance_declarations, single_row
from microscope_support.book.glue import Declared, read_declarations
from microscope_support.book.tables import declared_table, format_value
from microscope_support.design import READINGS
from microscope_support.signals import fumu, laser
from microscope_support.thesis import fumu_comparison, static_equalisation
from microscope_support.thesis.headline import ThesisValue, table_3_2_ratio_range

# What other modules use (the glue declarations, the rows of "Results at a glance"); the
# notebook calls the rest by name: book internals, not API.
__all__ = ["GLUED", "GLANCE"]

#: Label of every synthetic figure.
SYNTHETIC = "SYNTHETIC (model-made, not measured)"
_ESTIMATOR_WORDS = {
    "raw_bin": "the highest spectral bin",
    "parabolic": "the parabolic peak",
    "log_parabolic": "the log-parabolic peak",
    "padded": "the zero-padded peak",
    "envelope_literal": "Appendix E's envelope",
    "envelope": "Appendix E's envelope",
    "logdec": "the logarithmic decrement",
    "fit1": "the one-mode fit",
    "fitn": "the multi-mode fit",
}


GLUED: tuple[Declared, ...] = read_declarations("ch3_validation")  # book/chapters/ch3_validation.csv
#: A table of the chapter as book/chapters/ch3_validation_tables.yaml declares it (the notebook shows a
#: frame that needs no words added with it directly).
table = partial(declared_table, "ch3_validation")


# ----------------------------------------------------------------------------------------
# designs
# ----------------------------------------------------------------------------------------
def other_reading(reading: str) -> str:
    """The reading that is not ``reading``."""
    if reading not in READINGS:
        raise ValueError(f"reading must be one of {READINGS}, got {reading!r}")
    return READINGS[1 - READINGS.index(reading)]


def both_readings(reading: str, design_overrides: Mapping[str, float]) -> dict:
    """``{reading: design, other reading: design}``, each with the overrides applied."""
    from microscope_support import load_design

    return {
        label: load_design(label).with_values(dict(design_overrides)) for label in (reading, other_reading(reading))
    }


# ----------------------------------------------------------------------------------------
# the chapter's sentences that depend on the design (its numbers: thesis.ch3)
# ----------------------------------------------------------------------------------------
def compliance_sentences(explanation) -> dict:
    """The two sentences that say what the softened stands of
    :func:`~.static_equalisation.compliance_explanation` do (or why they do not exist)."""
    e = explanation
    if math.isfinite(e.dynamic_factor):
        dynamic = (
            f"The factor that brings the model's first frequency, {e.model_first_frequency_hz:.3f} Hz, "
            f"to the measured one is s = {e.dynamic_factor:.3f}."
        )
    else:
        dynamic = (
            f"No factor brings the model's first frequency, {e.model_first_frequency_hz:.3f} Hz, to "
            f"the measured one for this design: {e.dynamic_reason}."
        )
    if e.joint_first_frequency_hz is not None:
        joint = f"that stand's first frequency would be {e.joint_first_frequency_hz:.2f} Hz"
    else:
        joint = f"for this design {e.joint_reason}"
    return {"dynamic_factor_sentence": dynamic, "joint_stand_sentence": joint}


def record_note(record) -> dict:
    """Empty, or why the synthetic release record (:func:`~.appendix_e.release_record`)
    cannot be processed."""
    clipped = record.free_decay_clipped_fraction
    note = (
        ""
        if clipped == 0
        else (
            f" For this design {clipped * 100:.1f} % of the free decay's samples leave the measuring range "
            "(the stand moves more than the sensor can see): the sensor would have saturated, so "
            "the estimates of this section are not defined."
        )
    )
    return {"record_note": note}


def _stiffness_why(reason: str) -> str:
    """The reason of a stiffness estimate that is not defined, in the reader's words."""
    if "do not grow" in reason:
        return "the deflections do not grow with the loads"
    if "no deflection" in reason:
        return "a load step shows no deflection"
    return reason


def staircase_note(stiffness: pd.DataFrame) -> dict:
    """Empty, or why the stiffness estimates (:func:`~.appendix_e.stiffness_estimator_table`)
    are not defined."""
    notes = sorted({_stiffness_why(n) for n in stiffness["note"] if n})
    note = "" if not notes else (" For this design the stiffness estimates are not defined: " + "; ".join(notes) + ".")
    return {"staircase_note": note}


#: Why an estimator gives no estimate, in the reader's words (from the library's reason).
_WHY = (
    ("maxima", "finds too few cycles in the record"),
    ("extrema", "finds too few cycles in the record"),
    ("do not decay", "sees no decay"),
    ("separated", "finds too few separate spectral peaks"),
)


def _why_words(reason: str) -> str:
    return next((words for key, words in _WHY if key in reason), "cannot use the record")


def estimates_note(estimates: pd.DataFrame, record) -> dict:
    """Empty, or which estimators (:func:`~.appendix_e.release_estimator_table`) give no
    estimate for this record and why."""
    if record.free_decay_clipped_fraction > 0:
        return {"estimates_note": ""}  # record_note says it for the whole section
    failed = estimates[estimates["note"] != ""]
    reasons: dict[str, str] = {}
    for row in failed.itertuples():
        reasons.setdefault(_ESTIMATOR_WORDS[row.key], _why_words(row.note))
    parts = [f"{who} {why}" for who, why in reasons.items()]
    note = "" if not parts else (" For this design " + "; ".join(parts) + ", so those estimates are not defined.")
    return {"estimates_note": note}


# ----------------------------------------------------------------------------------------
# tables
# ----------------------------------------------------------------------------------------
def static_points_table(points: pd.DataFrame, reading: str):
    """Table 3.1 beside the model in both readings."""
    return table("tab-static-points", points, reading=reading, other=other_reading(reading))


def com_table(com: pd.DataFrame, reading: str):
    """Table 3.2 reproduced, recomputed from Table 3.1 and beside the model."""
    return table("tab-static-com", com, reading=reading, other=other_reading(reading))


def frequency_table(frequencies: pd.DataFrame, reading: str):
    """Section 3.1.2's natural frequencies beside this model."""
    return table("tab-frequencies", frequencies, reading=reading)


def damping_table(damping: pd.DataFrame):
    """The first mode's damping ratio and settling time per configuration beside Table 4.12."""
    return table("tab-damping", damping)


def _verdict(frame: pd.DataFrame, value_column: str) -> list[str]:
    return [
        "not defined" if not math.isfinite(v) else ("within" if ok else "outside")
        for v, ok in zip(frame[value_column], frame["within_tolerance"])
    ]


def stiffness_table(stiffness: pd.DataFrame, tolerance_pct: float):
    """The stiffness estimators on the synthetic staircase."""
    frame = stiffness.assign(verdict=_verdict(stiffness, "estimate_n_per_m"))
    return table("tab-stiffness-estimators", frame, tolerance_pct=tolerance_pct)


def _estimates(estimates: pd.DataFrame, quantity: str) -> pd.DataFrame:
    frame = estimates[estimates["quantity"] == quantity]
    return frame.assign(verdict=_verdict(frame, "estimate"))


def estimates_table(estimates: pd.DataFrame, quantity: str, tolerance: float):
    """The estimators of ``quantity`` ("frequency" or "damping") on the synthetic free decay,
    against the truth (the model's first mode) and the tolerance (% or pp)."""
    name = {"frequency": "tab-frequency-estimators", "damping": "tab-damping-estimators"}[quantity]
    return table(name, _estimates(estimates, quantity), tolerance=tolerance)


_GRAVITY_WORDS = {"inverted": "as printed (link above the pivot)", "none": "none", "hanging": "hanging link"}


def fumu_readings_table(readings: pd.DataFrame):
    """The candidate readings of the garbled Table 3.3."""
    frame = readings.assign(
        gravity=readings["gravity_model"].map(_GRAVITY_WORDS), rounded_hz=readings["natural_frequency_hz"].round(2)
    )
    return table("tab-fumu-readings", frame)


def _as_printed_or(format_spec: str, printed: pd.Series):
    """Cell text: thesis values as printed (up to 10 significant digits), computed ones
    with ``format_spec``."""

    def texts(values: pd.Series) -> list[str]:
        return [format_value(v, ".10g" if p else format_spec) for v, p in zip(values, printed)]

    return texts


def fumu_methods_table(methods: pd.DataFrame):
    """Section 3.2: the FUMU measurement beside the models (the thesis's values as printed)."""
    printed = methods["source"] != "this book"
    frequency = _as_printed_or(".4f", printed)(methods["frequency_hz"])
    damping = _as_printed_or(".3f", printed)(methods["damping_pct"])
    return table("tab-fumu-methods", methods.assign(frequency_text=frequency, damping_text=damping))


# ----------------------------------------------------------------------------------------
# figures
# ----------------------------------------------------------------------------------------
def _figure(width_in: float, height_in: float, columns: int = 1, rows: int = 1):
    import matplotlib.pyplot as plt

    from microscope_support.plotting import COLUMN_IN, reading_size

    reading_size()  # 100 dpi, 9 pt: shown unscaled in the text column
    return plt.subplots(rows, columns, figsize=(min(width_in, COLUMN_IN), height_in))


def _finish(fig, axes, **grid):
    for ax in np.atleast_1d(axes):
        ax.grid(alpha=0.3, **grid)
    fig.tight_layout()
    return fig


def _note(ax, text: str):
    """``text`` in the middle of the panel ``ax``, in grey: why it shows nothing (more)."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9, color="0.3")


def static_deflection_figure(points: pd.DataFrame, com: pd.DataFrame, explanation, design, reading: str):
    """Static deflection along the stand: Tables 3.1 and 3.2, both readings, the softened model."""
    fig, ax = _figure(7, 3.6)
    chain = ["O", *static_equalisation.TABLE_3_1_POINTS]
    x = np.arange(len(chain))
    ax.plot(x, [0.0, *points["measured_mm"]], "ks-", label="measured (Table 3.1)")
    for label, style in ((reading, "C0o-"), (other_reading(reading), "C2^:")):
        ax.plot(x, [0.0, *points[f"model_{label}_mm"]], style, label=f"model, {label}")
    ax.plot(
        x,
        [0.0, *explanation.uniform_fitted_mm],
        "C1d--",
        label=f"model ({reading}), joints {explanation.uniform_factor:.2f}x softer",
    )
    com_x = [design["CoM1"], 1 + design["CoM2"], 2 + design["CoM3"], 3 + design["CoM4"], 4.0]
    ax.plot(com_x, com["thesis_measured_mm"], "rv", mfc="none", ms=8, label="measured, CoM (Table 3.2)")
    ax.set_xticks(x, chain)
    ax.set_xlabel("point along the stand (configuration 4)")
    ax.set_ylabel("static deflection in z [mm]")
    ax.legend()
    return _finish(fig, ax)


def damping_figure(damping: pd.DataFrame, summary: Mapping[str, float], reading: str):
    """Damping ratio of the first mode per configuration against the measured range."""
    fig, ax = _figure(7, 3.2)
    c = damping["configuration"].to_numpy()
    ax.axhspan(
        summary["measured_damping_min_pct"],
        summary["measured_damping_max_pct"],
        color="0.85",
        label="measured range (section 3.1.2)",
    )
    ax.bar(c - 0.2, damping["thesis_damping_pct"], 0.4, label="thesis model (Table 4.12)", color="C7")
    ax.bar(c + 0.2, damping["model_damping_pct"], 0.4, label=f"this model ({reading})", color="C0")
    ax.set_xticks(c)
    ax.set_xlabel("configuration (Table 2.1)")
    ax.set_ylabel("damping ratio, first mode [%]")
    ax.legend(loc="upper left")
    return _finish(fig, ax, axis="y")


def release_record_figure(record, configuration: int):
    """The synthetic release record, and 0.1 s of it sample by sample."""
    fig, (top, bottom) = _figure(7, 5, rows=2)
    fs = record.sensor.sampling_hz
    top.plot(record.time_s, record.recorded_m * 1e3, lw=0.6, label="synthetic laser record")
    top.axvline(record.time_s[record.release_index], color="0.5", ls=":", label="end of release")
    top.set_xlabel("time [s]")
    top.set_ylabel("displacement z [mm]")
    top.set_title(f"{SYNTHETIC}: microscope, configuration {configuration}", fontsize=9)
    top.legend()
    decay = record.free_decay_m
    late = record.release_index + decay.size // 2  # a crest in the second half of the decay
    period = max(1, int(fs / record.natural_frequency_hz))
    peak = late + int(np.argmax(record.model_m[late : late + period]))
    window = slice(max(0, peak - 50), peak + 50)
    bottom.plot(record.time_s[window], record.model_m[window] * 1e6, "k-", label="model (exact)")
    bottom.step(
        record.time_s[window],
        record.recorded_m[window] * 1e6,
        where="mid",
        color="C0",
        label="synthetic record (noise, quantisation)",
    )
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("displacement z [µm]")
    bottom.set_title("SYNTHETIC: 0.1 s around a crest late in the decay, sample by sample", fontsize=9)
    bottom.legend()
    return _finish(fig, (top, bottom))


#: Colours of Appendix E's window lines (lines 51-62).
_WINDOW_COLOURS = ["r", (0.5, 1, 0), "y", "m", "b", "k"]


def staircase_figure(staircase):
    """The synthetic stepped-load record with Appendix E's sample windows shaded."""
    fig, ax = _figure(7, 3.4)
    fs = staircase.sensor.sampling_hz
    ax.plot(staircase.time_s, staircase.recorded_m * 1e3, lw=0.6, label="synthetic laser record")
    for (start, stop), colour in zip(staircase.windows, _WINDOW_COLOURS):
        ax.axvspan(start / fs, stop / fs, color=colour, alpha=0.15)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("deflection z [mm]")
    ax.set_title(
        f"{SYNTHETIC}: stepped loads {staircase.masses_kg.min():g} ... {staircase.masses_kg.max():g} kg", fontsize=9
    )
    ax.legend(loc="upper left")
    return _finish(fig, ax)


def spectrum_figure(record, estimates: pd.DataFrame):
    """Single-sided spectrum of the synthetic free decay with the script's and the
    interpolated peak and the model's natural frequencies."""
    fig, ax = _figure(7, 3.4)
    decay = record.free_decay_m
    frequency_hz, amplitude = laser.single_sided_amplitude_spectrum(decay - decay.mean(), record.sensor.sampling_hz)
    rows = estimates.set_index(["key", "quantity"])
    top_hz = max(10.0, 2.5 * record.natural_frequency_hz)
    shown = (frequency_hz > 1) & (frequency_hz < top_hz) & (amplitude > 0)
    ax.semilogy(frequency_hz[shown], amplitude[shown] * 1e3, "C0.-", ms=3, lw=0.8, label="single-sided spectrum")
    for key, style, label in (
        ("raw_bin", dict(color="r", ls="--"), "highest bin (Appendix E)"),
        ("padded", dict(color="C2", ls="-."), "interpolated, zero-padded"),
    ):
        value = rows.loc[(key, "frequency"), "estimate"]
        if math.isfinite(value):
            ax.axvline(value, label=label, **style)
    for k, f in enumerate(record.frequencies_hz[:4]):
        ax.axvline(f, color="0.5", lw=0.8, ls=":", label="model natural frequencies" if k == 0 else None)
    if record.free_decay_clipped_fraction > 0:
        _note(ax, "the record leaves the sensor's range:\nits spectrum is not one of the stand")
    ax.set_xlim(1, top_hz)
    if shown.any():
        ax.set_ylim(amplitude[shown].min() * 1e3, amplitude[shown].max() * 2e3)
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel("|P1(f)| [mm]")
    ax.set_title(f"{SYNTHETIC}: spectrum of the free decay", fontsize=9)
    ax.legend()
    return _finish(fig, ax)


def envelope_figure(record):
    """The synthetic free decay with Appendix E's envelope, and the extrema of the log
    decrement on a logarithmic scale (each drawn where the record allows it)."""
    fig, (left, right) = _figure(9, 4.4, columns=2)
    fs = record.sensor.sampling_hz
    decay, time_after = record.free_decay_m, record.free_decay_time_s
    left.plot(time_after, (decay - decay.mean()) * 1e3, lw=0.5, color="0.6", label="synthetic free decay")
    clipped = record.free_decay_clipped_fraction > 0
    envelope = decrement = None
    if not clipped:  # a clipped record is not one of the stand
        with suppress(laser.EstimationError):  # too few cycles: left undrawn, said in words
            envelope = laser.hertz_envelope_damping(decay, fs)
        with suppress(laser.EstimationError):
            decrement = laser.damping_from_log_decrement(decay, fs)
    if envelope is not None:
        curve = laser.hertz_envelope(
            time_after, envelope.initial_amplitude_m, envelope.envelope_zeta, envelope.peak_frequency_hz
        )
        left.plot(time_after, curve * 1e3, "r", label=f"Appendix E envelope, zeta = {envelope.envelope_zeta:.3f}")
        left.plot(time_after, -curve * 1e3, "r")
        right.semilogy(time_after, curve * 1e3, "r", label="Appendix E envelope")
    if decrement is not None:
        t0, a0 = decrement.extremum_times_s[0], decrement.extremum_amplitudes_m[0]
        decay_curve = a0 * np.exp(-record.damping_ratio * 2 * np.pi * record.natural_frequency_hz * (time_after - t0))
        right.semilogy(
            decrement.extremum_times_s,
            decrement.extremum_amplitudes_m * 1e3,
            "C0.",
            ms=4,
            label="extrema used by the log decrement",
        )
        right.semilogy(time_after, decay_curve * 1e3, "k:", label="model's first mode (truth)")
        top = curve.max() if envelope is not None else decrement.extremum_amplitudes_m.max()
        right.set_ylim(decrement.extremum_amplitudes_m.min() * 5e2, top * 2e3)
    for ax, result, what in (
        (left, envelope, "Appendix E's envelope"),
        (right, decrement, "the logarithmic decrement"),
    ):
        if result is None or clipped:
            why = "the record leaves the sensor's range" if clipped else "too few cycles"
            _note(ax, f"{what}: not defined\n({why})")
    left.set_ylabel("displacement z [mm]")
    right.set_ylabel("amplitude [mm]")
    for ax in (left, right):
        ax.set_xlabel("time after the release [s]")
        if ax.get_legend_handles_labels()[0]:
            # below the panel, where it covers no data (issue 17)
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    fig.suptitle(f"{SYNTHETIC}: envelope and extrema", fontsize=9)
    return _finish(fig, (left, right))


def fumu_readings_figure(readings: pd.DataFrame, errata: Mapping[str, float]):
    """Eq. 3.2.1 against the end mass for the three gravity forms, with the candidate
    readings and the band of end masses that round to Table 3.3's f_n."""
    fig, ax = _figure(7, 3.4)
    masses = np.linspace(15.0, 35.0, 201)
    table_3_3 = fumu_comparison.table_3_3_parameters()
    for model, style in zip(fumu.GRAVITY_MODELS, ("C0-", "C1--", "C2:")):
        curve = [replace(table_3_3, end_mass_kg=m, gravity_model=model).natural_frequency_hz for m in masses]
        ax.plot(masses, curve, style, label=f"eq. 3.2.1, gravity: {model}")
    ax.axhline(fumu_comparison.table_3_3()["f_n"], color="k", lw=0.8, label="Table 3.3: natural frequency")
    ax.axvspan(
        errata["fumu_end_mass_low_kg"],
        errata["fumu_end_mass_high_kg"],
        color="C3",
        alpha=0.3,
        label="end masses that round to it",
    )
    for row in readings[readings["gravity_model"] == "inverted"].itertuples():
        ax.plot(row.end_mass_kg, row.natural_frequency_hz, "ko", mfc="none")
    ax.set_xlabel("end mass [kg]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.legend()
    return _finish(fig, ax)


# ---------------------------------------------------------------------------- results at a glance
#: The chapter's rows of "Results at a glance" (book/results.md; :mod:`microscope_support.book.glance`).
GLANCE: tuple[Row, ...] = (
    Row(
        "com-ratio",
        (Quantity(("com_ratio_min", "com_ratio_max"), table_3_2_ratio_range(), ".1f", "absolute", 0.5, "+.1f"),),
    ),
    single_row(
        "f2-config4", "f2_config4_model_hz", "model_second_frequency_config4_hz", ".2f", "relative", 3.0, "+.1f"
    ),
    single_row("f3-config4", "f3_config4_model_hz", "model_third_frequency_config4_hz", ".2f", "relative", 3.0, "+.1f"),
    Row(
        "damping-range",
        (
            Quantity(
                ("model_damping_min_pct", "model_damping_max_pct"),
                (ThesisValue.scalar("model_damping_ratio_min_pct"), ThesisValue.scalar("model_damping_ratio_max_pct")),
                ".1f",
                "absolute",
                0.5,
                "+.1f",
            ),
        ),
    ),
    single_row("fumu-analytical", "fumu_eq_3_2_1_hz", "fumu_analytical_frequency_hz", ".2f", "absolute", 0.005, "+.3f"),
    single_row(
        "fumu-matlab",
        "fumu_eq_3_2_2_hz",
        "fumu_matlab_frequency_hz",
        ".2f",
        "absolute",
        0.005,
        "+.2f",
        if_differs="thesis erratum",
    ),
)
GLUED += glance_declarations(GLANCE)
