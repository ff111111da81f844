"""microscope_support: an open, linear model of a surgical microscope floor stand.

Reproduces the thesis "Vibration dissipation in a surgical microscope support system":
a 12-degree-of-freedom model derived with sympy, its modes, static deflection and
step-release response, the thesis's measures (settling time, objective S), the design
studies and the tuned mass damper.

>>> from microscope_support import load_design, evaluate
>>> result = evaluate(load_design().with_values(Mmic=12.0), configuration=4)
"""
from microscope_support.design import Design, DesignError, load_design
from microscope_support.dynamics.evaluation import Result, evaluate
from microscope_support.model.matrices import configuration_numbers

__all__ = ["Design", "DesignError", "Result", "evaluate", "load_design", "configuration_numbers"]
