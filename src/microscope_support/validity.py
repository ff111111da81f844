"""What the linear model can answer: the one check of a design's validity.

The stand model is linear (small joint rotations about the configuration of Table 2.1),
passive and loaded by the force of eq. 2.1.1. :func:`evaluate
<microscope_support.dynamics.evaluation.evaluate>`, the batch engine, the studies, the
command line and the book's PARAMS check all ask this module, and only this module, whether
a design is inside that model's validity. Each limit, and why:

- **Mass matrix** (refused): it must be positive definite, or the stand has no equation of
  motion (``kind="mass_matrix"``).
- **Force** (refused): the held force must be non-zero and finite; a zero force gives no
  release response, so the static deflection, S and the settling times have nothing to
  measure (``kind="zero_force"``).
- **Linear range** (refused for what scales with the force): the joint rotations of the
  static deflection under the held force (times the load's peak factor) must stay below
  :data:`LINEAR_ROTATION_LIMIT_RAD` (0.1 rad: sin q = q within 0.17 %, cos q = 1 within
  0.5 %). Beyond it the small-angle model is no model of the stand's deflection (thesis
  section 6.2: "valid when deflections are small"): the static deflections, the response
  and S raise :class:`ValidityError` (``kind="linear_range"``, ``scope="force"``); the
  modes, damping ratios and settling times, which do not depend on the size of the force,
  are still given. The message gives the largest force and the smallest joint stiffness
  that keep the design inside.
- **An underdamped first mode** (refused): eq. 1.4.1 needs one; a design whose every mode
  is overdamped has none (``kind="no_underdamped_mode"``).
- **Undamped** (warning): a first mode with damping ratio 0 never settles; the settling
  time is ``inf`` (``kind="undamped"``).
- **The window of S** (warning): S of eq. 2.1.2 sums the thesis's window, from the release
  (5.01 s) to t_end (20 s, section 2.1.7). A design whose 2 % settling time (eq. 1.4.1) is
  longer than that window has not settled inside it, so S measures only the motion inside
  the window (``kind="not_settled_in_window"``). The settling times and the release
  response themselves follow the design as long as it needs
  (:mod:`~microscope_support.dynamics.settling`).

A value outside its allowed range (``data/design_variables.csv``) is refused earlier, by
:class:`~microscope_support.design.Design`; outside its practical range (thesis section 4.3)
it gets a :class:`~microscope_support.design.PracticalRangeWarning`.

Errors raise :class:`ValidityError` (a :class:`~microscope_support.design.DesignError`, so a
``ValueError``); warnings are kept on the result (``Result.warnings``, ``Result.findings``)
and emitted once as :class:`ValidityWarning`.

>>> from microscope_support import load_design, evaluate
>>> from microscope_support.validity import ValidityError
>>> try:
...     evaluate(load_design().with_values(Fz=-1e9), configuration=4)
... except ValidityError as error:
...     print(error.findings[0].kind, error.findings[0].variables)
linear_range ('Fz', 'TAy')
"""
from __future__ import annotations

import math
import sys
import warnings
from dataclasses import dataclass, replace

import numpy as np

from microscope_support.design import Design, DesignError
from microscope_support.model.naming import COORDINATES, STIFFNESS_NAMES

__all__ = [
    "LINEAR_ROTATION_LIMIT_RAD", "ERROR", "WARNING", "Finding", "ValidityError", "ValidityWarning",
    "static_findings", "modal_findings", "mass_matrix_findings", "zero_force_finding", "check",
    "design_problems", "design_warnings", "limits", "emit", "raise_errors", "called_from_outside",
]

#: The small-rotation limit of the linear model [rad]: every joint rotation of the static
#: deflection under the held force must stay below it.
LINEAR_ROTATION_LIMIT_RAD = 0.1

#: Severities of a :class:`Finding`.
ERROR, WARNING = "error", "warning"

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
        :data:`ERROR` (the model cannot answer) or :data:`WARNING` (it answers, with a caveat).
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


def _where(configuration) -> str:
    return f" in configuration {configuration}" if isinstance(configuration, (int, np.integer)) else ""


def _force_text(force_n) -> str:
    return "(" + ", ".join(f"{value:.4g}" for value in np.asarray(force_n, dtype=float)) + ") N"


def zero_force_finding(configuration=None) -> Finding:
    """The finding for a held force that is zero."""
    return Finding("zero_force", ERROR,
                   "the held force (Fx, Fy, Fz) is zero: a release from no load has no response to "
                   "measure; allowed: a non-zero force [N]", configuration, _FORCE_NAMES)


def mass_matrix_findings(mass, configuration=None, eigenvalues=None) -> list[Finding]:
    """A finding if the mass matrix is not positive definite (no equation of motion).

    ``eigenvalues``: its symmetric eigenvalues if already computed
    (:func:`~microscope_support.dynamics.analysis.check_mass_matrix` returns them).
    """
    if eigenvalues is None:
        mass = np.asarray(mass, dtype=float)
        eigenvalues = np.linalg.eigvalsh((mass + mass.T) / 2)
    smallest = float(np.min(eigenvalues))
    if smallest > 0:
        return []
    return [Finding("mass_matrix", ERROR,
                    f"the mass matrix is not positive definite{_where(configuration)} (smallest eigenvalue "
                    f"{smallest:.3g}): the stand has no equation of motion; check the masses, inertias, "
                    f"lengths and centres of mass", configuration, (), -smallest)]


def static_findings(design: Design, configuration, static_coordinates, force_n) -> list[Finding]:
    """A finding if a joint rotation of the static deflection exceeds the linear range.

    With the diagonal joint stiffness K, q_i = (J^T F)_i / k_i exactly, so the message can
    give the two exact remedies: the largest force magnitude for this design and the
    smallest stiffness of the joint that rotates most.
    """
    rotation = np.abs(np.asarray(static_coordinates, dtype=float))
    worst = int(np.argmax(rotation))
    size = float(rotation[worst])
    if not size > LINEAR_ROTATION_LIMIT_RAD:
        return []
    coordinate = COORDINATES[worst]
    stiffness_name = STIFFNESS_NAMES[worst]
    force = np.asarray(force_n, dtype=float)
    max_force = float(np.linalg.norm(force)) * LINEAR_ROTATION_LIMIT_RAD / size
    min_stiffness = float(design[stiffness_name]) * size / LINEAR_ROTATION_LIMIT_RAD
    forces = tuple(name for name, value in zip(_FORCE_NAMES, force) if value != 0)
    message = (f"the static deflection under the held force {_force_text(force)} is beyond the linear "
               f"range of the model{_where(configuration)}: joint {coordinate[0]} rotates {size:.3g} rad "
               f"about {coordinate[1]} (limit {LINEAR_ROTATION_LIMIT_RAD} rad, the small-angle model); "
               f"allowed for this design: a force of at most {max_force:.3g} N, or "
               f"{stiffness_name} >= {min_stiffness:.3g} N*m/rad")
    return [Finding("linear_range", ERROR, message, configuration, forces + (stiffness_name,), size, "force")]


def modal_findings(configuration, damping_ratios, first_mode: int | None, settling_time_s: float,
                   window_s: float) -> list[Finding]:
    """Findings on the modes: no underdamped mode (error), an undamped first mode and a
    settling time longer than S's window (warnings)."""
    if first_mode is None:
        return [Finding("no_underdamped_mode", ERROR,
                        f"every mode is overdamped{_where(configuration)}, so eq. 1.4.1 has no first mode; "
                        f"lower the joint dampings (z..) or raise the stiffnesses", configuration,
                        ())]
    zeta = float(np.asarray(damping_ratios)[first_mode])
    if zeta == 0.0 or not math.isfinite(settling_time_s):
        return [Finding("undamped", WARNING,
                        f"the first mode is undamped{_where(configuration)} (damping ratio 0): the stand "
                        f"never settles, so the settling time is inf and S covers only its window",
                        configuration, ())]
    if settling_time_s > window_s:
        return [Finding("not_settled_in_window", WARNING,
                        f"the 2 % settling time {settling_time_s:.4g} s (eq. 1.4.1) is longer than the "
                        f"{window_s:.4g} s after the release that S of eq. 2.1.2 sums{_where(configuration)}: "
                        f"the response has not settled inside S's window, so S measures only that part",
                        configuration, (), settling_time_s)]
    return []


def called_from_outside(depth: int = 2) -> bool:
    """Whether the caller ``depth`` frames up is user code, not this package (whose own
    studies sweep such designs on purpose and report them in their tables)."""
    caller = sys._getframe(depth).f_globals.get("__name__", "")
    return not (caller == "microscope_support" or caller.startswith("microscope_support."))


def raise_errors(findings, scopes=("all",)) -> None:
    """Raise :class:`ValidityError` for the errors among ``findings`` whose scope is in
    ``scopes`` (if any)."""
    errors = [f for f in findings if f.severity == ERROR and f.scope in scopes]
    if errors:
        raise ValidityError(errors)


def emit(findings, stacklevel: int = 3) -> None:
    """Raise :class:`ValidityError` for the errors of scope ``"all"`` among ``findings``;
    warn (one :class:`ValidityWarning`) for the warnings and for the errors of scope
    ``"force"`` (raised when a force-dependent quantity is asked for)."""
    raise_errors(findings)
    messages = [f.message for f in findings if f.severity == WARNING or f.scope == "force"]
    if messages:
        warnings.warn("; ".join(messages), ValidityWarning, stacklevel=stacklevel)


def check(design: Design | None = None, configuration=4, *, force_n=None) -> list[Finding]:
    """Every finding of the validity check for one design in one configuration (none: the
    model answers without a caveat). Errors are returned, not raised.

    Parameters
    ----------
    design : Design, optional
        Default: :func:`~microscope_support.design.load_design`.
    configuration : int, mapping or None
        As for :func:`~microscope_support.dynamics.evaluation.evaluate`.
    force_n : (3,) array, optional
        Held force at the microscope [N]; default the design's (Fx, Fy, Fz).

    Returns
    -------
    list of Finding

    Examples
    --------
    >>> from microscope_support import load_design
    >>> [f.kind for f in check(load_design().with_values(TAy=1e-6), 4)]
    ['linear_range']
    >>> check(load_design(), 4)
    []
    """
    from microscope_support.dynamics.evaluation import evaluate

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        try:
            return list(evaluate(design, configuration, force_n=force_n).findings)
        except ValidityError as error:
            return [f if f.configuration is not None else replace(f, configuration=configuration)
                    for f in error.findings]


_CAUSE_GROUPS = {
    "mass_matrix": ("mass", "inertia", "length", "centre_of_mass", "angle", "geometry", "model"),
    "no_underdamped_mode": ("stiffness", "damping", "mass", "inertia", "length", "centre_of_mass", "model"),
    "linear_range": ("stiffness", "force", "mass", "length", "centre_of_mass", "model"),
    "zero_force": ("force",),
    "undamped": ("damping",),
    "not_settled_in_window": ("stiffness", "damping", "mass", "inertia", "length", "centre_of_mass", "model"),
    "model": ("mass", "inertia", "length", "centre_of_mass", "model"),
}


def _changed_variables(design: Design, kind: str) -> str:
    """The variables of ``design`` changed from its reading's initial design that can cause
    a finding of ``kind``."""
    from microscope_support.design import variables

    groups = variables()["group"]
    names = [name for name in design.changes() if groups.get(name) in _CAUSE_GROUPS.get(kind, ())]
    if not names:
        return "with the thesis's values of these variables"
    return "the changed variable(s) " + ", ".join(f"{name} = {design[name]:.6g}" for name in names)


def _summaries(design: Design, configurations, severity: str) -> list[str]:
    """One message per kind of finding of ``severity`` over ``configurations``."""
    from microscope_support.dynamics.analysis import ModelError
    from microscope_support.model.matrices import configuration_numbers

    found: dict[str, list[Finding]] = {}
    for configuration in configurations or configuration_numbers():
        try:
            findings = check(design, configuration)
        except ModelError as error:
            findings = [Finding("model", ERROR, str(error), configuration)]
        for finding in findings:
            if finding.severity == severity:
                found.setdefault(finding.kind, []).append(finding)
    messages = []
    for kind, entries in found.items():
        worst = max(entries, key=lambda entry: entry.size)
        numbers = ", ".join(str(entry.configuration) for entry in entries)
        where = f"configuration{'s' if len(entries) > 1 else ''} {numbers}"
        text = worst.message.replace(_where(worst.configuration), "")
        also = f" (worst: configuration {worst.configuration})" if len(entries) > 1 and worst.size > 0 else ""
        messages.append(f"{where}{also}: {text}; {_changed_variables(design, kind)}")
    return messages


def design_problems(design: Design, configurations=None) -> list[str]:
    """Why the model cannot answer for ``design`` (empty if it can), over configurations.

    One message per kind of error, naming the configurations it occurs in, the worst one
    and the changed variables that can cause it: the check the book's PARAMS validation and
    the command line run before anything else.

    Parameters
    ----------
    design : Design
    configurations : sequence of int, optional
        Default: every configuration of Table 2.1.

    Returns
    -------
    list of str

    Examples
    --------
    >>> from microscope_support import load_design
    >>> design_problems(load_design())
    []
    >>> print(design_problems(load_design().with_values(TAy=1e-3), [4])[0][:72])
    configuration 4: the static deflection under the held force (0, 0, -10) N
    """
    return _summaries(design, configurations, ERROR)


def design_warnings(design: Design, configurations=None) -> list[str]:
    """The caveats of the model's answers for ``design`` over configurations (the warnings
    of :func:`check`, summarised as :func:`design_problems` summarises the errors).

    Parameters
    ----------
    design : Design
    configurations : sequence of int, optional
        Default: every configuration of Table 2.1.

    Returns
    -------
    list of str
    """
    return _summaries(design, configurations, WARNING)


def limits() -> dict:
    """The numeric limits of the check, JSON-serialisable (for pages that repeat it)."""
    from microscope_support.dynamics.settling import default_window_s

    return {
        "linear_rotation_limit_rad": LINEAR_ROTATION_LIMIT_RAD,
        "objective_window_s": default_window_s(),
        "settling_band": 0.02,
        "errors": ["mass_matrix", "zero_force", "linear_range", "no_underdamped_mode"],
        "warnings": ["undamped", "not_settled_in_window"],
    }
