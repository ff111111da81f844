"""Chapter 2 of the book (notebooks/ch2_model.ipynb): its glued names, tables and figures.

``GLUED`` declares every value the chapter glues (its table ``ch2_model.csv``; see
:mod:`microscope_support.book.glue`);
other pages use them as ``{glue:text}`../notebooks/ch2_model.ipynb::name:format` ``. The
table functions turn the frames of :mod:`microscope_support.thesis.ch2` and
:mod:`microscope_support.thesis.readings` into the numbered book tables that
``ch2_model_tables.yaml`` declares (:func:`microscope_support.book.tables.declared_table`);
the figure functions draw with
:mod:`microscope_support.plotting`.

Labels other pages can refer to: the tables ``tab-table-2-1``, ``tab-table-2-2``,
``tab-reading-parameters``, ``tab-model-variants``, ``tab-headline``, ``tab-listing``,
``tab-table-4-12`` (Table 4.12's one home), ``tab-ev-spring-frames``, ``tab-ev-damping-unit``,
``tab-ev-axis3``, ``tab-ev-support-inertia``, ``tab-ev-support-length``, ``tab-ev-mic-position``,
``tab-ev-velocity``; the figures ``fig-release-responses``, ``fig-modes-config1``,
``fig-modes-animation`` (the stand's drawing is the introduction's ``fig-stand``; the glued
``fig_stand_configurations`` and ``fig_modes_config4`` are not shown: the same drawing and
the animation's modes).
"""

from __future__ import annotations

import math
from functools import partial

from microscope_support.book.glance import (
    Quantity,
    Row,
    declarations as glance_declarations,
    largest_difference,
    single_row,
)
from microscope_support.book.glue import NOT_DEFINED, Declared, read_declarations
from microscope_support.book.tables import Column, declared_table, defined, format_value
from microscope_support.thesis.headline import ThesisValue

# What other modules use (the glue declarations, the rows of "Results at a glance"); the
# notebook calls the rest by name: book internals, not API.
__all__ = ["GLUED", "GLANCE"]

# ---------------------------------------------------------------------------- glue
#: The format of the model's value of each quantity of :func:`headline_table`.
_HEADLINE_FORMATS = {"f1": ".3f", "zeta1": ".2f", "ts": ".2f", "static": ".3f", "s": ".2f"}


GLUED: tuple[Declared, ...] = read_declarations("ch2_model")  # book/chapters/ch2_model.csv


def crosscheck_values(headline: dict) -> dict:
    """The glued numbers of the cross-check section from
    :func:`microscope_support.crosscheck.compare.headline_differences`."""
    keys = ("cases", "random_designs", "matrices", "eigenvalues", "static", "static_nonlinear")
    return {f"crosscheck_{key}": headline[key] for key in keys} | {"crosscheck_response": headline["response_all"]}


# ---------------------------------------------------------------------------- formatting
def _sci(value) -> str:
    """A number as Table 2.2 prints it: three significant digits and a power of ten from 10^4
    (:func:`~microscope_support.book.tables.format_value` writes ×10ⁿ), four below."""
    value = float(value)
    return format_value(value, ".3g" if abs(value) >= 1e4 else ".4g")


def _chosen(value) -> str:
    return "chosen" if bool(value) else ""


# ---------------------------------------------------------------------------- tables


def headline_table(frame):
    """Section 2.2 and Table 4.12 for configurations 1 and 4 (frame: :func:`thesis.ch2.headline`)."""
    rows = frame.copy()
    rows["quantity_text"] = [f"{q} ({u})" for q, u in zip(rows["quantity"], rows["unit"])]
    rows["thesis_text"] = [format_value(float(v), f".{d}f") for v, d in zip(rows["thesis"], rows["decimals"])]
    rows["model_text"] = [
        format_value(float(v), _HEADLINE_FORMATS[k.rsplit("_", 1)[0]]) if math.isfinite(v) else NOT_DEFINED
        for v, k in zip(rows["model"], rows["key"])
    ]
    rows["difference_text"] = [
        (format_value(float(v), "+.1f" if u == "%" else "+.2f") + f" {u}") if math.isfinite(v) else NOT_DEFINED
        for v, u in zip(rows["difference"], rows["difference_unit"])
    ]
    return table("tab-headline", rows)


def listing_table(frame, readings=("literal", "updated")):
    """The twelve modes of configuration 1 (frame: :func:`thesis.ch2.mode_listing`).

    An Adams mode the model has no underdamped counterpart for shows "not defined"; a model
    mode no Adams mode pairs with (an overdamped mode of a what-if design) is a row of its
    own, "model only", its damping ratio marked overdamped.
    """
    rows = frame.copy()
    adams = rows["mode"].notna()
    rows["mode_text"] = [str(int(m)) if a else "model only" for m, a in zip(rows["mode"], adams)]
    columns = []
    for r in readings:
        kind = rows[f"{r}_kind"]
        missing = NOT_DEFINED
        for key, spec in (
            ("frequency_hz", ".2f"),
            ("difference_pct", "+.1f"),
            ("damping_pct", ".1f"),
            ("damping_difference_pp", "+.1f"),
        ):
            rows[f"{r}_{key}_text"] = [
                (missing if k == "no counterpart" else "")
                if not math.isfinite(v)
                else format_value(float(v), ".3g" if k == "overdamped" else spec)
                + (" (overdamped)" if key == "damping_pct" and k == "overdamped" else "")
                for v, k in zip(rows[f"{r}_{key}"].astype(float), kind)
            ]
        columns += [
            Column(f"{r}_frequency_hz_text", f"{r.capitalize()}: f (Hz)"),
            Column(f"{r}_difference_pct_text", "Δf (%)"),
            Column(f"{r}_damping_pct_text", "ζ (%)"),
            Column(f"{r}_damping_difference_pp_text", "Δζ (pp)"),
        ]
    align = ["left"] + ["right"] * (len(columns) + 2)  # the mode, then numbers
    return table("tab-listing", rows, extra_columns=columns, align=align)


def table_4_12_table(frame, reading: str, other_reading: str):
    """Table 4.12 beside the model (frame: :func:`thesis.ch2.table_4_12`)."""
    rows = frame.copy()
    rows["axes_text"] = [
        f"{format_value(a, '.0f')},\u00a0{format_value(b, '+.0f')}"
        for a, b in zip(rows["axis1_2_deg"], rows["axis3_deg"])
    ]
    columns = []
    if "other_frequency_hz" in rows.columns:
        columns = [
            Column("other_frequency_hz", f"{other_reading.capitalize()} f1 (Hz)", defined(".3f")),
            Column("other_damping_pct", f"{other_reading.capitalize()} ζ1 (%)", defined(".2f")),
        ]
    align = ["right", "left"] + ["right"] * (6 + len(columns))  # the axes in words, else numbers
    fields = {"reading": reading, "other_reading": other_reading}
    return table("tab-table-4-12", rows, extra_columns=columns, align=align, **fields)


_FRAMES = {
    "base": "ground",
    "support_yaw": "turned by axis 1",
    "support": "the inclined Support",
    "arm_yaw": "Arm, axes 1 and 2",
    "arm": "Arm, tilted by axis 3",
    "yoke": "Yoke",
}
_METRICS = [
    Column("table_4_12_max_frequency_error_pct", "Table 4.12: largest \\|Δf1\\| (%)", defined(".2f")),
    Column("table_4_12_max_damping_error_pp", "Table 4.12: largest \\|Δζ1\\| (pp)", defined(".2f")),
    Column("listing_rms_frequency_error_pct", "Listing: RMS \\|Δf\\| (%)", defined(".2f")),
    Column("listing_modes_10_12_max_error_pct", "Modes 10–12: largest \\|Δf\\| (%)", defined(".2f")),
]
#: The chapter's named column formats (book/chapters/ch2_model_tables.yaml).
_FORMATS = {
    "sci": _sci,
    "chosen": _chosen,
    "frame_words": lambda v: _FRAMES.get(v, v),
    "velocity_words": lambda v: {"force_direction": "along the force", "magnitude": "speed"}.get(v, v),
}
#: A table of the chapter as book/chapters/ch2_model_tables.yaml declares it (the notebook shows a
#: frame that needs no words added with it directly).
table = partial(declared_table, "ch2_model", formats=_FORMATS)


def evidence_tables(evidence: dict) -> dict:
    """The evidence tables of the model's variants (``evidence``:
    :func:`thesis.readings.variant_evidence`), by label."""
    frames = {
        "tab-ev-spring-frames": evidence["spring_frames"],
        "tab-ev-damping-unit": evidence["damping_unit"],
        "tab-ev-axis3": evidence["axis3"],
        "tab-ev-support-inertia": evidence["support_inertia"],
        "tab-ev-support-length": evidence["support_length"],
        "tab-ev-mic-position": evidence["microscope_position"],
        "tab-ev-velocity": evidence["velocity"],
    }
    metrics = ("tab-ev-spring-frames", "tab-ev-support-inertia")  # they end with the four measures
    return {
        name: table(name, frame, extra_columns=_METRICS if name in metrics else ()) for name, frame in frames.items()
    }


# ---------------------------------------------------------------------------- figures
def stand_figure(design, configurations=None):
    """The stand drawn from the model's kinematics (thesis Figures 2.1-2.3 and 4.13): the
    first configuration large, bodies named, joints O-D labelled with their spring axes and
    the load; below, each configuration of Table 2.1
    (:func:`microscope_support.plotting.plot_stand_overview`)."""
    from microscope_support import plotting
    from microscope_support.dynamics.evaluation import evaluate
    from microscope_support.model.matrices import check_configurations

    plotting.reading_size()
    return plotting.plot_stand_overview({c: evaluate(design, c) for c in check_configurations(configurations)})


def release_figure(design, configurations):
    """The microscope's displacement in z under eq. 2.1.1 (thesis Figures 2.4 and 2.5), one
    panel per configuration, with the thesis's static displacement where it gives one."""
    import matplotlib.pyplot as plt

    from microscope_support import plotting
    from microscope_support.dynamics.evaluation import evaluate
    from microscope_support.model.matrices import check_configurations
    from microscope_support.thesis.ch2 import thesis_static_deflections_mm

    plotting.reading_size()
    configurations = check_configurations(configurations)
    thesis = thesis_static_deflections_mm()
    fig, axes = plt.subplots(
        len(configurations),
        1,
        figsize=(7.2, 1.0 + 2.1 * len(configurations)),
        sharex=True,
        squeeze=False,
        layout="constrained",
    )
    for ax, c in zip(axes[:, 0], configurations):
        plotting.plot_release_response(ax, evaluate(design, c), "z", label="model", color="C0")
        if c in thesis:
            ax.axhline(thesis[c], color="C3", ls="--", lw=1, label=f"thesis: static {thesis[c]:.2f} mm")
        ax.set_title(f"Configuration {c}", fontsize=10, loc="left")
        ax.legend(loc="upper right", fontsize=9)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=9)
    for ax in axes[:-1, 0]:
        ax.set_xlabel("")
    return fig


def modes_figure(result, count: int | None = None, columns: int = 3):
    """The first ``count`` modes of a result (all if None), three panels a row."""
    from microscope_support import plotting

    n = len(result.frequencies_hz) if count is None else min(int(count), len(result.frequencies_hz))
    return plotting.mode_shape_grid(result, range(1, n + 1), columns=2 if n in (2, 4) else columns)


def modes_animation(result, count: int = 4, frames: int = 12):
    """An animation of the first ``count`` modes of a result (HTML player; a still in the PDF)."""
    from microscope_support import plotting

    n = min(int(count), len(result.frequencies_hz))
    return plotting.animate_modes(result, range(1, n + 1), frames=frames)


def remark(text: str):
    """A paragraph of the chapter's prose that depends on the design (e.g.
    :func:`thesis.ch2.listing_remark`), as a displayable markdown output."""
    from IPython.display import Markdown

    return Markdown(text)


def design_warning(design):
    """A MyST warning box naming what makes ``design`` hard for the linear model (beyond
    its linear range, ...), or None for a design the checks find nothing in."""
    from IPython.display import Markdown

    from microscope_support.validity import design_problems, design_warnings

    problems, caveats = design_problems(design), design_warnings(design)
    if not problems and not caveats:
        return None
    text = ""
    if problems:
        items = "\n".join(f"- {p}" for p in problems)
        text += (
            "This build's design is outside what the linear model is made for; its numbers are "
            f"shown, but read them with care:\n\n{items}\n"
        )
    if caveats:
        items = "\n".join(f"- {p}" for p in caveats)
        text += f"{chr(10) if problems else ''}The model answers for this design with caveats:\n\n{items}\n"
    return Markdown(f"```{{warning}}\n{text}```\n")


# ---------------------------------------------------------------------------- results at a glance
_T412 = "table_4_12_initial_performance"


def _t412(configuration: int, column: str) -> ThesisValue:
    return ThesisValue(_T412, column, ("configuration", configuration), "Table 4.12")


def _t412_row(c: int) -> Row:
    return Row(
        f"t412-config{c}",
        (
            Quantity((f"f1_config{c}_model",), (_t412(c, "first_frequency_hz"),), ".2f", "relative", 2.5, "+.1f"),
            Quantity((f"zeta1_config{c}_model",), (_t412(c, "damping_ratio_pct"),), ".1f", "absolute", 0.5, "+.1f"),
        ),
    )


def _scalar_row(key: str, name: str, thesis: str, tolerance: float) -> Row:
    return single_row(key, name, thesis, ".2f", "relative", tolerance, "+.1f")


_LISTING = ThesisValue("section_2_2_mode_listing_config1", source="section 2.2")

#: The chapter's rows of "Results at a glance" (book/results.md; :mod:`microscope_support.book.glance`).
GLANCE: tuple[Row, ...] = (
    _t412_row(1),
    _t412_row(4),
    Row(
        "t412-all",
        (
            largest_difference("t412_max_freq_pct", _T412, "first_frequency_hz", "Hz", ".2f", "relative", 2.5, ".1f"),
            largest_difference("t412_max_damp_pp", _T412, "damping_ratio_pct", "%", ".1f", "absolute", 0.5, ".2f"),
        ),
    ),
    _scalar_row("mean-settling", "mean_ts_model", "model_settling_time_s", 5.0),
    single_row("listing-literal", "listing_within_1pct_literal", (_LISTING,), "d", "absolute", 0.0, "+d"),
    single_row("listing-updated", "listing_within_1pct_updated", (_LISTING,), "d", "absolute", 0.0, "+d"),
    _scalar_row("static-config1", "static_config1_model", "static_deflection_config1_mm", 8.0),
    _scalar_row("static-config4", "static_config4_model", "static_deflection_config4_mm", 8.0),
    _scalar_row("s-config1", "s_config1_model", "objective_s_config1_mm", 8.0),
    _scalar_row("s-config4", "s_config4_model", "objective_s_config4_mm", 8.0),
)
GLUED += glance_declarations(GLANCE)
