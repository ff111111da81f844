"""An independent numerical derivation of the stand's mass matrix, for tests only.

Nonlinear forward kinematics of the serial chain written directly from the thesis's
description (section 2.1.1, Table 2.2, section 4.1.1) and book/model-readings.md, with
scipy rotations; Jacobians by central finite differences; M = sum of m Jv^T Jv +
Jw^T (R I R^T) Jw. It shares no code with microscope_support.derivation.
"""

import numpy as np
from scipy.spatial.transform import Rotation

EY = np.array([0.0, 1.0, 0.0])


def _ry(a):
    return Rotation.from_rotvec(a * EY)


def _rz(a):
    return Rotation.from_rotvec(a * np.array([0.0, 0.0, 1.0]))


def _rx(a):
    return Rotation.from_rotvec(a * np.array([1.0, 0.0, 0.0]))


def equilibrium(v):
    """Joint points, spring frames and body frames at equilibrium for values v (dict)."""
    yaw1 = _ry(v["axis1"])
    yaw2 = yaw1 * _ry(v["axis2"])
    support = yaw1 * _rz(v["support_inclination"] - np.pi / 2)
    arm = yaw2 * _rz(v["axis3"])
    yoke = yaw2 * _ry(v["axis4"])
    mic = yoke * _rx(v["axis5"]) * _rz(v["axis6"])
    O = np.zeros(3)
    A = O + v["L1"] * EY
    B = A + support.apply(v["L2"] * EY)
    C = B + arm.apply([v["L3"], 0, 0])
    D = C - v["L4"] * EY
    joints = [O, A, B, C]
    spring = [Rotation.identity(), Rotation.identity(), yaw2, yoke]
    bodies = {
        # name: (frame, centre of mass, mass, principal inertias, number of joints before it)
        "Base": (Rotation.identity(), O + v["CoM1"] * (A - O), v["M1"], [v["1-Ixx"], v["1-Iyy"], v["1-Izz"]], 1),
        "Support": (support, A + v["CoM2"] * (B - A), v["M2"], [v["2-Ixx"], v["2-Iyy"], v["2-Izz"]], 2),
        "Arm": (arm, B + v["CoM3"] * (C - B), v["M3"], [v["3-Ixx"], v["3-Iyy"], v["3-Izz"]], 3),
        "Yoke": (yoke, C + v["CoM4"] * (D - C), v["M4"], [v["4-Ixx"], v["4-Iyy"], v["4-Izz"]], 4),
        "Microscope": (
            mic,
            D + mic.apply([0, -v["mic_offset"], 0]),
            v["Mmic"],
            [v["Imic"] * v["mic_inertia_ratio_x"], v["Imic"], v["Imic"] * v["mic_inertia_ratio_z"]],
            4,
        ),
    }
    return joints, spring, bodies


def pose(q, joints, spring, frame, point, n_joints):
    """Orientation and position of a body point after the joint rotations q (12,)."""
    rot = frame
    x = np.asarray(point, float)
    # Apply the distal joint first, each about its (equilibrium) location, then move on.
    for j in reversed(range(n_joints)):
        r = Rotation.from_rotvec(spring[j].apply(q[3 * j : 3 * j + 3]))
        x = joints[j] + r.apply(x - joints[j])
        rot = r * rot
    return rot, x


def mass_matrix(v, h=1e-6):
    joints, spring, bodies = equilibrium(v)
    M = np.zeros((12, 12))
    for frame, com, m, inertia, nj in bodies.values():
        Jv = np.zeros((3, 12))
        Jw = np.zeros((3, 12))
        for k in range(12):
            dq = np.zeros(12)
            dq[k] = h
            rp, xp = pose(dq, joints, spring, frame, com, nj)
            rm, xm = pose(-dq, joints, spring, frame, com, nj)
            Jv[:, k] = (xp - xm) / (2 * h)
            Jw[:, k] = (rp * rm.inv()).as_rotvec() / (2 * h)
        R = frame.as_matrix()
        M += m * Jv.T @ Jv + Jw.T @ (R @ np.diag(inertia) @ R.T) @ Jw
    return M
