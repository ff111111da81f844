"""The findings of the validity check (:mod:`microscope_support.validity`): the limits, the
:class:`Finding` record, the errors and warnings, and the per-quantity checks that
:class:`~microscope_support.dynamics.evaluation.Result` and the batch engine run.

Below :mod:`~microscope_support.dynamics.evaluation` in the import graph (it needs only the
design and the model's names); :mod:`microscope_support.validity` is the public face and
documents every limit and its reason.
"""

from __future__ import annotations

import math
import sys
import warnings
from dataclasses import dataclass

import numpy as np

from microscope_support.design import Design, DesignError
from microscope_support.model.naming import COORDINATES, STIFFNESS_NAMES

__all__ = [
    "LINEAR_ROTATION_LIMIT_RAD",
    "ERROR",
    "WARNING",
    "Finding",
    "ValidityError",
    "ValidityWarning",
    "static_findings",
    "modal_findings",
    "mass_matrix_findings",
    "zero_force_finding",
    "raise_errors",
    "emit",
    "called_from_outside",
    "where",
]

#: The small-rotation limit of the linear model [rad]: every joint rotation of the static
#: deflection under the held force must stay below it.
LINEAR_ROTATION_LIMIT_RAD = 0.1

#: Severity of a finding the model cannot answer for.
ERROR = "error"
#: Severity of a finding the model answers for, with a caveat.
WARNING = "warning"

_FORCE_NAMES = ("Fx", "Fy", "Fz")


@dataclass(frozen=True)
class Finding:
    """One thing the validity check found about a design in one configuration.

    Attributes
    ----------
    kind : str
        ``"mass_matrix"``, ``"zero_force"``, ``"linear_range"``, ``"no_underdamped_mode"``
        (errors); ``"undamped"``, ``"not_settled_in_window"`` (warnings).
    severity : str
        ``ERROR`` = ``"error"`` (the model cannot answer) or ``WARNING`` = ``"warning"`` (it
        answers, with a caveat).
    message : str
        Plain words, naming the variables involved and the limit.
    configuration : int, mapping or None
        The configuration it was found in.
    variables : tuple of str
        The design variables involved (the ones a user would change).
    size : float
        How far past the limit (for ranking configurations); 0 where not meaningful.
    scope : str
        What an error makes undefined: ``"all"`` (nothing can be evaluated) or ``"force"``
        (only what scales with the force: static deflections, the response, S; the modes,
        damping ratios and eq. 1.4.1, and every measure relative to the release amplitude,
        do not depend on the force's size and stay defined).
    """

    kind: str
    severity: str
    message: str
    configuration: object = None
    variables: tuple[str, ...] = ()
    size: float = 0.0
    scope: str = "all"


class ValidityError(DesignError):
    """The design is outside what the linear model can answer (:attr:`findings` says why)."""

    def __init__(self, findings):
        self.findings = tuple(findings)
        super().__init__("; ".join(f.message for f in self.findings))


class ValidityWarning(UserWarning):
    """The model answers for this design, with a caveat (e.g. S's window cut the response)."""


def where(configuration) -> str:
    """ " in configuration k" for a configuration number, "" otherwise (for messages).

    Parameters
    ----------
    configuration : int, mapping or None
        The configuration.
    """
    return f" in configuration {configuration}" if isinstance(configuration, (int, np.integer)) else ""


def _force_text(force_n) -> str:
    return "(" + ", ".join(f"{value:.4g}" for value in np.asarray(force_n, dtype=float)) + ") N"


def zero_force_finding(configuration=None) -> Finding:
    """The finding for a held force that is zero.

    Parameters
    ----------
    configuration : int, mapping or None
        The configuration.
    """
    return Finding(
        "zero_force",
        ERROR,
        "the held force (Fx, Fy, Fz) is zero: a release from no load has no response to "
        "measure; allowed: a non-zero force [N]",
        configuration,
        _FORCE_NAMES,
    )


def mass_matrix_findings(mass, configuration=None, eigenvalues=None) -> list[Finding]:
    """A finding if the mass matrix is not positive definite (no equation of motion).

    ``eigenvalues``: its symmetric eigenvalues if already computed
    (:func:`~microscope_support.dynamics.analysis.check_mass_matrix` returns them).
    :class:`~microscope_support.dynamics.evaluation.Result` first tries the cheaper proof of
    :func:`~microscope_support.dynamics.analysis.diagonal_state_matrix` (a Cholesky
    factorisation and a condition bound, on the way to the state matrix); only when that
    proof fails does it run this check, which then decides and words the finding.

    Parameters
    ----------
    mass : (n, n) array
        The mass matrix.
    configuration : int, mapping or None
        The configuration.
    eigenvalues : array, optional
        Its symmetric eigenvalues if already computed.
    """
    if eigenvalues is None:
        mass = np.asarray(mass, dtype=float)
        eigenvalues = np.linalg.eigvalsh((mass + mass.T) / 2)
    smallest = float(np.min(eigenvalues))
    if smallest > 0:
        return []
    return [
        Finding(
            "mass_matrix",
            ERROR,
            f"the mass matrix is not positive definite{where(configuration)} (smallest eigenvalue "
            f"{smallest:.3g}): the stand has no equation of motion; check the masses, inertias, "
            f"lengths and centres of mass",
            configuration,
            (),
            -smallest,
        )
    ]


def static_findings(design: Design, configuration, static_coordinates, force_n) -> list[Finding]:
    """A finding if a joint rotation of the static deflection exceeds the linear range.

    With the diagonal joint stiffness K, q_i = (J^T F)_i / k_i exactly, so the message can
    give the two exact remedies: the largest force magnitude for this design and the
    smallest stiffness of the joint that rotates most.

    Parameters
    ----------
    design : Design
        The design (its variables are named in the message).
    configuration : int, mapping or None
        Its configuration.
    static_coordinates : (12,) array
        Joint rotations of the static deflection under the held force [rad].
    force_n : (3,) array
        The held force [N].
    """
    rotation = np.abs(np.asarray(static_coordinates, dtype=float))
    size = float(rotation.max())
    if not size > LINEAR_ROTATION_LIMIT_RAD:
        return []
    worst = int(np.argmax(rotation))
    coordinate = COORDINATES[worst]
    stiffness_name = STIFFNESS_NAMES[worst]
    force = np.asarray(force_n, dtype=float)
    max_force = float(np.linalg.norm(force)) * LINEAR_ROTATION_LIMIT_RAD / size
    min_stiffness = float(design[stiffness_name]) * size / LINEAR_ROTATION_LIMIT_RAD
    forces = tuple(name for name, value in zip(_FORCE_NAMES, force) if value != 0)
    message = (
        f"the static deflection under the held force {_force_text(force)} is beyond the linear "
        f"range of the model{where(configuration)}: joint {coordinate[0]} rotates {size:.3g} rad "
        f"about {coordinate[1]} (limit {LINEAR_ROTATION_LIMIT_RAD} rad, the small-angle model); "
        f"allowed for this design: a force of at most {max_force:.3g} N, or "
        f"{stiffness_name} >= {min_stiffness:.3g} N*m/rad"
    )
    return [Finding("linear_range", ERROR, message, configuration, forces + (stiffness_name,), size, "force")]


def modal_findings(
    configuration, damping_ratios, first_mode: int | None, settling_time_s: float, window_s: float
) -> list[Finding]:
    """Findings on the modes: no underdamped mode (error), an undamped first mode and a
    settling time longer than S's window (warnings).

    Parameters
    ----------
    configuration : int, mapping or None
        The configuration.
    damping_ratios : array
        Damping ratio of every mode [-].
    first_mode : int or None
        Index of the first underdamped mode (None: none).
    settling_time_s : float
        Its settling time by eq. 1.4.1 [s].
    window_s : float
        S's window after the release [s].
    """
    if first_mode is None:
        return [
            Finding(
                "no_underdamped_mode",
                ERROR,
                f"every mode is overdamped{where(configuration)}, so eq. 1.4.1 has no first mode; "
                f"lower the joint dampings (z..) or raise the stiffnesses",
                configuration,
                (),
            )
        ]
    zeta = float(np.asarray(damping_ratios)[first_mode])
    if zeta == 0.0 or not math.isfinite(settling_time_s):
        return [
            Finding(
                "undamped",
                WARNING,
                f"the first mode is undamped{where(configuration)} (damping ratio 0): the stand "
                f"never settles, so the settling time is inf and S covers only its window",
                configuration,
                (),
            )
        ]
    if settling_time_s > window_s:
        return [
            Finding(
                "not_settled_in_window",
                WARNING,
                f"the 2 % settling time {settling_time_s:.4g} s (eq. 1.4.1) is longer than the "
                f"{window_s:.4g} s after the release that S of eq. 2.1.2 sums{where(configuration)}: "
                f"the response has not settled inside S's window, so S measures only that part",
                configuration,
                (),
                settling_time_s,
            )
        ]
    return []


def called_from_outside(depth: int = 2) -> bool:
    """Whether the caller ``depth`` frames up is user code, not this package (whose own
    studies sweep such designs on purpose and report them in their tables).

    Parameters
    ----------
    depth : int
        Frames up from the caller.
    """
    caller = sys._getframe(depth).f_globals.get("__name__", "")
    return not (caller == "microscope_support" or caller.startswith("microscope_support."))


def raise_errors(findings, scopes=("all",)) -> None:
    """Raise :class:`ValidityError` for the errors among ``findings`` whose scope is in
    ``scopes`` (if any).

    Parameters
    ----------
    findings : sequence of Finding
        The findings.
    scopes : sequence of str
        Scopes of the errors raised ("all", "force").
    """
    errors = [f for f in findings if f.severity == ERROR and f.scope in scopes]
    if errors:
        raise ValidityError(errors)


def emit(findings, stacklevel: int = 3) -> None:
    """Raise :class:`ValidityError` for the errors of scope ``"all"`` among ``findings``;
    warn (one :class:`ValidityWarning`) for the warnings and for the errors of scope
    ``"force"`` (raised when a force-dependent quantity is asked for).

    Parameters
    ----------
    findings : sequence of Finding
        The findings.
    stacklevel : int
        Stack level of the warning (the user's call).
    """
    raise_errors(findings)
    messages = [f.message for f in findings if f.severity == WARNING or f.scope == "force"]
    if messages:
        warnings.warn("; ".join(messages), ValidityWarning, stacklevel=stacklevel)
