"""Settling times of a free release: the modes of the release response and five definitions.

After the ideal release of a force held at the microscope the stand moves freely from its
static equilibrium. The thesis measures how long that takes with eq. 1.4.1 applied to the
first mode (2 % band). With more than one mode in the response (a tuned mass damper adds
one or more near the first natural frequency; a soft or heavily damped stand can have
overdamped modes) the first mode is not necessarily the slowest to decay, nor the one the
microscope shows most. This module gives the modal form of the release response and the
settling time by each of :data:`DEFINITIONS`:

``"first_mode"``  eq. 1.4.1 with the first (lowest-frequency) underdamped mode: the thesis's
    measure (Tables 4.12 and 5.4, the 6.42 s and 1.45 s means);
``"least_damped_participating"``  eq. 1.4.1 with the mode of smallest damping ratio among
    the underdamped modes whose amplitude in the release response reaches the 2 % band;
``"slowest_participating"``  eq. 1.4.1 with the participating underdamped mode of smallest
    decay rate zeta * omega_n (the slowest envelope);
``"envelope"``  the time after which the analytic envelope of the release response,
    ``|sum_j c_j exp(lambda_j t)| / |x0|``, stays below 2 %. For one mode this is exactly
    eq. 1.4.1; for many it counts every mode with its real amplitude (overdamped ones too)
    and beating, it bounds the response (``|x(t)| <= envelope``) and it is continuous in
    the system's parameters;
``"measured"``  read off the simulated response to eq. 2.1.1 (displacement along the
    force) with :func:`metrics.measured_settling_time`.

Every definition follows the response as long as the design needs: the envelope is known in
closed form at any time, and ``"measured"`` simulates past the thesis's 20 s up to a bound
of the envelope settling time when the response has not settled by then (only S of
eq. 2.1.2 keeps the thesis's window, as eq. 2.1.2 defines it; see
:mod:`microscope_support.validity`). Where a definition has no answer,
:func:`settling_time` says so with a value rather than an exception: ``nan`` when it picks a
mode and no underdamped mode reaches the band, ``inf`` when a mode with a non-zero amplitude
does not decay (an undamped stand never settles). A book page shows both as "not defined".

Everything here works on any :class:`~microscope_support.dynamics.evaluation.Result` (the
stand, or the stand with a damper) or directly on matrices (:func:`release_modes`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from microscope_support.dynamics import analysis, metrics

__all__ = [
    "BAND",
    "DEFINITIONS",
    "DEFINITION_NAMES",
    "ReleaseModes",
    "release_modes",
    "release_modes_of_state_matrix",
    "release_modes_of_state_matrices",
    "result_release_modes",
    "envelope_bound_time",
    "significant_modes",
    "envelope_settling_time",
    "settling_time_from_mode",
    "release_table",
    "participating_mode",
    "first_underdamped_mode",
    "settling_time",
    "settling_times",
    "first_mode_is_slowest",
    "release_time_s",
    "simulated_window_s",
    "default_window_s",
    "within_window",
    "SettlingError",
]

#: The 2 % band of eq. 1.4.1.
BAND = 0.02

#: Each definition in words (for tables and prose).
DEFINITION_NAMES = {
    "first_mode": "eq. 1.4.1, first mode",
    "least_damped_participating": "eq. 1.4.1, least damped participating mode",
    "slowest_participating": "eq. 1.4.1, slowest participating mode",
    "envelope": "envelope of the release response",
    "measured": "measured on the simulated response",
}

#: Names accepted by :func:`settling_time`, in order.
DEFINITIONS = tuple(DEFINITION_NAMES)

#: Largest number of samples of the response that ``"measured"`` simulates past t_end for a
#: slow design (its step grows instead).
MAX_MEASURED_SAMPLES = 200001

#: Largest number of envelope samples :func:`envelope_settling_time` takes (a very slow mode
#: makes the step longer instead of the array longer).
MAX_ENVELOPE_SAMPLES = 20001


class SettlingError(ValueError):
    """A settling-time argument is outside its allowed range (e.g. an unknown definition)."""


@dataclass(frozen=True)
class ReleaseModes:
    """Modal form of the free response after an ideal release.

    From rest in the static equilibrium under the force, the output (the microscope's
    displacement along the force) is ``x(t) = Re(sum_j c_j exp(lambda_j t))``: one entry per
    complex-conjugate pair (with weight 2) and per real eigenvalue, sorted by ``|lambda|``.

    Attributes
    ----------
    eigenvalues : (m,) complex [1/s]
    amplitudes : (m,) complex [m]  (the c_j)
    initial_displacement_m : float  x(0), the static deflection along the force
    """

    eigenvalues: np.ndarray
    amplitudes: np.ndarray
    initial_displacement_m: float

    @property
    def relative_amplitudes(self) -> np.ndarray:
        """|c_j| / |x0|: the envelope amplitude of each mode relative to the release amplitude."""
        return np.abs(self.amplitudes) / abs(self.initial_displacement_m)

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues) / (2 * math.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        """-Re(lambda)/|lambda|; 1 for a real (overdamped) eigenvalue."""
        return -self.eigenvalues.real / np.abs(self.eigenvalues)

    @property
    def decay_rates_per_s(self) -> np.ndarray:
        """zeta omega_n = -Re(lambda) [1/s]."""
        return -self.eigenvalues.real

    @property
    def underdamped(self) -> np.ndarray:
        """True for the oscillating modes (complex eigenvalues)."""
        return self.damping_ratios < 1

    def envelope(self, time_s) -> np.ndarray:
        """Analytic envelope |sum_j c_j exp(lambda_j t)| / |x0| (>= |x(t)|/|x0|).

        Parameters
        ----------
        time_s : array
            Times after the release [s].
        """
        return np.abs(_modal_sum(self, time_s)) / abs(self.initial_displacement_m)

    def displacement(self, time_s) -> np.ndarray:
        """x(t) [m].

        Parameters
        ----------
        time_s : array
            Times after the release [s].
        """
        return _modal_sum(self, time_s).real


def _modal_sum(modes: ReleaseModes, time_s) -> np.ndarray:
    """sum_j c_j exp(lambda_j t) at the times ``time_s`` [s] (complex; x(t) [m] its real part)."""
    return np.exp(np.outer(np.asarray(time_s, dtype=float), modes.eigenvalues)) @ modes.amplitudes


def release_modes(mass, damping, stiffness, static_state, output_row) -> ReleaseModes:
    """Modes of the free response from rest at ``static_state`` seen through ``output_row``.

    Parameters
    ----------
    mass, damping, stiffness : (n, n) arrays
    static_state : (n,) array  generalised displacements at release (velocities zero)
    output_row : (n,) array    the output y = output_row @ q (e.g. f_hat^T J_mic)
    """
    return release_modes_of_state_matrix(analysis.state_matrix(mass, damping, stiffness), static_state, output_row)


def release_modes_of_state_matrix(state, static_state, output_row) -> ReleaseModes:
    """:func:`release_modes` from the first-order state matrix (2n x 2n) directly.

    Parameters
    ----------
    state : (2n, 2n) array
        The first-order state matrix.
    static_state : (n,) array
        Generalised displacements at release (velocities zero).
    output_row : (n,) array
        The output y = output_row @ q.
    """
    n = state.shape[0] // 2
    lam, vec = np.linalg.eig(state)
    eta0 = np.linalg.solve(vec, np.concatenate([static_state, np.zeros(n)]))
    return _release_modes_of_eigenvectors(lam, vec, eta0, static_state, output_row)


def release_modes_of_state_matrices(states, static_state, output_row) -> list[ReleaseModes]:
    """:func:`release_modes_of_state_matrix` for a stack of state matrices at once.

    One stacked eigenvalue problem and one stacked solve (numpy hands each matrix of a stack
    to the same LAPACK routine as a single one, so every result is the one
    :func:`release_modes_of_state_matrix` gives for that matrix, bit for bit); the rest is
    done per matrix.

    Parameters
    ----------
    states : (k, 2n, 2n) array
        First-order state matrices.
    static_state : (n,) or (k, n) array
        Generalised displacements at release of every matrix, or of each.
    output_row : (n,) or (k, n) array
        The output y = output_row @ q of every matrix, or of each.

    Returns
    -------
    list of ReleaseModes
        One per matrix, in the order of ``states``.
    """
    states = np.asarray(states)
    if states.ndim != 3 or states.shape[1] != states.shape[2] or states.shape[1] % 2:
        raise SettlingError(f"states must be a stack of square state matrices (k, 2n, 2n), got shape {states.shape}")
    k, n = states.shape[0], states.shape[1] // 2
    static = np.broadcast_to(np.asarray(static_state, dtype=float), (k, n))
    rows = np.broadcast_to(np.asarray(output_row, dtype=float), (k, n))
    if k == 0:
        return []
    lam, vec = np.linalg.eig(states)
    rhs = np.concatenate([static, np.zeros((k, n))], axis=1)
    eta0 = np.linalg.solve(vec, rhs[..., None])[..., 0]
    return [_release_modes_of_eigenvectors(lam[i], vec[i], eta0[i], static[i], rows[i]) for i in range(k)]


def _release_modes_of_eigenvectors(lam, vec, eta0, static_state, output_row) -> ReleaseModes:
    """The release modes from the eigen-decomposition of the state matrix and the modal
    coordinates ``eta0`` of the release state."""
    n = vec.shape[0] // 2
    contribution = (output_row @ vec[:n]) * eta0
    tol = 1e-9 * np.maximum(1.0, np.abs(lam))
    upper = lam.imag > tol
    real = np.abs(lam.imag) <= tol
    keep = upper | real
    weight = np.where(upper, 2.0, 1.0)
    x0 = float(output_row @ static_state)
    if x0 == 0.0:
        raise SettlingError("the release amplitude x(0) along output_row is zero: nothing to settle")
    order = np.argsort(np.abs(lam[keep]))
    return ReleaseModes(lam[keep][order], (contribution * weight)[keep][order], x0)


def result_release_modes(result) -> ReleaseModes:
    """The release modes of an evaluated design (a :class:`Result` or ``DamperResult``): the
    microscope's displacement along the force, from the static equilibrium under it.

    Parameters
    ----------
    result : Result
        An evaluated design (or a ``DamperResult``).
    """
    m = result.matrices
    return release_modes(
        m.mass, m.damping, m.stiffness, result.static_coordinates, result.force_direction @ m.microscope_jacobian
    )


def envelope_bound_time(modes: ReleaseModes, band: float = BAND) -> float:
    """Time [s] after which sum_j |c_j| exp(-sigma_j t) / |x0| <= band: an upper bound of
    the envelope settling time (the envelope never exceeds this sum). inf if a mode with a
    non-zero amplitude does not decay.

    Parameters
    ----------
    modes : ReleaseModes
        The release modes (:func:`result_release_modes`).
    band : float
        The band, a fraction of the release amplitude (0.02 in the thesis).
    """
    a = modes.relative_amplitudes
    sigma = modes.decay_rates_per_s
    keep = a > 0
    a, sigma = a[keep], sigma[keep]
    if a.sum() <= band:
        return 0.0
    if np.any(sigma <= 0):
        return math.inf
    # Each term is <= band / N after log(N a_j / band) / sigma_j: a closed-form bound,
    # tightened on a grid (the sum is decreasing in t, so the first grid time below the
    # band is still a bound).
    loose = float(np.max(np.log(a.size * a / band).clip(min=0.0) / sigma))
    grid = np.linspace(0.0, loose, 401)
    total = np.exp(-np.outer(grid, sigma)) @ a
    below = np.nonzero(total <= band)[0]
    # The loose bound itself is a bound even when rounding puts the sum there just above.
    return float(grid[below[0]]) if below.size else loose


def significant_modes(modes: ReleaseModes, band: float = BAND, fraction: float = 0.01) -> ReleaseModes:
    """The modes without the smallest ones whose amplitudes sum to at most ``fraction * band``
    (they cannot move the envelope by more than that).

    Parameters
    ----------
    modes : ReleaseModes
        The release modes (:func:`result_release_modes`).
    band : float
        The band, a fraction of the release amplitude (0.02 in the thesis).
    fraction : float
        Share of the band the dropped modes may sum to.
    """
    a = modes.relative_amplitudes
    order = np.argsort(a)
    dropped = np.cumsum(a[order]) <= fraction * band
    keep = np.sort(order[~dropped])
    return ReleaseModes(modes.eigenvalues[keep], modes.amplitudes[keep], modes.initial_displacement_m)


def envelope_settling_time(modes: ReleaseModes, band: float = BAND, time_step_s: float = 0.02) -> float:
    """Time [s] after which the analytic envelope of the release response stays below ``band``.

    The modes whose amplitudes sum to less than 1 % of the band are left out
    (:func:`significant_modes`). The envelope is sampled every ``time_step_s`` (or, for a
    very slow mode, at :data:`MAX_ENVELOPE_SAMPLES` points) from 0 to
    :func:`envelope_bound_time` (after which it cannot exceed the band); the last
    down-crossing of the band is then located by Brent's method (xtol 1e-9 s) between the
    last sample above the band and the next. For a single underdamped mode this is
    eq. 1.4.1 exactly. ``inf`` if a mode with a non-zero amplitude does not decay.

    Parameters
    ----------
    modes, band
        As for :func:`envelope_bound_time`.
    time_step_s : float
        Sampling step of the envelope [s] (the last crossing is then refined).
    """
    modes = significant_modes(modes, band)
    horizon = envelope_bound_time(modes, band)
    if horizon == 0.0:
        return 0.0
    if not math.isfinite(horizon):
        return math.inf
    step = max(time_step_s, horizon / (MAX_ENVELOPE_SAMPLES - 1))
    t = np.arange(0.0, horizon + step, step)
    env = modes.envelope(t)
    above = np.nonzero(env > band)[0]
    if above.size == 0:
        return 0.0
    last = above[-1]
    if last == t.size - 1:  # cannot happen beyond the bound; be safe
        return float(t[last])
    from scipy.optimize import brentq

    eigenvalues, amplitudes = modes.eigenvalues, modes.amplitudes
    scale = abs(modes.initial_displacement_m)

    def excess(x: float) -> float:
        # modes.envelope([x])[0] - band, the same arithmetic without building a time array
        return float(np.abs(np.exp(x * eigenvalues)[None, :] @ amplitudes)[0] / scale) - band

    return float(brentq(excess, t[last], t[last + 1], xtol=1e-9))


def settling_time_from_mode(modes: ReleaseModes, index: int) -> float:
    """Eq. 1.4.1 with mode ``index`` of ``modes``: 0 for an overdamped mode (it does not
    oscillate through the band), inf for a mode that does not decay.

    Parameters
    ----------
    modes : ReleaseModes
        The release modes (:func:`result_release_modes`).
    index : int
        Index of the mode in modes.
    """
    zeta = float(modes.damping_ratios[index])
    if not 0 < zeta < 1:
        return 0.0 if zeta >= 1 else math.inf
    return metrics.settling_time(2 * math.pi * float(modes.natural_frequencies_hz[index]), zeta)


def release_table(modes: ReleaseModes, band: float = BAND) -> pd.DataFrame:
    """One row per mode of the release response: frequency [Hz], damping ratio, decay rate
    [1/s], amplitude relative to the release amplitude, whether it reaches ``band``
    (``participating``), whether it oscillates (``underdamped``) and its eq. 1.4.1 time [s].

    Parameters
    ----------
    modes : ReleaseModes
        The release modes (:func:`result_release_modes`).
    band : float
        The band, a fraction of the release amplitude (0.02 in the thesis).
    """
    return pd.DataFrame(
        {
            "frequency_hz": modes.natural_frequencies_hz,
            "damping_ratio": modes.damping_ratios,
            "decay_rate_per_s": modes.decay_rates_per_s,
            "relative_amplitude": modes.relative_amplitudes,
            "participating": modes.relative_amplitudes >= band,
            "underdamped": modes.underdamped,
            "eq_1_4_1_s": [settling_time_from_mode(modes, i) for i in range(modes.eigenvalues.size)],
        }
    )


def participating_mode(table: pd.DataFrame, key: str = "decay_rate_per_s") -> int | None:
    """Row of :func:`release_table` with the smallest ``key`` (``"damping_ratio"`` or
    ``"decay_rate_per_s"``) among the participating underdamped modes; None if there is none.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`release_table`.
    key : {"decay_rate_per_s", "damping_ratio"}
        The column minimised.
    """
    if key not in ("damping_ratio", "decay_rate_per_s"):
        raise SettlingError(f"key = {key!r} is not one of ('damping_ratio', 'decay_rate_per_s')")
    candidates = table[table["participating"] & table["underdamped"]]
    if candidates.empty:
        return None
    return int(candidates[key].idxmin())


def first_underdamped_mode(table: pd.DataFrame) -> int | None:
    """Row of :func:`release_table` of the first (lowest-frequency) underdamped mode, or None.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`release_table`.
    """
    rows = np.nonzero(table["underdamped"].to_numpy())[0]
    return int(table.index[rows[0]]) if rows.size else None


def first_mode_is_slowest(table: pd.DataFrame) -> bool:
    """Whether the first underdamped mode is the slowest-decaying participating mode of the
    release response (False also when no underdamped mode participates, or when an
    overdamped participating mode decays more slowly).

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`release_table`.
    """
    first, slowest = first_underdamped_mode(table), participating_mode(table, "decay_rate_per_s")
    if first is None or slowest is None or first != slowest:
        return False
    participating = table[table["participating"]]
    return bool(participating["decay_rate_per_s"].min() >= table.loc[first, "decay_rate_per_s"])


def release_time_s(result) -> float:
    """End of the release of the load [s] (its last breakpoint, 5.01 s for eq. 2.1.1).

    Parameters
    ----------
    result : Result
        An evaluated design (or a ``DamperResult``).
    """
    breaks, _ = result.load.segments()
    return float(breaks[-1])


def simulated_window_s(result) -> float:
    """The simulated time after the release [s]: ``t_end_s`` minus the end of the release.

    Parameters
    ----------
    result : Result
        An evaluated design (or a ``DamperResult``).
    """
    return float(result.t_end_s) - release_time_s(result)


def default_window_s(t_end_s: float = 20.0) -> float:
    """The simulated window [s] after the release of eq. 2.1.1 for a simulation of ``t_end_s``
    (section 2.1.7: 20 s, so 14.99 s).

    Parameters
    ----------
    t_end_s : float
        End of the simulation [s].
    """
    from microscope_support.model.loads import thesis_load

    breaks, _ = thesis_load().segments()
    return float(t_end_s) - float(breaks[-1])


def within_window(value: float, window_s: float) -> float:
    """``value`` [s] if it is within the window, else ``inf`` (does not settle within it):
    for a caller that asks for the thesis's window explicitly.

    Parameters
    ----------
    value : float
        A settling time [s].
    window_s : float
        The window [s].
    """
    return float(value) if value <= window_s else math.inf


def settling_time(
    result,
    definition: str = "first_mode",
    *,
    modes: ReleaseModes | None = None,
    band: float = BAND,
    measure_step_s: float = 0.002,
    response=None,
) -> float:
    """2 % settling time [s] of an evaluated design by one of :data:`DEFINITIONS`.

    Parameters
    ----------
    result : Result
        From :func:`~microscope_support.dynamics.evaluation.evaluate` (or a ``DamperResult``).
    definition : str
        One of :data:`DEFINITIONS` (module docstring).
    modes : ReleaseModes, optional
        The result's release modes if already computed (:func:`result_release_modes`).
    band : float
        The band, a fraction of the release amplitude (0.02 in the thesis).
    measure_step_s : float
        Output step [s] of the simulated response for ``"measured"``, in (0, 0.02].
    response : analysis.Response, optional
        That response if already computed.

    Returns
    -------
    float
        ``nan`` where the definition picks a participating underdamped mode and there is none;
        ``inf`` where a mode with a non-zero amplitude does not decay. No window caps it: a
        slow design's ``"measured"`` time is read off a response simulated past ``t_end_s``
        (at a step of at most ``measure_step_s``, coarser only beyond
        :data:`MAX_MEASURED_SAMPLES` samples), ``"envelope"`` from the closed form.
    """
    if definition not in DEFINITIONS:
        raise SettlingError(f"definition = {definition!r} is not one of {DEFINITIONS}")
    if not (0 < band < 1):
        raise SettlingError(f"band = {band!r} is out of range; allowed: 0 < band < 1")
    if definition == "first_mode":
        return float(result.settling_time_s)
    if definition == "measured":
        if not (math.isfinite(measure_step_s) and 0 < measure_step_s <= 0.02):
            raise SettlingError(f"measure_step_s = {measure_step_s} must be in (0, 0.02] s")
        r = result.response(result.time_grid(measure_step_s), relative=True) if response is None else response
        measured = metrics.measured_settling_time(
            r.time_s, result.force_direction @ r.displacement, release_time_s(result), band
        )
        if math.isfinite(measured):
            return measured
        # Not settled by the end of that response: follow it up to a bound of its envelope time.
        modes = result_release_modes(result) if modes is None else modes
        bound = envelope_bound_time(significant_modes(modes, band), band)
        if not math.isfinite(bound):
            return math.inf
        end = release_time_s(result) + bound + measure_step_s
        step = max(measure_step_s, end / (MAX_MEASURED_SAMPLES - 1))
        t = np.arange(0.0, end + step, step)
        r = result.response(t, relative=True)
        return metrics.measured_settling_time(
            r.time_s, result.force_direction @ r.displacement, release_time_s(result), band
        )
    modes = result_release_modes(result) if modes is None else modes
    if definition == "envelope":
        return envelope_settling_time(modes, band)
    table = release_table(modes, band)
    key = "damping_ratio" if definition == "least_damped_participating" else "decay_rate_per_s"
    row = participating_mode(table, key)
    return math.nan if row is None else float(table.loc[row, "eq_1_4_1_s"])


def settling_times(result, definitions=DEFINITIONS, **kwargs) -> dict:
    """Settling time [s] by each of ``definitions`` (see :func:`settling_time`).

    Parameters
    ----------
    result : Result
        An evaluated design (or a ``DamperResult``).
    definitions : sequence of str
        Definitions of :data:`DEFINITIONS`.
    **kwargs
        Passed to :func:`settling_time` (band, measure_step_s, ...).
    """
    modes = result_release_modes(result) if set(definitions) - {"first_mode", "measured"} else None
    return {name: settling_time(result, name, modes=modes, **kwargs) for name in definitions}
