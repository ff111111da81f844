"""Static equalisation of thesis section 3.1.1: Tables 3.1 and 3.2 beside the model.

Section 3.1.1 loads the microscope of the real stand in configuration 4 with
``F_z = -10 N`` and measures the static deflection in z at the points A-D (Table 3.1), from
which it calculates the deflection at each link's centre of mass (Table 3.2, measured
column, beside the thesis's modelled column). This module sets both beside the model:

* :func:`static_point_table` (Table 3.1) and :func:`com_table` (Table 3.2, with its
  measured column recomputed from Table 3.1 by :func:`com_deflections_from_points_mm`);
* :func:`compliance_explanation`: the joint compliance that would explain Table 3.1 (one
  uniform stiffness factor fitted by least squares, one factor per joint solved exactly
  from the four points, the play each factor stands for) and the first natural frequency
  of each softened stand against the measured one (section 3.1.2).

Where a question has no answer for a design (no softening reproduces the four points, no
uniform factor reaches the measured frequency) the value is NaN or None, and the reason is
given in the result.

Units: SI inside; names carry the unit where it is not SI (``_mm``, ``_mrad``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import optimize

from microscope_support import data_files
from microscope_support._docstrings import COMMON_ENTRIES, shared_entries
from microscope_support.design import Design, DesignError
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.model.matrices import check_configurations
from microscope_support.model.naming import AXES, JOINTS, POINTS
from microscope_support.signals.checks import positive

__all__ = [
    "STATIC_CONFIGURATION",
    "TABLE_3_1_POINTS",
    "TABLE_3_2_POINTS",
    "BODY_SPANS",
    "measured_point_deflections_mm",
    "table_3_1_force_n",
    "model_deflections_mm",
    "static_point_table",
    "com_deflections_from_points_mm",
    "com_table",
    "static_joint_rotations_rad",
    "joint_contributions_mm",
    "scaled_stiffness_design",
    "uniform_scaled_design",
    "ComplianceExplanation",
    "compliance_explanation",
]

_documented = shared_entries(
    **COMMON_ENTRIES, configuration="configuration : int\n    A configuration of Table 2.1 (default 4)."
)

#: Configuration of the static measurements of Tables 3.1 and 3.2 (section 3.1.1).
STATIC_CONFIGURATION = 4
#: The points of Table 3.1 in chain order.
TABLE_3_1_POINTS = ("A", "B", "C", "D")
#: Table 3.2's bodies -> the model's point names (``evaluation.Result.static_deflections_mm``).
TABLE_3_2_POINTS = {
    "Base": "CoM Base",
    "Support": "CoM Support",
    "Arm": "CoM Arm",
    "Yoke": "CoM Yoke",
    "Microscope": "Microscope",
}
#: Each body of Table 3.2 lies between two points of the chain (O is on the floor) at the
#: fraction ``CoM<n>`` of the link (Table 2.2); the microscope sits at D (section 4.1.5).
BODY_SPANS = {
    "Base": ("O", "A", "CoM1"),
    "Support": ("A", "B", "CoM2"),
    "Arm": ("B", "C", "CoM3"),
    "Yoke": ("C", "D", "CoM4"),
    "Microscope": ("D", "D", None),
}
#: Uniform compliance factors searched first for the measured first frequency (then wider).
DYNAMIC_FACTOR_BRACKET = (0.05, 20.0)


def measured_point_deflections_mm() -> pd.Series:
    """Table 3.1: measured static deflection in z at A-D [mm] (magnitudes as printed)."""
    table = data_files.read_table("table_3_1_measured_deflection")
    return pd.Series(table["deflection_mm"].to_numpy(float), index=table["point"].tolist(), name="measured_mm")


def table_3_1_force_n() -> np.ndarray:
    """The force of Tables 3.1 and 3.2 at the microscope, (0, 0, F_z) [N] (F_z = -10 N)."""
    table = data_files.read_table("table_3_1_measured_deflection")
    forces = set(table["force_z_n"].astype(float))
    if len(forces) != 1:
        raise ValueError(f"table_3_1_measured_deflection.csv has several forces {forces}")
    return np.array([0.0, 0.0, forces.pop()])


def _static_result(design: Design, configuration: int):
    return evaluate(design, check_configurations(configuration)[0], force_n=table_3_1_force_n())


@_documented
def model_deflections_mm(design: Design, points: Sequence[str], configuration: int = STATIC_CONFIGURATION) -> pd.Series:
    """Magnitude of the model's static z deflection [mm] at ``points`` under the force of
    Table 3.1 (``evaluate(...).static_deflections_mm``, column ``z``).

    Parameters
    ----------
    %(design)s
    points : sequence of str
        Points of ``naming.POINTS``.
    %(configuration)s
    """
    table = _static_result(design, configuration).static_deflections_mm
    unknown = [p for p in points if p not in table.index]
    if unknown:
        raise ValueError(f"points {unknown} are not model points; allowed: {list(table.index)}")
    return table.loc[list(points), "z"].abs().rename("model_mm")


def _ratio(numerator, denominator):
    """Element-wise ratio, NaN where the denominator is zero (no model deflection)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.asarray(numerator, float) / np.asarray(denominator, float)
    return np.where(np.isfinite(out), out, np.nan)


@_documented
def static_point_table(designs: Mapping[str, Design], configuration: int = STATIC_CONFIGURATION) -> pd.DataFrame:
    """Table 3.1 beside the model: one row per point A-D.

    Parameters
    ----------
    designs : mapping of label -> Design
        E.g. ``{"literal": ..., "updated": ...}``; each adds columns ``model_<label>_mm``
        and ``ratio_<label>`` (measured / model).
    %(configuration)s
    """
    measured = measured_point_deflections_mm()
    table = pd.DataFrame(
        {"point": list(TABLE_3_1_POINTS), "measured_mm": measured.loc[list(TABLE_3_1_POINTS)].to_numpy()}
    )
    for label, design in designs.items():
        model = model_deflections_mm(design, TABLE_3_1_POINTS, configuration).to_numpy()
        table[f"model_{label}_mm"] = model
        table[f"ratio_{label}"] = _ratio(table["measured_mm"], model)
    return table


def com_deflections_from_points_mm(point_deflections_mm: Mapping[str, float], design: Design) -> pd.Series:
    """Deflection at each body's centre of mass interpolated from the points [mm].

    Section 3.1.1 says Table 3.2's measured column was calculated from Table 3.1; linear
    interpolation along each link at its centre-of-mass fraction ``CoM1..CoM4`` (Table
    2.2), with O (the floor) at rest and the microscope at D, reproduces it except for the
    Support (see :func:`com_table`).

    Parameters
    ----------
    point_deflections_mm : mapping of str to float
        Deflection at points A-D [mm].
    design : Design
        The design (its lengths and centres of mass).
    """
    values = {"O": 0.0, **{k: float(v) for k, v in point_deflections_mm.items()}}
    out = {}
    for body, (start, end, fraction_name) in BODY_SPANS.items():
        fraction = 0.0 if fraction_name is None else float(design[fraction_name])
        out[body] = values[start] + fraction * (values[end] - values[start])
    return pd.Series(out, name="recomputed_measured_mm")


@_documented
def com_table(designs: Mapping[str, Design], configuration: int = STATIC_CONFIGURATION) -> pd.DataFrame:
    """Table 3.2 beside its recomputation from Table 3.1 and beside the model.

    Columns: body, thesis_measured_mm, recomputed_measured_mm, measured_difference_mm
    (recomputed - thesis), thesis_model_mm, then per design label ``model_<label>_mm``,
    ``model_<label>_difference_pct`` (against the thesis's modelled column) and
    ``ratio_<label>`` (thesis measured / model); last ``thesis_ratio`` (the thesis's own
    measured / modelled). The recomputation uses the first design's CoM fractions.

    Parameters
    ----------
    designs : mapping of str to Design
        Label -> design shown beside the thesis.
    %(configuration)s
    """
    thesis = data_files.read_table("table_3_2_com_deflection").set_index("body")
    bodies = list(TABLE_3_2_POINTS)
    first = next(iter(designs.values()))
    recomputed = com_deflections_from_points_mm(measured_point_deflections_mm(), first)
    table = pd.DataFrame(
        {
            "body": bodies,
            "thesis_measured_mm": thesis.loc[bodies, "measured_mm"].to_numpy(float),
            "recomputed_measured_mm": recomputed.loc[bodies].to_numpy(),
        }
    )
    table["measured_difference_mm"] = table["recomputed_measured_mm"] - table["thesis_measured_mm"]
    table["thesis_model_mm"] = thesis.loc[bodies, "modelled_mm"].to_numpy(float)
    for label, design in designs.items():
        model = model_deflections_mm(design, [TABLE_3_2_POINTS[b] for b in bodies], configuration).to_numpy()
        table[f"model_{label}_mm"] = model
        table[f"model_{label}_difference_pct"] = (model / table["thesis_model_mm"] - 1) * 100
        table[f"ratio_{label}"] = _ratio(table["thesis_measured_mm"], model)
    table["thesis_ratio"] = table["thesis_measured_mm"] / table["thesis_model_mm"]
    return table


@_documented
def static_joint_rotations_rad(design: Design, configuration: int = STATIC_CONFIGURATION) -> np.ndarray:
    """The model's static joint rotations ``q = K^-1 J_mic^T F`` [rad] under the force of
    Table 3.1 (12 values, joint-major: Ox, Oy, Oz, Ax, ...).

    Parameters
    ----------
    %(design)s
    %(configuration)s
    """
    matrices = _static_result(design, configuration).matrices
    return (matrices.microscope_jacobian.T @ table_3_1_force_n()) / np.diag(matrices.stiffness)


@_documented
def joint_contributions_mm(
    design: Design, points: Sequence[str] = TABLE_3_1_POINTS, configuration: int = STATIC_CONFIGURATION
) -> pd.DataFrame:
    """Part of the static z deflection [mm] at each point due to each joint's springs.

    The stiffness matrix is diagonal (one torsional spring per joint axis), so the static
    rotations are ``q_i = (J_mic^T F)_i / K_ii`` and the deflection of a point is the sum
    over the coordinates of ``dp/dq_i q_i``; grouping the three axes of each joint gives a
    (points x joints) table whose rows add up to the deflection (sign kept: magnitude
    positive along the total).

    Parameters
    ----------
    %(design)s
    points : sequence of str
        Points of ``naming.POINTS`` (default A-D).
    %(configuration)s
    """
    matrices = _static_result(design, configuration).matrices
    q = static_joint_rotations_rad(design, configuration)
    rows = {}
    for point in points:
        if point not in POINTS:
            raise ValueError(f"point {point!r} is not a model point; allowed: {list(POINTS)}")
        z_row = matrices.point_jacobians[POINTS.index(point), 2, :] * q
        total = z_row.sum()
        sign = -1.0 if total < 0 else 1.0
        rows[point] = [sign * z_row[3 * j : 3 * j + 3].sum() * 1e3 for j in range(len(JOINTS))]
    return pd.DataFrame.from_dict(rows, orient="index", columns=list(JOINTS))


@_documented
def scaled_stiffness_design(design: Design, compliance_factors: Mapping[str, float]) -> Design:
    """The design with every spring of each named joint made ``factor`` times softer.

    Parameters
    ----------
    compliance_factors : mapping of joint ("O", "A", "B", "C") -> factor > 0
        The joint's three torsional stiffnesses ``T<joint><axis>`` are divided by it.
    %(design)s
    """
    values = {}
    for joint, factor in compliance_factors.items():
        if joint not in JOINTS:
            raise ValueError(f"joint {joint!r} is not one of {JOINTS}")
        factor = positive(f"compliance_factors[{joint!r}]", factor)
        for axis in AXES:
            name = f"T{joint}{axis}"
            values[name] = design[name] / factor
    return design.with_values(values)


@_documented
def uniform_scaled_design(design: Design, compliance_factor: float) -> Design:
    """The design with all twelve joint stiffnesses divided by ``compliance_factor``.

    Parameters
    ----------
    %(design)s
    compliance_factor : float
        Factor the twelve joint stiffnesses are divided by (> 0).
    """
    positive("compliance_factor", compliance_factor)
    return scaled_stiffness_design(design, {joint: compliance_factor for joint in JOINTS})


@dataclass(frozen=True)
class ComplianceExplanation:
    """How much softer the joints must be to give Table 3.1, and what that does dynamically.

    Attributes
    ----------
    uniform_factor : float
        Least-squares factor ``s`` minimising ``sum_p (measured_p - s model_p)^2`` over A-D
        (the static deflection is proportional to the compliance, so a uniform stiffness
        scale 1/s scales every deflection by s).
    uniform_fitted_mm : pandas.Series
        ``s * model`` at A-D [mm].
    uniform_rms_residual_mm : float
        RMS of ``measured - s model`` over A-D [mm].
    uniform_first_frequency_hz, uniform_damping_ratio : float
        First mode of the uniformly scaled model (damping coefficients unchanged).
    joint_factors : dict
        Joint -> compliance factor that reproduces A-D exactly (four points, four joints,
        a triangular system: A moves only by joint O, B by O and A, ...); NaN if the
        system is singular.
    joint_first_frequency_hz, joint_damping_ratio : float or None
        First mode of the model with these joint factors (None if a factor is not
        positive, i.e. no softening explains the data; ``joint_reason`` says why).
    joint_play_mrad : dict
        Joint -> the rigid rotation [mrad] that, added to the model's elastic rotation of
        that joint under the static force, gives the same deflections as ``joint_factors``:
        ``(s_j - 1) |q_j|`` with ``q_j`` the joint's three static rotations (play that the
        load takes up would look like this in a single static test).
    dynamic_factor : float
        Uniform compliance factor at which the model's first frequency equals the measured
        one (section 3.1.2: 3.08 Hz in configuration 4); NaN if none was found
        (``dynamic_reason`` says why).
    model_first_frequency_hz, measured_first_frequency_hz : float
        First frequency of the unscaled model and the measured one [Hz].
    joint_reason, dynamic_reason : str
        Empty, or why the joint factors' stand / the dynamic factor is not defined.
    """

    uniform_factor: float
    uniform_fitted_mm: pd.Series
    uniform_rms_residual_mm: float
    uniform_first_frequency_hz: float
    uniform_damping_ratio: float
    joint_factors: dict
    joint_first_frequency_hz: float | None
    joint_damping_ratio: float | None
    dynamic_factor: float
    model_first_frequency_hz: float
    measured_first_frequency_hz: float
    joint_play_mrad: dict
    joint_reason: str = ""
    dynamic_reason: str = ""

    @property
    def static_dynamic_ratio(self) -> float:
        """``uniform_factor / dynamic_factor``: 1 if one linear-elastic stand fitted both."""
        return self.uniform_factor / self.dynamic_factor


def _joint_factors(design: Design, measured: np.ndarray, configuration: int):
    contributions = joint_contributions_mm(design, TABLE_3_1_POINTS, configuration).to_numpy()
    try:
        values = np.linalg.solve(contributions, measured)
    except np.linalg.LinAlgError:
        values = np.full(len(JOINTS), np.nan)
    return {j: float(s) for j, s in zip(JOINTS, values)}


def _joint_stand(design: Design, factors: dict, configuration: int):
    """(first frequency, damping ratio, reason) of the stand softened joint by joint."""
    bad = [j for j, s in factors.items() if not (math.isfinite(s) and s > 0)]
    if bad:
        values = ", ".join(f"{j} ({factors[j]:.3g})".replace("-", "−") for j in bad)
        which = f"the factor of joint {values} is" if len(bad) == 1 else f"the factors of joints {values} are"
        return None, None, (f"{which} not positive, so no softening of the joints reproduces the four points")
    try:
        result = evaluate(scaled_stiffness_design(design, factors), configuration)
    except DesignError as error:
        return None, None, f"the stand softened joint by joint cannot be evaluated ({error})"
    return result.first_frequency_hz, result.first_damping_ratio, ""


def _dynamic_factor(design: Design, measured_hz: float, configuration: int):
    """(uniform compliance factor giving ``measured_hz``, reason) by bracketing in log s."""
    if not math.isfinite(measured_hz):
        return math.nan, f"the thesis gives no measured first frequency in configuration {configuration}"

    def mismatch(log_s: float) -> float:
        return evaluate(uniform_scaled_design(design, math.exp(log_s)), configuration).first_frequency_hz - measured_hz

    low, high = (math.log(v) for v in DYNAMIC_FACTOR_BRACKET)
    try:
        for _ in range(5):  # widen the bracket up to about e^+-50
            if mismatch(low) * mismatch(high) < 0:
                return math.exp(optimize.brentq(mismatch, low, high, xtol=1e-12)), ""
            low, high = low - (high - low), high + (high - low)
    except DesignError as error:
        return math.nan, f"the search meets a stand the model cannot evaluate ({error})"
    return math.nan, (
        "no uniform softening or stiffening of the joints brings the first "
        f"frequency to the measured {measured_hz:g} Hz"
    )


@_documented
def compliance_explanation(design: Design, configuration: int = STATIC_CONFIGURATION) -> ComplianceExplanation:
    """Fit joint compliance increases to Table 3.1 and evaluate their first frequency.

    Parameters
    ----------
    %(design)s
    %(configuration)s
    """
    configuration = check_configurations(configuration)[0]
    measured = measured_point_deflections_mm().loc[list(TABLE_3_1_POINTS)]
    model = model_deflections_mm(design, TABLE_3_1_POINTS, configuration)
    m, u = measured.to_numpy(), model.to_numpy()
    factor = float(m @ u / (u @ u))
    fitted = pd.Series(factor * u, index=list(TABLE_3_1_POINTS), name="fitted_mm")
    rms = float(np.sqrt(np.mean((m - factor * u) ** 2)))
    uniform = evaluate(uniform_scaled_design(design, factor), configuration)

    joint_factors = _joint_factors(design, m, configuration)
    rotations = static_joint_rotations_rad(design, configuration)
    joint_play = {
        j: float((s - 1) * np.linalg.norm(rotations[3 * k : 3 * k + 3]) * 1e3)
        for k, (j, s) in enumerate(joint_factors.items())
    }
    joint_f, joint_z, joint_reason = _joint_stand(design, joint_factors, configuration)

    measured_hz = (
        data_files.scalar(f"measured_first_frequency_config{configuration}_hz") if configuration in (1, 4) else math.nan
    )
    dynamic, dynamic_reason = _dynamic_factor(design, measured_hz, configuration)
    return ComplianceExplanation(
        uniform_factor=factor,
        uniform_fitted_mm=fitted,
        uniform_rms_residual_mm=rms,
        uniform_first_frequency_hz=uniform.first_frequency_hz,
        uniform_damping_ratio=uniform.first_damping_ratio,
        joint_factors=joint_factors,
        joint_first_frequency_hz=joint_f,
        joint_damping_ratio=joint_z,
        dynamic_factor=dynamic,
        model_first_frequency_hz=evaluate(design, configuration).first_frequency_hz,
        measured_first_frequency_hz=measured_hz,
        joint_play_mrad=joint_play,
        joint_reason=joint_reason,
        dynamic_reason=dynamic_reason,
    )
