"""microscope_support: an open, linear model of a surgical microscope floor stand.

Reproduces the thesis "Vibration dissipation in a surgical microscope support system":
a 12-degree-of-freedom model derived with sympy, its modes, static deflection and
step-release response, the thesis's measures (settling time, objective S), the design
studies and the tuned mass damper.

>>> from microscope_support import load_design, evaluate
>>> result = evaluate(load_design().with_values(Mmic=12.0), configuration=4)
>>> result.summary()                               # doctest: +SKIP
{'first_frequency_hz': 2.9..., 'damping_ratio': 0.02..., 'static_deflection_mm': 1.2...,
 'settling_time_s': 8.9..., 'objective_s_mm': 3...}

``variables()`` lists every design variable with its unit, allowed range and the ranges of
chapter 4. Axes: x and z horizontal, y vertical (up), as in the thesis's Adams model.
The command line ``microscope-support`` (or ``python -m microscope_support``) evaluates
designs, lists variables and runs the book's chapters; see ``microscope-support --help``.
"""
from microscope_support.design import Design, DesignError, PracticalRangeWarning, load_design, variables
from microscope_support.dynamics.evaluation import Result, evaluate
from microscope_support.model.matrices import configuration_numbers

__version__ = "0.2.0"

__all__ = ["Design", "DesignError", "PracticalRangeWarning", "Result", "evaluate", "load_design",
           "configuration_numbers", "variables", "__version__"]
