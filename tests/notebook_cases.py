"""What the tests expect of each chapter notebook: ONE place for chapter authors to edit.

For every chapter notebook listed in ``_toc.yml`` there is one :class:`NotebookCase`:

``smoke_parameters``
    Parameters that make the notebook quick (a few levels, one configuration, ...): the
    package's ``smoke`` preset (microscope_support/book/presets.py, edit them there). They
    are used for the small book that ``make test`` builds once (tests/book_pipeline.py):
    the notebooks run through the real pipeline (microscope_support.book.build, papermill) with
    these values, and the smoke tests read the executed copies back.
``glue``
    Name of each value the notebook glues (``myst_nb.glue(name, value)``) -> a check of
    the glued value. The value arrives as it was displayed: a number, string, list or
    dict (parsed from its ``text/plain`` repr), or :class:`Glued` for figures and other
    rich outputs. Use the helpers below, with the thesis value read from ``data/thesis``
    and the tolerance stated, e.g.::

        "f1_config4_hz": close_to(thesis_value("..."), rel=0.05),

    Every name listed must be glued; a check returns None or raises AssertionError.

The smoke parameters should keep every notebook under ~30 s (the full book under 3 min).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any
from collections.abc import Callable

from microscope_support.book.presets import preset_parameters


@dataclass(frozen=True)
class Glued:
    """A glued output that is not a plain literal (figure, DataFrame, ...)."""

    name: str
    mime_types: tuple[str, ...]
    text: str | None


@dataclass(frozen=True)
class NotebookCase:
    """Smoke parameters and glue checks of one chapter notebook (see module docstring)."""

    smoke_parameters: dict[str, Any] = field(default_factory=dict)
    glue: dict[str, Callable[[Any], None]] = field(default_factory=dict)


def equals(expected: Any) -> Callable[[Any], None]:
    """Check that the glued value equals ``expected`` exactly."""

    def check(value: Any) -> None:
        assert value == expected, f"glued {value!r}, expected {expected!r}"

    return check


def close_to(expected: float, rel: float = 0.0, abs_tol: float = 0.0) -> Callable[[Any], None]:
    """Check that the glued number is within ``rel`` (relative) or ``abs_tol`` of ``expected``."""

    def check(value: Any) -> None:
        assert isinstance(value, (int, float)) and not isinstance(value, bool), f"glued {value!r} is not a number"
        assert math.isclose(value, expected, rel_tol=rel, abs_tol=abs_tol), (
            f"glued {value!r}, expected {expected!r} (rel {rel}, abs {abs_tol})"
        )

    return check


def between(low: float, high: float) -> Callable[[Any], None]:
    """Check that the glued number lies in [low, high]."""

    def check(value: Any) -> None:
        assert isinstance(value, (int, float)) and not isinstance(value, bool), f"glued {value!r} is not a number"
        assert low <= value <= high, f"glued {value!r} is not in [{low}, {high}]"

    return check


def verdicts(stem: str, **expected: str) -> dict[str, Callable[[Any], None]]:
    """Checks that every row of the chapter's "Results at a glance" (``GLANCE`` of its module,
    which declares the thesis value and the tolerance) gets its verdict: "reproduced", or
    the one given by row key (``t52_k2="thesis erratum"``, dashes as underscores)."""
    import importlib

    from microscope_support.book.glance import cell_name

    rows = importlib.import_module(f"microscope_support.book.chapters.{stem}").GLANCE
    keys = {row.key.replace("-", "_") for row in rows if not row.beyond}
    unknown = sorted(set(expected) - keys)
    assert not unknown, f"{stem} has no rows {unknown}"
    return {
        cell_name(row.key, "verdict"): equals(expected.get(row.key.replace("-", "_"), "reproduced"))
        for row in rows
        if not row.beyond
    }


def _scalar(key: str) -> float:
    """A thesis value from data/thesis/scalar_results.csv."""
    from microscope_support import data_files

    return data_files.scalar(key)


def is_figure(value: Any) -> None:
    """Check that the glued output is an image (a matplotlib figure glued with ``glue(name, fig)``)."""
    assert isinstance(value, Glued) and any(m.startswith("image/") for m in value.mime_types), (
        f"glued {value!r} is not a figure"
    )


def _ch5_table(name: str, key_column: str, key: Any, column: str) -> float:
    """A value of a thesis table in data/thesis (row where ``key_column`` equals ``key``)."""
    from microscope_support import data_files

    table = data_files.read_table(name)
    keys = table[key_column]
    row = table[(keys - key).abs() < 1e-9] if isinstance(key, float) else table[keys == key]
    return float(row[column].iloc[0])


NOTEBOOK_CASES: dict[str, NotebookCase] = {
    # PLACEHOLDER cases for the placeholder notebooks: chapter authors replace each entry
    # with the smoke parameters of their notebook and the values it glues.
    "ch2_model": NotebookCase(
        smoke_parameters=preset_parameters("smoke", "ch2_model"),
        glue={
            # Table 4.12, section 2.2: every row of "Results at a glance" with its declared
            # tolerance; read literally, the 12-mode listing is not reproduced (issue 2)
            **verdicts("ch2_model", listing_literal="differs, explained"),
            # the thesis's values beside them are the data's, unchanged
            "f1_config4_thesis": equals(_scalar("first_frequency_config4_hz")),
            "zeta1_config1_thesis": equals(_scalar("damping_ratio_config1_pct")),
            "static_config4_thesis": equals(_scalar("static_deflection_config4_mm")),
            "s_config1_thesis": equals(_scalar("objective_s_config1_mm")),
            # section 3.1.2: the mean settling time; eq. 1.4.1 on Table 4.12 gives the printed 6.42 s
            "mean_ts_thesis_printed": equals(_scalar("model_settling_time_s")),
            "mean_ts_thesis_recomputed": close_to(_scalar("model_settling_time_s"), abs_tol=0.005),
            # section 2.2 listing: modes 1-3 within 3 % (model issue); the updated reading's goal
            # of all 12 within 1 % in frequency and 0.5 pp in damping
            "listing_first3_max_pct_literal": between(0.0, 3.0),
            "listing_max_pct_updated": between(0.0, 1.0),
            "listing_damping_within_half_pp_updated": equals(12),
            "ev_mode7_adams_hz": close_to(
                _ch5_table("section_2_2_mode_listing_config1", "mode", 7, "undamped_natural_frequency_hz"), abs_tol=1e-9
            ),
            # eq. 5.1.6 uses a Base centre-of-mass deflection of 9.2E-03 mm (8 %, as deflections)
            "ev_base_com_mm": close_to(_scalar("base_com_deflection_model_config4_mm"), rel=0.08),
            "fit_mic_offset_mm": between(55.0, 75.0),
            # errata of chapter 2: eq. 2.1.2's window and section 4.1.1's Support (0.45 m, 0.31 m)
            "erratum_window_steps": equals(
                round(0.75 * _scalar("simulation_t_end_s") / _scalar("simulation_t_step_s"))
            ),
            "erratum_support_horizontal_m": close_to(_scalar("support_horizontal_length_config4_m"), abs_tol=5e-4),
            "erratum_support_vertical_m": close_to(_scalar("support_vertical_length_config4_m"), abs_tol=5e-4),
            "fig_stand_configurations": is_figure,
            "fig_release_responses": is_figure,
            "fig_modes_config1": is_figure,
            "fig_modes_config4": is_figure,
            "anim_modes_config4": is_figure,
        },
    ),
    "ch3_validation": NotebookCase(
        smoke_parameters=preset_parameters("smoke", "ch3_validation"),
        glue={
            # section 3.1.2, Tables 3.2, 3.3: the rows of "Results at a glance"; eq. 3.2.2's
            # printed 3.35 Hz is an erratum
            **verdicts("ch3_validation", fumu_matlab="thesis erratum"),
            # section 3.1.2 / Table 4.12 with the model acceptance tolerances
            "f1_config4_model_hz": close_to(_scalar("first_frequency_config4_hz"), rel=0.025),
            "f1_config1_model_hz": close_to(_scalar("first_frequency_config1_hz"), rel=0.025),
            "f1_config4_measured_hz": equals(_scalar("measured_first_frequency_config4_hz")),
            # eq. 1.4.1 on Table 4.12 reproduces the printed 6.42 s to its last digit
            "thesis_settling_recomputed_s": close_to(_scalar("model_settling_time_s"), abs_tol=0.005),
            "model_settling_time_s": close_to(_scalar("model_settling_time_s"), rel=0.05),
            # section 3.1.1: measured deflections "about two to three times" the model's
            "static_ratio_min": between(1.9, 3.0),
            "static_ratio_max": between(1.9, 3.0),
            "uniform_factor": between(2.0, 3.0),
            # the softened stand would vibrate far below the measured 3.08 Hz
            "uniform_f1_hz": between(0.0, 0.75 * _scalar("measured_first_frequency_config4_hz")),
            # errata: the thesis's arithmetic and the bipolar DAQ reading print as 3.1 um
            "erratum_dac_levels": equals(4096.0),
            "erratum_resolution_thesis_um": close_to(_scalar("laser_resolution_um"), abs_tol=0.05),
            "erratum_resolution_bipolar_um": close_to(_scalar("laser_resolution_um"), abs_tol=0.05),
            # Appendix E's zeta = 0.16 is the 2.6 % of configuration 4 once divided by 2 pi
            "erratum_envelope_zeta_pct": close_to(_scalar("damping_ratio_config4_pct"), abs_tol=0.1),
            "erratum_fumu_matlab_hz": close_to(_scalar("fumu_analytical_frequency_hz"), abs_tol=0.005),
            "fumu_laser_fit_hz": close_to(_scalar("fumu_analytical_frequency_hz"), abs_tol=0.005),
            "fumu_rounding_count": equals(1),
            # the robust estimators on the synthetic records, with the notebook's tolerances
            "est_padded_frequency_error": between(-0.5, 0.5),
            "est_logdec_damping_error": between(-0.1, 0.1),
            "est_fitn_damping_error": between(-0.1, 0.1),
            "stiffness_nominal_ls_error_pct": between(-0.5, 0.5),
            # the thesis's design stays in the sensor's range: every estimate is defined
            "record_note": equals(""),
            "staircase_note": equals(""),
            "estimates_note": equals(""),
            "fig_static_deflection": is_figure,
            "fig_damping_ranges": is_figure,
            "fig_synthetic_record": is_figure,
            "fig_synthetic_staircase": is_figure,
            "fig_synthetic_spectrum": is_figure,
            "fig_synthetic_envelope": is_figure,
            "fig_fumu_readings": is_figure,
        },
    ),
    "ch4_design_studies": NotebookCase(
        # the thesis comparisons that do not depend on the sample sizes keep their tolerances
        smoke_parameters=preset_parameters("smoke", "ch4_design_studies"),
        glue={
            # the model's S against sections 4.1 / 2.2 (model acceptance tolerance 8 %)
            "s_config4_mm": close_to(_scalar("objective_s_config4_mm"), rel=0.08),
            "s_config1_mm": close_to(_scalar("objective_s_config1_mm"), rel=0.08),
            # eq. 1.4.1 on Tables 4.12 / 4.14 reproduces the printed 6.42 s / 5.29 s
            "thesis_baseline_mean_settling_time_s": close_to(_scalar("model_settling_time_s"), abs_tol=0.005),
            "thesis_414_mean_s": close_to(_scalar("improved_settling_time_s"), abs_tol=0.005),
            # the model's mean settling time over the six configurations within 5 % of 6.42 s
            "baseline_mean_settling_time_s": close_to(_scalar("model_settling_time_s"), rel=0.05),
            # section 4.1.2 (f1 at Mmic = 12 kg) and eq. 4.4.1: the rows of "Results at a glance";
            # the recommendations within their limits do not give the thesis's -17.5 % (issue 17)
            **verdicts("ch4_design_studies", t414_change="differs, explained"),
            # Tables 4.4, 4.5, 4.7: five valid cells each, the same as the thesis's
            "n_valid_horizontal": equals(5),
            "n_valid_vertical": equals(5),
            "n_valid_mass": equals(5),
            "masks_match_all": equals(True),
            # section 4.1.1 / 4.1.6: the largest effects
            "largest_length_effect": equals("L3"),
            "com_largest": equals("CoM3"),
            # section 4.4 improves (thesis -17.5 %); the optimum is at least as good as the
            # reconstruction without the mass split, which lies in its box
            "combined_change_pct": between(-50.0, 0.0),
            "opt_change_pct": between(-50.0, 0.0),
            "opt_vs_combined_s": between(-5.0, 1e-6),
            "thesis_combined_change_pct": equals(_scalar("improved_settling_time_change_pct")),
            "fig_lengths_config4": is_figure,
            "fig_horizontal_redistribution": is_figure,
            "fig_stiffness": is_figure,
            "fig_force_direction": is_figure,
            "fig_combined_response": is_figure,
            "fig_optimisation": is_figure,
            "fig_sobol": is_figure,
        },
    ),
    "ch5_tuned_mass_damper": NotebookCase(
        smoke_parameters=preset_parameters("smoke", "ch5_tuned_mass_damper"),
        glue={
            # Table 5.1 from the thesis's numbers and from the model (tolerances of tests/test_damper.py).
            "m1_from_numbers": close_to(_ch5_table("table_5_1_sdof", "quantity", "m1", "value"), abs_tol=0.05),
            # Tables 5.1, 5.2, 5.4 and the mean settling times: the rows of "Results at a glance";
            # errata: k2 (853 N/m from the rounded tuning), the 6 % claim, the 65.8 %
            **verdicts(
                "ch5_tuned_mass_damper",
                t52_k2="thesis erratum",
                six_percent="thesis erratum",
                mu005_change="thesis erratum",
            ),
            # Section 5.2: frequency range of the modules, and the 6 % claim does not hold.
            "f_high_model": close_to(_scalar("tmd_highest_frequency_hz"), abs_tol=0.02),
            "f_low_model": close_to(_scalar("tmd_lowest_frequency_hz"), abs_tol=0.06),
            "six_percent_claim_holds": equals(False),
            # The envelope time bounds the measured one up to half a period (about 0.19 s).
            "envelope_minus_measured_max_s": between(0.0, 0.2),
            "worst_envelope_robust01": between(1.0, 3.0),
            # the thesis design: every settling-time definition has an answer (issue 13)
            "defined_note": equals("Every definition has an answer in every configuration here."),
            "fig_line_diagram": is_figure,
            "fig_figure_5_5": is_figure,
            "fig_bode": is_figure,
            "fig_tradeoff": is_figure,
            "fig_sensitivity": is_figure,
        },
    ),
}
