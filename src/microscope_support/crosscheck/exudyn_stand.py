"""The stand built in Exudyn, an independent multibody code, from the same :class:`Design`.

The package derives its linear model symbolically (:mod:`microscope_support.model.derivation`):
12 joint rotations, a mass matrix from the TMT method, diagonal stiffness and damping.
Here the same stand is assembled from general multibody elements of Exudyn
(https://github.com/jgerstmayr/EXUDYN), as a user of a commercial code would build it in
Adams (thesis section 2.1.1, Figure 2.1):

- five rigid bodies: the links Base, Support, Arm and Yoke and the microscope, each an
  ``ObjectRigidBody`` on a node with Euler parameters (``NodeRigidBodyEP``), placed at its
  centre of mass with its body frame along its principal axes of inertia;
- spherical joints (``ObjectJointSpherical``, three translations constrained) at O
  (ground-Base), A (Base-Support), B (Support-Arm) and C (Arm-Yoke), and the microscope
  welded to the Yoke (``ObjectJointGeneric``, all six constrained). The microscope is a
  rigid body in both readings: a Design always has I_mic > 0 (the literal reading's sphere
  of 0.1 kg m^2 centred at D, section 4.1.5; the updated reading's fitted inertias and its
  centre of mass below D);
- in each joint three torsional springs and dampers
  (``ObjectConnectorRigidBodySpringDamper`` with only rotational stiffness and damping,
  non-intrinsic formulation), measuring the relative rotation in the joint's spring frame
  (``naming.JOINT_SPRING_FRAMES``, book/model-readings.md): the frame is given to both
  markers of the connector;
- the configuration angles of Table 2.1 (``model.matrices.configuration_angles``), and
  the force at the microscope's centre of mass (``LoadForceVector``), in time the load
  factor of eq. 2.1.1 (:func:`~microscope_support.model.loads.thesis_load`).

The geometry (frames and points) is computed here again with Exudyn's rotation matrices,
from the thesis's description and the package's recorded readings
(``naming.JOINT_SPRING_FRAMES``, ``SUPPORT_INERTIA_FRAME``, ``YOKE_ORIENTATION``), not
from the sympy derivation.

What Exudyn returns is mapped to the package's coordinates without using the package's
kinematics: Exudyn's linearised system (``ComputeLinearizedSystem`` projected into the
nullspace of the constraints, coordinates x) is transformed with T, q = T x, where column i
of T is the relative angular velocity that each spring-damper itself measures (Exudyn's
connector output, in its joint frame) when the system moves with the i-th nullspace
velocity. Point motions come the same way from Exudyn's body outputs.

Pitfalls avoided (../shared/notes/exudyn.md): no Lie-group rotation-vector nodes, no
penalty joints, non-intrinsic spring-dampers, spring frames set on the markers, and the
force off while linearising (the thesis evaluates the free release).

Exudyn is an optional dependency (``pip install exudyn``); this module imports it lazily
and raises an ImportError naming the package otherwise.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from microscope_support.design import Design, DesignError
from microscope_support.dynamics.evaluation import force_vector
from microscope_support.model import naming
from microscope_support.model.loads import StepLoad, thesis_load
from microscope_support.model.matrices import configuration_angles

__all__ = [
    "stand_geometry",
    "ExudynStand",
    "build_stand",
    "LinearisedStand",
    "linearise",
    "simulation_settings",
    "upper_half",
    "complex_eigenvalues",
    "linear_static_deflections",
    "point_positions",
    "nonlinear_static_deflections",
    "StaticSolverError",
    "ExudynResponse",
    "release_response",
]

#: The bodies in chain order and the joint that connects each to its parent.
_CHAIN = (("O", None, "Base"), ("A", "Base", "Support"), ("B", "Support", "Arm"), ("C", "Arm", "Yoke"))
#: Which body carries each point of ``naming.POINTS`` (a joint point: its distal body).
_POINT_BODY = {
    "CoM Base": "Base",
    "CoM Support": "Support",
    "CoM Arm": "Arm",
    "CoM Yoke": "Yoke",
    "Microscope": "Microscope",
    "O": "Base",
    "A": "Support",
    "B": "Arm",
    "C": "Yoke",
    "D": "Yoke",
}
_MASS = {"Base": "M1", "Support": "M2", "Arm": "M3", "Yoke": "M4", "Microscope": "Mmic"}


def _exudyn():
    try:
        import exudyn
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the Exudyn cross-check needs the optional package 'exudyn' (pip install exudyn==1.13.6)"
        ) from error
    return exudyn


# --------------------------------------------------------------------------------------
# Geometry of the stand, from the thesis's description (numpy, Exudyn's rotations)
# --------------------------------------------------------------------------------------


def stand_geometry(
    design: Design, configuration=4, *, spring_frames=None, support_inertia_frame=None, yoke_orientation=None
) -> dict:
    """Frames, points and inertias of the stand in its equilibrium (world y up).

    Parameters
    ----------
    design : Design
    configuration : int, mapping or None
        As :func:`~microscope_support.model.matrices.configuration_angles`.
    spring_frames, support_inertia_frame, yoke_orientation : optional
        Alternative readings (default the package's: ``naming.JOINT_SPRING_FRAMES``,
        ``naming.SUPPORT_INERTIA_FRAME``, ``naming.YOKE_ORIENTATION``).

    Returns
    -------
    dict
        ``frames`` (name -> 3x3 body-to-world rotation), ``points`` (name -> position [m]),
        ``bodies`` (name -> dict of ``com``, ``rotation`` (principal axes), ``mass``,
        ``inertia`` (principal moments)), ``spring_frames`` (joint -> 3x3).
    """
    from exudyn.rigidBodyUtilities import RotationMatrixX, RotationMatrixY, RotationMatrixZ

    if not isinstance(design, Design):
        raise DesignError(f"design must be a Design (from load_design()), got {type(design).__name__}")
    spring_frames = dict(spring_frames or naming.JOINT_SPRING_FRAMES)
    support_inertia_frame = support_inertia_frame or naming.SUPPORT_INERTIA_FRAME
    yoke_orientation = yoke_orientation or naming.YOKE_ORIENTATION
    v = dict(design)
    v.update(configuration_angles(configuration))

    yaw1 = RotationMatrixY(v["axis1"])  # axis 1: Support about the vertical at A
    yaw2 = yaw1 @ RotationMatrixY(v["axis2"])  # axis 2: Arm about the vertical at B
    frames = {
        "base": np.eye(3),
        "support_yaw": yaw1,
        # the Support's y axis along the link, inclined above the horizontal
        "support": yaw1 @ RotationMatrixZ(v["support_inclination"] - math.pi / 2),
        "arm_yaw": yaw2,
        "arm": yaw2 @ RotationMatrixZ(v["axis3"]),  # axis 3: the parallelogram lifts the Arm
    }
    if yoke_orientation == "vertical":
        frames["yoke"] = yaw2 @ RotationMatrixY(v["axis4"])
    elif yoke_orientation == "arm":
        frames["yoke"] = frames["arm"] @ RotationMatrixY(v["axis4"])
    else:
        raise DesignError(f"yoke_orientation {yoke_orientation!r} is not one of 'vertical', 'arm'")
    frames["microscope"] = frames["yoke"] @ RotationMatrixX(v["axis5"]) @ RotationMatrixZ(v["axis6"])
    for joint in naming.JOINTS:
        if spring_frames.get(joint) not in frames:
            raise DesignError(
                f"spring frame of joint {joint} = {spring_frames.get(joint)!r} is not one of {sorted(frames)}"
            )
    if support_inertia_frame not in frames:
        raise DesignError(f"support_inertia_frame {support_inertia_frame!r} is not one of {sorted(frames)}")

    ey = np.array([0.0, 1.0, 0.0])
    p = {"O": np.zeros(3)}
    p["A"] = p["O"] + v["L1"] * ey
    p["B"] = p["A"] + frames["support"] @ (v["L2"] * ey)
    p["C"] = p["B"] + frames["arm"] @ np.array([v["L3"], 0.0, 0.0])
    p["D"] = p["C"] + frames["yoke"] @ (-v["L4"] * ey)
    p["CoM Base"] = p["O"] + v["CoM1"] * (p["A"] - p["O"])
    p["CoM Support"] = p["A"] + v["CoM2"] * (p["B"] - p["A"])
    p["CoM Arm"] = p["B"] + v["CoM3"] * (p["C"] - p["B"])
    p["CoM Yoke"] = p["C"] + v["CoM4"] * (p["D"] - p["C"])
    p["Microscope"] = p["D"] + frames["microscope"] @ (-v["mic_offset"] * ey)

    body_frame = {
        "Base": "base",
        "Support": support_inertia_frame,
        "Arm": "arm",
        "Yoke": "yoke",
        "Microscope": "microscope",
    }
    inertia = {
        f"{name}": (v[f"{k}-Ixx"], v[f"{k}-Iyy"], v[f"{k}-Izz"])
        for k, name in zip("1234", ("Base", "Support", "Arm", "Yoke"))
    }
    inertia["Microscope"] = (v["Imic"] * v["mic_inertia_ratio_x"], v["Imic"], v["Imic"] * v["mic_inertia_ratio_z"])
    com = {
        "Base": "CoM Base",
        "Support": "CoM Support",
        "Arm": "CoM Arm",
        "Yoke": "CoM Yoke",
        "Microscope": "Microscope",
    }
    bodies = {
        name: {
            "com": p[com[name]],
            "rotation": frames[body_frame[name]],
            "mass": v[_MASS[name]],
            "inertia": inertia[name],
        }
        for name in naming.BODIES
    }
    return {
        "frames": frames,
        "points": p,
        "bodies": bodies,
        "spring_frames": {j: frames[spring_frames[j]] for j in naming.JOINTS},
    }


# --------------------------------------------------------------------------------------
# The Exudyn model
# --------------------------------------------------------------------------------------


@dataclass
class ExudynStand:
    """An assembled Exudyn model of the stand (keeps the SystemContainer alive).

    Parameters
    ----------
    system_container, mbs : object
        Exudyn's SystemContainer and its MainSystem.
    geometry : dict
        The stand's geometry (:func:`stand_geometry`).
    bodies : dict
        Body name -> Exudyn object number.
    connectors : dict
        Joint -> spring-damper object number.
    load : object
        Load number of the force at the microscope.
    force_n : (3,) array
        Constant term of the force [N].
    build_seconds : float
        Cost of the build [s].
    extra : dict
        Objects that must live as long as the system (the load's user function).
    """

    system_container: object
    mbs: object
    geometry: dict
    bodies: dict  #: body name -> Exudyn object number
    connectors: dict  #: joint -> spring-damper object number
    load: object  #: load number of the force at the microscope
    force_n: np.ndarray  #: constant term of the force [N]
    build_seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    def local_position(self, point: str) -> np.ndarray:
        """Position of a point of ``naming.POINTS`` in the frame of the body carrying it.

        Parameters
        ----------
        point : str
            A point of ``naming.POINTS``.
        """
        body = self.geometry["bodies"][_POINT_BODY[point]]
        return body["rotation"].T @ (self.geometry["points"][point] - body["com"])


def build_stand(
    design: Design,
    configuration=4,
    *,
    force_n=None,
    load: StepLoad | None = None,
    constant_load: bool = False,
    **readings,
) -> ExudynStand:
    """Build and assemble the stand in Exudyn.

    Parameters
    ----------
    design : Design
    configuration : int, mapping or None
        Table 2.1 number (1-6), a mapping of axis angles [rad], or None (the design's own).
    force_n : (3,) array, optional
        Constant term of the force at the microscope's centre of mass [N]; default the
        design's (Fx, Fy, Fz).
    load : StepLoad, optional
        Load factor in time (default eq. 2.1.1); ignored when ``constant_load``.
    constant_load : bool
        Apply ``force_n`` itself at all times (for a static solve).
    **readings
        ``spring_frames``, ``support_inertia_frame``, ``yoke_orientation`` (see
        :func:`stand_geometry`).
    """
    exu = _exudyn()
    import exudyn.itemInterface as items
    from exudyn.rigidBodyUtilities import RotationMatrix2EulerParameters

    start = time.perf_counter()
    geometry = stand_geometry(design, configuration, **readings)
    force = force_vector(design, force_n)
    load = load or thesis_load()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(items.ObjectGround())
    bodies = {}
    for name in naming.BODIES:
        b = geometry["bodies"][name]
        ep = RotationMatrix2EulerParameters(b["rotation"])
        node = mbs.AddNode(items.NodeRigidBodyEP(referenceCoordinates=list(b["com"]) + list(ep)))
        bodies[name] = mbs.AddObject(
            items.ObjectRigidBody(mass=b["mass"], inertia=list(b["inertia"]) + [0.0, 0.0, 0.0], nodeNumber=node)
        )

    def frame_of(body):
        if body is None:
            return np.eye(3), np.zeros(3), ground
        b = geometry["bodies"][body]
        return b["rotation"], b["com"], bodies[body]

    connectors = {}
    for joint, parent, child in _CHAIN:
        point = geometry["points"][joint]
        spring = geometry["spring_frames"][joint]
        markers_position, markers_rigid = [], []
        for body in (parent, child):
            rotation, com, number = frame_of(body)
            local = rotation.T @ (point - com)
            markers_position.append(
                mbs.AddMarker(items.MarkerBodyPosition(bodyNumber=number, localPosition=list(local)))
            )
            markers_rigid.append(
                mbs.AddMarker(
                    items.MarkerBodyRigid(
                        bodyNumber=number, localHT=exu.HT(rotation=rotation.T @ spring, translation=local)
                    )
                )
            )
        mbs.AddObject(items.ObjectJointSpherical(markerNumbers=markers_position))
        k = [design[f"T{joint}{a}"] for a in naming.AXES]
        c = [design[f"z{joint}{a}"] for a in naming.AXES]
        connectors[joint] = mbs.AddObject(
            items.ObjectConnectorRigidBodySpringDamper(
                markerNumbers=markers_rigid,
                stiffness=np.diag([0.0, 0.0, 0.0] + k).tolist(),
                damping=np.diag([0.0, 0.0, 0.0] + c).tolist(),
                useIntrinsicFormulation=False,
            )
        )

    # The microscope welded to the Yoke at D.
    d = geometry["points"]["D"]
    welds = []
    for body in ("Yoke", "Microscope"):
        rotation, com, number = frame_of(body)
        welds.append(
            mbs.AddMarker(
                items.MarkerBodyRigid(
                    bodyNumber=number, localHT=exu.HT(rotation=rotation.T, translation=rotation.T @ (d - com))
                )
            )
        )
    mbs.AddObject(items.ObjectJointGeneric(markerNumbers=welds, constrainedAxes=[1] * 6))

    mic_marker = mbs.AddMarker(items.MarkerBodyPosition(bodyNumber=bodies["Microscope"], localPosition=[0.0, 0.0, 0.0]))
    extra = {}
    if constant_load:
        load_number = mbs.AddLoad(items.LoadForceVector(markerNumber=mic_marker, loadVector=list(force)))
    else:
        # The load factor in time as an Exudyn symbolic user function (an expression tree
        # evaluated in C++; a Python user function is called in every Newton iteration and
        # makes the 20 s integration ten times slower).
        function = _symbolic_load(mbs, load)
        extra["load_function"] = function  # must stay alive as long as the system
        load_number = mbs.AddLoad(
            items.LoadForceVector(markerNumber=mic_marker, loadVector=list(force), loadVectorUserFunction=function)
        )
    mbs.Assemble()
    return ExudynStand(SC, mbs, geometry, bodies, connectors, load_number, force, time.perf_counter() - start, extra)


def _symbolic_load(mbs, load: StepLoad):
    """``load`` (a sum of Adams STEP terms) as an Exudyn symbolic load user function."""
    exu = _exudyn()
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    esym = exu.symbolic
    terms = tuple(load.terms)

    def load_vector_function(mbs, t, loadVector):
        factor = 0.0
        for sign, x0, h0, x1, h1 in terms:
            d = esym.min(esym.max((t - x0) / (x1 - x0), 0.0), 1.0)
            factor = factor + sign * (h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d))
        return [loadVector[0] * factor, loadVector[1] * factor, loadVector[2] * factor]

    return CreateSymbolicUserFunction(
        mbs, load_vector_function, "loadVectorUserFunction", itemTypeName="LoadForceVector"
    )


# --------------------------------------------------------------------------------------
# Linearised system, mapped to the package's coordinates
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LinearisedStand:
    """Exudyn's linearised stand in the package's 12 joint rotations ``naming.COORDINATES``.

    Parameters
    ----------
    mass, stiffness, damping : (12, 12) array
        M, K, C of M q'' + C q' + K q = J^T f (SI units).
    point_jacobians : (len(POINTS), 3, 12) array
        Velocity of every point per unit q' [m/rad].
    nullspace_transform : (12, 12) array
        T with q = T x (x: Exudyn's nullspace coordinates).
    nullspace_matrices : tuple
        (M, K, D) in x, as Exudyn returns them.
    nullspace_point_jacobians : (len(POINTS), 3, 12) array
        Point velocities per unit x'.
    seconds : float
        Cost of the linearisation [s].
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    point_jacobians: np.ndarray
    nullspace_transform: np.ndarray
    nullspace_matrices: tuple
    nullspace_point_jacobians: np.ndarray
    seconds: float


@contextmanager
def _load_off(stand: ExudynStand):
    """The force at the microscope set to zero for the duration (linearisation, modes)."""
    stand.mbs.SetLoadParameter(stand.load, "loadVector", [0.0, 0.0, 0.0])
    try:
        yield
    finally:
        stand.mbs.SetLoadParameter(stand.load, "loadVector", list(stand.force_n))


def _probe_velocity(stand: ExudynStand, velocity: np.ndarray):
    """Set the system's coordinate velocities (positions at the reference) and read the
    springs' relative angular velocities and every point's velocity from Exudyn."""
    exu = _exudyn()
    mbs = stand.mbs
    current = exu.ConfigurationType.Current
    mbs.systemData.SetODE2Coordinates(np.zeros(len(velocity)), configuration=current)
    mbs.systemData.SetODE2Coordinates_t(velocity, configuration=current)
    q_dot = np.concatenate(
        [
            mbs.GetObjectOutput(stand.connectors[j], exu.OutputVariableType.AngularVelocityLocal, configuration=current)
            for j in naming.JOINTS
        ]
    )
    points = np.array(
        [
            mbs.GetObjectOutputBody(
                stand.bodies[_POINT_BODY[p]],
                exu.OutputVariableType.Velocity,
                localPosition=list(stand.local_position(p)),
                configuration=current,
            )
            for p in naming.POINTS
        ]
    )
    return q_dot, points


def linearise(stand: ExudynStand, differentiation_step: float = 1e-10) -> LinearisedStand:
    """Exudyn's linearised M, K, D in the constraint nullspace, mapped to the package's q.

    The force is not applied while linearising (its geometric stiffness, of order F L,
    is not part of the free release the thesis evaluates; ../shared/notes/exudyn.md), so
    a stand built with any load gives the same matrices.

    Parameters
    ----------
    stand : ExudynStand
        An assembled stand (:func:`build_stand`).
    differentiation_step : float
        Relative step of Exudyn's numerical differentiation (:func:`simulation_settings`).
    """
    start = time.perf_counter()
    mbs = stand.mbs
    with _load_off(stand):
        mass_x, stiffness_x, damping_x, _, nullspace = mbs.ComputeLinearizedSystem(
            simulation_settings(differentiation_step),
            projectIntoConstraintNullspace=True,
            returnConstraintNullspace=True,
        )
    nullspace = np.asarray(nullspace)
    n = nullspace.shape[0]
    if n != 12:
        raise RuntimeError(f"Exudyn's stand has {n} degrees of freedom, expected 12")
    transform = np.empty((12, n))
    point_x = np.empty((len(naming.POINTS), 3, n))
    for i in range(n):
        q_dot, points = _probe_velocity(stand, nullspace[i])
        transform[:, i] = q_dot
        point_x[:, :, i] = points
    _probe_velocity(stand, np.zeros(nullspace.shape[1]))
    inverse = np.linalg.inv(transform)
    mass = inverse.T @ np.asarray(mass_x) @ inverse
    stiffness = inverse.T @ np.asarray(stiffness_x) @ inverse
    damping = inverse.T @ np.asarray(damping_x) @ inverse
    jacobians = point_x @ inverse
    return LinearisedStand(
        mass,
        stiffness,
        damping,
        jacobians,
        transform,
        (np.asarray(mass_x), np.asarray(stiffness_x), np.asarray(damping_x)),
        point_x,
        time.perf_counter() - start,
    )


def simulation_settings(differentiation_step: float = 1e-10):
    """Exudyn settings for the linearisation: a relative step of numerical differentiation
    of ``differentiation_step`` (default 1e-10; Exudyn's own 1e-7 leaves an O(step) error
    of the velocity-quadratic (gyroscopic) terms in the damping matrix, about 5e-12
    relative; their exact derivative at rest is zero).

    Parameters
    ----------
    differentiation_step : float
        Relative step of the numerical differentiation.
    """
    exu = _exudyn()
    settings = exu.SimulationSettings()
    settings.staticSolver.newton.numericalDifferentiation.relativeEpsilon = differentiation_step
    settings.timeIntegration.newton.numericalDifferentiation.relativeEpsilon = differentiation_step
    return settings


# --------------------------------------------------------------------------------------
# Modes, statics and the release response, computed by Exudyn
# --------------------------------------------------------------------------------------


def upper_half(eigenvalues, tolerance: float = 1e-9) -> np.ndarray:
    """One eigenvalue of each complex-conjugate pair (Im > 0) and every real one (each
    overdamped mode gives two), sorted by |lambda| (../shared/notes/exudyn.md, pitfall 4).

    Parameters
    ----------
    eigenvalues : array
        Eigenvalues of a real system [rad/s].
    tolerance : float
        Relative size of an imaginary part taken as zero.
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    size = np.abs(lam)
    keep = lam.imag >= -tolerance * np.maximum(size, 1.0)
    lam = lam[keep]
    lam = np.where(np.abs(lam.imag) <= tolerance * np.maximum(np.abs(lam), 1.0), lam.real + 0j, lam)
    return lam[np.lexsort((lam.imag, np.abs(lam)))]


def complex_eigenvalues(stand: ExudynStand, differentiation_step: float = 1e-10) -> np.ndarray:
    """Exudyn's complex eigenvalues of the constrained, damped stand [1/s] (its
    ``ComputeODE2Eigenvalues``, projected into the constraints' nullspace), the upper half
    (:func:`upper_half`).

    Parameters
    ----------
    stand : ExudynStand
        An assembled stand.
    differentiation_step : float
        Relative step of Exudyn's numerical differentiation.
    """
    with _load_off(stand):
        values, _ = stand.mbs.ComputeODE2Eigenvalues(
            simulation_settings(differentiation_step), computeComplexEigenvalues=True, useAbsoluteValues=False
        )
    return upper_half(values)


def linear_static_deflections(linearised: LinearisedStand, force_n) -> np.ndarray:
    """Static displacement [m] of every point of ``naming.POINTS`` (rows; world x, y, z)
    under ``force_n`` at the microscope, from Exudyn's linearised system in its own
    nullspace coordinates: x = K_x^-1 J_mic,x^T f, u_P = J_P,x x.

    Parameters
    ----------
    linearised : LinearisedStand
        The linearised stand (:func:`linearise`).
    force_n : (3,) array
        Force at the microscope [N].
    """
    jac = linearised.nullspace_point_jacobians
    f_x = jac[naming.POINTS.index("Microscope")].T @ np.asarray(force_n, dtype=float)
    x = np.linalg.solve(linearised.nullspace_matrices[1], f_x)
    return jac @ x


def point_positions(stand: ExudynStand) -> np.ndarray:
    """Current world positions [m] of ``naming.POINTS`` from Exudyn's bodies.

    Parameters
    ----------
    stand : ExudynStand
        An assembled stand.
    """
    exu = _exudyn()
    return np.array(
        [
            stand.mbs.GetObjectOutputBody(
                stand.bodies[_POINT_BODY[p]],
                exu.OutputVariableType.Position,
                localPosition=list(stand.local_position(p)),
                configuration=exu.ConfigurationType.Current,
            )
            for p in naming.POINTS
        ]
    )


def nonlinear_static_deflections(design: Design, configuration=4, force_n=None, **readings) -> np.ndarray:
    """Static displacement [m] of every point under ``force_n`` held constant, by Exudyn's
    nonlinear static solver (finite rotations): it differs from the linear deflection by
    terms of second order in the load (geometric stiffness of order F L, and the lever
    arms turning with the links).

    Parameters
    ----------
    design : Design
        The design.
    configuration : int or mapping
        Its configuration (default 4).
    force_n : (3,) array, optional
        Force held at the microscope [N] (default the design's Fx, Fy, Fz).
    **readings
        ``spring_frames``, ``support_inertia_frame``, ``yoke_orientation`` (:func:`build_stand`).
    """
    stand = build_stand(design, configuration, force_n=force_n, constant_load=True, **readings)
    reference = point_positions(stand)
    settings = simulation_settings(1e-7)
    settings.staticSolver.newton.relativeTolerance = 1e-10
    settings.staticSolver.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False
    settings.displayStatistics = False
    exu = _exudyn()
    try:
        converged = stand.mbs.SolveStatic(settings)
    except exu.SolverError as error:  # Exudyn raises when Newton stalls (e.g. rotations of radians)
        raise StaticSolverError(f"Exudyn's static solver did not converge: {error}") from error
    if not converged:
        raise StaticSolverError("Exudyn's static solver did not converge")
    return point_positions(stand) - reference


class StaticSolverError(RuntimeError):
    """Exudyn's nonlinear static solver found no equilibrium (a design far beyond the
    small rotations of the linear model, where the load turns the links by radians)."""


@dataclass(frozen=True)
class ExudynResponse:
    """The microscope's displacement [m] (world x, y, z) from Exudyn's time integration.

    Parameters
    ----------
    time_s : array
        Output times [s].
    displacement : (3, N) array
        Microscope displacement [m].
    step_s : float
        Integration step [s].
    seconds : float
        Cost of the integration [s].
    """

    time_s: np.ndarray
    displacement: np.ndarray  #: (3, N)
    step_s: float
    seconds: float


def release_response(
    design: Design,
    configuration=4,
    *,
    force_n=None,
    load: StepLoad | None = None,
    t_end_s: float = 20.0,
    step_s: float = 1e-3,
    output_step_s: float = 0.02,
    force_scale: float = 1.0,
    spectral_radius: float = 1.0,
    **readings,
) -> ExudynResponse:
    """The step-release response of eq. 2.1.1 by Exudyn's own implicit time integration.

    Parameters
    ----------
    step_s : float
        Time step of the integrator [s] (generalised-alpha, second order).
    output_step_s : float
        Spacing of the returned samples [s] (a multiple of ``step_s``).
    force_scale : float
        Scale the force by this factor and the displacement back by its inverse: a small
        factor removes the finite-rotation (nonlinear) part of Exudyn's response, leaving
        only the integration error (the package's model is linear).
    spectral_radius : float
        Generalised-alpha's spectral radius at infinite frequency (1: no numerical damping).
    design : Design
        The design.
    configuration : int or mapping
        Its configuration (default 4).
    force_n : (3,) array, optional
        Force of the load at the microscope [N] (default the design's Fx, Fy, Fz).
    load : StepLoad, optional
        Load factor over time (default eq. 2.1.1).
    t_end_s : float
        End of the simulation [s].
    **readings
        ``spring_frames``, ``support_inertia_frame``, ``yoke_orientation`` (:func:`build_stand`).
    """
    if not (math.isfinite(step_s) and 0 < step_s <= 0.05):
        raise ValueError(f"step_s = {step_s} must be in (0, 0.05] s")
    ratio = output_step_s / step_s
    if not (output_step_s > 0 and abs(ratio - round(ratio)) < 1e-9):
        raise ValueError(f"output_step_s = {output_step_s} must be a positive multiple of step_s = {step_s}")
    if not (math.isfinite(force_scale) and force_scale > 0):
        raise ValueError(f"force_scale = {force_scale} must be > 0")
    exu = _exudyn()
    import exudyn.itemInterface as items

    force = force_vector(design, force_n) * force_scale
    stand = build_stand(design, configuration, force_n=force, load=load, **readings)
    start = time.perf_counter()
    mbs = stand.mbs
    sensor = mbs.AddSensor(
        items.SensorBody(
            bodyNumber=stand.bodies["Microscope"],
            localPosition=[0.0, 0.0, 0.0],
            outputVariableType=exu.OutputVariableType.Displacement,
            writeToFile=False,
            storeInternal=True,
        )
    )
    n_steps = int(round(t_end_s / step_s))
    mbs.Assemble()
    settings = simulation_settings(1e-7)
    settings.timeIntegration.numberOfSteps = n_steps
    settings.timeIntegration.endTime = n_steps * step_s
    settings.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    settings.timeIntegration.newton.relativeTolerance = 1e-8
    # Residuals [N] below 1e-9 of the force (at least 1e-9 N, the rounding of the joint and
    # Euler-parameter terms) count as converged: early in the ramp the load is tiny and a
    # purely relative test would chase rounding (the updated reading stalls).
    settings.timeIntegration.newton.absoluteTolerance = 1e-9 * max(float(np.linalg.norm(force)), 1.0)
    settings.timeIntegration.newton.useModifiedNewton = True
    settings.timeIntegration.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False
    settings.solutionSettings.sensorsWritePeriod = 0.0  # every step; sampled below
    settings.displayStatistics = False
    mbs.SolveDynamic(settings)
    data = np.asarray(mbs.GetSensorStoredData(sensor))
    # Keep the steps on the output grid (exactly one per output time; the solver's time
    # is a sum of steps, so compare step counts, not times).
    steps = np.round(data[:, 0] / step_s).astype(int)
    every = int(round(ratio))
    _, first = np.unique(steps, return_index=True)
    data = data[first]
    data = data[(np.round(data[:, 0] / step_s).astype(int) % every) == 0]
    expected = n_steps // every + 1
    if data.shape[0] != expected:
        raise RuntimeError(f"Exudyn's sensor gave {data.shape[0]} samples on the output grid, expected {expected}")
    time_s = np.round(data[:, 0] / step_s).astype(int) * step_s
    return ExudynResponse(time_s, data[:, 1:4].T / force_scale, step_s, time.perf_counter() - start)
