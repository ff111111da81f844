"""Analyses of a linear second-order system M q'' + C q' + K q = b u(t).

Generic in the matrices, so that the stand model and the stand with a tuned mass damper
share them: complex modes, static response, and the exact response to a piecewise
cubic load (a :class:`~.loads.StepLoad`) by modal superposition of the first-order form.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from microscope_support.model.loads import StepLoad


def state_matrix(mass, damping, stiffness) -> np.ndarray:
    """First-order state matrix A of x = (q, q'): x' = A x; for one system (n, n) or a
    stack of them (..., n, n)."""
    n = mass.shape[-1]
    minv_kc = np.linalg.solve(mass, np.concatenate(np.broadcast_arrays(stiffness, damping), axis=-1))
    a = np.zeros(mass.shape[:-2] + (2 * n, 2 * n))
    a[..., :n, n:] = np.eye(n)
    a[..., n:, :n] = -minv_kc[..., :n]
    a[..., n:, n:] = -minv_kc[..., n:]
    return a


def modal_properties(eigenvalues: np.ndarray):
    """Natural frequencies [Hz] and damping ratios of the modes in a set of eigenvalues.

    A complex pair is one mode: omega_n = |lambda|, zeta = -Re(lambda)/|lambda|, exactly as
    Adams reports them. Real eigenvalues (overdamped motions) are paired in ascending order
    of magnitude: omega_n = sqrt(l1 l2), zeta = -(l1 + l2)/(2 omega_n) >= 1.

    Returns
    -------
    frequencies_hz, damping_ratios, damped_frequencies_hz, representative eigenvalue
        Arrays sorted by ascending undamped natural frequency.
    """
    lam = np.asarray(eigenvalues)
    complex_ = lam[lam.imag > 1e-9 * np.maximum(1.0, np.abs(lam))]
    real = np.sort(np.abs(lam[np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam))].real))
    wn = np.abs(complex_)
    zeta = -complex_.real / wn
    wd = complex_.imag
    reps = complex_
    if real.size:
        pairs = real[: real.size // 2 * 2].reshape(-1, 2)
        wn_r = np.sqrt(pairs[:, 0] * pairs[:, 1])
        wn = np.concatenate([wn, wn_r])
        zeta = np.concatenate([zeta, (pairs[:, 0] + pairs[:, 1]) / (2 * wn_r)])
        wd = np.concatenate([wd, np.zeros(len(pairs))])
        reps = np.concatenate([reps, -pairs[:, 0].astype(complex)])
    order = np.argsort(wn)
    two_pi = 2 * np.pi
    return wn[order] / two_pi, zeta[order], wd[order] / two_pi, reps[order]


def adams_mode_table(eigenvalues: np.ndarray) -> pd.DataFrame:
    """Modes listed as Adams lists them (section 2.2): sorted by damped frequency.

    Columns: mode, undamped_natural_frequency_hz, damping_ratio, real_hz, imag_hz
    (the eigenvalue divided by 2 pi).
    """
    f, z, fd, reps = modal_properties(eigenvalues)
    order = np.argsort(fd, kind="stable")
    return pd.DataFrame({
        "mode": np.arange(1, len(f) + 1),
        "undamped_natural_frequency_hz": f[order],
        "damping_ratio": z[order],
        "real_hz": reps.real[order] / (2 * np.pi),
        "imag_hz": fd[order],
    })


def undamped_frequencies_hz(mass, stiffness) -> np.ndarray:
    """Natural frequencies [Hz] of the undamped system (generalised symmetric eigenproblem)."""
    from scipy.linalg import eigh

    w2 = eigh(stiffness, mass, eigvals_only=True)
    return np.sqrt(w2) / (2 * np.pi)


@dataclass(frozen=True)
class Response:
    """Time response of selected outputs.

    Attributes
    ----------
    time_s : (N,) array
    displacement : (p, N) array   [m]  outputs ``output_matrix @ q``
    velocity : (p, N) array       [m/s]
    """

    time_s: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray


def _check_times(time_s) -> np.ndarray:
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)):
        raise ValueError("time_s must be a non-empty 1-D array of finite times [s]")
    if np.any(np.diff(t) < 0) or t[0] < 0:
        raise ValueError("time_s must be non-decreasing and start at t >= 0 s")
    return t


def load_response(mass, damping, stiffness, load_vector, output_matrix, load: StepLoad,
                  time_s) -> Response:
    """Exact response to the load ``load_vector * load(t)`` from rest at t = 0.

    Modal superposition of the first-order form x' = A x + B u(t): with A = V diag(lambda)
    V^-1 each modal coordinate obeys eta' = lambda eta + beta u. On a segment where u is a
    cubic polynomial p(tau), eta(tau) = eta_p(tau) + exp(lambda tau) (eta(0) - eta_p(0)) with
    the particular solution eta_p = -beta sum_n p^(n)(tau) / lambda^(n+1). No time stepping,
    so no integration error: only rounding.

    Parameters
    ----------
    mass, damping, stiffness : (n, n) arrays
    load_vector : (n,) array
        Generalised force per unit load factor.
    output_matrix : (p, n) array
        Outputs y = output_matrix @ q (e.g. the microscope's Jacobian).
    load : StepLoad
        The load factor u(t); it must be constant (its initial value) before t = 0, and the
        system is at rest in the static equilibrium of that value at t = 0.
    time_s : (N,) array, non-decreasing, >= 0
    """
    t = _check_times(time_s)
    n = mass.shape[0]
    lam, vec = np.linalg.eig(state_matrix(mass, damping, stiffness))
    b = np.concatenate([np.zeros(n), np.linalg.solve(mass, load_vector)])
    beta = np.linalg.solve(vec, b)
    out = np.asarray(output_matrix, dtype=float)
    # Conjugate modes contribute conjugate terms to a real output: keep one of each pair
    # with weight 2 (and real modes with weight 1) and take the real part.
    keep = lam.imag >= 0
    weight = np.where(lam[keep].imag > 0, 2.0, 1.0)
    c_out = np.vstack([out @ vec[:n, keep], out @ vec[n:, keep]]) * weight  # (2p, m)
    result = modal_superposition(lam[keep], beta[keep], c_out, load, t)
    p_out = out.shape[0]
    return Response(t, result[:p_out], result[p_out:])


def _cubic_derivatives(cf, tau) -> np.ndarray:
    """The cubic with coefficients a0..a3 and its first three derivatives at local times
    tau, shape (4, T)."""
    tau = np.atleast_1d(tau)
    return np.stack([cf[0] + tau * (cf[1] + tau * (cf[2] + tau * cf[3])),
                     cf[1] + tau * (2 * cf[2] + 3 * cf[3] * tau),
                     2 * cf[2] + 6 * cf[3] * tau,
                     np.full_like(tau, 6 * cf[3])])


def modal_superposition(lam, beta, output_weights, load: StepLoad, time_s) -> np.ndarray:
    """Outputs Re(sum_k w_k eta_k(t)) of modal coordinates eta' = lambda eta + beta u(t), exactly.

    The core of :func:`load_response`, for one system or a stack of them (leading axes).
    On a segment where u is a cubic p(tau), eta(tau) = eta_p(tau) + exp(lambda tau)
    (eta(0) - eta_p(0)) with eta_p = -beta sum_k p^(k)(tau) / lambda^(k+1); the system starts
    at rest in the static equilibrium of the load's initial value.

    Parameters
    ----------
    lam, beta : (..., m) complex arrays
        Eigenvalues and modal participations of the input.
    output_weights : (..., q, m) complex array
        Output i is Re(sum_k w_ik eta_k); include the factor 2 of a kept conjugate pair.
    load : StepLoad
    time_s : (T,) non-decreasing array

    Returns
    -------
    (..., q, T) real array
    """
    t = np.asarray(time_s, dtype=float)
    lam = np.asarray(lam)
    # Particular solution per unit derivative of the cubic: (..., m, 4).
    powers = -np.asarray(beta)[..., None] * (1.0 / lam)[..., None] ** np.arange(1, 5)
    out_powers = output_weights @ powers                  # (..., q, 4)

    u0 = load.initial_value()
    eta = powers[..., 0] * u0 if u0 != 0.0 else np.zeros(lam.shape, dtype=complex)
    result = np.zeros(output_weights.shape[:-1] + (t.size,))
    breaks, coeffs = load.segments()
    starts = np.concatenate([[0.0], breaks[breaks > 0]])
    seg_index = np.searchsorted(breaks, starts, side="right") - 1
    for k, start in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else np.inf
        if seg_index[k] < 0:
            cf = np.array([u0, 0.0, 0.0, 0.0])
        else:
            cf = coeffs[seg_index[k]]
            shift = start - breaks[seg_index[k]]
            if shift:  # re-expand the cubic about `start`
                a0, a1, a2, a3 = cf
                cf = np.array([a0 + shift * (a1 + shift * (a2 + shift * a3)),
                               a1 + shift * (2 * a2 + 3 * a3 * shift), a2 + 3 * a3 * shift, a3])
        homogeneous = eta - powers @ _cubic_derivatives(cf, 0.0)[:, 0]
        lo, hi = np.searchsorted(t, start, "left"), np.searchsorted(t, end, "left")
        if hi > lo:
            tau = t[lo:hi] - start
            # Fold the modal amplitudes into the weights: one (q x m) @ (m x T) product.
            weights = output_weights * homogeneous[..., None, :]
            result[..., lo:hi] = (weights @ _exp_outer(lam, tau)).real
            if np.any(cf):
                result[..., lo:hi] += (out_powers @ _cubic_derivatives(cf, tau)).real
        if np.isfinite(end):
            h = end - start
            eta = powers @ _cubic_derivatives(cf, h)[:, 0] + np.exp(lam * h) * homogeneous
    return result


def _exp_outer(lam: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """exp(lambda_i tau_j) for eigenvalues (..., m) and times (T,), shape (..., m, T);
    by a short recurrence when tau is uniformly spaced.

    On a uniform grid exp(lambda (j+1) h) = exp(lambda j h) exp(lambda h); restarting from
    a direct exponential every 128 steps keeps the rounding drift below ~1e-13.
    """
    lam = np.asarray(lam)
    n = tau.size
    if n > 256:
        h = (tau[-1] - tau[0]) / (n - 1)
        if np.allclose(np.diff(tau), h, rtol=1e-9, atol=1e-12):
            block = 128
            n_blocks = -(-n // block)
            step = np.exp(lam * h)[..., None]
            within = np.cumprod(np.broadcast_to(step, lam.shape + (block,)), axis=-1) / step
            anchors = np.exp(lam[..., None] * (tau[0] + h * block * np.arange(n_blocks)))
            full = (anchors[..., :, None] * within[..., None, :]).reshape(lam.shape + (-1,))
            return full[..., :n]
    return np.exp(lam[..., None] * tau)


def free_response(mass, damping, stiffness, q0, qdot0, output_matrix, time_s) -> Response:
    """Exact free response from the state (q0, q0') at t = 0 (matrix exponential by modes)."""
    t = _check_times(time_s)
    n = mass.shape[0]
    lam, vec = np.linalg.eig(state_matrix(mass, damping, stiffness))
    eta0 = np.linalg.solve(vec, np.concatenate([q0, qdot0]))
    eta_t = np.exp(np.outer(lam, t)) * eta0[:, None]
    out = np.asarray(output_matrix, dtype=float)
    return Response(t, (out @ vec[:n] @ eta_t).real, (out @ vec[n:] @ eta_t).real)
