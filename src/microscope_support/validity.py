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

The checks themselves (the :class:`Finding` record, one function per limit) live in
:mod:`microscope_support.dynamics.findings`, below ``evaluate`` in the import graph; this
module is their public face and adds the checks over configurations.

>>> import warnings
>>> from microscope_support import load_design, evaluate
>>> from microscope_support.validity import ValidityError, ValidityWarning
>>> with warnings.catch_warnings():
...     warnings.simplefilter("ignore")
...     result = evaluate(load_design().with_values(Fz=-1e9), configuration=4)
>>> result.within_linear_range, round(result.first_frequency_hz, 2)
(False, 3.04)
>>> try:
...     result.static_deflection_mm
... except ValidityError as error:
...     print(error.findings[0].kind, error.findings[0].variables)
linear_range ('Fz', 'TBx')
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from microscope_support.design import READINGS, Design, load_design, variables
from microscope_support.dynamics.analysis import MAX_MASS_CONDITION, PASSIVE_TOLERANCE, ModelError
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.dynamics.findings import (
    ERROR,
    LINEAR_ROTATION_LIMIT_RAD,
    WARNING,
    Finding,
    ValidityError,
    ValidityWarning,
    called_from_outside,
    emit,
    mass_matrix_findings,
    modal_findings,
    raise_errors,
    static_findings,
    where,
    zero_force_finding,
)
from microscope_support.dynamics.settling import BAND, default_window_s
from microscope_support.model.matrices import configuration_numbers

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
    "check",
    "design_problems",
    "design_warnings",
    "limits",
    "emit",
    "raise_errors",
    "called_from_outside",
    "validate_design_overrides",
    "check_design",
]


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
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        try:
            return list(evaluate(design, configuration, force_n=force_n).findings)
        except ValidityError as error:
            return [
                f if f.configuration is not None else replace(f, configuration=configuration) for f in error.findings
            ]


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
    groups = variables()["group"]
    names = [name for name in design.changes() if groups.get(name) in _CAUSE_GROUPS.get(kind, ())]
    if not names:
        return "with the thesis's values of these variables"
    return "the changed variable(s) " + ", ".join(f"{name} = {design[name]:.6g}" for name in names)


def _summaries(design: Design, configurations, severity: str) -> list[str]:
    """One message per kind of finding of ``severity`` over ``configurations``."""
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
        places = f"configuration{'s' if len(entries) > 1 else ''} {numbers}"
        text = worst.message.replace(where(worst.configuration), "")
        also = f" (worst: configuration {worst.configuration})" if len(entries) > 1 and worst.size > 0 else ""
        messages.append(f"{places}{also}: {text}; {_changed_variables(design, kind)}")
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
    >>> print(design_problems(load_design().with_values(TAy=1e-3), [4])[0][:74])
    configuration 4: the static deflection under the held force (0, 0, -10) N
    """
    return _summaries(design, configurations, ERROR)


def design_warnings(design: Design, configurations=None) -> list[str]:
    """The caveats of the model's answers for ``design`` over configurations (the warnings
    of :func:`check`, summarised as :func:`design_problems` summarises the errors).

    Parameters
    ----------
    design, configurations
        As for :func:`design_problems`.

    Returns
    -------
    list of str
    """
    return _summaries(design, configurations, WARNING)


def limits() -> dict:
    """The numeric limits of the check, JSON-serialisable (for pages that repeat it): the
    small-angle limit, S's window, the settling band and the double-precision limits of
    :mod:`microscope_support.dynamics.analysis`."""
    return {
        "linear_rotation_limit_rad": LINEAR_ROTATION_LIMIT_RAD,
        "objective_window_s": default_window_s(),
        "settling_band": BAND,
        "max_mass_condition": MAX_MASS_CONDITION,
        "passive_tolerance": PASSIVE_TOLERANCE,
        "errors": ["mass_matrix", "zero_force", "linear_range", "no_underdamped_mode"],
        "warnings": ["undamped", "not_settled_in_window"],
    }


def validate_design_overrides(
    overrides: Any, base: Design | None = None, where: str = "design"
) -> tuple[dict[str, Any], list[str]]:
    """The design ``overrides`` (name -> value) as :meth:`Design.with_values
    <microscope_support.design.Design.with_values>` takes them, and what it refuses: all
    together (variables may constrain each other, as a link's principal inertias do), else
    each alone, so that every bad one is named.

    Parameters
    ----------
    overrides : mapping of str to number, or None
        What a reader gives (a PARAMS file's ``design:``, a notebook's ``design_overrides``).
    base : Design, optional
        The design they change (default: :func:`~microscope_support.design.load_design`).
    where : str
        How the messages name the overrides (``design.TAy = ...``).

    Returns
    -------
    tuple of (dict, list of str)
        The overrides as floats (as given if any is refused) and the problems (empty if none).

    Examples
    --------
    >>> validate_design_overrides({"TAy": "6.0e4"})
    ({'TAy': 60000.0}, [])
    >>> validate_design_overrides({"Mmic": -1.0})[1]
    ["design.Mmic = -1.0: design variable 'Mmic' = -1 is out of range; allowed: Mmic > 0 kg"]
    """
    if not isinstance(overrides, Mapping | None):
        return {}, [f"{where} = {overrides!r}: must be a mapping of design variable name -> value"]
    if not overrides:
        return {}, []
    base = load_design() if base is None else base
    try:
        checked = base.with_values(**overrides)
        return {name: float(checked[name]) for name in overrides}, []
    except (ValueError, TypeError) as together:
        errors = []
        for name, value in overrides.items():
            try:
                base.with_values(**{name: value})
            except (ValueError, TypeError) as error:
                errors.append(f"{where}.{name} = {value!r}: {error}")
        return dict(overrides), errors or [f"{where} (all overrides together) = {dict(overrides)!r}: {together}"]


def check_design(overrides: Mapping[str, Any], readings=("literal",)) -> tuple[list[str], list[str]]:
    """Why the model cannot answer for the thesis design with ``overrides`` in each of
    ``readings`` (:func:`design_problems`), and the overrides outside their practical range
    (thesis section 4.3; the model still evaluates them).

    Parameters
    ----------
    overrides : mapping of str to float
        Design variables as :func:`validate_design_overrides` returns them.
    readings : sequence of str
        Model readings; one that is not in :data:`~microscope_support.design.READINGS` is
        skipped (the caller names it as a bad choice).

    Returns
    -------
    tuple of (list of str, list of str)
        The problems (each prefixed with its reading when there are several) and the warnings.
    """
    problems: list[str] = []
    found_warnings: list[str] = []
    for reading in [reading for reading in readings if reading in READINGS]:
        design = load_design(reading).with_values(**dict(overrides))
        prefix = f"(reading {reading!r}) " if len(readings) > 1 else ""
        problems += [prefix + p for p in design_problems(design) if prefix + p not in problems]
        found_warnings += [m for m in design.practical_range_problems(list(overrides)) if m not in found_warnings]
    return problems, found_warnings
