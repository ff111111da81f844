"""The package's model against the stand built in Exudyn: agreement and cost.

:func:`cross_check` compares one design in one configuration, quantity by quantity:

- the mass, stiffness and damping matrices M, K, C (Exudyn's linearised system mapped to the
  package's 12 joint rotations, :func:`.exudyn_stand.linearise`) and the point Jacobians;
- every complex eigenvalue (Exudyn's own ``ComputeODE2Eigenvalues``; independent of the
  coordinate mapping);
- the static deflection of every point of ``naming.POINTS`` under the design's force, from
  Exudyn's linearised system and, for information, from Exudyn's nonlinear static solver
  (finite rotations: it differs by terms of second order in the load).

:func:`response_check` compares the microscope's 20 s step-release response (eq. 2.1.1) with
Exudyn's own implicit time integration. :func:`agreement_study` runs the comparison for the
thesis design in all six configurations and for seeded random designs across the chapter 4
study ranges, in both readings; :func:`agreement_table` condenses it to one row per quantity,
:func:`cost_table` times the two routes side by side.

Every difference is a *relative* one, stated with its normalisation:
matrices ``max|A_exudyn - A| / max|A|``; eigenvalues ``max_k |lambda_k,exudyn - lambda_k| /
|lambda_k|`` (eigenvalues paired by a minimum-cost assignment); deflections
``max|u_exudyn - u| / max|u|`` over all points and components; the response
``max_t |x_exudyn(t) - x(t)| / max_t |x(t)|`` over the three components.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from microscope_support.crosscheck import exudyn_stand as xs
from microscope_support.design import Design, DesignError, load_design
from microscope_support.dynamics.evaluation import evaluate
from microscope_support.model.matrices import configuration_numbers, stand_matrices

__all__ = [
    "QUANTITIES",
    "relative_difference",
    "paired_eigenvalues",
    "CrossCheck",
    "cross_check",
    "ResponseCheck",
    "response_check",
    "richardson_difference",
    "random_designs",
    "AgreementStudy",
    "agreement_study",
    "agreement_table",
    "cost_table",
    "headline_differences",
]

#: The quantities compared, in table order: key -> (label, normalisation, what limits it).
QUANTITIES = {
    "mass": ("Mass matrix M", "max |ΔM| / max |M|", "rounding"),
    "stiffness": ("Stiffness matrix K", "max |ΔK| / max |K|", "rounding"),
    "damping": (
        "Damping matrix C",
        "max |ΔC| / max |C|",
        "rounding (Exudyn differentiates the velocity terms numerically, with a step of 10⁻¹⁰)",
    ),
    "point_jacobians": ("Point Jacobians (kinematics of the 10 points)", "max |ΔJ| / max |J|", "rounding"),
    "eigenvalues": ("Complex eigenvalues (all 12 modes)", "max |Δλ| / |λ|", "rounding"),
    "frequencies": ("Undamped natural frequencies", "max |Δf| / f", "rounding"),
    "damping_ratios": ("Damping ratios", "max |Δζ|", "rounding"),
    "static": ("Static deflection, every point (linear)", "max |Δu| / max |u|", "rounding"),
    "static_nonlinear": (
        "Static deflection, every point (Exudyn's nonlinear static solver)",
        "max |Δu| / max |u|",
        "finite rotations: second order in the load (scales with the force)",
    ),
    "response": (
        "Release response of the microscope along the force (Exudyn's time integration)",
        "max |Δx_F(t)| / max |x_F(t)|",
        "the integrator's time step (second order: 4x smaller per halving)",
    ),
    "response_richardson": (
        "The same, Richardson-extrapolated from steps h and h/2",
        "max |Δx_F(t)| / max |x_F(t)|",
        "Exudyn's finite rotations where they act along the force (second order "
        "in the load: 1e-7 at a thousandth of it)",
    ),
    "response_all": (
        "Release response, all three components",
        "max |Δx(t)| / max |x(t)|",
        "the transverse motion of finite rotations (second order in the load, "
        "absent from a linear model) and the time step",
    ),
}


def relative_difference(value, reference) -> float:
    """``max|value - reference| / max|reference|``.

    Parameters
    ----------
    value : array_like
        The compared value(s).
    reference : array_like
        The reference (not all zero).
    """
    value, reference = np.asarray(value), np.asarray(reference)
    if value.shape != reference.shape:
        raise ValueError(f"shapes differ: {value.shape} and {reference.shape}")
    scale = np.max(np.abs(reference))
    if scale == 0:
        raise ValueError("the reference is zero: no relative difference")
    return float(np.max(np.abs(value - reference)) / scale)


def paired_eigenvalues(values, reference) -> tuple[np.ndarray, np.ndarray]:
    """Both sets of eigenvalues (upper halves) paired one to one, nearest first (a
    minimum-cost assignment on |difference| / |reference|), in the reference's order.

    Parameters
    ----------
    values : array
        Eigenvalues to pair [rad/s].
    reference : array
        The eigenvalues they are paired with [rad/s].
    """
    from scipy.optimize import linear_sum_assignment

    values, reference = np.asarray(values), np.asarray(reference)
    if values.shape != reference.shape:
        raise ValueError(f"Exudyn gave {values.size} eigenvalues (upper half), the package {reference.size}")
    cost = np.abs(values[None, :] - reference[:, None]) / np.abs(reference)[:, None]
    rows, cols = linear_sum_assignment(cost)
    return values[cols[np.argsort(rows)]], reference


@dataclass
class CrossCheck:
    """One design in one configuration, the package beside Exudyn.

    ``differences`` maps the keys of :data:`QUANTITIES` (those computed) to relative
    differences; ``package`` and ``exudyn`` hold the compared values (SI units; static
    deflections (len(POINTS), 3) in m); ``seconds`` the cost of each step.

    Parameters
    ----------
    design : Design
        The design compared.
    configuration : int or mapping
        Its configuration (Table 2.1 number or axis angles).
    label : str
        Name of the case (e.g. "thesis design", "random 3").
    package, exudyn : dict
        The compared values of each code.
    differences : dict
        Relative difference per key of :data:`QUANTITIES`.
    seconds : dict
        Cost of each step [s].
    """

    design: Design
    configuration: object
    label: str
    package: dict
    exudyn: dict
    differences: dict
    seconds: dict = field(default_factory=dict)

    @property
    def reading(self) -> str:
        return self.design.reading


def cross_check(
    design: Design | None = None, configuration=4, *, label: str = "thesis design", nonlinear_static: bool = True
) -> CrossCheck:
    """Compare the package's model of ``design`` with the stand built in Exudyn.

    Parameters
    ----------
    design : Design, optional
        Default :func:`~microscope_support.design.load_design` (literal reading). Exudyn is
        built from the same reading (its mic_offset and microscope inertias).
    configuration : int, mapping or None
        Table 2.1 number, axis angles, or None (the design's own angles).
    label : str
        Name of the design in tables.
    nonlinear_static : bool
        Also run Exudyn's nonlinear static solver (about 25 ms).
    """
    design = design or load_design()
    if not isinstance(design, Design):
        raise DesignError(f"design must be a Design (from load_design()), got {type(design).__name__}")
    seconds = {}
    start = time.perf_counter()
    result = evaluate(design, configuration)
    matrices = result.matrices
    package_static = result.static_deflections_mm[["x", "y", "z"]].to_numpy() * 1e-3  # rows POINTS
    seconds["package"] = time.perf_counter() - start

    start = time.perf_counter()
    stand = xs.build_stand(design, configuration)
    seconds["exudyn_build"] = time.perf_counter() - start
    start = time.perf_counter()
    linear = xs.linearise(stand)
    seconds["exudyn_linearise"] = time.perf_counter() - start
    start = time.perf_counter()
    eigenvalues = xs.complex_eigenvalues(stand)
    seconds["exudyn_eigenvalues"] = time.perf_counter() - start
    start = time.perf_counter()
    static = xs.linear_static_deflections(linear, result.force_n)
    seconds["exudyn_static"] = time.perf_counter() - start

    package_lambda = xs.upper_half(result.eigenvalues)
    exudyn_lambda, package_lambda = paired_eigenvalues(eigenvalues, package_lambda)
    package = {
        "mass": matrices.mass,
        "stiffness": matrices.stiffness,
        "damping": matrices.damping,
        "point_jacobians": matrices.point_jacobians,
        "eigenvalues": package_lambda,
        "static": package_static,
    }
    exudyn = {
        "mass": linear.mass,
        "stiffness": linear.stiffness,
        "damping": linear.damping,
        "point_jacobians": linear.point_jacobians,
        "eigenvalues": exudyn_lambda,
        "static": static,
    }
    differences = {
        key: relative_difference(exudyn[key], package[key])
        for key in ("mass", "stiffness", "damping", "point_jacobians", "static")
    }
    differences["eigenvalues"] = float(np.max(np.abs(exudyn_lambda - package_lambda) / np.abs(package_lambda)))
    f_pkg, z_pkg = _modal(package_lambda)
    f_exu, z_exu = _modal(exudyn_lambda)
    differences["frequencies"] = float(np.max(np.abs(f_exu - f_pkg) / f_pkg))
    differences["damping_ratios"] = float(np.max(np.abs(z_exu - z_pkg)))
    if nonlinear_static:
        start = time.perf_counter()
        try:
            exudyn["static_nonlinear"] = xs.nonlinear_static_deflections(design, configuration, result.force_n)
            differences["static_nonlinear"] = relative_difference(exudyn["static_nonlinear"], package_static)
        except xs.StaticSolverError:
            # no finite-rotation equilibrium to compare with: not defined for this case
            differences["static_nonlinear"] = math.nan
        seconds["exudyn_static_nonlinear"] = time.perf_counter() - start
    return CrossCheck(design, configuration, label, package, exudyn, differences, seconds)


def _modal(lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """|lambda| / 2 pi and -Re / |lambda| of each eigenvalue (Adams's "undamped natural
    frequency" and damping ratio of a complex pair; for a real root its own rate)."""
    size = np.abs(lam)
    return size / (2 * math.pi), -lam.real / size


@dataclass
class ResponseCheck:
    """The microscope's release response, the package's exact solution beside Exudyn's
    integration (``time_s``, displacements (3, N) [m]).

    Parameters
    ----------
    design : Design
        The design compared.
    configuration : int or mapping
        Its configuration.
    label : str
        Name of the case.
    time_s : array
        Output times [s].
    package, exudyn : (3, N) array
        Microscope displacement [m] of each code.
    step_s : float
        Exudyn's integration step [s].
    force_scale : float
        Factor the force was scaled by (and the response back).
    difference : float
        Along the force: max |dx_F(t)| / max |x_F(t)|.
    difference_all : float
        All three components: max |dx(t)| / max |x(t)|.
    force_direction : (3,) array
        Unit vector of the force.
    seconds : float
        Cost of Exudyn's integration [s].
    """

    design: Design
    configuration: object
    label: str
    time_s: np.ndarray
    package: np.ndarray
    exudyn: np.ndarray
    step_s: float
    force_scale: float
    difference: float  #: along the force: max |Δx_F(t)| / max |x_F(t)|
    difference_all: float  #: all three components: max |Δx(t)| / max |x(t)|
    force_direction: np.ndarray
    seconds: float

    def along_force(self, which: str = "exudyn") -> np.ndarray:
        """The displacement along the force [m] (``"exudyn"`` or ``"package"``).

        Parameters
        ----------
        which : {"exudyn", "package"}
            Whose response.
        """
        return self.force_direction @ getattr(self, which)

    @property
    def reading(self) -> str:
        return self.design.reading

    @property
    def max_difference_m(self) -> float:
        return float(np.max(np.abs(self.exudyn - self.package)))

    @property
    def peak_m(self) -> float:
        return float(np.max(np.abs(self.package)))


def response_check(
    design: Design | None = None,
    configuration=4,
    *,
    label: str = "thesis design",
    step_s: float = 1e-3,
    output_step_s: float = 0.02,
    t_end_s: float = 20.0,
    force_scale: float = 1.0,
) -> ResponseCheck:
    """The 20 s step-release response of eq. 2.1.1 at the microscope's centre of mass: the
    package's exact modal solution against Exudyn's generalised-alpha integration
    (:func:`.exudyn_stand.release_response`) at the output times.

    Parameters
    ----------
    design : Design, optional
        The design (default the thesis design).
    configuration : int or mapping
        Its configuration (default 4).
    label : str
        Name of the case.
    step_s : float
        Exudyn's integration step [s].
    output_step_s : float
        Spacing of the compared samples [s].
    t_end_s : float
        End of the simulation [s].
    force_scale : float
        Factor the force is scaled by (and the response back) in Exudyn.
    """
    design = design or load_design()
    response = xs.release_response(
        design, configuration, t_end_s=t_end_s, step_s=step_s, output_step_s=output_step_s, force_scale=force_scale
    )
    result = evaluate(design, configuration)
    exact = result.response(response.time_s).displacement
    d = result.force_direction
    return ResponseCheck(
        design,
        configuration,
        label,
        response.time_s,
        exact,
        response.displacement,
        step_s,
        force_scale,
        relative_difference(d @ response.displacement, d @ exact),
        relative_difference(response.displacement, exact),
        d,
        response.seconds,
    )


def richardson_difference(coarse: ResponseCheck, fine: ResponseCheck) -> float:
    """Relative difference along the force of the Richardson extrapolation
    (4 x_h/2 - x_h) / 3 of two second-order integrations (steps h and h/2) from the exact
    response: what remains once the integration error's leading term is removed.

    Parameters
    ----------
    coarse, fine : ResponseCheck
        The same case at a step and at half of it.
    """
    if not math.isclose(fine.step_s * 2, coarse.step_s, rel_tol=1e-12):
        raise ValueError(f"steps {coarse.step_s} and {fine.step_s} must be h and h/2")
    if coarse.time_s.shape != fine.time_s.shape or not np.allclose(coarse.time_s, fine.time_s, rtol=0, atol=1e-9):
        raise ValueError("the two responses must share their output times")
    extrapolated = (4 * fine.along_force() - coarse.along_force()) / 3
    return relative_difference(extrapolated, coarse.along_force("package"))


# --------------------------------------------------------------------------------------
# Studies over designs
# --------------------------------------------------------------------------------------


def random_designs(n: int, seed: int = 12, design: Design | None = None) -> list[Design]:
    """``n`` designs drawn uniformly (seeded) over the chapter 4 study ranges of the 44
    variables of Table 4.2 (``studies.sweeps.study_variables`` / ``study_range``; relative
    ranges about ``design``'s values, tied variables moving with their leader).

    Parameters
    ----------
    n : int
        Designs wanted (>= 1).
    seed : int
        Seed of the draw.
    design : Design, optional
        Centre of the relative ranges (default the thesis design).
    """
    from microscope_support.studies.sweeps import study_range, study_variables, with_ties

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n = {n!r} must be a positive integer")
    design = design or load_design()
    names = list(study_variables().index)
    bounds = np.array([study_range(name, design) for name in names])
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(int(n)):
        values = bounds[:, 0] + rng.random(len(names)) * (bounds[:, 1] - bounds[:, 0])
        out.append(design.with_values(with_ties(dict(zip(names, values)))))
    return out


@dataclass
class AgreementStudy:
    """The cases of :func:`agreement_study`.

    Parameters
    ----------
    checks : list of CrossCheck
        The static and modal comparisons.
    responses : list of ResponseCheck
        The release-response comparisons.
    richardson : dict
        (reading, configuration) -> extrapolated difference.
    """

    checks: list
    responses: list
    richardson: dict = field(default_factory=dict)  #: (reading, configuration) -> extrapolated difference

    def frame(self) -> pd.DataFrame:
        """One row per case: label, reading, configuration and each difference."""
        rows = []
        for c in self.checks:
            rows.append({"design": c.label, "reading": c.reading, "configuration": c.configuration, **c.differences})
        for r in self.responses:
            rows.append(
                {
                    "design": r.label,
                    "reading": r.reading,
                    "configuration": r.configuration,
                    "response": r.difference,
                    "response_all": r.difference_all,
                    "response_richardson": self.richardson.get((r.reading, r.configuration), np.nan),
                }
            )
        return pd.DataFrame(rows)


def agreement_study(
    n_random: int = 25,
    seed: int = 12,
    readings=("literal", "updated"),
    configurations=None,
    random_configurations=None,
    response_cases=(("literal", 4),),
    response_step_s: float = 1e-3,
    richardson: bool = False,
    nonlinear_static="thesis design",
    designs=None,
) -> AgreementStudy:
    """The thesis design in every configuration and ``n_random`` seeded random designs,
    in each reading, against Exudyn; and the release response for ``response_cases``.

    Parameters
    ----------
    designs : mapping reading -> Design, optional
        The base design of each reading (default ``load_design(reading)``, labelled "thesis
        design"; another design, e.g. with a book's overrides, is labelled "the design").
        The random designs are drawn about it.
    n_random : int
        Random designs per reading (:func:`random_designs`; >= 0).
    readings : sequence of {"literal", "updated"}
    configurations : sequence of int, optional
        Configurations of the thesis design (default all six of Table 2.1).
    random_configurations : sequence of int, optional
        Configurations of each random design (default all six).
    response_cases : sequence of (reading, configuration)
        Cases (thesis design) whose 20 s release response is integrated by Exudyn
        (about 3-6 s each).
    response_step_s : float
        Exudyn's time step [s].
    richardson : bool
        Integrate the response cases also with half the step and report the Richardson
        extrapolation's difference (``AgreementStudy.richardson``).
    nonlinear_static : bool or "thesis design"
        Run Exudyn's nonlinear static solver for every case, none, or (default) the thesis
        design's cases only (it is for information: the package's model is linear).
    seed : int
        Seed of the random designs.
    """
    if not any(nonlinear_static is v for v in (True, False)) and nonlinear_static != "thesis design":
        raise ValueError(f"nonlinear_static = {nonlinear_static!r} must be True, False or 'thesis design'")
    if isinstance(n_random, bool) or not isinstance(n_random, (int, np.integer)) or n_random < 0:
        raise ValueError(f"n_random = {n_random!r} must be an integer >= 0")
    all_configurations = configuration_numbers()
    configurations = tuple(all_configurations if configurations is None else configurations)
    random_configurations = tuple(all_configurations if random_configurations is None else random_configurations)
    bases = {}
    for reading in set(readings) | {r for r, _ in response_cases}:
        base = (designs or {}).get(reading) or load_design(reading)
        if not isinstance(base, Design) or base.reading != reading:
            raise DesignError(f"designs[{reading!r}] must be a Design of the {reading!r} reading, got {base!r}")
        bases[reading] = (base, "thesis design" if base == load_design(reading) else "the design")
    checks, responses, extrapolated = [], [], {}
    for reading in readings:
        base, label = bases[reading]
        for c in configurations:
            checks.append(cross_check(base, c, label=label, nonlinear_static=bool(nonlinear_static)))
        for k, d in enumerate(random_designs(n_random, seed, base) if n_random else [], start=1):
            for c in random_configurations:
                checks.append(cross_check(d, c, label=f"random design {k}", nonlinear_static=nonlinear_static is True))
    for reading, c in response_cases:
        base, label = bases[reading]
        coarse = response_check(base, c, label=label, step_s=response_step_s)
        responses.append(coarse)
        if richardson:
            fine = response_check(base, c, label=label, step_s=response_step_s / 2)
            extrapolated[(reading, c)] = richardson_difference(coarse, fine)
    return AgreementStudy(checks, responses, extrapolated)


def agreement_table(study: AgreementStudy) -> pd.DataFrame:
    """One row per quantity of :data:`QUANTITIES`: the cases compared, the largest and the
    median relative difference, the case of the largest, and what limits the agreement.

    Columns: ``quantity, normalisation, cases, max_difference, median_difference,
    worst_case, limited_by``.

    Parameters
    ----------
    study : AgreementStudy
        The study.
    """
    frame = study.frame()
    rows = []
    for key, (label, norm, limit) in QUANTITIES.items():
        if key not in frame.columns:
            continue
        part = frame[frame[key].notna()]
        if part.empty:
            continue
        worst = part.loc[part[key].idxmax()]
        configuration = worst["configuration"]
        rows.append(
            {
                "quantity": label,
                "normalisation": norm,
                "cases": int(len(part)),
                "max_difference": float(part[key].max()),
                "median_difference": float(part[key].median()),
                "worst_case": f"{worst['design']}, {worst['reading']}, configuration {configuration}",
                "limited_by": limit,
            }
        )
    return pd.DataFrame(rows)


def cost_table(design: Design | None = None, configuration=4, repeat: int = 20, response: bool = False) -> pd.DataFrame:
    """Cost per design and configuration [ms], Exudyn's route beside the package's, medians
    of ``repeat`` runs in this process (after one warm-up run).

    Rows: ``step`` (what is computed), ``exudyn_ms``, ``package_ms``, ``ratio``. The
    package's matrices come from its generated functions, its modes from the eigenvalues of
    the state matrix, its deflections from the point Jacobians; its response is exact
    (modal superposition) on the thesis grid, Exudyn's integrated with a 1 ms step (only
    with ``response``). Timings vary from run to run (and with the load of the machine):
    they are for the benchmark and the README, not for the book's glued numbers.

    Parameters
    ----------
    design : Design, optional
        The design timed (default the thesis design).
    configuration : int or mapping
        Its configuration (default 4).
    repeat : int
        Runs per step (the median is kept).
    response : bool
        Also time the release response (slow in Exudyn).
    """
    if isinstance(repeat, bool) or not isinstance(repeat, (int, np.integer)) or repeat < 1:
        raise ValueError(f"repeat = {repeat!r} must be a positive integer")
    design = design or load_design()

    def median_ms(function, n=repeat):
        function()
        times = []
        for _ in range(n):
            start = time.perf_counter()
            function()
            times.append(time.perf_counter() - start)
        return float(np.median(times)) * 1e3

    from microscope_support.dynamics import analysis

    state = {}

    def exudyn_build():
        state["stand"] = xs.build_stand(design, configuration)

    def exudyn_linearise():
        state["linear"] = xs.linearise(state["stand"])

    def package_matrices():
        state["matrices"] = stand_matrices(design, configuration)

    def package_eigenvalues():
        m = state["matrices"]
        return np.linalg.eigvals(analysis.state_matrix(m.mass, m.damping, m.stiffness))

    def package_static():
        m = state["matrices"]
        force = np.array([design["Fx"], design["Fy"], design["Fz"]])
        q = (m.microscope_jacobian.T @ force) / np.diag(m.stiffness)
        return np.einsum("pij,j->pi", m.point_jacobians, q)

    build, matrices = median_ms(exudyn_build), median_ms(package_matrices)
    linearise = median_ms(exudyn_linearise)
    eigen, package_eigen = median_ms(lambda: xs.complex_eigenvalues(state["stand"])), median_ms(package_eigenvalues)
    static = median_ms(lambda: xs.linear_static_deflections(state["linear"], state["stand"].force_n))
    package_points = median_ms(package_static)
    rows = [
        {"step": "build the model (Exudyn: bodies, joints, springs, assemble)", "exudyn_ms": build, "package_ms": 0.0},
        {
            "step": "linearised M, K, C (Exudyn: nullspace projection and mapping to q; package: generated functions)",
            "exudyn_ms": linearise,
            "package_ms": matrices,
        },
        {"step": "complex eigenvalues", "exudyn_ms": eigen, "package_ms": package_eigen},
        {"step": "static deflection of every point", "exudyn_ms": static, "package_ms": package_points},
    ]
    rows.append(
        {
            "step": "per design and configuration (sum)",
            "exudyn_ms": sum(r["exudyn_ms"] for r in rows),
            "package_ms": sum(r["package_ms"] for r in rows),
        }
    )
    rows.append(
        {
            "step": "package: evaluate() (modes, static deflection, settling time)",
            "exudyn_ms": math.nan,
            "package_ms": median_ms(lambda: evaluate(design, configuration)),
        }
    )
    if response:
        slow = max(1, repeat // 10)
        rows.append(
            {
                "step": "20 s release response of the microscope (Exudyn: 1 ms steps; package: exact)",
                "exudyn_ms": median_ms(lambda: xs.release_response(design, configuration), n=slow),
                "package_ms": median_ms(lambda: evaluate(design, configuration).response()),
            }
        )
    frame = pd.DataFrame(rows)
    with np.errstate(divide="ignore", invalid="ignore"):
        frame["ratio"] = np.where(frame["package_ms"] > 0, frame["exudyn_ms"] / frame["package_ms"], np.nan)
    return frame


def headline_differences(study: AgreementStudy) -> dict:
    """The agreement in a few numbers (for prose): the largest relative difference of the
    matrices (M, K, C and the point Jacobians), of the eigenvalues, of the linear static
    deflections, of Exudyn's nonlinear statics, of the release response along the force and
    over all components, and the number of design-configuration cases and integrations.

    Parameters
    ----------
    study : AgreementStudy
        The study.
    """
    frame = study.frame()

    def largest(*keys):
        present = [k for k in keys if k in frame.columns and frame[k].notna().any()]
        return float(frame[present].max().max()) if present else math.nan

    return {
        "cases": len(study.checks),
        "random_designs": len({c.label for c in study.checks if c.label.startswith("random design")}),
        "integrations": len(study.responses),
        "matrices": largest("mass", "stiffness", "damping", "point_jacobians"),
        "eigenvalues": largest("eigenvalues", "frequencies"),
        "damping_ratios": largest("damping_ratios"),
        "static": largest("static"),
        "static_nonlinear": largest("static_nonlinear"),
        "response": largest("response"),
        "response_all": largest("response_all"),
        "response_richardson": largest("response_richardson"),
    }
