"""Symbolic derivation of the linear stand model (sympy, TMT method).

The stand (thesis section 2.1.1, Figure 2.1) is a serial chain of four rigid links
(Base, Support, Arm, Yoke) and an end mass (the microscope), connected by four spherical
joints O, A, B and C. In each joint the three small relative rotations are resisted by
three independent torsional springs and dampers. Gravity is off (section 2.1.2), so the
equilibrium is the undeformed configuration and the model is linear in the 12 joint
rotations

    q = (q_Ox, q_Oy, q_Oz, q_Ax, ..., q_Cz)   [rad],

each the component of a joint's small relative rotation vector along an axis of the
joint's spring frame (see ``JOINT_SPRING_FRAMES`` and book/model-readings.md).

The TMT method: for body i let T_i(q0) be the 6x12 Jacobian of its twist
(angular velocity, centre-of-mass velocity) with respect to q-dot at the equilibrium.
Then

    M = sum_i T_i^T diag(R_i I_i R_i^T, m_i 1) T_i,     K = diag(k),     C = diag(c),

and a force f at a point P enters as the generalised force J_P^T f. Everything here is
symbolic in all design variables and configuration angles; :mod:`microscope_support.model.matrices`
evaluates it numerically through functions generated once and cached on disk.
"""

from __future__ import annotations

import sympy as sp

from microscope_support.model.naming import (
    AXES,  # noqa: F401
    BODIES,
    COORDINATES,
    DAMPING_NAMES,
    JOINT_SPRING_FRAMES,  # noqa: F401
    JOINTS,
    PARAMETER_NAMES,
    POINTS,
    STIFFNESS_NAMES,
    SUPPORT_INERTIA_FRAME,
    YOKE_ORIENTATION,
)

__all__ = [
    "symbol_name",
    "SYMBOLS",
    "rot_x",
    "rot_y",
    "rot_z",
    "frames",
    "points",
    "spring_axes",
    "angular_jacobian",
    "point_jacobian",
    "body_inertias",
    "derive",
    "reduced_equations",
    "latex_names",
]


def symbol_name(name: str) -> str:
    """The Python identifier used for a design variable (``1-Ixx`` -> ``I1xx``).

    Parameters
    ----------
    name : str
        A design variable's name.
    """
    if name[0].isdigit():
        return "I" + name.replace("-I", "")
    return name


SYMBOLS = {name: sp.Symbol(symbol_name(name), real=True) for name in PARAMETER_NAMES}


def rot_x(angle):
    """Rotation matrix about x by ``angle`` (sympy).

    Parameters
    ----------
    angle : sympy expression
        The angle [rad].
    """
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(angle):
    """Rotation matrix about y by ``angle`` (sympy).

    Parameters
    ----------
    angle : sympy expression
        The angle [rad].
    """
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(angle):
    """Rotation matrix about z by ``angle`` (sympy).

    Parameters
    ----------
    angle : sympy expression
        The angle [rad].
    """
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def frames(s=SYMBOLS, yoke_orientation=None):
    """Orientation (body-to-world rotation) of every body and spring frame.

    World axes as in Adams: y vertical (up), x and z horizontal; configuration 4
    ("straight") has the Support and Arm in the x-y plane pointing along +x.

    Parameters
    ----------
    s : dict
        Symbols by design variable name (default :data:`SYMBOLS`).
    yoke_orientation : str, optional
        A reading's orientation of the Yoke frame (default :data:`~microscope_support.model.naming.YOKE_ORIENTATION`).
    """
    yaw1 = rot_y(s["axis1"])  # axis 1: Support about the vertical at A
    yaw2 = yaw1 * rot_y(s["axis2"])  # axis 2: Arm about the vertical at B
    # Support: y along the link, inclined support_inclination above the horizontal.
    support = yaw1 * rot_z(s["support_inclination"] - sp.pi / 2)
    arm = yaw2 * rot_z(s["axis3"])  # axis 3: parallelogram, +: Arm up
    if (yoke_orientation or YOKE_ORIENTATION) == "vertical":
        yoke = yaw2 * rot_y(s["axis4"])  # parallelogram keeps the Yoke vertical
    else:
        yoke = arm * rot_y(s["axis4"])
    microscope = yoke * rot_x(s["axis5"]) * rot_z(s["axis6"])
    return {
        "base": sp.eye(3),
        "support_yaw": yaw1,
        "support": support,
        "arm_yaw": yaw2,
        "arm": arm,
        "yoke": yoke,
        "microscope": microscope,
    }


def points(s=SYMBOLS, fr=None):
    """World positions [m] of the joints, point D and the centres of mass.

    Parameters
    ----------
    s : dict
        Symbols by design variable name (default :data:`SYMBOLS`).
    fr : dict, optional
        Frames from :func:`frames` (default: computed from ``s``).
    """
    fr = fr or frames(s)
    ey = sp.Matrix([0, 1, 0])
    O = sp.zeros(3, 1)
    A = O + s["L1"] * ey
    B = A + fr["support"] * sp.Matrix([0, s["L2"], 0])
    C = B + fr["arm"] * sp.Matrix([s["L3"], 0, 0])
    D = C + fr["yoke"] * sp.Matrix([0, -s["L4"], 0])
    # Centres of mass as a fraction of the link length from the proximal joint.
    return {
        "O": O,
        "A": A,
        "B": B,
        "C": C,
        "D": D,
        "CoM Base": O + s["CoM1"] * (A - O),
        "CoM Support": A + s["CoM2"] * (B - A),
        "CoM Arm": B + s["CoM3"] * (C - B),
        "CoM Yoke": C + s["CoM4"] * (D - C),
        # The microscope's centre of mass: at D in the literal reading (section 4.1.5),
        # mic_offset further down the microscope's axis in the updated reading.
        "Microscope": D + fr["microscope"] * sp.Matrix([0, -s["mic_offset"], 0]),
    }


# Which joints move which body / point (the chain is serial).
_BODY_JOINTS = {"Base": 1, "Support": 2, "Arm": 3, "Yoke": 4, "Microscope": 4}
_POINT_BODY = {
    "O": "Base",
    "A": "Base",
    "B": "Support",
    "C": "Arm",
    "D": "Yoke",
    "CoM Base": "Base",
    "CoM Support": "Support",
    "CoM Arm": "Arm",
    "CoM Yoke": "Yoke",
    "Microscope": "Microscope",
}
_JOINT_POINT = {"O": "O", "A": "A", "B": "B", "C": "C"}


def spring_axes(fr, spring_frames=None):
    """World directions of the 12 generalised rotations (3x12).

    Parameters
    ----------
    fr : dict
        Frames from :func:`frames`.
    spring_frames : dict, optional
        Frame of each joint's springs (default :data:`~microscope_support.model.naming.JOINT_SPRING_FRAMES`).
    """
    spring_frames = spring_frames or JOINT_SPRING_FRAMES
    return sp.Matrix.hstack(*[fr[spring_frames[j]] for j in JOINTS])


def angular_jacobian(body, axes):
    """3x12 Jacobian of a body's angular velocity with respect to q-dot.

    Parameters
    ----------
    body : str
        A body of :data:`~microscope_support.model.naming.BODIES`.
    axes : sympy Matrix
        The 3x12 spring axes (:func:`spring_axes`).
    """
    n = 3 * _BODY_JOINTS[body]
    return sp.Matrix.hstack(axes[:, :n], sp.zeros(3, 12 - n))


def point_jacobian(point, pts, axes):
    """3x12 Jacobian of a point's velocity with respect to q-dot: e_k x (P - J_k).

    Parameters
    ----------
    point : str
        A point of :func:`points`.
    pts : dict
        World positions of the points (:func:`points`).
    axes : sympy Matrix
        The 3x12 spring axes (:func:`spring_axes`).
    """
    P = pts[point]
    n_joints = _BODY_JOINTS[_POINT_BODY[point]]
    if point in ("O", "A", "B", "C"):
        # A joint point moves with the joints before it only (its own joint is at it).
        n_joints = JOINTS.index(point)
    cols = []
    for k in range(12):
        j = JOINTS[k // 3]
        if k // 3 < n_joints:
            cols.append(axes[:, k].cross(P - pts[_JOINT_POINT[j]]))
        else:
            cols.append(sp.zeros(3, 1))
    return sp.Matrix.hstack(*cols)


def body_inertias(s=SYMBOLS):
    """Central principal inertia tensors [kg m^2] in each body's own frame.

    Parameters
    ----------
    s : dict
        Symbols by design variable name (default :data:`SYMBOLS`).
    """
    d = sp.diag
    return {
        "Base": d(s["1-Ixx"], s["1-Iyy"], s["1-Izz"]),
        "Support": d(s["2-Ixx"], s["2-Iyy"], s["2-Izz"]),
        "Arm": d(s["3-Ixx"], s["3-Iyy"], s["3-Izz"]),
        "Yoke": d(s["4-Ixx"], s["4-Iyy"], s["4-Izz"]),
        # A sphere (section 4.1.5) when both ratios are 1 (the literal reading); the updated
        # reading fits Imic about the vertical and the ratios of the horizontal axes to it.
        "Microscope": d(s["Imic"] * s["mic_inertia_ratio_x"], s["Imic"], s["Imic"] * s["mic_inertia_ratio_z"]),
    }


_BODY_FRAME = {
    "Base": "base",
    "Support": SUPPORT_INERTIA_FRAME,
    "Arm": "arm",
    "Yoke": "yoke",
    "Microscope": "microscope",
}
_BODY_MASS = {"Base": "M1", "Support": "M2", "Arm": "M3", "Yoke": "M4", "Microscope": "Mmic"}
_BODY_COM = {
    "Base": "CoM Base",
    "Support": "CoM Support",
    "Arm": "CoM Arm",
    "Yoke": "CoM Yoke",
    "Microscope": "Microscope",
}


def derive(spring_frames=None, support_inertia_frame=None, yoke_orientation=None):
    """Derive the model symbolically.

    Parameters
    ----------
    spring_frames : dict, optional
        Frame of each joint's springs (default the model's).
    support_inertia_frame : str, optional
        Frame of the Support's principal inertias (default the model's).
    yoke_orientation : str, optional
        Orientation of the Yoke frame (default the model's).

    Returns
    -------
    dict
        ``mass_matrix`` (12x12), ``stiffness_matrix`` and ``damping_matrix`` (12x12,
        diagonal in the stiffness / damping symbols), ``point_jacobians`` (3*len(POINTS)
        x 12, rows stacked in POINTS order), ``point_positions`` (3 x len(POINTS)),
        ``spring_axes`` (3x12) and the symbol tuples.
    """
    s = SYMBOLS
    fr = frames(s, yoke_orientation)
    if support_inertia_frame:
        body_frame = dict(_BODY_FRAME, Support=support_inertia_frame)
    else:
        body_frame = _BODY_FRAME
    pts = points(s, fr)
    axes = spring_axes(fr, spring_frames)
    inertias = body_inertias(s)

    mass_matrix = sp.zeros(12, 12)
    for body in BODIES:
        Jw = angular_jacobian(body, axes)
        Jv = point_jacobian(_BODY_COM[body], pts, axes)
        R = fr[body_frame[body]]
        # T^T M T with T = [Jw; Jv] and M = diag(R I R^T, m 1):
        # rotate the Jacobian into the body frame instead of the inertia into the world.
        Jw_body = R.T * Jw
        mass_matrix += Jw_body.T * inertias[body] * Jw_body + s[_BODY_MASS[body]] * (Jv.T * Jv)

    k_symbols = sp.symbols(" ".join(STIFFNESS_NAMES), positive=True)
    c_symbols = sp.symbols(" ".join(DAMPING_NAMES), nonnegative=True)
    jacobians = sp.Matrix.vstack(*[point_jacobian(p, pts, axes) for p in POINTS])
    positions = sp.Matrix.hstack(*[pts[p] for p in POINTS])
    return {
        "mass_matrix": mass_matrix,
        "stiffness_matrix": sp.diag(*k_symbols),
        "damping_matrix": sp.diag(*c_symbols),
        "point_jacobians": jacobians,
        "point_positions": positions,
        "spring_axes": axes,
        "parameters": tuple(s[n] for n in PARAMETER_NAMES),
        "stiffness_symbols": k_symbols,
        "damping_symbols": c_symbols,
    }


def reduced_equations(coordinates=("By", "Cy"), angles=None):
    """Mass, damping and stiffness matrices restricted to some coordinates (for display).

    Parameters
    ----------
    coordinates : tuple of str
        Names from ``COORDINATES``, e.g. ``("By", "Cy")``: the rotations about the
        vertical at B and C, which carry the first mode in configuration 4.
    angles : dict, optional
        Axis angles [rad] to substitute; default all zero (configuration 4) and the
        microscope at D.

    Returns
    -------
    (M, C, K) : sympy matrices, simplified.
    """
    model = derive()
    idx = [COORDINATES.index(c) for c in coordinates]
    subs = {SYMBOLS[n]: 0 for n in ("axis1", "axis2", "axis3", "axis4", "axis5", "axis6", "mic_offset")}
    subs.update({SYMBOLS[n]: v for n, v in (angles or {}).items()})
    return tuple(
        sp.simplify(model[m].extract(idx, idx).subs(subs))
        for m in ("mass_matrix", "damping_matrix", "stiffness_matrix")
    )


def latex_names() -> dict:
    """Readable LaTeX names of the symbols (``I3yy`` -> ``I_{3,yy}``, ``Mmic`` -> ``M_{mic}``)."""
    names = {}
    for name, symbol in SYMBOLS.items():
        if name[0].isdigit():
            names[symbol] = f"I_{{{name[0]},{name[3:]}}}"
        elif name == "Imic":
            names[symbol] = "I_{mic}"
        elif name == "Mmic":
            names[symbol] = "M_{mic}"
        elif name.startswith("CoM"):
            names[symbol] = rf"\mathrm{{CoM}}_{{{name[3:]}}}"
    return names
