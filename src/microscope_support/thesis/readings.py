"""Evidence for the readings of what the thesis leaves implicit (book/model-readings.md).

Each function evaluates candidate readings against the thesis's own model results
(Table 4.12, the section 2.2 listing, Table 3.2, the static deflections, S) and returns a
table, so the book shows why a reading was chosen rather than asserting it.
"""
from __future__ import annotations

import math
from itertools import product

import numpy as np
import pandas as pd

from microscope_support import data_files
from microscope_support.model import naming
from microscope_support.design import Design, load_design
from microscope_support.dynamics.evaluation import Result, evaluate
from microscope_support.model.loads import thesis_load
from microscope_support.model.matrices import configuration_angles, stand_matrices
from microscope_support.thesis.model_updating import pair_modes


def evaluate_variant(design: Design, configuration, variant: dict | None = None, **kwargs) -> Result:
    """:func:`evaluate` with an alternative reading of the model (see ``codegen``)."""
    matrices = stand_matrices(design, configuration, variant)
    force = np.array([design["Fx"], design["Fy"], design["Fz"]], dtype=float)
    return Result(design, configuration, matrices, force, thesis_load(), 20.0, 0.02,
                  kwargs.get("velocity_measure", "force_direction"))


def _table_4_12_errors(design: Design, variant=None, configurations=None, angle_map=None):
    thesis = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    rows = {}
    for c in configurations or thesis.index:
        conf = angle_map(c) if angle_map else c
        r = evaluate_variant(design, conf, variant)
        rows[c] = (r.first_frequency_hz / thesis.loc[c, "first_frequency_hz"] - 1) * 100, \
            r.first_damping_ratio * 100 - thesis.loc[c, "damping_ratio_pct"]
    df = np.array(list(rows.values()))
    return float(np.max(np.abs(df[:, 0]))), float(np.max(np.abs(df[:, 1])))


def _listing_errors(design: Design, variant=None):
    listing = data_files.read_table("section_2_2_mode_listing_config1")
    r = evaluate_variant(design, 1, variant)
    lam = r.eigenvalues[r.eigenvalues.imag > 0] / (2 * np.pi)
    ref = listing["real_hz"].to_numpy() + 1j * listing["imag_hz"].to_numpy()
    model = lam[pair_modes(lam, ref)]
    err = np.abs(np.abs(model) / np.abs(ref) - 1) * 100
    return float(np.sqrt(np.mean(err**2))), float(np.max(err[-3:]))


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
    """
    design = design or load_design()
    rows = []
    # Joint C matters little; vary it only beside the chosen A and B (10 readings in all,
    # each a derivation of its own: ~15 s on a cold cache).
    candidates = [(a, b, "yoke") for a, b in product(("base", "support_yaw", "support"),
                                                     ("support_yaw", "arm_yaw", "arm"))]
    candidates.append((naming.JOINT_SPRING_FRAMES["A"], naming.JOINT_SPRING_FRAMES["B"], "arm"))
    for a, b, c in candidates:
        frames = (("A", a), ("B", b), ("C", c), ("O", "base"))
        variant = {"spring_frames": tuple(sorted(frames))}
        ef, ez = _table_4_12_errors(design, variant)
        rms, high = _listing_errors(design, variant)
        rows.append({"joint_A": a, "joint_B": b, "joint_C": c,
                     "chosen": (a, b, c) == tuple(naming.JOINT_SPRING_FRAMES[j] for j in "ABC"),
                     "table_4_12_max_frequency_error_pct": ef,
                     "table_4_12_max_damping_error_pp": ez,
                     "listing_rms_frequency_error_pct": rms,
                     "listing_modes_10_12_max_error_pct": high})
    table = pd.DataFrame(rows)
    score = table["table_4_12_max_frequency_error_pct"] + table["listing_rms_frequency_error_pct"]
    return table.iloc[np.argsort(score.to_numpy(), kind="stable")].reset_index(drop=True)


def axis3_and_yoke_candidates(design: Design | None = None) -> pd.DataFrame:
    """Sign of axis 3 (Arm up or down for +20 deg) and whether the Yoke stays vertical.

    Judged on the four configurations with axis 3 = +/-20 deg of Table 4.12.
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
        rows.append({"axis3_positive": "Arm up" if sign > 0 else "Arm down", "yoke": yoke,
                     "chosen": sign > 0 and yoke == naming.YOKE_ORIENTATION,
                     "max_frequency_error_pct": ef, "max_damping_error_pp": ez})
    return pd.DataFrame(rows)


def support_inertia_candidates(design: Design | None = None) -> pd.DataFrame:
    """Principal axes of the Support's inertia: along the inclined link or the ground axes."""
    design = design or load_design()
    rows = []
    for frame in ("support", "support_yaw"):
        variant = {"support_inertia_frame": frame}
        ef, ez = _table_4_12_errors(design, variant)
        rms, high = _listing_errors(design, variant)
        rows.append({"support_inertia_axes": "along the link" if frame == "support" else "ground axes",
                     "chosen": frame == naming.SUPPORT_INERTIA_FRAME,
                     "table_4_12_max_frequency_error_pct": ef, "table_4_12_max_damping_error_pp": ez,
                     "listing_rms_frequency_error_pct": rms,
                     "listing_modes_10_12_max_error_pct": high})
    return pd.DataFrame(rows)


def damping_unit_candidates(design: Design | None = None) -> pd.DataFrame:
    """The damping variables are labelled Ns/m (Table 2.2); as torsional dampers they are
    read as N m s/rad. The alternative, Adams's N m s per degree, multiplies them by 180/pi."""
    design = design or load_design()
    thesis = data_files.read_table("table_4_12_initial_performance").set_index("configuration")
    rows = []
    for label, factor in (("N m s/rad", 1.0), ("N m s/deg", 180 / math.pi)):
        scaled = design.with_values({n: design[n] * factor for n in naming.DAMPING_NAMES})
        for c in (1, 4):
            r = evaluate(scaled, c)
            rows.append({"damping_unit": label, "configuration": c,
                         "model_damping_pct": r.first_damping_ratio * 100,
                         "thesis_damping_pct": thesis.loc[c, "damping_ratio_pct"],
                         "chosen": factor == 1.0})
    return pd.DataFrame(rows)


def support_length_candidates(design: Design | None = None) -> pd.DataFrame:
    """L2 = 0.5464 m (section 4.1.1: 0.45 m horizontal, 0.31 m vertical) or 0.55 m (Table 2.2)."""
    design = design or load_design()
    rows = []
    for length in (0.5464, 0.55):
        d = design.with_values(L2=length)
        ef, ez = _table_4_12_errors(d)
        r4 = evaluate(d, 4)
        rows.append({"L2_m": length, "chosen": length == design["L2"],
                     "table_4_12_max_frequency_error_pct": ef, "table_4_12_max_damping_error_pp": ez,
                     "static_deflection_config4_mm": r4.static_deflection_mm})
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
        rows.append({"reading": reading, "mic_offset_mm": d["mic_offset"] * 1e3,
                     "yoke_com_mm": abs(table.loc["CoM Yoke", "z"]),
                     "d_mm": abs(table.loc["D", "z"]),
                     "microscope_com_mm": abs(table.loc["Microscope", "z"]),
                     "thesis_yoke_com_mm": thesis["Yoke"], "thesis_microscope_mm": thesis["Microscope"],
                     "f1_config4_hz": r4.first_frequency_hz,
                     "f1_config1_hz": evaluate(d, 1).first_frequency_hz})
    return pd.DataFrame(rows)


def velocity_measure_evidence(design: Design | None = None) -> pd.DataFrame:
    """S (eq. 2.1.2) with the velocity along the force or the speed, configurations 1 and 4."""
    design = design or load_design()
    rows = []
    for c, key in ((1, "objective_s_config1_mm"), (4, "objective_s_config4_mm")):
        for measure in ("force_direction", "magnitude"):
            r = evaluate(design, c, velocity_measure=measure)
            thesis = data_files.scalar(key)
            rows.append({"configuration": c, "velocity_measure": measure,
                         "model_s_mm": r.objective_s_mm, "thesis_s_mm": thesis,
                         "difference_pct": (r.objective_s_mm / thesis - 1) * 100,
                         "plain_integral_mm": r.travelled_distance_mm})
    return pd.DataFrame(rows)
