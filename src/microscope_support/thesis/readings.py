"""Evidence for the model's structural variants: what the thesis leaves implicit.

The thesis describes its Adams model in words and Table 2.2; what a model needs beyond
that (the frame of each joint's springs, the damping unit, the sign of axis 3, the inertia
axes, the Support's length, the load and the objective) has several plausible *variants*.
Each function here evaluates the candidate variants against the thesis's own model results
(Table 4.12, the section 2.2 listing, Table 3.2, the static deflections, S) and returns a
table, so the book shows why a variant was chosen rather than asserting it
(book/model-readings.md; the tables are shown in chapter 2).

The word *reading* is kept for the two parameter sets of ``data/model_readings.csv``
(``literal`` and ``updated``, :func:`~microscope_support.design.load_design`); the last
table, :func:`microscope_position_evidence`, compares those two.
"""

from __future__ import annotations

import math
from itertools import product

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support._docstrings import COMMON_ENTRIES, shared_entries
from microscope_support.model import naming
from microscope_support.design import Design, load_design
from microscope_support.dynamics.evaluation import Result, evaluate
from microscope_support.model.matrices import configuration_angles, stand_matrices
from microscope_support.thesis.model_updating import listing_comparison, pair_modes

__all__ = [
    "evaluate_variant",
    "spring_frame_candidates",
    "axis3_and_yoke_candidates",
    "support_inertia_candidates",
    "damping_unit_candidates",
    "support_length_candidates",
    "microscope_position_evidence",
    "microscope_position_table",
    "velocity_measure_evidence",
    "VARIANTS",
    "variants_summary",
    "variant_evidence",
    "evidence_values",
]

_documented = shared_entries(**COMMON_ENTRIES)


@_documented
def evaluate_variant(design: Design, configuration, variant: dict | None = None, **options) -> Result:
    """:func:`evaluate` of a structural variant of the model (keyword arguments of
    :func:`codegen.generated_functions`, e.g. ``{"spring_frames": ...}``; None: the chosen
    model). ``options`` are those of :func:`evaluate` (``velocity_measure``, ``t_end_s``, ...):
    the simulated window, load and force are :func:`evaluate`'s, with its checks; only the
    matrices are the variant's.

    Parameters
    ----------
    %(design)s
    %(configuration_or_angles)s
    variant : dict, optional
        Keyword arguments of :func:`codegen.generated_functions` (None: the chosen model).
    **options
        Keywords of :func:`evaluate` (``velocity_measure``, ``t_end_s``, ...).
    """
    chosen = evaluate(design, configuration, **options)
    if not variant:
        return chosen
    return Result(
        design,
        configuration,
        stand_matrices(design, configuration, variant),
        chosen.force_n,
        chosen.load,
        chosen.t_end_s,
        chosen.t_step_s,
        chosen.velocity_measure,
    )


def _table_4_12_errors(design: Design, variant=None, configurations=None, angle_map=None):
    thesis = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    rows = {}
    for c in configurations or thesis.index:
        conf = angle_map(c) if angle_map else c
        r = evaluate_variant(design, conf, variant)
        rows[c] = (
            (r.first_frequency_hz / thesis.loc[c, "first_frequency_hz"] - 1) * 100,
            r.first_damping_ratio * 100 - thesis.loc[c, "damping_ratio_pct"],
        )
    df = np.array(list(rows.values()))
    return float(np.max(np.abs(df[:, 0]))), float(np.max(np.abs(df[:, 1])))


def _listing_errors(design: Design, variant=None):
    """RMS frequency difference [%] over the paired modes of the section 2.2 listing and
    the largest of modes 10-12 (NaN where a mode has no underdamped counterpart)."""
    listing = data_files.read_table("section_2_2_mode_listing_config1")
    r = evaluate_variant(design, 1, variant)
    lam = r.eigenvalues[r.eigenvalues.imag > 0] / (2 * np.pi)
    ref = listing["real_hz"].to_numpy() + 1j * listing["imag_hz"].to_numpy()
    paired = pair_modes(lam, ref)
    err = np.full(ref.shape, np.nan)
    err[paired >= 0] = np.abs(np.abs(lam[paired[paired >= 0]]) / np.abs(ref[paired >= 0]) - 1) * 100
    rms = float(np.sqrt(np.nanmean(err**2))) if np.any(paired >= 0) else math.nan
    return rms, float(np.max(err[-3:]))


def _table_4_12_columns(design: Design, variant=None) -> dict:
    """The largest differences of a variant from Table 4.12 (columns of the candidate tables)."""
    ef, ez = _table_4_12_errors(design, variant)
    return {"table_4_12_max_frequency_error_pct": ef, "table_4_12_max_damping_error_pp": ez}


def _table_4_12_and_listing_columns(design: Design, variant=None) -> dict:
    """:func:`_table_4_12_columns` and the differences from the section 2.2 listing."""
    rms, high = _listing_errors(design, variant)
    return {
        **_table_4_12_columns(design, variant),
        "listing_rms_frequency_error_pct": rms,
        "listing_modes_10_12_max_error_pct": high,
    }


@_documented
def spring_frame_candidates(design: Design | None = None) -> pd.DataFrame:
    """Which frame each joint's springs act in: every combination of plausible frames.

    For joint A (Base-Support): the ground frame, the frame turned by axis 1, or the
    inclined Support's frame; for B (Support-Arm): turned by axis 1 only, by axes 1 and 2,
    or also tilted by axis 3 with the Arm; for C (Arm-Yoke): the Yoke's frame, or the Arm's
    (beside the chosen A and B only). Joint O is always the ground frame. The Yoke hangs
    vertically (section 2.1.2).

    Columns: joint_A, joint_B, joint_C, chosen, table_4_12_max_frequency_error_pct,
    table_4_12_max_damping_error_pp, listing_rms_frequency_error_pct,
    listing_modes_10_12_max_error_pct; sorted best first.

    Parameters
    ----------
    %(design_or_initial)s
    """
    design = design or load_design()
    rows = []
    # Joint C matters little; vary it only beside the chosen A and B (10 variants in all,
    # each a derivation of its own: ~15 s on a cold cache).
    candidates = [
        (a, b, "yoke") for a, b in product(("base", "support_yaw", "support"), ("support_yaw", "arm_yaw", "arm"))
    ]
    candidates.append((naming.JOINT_SPRING_FRAMES["A"], naming.JOINT_SPRING_FRAMES["B"], "arm"))
    for a, b, c in candidates:
        frames = (("A", a), ("B", b), ("C", c), ("O", "base"))
        rows.append(
            {
                "joint_A": a,
                "joint_B": b,
                "joint_C": c,
                "chosen": (a, b, c) == tuple(naming.JOINT_SPRING_FRAMES[j] for j in "ABC"),
                **_table_4_12_and_listing_columns(design, {"spring_frames": tuple(sorted(frames))}),
            }
        )
    table = pd.DataFrame(rows)
    score = table["table_4_12_max_frequency_error_pct"] + table["listing_rms_frequency_error_pct"]
    return table.iloc[np.argsort(score.to_numpy(), kind="stable")].reset_index(drop=True)


@_documented
def axis3_and_yoke_candidates(design: Design | None = None) -> pd.DataFrame:
    """Sign of axis 3 (Arm up or down for +20 deg) and whether the Yoke stays vertical.

    Judged on the four configurations with axis 3 = +/-20 deg of Table 4.12.

    Parameters
    ----------
    %(design_or_initial)s
    """
    design = design or load_design()
    rows = []
    for sign, yoke in product((1, -1), ("vertical", "arm")):

        def angles(c, sign=sign):
            a = configuration_angles(c)
            a["axis3"] *= sign
            return a

        variant = {"yoke_orientation": yoke}
        ef, ez = _table_4_12_errors(design, variant, (2, 3, 5, 6), angles)
        rows.append(
            {
                "axis3_positive": "Arm up" if sign > 0 else "Arm down",
                "yoke": yoke,
                "chosen": sign > 0 and yoke == naming.YOKE_ORIENTATION,
                "max_frequency_error_pct": ef,
                "max_damping_error_pp": ez,
            }
        )
    return pd.DataFrame(rows)


@_documented
def support_inertia_candidates(design: Design | None = None) -> pd.DataFrame:
    """Principal axes of the Support's inertia: along the inclined link or the ground axes.

    Parameters
    ----------
    %(design_or_initial)s
    """
    design = design or load_design()
    rows = []
    for frame in ("support", "support_yaw"):
        rows.append(
            {
                "support_inertia_axes": "along the link" if frame == "support" else "ground axes",
                "chosen": frame == naming.SUPPORT_INERTIA_FRAME,
                **_table_4_12_and_listing_columns(design, {"support_inertia_frame": frame}),
            }
        )
    return pd.DataFrame(rows)


@_documented
def damping_unit_candidates(design: Design | None = None) -> pd.DataFrame:
    """The damping variables are labelled Ns/m (Table 2.2); as torsional dampers they are
    read as N m s/rad. The alternative, Adams's N m s per degree, multiplies them by 180/pi.

    Parameters
    ----------
    %(design_or_initial)s
    """
    design = design or load_design()
    thesis = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    rows = []
    for label, factor in (("N m s/rad", 1.0), ("N m s/deg", 180 / math.pi)):
        scaled = design.with_values({n: design[n] * factor for n in naming.DAMPING_NAMES})
        for c in (1, 4):
            r = evaluate(scaled, c)
            rows.append(
                {
                    "damping_unit": label,
                    "configuration": c,
                    "model_damping_pct": r.first_damping_ratio * 100,
                    "thesis_damping_pct": thesis.loc[c, "damping_ratio_pct"],
                    "chosen": factor == 1.0,
                }
            )
    return pd.DataFrame(rows)


@_documented
def support_length_candidates(design: Design | None = None) -> pd.DataFrame:
    """L2 = 0.5464 m (section 4.1.1: 0.45 m horizontal, 0.31 m vertical) or 0.55 m (Table 2.2).

    Parameters
    ----------
    %(design_or_initial)s
    """
    design = design or load_design()
    rows = []
    for length in (0.5464, 0.55):
        d = design.with_values(L2=length)
        rows.append(
            {
                "L2_m": length,
                "chosen": length == design["L2"],
                **_table_4_12_columns(d),
                "static_deflection_config4_mm": evaluate(d, 4).static_deflection_mm,
            }
        )
    return pd.DataFrame(rows)


def microscope_position_evidence() -> pd.DataFrame:
    """Static deflection of the Yoke's centre of mass, of point D and of the microscope's
    centre of mass beside Table 3.2, literal reading (microscope at D) and updated reading
    (fitted offset below D); with the first natural frequency of configurations 4 and 1
    beside Table 4.12."""
    thesis = data_files.read_table("table_3_2_com_deflection").set_index("body")["modelled_mm"]
    rows = []
    for reading in ("literal", "updated"):
        d = load_design(reading)
        r4 = evaluate(d, 4)
        table = r4.static_deflections_mm
        rows.append(
            {
                "reading": reading,
                "mic_offset_mm": d["mic_offset"] * 1e3,
                "yoke_com_mm": abs(table.loc["CoM Yoke", "z"]),
                "d_mm": abs(table.loc["D", "z"]),
                "microscope_com_mm": abs(table.loc["Microscope", "z"]),
                "thesis_yoke_com_mm": thesis["Yoke"],
                "thesis_microscope_mm": thesis["Microscope"],
                "f1_config4_hz": r4.first_frequency_hz,
                "f1_config1_hz": evaluate(d, 1).first_frequency_hz,
            }
        )
    return pd.DataFrame(rows)


def microscope_position_table() -> pd.DataFrame:
    """:func:`microscope_position_evidence` turned for display: one row per quantity
    (columns quantity, literal, updated, thesis, source), the thesis's values from Tables 3.2
    and 4.12 (NaN where the thesis gives none)."""
    frame = microscope_position_evidence().set_index("reading")
    first = data_files.read_table("table_4_12_initial_performance").set_index("configuration")["first_frequency_hz"]
    rows = [
        ("offset of the microscope's centre of mass below D (mm)", "mic_offset_mm", math.nan, ""),
        (
            "static deflection, Yoke's centre of mass (mm)",
            "yoke_com_mm",
            frame["thesis_yoke_com_mm"].iloc[0],
            "Table 3.2",
        ),
        ("static deflection at D (mm)", "d_mm", math.nan, ""),
        (
            "static deflection, microscope's centre of mass (mm)",
            "microscope_com_mm",
            frame["thesis_microscope_mm"].iloc[0],
            "Table 3.2",
        ),
        ("first natural frequency, configuration 4 (Hz)", "f1_config4_hz", float(first[4]), "Table 4.12"),
        ("first natural frequency, configuration 1 (Hz)", "f1_config1_hz", float(first[1]), "Table 4.12"),
    ]
    return pd.DataFrame(
        [
            {
                "quantity": q,
                "literal": float(frame.loc["literal", key]),
                "updated": float(frame.loc["updated", key]),
                "thesis": float(t),
                "source": src,
            }
            for q, key, t, src in rows
        ]
    )


@_documented
def velocity_measure_evidence(design: Design | None = None) -> pd.DataFrame:
    """S (eq. 2.1.2) with the velocity along the force or the speed, configurations 1 and 4.

    Parameters
    ----------
    %(design_or_initial)s
    """
    design = design or load_design()
    rows = []
    for c, key in ((1, "objective_s_config1_mm"), (4, "objective_s_config4_mm")):
        for measure in ("force_direction", "magnitude"):
            r = evaluate(design, c, velocity_measure=measure)
            thesis = data_files.scalar(key)
            rows.append(
                {
                    "configuration": c,
                    "velocity_measure": measure,
                    "model_s_mm": r.objective_s_mm,
                    "thesis_s_mm": thesis,
                    "difference_pct": (r.objective_s_mm / thesis - 1) * 100,
                    "plain_integral_mm": r.travelled_distance_mm,
                }
            )
    return pd.DataFrame(rows)


#: The chosen variant of each thing the thesis leaves implicit, in a few words (the evidence
#: for each is on the page book/model-readings.md and in the tables of chapter 2).
VARIANTS = (
    ("spring frames", "O, A: ground; B: Arm turned by axes 1, 2 (not tilted by axis 3); C: Yoke"),
    ("damping unit", "N m s/rad (printed Ns/m)"),
    ("axis 3", "positive lifts the Arm; the Yoke stays vertical (parallelogram)"),
    ("Support", "length L2 = 0.5464 m at 0.6032 rad above the horizontal (section 4.1.1)"),
    ("inertia axes", "link-aligned principal axes about each centre of mass (Support inclined)"),
    ("microscope", "literal reading: a sphere at D; updated reading: offset below D, effective inertia fitted"),
    ("load", "eq. 2.1.1 read literally: a smooth 4 s ramp, hold, 10 ms release"),
    ("objective S", "eq. 2.1.2 as Adams sums it: 4/3 of the distance travelled after 5 s"),
)


def variants_summary() -> pd.DataFrame:
    """:data:`VARIANTS` as a table (columns what, variant)."""
    return pd.DataFrame(VARIANTS, columns=["what", "variant"])


@_documented
def variant_evidence(design: Design | None = None) -> dict[str, pd.DataFrame]:
    """Every evidence table of this module for ``design``, by name: spring_frames, axis3,
    support_inertia, damping_unit, support_length, microscope_position (the two readings,
    independent of ``design``) and velocity.

    Parameters
    ----------
    %(design_or_initial)s
    """
    design = design or load_design()
    return {
        "spring_frames": spring_frame_candidates(design),
        "axis3": axis3_and_yoke_candidates(design),
        "support_inertia": support_inertia_candidates(design),
        "damping_unit": damping_unit_candidates(design),
        "support_length": support_length_candidates(design),
        "microscope_position": microscope_position_table(),
        "velocity": velocity_measure_evidence(design),
    }


def _nanmin(values) -> float:
    values = pd.Series(values, dtype=float)
    return float(values.min()) if values.notna().any() else math.nan


def evidence_values(evidence: dict[str, pd.DataFrame], design: Design | None = None) -> dict:
    """The numbers book/model-readings.md quotes from :func:`variant_evidence` (``ev_*``):
    the chosen spring frames' and the next best's Table 4.12 difference, B tilted with the
    Arm, A turned by axis 1 (modes 10-12), the sign of axis 3, the Support's inertia axes,
    the damping of configuration 4 per degree, mode 7 of the literal reading against Adams,
    the static deflection of the Base's centre of mass, slender-rod inertias m L^2 / 12 of
    the four links and the first frequency of the mirror image of configuration 1.

    Parameters
    ----------
    evidence : dict of str to pandas.DataFrame
        The tables of :func:`variant_evidence`.
    design : Design, optional
        The design they were made for (default Table 2.2).
    """
    design = design or load_design()
    frames, axis3 = evidence["spring_frames"], evidence["axis3"]
    inertia, units = evidence["support_inertia"], evidence["damping_unit"]
    chosen = frames[frames["chosen"]].iloc[0]
    others = frames[~frames["chosen"]]
    degree = units[(units["damping_unit"] == "N m s/deg") & (units["configuration"] == 4)]
    mode7 = listing_comparison(load_design("literal")).set_index("mode").loc[7]
    values = {
        "ev_frames_chosen_freq_pct": float(chosen["table_4_12_max_frequency_error_pct"]),
        "ev_frames_chosen_high_pct": float(chosen["listing_modes_10_12_max_error_pct"]),
        "ev_frames_next_freq_pct": _nanmin(others["table_4_12_max_frequency_error_pct"]),
        "ev_frames_tilted_b_freq_pct": _nanmin(
            frames[frames["joint_B"] == "arm"]["table_4_12_max_frequency_error_pct"]
        ),
        "ev_frames_a_yawed_high_pct": _nanmin(
            frames[(frames["joint_A"] != "base") & (frames["joint_B"] == "arm_yaw")][
                "listing_modes_10_12_max_error_pct"
            ]
        ),
        "ev_axis3_chosen_pct": float(axis3[axis3["chosen"]]["max_frequency_error_pct"].iloc[0]),
        "ev_axis3_best_other_pct": _nanmin(axis3[~axis3["chosen"]]["max_frequency_error_pct"]),
        "ev_inertia_link_high_pct": float(inertia.iloc[0]["listing_modes_10_12_max_error_pct"]),
        "ev_inertia_ground_high_pct": float(inertia.iloc[1]["listing_modes_10_12_max_error_pct"]),
        "ev_deg_zeta_config4_pct": float(degree["model_damping_pct"].iloc[0]),
        "ev_mode7_literal_hz": float(mode7["model_frequency_hz"]),
        "ev_mode7_literal_zeta_pct": float(mode7["model_damping_pct"]),
        "ev_mode7_adams_hz": float(mode7["adams_frequency_hz"]),
        "ev_mode7_adams_zeta_pct": float(mode7["adams_damping_pct"]),
        "ev_base_com_mm": float(abs(evaluate(design, 4).static_deflections_mm.loc["CoM Base", "z"])),
        "ev_mirror_f1_hz": float(evaluate(design, {"axis1": np.pi / 2, "axis2": np.pi / 2}).first_frequency_hz),
    }
    for link, mass, length in (
        ("base", "M1", "L1"),
        ("support", "M2", "L2"),
        ("arm", "M3", "L3"),
        ("yoke", "M4", "L4"),
    ):
        values[f"ev_rod_inertia_{link}"] = float(design[mass] * design[length] ** 2 / 12)
    return values
