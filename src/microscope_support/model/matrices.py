"""Numeric evaluation of the linear stand model: matrices for a design and configuration.

The symbolic model is in :mod:`microscope_support.model.derivation`; this module evaluates the
generated functions (:mod:`microscope_support.model.codegen`) for a :class:`~.design.Design`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache, lru_cache

import numpy as np

from microscope_support.model import codegen
from microscope_support import data_files
from microscope_support.model import naming
from microscope_support.design import Design, DesignError, _check_value

__all__ = [
    "POINTS",
    "COORDINATES",
    "configuration_numbers",
    "configuration_angles",
    "check_configurations",
    "StandMatrices",
    "model_parameters",
    "stand_matrices",
]

POINTS = naming.POINTS
COORDINATES = naming.COORDINATES
_MIC = POINTS.index("Microscope")
_PARAMETER_INDEX = {name: i for i, name in enumerate(naming.PARAMETER_NAMES)}


@lru_cache(maxsize=1)
def _configuration_angles() -> dict[int, dict[str, float]]:
    table = data_files.configurations_table()
    out = {}
    for row in table.itertuples():
        # Table 2.2's initial values (axis1 = axis2 = -pi/2) are configuration 1, which
        # Table 2.1 calls 90 degrees: the thesis's angles are the negatives of ours.
        # Axis 3 positive lifts the Arm (book/model-readings.md).
        a12 = -math.radians(row.axis1_2_deg)
        out[int(row.number)] = {"axis1": a12, "axis2": a12, "axis3": math.radians(row.axis3_deg)}
    return out


def configuration_numbers() -> tuple[int, ...]:
    """The configuration numbers of Table 2.1."""
    return tuple(sorted(_configuration_angles()))


def configuration_angles(configuration) -> dict[str, float]:
    """Axis angles [rad] of a configuration.

    Parameters
    ----------
    configuration : int or mapping or None
        A number of Table 2.1 (1-6), or a mapping of axis names (``axis1`` ... ``axis6``)
        to angles in rad, or None (keep the design's own angles).
    """
    if configuration is None:
        return {}
    if isinstance(configuration, Mapping):
        out = {}
        for name, value in configuration.items():
            if name not in ("axis1", "axis2", "axis3", "axis4", "axis5", "axis6"):
                raise DesignError(f"configuration angle {name!r} is not one of axis1..axis6")
            out[name] = _check_value(name, value)
        return out
    table = _configuration_angles()
    if (
        isinstance(configuration, bool)
        or not isinstance(configuration, (int, np.integer))
        or int(configuration) not in table
    ):
        raise DesignError(
            f"configuration {configuration!r} is not one of {sorted(table)} (Table 2.1) nor a mapping of axis angles"
        )
    return dict(table[int(configuration)])


def check_configurations(configurations=None) -> tuple[int, ...]:
    """Configuration numbers of Table 2.1 (``data/configurations.csv``), checked.

    ``None`` gives all of them; one number or a sequence of numbers is checked against
    the table (a clear :class:`DesignError` naming the allowed numbers otherwise).

    Parameters
    ----------
    configurations : int or sequence of int, optional
        Configuration numbers of Table 2.1 (default: all).
    """
    allowed = configuration_numbers()
    if configurations is None:
        return allowed
    if isinstance(configurations, (int, np.integer)) and not isinstance(configurations, bool):
        configurations = (configurations,)
    if isinstance(configurations, str):
        raise DesignError(
            f"configurations {configurations!r} is text: give one or more of Table 2.1's numbers {list(allowed)}"
        )
    configurations = tuple(configurations)
    if not configurations:
        raise DesignError(f"configurations is empty: give one or more of Table 2.1's numbers {list(allowed)}")
    for c in configurations:
        if isinstance(c, bool) or not isinstance(c, (int, np.integer)) or int(c) not in allowed:
            raise DesignError(f"configuration {c!r} is not one of {list(allowed)} (Table 2.1)")
    return tuple(int(c) for c in configurations)


@dataclass(frozen=True)
class StandMatrices:
    """The linear model of one design in one configuration (SI units).

    M q'' + C q' + K q = J_mic^T f(t), with q the 12 joint rotations [rad]
    (``COORDINATES``), f a force [N] at the microscope.

    Parameters
    ----------
    mass : (12, 12) array
        Mass matrix M [kg m^2] (coordinates: joint rotations [rad]).
    stiffness : (12, 12) array
        Stiffness matrix K [N m/rad].
    damping : (12, 12) array
        Damping matrix C [N m s/rad].
    point_jacobians : (points, 3, 12) array
        Displacement [m] of each point of :data:`POINTS` per unit rotation.
    parameters : tuple
        The values of ``naming.PARAMETER_NAMES`` the matrices were built from.
    variant : dict, optional
        Reading options of the generated functions (None: those the model chose).
    """

    mass: np.ndarray  #: (12, 12) [kg m^2]
    stiffness: np.ndarray  #: (12, 12) [N m/rad], diagonal
    damping: np.ndarray  #: (12, 12) [N m s/rad], diagonal
    point_jacobians: np.ndarray  #: (len(POINTS), 3, 12) [m/rad], rows in world x, y, z
    parameters: tuple  #: the values fed to the generated functions
    variant: dict | None = None  #: reading options of the generated functions (None: chosen)

    @property
    def microscope_jacobian(self) -> np.ndarray:
        """(3, 12) velocity Jacobian of the microscope's centre of mass [m/rad]."""
        return self.point_jacobians[_MIC]

    def point_positions(self) -> np.ndarray:
        """(len(POINTS), 3) equilibrium positions [m] of ``POINTS``."""
        return np.asarray(codegen.generated_functions(**(self.variant or {}))["point_positions"](*self.parameters)).T

    def spring_axes(self) -> np.ndarray:
        """(3, 12) world directions of the generalised rotations."""
        return np.asarray(codegen.generated_functions(**(self.variant or {}))["spring_axes"](*self.parameters))


def model_parameters(design: Design, configuration=None) -> tuple:
    """Values of ``naming.PARAMETER_NAMES`` for a design in a configuration.

    Parameters
    ----------
    design : Design
        The design.
    configuration : int or mapping, optional
        A configuration of Table 2.1, or axis angles ``{"axis1": ..., "axis3": ...}`` [rad].
    """
    if type(configuration) is int:
        overrides = _configuration_overrides(configuration)
    else:
        overrides = tuple((_PARAMETER_INDEX[n], v) for n, v in configuration_angles(configuration).items())
    values = design.values_of(naming.PARAMETER_NAMES)
    if not overrides:
        return values
    params = list(values)
    for index, value in overrides:
        params[index] = value
    return tuple(params)


@cache
def _configuration_overrides(configuration: int) -> tuple[tuple[int, float], ...]:
    """(index in PARAMETER_NAMES, angle) of a configuration of Table 2.1 (a refused number
    raises, and is not cached)."""
    return tuple((_PARAMETER_INDEX[n], v) for n, v in configuration_angles(configuration).items())


def _diagonal_matrix(values) -> np.ndarray:
    """np.diag(values), filled through a strided view (cheaper for a short tuple)."""
    n = len(values)
    matrix = np.zeros((n, n))
    matrix.reshape(-1)[:: n + 1] = values
    return matrix


def stand_matrices(design: Design, configuration=None, variant: dict | None = None) -> StandMatrices:
    """Mass, stiffness and damping matrices and point Jacobians of a design.

    Parameters
    ----------
    design : Design
    configuration : int, mapping or None
        See :func:`configuration_angles`.
    variant : dict, optional
        An alternative reading of the model (keyword arguments of
        :func:`codegen.generated_functions`), for comparing readings; default the chosen one.
    """
    params = model_parameters(design, configuration)
    # One generated function for M and every point's Jacobian (shared subexpressions).
    mass, jac = codegen.stand_system(**(variant or {}))(*params)
    stiffness = _diagonal_matrix(design.values_of(naming.STIFFNESS_NAMES))
    damping = _diagonal_matrix(design.values_of(naming.DAMPING_NAMES))
    return StandMatrices(mass, stiffness, damping, jac, params, variant)
