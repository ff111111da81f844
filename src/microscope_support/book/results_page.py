"""The book's "Results at a glance": every headline result of the thesis beside this book's.

The book build writes the page ``book/results.md`` into the staging tree after the chapter
notebooks ran (the introduction includes it), from the values the chapters glued::

    from microscope_support.book.results_page import write_results_page
    write_results_page(staging)          # staging/book/results.md

Each :class:`Row` names

- the thesis's printed value, read through :mod:`microscope_support.thesis.headline` from
  ``data/thesis`` (never typed here);
- the book's value, as the chapter stem and glue name it is glued under (declared in
  ``microscope_support.book.chapters.<stem>``);
- the tolerance within which the book's value counts as *reproduced*, and why that
  tolerance;
- the verdict when it is outside: *differs, explained* or *thesis erratum*, with the
  explanation (a footnote of the page); rows of new work are *beyond the thesis*;
- where the result is shown (a MyST reference).

A value a chapter did not glue, or glued as "not defined" (a smaller book built with smoke
parameters, a study switched off), shows as "not defined" and so does the row's verdict.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from microscope_support.book.glue import NOT_DEFINED
from microscope_support.book.results import read_glued_values
from microscope_support.book.tables import Column, format_value, table_markdown
from microscope_support.thesis.headline import ThesisValue, column_range, table_3_2_ratio_range, thesis_value

__all__ = [
    "Quantity",
    "Row",
    "ROWS",
    "TOLERANCE_REASONS",
    "VERDICTS",
    "glued_names",
    "read_glued",
    "row_values",
    "render_results_page",
    "write_results_page",
]

#: A no-break space: a value and its unit never part.
NBSP = "\u00a0"

#: The verdicts a row can carry, in words.
VERDICTS = ("reproduced", "differs, explained", "thesis erratum", "beyond the thesis", NOT_DEFINED)

CH2, CH3, CH4, CH5 = "ch2_model", "ch3_validation", "ch4_design_studies", "ch5_tuned_mass_damper"

#: Why a tolerance counts as "reproduced" (key -> sentence shown under the table).
TOLERANCE_REASONS: dict[str, str] = {
    "acceptance": "the tolerances of the model's acceptance tests (`tests/test_model_acceptance.py`): "
    "first frequencies 2.5 %, higher modes 3 %, damping ratios 0.5 percentage points (pp), "
    "static deflections and $S$ 8 %",
    "mean": "a mean of eq. 1.4.1 over the six configurations within 5 %: twice the 2.5 % of a "
    "frequency, since the settling time goes with $1/(\\zeta\\omega_n)$",
    "change": "a change of the mean settling time within 3 percentage points",
    "printed": "half a unit of the last digit the thesis prints (the value follows from the "
    "thesis's own numbers, so nothing but rounding may separate them)",
    "words": 'the thesis states it in words ("about two to three times"): within 0.5 of its own Table 3.2 ratios',
    "sdof": "the tolerances of the damper tests (`tests/test_damper.py`): effective mass 8 %, "
    "frequency 4 % (the model's deflections, not the thesis's rounded ones)",
    "count": "every mode of the listing",
    "damper": "the tolerances of the chapter's own checks (`tests/notebook_cases.py`): 0.05 Hz and "
    "1.5 pp, since the damping ratios with a damper (10–24 %) depend on directions of motion "
    "that the thesis does not state",
    "bound": 'a claim of a lower bound ("at least") holds when the book\'s value is not below it',
}


@dataclass(frozen=True)
class Quantity:
    """One number (or range) of a row: the thesis's and the book's, how to show and compare them.

    ``thesis`` holds one :class:`ThesisValue` (or two for a range, or a float computed from
    the thesis's printed numbers by the thesis layer), ``book`` one glue name (two for a
    range) of chapter ``stem``. ``difference`` is ``"relative"`` (in %) or ``"absolute"``
    (in ``unit``; percentage points for a value in %), ``tolerance`` in the same terms.
    A text value (``kind="text"``) is shown, never compared; a ``kind="largest difference"``
    quantity's glued value *is* the largest absolute difference over a thesis table (in
    ``difference`` terms), compared with the tolerance, and ``thesis`` holds the range of the
    table's values. ``at_least`` marks a thesis
    claim of a lower bound ("at least 6 %"): reproduced when the book's value is not below it.
    ``thesis_format`` shows the thesis's value at its own precision where it differs from
    ``format``.
    """

    stem: str
    book: tuple[str, ...]
    thesis: tuple[ThesisValue | float, ...] = ()
    unit: str = ""
    format: str = ".2f"
    difference: str = "relative"
    tolerance: float | None = None
    difference_format: str | None = None
    kind: str = "number"
    at_least: bool = False
    thesis_format: str | None = None

    def __post_init__(self):
        if self.difference not in ("relative", "absolute"):
            raise ValueError(f"difference={self.difference!r}: must be 'relative' or 'absolute'")
        if self.kind not in ("number", "text", "largest difference"):
            raise ValueError(f"kind={self.kind!r}: must be 'number', 'text' or 'largest difference'")
        if self.thesis and len(self.thesis) != len(self.book) and self.kind != "largest difference":
            raise ValueError(f"{self.book}: {len(self.thesis)} thesis values for {len(self.book)} book values")

    @property
    def difference_unit(self) -> str:
        if self.difference == "relative":
            return "%"
        return "pp" if self.unit == "%" else self.unit


@dataclass(frozen=True)
class Row:
    """One line of the results table (see the module docstring)."""

    key: str
    result: str
    quantities: tuple[Quantity, ...]
    shown: str
    reason: str | None = None
    if_differs: str = "differs, explained"
    explanation: str = ""
    beyond: bool = False
    thesis_text: str = ""

    def __post_init__(self):
        if self.if_differs not in ("differs, explained", "thesis erratum"):
            raise ValueError(
                f"row {self.key!r}: if_differs={self.if_differs!r} must be 'differs, explained' or 'thesis erratum'"
            )
        if self.reason is not None and self.reason not in TOLERANCE_REASONS:
            raise ValueError(f"row {self.key!r}: reason {self.reason!r} is not one of {list(TOLERANCE_REASONS)}")
        if not self.beyond and any(q.tolerance is None and q.kind != "text" for q in self.quantities):
            raise ValueError(f"row {self.key!r}: every compared quantity needs a tolerance")
        if self.if_differs == "thesis erratum" and not self.explanation:
            raise ValueError(f"row {self.key!r}: an erratum needs its explanation")


def _doc(stem: str, text: str) -> str:
    return f"{{doc}}`{text.replace(' ', NBSP)} <../notebooks/{stem}>`"


def _numref(name: str) -> str:
    return f"{{numref}}`{name}`"


def _t412(configuration: int, column: str) -> ThesisValue:
    return ThesisValue("table_4_12_initial_performance", column, ("configuration", configuration), "Table 4.12")


def _scalar(key: str) -> ThesisValue:
    return ThesisValue.scalar(key)


def _configuration_text(configuration: int) -> str:
    a12 = thesis_value(_t412(configuration, "axis1_2_deg"))
    a3 = thesis_value(_t412(configuration, "axis3_deg"))
    return f"configuration {configuration} ({a12:.0f}°, {a3:+.0f}°)".replace("+0°", "0°")


def _table_4_12_row(configuration: int) -> Row:
    measured = {1: "measured_first_frequency_config1_hz", 4: "measured_first_frequency_config4_hz"}
    note = ""
    if configuration in measured:
        note = f" (measured: {thesis_value(_scalar(measured[configuration])):.2f} Hz, section 3.1.2)"
    return Row(
        key=f"t412-config{configuration}",
        result=f"Table 4.12, {_configuration_text(configuration)}: first natural frequency, damping ratio{note}",
        quantities=(
            Quantity(
                CH2,
                (f"f1_config{configuration}_model",),
                (_t412(configuration, "first_frequency_hz"),),
                "Hz",
                ".2f",
                "relative",
                2.5,
                "+.1f",
            ),
            Quantity(
                CH2,
                (f"zeta1_config{configuration}_model",),
                (_t412(configuration, "damping_ratio_pct"),),
                "%",
                ".1f",
                "absolute",
                0.5,
                "+.1f",
            ),
        ),
        shown=_numref("tab-table-4-12"),
        reason="acceptance",
    )


def _rows() -> tuple[Row, ...]:
    listing = ThesisValue("section_2_2_mode_listing_config1", source="section 2.2")
    ratio_low, ratio_high = table_3_2_ratio_range()
    f412 = column_range("table_4_12_initial_performance", "first_frequency_hz")
    z412 = column_range("table_4_12_initial_performance", "damping_ratio_pct")
    f54 = column_range("table_5_4_tmd_performance", "first_frequency_hz")
    z54 = column_range("table_5_4_tmd_performance", "damping_ratio_pct")
    rows = [_table_4_12_row(c) for c in (1, 4)]
    rows += [
        Row(
            "t412-all",
            "Table 4.12, all six configurations: largest difference in the first natural frequency "
            "and in its damping ratio",
            (
                Quantity(
                    CH2, ("t412_max_freq_pct",), f412, "Hz", ".2f", "relative", 2.5, ".1f", kind="largest difference"
                ),
                Quantity(
                    CH2, ("t412_max_damp_pp",), z412, "%", ".1f", "absolute", 0.5, ".2f", kind="largest difference"
                ),
            ),
            _numref("tab-table-4-12"),
            "acceptance",
        ),
    ]
    rows += [
        Row(
            "mean-settling",
            "Eq. 1.4.1 averaged over the six configurations of Table 4.12: mean 2 % settling "
            f"time (measured: {thesis_value(_scalar('measured_settling_time_s')):.2f} s, section 3.1.2)",
            (
                Quantity(
                    CH2, ("mean_ts_model",), (_scalar("model_settling_time_s"),), "s", ".2f", "relative", 5.0, "+.1f"
                ),
            ),
            _numref("tab-table-4-12"),
            "mean",
            explanation="The thesis's 6.42 s is eq. 1.4.1 on its own Table 4.12 "
            "({ch2_model.mean_ts_thesis_recomputed:.3f} s recomputed); the model's mean is "
            "{ch3_validation.model_settling_vs_measured_pct:+.1f} % from the measured 6.69 s.",
        ),
        Row(
            "listing-literal",
            "Section 2.2, configuration 1: modes of the 12-mode listing within 1 % in "
            "frequency, Table 2.2 read literally",
            (Quantity(CH2, ("listing_within_1pct_literal",), (listing,), "", "d", "absolute", 0.0, "+d"),),
            _numref("tab-listing"),
            "count",
            explanation="Table 2.2 leaves the axes of the springs and inertias, the microscope's position and "
            "its inertia implicit ({ref}`model-readings`). Read literally, the first three modes "
            "are within {ch2_model.listing_first3_max_pct_literal:.1f} % and the worst, mode "
            "{ch2_model.listing_worst_mode_literal:d}, is {ch2_model.listing_max_pct_literal:.0f} % "
            "off; the updated reading (next row) fits all twelve.",
        ),
        Row(
            "listing-updated",
            "Section 2.2, configuration 1: modes of the 12-mode listing within 1 % in frequency, the updated reading",
            (Quantity(CH2, ("listing_within_1pct_updated",), (listing,), "", "d", "absolute", 0.0, "+d"),),
            _numref("tab-listing"),
            "count",
            explanation="The updated reading ({ref}`model-readings`) puts every mode within "
            "{ch2_model.listing_max_pct_updated:.2f} %.",
        ),
        Row(
            "static-config1",
            "Section 2.2, configuration 1: static deflection of the microscope for $F_z$ = −10 N",
            (
                Quantity(
                    CH2,
                    ("static_config1_model",),
                    (_scalar("static_deflection_config1_mm"),),
                    "mm",
                    ".2f",
                    "relative",
                    8.0,
                    "+.1f",
                ),
            ),
            _numref("tab-headline"),
            "acceptance",
        ),
        Row(
            "static-config4",
            "Section 2.2, configuration 4: static deflection of the microscope for $F_z$ = −10 N",
            (
                Quantity(
                    CH2,
                    ("static_config4_model",),
                    (_scalar("static_deflection_config4_mm"),),
                    "mm",
                    ".2f",
                    "relative",
                    8.0,
                    "+.1f",
                ),
            ),
            _numref("tab-headline"),
            "acceptance",
        ),
        Row(
            "s-config1",
            "Section 2.2, configuration 1: objective $S$ (eq. 2.1.2)",
            (
                Quantity(
                    CH2,
                    ("s_config1_model",),
                    (_scalar("objective_s_config1_mm"),),
                    "mm",
                    ".2f",
                    "relative",
                    8.0,
                    "+.1f",
                ),
            ),
            _numref("tab-headline"),
            "acceptance",
        ),
        Row(
            "s-config4",
            "Section 4.1, configuration 4: objective $S$ (eq. 2.1.2)",
            (
                Quantity(
                    CH2,
                    ("s_config4_model",),
                    (_scalar("objective_s_config4_mm"),),
                    "mm",
                    ".2f",
                    "relative",
                    8.0,
                    "+.1f",
                ),
            ),
            _numref("tab-headline"),
            "acceptance",
        ),
        # chapter 3
        Row(
            "com-ratio",
            "Section 3.1.1, Table 3.2: measured over modelled deflection of the centres of mass, "
            "configuration 4 (smallest–largest)",
            (
                Quantity(
                    CH3, ("com_ratio_min", "com_ratio_max"), (ratio_low, ratio_high), "", ".1f", "absolute", 0.5, "+.1f"
                ),
            ),
            _numref("tab-static-com"),
            "words",
            explanation="The thesis explains the factor by play in the joints; chapter 3 shows which joint "
            "compliances would explain Table 3.1, and that a uniformly softened stand would "
            "vibrate at {ch3_validation.uniform_f1_hz:.2f} Hz, far below the measured "
            "{ch3_validation.measured_f1_config4_hz:.2f} Hz.",
        ),
        Row(
            "f2-config4",
            "Section 3.1.2, configuration 4: second natural frequency (measured: "
            f"{thesis_value(_scalar('measured_second_frequency_config4_hz')):.2f} Hz)",
            (
                Quantity(
                    CH3,
                    ("f2_config4_model_hz",),
                    (_scalar("model_second_frequency_config4_hz"),),
                    "Hz",
                    ".2f",
                    "relative",
                    3.0,
                    "+.1f",
                ),
            ),
            _numref("tab-frequencies"),
            "acceptance",
        ),
        Row(
            "f3-config4",
            "Section 3.1.2, configuration 4: third natural frequency (measured: "
            f"{thesis_value(_scalar('measured_third_frequency_config4_hz')):.2f} Hz)",
            (
                Quantity(
                    CH3,
                    ("f3_config4_model_hz",),
                    (_scalar("model_third_frequency_config4_hz"),),
                    "Hz",
                    ".2f",
                    "relative",
                    3.0,
                    "+.1f",
                ),
            ),
            _numref("tab-frequencies"),
            "acceptance",
        ),
        Row(
            "damping-range",
            "Section 3.1.2: damping ratios of the model over the six configurations "
            f"(measured: {thesis_value(_scalar('measured_damping_ratio_min_pct')):.1f}–"
            f"{thesis_value(_scalar('measured_damping_ratio_max_pct')):.1f} %)",
            (
                Quantity(
                    CH3,
                    ("model_damping_min_pct", "model_damping_max_pct"),
                    (_scalar("model_damping_ratio_min_pct"), _scalar("model_damping_ratio_max_pct")),
                    "%",
                    ".1f",
                    "absolute",
                    0.5,
                    "+.1f",
                ),
            ),
            _numref("tab-damping"),
            "acceptance",
        ),
        Row(
            "fumu-analytical",
            "Section 3.2, Table 3.3: first natural frequency of the Arm test module, eq. 3.2.1",
            (
                Quantity(
                    CH3,
                    ("fumu_eq_3_2_1_hz",),
                    (_scalar("fumu_analytical_frequency_hz"),),
                    "Hz",
                    ".2f",
                    "absolute",
                    0.005,
                    "+.3f",
                ),
            ),
            _numref("tab-fumu-methods"),
            "printed",
            explanation="Only with the 26.8 kg of Table 3.3's garbled first row as the end mass; its "
            "20.0 kg gives {ch3_validation.erratum_fumu_m_end_hz:.2f} Hz ({ref}`errata`).",
        ),
        Row(
            "fumu-matlab",
            "Section 3.2: first natural frequency of the Arm test module, the Matlab model (eq. 3.2.2)",
            (
                Quantity(
                    CH3,
                    ("fumu_eq_3_2_2_hz",),
                    (_scalar("fumu_matlab_frequency_hz"),),
                    "Hz",
                    ".2f",
                    "absolute",
                    0.005,
                    "+.2f",
                ),
            ),
            _numref("tab-fumu-methods"),
            "printed",
            "thesis erratum",
            explanation="Eq. 3.2.2 integrated gives {ch3_validation.fumu_eq_3_2_2_hz:.2f} Hz, as the text says "
            '("almost the same as from the measurements"): the printed 3.35 Hz is a typo for '
            "5.35 Hz ({ref}`errata`).",
        ),
        # chapter 4
        Row(
            "mmic12",
            "Section 4.1.2, configuration 4: first natural frequency with a 12 kg microscope",
            (
                Quantity(
                    CH4,
                    ("f1_mmic12_hz",),
                    (_scalar("first_frequency_mmic_12kg_config4_hz"),),
                    "Hz",
                    ".2f",
                    "relative",
                    2.5,
                    "+.1f",
                ),
            ),
            _numref("fig-ch4-masses"),
            "acceptance",
        ),
        # One row for the thesis's headline -17.5 % (issue 17): the book's value is what the
        # recommendations of sections 4.1-4.3 give within their own limits; the design fitted to
        # Table 4.14 is no independent check of it (its -17.4 % follows from the fit).
        Row(
            "t414-change",
            "Eq. 4.4.1, Table 4.14: change of the mean settling time by the combined improvement "
            "of section 4.4, the recommendations of sections 4.1–4.3 within their own limits (goal: −20 %, "
            "section 1.4)",
            (
                Quantity(
                    CH4,
                    ("combined_change_pct",),
                    (_scalar("improved_settling_time_change_pct"),),
                    "%",
                    ".1f",
                    "absolute",
                    3.0,
                    "+.1f",
                ),
            ),
            _numref("tab-ch4-table-4-14"),
            "change",
            explanation="The thesis does not list its improved design. All the recommendations of sections "
            "4.1–4.3 at their limits give {ch4_design_studies.combined_change_pct:.1f} %, the subsets "
            "closest to Table 4.14 {ch4_design_studies.subset_top5_min_pct:.1f} % to "
            "{ch4_design_studies.subset_top5_max_pct:.1f} %; "
            "{ch4_design_studies.table_4_14_recommendation_combinations_inside:d} of the "
            "{ch4_design_studies.table_4_14_recommendation_combinations:d} combinations reproduce "
            "Table 4.14. Its twelve numbers determine only "
            "{ch4_design_studies.table_4_14_determined_directions:d} directions of change: the round "
            "design that fits them ({ch4_design_studies.table_4_14_identified_changes}; beyond the "
            "{ch4_design_studies.table_4_14_stiffness_ceiling_pct:+.0f} % ceiling of the stiffnesses: "
            "{ch4_design_studies.table_4_14_identified_beyond_ceiling}) is one member of that family, "
            "and its {ch4_design_studies.table_4_14_identified_change_pct:.1f} % follows from the fit, "
            "no independent confirmation ({numref}`tab-ch4-identification-reproduction`). The thesis's "
            "own times give {ch4_design_studies.erratum_eq441_printed_times_pct:.1f} % rounded and "
            "{ch4_design_studies.erratum_eq441_unrounded_pct:.2f} % unrounded ({ref}`errata`).",
        ),
        Row(
            "optimisation",
            "Beyond the thesis: change of the mean settling time by an optimisation within "
            "the practical ranges of section 4.3, without a damper",
            (Quantity(CH4, ("opt_change_pct",), (), "%", ".1f", "absolute"),),
            _numref("tab-ch4-optimum"),
            beyond=True,
            thesis_text="not done (section 6.1)",
        ),
        Row(
            "sobol",
            "Beyond the thesis: the design variable with the largest total Sobol index for the mean settling time",
            (Quantity(CH4, ("sobol_first_ts",), (), kind="text"),),
            _numref("tab-ch4-sobol-settling"),
            beyond=True,
            thesis_text="not done (section 4)",
        ),
        # chapter 5
        Row(
            "t51-m1",
            "Table 5.1, eq. 5.1.6: effective mass of the equivalent single-degree-of-freedom system at the Yoke",
            (
                Quantity(
                    CH5,
                    ("m1_model",),
                    (ThesisValue("table_5_1_sdof", "value", ("quantity", "m1")),),
                    "kg",
                    ".1f",
                    "relative",
                    8.0,
                    "+.1f",
                ),
            ),
            _numref("tab-sdof"),
            "sdof",
            explanation="Eq. 5.1.6 with the thesis's own numbers gives {ch5_tuned_mass_damper.m1_from_numbers:.1f} kg; "
            "the model's smaller deflections at the microscope give the book's value.",
        ),
        Row(
            "t51-f1",
            "Table 5.1, eq. 5.1.8: natural frequency of the equivalent system",
            (
                Quantity(
                    CH5,
                    ("f1_sdof_model",),
                    (ThesisValue("table_5_1_sdof", "value", ("quantity", "omega1")),),
                    "Hz",
                    ".2f",
                    "relative",
                    4.0,
                    "+.1f",
                ),
            ),
            _numref("tab-sdof"),
            "sdof",
            explanation="Printed as $\\omega_1$ = 2.89 Hz: the root of eq. 5.1.8 is "
            "{ch5_tuned_mass_damper.erratum_omega1_rad_s:.2f} rad/s, and 2.89 Hz is "
            "$\\omega_1/2\\pi$ ({ref}`errata`).",
        ),
        Row(
            "t52-zeta2",
            "Table 5.2, $\\mu$ = 0.10: optimal damping ratio of the damper (eq. 5.1.12)",
            (
                Quantity(
                    CH5,
                    ("zeta2_opt_mu01",),
                    (ThesisValue("table_5_2_optimal_tmd", "zeta2_opt", ("mu", 0.10)),),
                    "",
                    ".3f",
                    "absolute",
                    0.0005,
                    "+.5f",
                ),
            ),
            _numref("tab-table-5-2"),
            "printed",
            explanation="Only with the structural-damping term outside the square root; eq. 5.1.12 as "
            "printed gives {ch5_tuned_mass_damper.zeta2_printed_mu01:.4f} ({ref}`errata`).",
        ),
        Row(
            "t52-k2",
            "Table 5.2, $\\mu$ = 0.10: stiffness of the damper",
            (
                Quantity(
                    CH5,
                    ("k2_mu01",),
                    (ThesisValue("table_5_2_optimal_tmd", "k2_n_per_m", ("mu", 0.10)),),
                    "N/m",
                    ".0f",
                    "absolute",
                    0.5,
                    "+.0f",
                ),
            ),
            _numref("tab-table-5-2"),
            "printed",
            "thesis erratum",
            explanation="853 N/m follows from the rounded 2.59 Hz; the unrounded tuning gives "
            "{ch5_tuned_mass_damper.erratum_f2_unrounded_hz:.3f} Hz and "
            "{ch5_tuned_mass_damper.erratum_k2_unrounded_n_per_m:.0f} N/m ({ref}`errata`).",
        ),
        Row(
            "six-percent",
            "Section 5.2, Figure 5.2: added damping of the practical damper (Table 5.3) guaranteed over 2.67–3.69 Hz",
            (
                Quantity(
                    CH5,
                    ("added_min_eig_pct",),
                    (_scalar("tmd_bierum_min_added_damping_pct"),),
                    "%",
                    ".1f",
                    "absolute",
                    0.0,
                    "+.1f",
                    at_least=True,
                    thesis_format=".0f",
                ),
            ),
            _numref("tab-six-percent"),
            "bound",
            "thesis erratum",
            explanation="The least added damping over the range, from the eigenvalues with $\\zeta_1$ = 0 "
            "as in the line diagram; from the peak amplification it is "
            "{ch5_tuned_mass_damper.added_min_amp_pct:.1f} %, and less with the structure's "
            "damping: the claim of at least 6 % does not hold ({ref}`errata`).",
        ),
        Row(
            "t54-all",
            "Table 5.4, all six configurations with the practical damper: largest difference in the "
            "first natural frequency and in its damping ratio",
            (
                Quantity(
                    CH5, ("t54_max_freq_diff_hz",), f54, "Hz", ".2f", "absolute", 0.05, ".3f", kind="largest difference"
                ),
                Quantity(
                    CH5, ("t54_max_damp_diff_pp",), z54, "%", ".1f", "absolute", 1.5, ".2f", kind="largest difference"
                ),
            ),
            _numref("tab-table-5-4"),
            "damper",
            explanation="The thesis does not say in which directions its damper moves; chapter 5 compares "
            "the readings of the directions ({ch5_tuned_mass_damper.directions:}).",
        ),
        Row(
            "t54-mean",
            "Table 5.4, eq. 5.2.1: mean settling time with the practical damper",
            (
                Quantity(
                    CH5,
                    ("mean_first_practical",),
                    (_scalar("tmd_practical_settling_time_s"),),
                    "s",
                    ".2f",
                    "relative",
                    5.0,
                    "+.1f",
                ),
            ),
            _numref("tab-mean-settling"),
            "mean",
        ),
        Row(
            "t54-change",
            "Eq. 5.2.1: change of the mean settling time by the practical damper",
            (
                Quantity(
                    CH5,
                    ("reduction_first_practical",),
                    (_scalar("tmd_practical_settling_time_change_pct"),),
                    "%",
                    ".1f",
                    "absolute",
                    3.0,
                    "+.1f",
                ),
            ),
            _numref("tab-mean-settling"),
            "change",
        ),
        Row(
            "mu005-mean",
            "Section 5.2: mean settling time with the optimal damper for $\\mu$ = 0.05 (Table 5.2)",
            (
                Quantity(
                    CH5,
                    ("mean_first_opt005",),
                    (_scalar("tmd_optimal_mu005_settling_time_s"),),
                    "s",
                    ".2f",
                    "relative",
                    5.0,
                    "+.1f",
                ),
            ),
            _numref("tab-mean-settling"),
            "mean",
        ),
        Row(
            "mu001-mean",
            "Section 5.2: mean settling time with the optimal damper for $\\mu$ = 0.01 (Table 5.2)",
            (
                Quantity(
                    CH5,
                    ("mean_first_opt001",),
                    (_scalar("tmd_optimal_mu001_settling_time_s"),),
                    "s",
                    ".2f",
                    "relative",
                    5.0,
                    "+.1f",
                ),
            ),
            _numref("tab-mean-settling"),
            "mean",
        ),
        Row(
            "mu005-change",
            "Section 5.2: improvement by the optimal damper for $\\mu$ = 0.05, from the "
            "thesis's own mean settling times",
            (
                Quantity(
                    CH5,
                    ("erratum_mu005_reduction_pct",),
                    (_scalar("tmd_optimal_mu005_settling_time_reduction_pct"),),
                    "%",
                    ".1f",
                    "absolute",
                    0.05,
                    "+.1f",
                ),
            ),
            _numref("tab-mean-settling"),
            "printed",
            "thesis erratum",
            explanation="(6.42 − 2.26)/6.42 is {ch5_tuned_mass_damper.erratum_mu005_reduction_pct:.1f} %, "
            "not the printed 65.8 % ({ref}`errata`).",
        ),
        Row(
            "robust",
            "Beyond the thesis: worst-case settling time (six configurations, the microscope's "
            "mass range) of a damper designed for the worst case, $\\mu$ = 0.10",
            (Quantity(CH5, ("worst_envelope_robust01",), (), "s", ".2f", "absolute"),),
            _numref("tab-robust"),
            beyond=True,
            thesis_text="not done",
            explanation="The practical damper of Table 5.3 gives "
            "{ch5_tuned_mass_damper.worst_envelope_practical:.2f} s in its worst case, the stand "
            "without a damper {ch5_tuned_mass_damper.worst_envelope_none:.2f} s.",
        ),
    ]
    return tuple(rows)


ROWS: tuple[Row, ...] = _rows()


def glued_names(rows: Sequence[Row] | None = None) -> dict[str, set[str]]:
    """Chapter stem -> the glue names the rows read (values and explanations); ``rows``
    defaults to :data:`ROWS`."""
    names: dict[str, set[str]] = {}
    for row in ROWS if rows is None else rows:
        for quantity in row.quantities:
            names.setdefault(quantity.stem, set()).update(quantity.book)
        for stem, name, _ in _PLACEHOLDER.findall(row.explanation):
            names.setdefault(stem, set()).add(name)
    return names


# ---------------------------------------------------------------------------------------------
# reading the glued values of executed notebooks


def read_glued(notebooks: Path, stems: Sequence[str] | None = None) -> dict[str, dict[str, object]]:
    """Chapter stem -> glued numbers and text (figures and tables left out), for the executed
    notebooks in the folder ``notebooks`` (every ``*.ipynb`` there, or the given stems; a
    missing notebook gives no values). Read by :func:`microscope_support.book.results.read_glued_values`."""
    stems = sorted(p.stem for p in notebooks.glob("*.ipynb")) if stems is None else list(stems)
    glued: dict[str, dict[str, object]] = {}
    for stem in stems:
        path = notebooks / f"{stem}.ipynb"
        values = read_glued_values(path) if path.is_file() else {}
        glued[stem] = {name: value for name, value in values.items() if isinstance(value, (int, float, str))}
    return glued


# ---------------------------------------------------------------------------------------------
# the page

_PLACEHOLDER = re.compile(r"\{(ch\d_\w+?)\.(\w+)(?::([^{}]*))?\}")


def _number(value) -> float | None:
    if isinstance(value, bool) or value is None:
        return None
    if isinstance(value, (int, float)) and math.isfinite(value):
        return float(value)
    return None


def _glued(glued: Mapping[str, Mapping[str, object]], stem: str, name: str):
    return glued.get(stem, {}).get(name)


def _with_unit(text: str, unit: str) -> str:
    """``text`` and its unit, joined by a no-break space (a cell wraps between values only)."""
    return f"{text}{NBSP}{unit}" if unit else text


def _fill(template: str, glued: Mapping[str, Mapping[str, object]]) -> str:
    def replace(match: re.Match) -> str:
        stem, name, spec = match.group(1), match.group(2), match.group(3) or ""
        value = _glued(glued, stem, name)
        number = _number(value)
        if number is not None:
            if spec.endswith("d"):
                return format_value(int(round(number)), spec)
            return format_value(number, spec)
        return value if isinstance(value, str) and value != NOT_DEFINED else NOT_DEFINED

    return _PLACEHOLDER.sub(replace, template)


def _thesis_number(where) -> float:
    return float(where) if isinstance(where, (int, float)) else thesis_value(where)


@dataclass
class _Cells:
    thesis: list[str] = field(default_factory=list)
    book: list[str] = field(default_factory=list)
    difference: list[str] = field(default_factory=list)
    within: list[str] = field(default_factory=list)
    inside: list[bool] = field(default_factory=list)
    missing: bool = False


def _fmt(value: float, spec: str) -> str:
    """``value`` formatted with ``spec`` as the book's tables do (a minus sign, no sign on zero)."""
    if spec.endswith("d"):
        number = int(round(value))
        text = format(number, spec.lstrip("+") if number == 0 else spec)
        return "−" + text[1:] if text.startswith("-") else text
    return format_value(float(value), spec)


def row_values(row: Row, glued: Mapping[str, Mapping[str, object]]) -> dict[str, object]:
    """The cells of one row (thesis, book, difference, tolerance, verdict) for ``glued``
    (chapter stem -> glue name -> value), as text, and ``verdict`` in words."""
    cells = _Cells()
    for q in row.quantities:
        raw = [_glued(glued, q.stem, name) for name in q.book]
        if q.kind == "text":
            texts = [v if isinstance(v, str) and v else NOT_DEFINED for v in raw]
            cells.missing |= NOT_DEFINED in texts
            cells.book.append(" – ".join(texts))
            continue
        book = [_number(v) for v in raw]
        if q.kind == "largest difference":
            cells.book.append("–")
            cells.thesis.append(
                _with_unit("–".join(_fmt(_thesis_number(t), q.thesis_format or q.format) for t in q.thesis), q.unit)
            )
            cells.within.append(_with_unit(f"±{q.tolerance:g}", q.difference_unit))
            if book[0] is None:
                cells.missing = True
                cells.difference.append(NOT_DEFINED)
            else:
                spec = (q.difference_format or q.format).lstrip("+")
                cells.difference.append(f"at{NBSP}most {_with_unit(_fmt(abs(book[0]), spec), q.difference_unit)}")
                cells.inside.append(abs(book[0]) <= q.tolerance * (1 + 1e-9) + 1e-12)
            continue
        if any(v is None for v in book):
            cells.missing = True
            cells.book.append(NOT_DEFINED)
        else:
            cells.book.append(_with_unit("–".join(_fmt(v, q.format) for v in book), q.unit))
        if not q.thesis:
            continue
        thesis = [_thesis_number(t) for t in q.thesis]
        shown = _with_unit("–".join(_fmt(v, q.thesis_format or q.format) for v in thesis), q.unit)
        cells.thesis.append(f"at{NBSP}least {shown}" if q.at_least else shown)
        spec = q.difference_format or ("+" + q.format)
        cells.within.append(
            f"not{NBSP}below"
            if q.at_least
            else ("exact" if q.tolerance == 0 else _with_unit(f"±{q.tolerance:g}", q.difference_unit))
        )
        if any(v is None for v in book):
            cells.difference.append(NOT_DEFINED)
            continue
        if q.difference == "relative":
            diffs = [(b / t - 1.0) * 100.0 for b, t in zip(book, thesis)]
        else:
            diffs = [b - t for b, t in zip(book, thesis)]
        # compare what is shown: a difference that prints as the tolerance counts as inside
        if q.at_least:
            cells.inside.append(all(b >= t for b, t in zip(book, thesis)))
        else:
            cells.inside.append(all(abs(d) <= q.tolerance * (1 + 1e-9) + 1e-12 for d in diffs))
        cells.difference.append(_with_unit(" / ".join(_fmt(d, spec) for d in diffs), q.difference_unit))
    if row.beyond:
        verdict = "beyond the thesis"
    elif cells.missing:
        verdict = NOT_DEFINED
    elif all(cells.inside):
        verdict = "reproduced"
    else:
        verdict = row.if_differs
    return {
        "result": row.result,
        "thesis": ", ".join(cells.thesis) if cells.thesis else (row.thesis_text or "–"),
        "book": "–" if all(cell == "–" for cell in cells.book) else ", ".join(cells.book),
        "difference": ", ".join(cells.difference) if cells.difference else "–",
        "within": ", ".join(cells.within) if cells.within else "–",
        "verdict": verdict,
        "shown": row.shown,
    }


#: LaTeX column types of the table (fractions of the text width; ragged, numbers to the right).
LATEX_COLUMNS = "".join(
    f">{{\\{side}\\arraybackslash}}\\Y{{{width}}}"
    for side, width in (
        ("raggedright", 0.27),
        ("raggedleft", 0.115),
        ("raggedleft", 0.115),
        ("raggedleft", 0.115),
        ("raggedleft", 0.115),
        ("raggedright", 0.135),
        ("raggedright", 0.095),
    )
)

RESULTS_LABEL = "results-at-a-glance"
TABLE_NAME = "tab-results-at-a-glance"


def _summary(counts: Mapping[str, int], total: int) -> str:
    phrases = {
        "reproduced": ("is reproduced", "are reproduced"),
        "differs, explained": ("differs for a reason given in its note", "differ for reasons given in their notes"),
        "thesis erratum": ("is an erratum of the thesis", "are errata of the thesis"),
        "beyond the thesis": ("goes beyond the thesis", "go beyond the thesis"),
        NOT_DEFINED: ("was not computed in this build", "were not computed in this build"),
    }
    parts = [f"{counts[v]} {phrases[v][counts[v] != 1]}" for v in VERDICTS if counts.get(v)]
    text = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
    return f"of its {total} rows, {text}."


def render_results_page(
    glued: Mapping[str, Mapping[str, object]],
    rows: Sequence[Row] | None = None,
    design_overrides: Mapping[str, object] | None = None,
) -> str:
    """The MyST markdown of the "Results at a glance" section (included by the introduction).

    Parameters
    ----------
    glued : mapping
        Chapter stem -> glue name -> value, as read from the executed notebooks
        (:func:`read_glued`); a missing value shows as "not defined".
    rows : sequence of Row, optional
        The rows (default :data:`ROWS`).
    design_overrides : mapping, optional
        Design variables the book was built with that differ from the thesis's design; the
        page then says that the verdicts compare another design with the thesis.

    Returns
    -------
    str
        The page source: a labelled level-2 section with one numbered table, the tolerances
        and the explanations as footnotes.
    """
    rows = ROWS if rows is None else rows
    records = []
    notes: list[tuple[str, str]] = []
    for row in rows:
        cells = row_values(row, glued)
        if row.explanation and cells["verdict"] != "reproduced" or row.explanation and row.beyond:
            label = f"r-{row.key}"
            notes.append((label, _fill(row.explanation, glued)))
            cells["verdict"] = f"{cells['verdict']}[^{label}]"
        records.append(cells)
    frame = pd.DataFrame.from_records(records)
    counts = {v: sum(1 for r in records if r["verdict"].split("[^")[0] == v) for v in VERDICTS}
    columns = [
        Column("result", "Result (place in the thesis)"),
        Column("thesis", "Thesis"),
        Column("book", "This book"),
        Column("difference", "Difference"),
        Column("within", "Reproduced within"),
        Column("verdict", "Verdict"),
        Column("shown", "Shown in"),
    ]
    caption = (
        "The thesis's headline results beside this book's: the thesis's printed value, the "
        "book's computed value, the difference (relative in %, or in percentage points, pp), "
        "the tolerance within which it counts as reproduced, and the verdict."
    )
    lines = [f"({RESULTS_LABEL})=", "## Results at a glance", ""]
    lines += [
        f"{{numref}}`{TABLE_NAME}` sets every headline result of the thesis beside the value this "
        f"book computes: {_summary(counts, len(records))} The book's values are those the chapters "
        "computed in this build, the thesis's are read from `data/thesis/`; the last column links "
        "to the chapter that shows and explains each.",
        "",
    ]
    if design_overrides:
        names = ", ".join(f"`{name}`" for name in design_overrides)
        lines += [
            f"```{{note}}\nThis book was built with design overrides ({names}): the book's values "
            "are for that design, the thesis's for the thesis's design, so the verdicts do not "
            "judge the reproduction.\n```",
            "",
        ]
    # the PDF: a smaller font and set column widths, text ragged (LaTeX would justify it)
    lines += ["```{raw} latex", "\\begingroup\\small", "```", "", f"```{{tabularcolumns}} {LATEX_COLUMNS}", "```", ""]
    lines.append(
        table_markdown(
            frame, caption, TABLE_NAME, columns, align=["left", "right", "right", "right", "right", "left", "left"]
        )
    )
    lines += ["```{raw} latex", "\\endgroup", "```", ""]
    used = [key for key in TOLERANCE_REASONS if any(row.reason == key for row in rows)]
    lines += ["A value counts as *reproduced* when every difference is within its tolerance:", ""]
    lines += [f"- {TOLERANCE_REASONS[key]};" for key in used[:-1]] + [f"- {TOLERANCE_REASONS[used[-1]]}."]
    lines += [
        "",
        "*Differs, explained* says why the book's value differs; *thesis erratum* that the "
        "thesis's number does not follow from its own equations or numbers ({ref}`errata`); "
        "*beyond the thesis* marks new work; *not defined* a value this build did not compute.",
        "",
    ]
    for label, text in notes:
        lines += [f"[^{label}]: {text}", ""]
    return "\n".join(lines)


def write_results_page(staging: Path, design_overrides: Mapping[str, object] | None = None) -> Path:
    """Write ``staging/book/results.md`` from the executed notebooks in ``staging/notebooks``.

    Called by the book build after the notebooks ran (see :mod:`microscope_support.book.build`).
    """
    stems = sorted({q.stem for row in ROWS for q in row.quantities})
    glued = read_glued(Path(staging) / "notebooks", stems)
    path = Path(staging) / "book" / "results.md"
    path.write_text(render_results_page(glued, design_overrides=design_overrides), encoding="utf-8")
    return path
