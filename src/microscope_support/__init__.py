"""microscope_support: an open, linear model of a surgical microscope floor stand.

Reproduces the thesis "Vibration dissipation in a surgical microscope support system":
a 12-degree-of-freedom model derived with sympy, its modes, static deflection and
step-release response, the thesis's measures (settling time, objective S), the design
studies and the tuned mass damper.

>>> from microscope_support import load_design, evaluate
>>> result = evaluate(load_design().with_values(Mmic=12.0), configuration=4)
>>> result.summary()                               # doctest: +NUMBER, +NORMALIZE_WHITESPACE
{'first_frequency_hz': 2.93, 'damping_ratio': 0.025, 'static_deflection_mm': 1.152,
 'settling_time_s': 8.51, 'objective_s_mm': 34.99}

``variables()`` lists every design variable with its unit, allowed range and the ranges of
chapter 4. Axes: x and z horizontal, y vertical (up), as in the thesis's Adams model.
The design studies (:mod:`microscope_support.studies`: ``one_at_a_time``,
``minimise_settling_time``, ``model_sensitivity``) and the tuned mass damper
(:mod:`microscope_support.damper`: ``TunedMassDamper``, ``evaluate_with_damper``,
``robust_damper``) are importable from here too; they load when first used, so that
``import microscope_support`` stays quick. The command line ``microscope-support`` (or
``python -m microscope_support``) evaluates designs, lists variables and runs the book's
chapters; see ``microscope-support --help``.
"""

from __future__ import annotations

import importlib
from typing import Any

from microscope_support.design import Design, DesignError, PracticalRangeWarning, load_design, variables
from microscope_support.dynamics.evaluation import Result, evaluate
from microscope_support.model.matrices import configuration_numbers

#: The package's version, stated here only (pyproject.toml reads it; CHANGELOG.md, CITATION.cff).
__version__ = "0.2.0"

# The studies and the damper import scipy.optimize and scipy.stats (about 2 s): loaded on
# first use (PEP 562) rather than with the package.
_LAZY = {
    "one_at_a_time": "microscope_support.studies",
    "minimise_settling_time": "microscope_support.studies",
    "model_sensitivity": "microscope_support.studies",
    "TunedMassDamper": "microscope_support.damper",
    "evaluate_with_damper": "microscope_support.damper",
    "robust_damper": "microscope_support.damper",
}

__all__ = [
    "Design",
    "DesignError",
    "PracticalRangeWarning",
    "Result",
    "evaluate",
    "load_design",
    "configuration_numbers",
    "variables",
    "__version__",
    "one_at_a_time",
    "minimise_settling_time",
    "model_sensitivity",  # the keys of _LAZY
    "TunedMassDamper",
    "evaluate_with_damper",
    "robust_damper",
]


def __getattr__(name: str) -> Any:
    """The studies' and the damper's entry points, imported when first asked for.

    Parameters
    ----------
    name : str
        The attribute asked for.
    """
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'microscope_support' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
