"""Model validation of thesis chapter 3: the model beside the measurements.

What the chapter 3 notebook (``notebooks/ch3_validation.ipynb``) computes, as functions:

* **Static equalisation** (section 3.1.1): the measured deflections of Table 3.1 (points A-D)
  and Table 3.2 (centres of mass) beside the model's static deflection under
  ``F_z = -10 N`` in configuration 4, the measured/model ratios, Table 3.2's measured
  column recomputed from Table 3.1, and the joint compliance increase that would explain
  the measurements: a uniform stiffness scale factor fitted to Table 3.1 by least squares,
  one factor per joint solved exactly from the four points, and the first natural
  frequency each scaled model would then have (against the measured 3.08 Hz).
* **Dynamic validation** (section 3.1.2): measured and modelled frequencies, the damping
  ranges over the six configurations and the mean settling time of eq. 1.4.1.
* **Appendix E's processing on synthetic records**: the model's response to the thesis
  load (eq. 2.1.1) as the laser sensor would record it (:func:`synthetic_release_record`),
  the model's response to the stepped loads of Appendix E (:func:`synthetic_staircase_record`),
  and tables of what each estimator of :mod:`microscope_support.signals.laser` recovers
  against the model's known values (:func:`dynamic_estimator_table`,
  :func:`stiffness_estimator_table`). The records are SYNTHETIC: made by the model, not
  measured.
* **The FUMU Arm test module** (section 3.2): :func:`fumu_method_table` and
  :func:`fumu_reading_table`.
* :func:`errata_values`: the recomputed value behind every chapter 3 / Appendix E erratum.

Units: SI inside; names carry the unit where it is not SI (``_mm``, ``_pct``, ``_pp``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy import optimize

from microscope_support.thesis import comparison
from microscope_support import data_files
from microscope_support.signals import fumu
from microscope_support.signals import laser as measurement
from microscope_support.dynamics import metrics
from microscope_support.design import Design
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.dynamics.performance import mean_settling_time_s
from microscope_support.model.matrices import check_configurations
from microscope_support.model.loads import StepLoad
from microscope_support.model.naming import AXES, JOINTS, POINTS

#: Configuration of the static measurements of Tables 3.1 and 3.2 (section 3.1.1).
STATIC_CONFIGURATION = 4
#: The points of Table 3.1 in chain order.
TABLE_3_1_POINTS = ("A", "B", "C", "D")
#: Table 3.2's bodies -> the model's point names (``evaluation.Result.static_deflections_mm``).
TABLE_3_2_POINTS = {"Base": "CoM Base", "Support": "CoM Support", "Arm": "CoM Arm",
                    "Yoke": "CoM Yoke", "Microscope": "Microscope"}
#: Each body of Table 3.2 lies between two points of the chain (O is on the floor) at the
#: fraction ``CoM<n>`` of the link (Table 2.2); the microscope sits at D (section 4.1.5).
_BODY_SPANS = {"Base": ("O", "A", "CoM1"), "Support": ("A", "B", "CoM2"),
               "Arm": ("B", "C", "CoM3"), "Yoke": ("C", "D", "CoM4"),
               "Microscope": ("D", "D", None)}
#: Appendix D (Figure 7.5), datasheet of the ILD 1402-5: start and end of the measuring
#: range [mm]. Section 3.1 instead says 22.5-27.5 mm (``laser_window_*_mm`` in
#: ``data/thesis/scalar_results.csv``).
APPENDIX_D_RANGE_MM = (data_files.scalar("laser_datasheet_range_start_mm"),
                       data_files.scalar("laser_datasheet_range_end_mm"))
#: Duration of the cubic ramp with which each mass is hung in the synthetic staircase [s]
#: (a choice: slow against the 0.33 s period, so that the stand hardly rings).
STAIRCASE_RAMP_S = 0.4
#: Time from the end of a window to the start of the next ramp [s] (a choice).
STAIRCASE_RAMP_DELAY_S = 0.1
#: Record kept after the last window of the staircase [s].
STAIRCASE_TAIL_S = 1.0


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def _check_configuration(configuration: int) -> int:
    return check_configurations(configuration)[0]


# --------------------------------------------------------------------------------------
# static equalisation (section 3.1.1)
# --------------------------------------------------------------------------------------
def measured_point_deflections_mm() -> pd.Series:
    """Table 3.1: measured static deflection in z at A-D [mm] (magnitudes as printed)."""
    table = data_files.read_table("table_3_1_measured_deflection")
    return pd.Series(table["deflection_mm"].to_numpy(float), index=table["point"].tolist(),
                     name="measured_mm")


def table_3_1_force_n() -> np.ndarray:
    """The force of Tables 3.1 and 3.2 at the microscope, (0, 0, F_z) [N] (F_z = -10 N)."""
    table = data_files.read_table("table_3_1_measured_deflection")
    forces = set(table["force_z_n"].astype(float))
    if len(forces) != 1:
        raise ValueError(f"table_3_1_measured_deflection.csv has several forces {forces}")
    return np.array([0.0, 0.0, forces.pop()])


def model_deflections_mm(design: Design, points: Sequence[str],
                         configuration: int = STATIC_CONFIGURATION) -> pd.Series:
    """Magnitude of the model's static z deflection [mm] at ``points`` under the force of
    Table 3.1 (``evaluate(...).static_deflections_mm``, column ``z``)."""
    result = evaluate(design, _check_configuration(configuration),
                      force_n=table_3_1_force_n())
    table = result.static_deflections_mm
    unknown = [p for p in points if p not in table.index]
    if unknown:
        raise ValueError(f"points {unknown} are not model points; allowed: {list(table.index)}")
    return table.loc[list(points), "z"].abs().rename("model_mm")


def static_point_table(designs: Mapping[str, Design],
                       configuration: int = STATIC_CONFIGURATION) -> pd.DataFrame:
    """Table 3.1 beside the model: one row per point A-D.

    Parameters
    ----------
    designs : mapping of label -> Design
        E.g. ``{"literal": ..., "updated": ...}``; each adds columns ``model_<label>_mm``
        and ``ratio_<label>`` (measured / model).
    """
    measured = measured_point_deflections_mm()
    table = pd.DataFrame({"point": list(TABLE_3_1_POINTS),
                          "measured_mm": measured.loc[list(TABLE_3_1_POINTS)].to_numpy()})
    for label, design in designs.items():
        model = model_deflections_mm(design, TABLE_3_1_POINTS, configuration).to_numpy()
        table[f"model_{label}_mm"] = model
        table[f"ratio_{label}"] = table["measured_mm"] / model
    return table


def com_deflections_from_points_mm(point_deflections_mm: Mapping[str, float],
                                   design: Design) -> pd.Series:
    """Deflection at each body's centre of mass interpolated from the points [mm].

    Section 3.1.1 says Table 3.2's measured column was calculated from Table 3.1; linear
    interpolation along each link at its centre-of-mass fraction ``CoM1..CoM4`` (Table
    2.2), with O (the floor) at rest and the microscope at D, reproduces it except for the
    Support (see :func:`com_table`).
    """
    values = {"O": 0.0, **{k: float(v) for k, v in point_deflections_mm.items()}}
    out = {}
    for body, (start, end, fraction_name) in _BODY_SPANS.items():
        fraction = 0.0 if fraction_name is None else float(design[fraction_name])
        out[body] = values[start] + fraction * (values[end] - values[start])
    return pd.Series(out, name="recomputed_measured_mm")


def com_table(designs: Mapping[str, Design],
              configuration: int = STATIC_CONFIGURATION) -> pd.DataFrame:
    """Table 3.2 beside its recomputation from Table 3.1 and beside the model.

    Columns: body, thesis_measured_mm, recomputed_measured_mm, measured_difference_mm
    (recomputed - thesis), thesis_model_mm, then per design label ``model_<label>_mm``,
    ``model_<label>_difference_pct`` (against the thesis's modelled column) and
    ``ratio_<label>`` (thesis measured / model); last ``thesis_ratio`` (the thesis's own
    measured / modelled).
    """
    thesis = data_files.read_table("table_3_2_com_deflection").set_index("body")
    bodies = list(TABLE_3_2_POINTS)
    first = next(iter(designs.values()))
    recomputed = com_deflections_from_points_mm(measured_point_deflections_mm(), first)
    table = pd.DataFrame({
        "body": bodies,
        "thesis_measured_mm": thesis.loc[bodies, "measured_mm"].to_numpy(float),
        "recomputed_measured_mm": recomputed.loc[bodies].to_numpy(),
    })
    table["measured_difference_mm"] = table["recomputed_measured_mm"] - table["thesis_measured_mm"]
    table["thesis_model_mm"] = thesis.loc[bodies, "modelled_mm"].to_numpy(float)
    for label, design in designs.items():
        model = model_deflections_mm(design, [TABLE_3_2_POINTS[b] for b in bodies],
                                     configuration).to_numpy()
        table[f"model_{label}_mm"] = model
        table[f"model_{label}_difference_pct"] = (model / table["thesis_model_mm"] - 1) * 100
        table[f"ratio_{label}"] = table["thesis_measured_mm"] / model
    table["thesis_ratio"] = table["thesis_measured_mm"] / table["thesis_model_mm"]
    return table


def static_joint_rotations_rad(design: Design,
                               configuration: int = STATIC_CONFIGURATION) -> np.ndarray:
    """The model's static joint rotations ``q = K^-1 J_mic^T F`` [rad] under the force of
    Table 3.1 (12 values, joint-major: Ox, Oy, Oz, Ax, ...)."""
    matrices = evaluate(design, _check_configuration(configuration),
                        force_n=table_3_1_force_n()).matrices
    return (matrices.microscope_jacobian.T @ table_3_1_force_n()) / np.diag(matrices.stiffness)


def joint_contributions_mm(design: Design, points: Sequence[str] = TABLE_3_1_POINTS,
                           configuration: int = STATIC_CONFIGURATION) -> pd.DataFrame:
    """Part of the static z deflection [mm] at each point due to each joint's springs.

    The stiffness matrix is diagonal (one torsional spring per joint axis), so the static
    rotations are ``q_i = (J_mic^T F)_i / K_ii`` and the deflection of a point is the sum
    over the coordinates of ``dp/dq_i q_i``; grouping the three axes of each joint gives a
    (points x joints) table whose rows add up to the deflection (sign kept: magnitude
    positive along the total).
    """
    matrices = evaluate(design, _check_configuration(configuration),
                        force_n=table_3_1_force_n()).matrices
    q = static_joint_rotations_rad(design, configuration)
    rows = {}
    for point in points:
        if point not in POINTS:
            raise ValueError(f"point {point!r} is not a model point; allowed: {list(POINTS)}")
        z_row = matrices.point_jacobians[POINTS.index(point), 2, :] * q
        total = z_row.sum()
        sign = -1.0 if total < 0 else 1.0
        rows[point] = [sign * z_row[3 * j: 3 * j + 3].sum() * 1e3 for j in range(len(JOINTS))]
    return pd.DataFrame.from_dict(rows, orient="index", columns=list(JOINTS))


def scaled_stiffness_design(design: Design, compliance_factors: Mapping[str, float]) -> Design:
    """The design with every spring of each named joint made ``factor`` times softer.

    Parameters
    ----------
    compliance_factors : mapping of joint ("O", "A", "B", "C") -> factor > 0
        The joint's three torsional stiffnesses ``T<joint><axis>`` are divided by it.
    """
    values = {}
    for joint, factor in compliance_factors.items():
        if joint not in JOINTS:
            raise ValueError(f"joint {joint!r} is not one of {JOINTS}")
        factor = _check_positive(f"compliance_factors[{joint!r}]", factor)
        for axis in AXES:
            name = f"T{joint}{axis}"
            values[name] = design[name] / factor
    return design.with_values(values)


def uniform_scaled_design(design: Design, compliance_factor: float) -> Design:
    """The design with all twelve joint stiffnesses divided by ``compliance_factor``."""
    _check_positive("compliance_factor", compliance_factor)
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
        a triangular system: A moves only by joint O, B by O and A, ...).
    joint_first_frequency_hz, joint_damping_ratio : float or None
        First mode of the model with these joint factors (None if a factor is not
        positive, i.e. no softening explains the data).
    joint_play_mrad : dict
        Joint -> the rigid rotation [mrad] that, added to the model's elastic rotation of
        that joint under the static force, gives the same deflections as ``joint_factors``:
        ``(s_j - 1) |q_j|`` with ``q_j`` the joint's three static rotations (play that the
        load takes up would look like this in a single static test).
    dynamic_factor : float
        Uniform compliance factor at which the model's first frequency equals the measured
        one (section 3.1.2: 3.08 Hz in configuration 4).
    model_first_frequency_hz, measured_first_frequency_hz : float
        First frequency of the unscaled model and the measured one [Hz].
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

    @property
    def static_dynamic_ratio(self) -> float:
        """``uniform_factor / dynamic_factor``: 1 if one linear-elastic stand fitted both."""
        return self.uniform_factor / self.dynamic_factor


def compliance_explanation(design: Design,
                           configuration: int = STATIC_CONFIGURATION) -> ComplianceExplanation:
    """Fit joint compliance increases to Table 3.1 and evaluate their first frequency."""
    configuration = _check_configuration(configuration)
    measured = measured_point_deflections_mm().loc[list(TABLE_3_1_POINTS)]
    model = model_deflections_mm(design, TABLE_3_1_POINTS, configuration)
    m, u = measured.to_numpy(), model.to_numpy()
    factor = float(m @ u / (u @ u))
    fitted = pd.Series(factor * u, index=list(TABLE_3_1_POINTS), name="fitted_mm")
    rms = float(np.sqrt(np.mean((m - factor * u) ** 2)))
    uniform = evaluate(uniform_scaled_design(design, factor), configuration)

    contributions = joint_contributions_mm(design, TABLE_3_1_POINTS, configuration)
    joint_values = np.linalg.solve(contributions.to_numpy(), m)
    joint_factors = {j: float(s) for j, s in zip(JOINTS, joint_values)}
    rotations = static_joint_rotations_rad(design, configuration)
    joint_play = {j: float((s - 1) * np.linalg.norm(rotations[3 * k: 3 * k + 3]) * 1e3)
                  for k, (j, s) in enumerate(joint_factors.items())}
    if all(s > 0 for s in joint_values):
        joint = evaluate(scaled_stiffness_design(design, joint_factors), configuration)
        joint_f, joint_z = joint.first_frequency_hz, joint.first_damping_ratio
    else:
        joint_f = joint_z = None

    measured_hz = data_files.scalar(f"measured_first_frequency_config{configuration}_hz") \
        if configuration in (1, 4) else math.nan
    base_hz = evaluate(design, configuration).first_frequency_hz

    def mismatch(log_s: float) -> float:
        return evaluate(uniform_scaled_design(design, math.exp(log_s)),
                        configuration).first_frequency_hz - measured_hz

    dynamic = math.exp(optimize.brentq(mismatch, math.log(0.05), math.log(20.0), xtol=1e-12)) \
        if math.isfinite(measured_hz) else math.nan
    return ComplianceExplanation(
        uniform_factor=factor, uniform_fitted_mm=fitted, uniform_rms_residual_mm=rms,
        uniform_first_frequency_hz=uniform.first_frequency_hz,
        uniform_damping_ratio=uniform.first_damping_ratio,
        joint_factors=joint_factors, joint_first_frequency_hz=joint_f,
        joint_damping_ratio=joint_z, dynamic_factor=dynamic,
        model_first_frequency_hz=base_hz, measured_first_frequency_hz=measured_hz,
        joint_play_mrad=joint_play)


# --------------------------------------------------------------------------------------
# dynamic validation (section 3.1.2)
# --------------------------------------------------------------------------------------
#: Rows of the frequency comparison: (label, configuration, mode number, measured key,
#: thesis-model key) in data/thesis/scalar_results.csv.
FREQUENCY_ROWS = (
    ("first mode", 4, 1, "measured_first_frequency_config4_hz", "first_frequency_config4_hz"),
    ("first mode", 1, 1, "measured_first_frequency_config1_hz", "first_frequency_config1_hz"),
    ("second mode", 4, 2, "measured_second_frequency_config4_hz",
     "model_second_frequency_config4_hz"),
    ("third mode", 4, 3, "measured_third_frequency_config4_hz",
     "model_third_frequency_config4_hz"),
)


def underdamped_frequencies_hz(design: Design, configuration: int) -> np.ndarray:
    """Undamped natural frequencies [Hz] of the model's underdamped modes, ascending."""
    result = evaluate(design, _check_configuration(configuration))
    return result.frequencies_hz[result.damping_ratios < 1]


def frequency_table(design: Design) -> pd.DataFrame:
    """Section 3.1.2's measured and modelled frequencies beside this model.

    Columns: mode, configuration, measured_hz, thesis_model_hz, model_hz,
    thesis_model_error_pct and model_error_pct (each against the measurement), and
    model_vs_thesis_model_pct.
    """
    rows = []
    for label, configuration, mode, measured_key, model_key in FREQUENCY_ROWS:
        measured = data_files.scalar(measured_key)
        thesis_model = data_files.scalar(model_key)
        model = float(underdamped_frequencies_hz(design, configuration)[mode - 1])
        rows.append({"mode": label, "configuration": configuration, "measured_hz": measured,
                     "thesis_model_hz": thesis_model, "model_hz": model,
                     "thesis_model_error_pct": (thesis_model / measured - 1) * 100,
                     "model_error_pct": (model / measured - 1) * 100,
                     "model_vs_thesis_model_pct": (model / thesis_model - 1) * 100})
    return pd.DataFrame(rows)


def damping_table(design: Design) -> pd.DataFrame:
    """First-mode damping ratio and settling time per configuration beside Table 4.12.

    Columns: configuration, thesis_damping_pct, model_damping_pct, damping_difference_pp,
    thesis_settling_time_s (eq. 1.4.1 on Table 4.12), model_settling_time_s.
    """
    thesis = data_files.read_table("table_4_12_initial_performance")
    thesis_ts_table = comparison.thesis_settling_times(thesis)
    rows = []
    for row in thesis.itertuples():
        result = evaluate(design, int(row.configuration))
        thesis_ts = thesis_ts_table.loc[int(row.configuration), "settling_time_s"]
        rows.append({"configuration": int(row.configuration),
                     "thesis_damping_pct": float(row.damping_ratio_pct),
                     "model_damping_pct": result.first_damping_ratio * 100,
                     "damping_difference_pp": result.first_damping_ratio * 100
                     - row.damping_ratio_pct,
                     "thesis_settling_time_s": thesis_ts,
                     "model_settling_time_s": result.settling_time_s})
    return pd.DataFrame(rows)


def dynamic_summary(design: Design) -> dict[str, float]:
    """The section 3.1.2 ranges and means: thesis values and this model's.

    Keys: measured/thesis-model/model damping min and max [%], measured and thesis
    settling time [s], thesis_settling_recomputed_s (eq. 1.4.1 on Table 4.12,
    :func:`comparison.thesis_mean_settling_time`), model_settling_time_s (mean over the six
    configurations, :func:`~microscope_support.dynamics.performance.mean_settling_time_s`).
    """
    damping = damping_table(design)
    return {
        "measured_damping_min_pct": data_files.scalar("measured_damping_ratio_min_pct"),
        "measured_damping_max_pct": data_files.scalar("measured_damping_ratio_max_pct"),
        "thesis_model_damping_min_pct": data_files.scalar("model_damping_ratio_min_pct"),
        "thesis_model_damping_max_pct": data_files.scalar("model_damping_ratio_max_pct"),
        "table_4_12_damping_min_pct": float(damping["thesis_damping_pct"].min()),
        "table_4_12_damping_max_pct": float(damping["thesis_damping_pct"].max()),
        "model_damping_min_pct": float(damping["model_damping_pct"].min()),
        "model_damping_max_pct": float(damping["model_damping_pct"].max()),
        "model_damping_min_configuration": int(damping.loc[damping["model_damping_pct"].idxmin(),
                                                           "configuration"]),
        "model_damping_max_configuration": int(damping.loc[damping["model_damping_pct"].idxmax(),
                                                           "configuration"]),
        "measured_settling_time_s": data_files.scalar("measured_settling_time_s"),
        "thesis_settling_time_s": data_files.scalar("model_settling_time_s"),
        "thesis_settling_recomputed_s": comparison.thesis_mean_settling_time(),
        "model_settling_time_s": mean_settling_time_s(design),
    }


# --------------------------------------------------------------------------------------
# synthetic laser records (Appendix E), made by the model
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LaserSettings:
    """Settings of the synthetic laser sensor and DAQ (SI units).

    Attributes
    ----------
    sampling_hz : float
        DAQ rate [Hz] (Appendix E: 1000).
    resolution_m, noise_std_m, range_m : float
        Quantum, white-noise standard deviation and measuring range [m].
    seed : int
        Seed of the noise.
    equilibrium_in_range_m : float
        Where the microscope's rest position lies inside the measuring range [m]: the
        stand-off (25 mm) minus the start of the window (section 3.1: 22.5 mm) = 2.5 mm.
    """

    sampling_hz: float
    resolution_m: float
    noise_std_m: float
    range_m: float
    seed: int
    equilibrium_in_range_m: float

    @classmethod
    def from_data(cls, **overrides) -> "LaserSettings":
        """Settings from ``data/synthetic_laser.csv`` and section 3.1's stand-off and window."""
        stored = data_files.synthetic_laser_parameters()
        standoff_m = data_files.scalar("laser_standoff_mm") * 1e-3
        start_m = data_files.scalar("laser_window_start_mm") * 1e-3
        values = dict(sampling_hz=stored["sampling_hz"], resolution_m=stored["resolution_m"],
                      noise_std_m=stored["noise_std_m"], range_m=stored["range_m"],
                      seed=int(stored["seed"]), equilibrium_in_range_m=standoff_m - start_m)
        unknown = set(overrides) - set(values)
        if unknown:
            raise ValueError(f"unknown laser settings {sorted(unknown)}; allowed: {sorted(values)}")
        values.update(overrides)
        _check_positive("sampling_hz", values["sampling_hz"])
        return cls(**values)

    def record(self, displacement_m) -> np.ndarray:
        """What the sensor would record for ``displacement_m`` [m] (noise, clipping,
        quantisation: :func:`measurement.synthetic_laser_signal`)."""
        return measurement.synthetic_laser_signal(
            displacement_m, resolution_m=self.resolution_m, noise_std_m=self.noise_std_m,
            seed=self.seed, range_m=self.range_m,
            equilibrium_in_range_m=self.equilibrium_in_range_m)

    def clipped_fraction(self, displacement_m) -> float:
        """Fraction of samples whose noiseless reading lies outside the measuring range
        (where :meth:`record` saturates)."""
        reading = self.equilibrium_in_range_m + np.asarray(displacement_m, float)
        return float(np.mean((reading < 0.0) | (reading > self.range_m)))

    def voltage_v(self, recorded_m) -> np.ndarray:
        """The sensor's analogue output [V] for a recorded displacement: the nominal
        2-10 V over the measuring range (section 3.1), 0.625 mm/V for 5 mm."""
        low = data_files.scalar("laser_output_min_v")
        high = data_files.scalar("laser_output_max_v")
        scale = measurement.sensor_scale_m_per_v(self.range_m, (low, high))
        return low + (self.equilibrium_in_range_m + np.asarray(recorded_m, float)) / scale


@dataclass(frozen=True)
class ReleaseRecord:
    """A SYNTHETIC laser record of the microscope released from the thesis load.

    Attributes
    ----------
    time_s : ndarray
        Sample times from 0 [s] (the load of eq. 2.1.1 ramps from 0 s and is released at
        5-5.01 s).
    model_m : ndarray
        The model's z displacement of the microscope [m] (exact linear response).
    recorded_m : ndarray
        The same through the synthetic sensor (:class:`LaserSettings`) [m].
    release_index : int
        First sample at or after the end of the release (the free decay).
    natural_frequency_hz, damping_ratio : float
        The model's first mode: the truth the estimators should recover.
    frequencies_hz, damping_ratios : ndarray
        All of the model's underdamped modes.
    settings : LaserSettings
    """

    time_s: np.ndarray
    model_m: np.ndarray
    recorded_m: np.ndarray
    release_index: int
    natural_frequency_hz: float
    damping_ratio: float
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    settings: LaserSettings

    @property
    def free_decay_m(self) -> np.ndarray:
        """The recorded free decay after the release [m] (Appendix E's ``y4``, before its
        mean is removed)."""
        return self.recorded_m[self.release_index:]

    @property
    def free_decay_time_s(self) -> np.ndarray:
        """Time from the release [s], ``0, 1/Fs, ...``."""
        n = self.recorded_m.size - self.release_index
        return np.arange(n) / self.settings.sampling_hz


def synthetic_release_record(design: Design, configuration: int = 4,
                             duration_s: float | None = None,
                             settings: LaserSettings | None = None) -> ReleaseRecord:
    """The model's response to the thesis load, recorded by the synthetic laser.

    ``evaluate(design, configuration)`` with the thesis load (eq. 2.1.1) and force, run
    until ``duration_s`` after the release, sampled at the DAQ rate, z displacement of the
    microscope, then :meth:`LaserSettings.record`.

    Parameters
    ----------
    duration_s : float, optional
        Free decay after the release [s], in [2, 120]; default
        ``data/synthetic_laser.csv`` duration_s.
    settings : LaserSettings, optional
        Default :meth:`LaserSettings.from_data`.
    """
    configuration = _check_configuration(configuration)
    settings = LaserSettings.from_data() if settings is None else settings
    if duration_s is None:
        duration_s = data_files.synthetic_laser_parameters()["duration_s"]
    duration_s = float(duration_s)
    if not 2.0 <= duration_s <= 120.0:
        raise ValueError(f"duration_s must be in 2..120 s, got {duration_s!r}")
    release_end_s = data_files.scalar("load_release_end_s")
    dt = 1.0 / settings.sampling_hz
    n_release = int(round(release_end_s / dt))
    n_total = n_release + int(round(duration_s / dt))
    result = evaluate(design, configuration, t_end_s=n_total * dt)
    time_s = np.arange(n_total + 1) * dt
    model = result.response(time_s).displacement[2]
    underdamped = result.damping_ratios < 1
    return ReleaseRecord(time_s=time_s, model_m=model, recorded_m=settings.record(model),
                         release_index=n_release,
                         natural_frequency_hz=result.first_frequency_hz,
                         damping_ratio=result.first_damping_ratio,
                         frequencies_hz=result.frequencies_hz[underdamped],
                         damping_ratios=result.damping_ratios[underdamped],
                         settings=settings)


def _estimate_row(key: str, estimator: str, quantity: str, estimate: float, truth: float,
                  tolerance: float, source: str) -> dict:
    if quantity == "frequency":
        error, unit = (estimate / truth - 1) * 100, "%"
    else:
        error, unit = (estimate - truth) * 100, "pp"
    return {"key": key, "estimator": estimator, "quantity": quantity, "source": source,
            "estimate": estimate if quantity == "frequency" else estimate * 100,
            "truth": truth if quantity == "frequency" else truth * 100,
            "unit": "Hz" if quantity == "frequency" else "%",
            "error": error, "error_unit": unit, "tolerance": tolerance,
            "within_tolerance": bool(abs(error) <= tolerance)}


def dynamic_estimator_table(signal_m, sampling_hz: float, natural_frequency_hz: float,
                            damping_ratio: float, *, padding_factor: int = 8,
                            frequency_tolerance_pct: float = 0.5,
                            damping_tolerance_pp: float = 0.1,
                            n_fit_modes: int = 2) -> pd.DataFrame:
    """What each estimator recovers from a free-decay record, against the known truth.

    Estimators (all on the record with its mean removed, as Appendix E line 73):

    * Appendix E's raw highest spectral bin (lines 95-97), the parabolic and log-parabolic
      interpolations of the peak, and the log-parabolic peak of the record zero-padded
      ``padding_factor`` times;
    * Appendix E's envelope ``B exp(-zeta f t)`` matched by least squares
      (:func:`measurement.appendix_e_envelope_damping`): its ``zeta`` read literally as a
      damping ratio (as the script prints it) and converted (``zeta / 2 pi``);
    * the weighted logarithmic decrement over many cycles (frequency and damping);
    * the least-squares damped-sine fit with one and with ``n_fit_modes`` modes (keys
      ``fit1`` and ``fitn``; the mode nearest the truth is reported).

    Parameters
    ----------
    signal_m : array_like
        Free decay [m].
    natural_frequency_hz, damping_ratio : float
        The truth (the model's first mode).
    frequency_tolerance_pct, damping_tolerance_pp : float
        Tolerances stated in the table (%, percentage points), >= 0.

    Returns
    -------
    pandas.DataFrame
        Columns key (short name for glueing: raw_bin, parabolic, log_parabolic, padded,
        envelope_literal, envelope, logdec, fit1, fitn), estimator, quantity, source
        ("Appendix E ..." or "robust"), estimate, truth, unit (Hz or %), error,
        error_unit (% for frequencies, pp for damping ratios), tolerance, within_tolerance.
    """
    x = np.asarray(signal_m, float)
    fs = _check_positive("sampling_hz", sampling_hz)
    f0 = _check_positive("natural_frequency_hz", natural_frequency_hz)
    z0 = float(damping_ratio)
    if not 0 < z0 < 1:
        raise ValueError(f"damping_ratio must be in (0, 1), got {damping_ratio!r}")
    for name, value in (("frequency_tolerance_pct", frequency_tolerance_pct),
                        ("damping_tolerance_pp", damping_tolerance_pp)):
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    if int(n_fit_modes) != n_fit_modes or not 1 <= n_fit_modes <= 4:
        raise ValueError(f"n_fit_modes must be an integer in 1..4, got {n_fit_modes!r}")
    ft, zt = frequency_tolerance_pct, damping_tolerance_pp
    rows = [
        _estimate_row("raw_bin", "spectrum: highest bin", "frequency",
                      measurement.spectrum_peak_hz(x, fs, "none"), f0, ft,
                      "Appendix E lines 95-97"),
        _estimate_row("parabolic", "spectrum: parabolic peak", "frequency",
                      measurement.spectrum_peak_hz(x, fs, "parabolic"), f0, ft, "robust"),
        _estimate_row("log_parabolic", "spectrum: log-parabolic peak", "frequency",
                      measurement.spectrum_peak_hz(x, fs, "log-parabolic"), f0, ft, "robust"),
        _estimate_row("padded", f"spectrum: log-parabolic, zero-padded x{int(padding_factor)}",
                      "frequency",
                      measurement.spectrum_peak_hz(x, fs, "log-parabolic",
                                                   padding_factor=int(padding_factor)),
                      f0, ft, "robust"),
    ]
    envelope = measurement.appendix_e_envelope_damping(x, fs)
    rows += [
        _estimate_row("envelope_literal", "envelope: script zeta read as damping ratio", "damping",
                      envelope.zeta_script, z0, zt, "Appendix E lines 100-113"),
        _estimate_row("envelope", "envelope: script zeta / 2 pi", "damping",
                      envelope.damping_ratio, z0, zt, "Appendix E, corrected"),
    ]
    decrement = measurement.damping_from_log_decrement(x, fs)
    rows += [
        _estimate_row("logdec", "log decrement", "frequency", decrement.natural_frequency_hz, f0, ft,
                      "robust"),
        _estimate_row("logdec", "log decrement", "damping", decrement.damping_ratio, z0, zt, "robust"),
    ]
    for key, modes in (("fit1", 1), ("fitn", int(n_fit_modes))):
        fit = measurement.fit_damped_sines(x, fs, n_modes=modes)
        k = int(np.argmin(np.abs(fit.natural_frequency_hz - f0)))
        label = f"damped-sine fit, {modes} mode" + ("s" if modes > 1 else "")
        rows += [
            _estimate_row(key, label, "frequency", float(fit.natural_frequency_hz[k]), f0, ft,
                          "robust"),
            _estimate_row(key, label, "damping", float(fit.damping_ratio[k]), z0, zt, "robust"),
        ]
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class StaircaseRecord:
    """A SYNTHETIC laser record of the stepped static loads of Appendix E (lines 28-68).

    Attributes
    ----------
    time_s : ndarray
        Sample times [s].
    load_n : ndarray
        The hung weight [N] (masses 0.2 ... 1.0 kg times g, in steps).
    model_m : ndarray
        The model's z deflection of the microscope [m] (exact dynamic response to the
        hung weights, downwards).
    recorded_m : ndarray
        Through the synthetic laser [m].
    voltage_v : ndarray
        The sensor's analogue output [V] (nominal 2-10 V scale).
    windows : tuple of (int, int)
        Python sample windows ``[start, stop)`` of Appendix E: rest, then one per mass.
    masses_kg, weights_n : ndarray
        The masses and their weights m g [N].
    compliance_m_per_n : float
        The model's static compliance at the microscope in z [m/N] (the truth).
    """

    time_s: np.ndarray
    load_n: np.ndarray
    model_m: np.ndarray
    recorded_m: np.ndarray
    voltage_v: np.ndarray
    windows: tuple
    masses_kg: np.ndarray
    weights_n: np.ndarray
    compliance_m_per_n: float

    @property
    def stiffness_n_per_m(self) -> float:
        """``1 / compliance`` [N/m]: the stiffness the estimators should recover."""
        return 1.0 / self.compliance_m_per_n


def synthetic_staircase_record(design: Design, configuration: int = 4,
                               settings: LaserSettings | None = None) -> StaircaseRecord:
    """The model's response to Appendix E's stepped loads, recorded by the synthetic laser.

    The windows are those of Appendix E lines 29-34 (rest 1-4500, then one per mass of
    200 ... 1000 g). Each 200 g mass is hung with a cubic (Adams STEP) ramp of
    :data:`STAIRCASE_RAMP_S` starting :data:`STAIRCASE_RAMP_DELAY_S` after the end of the
    previous window, as a downward force at the microscope; the model's exact response to
    this load (all modes) is sampled at the DAQ rate and recorded by the synthetic sensor.
    """
    configuration = _check_configuration(configuration)
    settings = LaserSettings.from_data() if settings is None else settings
    fs = settings.sampling_hz
    windows = tuple(measurement.appendix_e_window(b, e)
                    for b, e in measurement.APPENDIX_E_MATLAB_WINDOWS)
    masses = np.asarray(measurement.APPENDIX_E_MASSES_KG, float)
    weights = measurement.weight_n(masses)
    steps = np.diff(np.concatenate([[0.0], weights]))
    terms = []
    for (_, previous_stop), (next_start, _), step in zip(windows[:-1], windows[1:], steps):
        start_s = previous_stop / fs + STAIRCASE_RAMP_DELAY_S
        end_s = start_s + STAIRCASE_RAMP_S
        if end_s >= next_start / fs:
            raise ValueError("the staircase ramp does not fit between Appendix E's windows")
        terms.append((1.0, start_s, 0.0, end_s, float(step)))
    load = StepLoad(tuple(terms))
    n = windows[-1][1] + int(round(STAIRCASE_TAIL_S * fs))
    time_s = np.arange(n) / fs
    down = np.array([0.0, 0.0, -1.0])
    result = evaluate(design, configuration, force_n=down, load=load, t_end_s=time_s[-1])
    model = -result.response(time_s).displacement[2]          # downwards positive
    compliance = -float(result.static_deflections_mm.loc["Microscope", "z"]) * 1e-3
    recorded = settings.record(model)
    return StaircaseRecord(time_s=time_s, load_n=load(time_s), model_m=model,
                           recorded_m=recorded, voltage_v=settings.voltage_v(recorded),
                           windows=windows, masses_kg=masses, weights_n=weights,
                           compliance_m_per_n=compliance)


def stiffness_estimator_table(record: StaircaseRecord,
                              tolerance_pct: float = 0.5) -> pd.DataFrame:
    """Static stiffness from the synthetic staircase by Appendix E's way and the robust one.

    Rows: Appendix E as written (voltages converted with ``C_disp = 5/8.29`` mm/V and
    offset 1.9115 V, loads typed as 2 ... 10 N; ``kmean`` and ``kmean2``), then the same
    with the true weights m g, then with the nominal sensor scale and true weights
    (``kmean`` and the least-squares line). Columns estimator, conversion, loads,
    estimate_n_per_m, truth_n_per_m, error_pct, tolerance_pct, within_tolerance.
    """
    if not (math.isfinite(tolerance_pct) and tolerance_pct >= 0):
        raise ValueError(f"tolerance_pct must be a finite number >= 0, got {tolerance_pct!r}")
    rest, *load_windows = record.windows
    script_m = measurement.appendix_e_volts_to_displacement_m(record.voltage_v)
    typed = np.asarray(measurement.APPENDIX_E_LOADS_N, float)
    truth = record.stiffness_n_per_m
    runs = {
        ("C_disp = 5/8.29 mm/V", "typed 2..10 N"): measurement.stiffness_from_stepped_loads(
            script_m, rest, load_windows, typed),
        ("C_disp = 5/8.29 mm/V", "weights m g"): measurement.stiffness_from_stepped_loads(
            script_m, rest, load_windows, record.weights_n),
        ("nominal 0.625 mm/V", "weights m g"): measurement.stiffness_from_stepped_loads(
            record.recorded_m, rest, load_windows, record.weights_n),
    }
    rows = []

    def add(key, name, conversion, loads, value):
        error = (value / truth - 1) * 100
        rows.append({"key": key, "estimator": name, "conversion": conversion, "loads": loads,
                     "estimate_n_per_m": value, "truth_n_per_m": truth, "error_pct": error,
                     "tolerance_pct": tolerance_pct,
                     "within_tolerance": bool(abs(error) <= tolerance_pct)})

    for prefix, ((conversion, loads), run) in zip(("script", "script_weights", "nominal"),
                                                  runs.items()):
        add(f"{prefix}_kmean", "kmean (mean of per-step k)", conversion, loads,
            run.mean_stiffness_n_per_m)
        if prefix == "script":
            add(f"{prefix}_kmean2", "kmean2 (1 / mean compliance)", conversion, loads,
                run.mean_compliance_stiffness_n_per_m)
        add(f"{prefix}_ls", "least-squares line", conversion, loads,
            run.least_squares_stiffness_n_per_m)
    table = pd.DataFrame(rows)
    table.attrs["least_squares_offset_m"] = runs[("nominal 0.625 mm/V", "weights m g")] \
        .least_squares_offset_m
    return table


# --------------------------------------------------------------------------------------
# the FUMU Arm test module (section 3.2)
# --------------------------------------------------------------------------------------
def linear_link_modes(parameters: fumu.FumuParameters) -> tuple[float, float]:
    """Undamped natural frequency [Hz] and damping ratio of the linearised single link.

    Eigenvalues of ``[[0, 1], [-k_eff/J, -c/J]]`` (eq. 3.2.2 linearised about rest).
    """
    k = parameters.effective_stiffness_nm_per_rad
    j = parameters.inertia_about_pivot_kg_m2
    c = parameters.damping_nms_per_rad
    lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-k / j, -c / j]]))
    lam = lam[np.argmax(lam.imag)]
    return float(abs(lam) / (2 * np.pi)), float(-lam.real / abs(lam))


def fumu_method_table(duration_s: float | None = None,
                      settings: LaserSettings | None = None) -> pd.DataFrame:
    """Section 3.2: the FUMU measurement beside the analytical, numerical and Adams models.

    Rows: the measurement (Table 3.3), eq. 3.2.1 with the 26.8 kg reading, the linearised
    link (eigenvalues), eq. 3.2.2 integrated (damped-sine fit of the exact record, and of
    the record through the SYNTHETIC laser), the thesis's Matlab result as printed, and the
    Adams listing. Columns key (measurement, eq_3_2_1, linear, eq_3_2_2_exact,
    eq_3_2_2_laser_fit, eq_3_2_2_laser_logdec, matlab_printed, adams), method, source,
    frequency_hz, damping_pct,
    frequency_error_pct (against the measured 5.35 Hz), damping_error_pp.
    """
    settings = LaserSettings.from_data() if settings is None else settings
    if duration_s is None:
        duration_s = data_files.synthetic_laser_parameters()["duration_s"]
    table = fumu.table_3_3()
    parameters = fumu.FumuParameters.from_table_3_3()
    simulation = fumu.simulate_eq_3_2_2(parameters, duration_s=float(duration_s),
                                        sampling_hz=settings.sampling_hz)
    exact_fit = measurement.fit_damped_sines(simulation.tip_deflection_m, settings.sampling_hz)
    recorded = fumu.estimate_from_record(settings.record(simulation.tip_deflection_m),
                                         settings.sampling_hz)
    linear_hz, linear_zeta = linear_link_modes(parameters)
    adams = data_files.read_table("section_3_2_fumu_mode_listing").iloc[0]
    measured_hz, measured_pct = table["f_n"], table["zeta"]
    rows = [
        ("measurement", "measurement", "Table 3.3", measured_hz, measured_pct),
        ("eq_3_2_1", f"eq. 3.2.1 (end mass {table['M_first_row']:g} kg)", "this book",
         fumu.natural_frequency_eq_3_2_1_hz(table["M_first_row"], table["m_arm"], table["L"],
                                            table["k_transl"]), math.nan),
        ("linear", "linearised link (eigenvalues; damping ratio is an input)", "this book",
         linear_hz, linear_zeta * 100),
        ("eq_3_2_2_exact", "eq. 3.2.2 integrated, fit of the exact record", "this book",
         float(exact_fit.natural_frequency_hz[0]), float(exact_fit.damping_ratio[0]) * 100),
        ("eq_3_2_2_laser_fit", "eq. 3.2.2 integrated, SYNTHETIC laser record, fit", "this book",
         recorded.fit_natural_frequency_hz, recorded.fit_damping_ratio * 100),
        ("eq_3_2_2_laser_logdec", "eq. 3.2.2 integrated, SYNTHETIC laser record, log decrement",
         "this book", recorded.log_decrement_natural_frequency_hz,
         recorded.log_decrement_damping_ratio * 100),
        ("matlab_printed", "Matlab ODE45 (as printed)", "section 3.2",
         data_files.scalar("fumu_matlab_frequency_hz"),
         data_files.scalar("fumu_matlab_damping_ratio_pct")),
        ("adams", "Adams", "section 3.2 listing", float(adams["undamped_natural_frequency_hz"]),
         float(adams["damping_ratio"]) * 100),
    ]
    out = pd.DataFrame(rows, columns=["key", "method", "source", "frequency_hz", "damping_pct"])
    out["frequency_error_pct"] = (out["frequency_hz"] / measured_hz - 1) * 100
    out["damping_error_pp"] = out["damping_pct"] - measured_pct
    return out


def fumu_reading_table() -> pd.DataFrame:
    """Candidate readings of the garbled Table 3.3 and the frequency each gives.

    :func:`fumu.table_3_3_readings` (three end masses x three gravity forms) with the
    difference to the printed 5.35 Hz and whether it rounds to it (to the printed two
    decimals).
    """
    printed = fumu.table_3_3()["f_n"]
    table = pd.DataFrame(fumu.table_3_3_readings())
    table["difference_hz"] = table["natural_frequency_hz"] - printed
    table["rounds_to_printed"] = np.round(table["natural_frequency_hz"], 2) == round(printed, 2)
    return table


def end_mass_interval_kg(decimals: int = 2) -> tuple[float, float]:
    """End masses [kg] for which eq. 3.2.1 rounds to Table 3.3's printed f_n.

    Solves eq. 3.2.1 for f_n -+ half a unit of the last printed decimal (the frequency
    falls with the end mass).
    """
    if int(decimals) != decimals or not 0 <= decimals <= 6:
        raise ValueError(f"decimals must be an integer in 0..6, got {decimals!r}")
    table = fumu.table_3_3()
    half = 0.5 * 10.0 ** (-decimals)

    def mass_for(frequency_hz: float) -> float:
        return optimize.brentq(
            lambda m: fumu.natural_frequency_eq_3_2_1_hz(m, table["m_arm"], table["L"],
                                                         table["k_transl"]) - frequency_hz,
            1.0, 200.0, xtol=1e-12)

    return mass_for(table["f_n"] + half), mass_for(table["f_n"] - half)


# --------------------------------------------------------------------------------------
# errata of chapter 3 and Appendix E, recomputed
# --------------------------------------------------------------------------------------
def errata_values(record_length: int | None = None) -> dict[str, float]:
    """The recomputed value behind each chapter 3 / Appendix E erratum (see the module
    docstring of :mod:`measurement` and the data notes).

    Parameters
    ----------
    record_length : int, optional
        Length L of a free-decay record (for the Appendix E index ``L/2+1`` and the
        time-axis stretch ``L/(L-1)``); default 12 s at 1 kHz after the release plus one
        sample, as :func:`synthetic_release_record` makes it.

    Returns
    -------
    dict of str to float
        Keys (units in the names): dac_levels, resolution_um,
        resolution_bipolar_um, resolution_thesis_um, cdisp_mm_per_v,
        cdisp_script_mm_per_v, cdisp_stiffness_bias_pct, cdisp_displacement_bias_pct,
        offset_difference_v, load_bias_pct, envelope_zeta_pct, envelope_zeta_config4_script,
        matlab_half_index, time_axis_stretch_pct, support_midpoint_mm,
        support_printed_mm, microscope_minus_d_mm, d_beyond_half_range_mm,
        standoff_margin_section_3_1_mm, standoff_margin_appendix_d_mm, fumu_matlab_hz,
        fumu_m_end_hz, fumu_k_rot_nm_per_rad, fumu_end_mass_low_kg, fumu_end_mass_high_kg.
    """
    laser = data_files.synthetic_laser_parameters()
    if record_length is None:
        record_length = int(round(laser["duration_s"] * laser["sampling_hz"])) + 1
    if int(record_length) != record_length or record_length < 2:
        raise ValueError(f"record_length must be an integer >= 2, got {record_length!r}")
    range_m = data_files.scalar("laser_range_mm") * 1e-3
    output_v = (data_files.scalar("laser_output_min_v"), data_files.scalar("laser_output_max_v"))
    levels = measurement.daq_levels(12)
    nominal = measurement.sensor_scale_m_per_v(range_m, output_v)
    script = data_files.scalar("laser_calibration_mm_per_v") * 1e-3
    points = measured_point_deflections_mm()
    support_midpoint = 0.5 * (points["A"] + points["B"])
    com = data_files.read_table("table_3_2_com_deflection").set_index("body")
    standoff = data_files.scalar("laser_standoff_mm")
    window = (data_files.scalar("laser_window_start_mm"), data_files.scalar("laser_window_end_mm"))
    table = fumu.table_3_3()
    parameters = fumu.FumuParameters.from_table_3_3()
    simulation = fumu.simulate_eq_3_2_2(parameters, duration_s=laser["duration_s"],
                                        sampling_hz=laser["sampling_hz"])
    low_kg, high_kg = end_mass_interval_kg()
    return {
        "dac_levels": float(levels),
        "resolution_um": measurement.laser_resolution_m(
            range_m, output_v, levels, (0.0, 10.0)) * 1e6,
        "resolution_bipolar_um": measurement.laser_resolution_m(
            range_m, output_v, levels, (-10.0, 10.0)) * 1e6,
        "resolution_thesis_um": measurement.laser_resolution_m(
            range_m, output_v, data_files.scalar("daq_levels_0_to_10v"), (0.0, 10.0)) * 1e6,
        "cdisp_mm_per_v": nominal * 1e3,
        "cdisp_script_mm_per_v": script * 1e3,
        "cdisp_stiffness_bias_pct": (nominal / script - 1) * 100,
        "cdisp_displacement_bias_pct": (script / nominal - 1) * 100,
        "offset_difference_v": data_files.scalar("laser_offset_v") - output_v[0],
        "load_bias_pct": float(np.mean(measurement.appendix_e_load_bias()) * 100),
        "envelope_zeta_pct": measurement.damping_ratio_from_appendix_e_zeta(
            measurement.APPENDIX_E_ZETA_SCRIPT) * 100,
        "envelope_zeta_config4_script": measurement.appendix_e_zeta_matching_decay(
            data_files.scalar("damping_ratio_config4_pct") / 100),
        "matlab_half_index": record_length / 2 + 1,
        "time_axis_stretch_pct": (record_length / (record_length - 1) - 1) * 100,
        "support_midpoint_mm": float(support_midpoint),
        "support_printed_mm": float(com.loc["Support", "measured_mm"]),
        "microscope_minus_d_mm": float(com.loc["Microscope", "measured_mm"] - points["D"]),
        "d_beyond_half_range_mm": float(points["D"] - data_files.scalar("laser_range_mm") / 2),
        "standoff_margin_section_3_1_mm": float(min(standoff - window[0], window[1] - standoff)),
        "standoff_margin_appendix_d_mm": float(min(standoff - APPENDIX_D_RANGE_MM[0],
                                                   APPENDIX_D_RANGE_MM[1] - standoff)),
        "fumu_matlab_hz": float(measurement.fit_damped_sines(
            simulation.tip_deflection_m, laser["sampling_hz"]).natural_frequency_hz[0]),
        "fumu_m_end_hz": fumu.natural_frequency_eq_3_2_1_hz(
            table["M_end"], table["m_arm"], table["L"], table["k_transl"]),
        "fumu_k_rot_nm_per_rad": parameters.rotational_stiffness_nm_per_rad,
        "fumu_end_mass_low_kg": low_kg,
        "fumu_end_mass_high_kg": high_kg,
    }


def errata_table(values: Mapping[str, float] | None = None) -> pd.DataFrame:
    """The chapter 3 / Appendix E errata: where, what is printed, what follows.

    Parameters
    ----------
    values : mapping, optional
        :func:`errata_values` (computed if not given).

    Returns
    -------
    pandas.DataFrame
        Columns key (the :func:`errata_values` key; the notebook glues it as
        ``erratum_<key>``), location, printed, recomputed, unit, note.
    """
    v = errata_values() if values is None else values
    s = data_files.scalar
    table_3_3 = fumu.table_3_3()
    points = measured_point_deflections_mm()
    rows = [
        ("dac_levels", "section 3.1", s("daq_levels_0_to_10v"), v["dac_levels"], "levels",
         "'2000 bits' for a 12-bit DAQ: 2**12 levels"),
        ("resolution_um", "section 3.1", s("laser_resolution_um"),
         v["resolution_um"], "um", "4096 levels over a 0-10 V input"),
        ("resolution_bipolar_um", "section 3.1", s("laser_resolution_um"),
         v["resolution_bipolar_um"], "um", "4096 levels over a -10..+10 V input"),
        ("standoff_margin_appendix_d_mm", "section 3.1 / Appendix D",
         v["standoff_margin_section_3_1_mm"], v["standoff_margin_appendix_d_mm"], "mm",
         "margin of the 25 mm stand-off to the range ends: section 3.1's 22.5-27.5 mm "
         "window vs the datasheet's 20-25 mm"),
        ("d_beyond_half_range_mm", "Table 3.1 / section 3.1", points["D"],
         v["d_beyond_half_range_mm"], "mm",
         "Table 3.1's deflection at D exceeds the half range (sensor at mid-range) by this"),
        ("cdisp_stiffness_bias_pct", "Appendix E line 17", v["cdisp_script_mm_per_v"],
         v["cdisp_stiffness_bias_pct"], "%",
         "C_disp = 5/8.29 mm/V vs 5 mm / 8 V = 0.625 mm/V: stiffness bias"),
        ("offset_difference_v", "Appendix E line 18", s("laser_offset_v"),
         v["offset_difference_v"], "V", "offset 1.9115 V vs the nominal 2 V output start"),
        ("load_bias_pct", "Appendix E lines 44, 67", measurement.APPENDIX_E_LOADS_N[0],
         v["load_bias_pct"], "%", "loads typed 2..10 N for 0.2..1.0 kg (1.962..9.81 N)"),
        ("envelope_zeta_pct", "Appendix E lines 106-108", measurement.APPENDIX_E_ZETA_SCRIPT,
         v["envelope_zeta_pct"], "%",
         "zeta multiplies the peak frequency in Hz: a damping ratio of zeta/2pi"),
        ("matlab_half_index", "Appendix E line 85", math.nan, v["matlab_half_index"], "1",
         "P2(1:L/2+1) is not an integer index for an odd record length L"),
        ("time_axis_stretch_pct", "Appendix E lines 22, 76", math.nan,
         v["time_axis_stretch_pct"], "%", "linspace(0, L/1000, L) has the step L/(1000(L-1))"),
        ("support_midpoint_mm", "Table 3.2", v["support_printed_mm"],
         v["support_midpoint_mm"], "mm", "CoM Support: midpoint of A and B of Table 3.1"),
        ("microscope_minus_d_mm", "Table 3.2", float(
            data_files.read_table("table_3_2_com_deflection").set_index("body")
            .loc["Microscope", "measured_mm"]), v["microscope_minus_d_mm"], "mm",
         "CoM Microscope (at D) minus Table 3.1's D"),
        ("fumu_matlab_hz", "section 3.2", s("fumu_matlab_frequency_hz"), v["fumu_matlab_hz"],
         "Hz", "eq. 3.2.2 integrated: the printed 3.35 Hz reads as 5.35 Hz"),
        ("fumu_m_end_hz", "Table 3.3", table_3_3["f_n"], v["fumu_m_end_hz"], "Hz",
         "eq. 3.2.1 with the printed M_end = 20.0 kg; 26.8 kg (garbled first row) gives f_n"),
        ("fumu_k_rot_nm_per_rad", "Table 3.3", table_3_3["k_rot"], v["fumu_k_rot_nm_per_rad"],
         "N m/rad", "k_rot = k_transl L^2"),
    ]
    return pd.DataFrame(rows, columns=["key", "location", "printed", "recomputed", "unit",
                                       "note"])
