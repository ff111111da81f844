"""The objective S of eq. 2.1.2 from only the output times it sums.

One implementation of S for one evaluated design (:func:`release_objective_s_mm`, what
``Result.objective_s_mm`` returns) and for a block of designs (:func:`batch_objective_s_mm`,
what the batch engine uses). Below :mod:`~microscope_support.dynamics.evaluation` and
:mod:`~microscope_support.dynamics.engine` in the import graph (it needs only
:mod:`~microscope_support.dynamics.analysis` and :mod:`~microscope_support.dynamics.metrics`).
"""

from __future__ import annotations

import numpy as np

from microscope_support.dynamics import analysis, metrics

__all__ = ["objective_window_times", "release_objective_s_mm", "batch_objective_s_mm"]


def objective_window_times(t_end_s: float = 20.0, t_step_s: float = 0.02) -> np.ndarray:
    """The output times eq. 2.1.2 sums over: the last N = 3/4 t_end / t_step of the grid
    0, t_step, ..., t_end [s] (see :func:`~microscope_support.dynamics.metrics.objective_s`).

    Parameters
    ----------
    t_end_s : float
        End of the simulation [s] (20 s in the thesis).
    t_step_s : float
        Output step [s] (0.02 s).
    """
    n_window = int(round(0.75 * t_end_s / t_step_s))
    n_grid = int(round(t_end_s / t_step_s))
    return np.linspace(0.0, n_grid * t_step_s, n_grid + 1)[-n_window:]


def release_objective_s_mm(result) -> float:
    """S of eq. 2.1.2 [mm] of an :func:`~microscope_support.dynamics.evaluation.evaluate`
    result, computed with only what S needs.

    The exact response (modal superposition, no time stepping) is evaluated at the N output
    times S sums (:func:`objective_window_times`) and only for the velocity S uses (along
    the force, or the three components for ``velocity_measure="magnitude"``), instead of
    the full x, y, z response on the whole grid. Equal to ``result.objective_s_mm`` up to
    rounding (``tests/test_engine.py``: 1e-12 relative); it saves the quarter of the grid
    before the window and two of the three velocity components (about a fifth of the cost of
    S; the eigendecomposition is the rest).

    Parameters
    ----------
    result : Result
        An evaluated design.
    """
    m = result.matrices
    time_s = objective_window_times(result.t_end_s, result.t_step_s)
    if result.velocity_measure == "magnitude":
        output = m.microscope_jacobian
    else:
        output = (result.force_direction @ m.microscope_jacobian)[None, :]
    response = analysis.load_response(
        m.mass, m.damping, m.stiffness, m.microscope_jacobian.T @ result.force_n, output, result.load, time_s
    )
    if result.velocity_measure == "magnitude":
        velocity = np.linalg.norm(response.velocity, axis=0)
    else:
        velocity = response.velocity[0]
    return metrics.objective_s(time_s, velocity, result.t_end_s, result.t_step_s) * 1e3


def batch_objective_s_mm(
    lam, vec, mass, load_vector, output_row, load, t_end_s: float = 20.0, t_step_s: float = 0.02
) -> np.ndarray:
    """S of eq. 2.1.2 [mm] for a block of n designs.

    Parameters
    ----------
    lam, vec : (n, 2d) and (n, 2d, 2d) arrays
        Eigenvalues and eigenvectors of each design's state matrix.
    mass : (n, d, d) array
    load_vector : (n, d) array
        Generalised force per unit load factor (J^T F).
    output_row : (n, d) array
        The velocity S sums is ``output_row @ q'`` (the microscope along the force).
    load : StepLoad
        The load factor of eq. 2.1.1.
    t_end_s : float
        End of the simulation [s] (20 s in the thesis).
    t_step_s : float
        Output step [s] (0.02 s).

    Returns
    -------
    (n,) array
        S by :func:`~microscope_support.dynamics.analysis.modal_superposition` on the stack
        at the last N output times.
    """
    n, _ = lam.shape
    dof = mass.shape[-1]
    b = np.concatenate([np.zeros((n, dof)), np.linalg.solve(mass, load_vector[..., None])[..., 0]], axis=1)
    beta = np.linalg.solve(vec, b[..., None].astype(complex))[..., 0]  # (n, m)
    c_out = np.einsum("nj,nji->ni", output_row, vec[:, dof:, :])  # (n, m)
    # A real output: keep one mode of each conjugate pair with weight 2 (real modes with
    # weight 1) and take the real part, as analysis.load_response does.
    weight = np.where(lam.imag > 0, 2.0, np.where(lam.imag == 0, 1.0, 0.0))
    order = np.argsort(weight == 0, axis=1, kind="stable")
    idx = order[:, : int(np.max(np.sum(weight > 0, axis=1)))]
    lam = np.take_along_axis(lam, idx, axis=1)
    beta = np.take_along_axis(beta, idx, axis=1)
    c_out = np.take_along_axis(c_out, idx, axis=1) * np.take_along_axis(weight, idx, axis=1)
    t = objective_window_times(t_end_s, t_step_s)
    velocity = analysis.modal_superposition(lam, beta, c_out[:, None, :], load, t)[:, 0, :]
    return np.sum(np.abs(velocity) * t_end_s, axis=1) / t.size * 1e3
