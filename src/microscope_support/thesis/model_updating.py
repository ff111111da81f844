"""Model updating: fit what the thesis does not state to what its Adams model produced.

Quantities the text leaves open decide the higher modes and the microscope's
deflection (book/model-readings.md):

- ``mic_offset`` [m]: how far below point D the microscope's centre of mass sits. The
  text puts it at D (section 4.1.5), but the modelled deflection at the microscope
  (1.22 mm, Table 3.2) exceeds what D gives while the Yoke's (0.94 mm) is matched.
- the microscope's effective rotary inertia: ``Imic`` [kg m^2] about the vertical and the
  ratios ``mic_inertia_ratio_x``, ``mic_inertia_ratio_z`` of its horizontal principal
  inertias to it. Table 2.2 gives a sphere of 0.1, but Adams's mode 7 (100.6 Hz, 98.5 %
  damping, the Yoke and microscope turning about the vertical against TCy/zCy) implies
  about 0.01 about the vertical, Figure 4.11 shows Imic has no effect, and modes 4 and 8
  (the Yoke swinging about C) need more inertia about the horizontal axes.

:func:`fit_updated_reading` fits them by least squares to the section 2.2 listing
(frequencies and damping ratios of all 12 modes, paired by nearest eigenvalue),
Table 4.12 (first frequency and damping in six configurations) and the two modelled
static deflections of the microscope (1.22 mm and 1.02 mm), read at point D where the
microscope is mounted. The result is stored in ``data/model_readings.csv`` as the
"updated" reading, marked fitted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import least_squares, linear_sum_assignment

from microscope_support import data_files
from microscope_support._docstrings import COMMON_ENTRIES, shared_entries
from microscope_support.design import Design, load_design
from microscope_support.dynamics import analysis
from microscope_support.dynamics.evaluation import evaluate

__all__ = [
    "FITTED_NAMES",
    "pair_modes",
    "listing_comparison",
    "unpaired_model_modes",
    "configuration_comparison",
    "static_deflection_at_d_mm",
    "FitResult",
    "fit_updated_reading",
]

_documented = shared_entries(
    **COMMON_ENTRIES, configuration="configuration : int\n    A configuration of Table 2.1 (default 1, the listing's)."
)

FITTED_NAMES = ("mic_offset", "Imic", "mic_inertia_ratio_x", "mic_inertia_ratio_z")
# Fit parameters: offset [m], Imic [kg m^2], ratio_x, and t in [0, 1] placing ratio_z
# between |ratio_x - 1| and ratio_x + 1, so the triangle inequality holds throughout.
_LOWER = (0.0, 1e-4, 0.05, 0.0)
_UPPER = (0.3, 1.0, 40.0, 1.0)


def _fitted_values(p) -> dict:
    offset, imic, ratio_x, t = p
    low, high = abs(ratio_x - 1), ratio_x + 1
    return dict(zip(FITTED_NAMES, (offset, imic, ratio_x, low + t * (high - low))))


def pair_modes(model_eigenvalues_hz: np.ndarray, reference_eigenvalues_hz: np.ndarray) -> np.ndarray:
    """Index of the model mode paired with each reference mode, -1 where none is left.

    Pairs minimise the total distance |log(lambda_model / lambda_ref)| between the
    eigenvalues (upper half-plane, in Hz), so that a mode is compared with its own
    counterpart even when the listing order (by damped frequency) differs. With fewer
    model modes than reference modes (a design with overdamped modes) the reference modes
    farthest from every model mode stay unpaired (-1).

    Parameters
    ----------
    model_eigenvalues_hz : array
        The model's eigenvalues in the upper half-plane [Hz] (complex).
    reference_eigenvalues_hz : array
        The reference (Adams) eigenvalues, likewise [Hz].
    """
    model = np.asarray(model_eigenvalues_hz)
    ref = np.asarray(reference_eigenvalues_hz)
    paired = np.full(ref.shape[0], -1, dtype=int)
    if model.size == 0 or ref.size == 0:
        return paired
    cost = np.abs(np.log(model[None, :] / ref[:, None]))
    rows, cols = linear_sum_assignment(cost)
    paired[rows] = cols
    return paired


def _listing_modes(design: Design, configuration: int = 1):
    """(Adams listing, the model's underdamped eigenvalues [Hz, upper half-plane], the index
    of the one paired with each Adams mode or -1, the model's overdamped modes).

    Only underdamped modes are paired: every mode Adams lists for the thesis's design is
    underdamped, and an overdamped mode has no damped frequency. The overdamped modes
    (:func:`analysis.modal_properties`) are returned as a frame (frequency_hz, damping_pct,
    model_mode: the number in ascending undamped frequency).
    """
    listing = data_files.read_table("section_2_2_mode_listing_config1")
    result = evaluate(design, configuration)
    lam = result.eigenvalues
    lam = lam[lam.imag > 0] / (2 * np.pi)
    ref = listing["real_hz"].to_numpy() + 1j * listing["imag_hz"].to_numpy()
    paired = pair_modes(lam, ref)
    f, z, _, _ = analysis.modal_properties(result.eigenvalues)
    over = np.flatnonzero(z >= 1)
    overdamped = pd.DataFrame({"model_mode": over + 1, "frequency_hz": f[over], "damping_pct": z[over] * 100})
    return listing, lam, paired, overdamped


@_documented
def listing_comparison(design: Design, configuration: int = 1) -> pd.DataFrame:
    """The model's modes beside the Adams listing of section 2.2 (configuration 1).

    One row per Adams mode, paired by nearest eigenvalue (:func:`pair_modes`). Columns:
    mode (Adams's number), adams_frequency_hz, model_frequency_hz,
    frequency_difference_pct, adams_damping_pct, model_damping_pct, damping_difference_pp;
    the model's columns are NaN for an Adams mode without an underdamped counterpart (a
    design with overdamped modes: see :func:`unpaired_model_modes`).

    Parameters
    ----------
    %(design)s
    %(configuration)s
    """
    listing, lam, paired, _ = _listing_modes(design, configuration)
    model = np.where(paired >= 0, lam[np.maximum(paired, 0)] if lam.size else np.nan, np.nan)
    f_model = np.abs(model)
    z_model = -model.real / np.abs(model) * 100
    f_ref = listing["undamped_natural_frequency_hz"].to_numpy()
    z_ref = listing["damping_ratio"].to_numpy() * 100
    return pd.DataFrame(
        {
            "mode": listing["mode"].to_numpy(),
            "adams_frequency_hz": f_ref,
            "model_frequency_hz": f_model,
            "frequency_difference_pct": (f_model / f_ref - 1) * 100,
            "adams_damping_pct": z_ref,
            "model_damping_pct": z_model,
            "damping_difference_pp": z_model - z_ref,
        }
    )


@_documented
def unpaired_model_modes(design: Design, configuration: int = 1) -> pd.DataFrame:
    """The model's modes that no Adams mode of section 2.2 is paired with (none for the
    thesis's design; an overdamped mode of a what-if design, for example).

    Columns: model_mode (number in ascending undamped frequency, as
    ``Result.frequencies_hz``), model_frequency_hz, model_damping_pct (>= 100 for an
    overdamped mode), overdamped (bool); ascending frequency.

    Parameters
    ----------
    %(design)s
    %(configuration)s
    """
    _, lam, paired, overdamped = _listing_modes(design, configuration)
    left = np.setdiff1d(np.arange(lam.size), paired[paired >= 0])
    f_all = np.sort(np.concatenate([np.abs(lam), overdamped["frequency_hz"].to_numpy()]))
    rows = [
        {
            "model_frequency_hz": float(np.abs(lam[k])),
            "model_damping_pct": float(-lam[k].real / np.abs(lam[k]) * 100),
            "overdamped": False,
        }
        for k in left
    ]
    rows += [
        {"model_frequency_hz": float(row.frequency_hz), "model_damping_pct": float(row.damping_pct), "overdamped": True}
        for row in overdamped.itertuples()
    ]
    frame = pd.DataFrame(rows, columns=["model_frequency_hz", "model_damping_pct", "overdamped"])
    frame.insert(0, "model_mode", [int(np.argmin(np.abs(f_all - f))) + 1 for f in frame["model_frequency_hz"]])
    return frame.sort_values("model_frequency_hz", ignore_index=True)


@_documented
def configuration_comparison(design: Design, table: str = "table_4_12_initial_performance") -> pd.DataFrame:
    """First natural frequency and damping ratio per configuration beside a thesis table.

    Parameters
    ----------
    %(design)s
    table : str
        A ``data/thesis`` table of first frequencies and damping ratios per configuration.
    """
    thesis = data_files.read_table(table)
    rows = []
    for row in thesis.itertuples():
        r = evaluate(design, int(row.configuration))
        rows.append(
            {
                "configuration": int(row.configuration),
                "thesis_frequency_hz": row.first_frequency_hz,
                "model_frequency_hz": r.first_frequency_hz,
                "frequency_difference_pct": (r.first_frequency_hz / row.first_frequency_hz - 1) * 100,
                "thesis_damping_pct": row.damping_ratio_pct,
                "model_damping_pct": r.first_damping_ratio * 100,
                "damping_difference_pp": r.first_damping_ratio * 100 - row.damping_ratio_pct,
            }
        )
    return pd.DataFrame(rows)


@_documented
def static_deflection_at_d_mm(design: Design, configuration) -> float:
    """Static deflection [mm] of point D along the force (Fx, Fy, Fz at the microscope).

    Parameters
    ----------
    %(design)s
    %(configuration_or_angles)s
    """
    return float(evaluate(design, configuration).static_deflections_mm.loc["D", "along_force"])


def _residuals(p, base: Design) -> np.ndarray:
    design = base.with_values(_fitted_values(p))
    listing = listing_comparison(design)
    configs = configuration_comparison(design)
    # The thesis's "static displacement of the microscope" is read at point D, where the
    # microscope is mounted (with the mass at D, as the text has it, the two coincide).
    static4 = static_deflection_at_d_mm(design, 4)
    static1 = static_deflection_at_d_mm(design, 1)
    # Weights: 1 % in frequency ~ 0.5 percentage point in damping ~ 1 % in deflection;
    # Table 4.12's six first modes count twice (the book's acceptance is set on them).
    return np.concatenate(
        [
            np.log1p(listing["frequency_difference_pct"].to_numpy() / 100) * 100,
            listing["damping_difference_pp"].to_numpy() / 0.5,
            2 * np.log1p(configs["frequency_difference_pct"].to_numpy() / 100) * 100,
            2 * configs["damping_difference_pp"].to_numpy() / 0.5,
            [
                (static4 / data_files.scalar("static_deflection_config4_mm") - 1) * 100,
                (static1 / data_files.scalar("static_deflection_config1_mm") - 1) * 100,
            ],
        ]
    )


@dataclass(frozen=True)
class FitResult:
    """The fit of the updated reading (:func:`fit_updated_reading`).

    Parameters
    ----------
    values : dict
        Fitted name -> value (SI units).
    cost : float
        Half the sum of squared weighted residuals at the fit.
    initial_cost : float
        The same for the literal reading.
    """

    values: dict  #: fitted name -> value (SI)
    cost: float  #: half the sum of squared weighted residuals
    initial_cost: float  #: the same for the literal reading


def fit_updated_reading(start=(0.05, 0.012, 3.0, 0.95)) -> FitResult:
    """Least-squares fit of ``FITTED_NAMES`` (see the module docstring).

    Parameters
    ----------
    start : sequence of 4 float
        Start of the fit: offset [m], Imic [kg m^2], ratio_x and the placement t of ratio_z in [0, 1].
    """
    base = load_design("literal")
    sol = least_squares(
        _residuals, np.asarray(start, float), args=(base,), bounds=(_LOWER, _UPPER), x_scale=(0.01, 0.01, 1.0, 0.1)
    )
    literal = (base["mic_offset"], base["Imic"], 1.0, 0.5)  # the sphere: ratios 1 and 1
    initial = 0.5 * float(np.sum(_residuals(literal, base) ** 2))
    values = {k: float(v) for k, v in _fitted_values(sol.x).items()}
    return FitResult(values, float(sol.cost), initial)
