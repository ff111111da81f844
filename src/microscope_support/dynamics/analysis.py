"""Analyses of a linear second-order system M q'' + C q' + K q = b u(t).

Generic in the matrices, so that the stand model and the stand with a tuned mass damper
share them: complex modes, static response, and the exact response to a piecewise
cubic load (a :class:`~.loads.StepLoad`) by modal superposition of the first-order form.

Limits of double precision
--------------------------
The systems analysed here are passive (M symmetric positive definite, C and K symmetric
positive semi-definite: every eigenvalue has a real part <= 0). Two things can still go
wrong numerically for a design far from the thesis's (the allowed ranges of the design
variables have no upper bounds):

- a mass matrix whose condition number exceeds :data:`MAX_MASS_CONDITION` (masses,
  inertias and lengths spanning more than twelve orders of magnitude): M^-1 is then not
  known to even four digits, and the eigenvalues can come out with the wrong sign.
  :func:`state_matrix` refuses it with :class:`ModelError`;
- an undamped or almost undamped mode whose eigenvalue has a tiny positive real part from
  rounding (a damping ratio of -1e-7, or a response that grows as exp(+t)):
  :func:`passive_eigenvalues` takes positive real parts within :data:`PASSIVE_TOLERANCE` of
  the largest eigenvalue's magnitude as rounding, and refuses larger ones with
  :class:`ModelError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from microscope_support.design import DesignError
from microscope_support.model.loads import StepLoad

__all__ = [
    "MAX_MASS_CONDITION",
    "PASSIVE_TOLERANCE",
    "ModelError",
    "check_mass_matrix",
    "diagonal_state_matrix",
    "eigenvalues",
    "passive_eigenvalues",
    "undamped_eigenvalues",
    "state_matrix",
    "modal_properties",
    "adams_mode_table",
    "undamped_frequencies_hz",
    "Response",
    "load_response",
    "modal_superposition",
    "free_response",
]

#: Largest condition number of a mass matrix that the analyses accept (2-norm): beyond it
#: fewer than four of the sixteen digits of double precision survive M^-1.
MAX_MASS_CONDITION = 1e12

#: A positive real part of an eigenvalue up to this fraction of the largest eigenvalue's
#: magnitude is rounding (the system is passive) and is taken as 0.
PASSIVE_TOLERANCE = 1e-8


class ModelError(DesignError):
    """The matrices of a design cannot be analysed in double precision (module docstring):
    a mass matrix singular to working precision, or eigenvalues of the passive system with
    positive real parts beyond rounding."""


def check_mass_matrix(mass) -> np.ndarray:
    """Refuse a mass matrix (or a stack of them) that is singular to working precision
    (condition number above :data:`MAX_MASS_CONDITION`) with :class:`ModelError`.

    Parameters
    ----------
    mass : (..., n, n) array
        Mass matrix, or a stack of them [kg, kg m^2].

    Returns
    -------
    ndarray
        The symmetric eigenvalues of the mass matrix (ascending, along the last axis), for a
        caller that checks more (positive definiteness) without a second decomposition.
    """
    mass = np.asarray(mass, dtype=float)
    if not np.all(np.isfinite(mass)):
        raise ModelError(
            "the mass matrix has entries that are not finite: the masses, inertias "
            "or lengths of the design are too large for double precision"
        )
    with np.errstate(all="ignore"):
        # M is symmetric: its 2-norm condition number is max|lambda| / min|lambda|, from the
        # (cheaper than an SVD) symmetric eigenvalues.
        eigenvalues = np.linalg.eigvalsh(mass)
        size = np.abs(eigenvalues)
        condition = np.atleast_1d(size.max(axis=-1) / size.min(axis=-1))
    bad = ~(condition <= MAX_MASS_CONDITION)
    if bad.any():
        first = int(np.flatnonzero(bad.reshape(-1))[0])
        which = f" (system {first} of a stack of {condition.size})" if condition.size > 1 else ""
        raise ModelError(
            f"the mass matrix is singular to working precision{which}: its condition number "
            f"{condition.reshape(-1)[first]:.3g} exceeds {MAX_MASS_CONDITION:.0e}, i.e. the masses, "
            f"inertias and lengths of the design span too many orders of magnitude to be analysed "
            f"in double precision"
        )
    return eigenvalues


def _lapack():
    """scipy's LAPACK wrappers, imported on first use (scipy.linalg takes a while to import)."""
    global _LAPACK
    if _LAPACK is None:
        from scipy.linalg import lapack

        _LAPACK = lapack
    return _LAPACK


_LAPACK = None


def diagonal_state_matrix(mass, damping_diagonal, stiffness_diagonal) -> np.ndarray | None:
    """:func:`state_matrix` of one system whose C and K are diagonal, with the mass matrix
    proven positive definite and well conditioned on the way; None when that quick proof
    does not hold (then :func:`check_mass_matrix` and the validity check's eigenvalue test
    decide, exactly as without this function).

    The proof: M is symmetric, its Cholesky factorisation (LAPACK's dpotrf) succeeds, so M
    is positive definite, and ||M||_F ||M^-1||_F, an upper bound of the 2-norm condition
    number, is finite and at most :data:`MAX_MASS_CONDITION` (so :func:`check_mass_matrix`
    would accept M). A is :func:`state_matrix`'s to the last bit: the same LU solve
    (LAPACK's dgesv) of M X = [K C], with I appended for the M^-1 of the bound. One
    factorisation, one solve, no symmetric eigenproblem; in Fortran order, the order
    LAPACK reads (:func:`eigenvalues` then needs no copy).

    Parameters
    ----------
    mass : (n, n) array
        Mass matrix M [kg, kg m^2].
    damping_diagonal, stiffness_diagonal : (n,) array
        The diagonals of C and K.
    """
    mass = np.asarray(mass, dtype=float)
    if mass.ndim != 2 or mass.shape[0] != mass.shape[1]:
        return None
    n = mass.shape[0]
    # (np.count_nonzero here and below: several times cheaper than ndarray.any/all.)
    if np.count_nonzero(mass != mass.T):
        return None  # the factorisation reads one triangle: only for a symmetric M
    lapack = _lapack()
    if lapack.dpotrf(mass, lower=1)[1] != 0:
        return None  # not positive definite (or not finite)
    rhs_template, state_template = _templates(n)
    # Right-hand sides [K C I], the diagonals filled by strided slices of the flat array.
    rhs = rhs_template.copy()
    flat = rhs.reshape(-1)
    flat[:: 3 * n + 1] = stiffness_diagonal
    flat[n :: 3 * n + 1] = damping_diagonal
    solution, info = lapack.dgesv(mass, rhs)[2:]
    if info != 0:
        return None
    inverse = solution[:, 2 * n :]
    # The Frobenius norms bound the 2-norms from above (and are finite only for finite
    # matrices): a bound within the limit proves the condition number is.
    bound = math.sqrt(float(np.vdot(mass, mass)) * float(np.vdot(inverse, inverse)))
    if not bound <= MAX_MASS_CONDITION:
        return None
    a = state_template.copy(order="F")
    np.negative(solution[:, : 2 * n], out=a[n:])
    return a


def _templates(n: int) -> tuple[np.ndarray, np.ndarray]:
    """For :func:`diagonal_state_matrix`: [0 0 I] (n, 3n), and [[0, I], [0, 0]] (2n, 2n)
    in Fortran order (copied, never written)."""
    templates = _TEMPLATES.get(n)
    if templates is None:
        rhs = np.zeros((n, 3 * n))
        rhs[:, 2 * n :] = np.eye(n)
        state = np.zeros((2 * n, 2 * n), order="F")
        state[:n, n:] = np.eye(n)
        for template in (rhs, state):
            template.flags.writeable = False
        templates = _TEMPLATES[n] = (rhs, state)
    return templates


_TEMPLATES: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def eigenvalues(a, overwrite_a: bool = False) -> np.ndarray:
    """Eigenvalues of one real square matrix, as :func:`numpy.linalg.eigvals` returns them
    (complex; real if every eigenvalue is), by the same LAPACK driver (dgeev) called
    directly: numpy's wrapper costs about a fifth of a 24x24 problem.

    Parameters
    ----------
    a : (n, n) array
        The matrix.
    overwrite_a : bool
        Let LAPACK overwrite ``a`` (no copy if it is a Fortran-ordered float array).

    Raises
    ------
    numpy.linalg.LinAlgError
        If ``a`` has entries that are not finite, or the QR algorithm does not converge.
    """
    a = np.asarray(a, dtype=float)
    if np.count_nonzero(np.isfinite(a)) != a.size:
        raise np.linalg.LinAlgError("Array must not contain infs or NaNs")
    real, imag, _, _, info = _lapack().dgeev(a, compute_vl=0, compute_vr=0, overwrite_a=overwrite_a)
    if info != 0:
        raise np.linalg.LinAlgError("Eigenvalues did not converge")
    if not np.count_nonzero(imag):
        return real
    lam = np.empty(real.shape, dtype=complex)
    lam.real = real
    lam.imag = imag
    return lam


def passive_eigenvalues(eigenvalues) -> np.ndarray:
    """The eigenvalues of a passive system with rounding removed: a real part in
    (0, PASSIVE_TOLERANCE * max |lambda|] (along the last axis) becomes 0 for a complex
    eigenvalue (an undamped mode) and changes sign for a real one (an overdamped motion of
    a rate below rounding, which decays); a larger positive real part raises
    :class:`ModelError` (the computed modes cannot be trusted).

    Parameters
    ----------
    eigenvalues : array
        Eigenvalues of one system or a stack (last axis) [rad/s].
    """
    lam = np.array(eigenvalues, dtype=complex)
    if lam.size == 0:
        return lam
    if not np.all(np.isfinite(lam)):
        raise ModelError(
            "the eigenvalues of the design's state matrix are not finite: the design "
            "cannot be analysed in double precision"
        )
    scale = np.max(np.abs(lam), axis=-1, keepdims=True)
    tolerance = PASSIVE_TOLERANCE * scale
    growing = lam.real > tolerance
    if growing.any():
        worst = float(np.max(lam.real[growing]))
        raise ModelError(
            f"an eigenvalue of the passive stand has the real part +{worst:.3g} 1/s (a mode that would "
            f"grow): rounding beyond {PASSIVE_TOLERANCE:.0e} of the largest eigenvalue, so the design's "
            f"matrices are too badly scaled to be analysed in double precision"
        )
    rounding = lam.real > 0
    if rounding.any():
        # A complex pair from rounding is an undamped mode (real part 0); a real eigenvalue
        # is an overdamped motion of that (unresolvable) small rate, so it decays.
        real = np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam))
        lam.real[rounding & ~real] = 0.0
        lam.real[rounding & real] *= -1.0
    return lam


def undamped_eigenvalues(eigenvalues) -> np.ndarray:
    """The eigenvalues of an undamped passive system (C = 0, M positive definite, K positive
    semi-definite) with the rounding of their real parts removed.

    Such a system is conservative: its eigenvalues are imaginary, so a real part within
    :data:`PASSIVE_TOLERANCE` of the largest magnitude is rounding, of either sign, and
    becomes 0 (an undamped mode has a damping ratio of exactly 0, whichever way the
    rounding fell); a larger one is left for :func:`passive_eigenvalues` to judge.

    Parameters
    ----------
    eigenvalues : (n,) array
        Eigenvalues of the undamped system's state matrix [1/s].
    """
    lam = np.array(eigenvalues, dtype=complex)
    if lam.size:
        lam.real[np.abs(lam.real) <= PASSIVE_TOLERANCE * np.abs(lam).max()] = 0.0
    return lam


def state_matrix(mass, damping, stiffness, check: bool = True) -> np.ndarray:
    """First-order state matrix A of x = (q, q'): x' = A x; for one system (n, n) or a
    stack of them (..., n, n).

    Parameters
    ----------
    mass : (..., n, n) array
        Mass matrix M.
    damping : (..., n, n) array
        Damping matrix C.
    stiffness : (..., n, n) array
        Stiffness matrix K.
    check : bool
        Run :func:`check_mass_matrix` (default); False for a caller that has run it.

    Raises
    ------
    ModelError
        If a mass matrix is singular to working precision (:func:`check_mass_matrix`).
    """
    if check:
        check_mass_matrix(mass)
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
    of magnitude: omega_n = sqrt(l1 l2), zeta = -(l1 + l2)/(2 omega_n) >= 1. A positive real
    part from rounding is taken as 0 (:func:`passive_eigenvalues`): an undamped mode has
    zeta = 0, never -1e-7.

    Parameters
    ----------
    eigenvalues : array
        Eigenvalues of the state matrix [rad/s].

    Returns
    -------
    frequencies_hz, damping_ratios, damped_frequencies_hz, representative eigenvalue
        Arrays sorted by ascending undamped natural frequency.
    """
    fast = _modal_properties_one(eigenvalues)
    if fast is not None:
        return fast
    lam = passive_eigenvalues(eigenvalues)
    complex_ = lam[lam.imag > 1e-9 * np.maximum(1.0, np.abs(lam))]
    real = np.sort(np.abs(lam[np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam))].real))
    wn = np.abs(complex_)
    zeta = -complex_.real / wn + 0.0  # + 0.0: an undamped mode has zeta = 0.0, not -0.0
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


def _modal_properties_one(eigenvalues):
    """:func:`modal_properties` of one system in the common case, with fewer array
    operations (the same arithmetic on the same numbers, so the same results): every
    eigenvalue finite and clearly complex (beyond the tolerance of the general code), no
    positive real part. None otherwise: the general code decides (overdamped motions,
    rounding to remove, errors to raise)."""
    lam = eigenvalues
    if type(lam) is not np.ndarray or lam.dtype != np.complex128 or lam.ndim != 1 or lam.size == 0:
        return None
    imag = lam.imag
    magnitude = np.abs(lam)
    if np.count_nonzero(lam.real > 0.0) or not math.isfinite(magnitude.max()):
        return None
    tolerance = np.maximum(magnitude, 1.0)
    tolerance *= 1e-9
    if np.count_nonzero(np.abs(imag) > tolerance) != lam.size:
        return None  # a real eigenvalue (within the tolerance): an overdamped motion
    upper = imag > tolerance
    wn = magnitude[upper]
    order = wn.argsort()
    wn = wn[order]
    reps = lam[upper][order]
    zeta = -reps.real / wn + 0.0  # + 0.0: an undamped mode has zeta = 0.0, not -0.0
    return wn / (2 * np.pi), zeta, reps.imag / (2 * np.pi), reps


def adams_modal_properties(eigenvalues: np.ndarray):
    """:func:`modal_properties` in the order Adams lists the modes (section 2.2): by damped
    frequency, ties (overdamped modes, damped frequency 0) in ascending undamped frequency.

    This is the package's one mode numbering: mode k is row k of ``Result.modes``, column k
    of ``Result.mode_shape_table()`` and ``Result.mode_displacements(k)``.
    """
    f, z, fd, reps = modal_properties(eigenvalues)
    order = np.argsort(fd, kind="stable")
    return f[order], z[order], fd[order], reps[order]


def adams_mode_table(eigenvalues: np.ndarray) -> pd.DataFrame:
    """Modes listed as Adams lists them (section 2.2): sorted by damped frequency
    (:func:`adams_modal_properties`).

    Columns: mode, undamped_natural_frequency_hz, damping_ratio, real_hz, imag_hz
    (the eigenvalue divided by 2 pi).

    Parameters
    ----------
    eigenvalues : array
        Eigenvalues of the state matrix [rad/s].
    """
    f, z, fd, reps = adams_modal_properties(eigenvalues)
    return pd.DataFrame(
        {
            "mode": np.arange(1, len(f) + 1),
            "undamped_natural_frequency_hz": f,
            "damping_ratio": z,
            "real_hz": reps.real / (2 * np.pi),
            "imag_hz": fd,
        }
    )


def adams_mode_shapes(mass, damping, stiffness):
    """Mode shapes in the numbering of :func:`adams_modal_properties`.

    Returns
    -------
    frequencies_hz, damping_ratios : (m,) arrays
        Undamped natural frequency [Hz] and damping ratio of each mode.
    shapes : (n, m) complex array
        Coordinates of each mode (for an overdamped mode, the eigenvector of its slower real
        eigenvalue), normalised to a largest entry of 1.
    """
    n = mass.shape[0]
    lam, vec = _modes(state_matrix(mass, damping, stiffness))
    f, z, _, reps = adams_modal_properties(lam)
    columns = [int(np.argmin(np.abs(lam - rep))) for rep in reps]
    shapes = vec[:n, columns]
    idx = np.argmax(np.abs(shapes), axis=0)
    shapes = shapes / shapes[idx, np.arange(shapes.shape[1])]
    return f, z, shapes


def undamped_frequencies_hz(mass, stiffness) -> np.ndarray:
    """Natural frequencies [Hz] of the undamped system (generalised symmetric eigenproblem).

    Parameters
    ----------
    mass : (n, n) array
        Mass matrix M.
    stiffness : (n, n) array
        Stiffness matrix K.
    """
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


def load_response(mass, damping, stiffness, load_vector, output_matrix, load: StepLoad, time_s) -> Response:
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
    lam, vec = _modes(state_matrix(mass, damping, stiffness))
    b = np.concatenate([np.zeros(n), np.linalg.solve(mass, load_vector)])
    beta = _modal_coordinates(vec, b)
    out = np.asarray(output_matrix, dtype=float)
    # Conjugate modes contribute conjugate terms to a real output: keep one of each pair
    # with weight 2 (and real modes with weight 1) and take the real part.
    keep = lam.imag >= 0
    weight = np.where(lam[keep].imag > 0, 2.0, 1.0)
    c_out = np.vstack([out @ vec[:n, keep], out @ vec[n:, keep]]) * weight  # (2p, m)
    result = modal_superposition(lam[keep], beta[keep], c_out, load, t)
    p_out = out.shape[0]
    return Response(t, result[:p_out], result[p_out:])


def _modes(a) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (rounding removed, :func:`passive_eigenvalues`) and eigenvectors of A."""
    lam, vec = np.linalg.eig(a)
    return passive_eigenvalues(lam), vec


def _modal_coordinates(vec, x) -> np.ndarray:
    """Modal coordinates of the state ``x``; :class:`ModelError` for a defective state matrix."""
    try:
        return np.linalg.solve(vec, x)
    except np.linalg.LinAlgError:
        raise ModelError(
            "the state matrix of the design has no complete set of eigenvectors "
            "(a critically damped or repeated mode): the modal response is not "
            "defined"
        ) from None


def _cubic_derivatives(cf, tau) -> np.ndarray:
    """The cubic with coefficients a0..a3 and its first three derivatives at local times
    tau, shape (4, T)."""
    tau = np.atleast_1d(tau)
    return np.stack(
        [
            cf[0] + tau * (cf[1] + tau * (cf[2] + tau * cf[3])),
            cf[1] + tau * (2 * cf[2] + 3 * cf[3] * tau),
            2 * cf[2] + 6 * cf[3] * tau,
            np.full_like(tau, 6 * cf[3]),
        ]
    )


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
    lam = passive_eigenvalues(lam)
    # Particular solution per unit derivative of the cubic: (..., m, 4).
    powers = -np.asarray(beta)[..., None] * (1.0 / lam)[..., None] ** np.arange(1, 5)
    out_powers = output_weights @ powers  # (..., q, 4)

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
                cf = np.array(
                    [
                        a0 + shift * (a1 + shift * (a2 + shift * a3)),
                        a1 + shift * (2 * a2 + 3 * a3 * shift),
                        a2 + 3 * a3 * shift,
                        a3,
                    ]
                )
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
            # step^0 .. step^(block-1) without dividing by step: a fast, heavily damped mode
            # has a step of 1e-300 or less, and dividing by it overflows.
            powers = np.cumprod(np.broadcast_to(step, lam.shape + (block - 1,)), axis=-1)
            within = np.concatenate([np.ones(lam.shape + (1,), dtype=powers.dtype), powers], axis=-1)
            anchors = np.exp(lam[..., None] * (tau[0] + h * block * np.arange(n_blocks)))
            full = (anchors[..., :, None] * within[..., None, :]).reshape(lam.shape + (-1,))
            return full[..., :n]
    return np.exp(lam[..., None] * tau)


def free_response(mass, damping, stiffness, q0, qdot0, output_matrix, time_s) -> Response:
    """Exact free response from the state (q0, q0') at t = 0 (matrix exponential by modes).

    Parameters
    ----------
    mass, damping, stiffness : (n, n) array
        M, C and K of the system.
    q0 : (n,) array
        Coordinates at t = 0.
    qdot0 : (n,) array
        Velocities at t = 0.
    output_matrix : (m, n) array
        Maps coordinates to the outputs (e.g. point Jacobians).
    time_s : array
        Times [s] at which to evaluate the response.
    """
    t = _check_times(time_s)
    n = mass.shape[0]
    lam, vec = _modes(state_matrix(mass, damping, stiffness))
    eta0 = _modal_coordinates(vec, np.concatenate([q0, qdot0]))
    eta_t = np.exp(np.outer(lam, t)) * eta0[:, None]
    out = np.asarray(output_matrix, dtype=float)
    return Response(t, (out @ vec[:n] @ eta_t).real, (out @ vec[n:] @ eta_t).real)
