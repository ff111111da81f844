"""Names and layout of the stand model (no sympy; shared by derivation and evaluation).

The reading-dependent choices (which frame each joint's springs act in, the Support's
inertia axes, the Yoke's orientation) are recorded here with their evidence in
book/model-readings.md.
"""

from __future__ import annotations

__all__ = [
    "JOINTS",
    "AXES",
    "COORDINATES",
    "BODIES",
    "POINTS",
    "JOINT_SPRING_FRAMES",
    "SUPPORT_INERTIA_FRAME",
    "STIFFNESS_NAMES",
    "DAMPING_NAMES",
    "PARAMETER_NAMES",
    "YOKE_ORIENTATION",
]

#: Joints in chain order and their axes; q is ordered joint-major.
JOINTS = ("O", "A", "B", "C")
AXES = ("x", "y", "z")
COORDINATES = tuple(f"{j}{a}" for j in JOINTS for a in AXES)

#: Bodies in chain order (thesis link numbers 1-4, then the microscope).
BODIES = ("Base", "Support", "Arm", "Yoke", "Microscope")

#: Points whose motion the analyses report: body centres of mass and points A-D
#: (Figure 1.2a, Table 3.1). "Microscope" is the microscope's centre of mass.
POINTS = ("CoM Base", "CoM Support", "CoM Arm", "CoM Yoke", "Microscope", "O", "A", "B", "C", "D")

#: The frame in which each joint's three springs act (the reading chosen by evidence in
#: book/model-readings.md): joints O and A in the Base (= ground) frame; B in the Arm's
#: frame turned by axes 1 and 2 but not tilted by axis 3 (x along the Arm's plan
#: direction, y vertical); C in the Yoke frame (vertical, turned with the Arm).
JOINT_SPRING_FRAMES = {"O": "base", "A": "base", "B": "arm_yaw", "C": "yoke"}

#: The principal axes of the Support's inertia: along the inclined link (y along it).
SUPPORT_INERTIA_FRAME = "support"

# Arguments of the generated functions.
_GEOMETRY = (
    "L1",
    "L2",
    "L3",
    "L4",
    "support_inclination",
    "CoM1",
    "CoM2",
    "CoM3",
    "CoM4",
    "axis1",
    "axis2",
    "axis3",
    "axis4",
    "axis5",
    "axis6",
    "mic_offset",
)
_INERTIAL = (
    "M1",
    "M2",
    "M3",
    "M4",
    "Mmic",
    "1-Ixx",
    "1-Iyy",
    "1-Izz",
    "2-Ixx",
    "2-Iyy",
    "2-Izz",
    "3-Ixx",
    "3-Iyy",
    "3-Izz",
    "4-Ixx",
    "4-Iyy",
    "4-Izz",
    "Imic",
    "mic_inertia_ratio_x",
    "mic_inertia_ratio_z",
)
STIFFNESS_NAMES = tuple(f"T{c}" for c in COORDINATES)
DAMPING_NAMES = tuple(f"z{c}" for c in COORDINATES)

#: Argument order of every generated function.
PARAMETER_NAMES = _GEOMETRY + _INERTIAL


#: Whether the Yoke hangs vertically whatever axis 3 (the parallelogram, section 2.1.2)
#: or turns with the Arm.
YOKE_ORIENTATION = "vertical"
