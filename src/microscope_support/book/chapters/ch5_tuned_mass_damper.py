"""Chapter 5 of the book (notebooks/ch5_tuned_mass_damper.ipynb): its glue declarations and
the book-layer helpers only that chapter uses (its tables, figures and sentences).

The numbers come from the library (:mod:`microscope_support.damper`,
:mod:`microscope_support.dynamics.settling`) and the thesis layer
(:mod:`microscope_support.thesis.ch5`); here they are put in words, tables (their captions and
columns declared in ``ch5_tuned_mass_damper_tables.yaml``) and figures.
Where a question of the chapter has no answer for a design (no participating mode, a mode
that does not decay) the helpers say so in words and the glued value
is "not defined" (:data:`microscope_support.book.glue.NOT_DEFINED`).
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np
import pandas as pd

from microscope_support.book.glance import Quantity, Row, largest_difference, single_row
from microscope_support.book.glance import declarations as glance_declarations
from microscope_support.book.glue import NOT_DEFINED, Declared, read_declarations
from microscope_support.book.tables import Column, declared_table, defined, finite, format_value, words_list
from microscope_support.plotting import plot_release_response, reading_size
from microscope_support.thesis.headline import ThesisValue, thesis_value

# What other modules use (the glue declarations, the rows of "Results at a glance"); the
# notebook calls the rest by name: book internals, not API.
__all__ = ["GLUED", "GLANCE"]


GLUED: tuple[Declared, ...] = read_declarations("ch5_tuned_mass_damper")  # book/chapters/ch5_tuned_mass_damper.csv
#: A table of the chapter as book/chapters/ch5_tuned_mass_damper_tables.yaml declares it (the notebook shows a
#: frame that needs no words added with it directly).
table = partial(declared_table, "ch5_tuned_mass_damper")

#: How the chapter names its dampers (keys of the performance tables) in tables and prose.
DAMPER_LABELS = {"none": "no damper", "practical": "practical (Table 5.3)"}

#: Short headers of the settling-time definitions (dynamics.settling.DEFINITIONS).
DEFINITION_HEADERS = {
    "first_mode": "First mode (s)",
    "least_damped_participating": "Least damped (s)",
    "slowest_participating": "Slowest (s)",
    "envelope": "Envelope (s)",
    "measured": "Measured (s)",
}


# ------------------------------------------------------------------------ formatting
def damper_label(name: str) -> str:
    """A damper's name in a table ("optimal mu=0.05" -> "optimal, μ = 0.05")."""
    if name in DAMPER_LABELS:
        return DAMPER_LABELS[name]
    for kind in ("optimal", "robust"):
        if name.startswith(f"{kind} mu="):
            return f"{kind}, μ = {mass_ratio_text(float(name[len(kind) + 4 :]))}"
    return name


def mass_ratio_text(mu: float) -> str:
    """A mass ratio as the thesis writes it (0.10, 0.05, 0.01, 0.005)."""
    return f"{mu:.2f}" if round(mu, 2) == mu else f"{mu:g}"


#: matplotlib's pyplot at the reading size (100 dpi, 9 pt: shown unscaled in the text column).
_pyplot = reading_size


# ------------------------------------------------------------------ equivalent SDOF
def sdof_values(
    t51: pd.DataFrame, sdof_numbers, sdof_model, rayleigh: pd.DataFrame, f1_config4_hz: float, omega1_rad_s: float
) -> dict:
    """Glued values of the SDOF section from :func:`thesis.ch5.table_5_1` and the SDOFs."""
    t = t51.set_index("key")
    return {
        "m1_from_numbers": sdof_numbers.mass_kg,
        "k1_from_numbers": sdof_numbers.stiffness_n_per_m,
        "m1_model": sdof_model.mass_kg,
        "m1_model_diff": t.loc["m1", "model_diff_pct"],
        "k1_model": sdof_model.stiffness_n_per_m,
        "f1_sdof_model": sdof_model.natural_frequency_hz,
        "f1_sdof_model_diff": t.loc["omega1", "model_diff_pct"],
        "zeta1_model": sdof_model.damping_ratio,
        "m1_modal": t.loc["m1", "modal"],
        "f1_config4_model": f1_config4_hz,
        "mic_deflection_model": float(rayleigh.set_index("body").loc["Microscope", "deflection_mm"]),
        "omega1_thesis_rad_s": omega1_rad_s,
    }


#: Display precision of Table 5.1's rows: (thesis, computed).
_T51_FORMATS = {"m1": (".1f", ".2f"), "k1": (".0f", ".0f"), "omega1": (".2f", ".3f"), "zeta1": (".3f", ".4f")}


def sdof_table(t51: pd.DataFrame):
    """Table 5.1 beside eq. 5.1.6-5.1.8 from the thesis's numbers, the model and its first mode."""
    rows = []
    for _, r in t51.iterrows():
        printed, computed = _T51_FORMATS[r["key"]]
        rows.append(
            {
                "quantity": f"{r['quantity']} ({r['unit']})" if r["unit"] != "–" else r["quantity"],
                "thesis": format_value(r["thesis"], printed),
                "numbers": format_value(r["from_numbers"], computed),
                "model": format_value(r["model"], computed),
                "diff": format_value(r["model_diff_pct"], "+.1f"),
                "modal": format_value(r["modal"], computed),
            }
        )
    return table("tab-sdof", pd.DataFrame(rows))


# ------------------------------------------------------------------------ Table 5.2
#: Display precision of Table 5.2's rows: (thesis, computed).
_T52_FORMATS = {
    "q_opt": (".3f", ".4f"),
    "m2": (".3g", ".4g"),
    "k2": (".0f", ".0f"),
    "f2": (".2f", ".3f"),
    "zeta2_opt": (".3f", ".4f"),
    "zeta2_printed": (".3f", ".4f"),
    "zeta2_den_hartog": (".3f", ".4f"),
}


def table_5_2_values(t52: pd.DataFrame) -> dict:
    """Glued values of the Table 5.2 section (mu = 0.10)."""
    t = t52[np.isclose(t52["mu"], 0.10)].set_index("key")
    cells = {
        "zeta2_opt_mu01": ("zeta2_opt", "from_numbers"),
        "zeta2_printed_mu01": ("zeta2_printed", "from_numbers"),
        "k2_mu01": ("k2", "from_numbers"),
        "f2_model_mu01": ("f2", "model"),
    }
    return {name: None if t.empty else t.loc[key, column] for name, (key, column) in cells.items()}


def table_5_2_table(t52: pd.DataFrame):
    """Table 5.2 beside Abubakar and Farid's tuning on the thesis's and the model's SDOF."""
    rows = []
    for _, r in t52.iterrows():
        printed, computed = _T52_FORMATS[r["key"]]
        rows.append(
            {
                "mu": mass_ratio_text(r["mu"]),
                "quantity": r["quantity"],
                "thesis": format_value(r["thesis"], printed),
                "numbers": format_value(r["from_numbers"], computed),
                "diff": format_value(r["from_numbers_diff_pct"], "+.2f"),
                "model": format_value(r["model"], computed),
            }
        )
    return table("tab-table-5-2", pd.DataFrame(rows))


# ------------------------------------------------- section 5.2: range, line diagram
def module_range_values(module: pd.DataFrame) -> dict:
    """Glued values of the frequency range (from :func:`thesis.ch5.module_frequency_table`)."""
    stacked = module.drop(columns="thesis").stack()
    high, low = stacked.idxmax(), stacked.idxmin()
    return {
        "f_high_model": stacked.max(),
        "f_low_model": stacked.min(),
        "f_high_case": f"configuration {high[0]} with {high[1]:g} kg",
        "f_low_case": f"configuration {low[0]} with {low[1]:g} kg",
    }


def module_range_table(module: pd.DataFrame):
    """First natural frequency per configuration and microscope mass."""
    frame = module.reset_index()
    frame.columns = [str(c) for c in frame.columns]
    masses = [Column(str(m), f"Model, {m:g} kg (Hz)", ".2f") for m in module.columns if m != "thesis"]
    return table("tab-module-range", frame, extra_columns=masses)


def six_percent_values(check: pd.DataFrame, damper, frequency_range_hz, green: dict) -> dict:
    """Glued values of the check of section 5.2's 6 % claim (:func:`thesis.ch5.six_percent_check`)."""
    low, high = frequency_range_hz
    c0 = check[check["zeta1"] == 0.0].set_index("definition")
    return {
        "q_low": damper.frequency_hz / high,
        "q_high": damper.frequency_hz / low,
        "added_min_eig_pct": 100 * c0.loc["eigenvalue", "min_added_damping"],
        "added_min_amp_pct": 100 * c0.loc["amplification", "min_added_damping"],
        "covered_low_eig_hz": c0.loc["eigenvalue", "f1_covered_low_hz"],
        "covered_low_amp_hz": c0.loc["amplification", "f1_covered_low_hz"],
        "six_percent_claim_holds": bool(check["holds"].any()),
        "added_green_eig_pct": green["eigenvalue"],
        "added_green_amp_pct": green["amplification"],
    }


def six_percent_table(check: pd.DataFrame, claim: float):
    """The claim of section 5.2 checked, by definition and structural damping."""
    frame = check.assign(
        zeta1_text=[f"{z:.4g}" for z in check["zeta1"]],
        min_pct=100 * check["min_added_damping"],
        verdict=["holds" if h else "does not hold" for h in check["holds"]],
    )
    return table("tab-six-percent", frame, claim_pct=100 * claim)


def line_diagram_figure(
    diagram: pd.DataFrame, damper, frequency_range_hz, green_q: float, mu: float, claim: float, zeta1_values
):
    """The line diagram of Appendix A / Figure 5.2 recomputed (2 x 2 panels)."""
    from microscope_support.damper import two_mass as tmd

    plt = _pyplot()
    low, high = frequency_range_hz
    fig, axes = plt.subplots(2, 2, figsize=(7.6, 6.2), sharex=True, sharey=True)
    for row, definition in enumerate(tmd.ADDED_DAMPING_DEFINITIONS):
        for col, zeta1 in enumerate(zeta1_values):
            ax = axes[row, col]
            part = diagram[(diagram["definition"] == definition) & (diagram["zeta1"] == zeta1)]
            for zeta2, line in part.groupby("zeta2"):
                ax.plot(
                    line["q"],
                    100 * line["added_damping"],
                    lw=2.2 if zeta2 == damper.damping_ratio else 1.0,
                    label=f"ζ2 = {zeta2:.2f}",
                )
            q_range = np.linspace(damper.frequency_hz / high, damper.frequency_hz / low, 50)
            on_line = 100 * tmd.added_damping(q_range, damper.damping_ratio, mu, zeta1, definition)
            ax.plot(q_range, on_line, color="red", lw=3, alpha=0.6)
            ax.plot(q_range[[0, -1]], on_line[[0, -1]], "o", color="red")
            ax.plot(
                [green_q],
                [100 * tmd.added_damping(green_q, damper.damping_ratio, mu, zeta1, definition)],
                "o",
                color="green",
            )
            ax.axhline(100 * claim, color="grey", ls="--", lw=0.8)
            ax.set_title(f"{definition}, ζ1 = {zeta1:g}", fontsize=11)
            ax.set_ylim(0, 18)
            ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("frequency ratio q = f2 / f1")
    for ax in axes[:, 0]:
        ax.set_ylabel("added damping [%]")
    axes[0, 1].legend(loc="upper right")
    fig.tight_layout()
    return fig


# ------------------------------------------------------- Table 5.4 and the directions


def optimal_six_table(t_optimal: pd.DataFrame, mu: float = 0.10):
    """The "optimal" damper of Table 5.2 in the configurations, beside Table 5.4's practical damper."""
    return table("tab-optimal-six", t_optimal, mu_text=mass_ratio_text(mu))


def directions_frame(tables: dict) -> pd.DataFrame:
    """One frame of the performance tables of the practical damper by direction option."""
    return pd.concat([t.assign(directions=name) for name, t in tables.items()], ignore_index=True)


def directions_values(frame: pd.DataFrame) -> dict:
    """The largest difference of the measured settling time between the direction options."""
    wide = frame.pivot(index="configuration", columns="directions", values="settling_measured_s")
    return {"directions_max_measured_diff_s": float((wide.max(axis=1) - wide.min(axis=1)).max(skipna=False))}


# --------------------------------------------------------- responses, Figs 5.4 and 5.5
#: Line style, colour and label of the dampers of Figures 5.4 and 5.5 (and of their receptances).
_DAMPER_STYLES = {
    "none": ("-", "red", "without TMD"),
    "optimal": (":", "blue", '"optimal" TMD'),
    "practical": ("--", "green", '"practical" TMD'),
}


def _responses(ax, results: dict, configuration: int, which):
    for name in ("none", *which):
        style, color, label = _DAMPER_STYLES[name]
        width = 2 if name == "optimal" else 1.2
        plot_release_response(ax, results[(name, configuration)], "z", label, ls=style, color=color, lw=width)
    ax.set_xlim(3.5, 12)
    ax.set_ylabel("microscope z [mm]")
    ax.set_title(f"configuration {configuration}", fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend()


def response_figures(results: dict, configurations=(4, 1)):
    """Figures 5.4 and 5.5 from ``{(damper name, configuration): DamperResult}`` with the names
    "none", "optimal" and "practical" in the two configurations of Figure 5.5 (4 and 1;
    Figure 5.4 is the first)."""
    plt = _pyplot()
    first, second = configurations
    fig4, ax = plt.subplots(figsize=(7.6, 3.2))
    _responses(ax, results, first, ("optimal",))
    fig4.tight_layout()
    fig5, axes = plt.subplots(2, 1, figsize=(7.6, 6), sharex=True)
    _responses(axes[0], results, first, ("optimal", "practical"))
    _responses(axes[1], results, second, ("optimal", "practical"))
    fig5.tight_layout()
    return fig4, fig5


def responses_note(results: dict, configurations=(4, 1)) -> str:
    """Which of the optimal and practical dampers settles sooner (measured) in each of
    ``configurations``, in words."""
    parts = []
    for c in configurations:
        t_opt = results[("optimal", c)].settling_time("measured")
        t_pra = results[("practical", c)].settling_time("measured")
        if not (finite(t_opt) and finite(t_pra)):
            parts.append(
                f"in configuration {c} the measured settling time is not defined for one of them "
                "(a mode of its response does not decay)"
            )
        elif t_opt != t_pra:
            sooner, first, later = ("optimal", t_opt, t_pra) if t_opt < t_pra else ("practical", t_pra, t_opt)
            parts.append(
                f"in configuration {c} the {sooner} damper settles sooner ({first:.2f} s against {later:.2f} s, measured)"
            )
        else:
            parts.append(f"in configuration {c} both settle after {t_opt:.2f} s (measured)")
    return "; ".join(parts)


# ---------------------------------------------------------------- settling times
def _at(frame: pd.DataFrame, name: str, column: str) -> float | None:
    """``frame.loc[name, column]`` as a float; None where ``frame`` has no row ``name`` (a damper
    this build did not design)."""
    return float(frame.loc[name, column]) if name in frame.index else None


def mean_settling_values(means: pd.DataFrame) -> dict:
    """Glued means from :func:`thesis.ch5.mean_settling_table` (None where a damper is absent)."""
    at = partial(_at, means.set_index("damper"))
    return {
        "mean_first_practical": at("practical", "first_mode"),
        "mean_first_none": at("none", "first_mode"),
        "thesis_reduction_first_practical": thesis_value(ThesisValue.scalar("tmd_practical_settling_time_change_pct")),
        "reduction_first_practical": at("practical", "reduction_first_mode_pct"),
        "mean_measured_none": at("none", "measured"),
        "mean_measured_practical": at("practical", "measured"),
        "reduction_measured_practical": at("practical", "reduction_measured_pct"),
        "mean_envelope_practical": at("practical", "envelope"),
        "mean_first_opt005": at("optimal mu=0.05", "first_mode"),
        "mean_first_opt001": at("optimal mu=0.01", "first_mode"),
        "mean_first_opt010": at("optimal mu=0.1", "first_mode"),
    }


def mean_settling_table(means: pd.DataFrame, definitions):
    """Mean settling times, one column per damper and one row per definition (transposed so
    that it fits the column)."""
    rows = [("Thesis, eq. 1.4.1, first mode (s)", "thesis", ".2f")]
    rows += [(f"{DEFINITION_HEADERS[d][:-4]} (s)", d, ".2f") for d in definitions]
    rows += [
        ("Change, first mode (%)", "reduction_first_mode_pct", "+.1f"),
        ("Change, measured (%)", "reduction_measured_pct", "+.1f"),
    ]
    names = list(means["damper"])
    m = means.set_index("damper")
    body = [
        {
            "what": label,
            **{
                n: (format_value(m.loc[n, key], spec) if key == "thesis" else defined(spec)(m.loc[n, key]))
                for n in names
            },
        }
        for label, key, spec in rows
    ]
    dampers = [Column(n, damper_label(n)) for n in names]
    return table("tab-mean-settling", pd.DataFrame(body), extra_columns=dampers)


def settling_values(tables: dict) -> dict:
    """How the definitions compare over every configuration and damper: the largest envelope
    minus measured time, measured minus envelope (at least 0) and underestimate of the
    measured time by eq. 1.4.1 on the first mode [%] (None where not defined)."""
    frame = pd.concat(list(tables.values()), ignore_index=True)
    env, meas, first = (frame[f"settling_{d}_s"] for d in ("envelope", "measured", "first_mode"))
    ok = np.isfinite(env) & np.isfinite(meas)
    names = ("envelope_minus_measured_max_s", "measured_minus_envelope_max_s", "first_mode_under_measured_pct")
    if not ok.all() or not ok.any():
        return dict.fromkeys(names)
    return {
        "envelope_minus_measured_max_s": float((env - meas).max()),
        "measured_minus_envelope_max_s": float(max(0.0, (meas - env).max())),
        "first_mode_under_measured_pct": float((100 * (1 - first / meas)).max()),
    }


def release_modes_table(release: pd.DataFrame, configuration: int, rows: int = 10):
    """The lowest modes of the release response."""
    frame = release.head(rows).assign(
        reaches=["reaches it" if p else "below" for p in release.head(rows)["participating"]],
        kind=["oscillates" if u else "overdamped" for u in release.head(rows)["underdamped"]],
    )
    return table("tab-release-modes", frame, configuration=configuration)


def release_note(release: pd.DataFrame) -> str:
    """Which mode of the release response sets the settling time, in words."""
    from microscope_support.dynamics import settling

    first, slowest = settling.first_underdamped_mode(release), settling.participating_mode(release)
    if slowest is None:
        return "no oscillating mode reaches the 2 % band, so the definitions that pick such a mode are not defined here"
    s = release.loc[slowest]
    if first is not None and first == slowest and settling.first_mode_is_slowest(release):
        return (
            f"here the first mode ({s['frequency_hz']:.2f} Hz) is also the slowest-decaying mode that "
            f"reaches the band, so it sets the settling time"
        )
    text = (
        f"here the mode at {s['frequency_hz']:.2f} Hz (damping ratio {s['damping_ratio']:.3f}, amplitude "
        f"{s['relative_amplitude']:.2f} of the release amplitude) decays most slowly of the oscillating "
        f"modes that reach the band"
    )
    if first is not None:
        f = release.loc[first]
        reach = "reaches" if f["participating"] else "does not reach"
        text += (
            f", not the first mode ({f['frequency_hz']:.2f} Hz, damping ratio {f['damping_ratio']:.3f}, "
            f"which {reach} the band)"
        )
    return text


def first_mode_note(table_: pd.DataFrame, damper_name: str = "the practical damper") -> str:
    """Where the first mode is not the slowest participating mode, in words (a
    :func:`stand_damper.performance_table`)."""
    other = [int(c) for c, ok in zip(table_["configuration"], table_["first_mode_is_slowest"]) if not ok]
    if not other:
        return f"with {damper_name} the first mode is the slowest-decaying mode in every configuration"
    which = "configuration" if len(other) == 1 else "configurations"
    return (
        f"with {damper_name} the first mode is not the slowest-decaying mode that reaches the band in "
        f"{which} {words_list(other)}"
    )


def defined_note(tables: dict, definitions) -> str:
    """Where a settling-time definition has no answer (no participating oscillating mode, or
    a mode that does not decay), in words, damper by damper."""
    parts = []
    for name, t in tables.items():
        every = len(t)
        found = []
        for d in definitions:
            values = t[f"settling_{d}_s"].to_numpy(dtype=float)
            bad = [int(c) for c, v in zip(t["configuration"], values) if not math.isfinite(v)]
            if bad:
                where = (
                    "every configuration"
                    if len(bad) == every
                    else f"configuration{'s' if len(bad) > 1 else ''} {words_list(bad)}"
                )
                found.append(f"{DEFINITION_HEADERS[d][:-4].lower()} ({where})")
        if found:
            parts.append(f"{damper_label(name)}: {words_list(found)}")
    if not parts:
        return "Every definition has an answer in every configuration here."
    return (
        "Some definitions have no answer for this design (no oscillating mode reaches the band, or a "
        "mode of the response does not decay) and are not defined: " + "; ".join(parts) + "."
    )


def definitions_table(practical: pd.DataFrame, definitions):
    """The practical damper in each configuration: first mode and every settling time."""
    times = [Column(f"settling_{d}_s", DEFINITION_HEADERS[d], defined(".2f")) for d in definitions]
    return table("tab-definitions", practical, extra_columns=times)


def envelope_figure(result, band: float):
    """Release response of ``result``, its analytic envelope, the band and settling times."""
    plt = _pyplot()
    t = np.linspace(0, 4, 2001)
    modes = result.release_modes
    x = modes.displacement(t) / modes.initial_displacement_m
    fig, ax = plt.subplots(figsize=(7.6, 3.6))
    ax.semilogy(t, np.abs(x), color="green", lw=1, label="|release response| (ideal step)")
    ax.semilogy(t, modes.envelope(t), color="black", lw=1.2, label="analytic envelope")
    ax.axhline(band, color="grey", lw=1.5, label="2 % band")
    for k, (name, style) in enumerate(
        (("first_mode", ":"), ("envelope", "-"), ("measured", "--"), ("slowest_participating", "-."))
    ):
        ts = result.settling_time(name)
        label = name.replace("_", " ")
        if finite(ts) and ts <= t[-1]:
            ax.axvline(ts, ls=style, color="C3", lw=1)
            ax.text(ts + 0.02, 0.5 / 3**k, f"{label}: {ts:.2f} s", fontsize=9)
        else:
            ax.text(
                0.98,
                0.5 / 3**k,
                f"{label}: {seconds_text(ts)}",
                fontsize=9,
                ha="right",
                transform=ax.get_yaxis_transform(),
            )
    ax.set_ylim(1e-3, 2)
    ax.set_xlabel("time after release [s]")
    ax.set_ylabel("|displacement| / release amplitude")
    ax.legend(loc="lower left")
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


def seconds_text(value) -> str:
    """A settling time in words: "1.23 s", or "not defined"."""
    return f"{value:.2f} s" if finite(value) else NOT_DEFINED


# --------------------------------------------------------------- frequency response
def bode_figure(results: dict, frequencies_hz, configurations=(4, 1)):
    """Receptance |X/F| in two configurations (Figure 5.5's 4 and 1) from ``{(damper name,
    configuration): result}``; returns the figure and the peaks [mm/N] by (configuration, name)."""
    plt = _pyplot()
    from microscope_support.damper.stand_damper import frequency_response_mm_per_n

    fig, axes = plt.subplots(1, 2, figsize=(7.6, 3.6), sharey=True)
    peaks = {}
    for ax, c in zip(axes, configurations):
        for name, (style, color, label) in _DAMPER_STYLES.items():
            h = frequency_response_mm_per_n(results[(name, c)], frequencies_hz)
            peaks[(c, name)] = float(h.max())
            ax.semilogy(frequencies_hz, h, style, color=color, label=label)
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"configuration {c}", fontsize=11)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("|X/F| [mm/N]")
    axes[0].legend()
    fig.tight_layout()
    return fig, peaks


def bode_values(peaks: dict) -> dict:
    return {
        "peak_none_c4": peaks[(4, "none")],
        "peak_practical_c4": peaks[(4, "practical")],
        "peak_ratio_c4": peaks[(4, "none")] / peaks[(4, "practical")],
    }


# ------------------------------------------------------------------ the robust damper
def case_values(configurations, microscope_masses_kg, grid_size) -> dict:
    return {
        "case_configurations": ", ".join(map(str, configurations)),
        "case_masses": ", ".join(f"{m:g}" for m in microscope_masses_kg),
        "grid_text": f"{grid_size[0]} x {grid_size[1]}",
    }


def robust_values(comparison: pd.DataFrame, robust: dict) -> dict:
    """Glued values of the robust section (:func:`robust.comparison_table` with the names
    "none", "practical", "optimal" and "robust mu=0.1")."""
    cmp = comparison.set_index("damper")
    r01 = robust.get(0.10)
    has = "robust mu=0.1" in cmp.index
    # a tuning whose worst case never settles (a mode that does not decay) is no answer
    settles = bool(r01) and has and finite(cmp.loc["robust mu=0.1", "worst_envelope_s"])

    at = partial(_at, cmp)
    return {
        "worst_envelope_practical": at("practical", "worst_envelope_s"),
        "worst_measured_practical": at("practical", "worst_measured_s"),
        "worst_envelope_none": at("none", "worst_envelope_s"),
        "worst_envelope_optimal": at("optimal", "worst_envelope_s"),
        "mean_envelope_practical_all": at("practical", "mean_envelope_s"),
        "mean_envelope_optimal_all": at("optimal", "mean_envelope_s"),
        "robust01_m2": r01.damper.mass_kg if settles else None,
        "robust01_f2": r01.damper.frequency_hz if settles else None,
        "robust01_zeta2": r01.damper.damping_ratio if settles else None,
        "worst_envelope_robust01": at("robust mu=0.1", "worst_envelope_s") if has else None,
        "worst_measured_robust01": at("robust mu=0.1", "worst_measured_s") if has else None,
        "robust_note": robust_note(robust),
    }


def damper_hardware_values(hardware: pd.DataFrame) -> dict:
    """The robust damper's (mu = 0.10) hardware numbers, "not defined" where it was not designed."""
    row = (
        hardware.set_index("damper").loc["robust mu=0.1"]
        if "robust mu=0.1" in set(hardware.get("damper", []))
        else None
    )
    keys = ("k2_n_per_m", "c2_n_s_per_m", "stroke_mm", "payload_low_kg", "payload_high_kg", "added_pct_of_range")
    values = {f"robust01_{k}": (float(row[k]) if row is not None else None) for k in keys}
    values["robust01_stroke_configuration"] = int(row["stroke_configuration"]) if row is not None else None
    return values


def damper_hardware_table(hardware: pd.DataFrame):
    """tab-damper-hardware: springs, dampers, stroke and balance of each damper."""
    if hardware.empty:
        return table("tab-damper-hardware", placeholder=(NOT_DEFINED, ""))
    shown = hardware.assign(damper=hardware["damper"].str.replace("robust mu=", "robust, μ = ", regex=False))
    return table("tab-damper-hardware", shown)


def robust_note(robust: dict) -> str:
    """Which robust designs this build optimised, in words (a sentence)."""
    ratios = words_list(mass_ratio_text(mu) for mu in sorted(robust))
    if 0.10 in robust:
        if not finite(robust[0.10].worst_case_s):
            return (
                f"This build optimised robust dampers for the mass ratios {ratios}, but even the best "
                "tuning for μ = 0.10 never settles in its worst case (a mode that does not decay), so "
                "its tuning is not defined."
            )
        return f"This build optimised robust dampers for the mass ratios {ratios}."
    if robust:
        return (
            f"This build optimised robust dampers for the mass ratios {ratios} only, so the values of "
            "the robust damper with μ = 0.10 are not defined."
        )
    return "This build did not optimise a robust damper (run_robust_design is off), so its values are not defined."


_ROBUST_LABELS = {"none": "no damper", "practical": "practical (Table 5.3)", "optimal": "optimal, μ = 0.10 (Table 5.2)"}


def robust_table(comparison: pd.DataFrame):
    """Dampers compared over all cases."""
    frame = comparison.assign(
        label=[_ROBUST_LABELS.get(n, damper_label(n)) for n in comparison["damper"]],
        worst_case=_worst_cases(comparison),
    )
    return table("tab-robust", frame)


def tradeoff_table(tradeoff: pd.DataFrame):
    """The robust designs of the trade-off (no timings: the same inputs give the same table)."""
    frame = tradeoff.assign(mu_text=[mass_ratio_text(m) for m in tradeoff["mu"]], worst_case=_worst_cases(tradeoff))
    return table("tab-tradeoff", frame)


def _worst_cases(frame: pd.DataFrame) -> list[str]:
    """The worst case of each row in words: "configuration, microscope mass"."""
    return [f"{int(c)}, {m:g} kg" for c, m in zip(frame["worst_configuration"], frame["worst_microscope_mass_kg"])]


def tradeoff_figure(tradeoff: pd.DataFrame, comparison: pd.DataFrame, m1_kg: float):
    """Worst-case settling time of the robust damper against its mass ratio."""
    plt = _pyplot()
    cmp = comparison.set_index("damper")
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    if len(tradeoff):
        ax.plot(tradeoff["mu"], tradeoff["worst_case_s"], "o-", label="robust damper (worst case)")
    if finite(cmp.loc["none", "worst_envelope_s"]):
        ax.axhline(cmp.loc["none", "worst_envelope_s"], color="red", ls="--", label="without damper")
    for name, marker, color in (("practical", "s", "green"), ("optimal", "^", "blue")):
        ax.plot(
            [cmp.loc[name, "m2_kg"] / m1_kg],
            [cmp.loc[name, "worst_envelope_s"]],
            marker,
            color=color,
            ms=6,
            alpha=0.8,
            label=_ROBUST_LABELS[name],
        )
    ax.set_xlim(0, None)
    ax.set_xlabel("mass ratio μ = m2 / m1")
    ax.set_ylabel("worst-case settling time [s]")
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def landscape_figure(robust_design, practical, optimal):
    """Worst-case settling time over the initial (f2, zeta2) grid of a robust design."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    if robust_design is not None and robust_design.grid:
        g = robust_design.grid
        values = np.where(np.isfinite(g["worst_case_s"]), np.minimum(g["worst_case_s"], 8), 8)
        cs = ax.contourf(g["f2_hz"], g["zeta2"], values.T, levels=16, cmap="viridis_r")
        fig.colorbar(cs, ax=ax, label="worst-case settling time [s], clipped at 8 s")
        ax.plot(
            robust_design.damper.frequency_hz,
            robust_design.damper.damping_ratio,
            "*",
            color="white",
            ms=14,
            label="robust optimum",
        )
        ax.plot(practical.frequency_hz, practical.damping_ratio, "s", color="red", label="practical (Table 5.3)")
        ax.plot(optimal.frequency_hz, optimal.damping_ratio, "^", color="orange", label="optimal (Table 5.2)")
        ax.legend()
    else:
        ax.text(
            0.5,
            0.5,
            "robust design not run (run_robust_design = False or μ = 0.10 not requested)",
            ha="center",
            transform=ax.transAxes,
        )
    ax.set_xlabel("f2 [Hz]")
    ax.set_ylabel("ζ2")
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------- sensitivity maps
def sensitivity_figure(maps: dict):
    """Worst-case settling time of detuned or degraded dampers (one panel per damper)."""
    plt = _pyplot()
    fig, axes = plt.subplots(
        1, len(maps), figsize=(min(7.6, 3.8 * len(maps)), 3.6), squeeze=False, sharey=True, layout="constrained"
    )
    levels = np.linspace(1.0, 8.0, 15)
    cs = None
    for ax, (name, frame) in zip(axes[0], maps.items()):
        x, y = frame.columns.to_numpy(float), frame.index.to_numpy(float)
        values = np.where(np.isfinite(frame.to_numpy()), frame.to_numpy(), levels[-1])
        cs = ax.contourf(x, y, np.clip(values, levels[0], levels[-1]), levels=levels, cmap="viridis_r")
        if values.min() < 4.0 < values.max() or values.min() < 2.0 < values.max():
            ax.contour(x, y, values, levels=[2.0, 3.0, 4.0], colors="white", linewidths=0.8)
        ax.set_title(name, fontsize=11)
        ax.set_xlabel("shift of f2 [%]")
    axes[0, 0].set_ylabel("fraction of ζ2 left")  # shared: once, not over the left panel's ticks
    fig.colorbar(cs, ax=axes[0].tolist(), label="worst-case settling time [s]")
    return fig


def map_value(frame: pd.DataFrame | None, factor: float, shift: float = 0.0):
    """The map's value nearest to (zeta2 factor, f2 shift [%]); None without a map."""
    if frame is None:
        return None
    f = min(frame.index, key=lambda v: abs(v - factor))
    s = min(frame.columns, key=lambda v: abs(v - shift))
    return float(frame.loc[f, s])


def sensitivity_values(maps: dict) -> dict:
    practical, robust = maps.get("practical (Table 5.3)"), maps.get("robust, μ = 0.10")
    return {
        "practical_half_damping_s": map_value(practical, 0.5),
        "practical_tenth_damping_s": map_value(practical, 0.1),
        "robust_half_damping_s": map_value(robust, 0.5),
        "robust_tenth_damping_s": map_value(robust, 0.1),
    }


# ---------------------------------------------------------------------------- results at a glance
def _t5(table: str, column: str, key: tuple) -> tuple[ThesisValue]:
    return (ThesisValue(table, column, key),)


_T51, _T52, _T54 = "table_5_1_sdof", "table_5_2_optimal_tmd", "table_5_4_tmd_performance"
_ERRATUM = "thesis erratum"

#: The chapter's rows of "Results at a glance" (book/results.md; :mod:`microscope_support.book.glance`).
GLANCE: tuple[Row, ...] = (
    single_row("t51-m1", "m1_model", _t5(_T51, "value", ("quantity", "m1")), ".1f", "relative", 8.0, "+.1f"),
    single_row("t51-f1", "f1_sdof_model", _t5(_T51, "value", ("quantity", "omega1")), ".2f", "relative", 4.0, "+.1f"),
    single_row("t52-zeta2", "zeta2_opt_mu01", _t5(_T52, "zeta2_opt", ("mu", 0.10)), ".3f", "absolute", 0.0005, "+.5f"),
    single_row(
        "t52-k2", "k2_mu01", _t5(_T52, "k2_n_per_m", ("mu", 0.10)), ".0f", "absolute", 0.5, "+.0f", if_differs=_ERRATUM
    ),
    single_row(
        "six-percent",
        "added_min_eig_pct",
        "tmd_bierum_min_added_damping_pct",
        ".1f",
        "absolute",
        0.0,
        "+.1f",
        if_differs=_ERRATUM,
        at_least=True,
        thesis_format=".0f",
    ),
    Row(
        "t54-all",
        (
            largest_difference(
                "t54_max_freq_diff_hz", _T54, "first_frequency_hz", "Hz", ".2f", "absolute", 0.05, ".3f"
            ),
            largest_difference("t54_max_damp_diff_pp", _T54, "damping_ratio_pct", "%", ".1f", "absolute", 1.5, ".2f"),
        ),
    ),
    single_row("t54-mean", "mean_first_practical", "tmd_practical_settling_time_s", ".2f", "relative", 5.0, "+.1f"),
    single_row(
        "t54-change",
        "reduction_first_practical",
        "tmd_practical_settling_time_change_pct",
        ".1f",
        "absolute",
        3.0,
        "+.1f",
    ),
    single_row("mu005-mean", "mean_first_opt005", "tmd_optimal_mu005_settling_time_s", ".2f", "relative", 5.0, "+.1f"),
    single_row("mu001-mean", "mean_first_opt001", "tmd_optimal_mu001_settling_time_s", ".2f", "relative", 5.0, "+.1f"),
    single_row(
        "mu005-change",
        "erratum_mu005_reduction_pct",
        "tmd_optimal_mu005_settling_time_reduction_pct",
        ".1f",
        "absolute",
        0.05,
        "+.1f",
        if_differs=_ERRATUM,
    ),
    Row("robust", (Quantity(("worst_envelope_robust01",), (), ".2f", "absolute"),), beyond=True),
)
GLUED += glance_declarations(GLANCE)
