"""The tuned mass damper (TMD) itself: its parameters, directions and errors.

Thesis section 5.2.1 models the TMD as "a sphere fixed to a translational spring-damper
module at the position of the CoM of the Yoke". Here it is a point mass ``m2`` [kg] that
moves relative to the Yoke's centre of mass along ``d`` orthonormal directions, each with a
spring ``k2 = m2 (2 pi f2)**2`` [N/m] and a viscous damper ``c2 = 2 zeta2 m2 (2 pi f2)``
[N s/m] (``zeta2`` referred to the damper's own frequency, as in Tables 5.2 and 5.3).

Directions (:data:`DIRECTIONS`):

``"horizontal"`` (default)
    Two DOFs along the Yoke frame's x and z axes. The Yoke hangs vertically whatever the
    configuration (the parallelogram, section 2.1.2), so these span the horizontal plane
    in every configuration. Section 5.1.3: "the largest vibrations were measured in the
    horizontal plane, one wants to keep the TMD in this direction too", and the damper it
    proposes is a ring around the Yoke on flexures, which is the same in every
    horizontal direction (isotropic): equal k2 and c2 along x and z.
``"force"``
    One DOF along the applied force (world z for the thesis's Fz): a damper along the
    direction of the excitation only, e.g. a linear guide.
``"3d"``
    Three DOFs (Yoke x, y, z), for comparison: the vertical direction is tuned too.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DIRECTIONS", "DamperError", "TunedMassDamper"]

#: Allowed ``directions`` and the damper's directions in the Yoke frame (None: along the force).
DIRECTIONS = {
    "horizontal": np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]),
    "force": None,
    "3d": np.eye(3),
}


class DamperError(ValueError):
    """A tuned-mass-damper parameter is missing or outside its allowed range."""


def _finite(name: str, value, unit: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise DamperError(f"{name} must be a number [{unit}], got {value!r}") from None
    if not math.isfinite(value):
        raise DamperError(f"{name} = {value} is not finite")
    return value


@dataclass(frozen=True)
class TunedMassDamper:
    """A TMD: mass, tuning frequency, damping ratio and directions.

    Attributes
    ----------
    mass_kg : float
        ``m2`` >= 0 [kg]; 0 means no damper.
    frequency_hz : float
        ``f2 = sqrt(k2/m2)/(2 pi)`` > 0 [Hz] (printed as "omega_2 [Hz]" in Tables 5.2-5.3).
    damping_ratio : float
        ``zeta2 = c2/(2 m2 2 pi f2)`` >= 0.
    directions : {"horizontal", "force", "3d"}
        See the module docstring.
    """

    mass_kg: float
    frequency_hz: float
    damping_ratio: float
    directions: str = "horizontal"

    def __post_init__(self):
        m2 = _finite("m2_kg", self.mass_kg, "kg")
        if m2 < 0:
            raise DamperError(f"m2_kg = {m2:g} is out of range; allowed: m2_kg >= 0 kg (0 = no damper)")
        f2 = _finite("f2_hz", self.frequency_hz, "Hz")
        if f2 <= 0:
            raise DamperError(f"f2_hz = {f2:g} is out of range; allowed: f2_hz > 0 Hz")
        zeta2 = _finite("zeta2", self.damping_ratio, "-")
        if zeta2 < 0:
            raise DamperError(f"zeta2 = {zeta2:g} is out of range; allowed: zeta2 >= 0")
        if not isinstance(self.directions, str) or self.directions not in DIRECTIONS:
            raise DamperError(f"directions = {self.directions!r} is not one of {tuple(DIRECTIONS)}")
        object.__setattr__(self, "mass_kg", m2)
        object.__setattr__(self, "frequency_hz", f2)
        object.__setattr__(self, "damping_ratio", zeta2)

    @property
    def stiffness_n_per_m(self) -> float:
        """``k2 = m2 (2 pi f2)**2`` [N/m] per direction."""
        return self.mass_kg * (2 * math.pi * self.frequency_hz) ** 2

    @property
    def damping_n_s_per_m(self) -> float:
        """``c2 = 2 zeta2 m2 (2 pi f2)`` [N s/m] per direction."""
        return 2 * self.damping_ratio * self.mass_kg * 2 * math.pi * self.frequency_hz

    @property
    def n_directions(self) -> int:
        matrix = DIRECTIONS[self.directions]
        return 1 if matrix is None else matrix.shape[1]

    def retuned(self, frequency_hz: float | None = None, damping_ratio: float | None = None) -> TunedMassDamper:
        """The same damper with another frequency and/or damping ratio.

        Parameters
        ----------
        frequency_hz : float, optional
            New tuning frequency f2 [Hz] (default: unchanged).
        damping_ratio : float, optional
            New damping ratio zeta2 [-] (default: unchanged).
        """
        return dataclasses.replace(
            self,
            frequency_hz=self.frequency_hz if frequency_hz is None else frequency_hz,
            damping_ratio=self.damping_ratio if damping_ratio is None else damping_ratio,
        )

    def with_directions(self, directions: str) -> TunedMassDamper:
        """The same damper with its springs along other directions.

        Parameters
        ----------
        directions : str
            One of :data:`DIRECTIONS` (``"horizontal"``, ``"force"``, ...).
        """
        return dataclasses.replace(self, directions=directions)
