"""Table 4.14: which design did the thesis simulate? (section 4.4; issue 9)

Section 4.4 builds "a new set of system parameters ... from combining the separate
improvements found with the experiments and respecting the valid ranges" of section 4.3,
but never lists the new values: only their result, Table 4.14 (first natural frequency and
damping ratio in the six configurations of Table 2.1) and the mean 2 % settling time
5.29 s (-17.5 %, eq. 4.4.1). This module poses the inverse problem and solves it with
:mod:`microscope_support.studies.identification`:

- **the changes** (:func:`allowed_changes`): the variables section 4.3 lets change, in the
  directions it allows -- the stiffnesses of joints O and A raised ("Performance
  improvements can be made effectively if the bending stiffness in joint O and A are
  increased"), the centres of mass within the 25 % window of ``data/design_variables.csv``
  ("a feasible range is 25%") in the directions section 4.1.6 found better (the Support's,
  for which 4.1.6 states no direction, both ways), the Arm lighter ("the Arm should have a
  mass as low as possible") or 1 kg heavier with the Yoke lighter (the 36/6 kg split of
  section 4.1.2), the microscope 9-12 kg (section 4.3). Kept: the lengths ("will therefore
  not be adjusted"), the dampings ("will not be treated further"), joints B and C ("cannot
  be lowered"; section 4.1 found no improvement by raising them) and the inertias ("did
  not show much effect"). Section 4.3 gives no upper number for the stiffnesses; the
  identification allows +100 % (Figure 4.8 doubles TAy) so that Table 4.14, not the book's
  +20 % reading, decides the amount.
- **the targets** (:func:`targets`): ``"change"`` (default) -- the model's own initial
  values plus the thesis's change from Table 4.12 to Table 4.14, so that the model's offset
  from the thesis's Adams model at the initial design cancels; or ``"absolute"`` -- Table
  4.14 itself. Residuals are in units of the printed precision: 0.01 Hz and 0.1 percentage
  point.
- **the identification** (:func:`identify`): bounded least squares over all allowed changes
  from several starts; the scaled sensitivity matrix and its singular values (which
  combinations Table 4.14 determines); the best *round* designs (whole tens of per cent,
  whole kilograms, 2.5-point steps of the centres of mass) with at most 1, 2, ... changes;
  the identified design is the one with the fewest changes whose misfit lies within the
  95 % confidence region of the least-squares fit (F test with as many parameters as
  determined directions).

The identified designs of both readings are committed in
``data/designs/table_4_14_identified.csv`` (:func:`write_identified_file`), marked as
identified by this book, not thesis values; :func:`identified_design` loads one as a
:class:`~microscope_support.design.Design`. The book's tables (:func:`reproduction_table`,
:func:`path_table`, :func:`identifiability_table`, :func:`screening_table`,
:func:`profile_table`, :func:`readings_table`) re-evaluate the committed designs in a few
batches; ``tests/test_identification.py`` re-runs the identification and checks the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from microscope_support import data_files
from microscope_support._docstrings import shared_entries
from microscope_support.design import Design, READINGS, load_design, variable_table
from microscope_support.dynamics import metrics
from microscope_support.studies import identification as idn
from microscope_support.thesis.comparison import thesis_mean_settling_time

__all__ = [
    "FREQUENCY_PRECISION_HZ",
    "DAMPING_PRECISION_PP",
    "TARGET_KINDS",
    "allowed_changes",
    "change_table",
    "recommended_changes",
    "targets",
    "problem",
    "identify",
    "Identification",
    "agreement_table",
    "identified_file_rows",
    "write_identified_file",
    "read_identified_file",
    "identified_changes",
    "identified_design",
    "reproduction_table",
    "summary",
    "path_table",
    "identifiability_table",
    "screening_table",
    "profiles",
    "read_profile_file",
    "profile_table",
    "profile_ranges",
    "readings_table",
    "not_applied_table",
    "RECOMMENDATION_GROUPS",
    "recommendation_combinations",
    "stiffness_ceiling_pct",
    "beyond_practical_ranges",
    "thesis_change_rounding_range_pct",
]

#: The printed precision of Tables 4.12 and 4.14: first frequency [Hz], damping ratio [pp].
FREQUENCY_PRECISION_HZ = 0.01
DAMPING_PRECISION_PP = 0.1

#: Kinds of target: the thesis's change added to the model's initial values, or Table 4.14 itself.
TARGET_KINDS = ("change", "absolute")

#: Upper bound of the stiffness changes of joints O and A [%] (section 4.3 gives no number).
STIFFNESS_MAX_PCT = 100.0

#: Confidence level of the region within which a round design counts as reproducing Table 4.14.
CONFIDENCE = 0.95

#: Round designs are searched with at most this many changes.
MAX_ROUND_CHANGES = 4

#: The Arm's changes: the round designs are also searched without them (can Table 4.14 be
#: reproduced without changing the Arm?).
ARM_CHANGES = ("M3", "CoM3")

#: A round step of each kind of change.
STIFFNESS_STEP_PCT = 10.0
MASS_STEP_KG = 1.0
COM_STEP = 0.025

#: Changes the discrete search holds at zero when no round value moves the twelve numbers
#: by one printed digit (norm of the scaled residuals).
FREEZE_BELOW = 1.0

#: The file of the identified designs, inside the data folder.
DATA_FILE = Path("designs") / "table_4_14_identified.csv"

#: The file of the misfit profiles (each change held at its round values, the others refitted).
PROFILE_FILE = Path("designs") / "table_4_14_profiles.csv"

#: The changes whose misfit profiles the book shows.
PROFILE_CHANGES = ("TOx", "TOy", "TAy", "CoM3", "M3")

_TABLE_412 = "table_4_12_initial_performance"
_TABLE_414 = "table_4_14_improved_performance"
_NOTE = "identified by this book from Table 4.14 (issue 9); not a thesis value"

_STIFFNESS_QUOTE = (
    "4.3: Performance improvements can be made effectively if the bending stiffness in joint O "
    "and A are increased; 4.1.3: TOx, TOy and TAy: a higher stiffness results in a lower total "
    "displacement"
)
_COM_QUOTE = "4.3: a feasible range is 25%"

#: The parameters most functions here share, documented once.
_documented = shared_entries(
    reading='reading : {"literal", "updated"}\n    The model reading.',
    kind='kind : {"change", "absolute"}\n    Targets: the changes from Table 4.12 ("change") or the printed values '
    '("absolute").',
    design='design : {"identified", "least_squares", "round_1", ...}\n    Which committed design.',
    initial_design="design : Design, optional\n    The initial design (default Table 2.2).",
)


def _check_reading(reading: str) -> str:
    if reading not in READINGS:
        raise ValueError(f"reading = {reading!r} is not one of {READINGS}")
    return reading


def _check_kind(kind: str) -> str:
    if kind not in TARGET_KINDS:
        raise ValueError(f"kind = {kind!r} is not one of {TARGET_KINDS}")
    return kind


def _practical(name: str) -> tuple[float, float]:
    row = variable_table().loc[name]
    return float(row["practical_min"]), float(row["practical_max"])


def _change(problem_: idn.Problem, label: str) -> idn.Change:
    return problem_.changes[problem_.labels.index(label)]


def _new_value(design: Design, change: idn.Change, value: float) -> float:
    """The new value of the (first) variable ``change`` moves, ``value`` away from ``design``."""
    return design[change.variables[0]] + value * change.per_unit[0]


@_documented
def allowed_changes(design: Design | None = None) -> tuple[idn.Change, ...]:
    """The changes section 4.3 allows, in the directions it allows (see the module docstring).

    Stiffnesses in per cent (TOz follows TOx, Table 4.2), masses in kg, centres of mass as a
    fraction of the link length (the window of ``data/design_variables.csv``).

    Parameters
    ----------
    %(initial_design)s
    """
    design = design or load_design()
    changes = []
    for name in ("TOx", "TOy", "TAx", "TAy", "TAz"):
        followers = ("TOz",) if name == "TOx" else ()
        changes.append(
            idn.relative_change(
                design, name, 0.0, STIFFNESS_MAX_PCT, STIFFNESS_STEP_PCT, followers, note=_STIFFNESS_QUOTE
            )
        )
    directions = {"CoM1": "down", "CoM2": "both", "CoM3": "down", "CoM4": "up"}
    for name, direction in directions.items():
        low, high = _practical(name)
        lower = low - design[name] if direction in ("down", "both") else 0.0
        upper = high - design[name] if direction in ("up", "both") else 0.0
        source = {
            "down": "4.1.6: closer to the base is better",
            "up": "4.1.6: closer to the microscope is better",
            "both": "4.1.6 states no direction",
        }[direction]
        changes.append(idn.offset_change(name, lower, upper, COM_STEP, "1", note=f"{_COM_QUOTE}; {source}"))
    arm = data_files.scalar("best_mass_redistribution_arm_kg") - data_files.design_value("M3")
    study_low = float(variable_table().loc["M3", "study_min"]) - design["M3"]
    changes.append(
        idn.offset_change(
            "M3",
            study_low,
            arm,
            MASS_STEP_KG,
            "kg",
            note="4.3: the Arm should have a mass as low as possible (down to the -20 % "
            "of section 4.1.2); 4.1.2: 36 kg in the Arm/Yoke split",
        )
    )
    yoke = data_files.scalar("best_mass_redistribution_yoke_kg") - data_files.design_value("M4")
    changes.append(
        idn.offset_change(
            "M4",
            2 * yoke,
            0.0,
            MASS_STEP_KG,
            "kg",
            note="4.1.2: the Yoke lighter in the Arm/Yoke split (Table 4.7, down to 5 kg)",
        )
    )
    low, high = _practical("Mmic")
    changes.append(
        idn.offset_change(
            "Mmic",
            low - design["Mmic"],
            high - design["Mmic"],
            MASS_STEP_KG,
            "kg",
            note="4.3: the microscope's modules give 9 kg to 12 kg",
        )
    )
    return tuple(changes)


@_documented
def change_table(design: Design | None = None) -> pd.DataFrame:
    """The allowed changes for the book: change, initial value, lowest and highest value,
    round step, unit and the sentence each follows.

    Parameters
    ----------
    %(initial_design)s
    """
    design = design or load_design()
    rows = []
    for change in allowed_changes(design):
        name = change.variables[0]
        scale = change.per_unit[0]
        rows.append(
            {
                "change": change.label + (" (with TOz)" if len(change.variables) > 1 else ""),
                "initial": design[name],
                "lowest": design[name] + change.lower * scale,
                "highest": design[name] + change.upper * scale,
                "step": f"{change.step:g} {change.unit}" if change.unit != "1" else f"{100 * change.step:g} %",
                "unit": variable_table().loc[name, "unit"],
                "source": change.note,
            }
        )
    return pd.DataFrame(rows)


@_documented
def recommended_changes(design: Design | None = None) -> dict[str, float]:
    """The values sections 4.1-4.3 recommend, as changes (the book's reconstruction of
    section 4.4): TOx, TOy, TAy at the practical maximum of ``data/design_variables.csv``
    (+20 %), CoM1 and CoM3 at the low edge and CoM4 at the high edge of their window, the
    Arm/Yoke split 36/6 kg of section 4.1.2.

    Parameters
    ----------
    %(initial_design)s
    """
    design = design or load_design()
    out = {}
    for name in ("TOx", "TOy", "TAy"):
        out[name] = (_practical(name)[1] / design[name] - 1) * 100
    out["CoM1"] = _practical("CoM1")[0] - design["CoM1"]
    out["CoM3"] = _practical("CoM3")[0] - design["CoM3"]
    out["CoM4"] = _practical("CoM4")[1] - design["CoM4"]
    out["M3"] = data_files.scalar("best_mass_redistribution_arm_kg") - design["M3"]
    out["M4"] = data_files.scalar("best_mass_redistribution_yoke_kg") - design["M4"]
    return {k: round(v, 9) for k, v in out.items()}


#: The recommendations of sections 4.1-4.3 as the reconstruction of section 4.4 groups them
#: (one choice each; the Arm/Yoke split of section 4.1.2 moves M3 and M4 together).
RECOMMENDATION_GROUPS = (("TOx",), ("TOy",), ("TAy",), ("CoM1",), ("CoM3",), ("CoM4",), ("M3", "M4"))


@_documented
def recommendation_combinations(reading: str = "literal", kind: str = "change") -> pd.DataFrame:
    """Every combination of the recommendations of sections 4.1-4.3 at their own limits
    (:func:`recommended_changes`, grouped as :data:`RECOMMENDATION_GROUPS`) against Table 4.14.

    Parameters
    ----------
    %(reading)s
    kind : {"change", "absolute"}
        Targets, as for :func:`targets`.

    Returns
    -------
    pandas.DataFrame
        One row per non-empty combination, sorted by misfit: ``changes`` (text),
        ``n_choices``, ``cost`` (sum of the squared residuals, printed digits), ``limit``
        (the largest misfit inside the 95 % confidence region of the least-squares fit) and
        ``inside`` (the combination reproduces Table 4.14 within that region).
    """
    import itertools

    p = problem(reading, kind)
    recommended = recommended_changes(p.design)
    limit = _committed_fit(reading, kind)[5]
    names, sizes, vectors = [], [], []
    for k in range(1, len(RECOMMENDATION_GROUPS) + 1):
        for subset in itertools.combinations(RECOMMENDATION_GROUPS, k):
            labels = {label for group in subset for label in group}
            vector = np.array([recommended[label] if label in labels else 0.0 for label in p.labels])
            names.append(_describe(p, vector))
            sizes.append(k)
            vectors.append(vector)
    cost = p.cost(np.array(vectors))
    frame = pd.DataFrame({"changes": names, "n_choices": sizes, "cost": cost, "limit": limit, "inside": cost <= limit})
    return frame.sort_values("cost").reset_index(drop=True)


@_documented
def stiffness_ceiling_pct(name: str = "TOy", design: Design | None = None) -> float:
    """The practical ceiling of a stiffness as a change of its initial value [%]: the
    ``practical_max`` of ``data/design_variables.csv`` (the book's reading of section 4.3).

    Parameters
    ----------
    name : str
        A stiffness with a practical maximum (TOx, TOy, TAy).
    %(initial_design)s
    """
    design = design or load_design()
    return float((_practical(name)[1] / design[name] - 1) * 100)


@_documented
def beyond_practical_ranges(reading: str = "literal", design: str = "identified") -> dict[str, float]:
    """The changes of a committed design (default the identified one) beyond the practical
    ranges of ``data/design_variables.csv``: label -> change (in the change's unit).

    The identification lets the stiffnesses of joints O and A rise by up to +100 %
    (:func:`allowed_changes`); the book's reading of section 4.3 elsewhere caps them at its
    practical maximum (+20 %). The other changes are bounded by their practical windows
    already.

    Parameters
    ----------
    %(reading)s
    design : str
        A design of ``data/designs/table_4_14_identified.csv`` (``"identified"``,
        ``"least_squares"``, ``"round_1"``, ...).
    """
    p = problem(reading)
    vector = _change_vector(p, reading, design)
    out = {}
    for change, value in zip(p.changes, vector):
        if change.unit == "%" and value > stiffness_ceiling_pct(change.variables[0], p.design) + 1e-9:
            out[change.label] = float(value)
    return out


def _thesis_tables() -> tuple[pd.DataFrame, pd.DataFrame]:
    before = data_files.read_table(_TABLE_412).set_index("configuration")
    after = data_files.read_table(_TABLE_414).set_index("configuration")
    return before, after


@_documented
def targets(reading: str = "literal", kind: str = "change") -> idn.Targets:
    """The twelve target numbers of Table 4.14 for ``reading``.

    ``"change"``: the model's initial first frequency [Hz] and damping ratio [%] in each
    configuration plus the thesis's change from Table 4.12 to Table 4.14; ``"absolute"``:
    Table 4.14 as printed. Precision 0.01 Hz and 0.1 pp (the printed digits).

    Parameters
    ----------
    %(reading)s
    %(kind)s
    """
    _check_reading(reading)
    _check_kind(kind)
    before, after = _thesis_tables()
    configurations = tuple(int(c) for c in after.index)
    f, z = after["first_frequency_hz"].to_numpy(float), after["damping_ratio_pct"].to_numpy(float)
    if kind == "change":
        base = _model_initial(reading, configurations)
        f = base[: len(configurations)] + f - before.loc[list(configurations), "first_frequency_hz"].to_numpy(float)
        z = base[len(configurations) :] + z - before.loc[list(configurations), "damping_ratio_pct"].to_numpy(float)
    return idn.Targets(configurations, tuple(f), tuple(z), FREQUENCY_PRECISION_HZ, DAMPING_PRECISION_PP)


def _model_initial(reading: str, configurations) -> np.ndarray:
    design = load_design(reading)
    changes = allowed_changes(design)
    dummy = idn.Targets(configurations, (1.0,) * len(configurations), (1.0,) * len(configurations), 1.0, 1.0)
    return idn.Problem(design, changes, dummy).predict(np.zeros(len(changes)))[0]


@cache
def problem(reading: str = "literal", kind: str = "change") -> idn.Problem:
    """The identification problem: the initial design of ``reading``, :func:`allowed_changes`,
    :func:`targets` (one object per reading and kind, kept in memory)."""
    design = load_design(_check_reading(reading))
    return idn.Problem(design, allowed_changes(design), targets(reading, kind))


@cache
def _committed_fit(reading: str, kind: str):
    """The committed least-squares optimum of ``reading``: (changes, cost, singular values,
    singular vectors, number of determined directions, confidence limit); kept in memory
    (cleared by :func:`write_identified_file`)."""
    p = problem(reading, kind)
    anchor = _change_vector(p, reading, "least_squares")
    cost = float(p.cost(anchor)[0])
    singular, vectors = idn.sensitivity_svd(p, anchor, noise=rounding_noise(kind))
    determined = int(np.sum(singular["uncertainty_steps"] < 0.5))
    return anchor, cost, singular, vectors, determined, confidence_limit(cost, determined, len(p.targets.vector))


def rounding_noise(kind: str = "change") -> float:
    """Standard deviation of a target's rounding error [printed digits]: one printed number
    (``"absolute"``) or the difference of two (``"change"``)."""
    return idn.ROUNDING_STD * (math.sqrt(2) if _check_kind(kind) == "change" else 1.0)


def confidence_limit(cost: float, determined: int, entries: int = 12) -> float:
    """The largest cost inside the :data:`CONFIDENCE` region of a least-squares fit of cost
    ``cost`` with ``determined`` parameters and ``entries`` residuals (F test)."""
    p = max(1, int(determined))
    dof = entries - p
    if dof < 1:
        raise ValueError(f"{entries} residuals cannot test {p} parameters")
    return float(cost * (1 + p / dof * stats.f.ppf(CONFIDENCE, p, dof)))


@dataclass
class Identification:
    """The result of :func:`identify` (one reading, one kind of target).

    Parameters
    ----------
    reading, kind : str
        As for :func:`identify`.
    problem : Problem
        The identification problem.
    fit : Fit
        The least-squares optimum of every change.
    singular, vectors : pandas.DataFrame
        Singular values and vectors of the sensitivity at the optimum.
    determined : int
        Directions the targets determine.
    limit : float
        Confidence limit of the cost.
    path : list of DiscreteResult
        The round designs with 1, 2, ... changes.
    chosen : DiscreteResult
        The identified round design (the fewest changes inside the limit).
    support_fit : Fit
        Least squares on the identified design's changes only.
    without_arm : DiscreteResult
        The best round design that leaves the Arm unchanged.
    """

    reading: str
    kind: str
    problem: idn.Problem
    fit: idn.Fit
    singular: pd.DataFrame
    vectors: pd.DataFrame
    determined: int
    limit: float
    path: list
    chosen: idn.DiscreteResult
    support_fit: idn.Fit
    without_arm: idn.DiscreteResult


@_documented
def identify(
    reading: str = "literal",
    kind: str = "change",
    starts: int = 3,
    seed: int = 0,
    max_changes: int = MAX_ROUND_CHANGES,
    keep: int = 100,
) -> Identification:
    """Identify the design behind Table 4.14 (slow: about a minute).

    1. bounded least squares over :func:`allowed_changes` from ``starts`` starts (the
       initial design and seeded Latin-hypercube points);
    2. the singular values of the scaled sensitivity matrix at the optimum, each change in
       its round step; a direction is *determined* when its standard deviation for
       rounding errors alone (:func:`rounding_noise`) is below half a round step;
    3. the best round designs with at most 1, 2, ... ``max_changes`` changes; the
       identified one is the first whose cost lies within the :data:`CONFIDENCE` region of
       the least-squares fit (:func:`confidence_limit` with the number of determined
       directions), else the best with ``max_changes``;
    4. least squares again with only the identified design's changes free (the others at
       zero), started at the round design: the continuous values the round ones stand for
       (:func:`agreement_table`);
    5. the best round design with at most ``max_changes`` changes that leaves the Arm
       (:data:`ARM_CHANGES`) unchanged.

    Parameters
    ----------
    %(reading)s
    %(kind)s
    starts : int
        Starts of the least-squares fit.
    seed : int
        Seed of the starts.
    max_changes : int
        Most non-zero changes of the round designs searched.
    keep : int
        Candidates evaluated exactly per round of the discrete search.
    """
    p = problem(reading, kind)
    fit = idn.least_squares_fit(p, starts=starts, seed=seed)
    singular, vectors = idn.sensitivity_svd(p, fit.changes, noise=rounding_noise(kind))
    determined = int(np.sum(singular["uncertainty_steps"] < 0.5))
    limit = confidence_limit(fit.cost, determined, len(p.targets.vector))
    path, chosen = [], None
    for n in range(1, int(max_changes) + 1):
        result = idn.discrete_search(p, anchor=fit.changes, keep=keep, max_changes=n, freeze_below=FREEZE_BELOW)
        path.append(result)
        if result.cost <= limit:
            chosen = result
            break
    chosen = chosen or path[-1]
    zero = {label: 0.0 for label, value in zip(p.labels, chosen.changes) if abs(value) < 1e-12}
    support_fit = idn.least_squares_fit(p, starts=1, fixed=zero, initial=chosen.changes)
    without = idn.Problem(p.design, [c for c in p.changes if c.label not in ARM_CHANGES], p.targets)
    found = idn.discrete_search(without, keep=keep, max_changes=max_changes, freeze_below=FREEZE_BELOW)
    vector = np.array([dict(zip(without.labels, found.changes)).get(label, 0.0) for label in p.labels])
    r = p.residuals(vector)[0]
    without_arm = idn.DiscreteResult(
        p.labels, vector, r, float(np.sum(r**2)), found.candidates, found.frozen, found.rounds
    )
    return Identification(
        reading, kind, p, fit, singular, vectors, determined, limit, path, chosen, support_fit, without_arm
    )


def agreement_table(identification: Identification) -> pd.DataFrame:
    """The round design against least squares on the same changes: per change of the
    identified design, its round value, the least-squares value with only those changes
    free, the difference in round steps, and the standard deviation of the least-squares
    value for rounding errors alone [round steps] (from the scaled sensitivity matrix of
    those changes), "determined" when it is below half a step.

    Parameters
    ----------
    identification : Identification
        A result of :func:`identify`.
    """
    p = identification.problem
    free = np.abs(identification.chosen.changes) > 1e-12
    jac = p.jacobian(identification.support_fit.changes)[:, free] * p.steps[free]
    covariance = np.linalg.pinv(jac.T @ jac) * rounding_noise(identification.kind) ** 2
    std = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    rows = []
    for k, j in enumerate(np.nonzero(free)[0]):
        rows.append(
            {
                "change": p.labels[j],
                "unit": p.changes[j].unit,
                "round": identification.chosen.changes[j],
                "least_squares": identification.support_fit.changes[j],
                "difference_steps": (identification.chosen.changes[j] - identification.support_fit.changes[j])
                / p.steps[j],
                "std_steps": float(std[k]),
                "determined": "determined" if std[k] < 0.5 else "not determined",
            }
        )
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------------------
# The committed file of identified designs
# --------------------------------------------------------------------------------------


def _design_rows(
    reading: str, name: str, problem_: idn.Problem, changes: np.ndarray, how: str, only_nonzero: bool
) -> list[dict]:
    rows = []
    for change, value in zip(problem_.changes, changes):
        if only_nonzero and abs(value) < 1e-12:
            continue
        for variable, per_unit in zip(change.variables, change.per_unit):
            initial = problem_.design[variable]
            rows.append(
                {
                    "reading": reading,
                    "design": name,
                    "change": change.label,
                    "variable": variable,
                    "change_value": round(float(value), 6),
                    "change_unit": change.unit,
                    "initial_value": initial,
                    "value": round(initial + float(value) * per_unit, 9),
                    "how": how,
                    "note": _NOTE,
                }
            )
    return rows


def identified_file_rows(identifications) -> pd.DataFrame:
    """The rows of ``data/designs/table_4_14_identified.csv`` for the given identifications:
    per reading the least-squares optimum (every change), the round designs of the search
    path (``round_1``, ``round_2``, ...; their changes) and the identified one.

    Parameters
    ----------
    identifications : sequence of Identification
        Results of :func:`identify`, one per reading.
    """
    rows = []
    for ident in identifications:
        rows += _design_rows(
            ident.reading,
            "least_squares",
            ident.problem,
            ident.fit.changes,
            f"bounded least squares over the changes of section 4.3 ({ident.kind} target)",
            False,
        )
        for n, result in enumerate(ident.path, start=1):
            rows += _design_rows(
                ident.reading,
                f"round_{n}",
                ident.problem,
                result.changes,
                f"best round design with at most {n} changes ({ident.kind} target)",
                True,
            )
        rows += _design_rows(
            ident.reading,
            "identified",
            ident.problem,
            ident.chosen.changes,
            f"fewest round changes within the {100 * CONFIDENCE:.0f} % confidence region of the "
            f"least-squares fit ({ident.kind} target)",
            True,
        )
        rows += _design_rows(
            ident.reading,
            "without_arm",
            ident.problem,
            ident.without_arm.changes,
            f"best round design with at most {MAX_ROUND_CHANGES} "
            f"changes, the Arm ({', '.join(ARM_CHANGES)}) unchanged ({ident.kind} target)",
            True,
        )
    return pd.DataFrame(rows)


def profiles(identification: Identification, changes=PROFILE_CHANGES, iterations: int = 4) -> pd.DataFrame:
    """Misfit profiles from the least-squares optimum of ``identification``: each of
    ``changes`` held at each of its round values, the others refitted by bounded
    Gauss-Newton (:func:`~microscope_support.studies.identification.change_profile`; slow,
    about 20 s a change). Columns: reading, change, value, cost, then the refitted changes.

    Parameters
    ----------
    identification : Identification
        A result of :func:`identify`.
    changes : sequence of str
        The changes profiled.
    iterations : int
        Gauss-Newton refits per point.
    """
    frames = []
    for label in changes:
        prof = idn.change_profile(identification.problem, identification.fit.changes, label, iterations=iterations)
        prof.insert(0, "change", label)
        prof.insert(0, "reading", identification.reading)
        frames.append(prof)
    return pd.concat(frames, ignore_index=True)


def write_identified_file(folder: Path | None = None, readings=READINGS, **options) -> tuple[Path, Path]:
    """Run :func:`identify` and :func:`profiles` for ``readings`` and write
    ``designs/table_4_14_identified.csv`` and ``designs/table_4_14_profiles.csv`` in
    ``folder`` (default: the data folder). Slow: a few minutes.

    Parameters
    ----------
    folder : Path, optional
        Folder written (default the data folder).
    readings : sequence of str
        The readings identified.
    **options
        Keywords of :func:`identify`.
    """
    identifications = [identify(r, **options) for r in readings]
    folder = Path(folder) if folder is not None else data_files.data_dir()
    paths = folder / DATA_FILE, folder / PROFILE_FILE
    paths[0].parent.mkdir(parents=True, exist_ok=True)
    identified_file_rows(identifications).to_csv(paths[0], index=False)
    pd.concat([profiles(i) for i in identifications], ignore_index=True).round(9).to_csv(paths[1], index=False)
    _committed_fit.cache_clear()
    return paths


def _read_committed(name: Path) -> pd.DataFrame:
    path = data_files.data_dir() / name
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} does not exist: write it with microscope_support.thesis.table_4_14.write_identified_file()"
        )
    return pd.read_csv(path)


def read_profile_file() -> pd.DataFrame:
    """``data/designs/table_4_14_profiles.csv`` (see :func:`profiles`)."""
    return _read_committed(PROFILE_FILE)


def read_identified_file() -> pd.DataFrame:
    """``data/designs/table_4_14_identified.csv`` (see :func:`identified_file_rows`)."""
    return _read_committed(DATA_FILE)


def _rows_of(reading: str, design: str) -> pd.DataFrame:
    _check_reading(reading)
    frame = read_identified_file()
    rows = frame[(frame["reading"] == reading) & (frame["design"] == design)]
    if rows.empty:
        names = sorted(set(frame.loc[frame["reading"] == reading, "design"]))
        raise ValueError(f"design = {design!r} is not in {DATA_FILE} for reading {reading!r}; allowed: {names}")
    return rows


@_documented
def identified_changes(reading: str = "literal", design: str = "identified") -> pd.Series:
    """The changes of a committed design (label -> value in the change's unit; the changes
    that are zero are not listed for the round designs).

    Parameters
    ----------
    %(reading)s
    %(design)s
    """
    rows = _rows_of(reading, design).drop_duplicates("change")
    return pd.Series(rows["change_value"].to_numpy(float), index=rows["change"].tolist(), name=design)


def _change_vector(problem_: idn.Problem, reading: str, design: str) -> np.ndarray:
    changes = identified_changes(reading, design)
    unknown = [c for c in changes.index if c not in problem_.labels]
    if unknown:
        raise ValueError(f"{DATA_FILE}: changes {unknown} are not among the allowed changes {problem_.labels}")
    return np.array([changes.get(label, 0.0) for label in problem_.labels])


@_documented
def identified_design(reading: str = "literal", design: str = "identified") -> Design:
    """A committed design as a :class:`~microscope_support.design.Design` (the initial
    design of ``reading`` with the identified changes; identified by this book from Table
    4.14, not thesis values). ``design``: ``"identified"``, ``"least_squares"`` or
    ``"round_<n>"``.

    Parameters
    ----------
    %(reading)s
    %(design)s
    """
    rows = _rows_of(reading, design)
    return load_design(reading).with_values(dict(zip(rows["variable"], rows["value"].astype(float))))


# --------------------------------------------------------------------------------------
# The book's tables (fast: the committed designs re-evaluated in a few batches)
# --------------------------------------------------------------------------------------


def _committed_names(reading: str) -> list[str]:
    frame = read_identified_file()
    names = list(dict.fromkeys(frame.loc[frame["reading"] == reading, "design"]))
    return names


def _evaluate(problem_: idn.Problem, vectors: np.ndarray):
    out = problem_.measures(vectors)
    f = out[:, :, idn._FREQUENCY]
    z = 100 * out[:, :, idn._DAMPING]
    ts = out[:, :, idn._SETTLING]
    return f, z, ts


@_documented
def reproduction_table(reading: str = "literal", design: str = "identified", kind: str = "change") -> pd.DataFrame:
    """Table 4.14 beside the committed design, per configuration: the thesis's Table 4.12
    and 4.14 values, the model's initial and identified values, the difference from Table
    4.14 (model - thesis) and the difference of the rise from Table 4.12 (what the
    identification fits); frequencies [Hz], damping ratios [%], settling times (eq. 1.4.1) [s].

    Parameters
    ----------
    %(reading)s
    %(design)s
    %(kind)s
    """
    p = problem(reading, kind)
    before, after = _thesis_tables()
    configurations = list(p.targets.configurations)
    vectors = np.vstack([np.zeros(len(p.labels)), _change_vector(p, reading, design)])
    f, z, ts = _evaluate(p, vectors)
    thesis_ts = _thesis_settling(after)
    out = pd.DataFrame(
        {
            "configuration": configurations,
            "axis1_2_deg": after.loc[configurations, "axis1_2_deg"].to_numpy(),
            "axis3_deg": after.loc[configurations, "axis3_deg"].to_numpy(),
            "thesis_initial_hz": before.loc[configurations, "first_frequency_hz"].to_numpy(),
            "thesis_hz": after.loc[configurations, "first_frequency_hz"].to_numpy(),
            "model_initial_hz": f[0],
            "model_hz": f[1],
            "thesis_initial_pct": before.loc[configurations, "damping_ratio_pct"].to_numpy(),
            "thesis_pct": after.loc[configurations, "damping_ratio_pct"].to_numpy(),
            "model_initial_pct": z[0],
            "model_pct": z[1],
            "thesis_settling_s": thesis_ts.loc[configurations].to_numpy(),
            "model_settling_s": ts[1],
        }
    )
    out["difference_hz"] = out["model_hz"] - out["thesis_hz"]
    out["difference_pp"] = out["model_pct"] - out["thesis_pct"]
    out["rise_difference_hz"] = (out["model_hz"] - out["model_initial_hz"]) - (
        out["thesis_hz"] - out["thesis_initial_hz"]
    )
    out["rise_difference_pp"] = (out["model_pct"] - out["model_initial_pct"]) - (
        out["thesis_pct"] - out["thesis_initial_pct"]
    )
    return out


def _thesis_settling(table: pd.DataFrame) -> pd.Series:
    return pd.Series(
        [
            metrics.settling_time(2 * math.pi * f, z / 100)
            for f, z in zip(table["first_frequency_hz"], table["damping_ratio_pct"])
        ],
        index=table.index,
    )


def thesis_change_rounding_range_pct() -> tuple[float, float]:
    """The change of the mean settling time (eq. 4.4.1) [%] that Tables 4.12 and 4.14 allow
    within their rounding (each frequency +/- 0.005 Hz, each damping ratio +/- 0.05 pp):
    (lowest, highest). Eq. 1.4.1 falls with both, so the extremes are at the corners."""
    before, after = _thesis_tables()
    h, d = FREQUENCY_PRECISION_HZ / 2, DAMPING_PRECISION_PP / 2

    def mean(table, sign):
        return float(
            _thesis_settling(
                pd.DataFrame(
                    {
                        "first_frequency_hz": table["first_frequency_hz"] + sign * h,
                        "damping_ratio_pct": table["damping_ratio_pct"] + sign * d,
                    }
                )
            ).mean()
        )

    low = mean(after, +1) / mean(before, -1) - 1
    high = mean(after, -1) / mean(before, +1) - 1
    return 100 * low, 100 * high


@_documented
def summary(reading: str = "literal", design: str = "identified", kind: str = "change") -> dict:
    """The numbers the book glues for a committed design: the largest differences from
    Table 4.14 and from its rises (frequency [Hz], damping [pp]), the largest residual in
    printed digits, the model's mean settling time (eq. 1.4.1) [s] and its change from the
    initial design [%], beside the thesis's 5.29 s and -17.5 % (eq. 4.4.1) and the range
    its rounding allows; the number of changes.

    Parameters
    ----------
    %(reading)s
    %(design)s
    %(kind)s
    """
    table = reproduction_table(reading, design, kind)
    p = problem(reading, kind)
    initial_mean = float(np.mean(_evaluate(p, np.zeros((1, len(p.labels))))[2][0]))
    mean = float(table["model_settling_s"].mean())
    low, high = thesis_change_rounding_range_pct()
    residual = (
        np.r_[table["rise_difference_hz"] / FREQUENCY_PRECISION_HZ, table["rise_difference_pp"] / DAMPING_PRECISION_PP]
        if kind == "change"
        else np.r_[table["difference_hz"] / FREQUENCY_PRECISION_HZ, table["difference_pp"] / DAMPING_PRECISION_PP]
    )
    return {
        "max_frequency_difference_hz": float(table["difference_hz"].abs().max()),
        "max_damping_difference_pp": float(table["difference_pp"].abs().max()),
        "max_frequency_rise_difference_hz": float(table["rise_difference_hz"].abs().max()),
        "max_damping_rise_difference_pp": float(table["rise_difference_pp"].abs().max()),
        "max_residual_digits": float(np.max(np.abs(residual))),
        "rms_residual_digits": float(np.sqrt(np.mean(residual**2))),
        "cost": float(np.sum(residual**2)),
        "model_initial_mean_settling_s": initial_mean,
        "mean_settling_s": mean,
        "change_pct": metrics.relative_change_pct(mean, initial_mean),
        "thesis_mean_settling_s": thesis_mean_settling_time(_TABLE_414),
        "thesis_change_pct": data_files.scalar("improved_settling_time_change_pct"),
        "thesis_change_low_pct": low,
        "thesis_change_high_pct": high,
        "changes": int(len(identified_changes(reading, design)))
        if design != "least_squares"
        else int(np.sum(np.abs(_change_vector(p, reading, design)) > 1e-9)),
    }


def _number(value: float) -> str:
    return f"{value:.0f}" if abs(value - round(value)) < 1e-9 else f"{value:.2f}"


def _one_change(problem_: idn.Problem, label: str, value: float) -> str:
    """One change as the book prints it: ``TAy +10 %``, ``CoM3 42.5 %``, ``M3 31 kg``;
    unchanged: ``TAy unchanged``, ``CoM3 50.0 % (unchanged)``, ``M3 35 kg (unchanged)``."""
    change = _change(problem_, label)
    new = _new_value(problem_.design, change, value)
    same = abs(value) < 1e-9
    if change.unit == "%":
        return (
            f"{label} unchanged"
            if same
            else f"{label} {_signed(value, '+.0f' if abs(value - round(value)) < 1e-9 else '+.1f')} %"
        )
    text = f"{label} {_number(new)} kg" if change.unit == "kg" else f"{label} {100 * new:.1f} %"
    return text + (" (unchanged)" if same else "")


def _describe(problem_: idn.Problem, vector: np.ndarray) -> str:
    parts = [_one_change(problem_, label, value) for label, value in zip(problem_.labels, vector) if abs(value) > 1e-9]
    return ", ".join(parts) if parts else "(none)"


@_documented
def path_table(reading: str = "literal", kind: str = "change") -> pd.DataFrame:
    """The committed designs re-evaluated: design, its changes (text), the number of
    changes, the exact cost, the rms and largest residual [printed digits] and the change of
    the mean settling time from the initial design [%]; ``identified`` marks the identified
    one with the word "identified".

    Parameters
    ----------
    %(reading)s
    %(kind)s
    """
    p = problem(reading, kind)
    names = [n for n in _committed_names(reading) if n != "identified"]
    vectors = np.array([_change_vector(p, reading, n) for n in names])
    chosen = _change_vector(p, reading, "identified")
    r = p.residuals(vectors)
    ts = _evaluate(p, np.vstack([np.zeros(len(p.labels)), vectors]))[2].mean(axis=1)
    labels = {
        "least_squares": "least squares, every change",
        "without_arm": f"round, at most {MAX_ROUND_CHANGES} changes, the Arm unchanged",
    }
    return pd.DataFrame(
        {
            "design": [
                labels.get(n, f"round, at most {n.split('_')[1]} change" + ("s" if n != "round_1" else ""))
                for n in names
            ],
            "changes": [_describe(p, v) for v in vectors],
            "n_changes": [int(np.sum(np.abs(v) > 1e-9)) for v in vectors],
            "cost": np.sum(r**2, axis=1),
            "rms_digits": np.sqrt(np.mean(r**2, axis=1)),
            "max_digits": np.max(np.abs(r), axis=1),
            "change_pct": (ts[1:] / ts[0] - 1) * 100,
            "identified": [
                "identified" if np.allclose(v, chosen) and n != "least_squares" else "" for n, v in zip(names, vectors)
            ],
        }
    )


@_documented
def identifiability_table(reading: str = "literal", kind: str = "change") -> pd.DataFrame:
    """Singular values of the scaled sensitivity matrix at the committed least-squares
    optimum (each change in its round step): direction, singular value, the standard
    deviation along it for rounding errors alone [round steps], the leading changes, and
    "determined" / "not determined" (standard deviation below / above half a step).

    Parameters
    ----------
    %(reading)s
    %(kind)s
    """
    values = _committed_fit(_check_reading(reading), _check_kind(kind))[2].copy()
    values["determined"] = np.where(values["uncertainty_steps"] < 0.5, "determined", "not determined")
    return values


#: Groups of changes the screening drops together.
SCREENING_GROUPS = {
    "Arm (M3, CoM3)": ("M3", "CoM3"),
    "joints O and A": ("TOx", "TOy", "TAx", "TAy", "TAz"),
    "Yoke and microscope masses": ("M4", "Mmic"),
    "CoM1, CoM2, CoM4": ("CoM1", "CoM2", "CoM4"),
}


@_documented
def screening_table(
    reading: str = "literal", kind: str = "change", iterations: int = 3, groups: bool = False, alone: bool = True
) -> pd.DataFrame:
    """Each change judged by itself from the committed least-squares optimum: each change
    alone, the recommended values of :func:`recommended_changes` forced one at a time (the
    other changes refitted) and, with ``groups``, the groups of :data:`SCREENING_GROUPS`
    dropped (:func:`~microscope_support.studies.identification.screen_changes`);
    ``alone=False`` leaves out the single-change rows.

    A forced value that the committed profiles hold (:func:`profiles`, ``kind="change"``)
    is taken from them, its refitted design re-evaluated exactly; the others are refitted
    here (bounded Gauss-Newton, ``iterations``). ``cost_increase`` is over the least-squares
    cost; ``verdict``: "ruled out" above the confidence limit, "allowed" below it.

    Parameters
    ----------
    %(reading)s
    %(kind)s
    iterations : int
        Gauss-Newton refits of each forced change.
    groups : bool
        Also drop the groups of :data:`SCREENING_GROUPS`.
    alone : bool
        Include each change alone.
    """
    p = problem(reading, kind)
    anchor, cost, _, _, _, limit = _committed_fit(reading, kind)
    recommended = recommended_changes(p.design)
    stored = read_profile_file() if kind == "change" else pd.DataFrame(columns=["reading", "change", "value"])
    stored = stored[stored["reading"] == reading]
    from_profiles = {}
    for label, value in recommended.items():
        row = stored[(stored["change"] == label) & np.isclose(stored["value"], value, atol=1e-9)]
        if len(row):
            from_profiles[label] = row[list(p.labels)].to_numpy(float)[0]
    frame = idn.screen_changes(
        p,
        anchor,
        {k: v for k, v in recommended.items() if k not in from_profiles},
        SCREENING_GROUPS if groups else None,
        iterations,
        alone,
    )
    if from_profiles:
        costs = p.cost(np.array(list(from_profiles.values())))
        unit = {c.label: c.unit for c in p.changes}
        extra = pd.DataFrame(
            {
                "kind": "forced",
                "subject": list(from_profiles),
                "held": [f"{k} = {recommended[k]:g} {unit[k]}".strip() for k in from_profiles],
                "value": [recommended[k] for k in from_profiles],
                "cost": costs,
                "cost_increase": costs - cost,
            }
        )
        frame = pd.concat([frame, extra], ignore_index=True)
        order = {"alone": 0, "forced": 1, "dropped": 2}
        rank = {label: i for i, label in enumerate(recommended)}
        frame = frame.sort_values(
            ["kind", "subject"],
            key=lambda col: col.map(order) if col.name == "kind" else col.map(lambda v: rank.get(v, -1)),
        ).reset_index(drop=True)
    frame["verdict"] = np.where(frame["cost"] > limit, "ruled out", "allowed")
    return frame


@_documented
def profile_table(reading: str = "literal", kind: str = "change") -> pd.DataFrame:
    """The committed misfit profiles (:func:`profiles`) re-evaluated: one row per change and
    round value with the exact ``cost`` of the stored refitted design, the book's text of
    the held value (``shown``) and "inside" / "outside" the confidence limit of the
    committed least-squares fit (``out.attrs["limit"]``).

    Parameters
    ----------
    %(reading)s
    %(kind)s
    """
    p = problem(reading, kind)
    stored = read_profile_file()
    stored = stored[stored["reading"] == _check_reading(reading)].reset_index(drop=True)
    if stored.empty:
        raise ValueError(f"{PROFILE_FILE} has no profiles for reading {reading!r}")
    cost = p.cost(stored[list(p.labels)].to_numpy(float))
    limit = _committed_fit(reading, kind)[5]
    out = pd.DataFrame(
        {"change": stored["change"], "value": stored["value"], "cost": cost, "stored_cost": stored["cost"]}
    )
    out["shown"] = [_one_change(p, c, v) for c, v in zip(out["change"], out["value"])]
    out["inside"] = np.where(out["cost"] <= limit, "inside", "outside")
    out.attrs["limit"] = limit
    return out


@_documented
def profile_ranges(reading: str = "literal", kind: str = "change") -> pd.DataFrame:
    """Per profiled change, the round values inside the confidence limit: lowest and
    highest (as the book prints them) and how many of the change's round values that is.

    Parameters
    ----------
    %(reading)s
    %(kind)s
    """
    table = profile_table(reading, kind)
    rows = []
    for change, part in table.groupby("change", sort=False):
        inside = part[part["inside"] == "inside"]
        rows.append(
            {
                "change": change,
                "lowest": inside["shown"].iloc[0] if len(inside) else "none",
                "highest": inside["shown"].iloc[-1] if len(inside) else "none",
                "inside": len(inside),
                "values": len(part),
            }
        )
    return pd.DataFrame(rows)


@_documented
def readings_table(design: str = "identified") -> pd.DataFrame:
    """The committed design of each reading side by side: one row per allowed change,
    its initial value and the value in each reading (the initial value where unchanged).

    Parameters
    ----------
    %(design)s
    """
    d0 = load_design()
    rows = []
    for change in allowed_changes(d0):
        name = change.variables[0]
        row = {"change": change.label, "unit": variable_table().loc[name, "unit"], "initial": d0[name]}
        for reading in READINGS:
            changes = identified_changes(reading, design)
            row[reading] = _new_value(load_design(reading), change, float(changes.get(change.label, 0.0)))
        rows.append(row)
    return pd.DataFrame(rows)


@_documented
def not_applied_table(
    reading: str = "literal", kind: str = "change", screening: pd.DataFrame | None = None
) -> pd.DataFrame:
    """The recommendations of sections 4.1-4.3 (:func:`recommended_changes`) beside the
    identified design: recommended value, identified value, and the evidence (cost increase
    when the recommendation is forced, and the verdict of :func:`screening_table`).

    Parameters
    ----------
    %(reading)s
    %(kind)s
    screening : pandas.DataFrame, optional
        :func:`screening_table` if already computed.
    """
    p = problem(reading, kind)
    recommended = recommended_changes(p.design)
    identified = identified_changes(reading)
    screening = screening if screening is not None else screening_table(reading, kind)
    forced = screening[screening["kind"] == "forced"].set_index("subject")
    rows = []
    for label, value in recommended.items():
        change = _change(p, label)
        got = float(identified.get(label, 0.0))
        rows.append(
            {
                "change": label,
                "unit": change.unit,
                "recommended": value,
                "identified": got,
                "applied": "applied"
                if abs(got - value) < 1e-9
                else "not applied"
                if abs(got) < 1e-9
                else "opposite direction"
                if got * value < 0
                else "less"
                if abs(got) < abs(value)
                else "more",
                "cost_increase": float(forced.loc[label, "cost_increase"]),
                "verdict": forced.loc[label, "verdict"],
            }
        )
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------------------
# Display-ready tables (headers in words with units, values as the book prints them) and
# the values the book glues
# --------------------------------------------------------------------------------------

_RECOMMENDATION_SOURCE = {
    "TOx": "4.1.3, 4.3",
    "TOy": "4.1.3, 4.3",
    "TAy": "4.1.3, 4.3",
    "CoM1": "4.1.6, 4.3",
    "CoM3": "4.1.6, 4.3",
    "CoM4": "4.1.6, 4.3",
    "M3": "4.1.2 (36/6 kg split)",
    "M4": "4.1.2 (36/6 kg split)",
}


def _signed(value: float, spec: str) -> str:
    text = format(value, spec)
    if float(text) == 0:
        text = text.lstrip("+-")
    return text.replace("-", "−")


#: The unit the book prints a changed variable in, by the unit of its change.
_PRINTED_UNIT = {"%": "N m/rad", "kg": "kg", "1": "% of the link length"}


def _printed(change: idn.Change, value: float) -> str:
    """A value of the variable ``change`` moves as the book prints it, in :data:`_PRINTED_UNIT`."""
    if change.unit == "%":
        return f"{value:,.0f}"
    if change.unit == "kg":
        return f"{value:g}"
    return f"{100 * value:.1f}"


def _value_text(problem_: idn.Problem, label: str, value: float) -> str:
    """A change's new value as the book prints it (stiffness in N m/rad with its change)."""
    change = _change(problem_, label)
    text = _printed(change, _new_value(problem_.design, change, value))
    if change.unit == "%":
        return f"{text} ({_signed(value, '+.0f')} %)" if abs(value) > 1e-9 else f"{text} (unchanged)"
    return text


def display_reproduction(reading: str = "literal", design: str = "identified") -> pd.DataFrame:
    """:func:`reproduction_table` as the book shows it."""
    t = reproduction_table(reading, design)
    return pd.DataFrame(
        {
            "Configuration": t["configuration"].astype(int).astype(str),
            "Axes 1 and 2 (°)": t["axis1_2_deg"].map(lambda v: f"{v:.0f}"),
            "Axis 3 (°)": t["axis3_deg"].map(lambda v: _signed(v, "+.0f")),
            "f₁, Table 4.14 (Hz)": t["thesis_hz"].map(lambda v: f"{v:.2f}"),
            "f₁, model (Hz)": t["model_hz"].map(lambda v: f"{v:.2f}"),
            "Difference (Hz)": t["difference_hz"].map(lambda v: _signed(v, "+.3f")),
            "Difference of the rise (Hz)": t["rise_difference_hz"].map(lambda v: _signed(v, "+.3f")),
            "ζ₁, Table 4.14 (%)": t["thesis_pct"].map(lambda v: f"{v:.1f}"),
            "ζ₁, model (%)": t["model_pct"].map(lambda v: f"{v:.2f}"),
            "Difference (pp)": t["difference_pp"].map(lambda v: _signed(v, "+.2f")),
            "Difference of the rise (pp)": t["rise_difference_pp"].map(lambda v: _signed(v, "+.2f")),
            "Settling time, eq. 1.4.1 on Table 4.14 (s)": t["thesis_settling_s"].map(lambda v: f"{v:.2f}"),
            "Settling time, model (s)": t["model_settling_s"].map(lambda v: f"{v:.2f}"),
        }
    )


def display_changes(reading: str = "literal") -> pd.DataFrame:
    """The allowed changes (:func:`allowed_changes`) as the book shows them."""
    t = change_table(load_design(reading))
    changes = problem(reading).changes
    return pd.DataFrame(
        {
            "Change": t["change"],
            "Unit": [_PRINTED_UNIT[c.unit] for c in changes],
            "Initial": [_printed(c, v) for c, v in zip(changes, t["initial"])],
            "Lowest": [_printed(c, v) for c, v in zip(changes, t["lowest"])],
            "Highest": [_printed(c, v) for c, v in zip(changes, t["highest"])],
            "Round step": t["step"],
            "Why (section)": t["source"],
        }
    )


def display_path(reading: str = "literal") -> pd.DataFrame:
    """:func:`path_table` as the book shows it."""
    t = path_table(reading)
    return pd.DataFrame(
        {
            "Design": t["design"],
            "Changes": t["changes"],
            "Misfit (sum of squares)": t["cost"].map(lambda v: f"{v:.1f}"),
            "Largest residual (digits)": t["max_digits"].map(lambda v: f"{v:.1f}"),
            "Change of the mean settling time (%)": t["change_pct"].map(lambda v: _signed(v, "+.1f")),
            "Chosen": t["identified"].replace({"": "–"}),
        }
    )


def _significant(value: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits, written out (the book writes no E-notation:
    3.8e+03 reads 3800, 1.08e-05 reads 0.0000108)."""
    text = f"{value:.{digits}g}"
    if "e" not in text:
        return text
    rounded = float(text)
    return f"{rounded:.0f}" if abs(rounded) >= 1 else f"{rounded:.{digits - 1 - math.floor(math.log10(abs(rounded)))}f}"


def display_identifiability(reading: str = "literal") -> pd.DataFrame:
    """:func:`identifiability_table` as the book shows it."""
    t = identifiability_table(reading)
    return pd.DataFrame(
        {
            "Direction": t["direction"],
            "Singular value (digits per round step)": t["singular_value"].map(lambda v: _significant(v, 3)),
            "Standard deviation from rounding (round steps)": t["uncertainty_steps"].map(lambda v: _significant(v, 2)),
            "Leading changes (weights)": t["leading"].str.replace("-", "−"),
            "Table 4.14": t["determined"],
        }
    )


def display_screening(reading: str = "literal", screening: pd.DataFrame | None = None) -> pd.DataFrame:
    """The forced and dropped rows of :func:`screening_table` as the book shows them."""
    t = screening if screening is not None else screening_table(reading)
    t = t[t["kind"] != "alone"]
    p = problem(reading)

    def held(row):
        if row["kind"] == "forced":
            return f"{row['subject']} at {_value_text(p, row['subject'], row['value'])}, the others refitted"
        return f"{row['subject']} unchanged, the others refitted"

    return pd.DataFrame(
        {
            "Held": [held(r) for _, r in t.iterrows()],
            "Misfit (sum of squares)": t["cost"].map(lambda v: f"{v:.1f}"),
            "Increase over least squares": t["cost_increase"].map(lambda v: _signed(v, "+.1f")),
            "Verdict (95 % region)": t["verdict"],
        }
    )


def display_profiles(reading: str = "literal") -> pd.DataFrame:
    """:func:`profile_ranges` as the book shows it."""
    t = profile_ranges(reading)
    return pd.DataFrame(
        {
            "Change": t["change"],
            "Lowest value inside the 95 % region": t["lowest"],
            "Highest value inside": t["highest"],
            "Round values inside": [f"{a} of {b}" for a, b in zip(t["inside"], t["values"])],
        }
    )


def display_readings(design: str = "identified") -> pd.DataFrame:
    """:func:`readings_table` as the book shows it (unchanged values as a dash)."""
    t = readings_table(design)
    p = problem("literal")
    rows = []
    for _, row in t.iterrows():
        change = _change(p, row["change"])
        rows.append(
            {
                "Variable": row["change"],
                "Unit": _PRINTED_UNIT[change.unit],
                "Initial (Table 2.2)": _printed(change, row["initial"]),
                **{
                    f"{r.capitalize()} reading": _printed(change, row[r])
                    if abs(row[r] - row["initial"]) > 1e-12
                    else "–"
                    for r in READINGS
                },
            }
        )
    return pd.DataFrame(rows)


def display_not_applied(reading: str = "literal", screening: pd.DataFrame | None = None) -> pd.DataFrame:
    """:func:`not_applied_table` as the book shows it."""
    t = not_applied_table(reading, screening=screening)
    p = problem(reading)
    return pd.DataFrame(
        {
            "Recommendation": t["change"],
            "Section": t["change"].map(_RECOMMENDATION_SOURCE),
            "Recommended": [_value_text(p, c, v) for c, v in zip(t["change"], t["recommended"])],
            "Identified": [_value_text(p, c, v) for c, v in zip(t["change"], t["identified"])],
            "Applied": t["applied"],
            "Misfit increase when forced": t["cost_increase"].map(lambda v: _signed(v, "+.1f")),
            "Verdict (95 % region)": t["verdict"],
        }
    )


def _join(words) -> str:
    words = list(words)
    if not words:
        return "none"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def glue_values(reading: str = "literal", screening: pd.DataFrame | None = None) -> dict:
    """Every value section 4.4 of the book glues for the identification (names
    ``table_4_14_*``, see the glue declarations of chapter 4), for the book's reading; the
    other reading's identified design is summarised beside it."""
    reading = _check_reading(reading)
    other = [r for r in READINGS if r != reading][0]
    s, so = summary(reading), summary(other)
    p = problem(reading)
    vector = _change_vector(p, reading, "identified")
    screening = screening if screening is not None else screening_table(reading)
    forced = screening[screening["kind"] == "forced"].set_index("subject")
    singular = identifiability_table(reading)
    lsq, cost_lsq, _, _, determined, limit = _committed_fit(reading, "change")
    recommended = recommended_changes(p.design)
    everything = np.array([recommended.get(label, 0.0) for label in p.labels])
    ranges = profile_ranges(reading).set_index("change")
    applied = not_applied_table(reading, screening=screening)
    out = {
        f"table_4_14_identified_{k}": v
        for k, v in s.items()
        if k
        in (
            "max_frequency_difference_hz",
            "max_damping_difference_pp",
            "max_frequency_rise_difference_hz",
            "max_damping_rise_difference_pp",
            "max_residual_digits",
            "rms_residual_digits",
            "mean_settling_s",
            "change_pct",
        )
    }
    out.update(
        {
            "table_4_14_identified_cost": s["cost"],
            "table_4_14_identified_n_changes": s["changes"],
            "table_4_14_identified_changes": _describe(p, vector),
            "table_4_14_model_initial_mean_settling_s": s["model_initial_mean_settling_s"],
            "table_4_14_thesis_change_low_pct": s["thesis_change_low_pct"],
            "table_4_14_thesis_change_high_pct": s["thesis_change_high_pct"],
            "table_4_14_lsq_cost": cost_lsq,
            "table_4_14_confidence_limit": limit,
            "table_4_14_determined_directions": determined,
            "table_4_14_largest_undetermined_singular": float(singular["singular_value"].iloc[determined]),
            "table_4_14_smallest_determined_singular": float(singular["singular_value"].iloc[determined - 1]),
            "table_4_14_d1_leading": singular["leading"].iloc[0].replace("-", "−"),
            "table_4_14_frozen_changes": _join(l for l, v in zip(p.labels, frozen_changes(p, lsq)) if v),
            "table_4_14_reconstruction_cost": float(p.cost(everything)[0]),
            "table_4_14_forced_tox_increase": float(forced.loc["TOx", "cost_increase"]),
            "table_4_14_forced_tay_increase": float(forced.loc["TAy", "cost_increase"]),
            "table_4_14_ruled_out": _join(
                f"{c} at {_value_text(p, c, recommended[c])}"
                for c in applied.loc[applied["verdict"] == "ruled out", "change"]
            ),
            "table_4_14_not_applied": _join(applied.loc[applied["applied"] == "not applied", "change"]),
            "table_4_14_without_arm_changes": _describe(p, _change_vector(p, reading, "without_arm")),
            "table_4_14_without_arm_cost": float(p.cost(_change_vector(p, reading, "without_arm"))[0]),
            "table_4_14_other_reading": other,
            "table_4_14_other_identified_changes": _describe(
                problem(other), _change_vector(problem(other), other, "identified")
            ),
            "table_4_14_other_change_pct": so["change_pct"],
            "table_4_14_other_max_residual_digits": so["max_residual_digits"],
        }
    )
    combinations = recommendation_combinations(reading)
    beyond = beyond_practical_ranges(reading)
    out.update(
        {
            "table_4_14_recommendation_combinations": int(len(combinations)),
            "table_4_14_recommendation_combinations_inside": int(combinations["inside"].sum()),
            "table_4_14_closest_recommendations": combinations["changes"].iloc[0],
            "table_4_14_closest_recommendations_cost": float(combinations["cost"].iloc[0]),
            "table_4_14_stiffness_ceiling_pct": stiffness_ceiling_pct("TOy", p.design),
            "table_4_14_identified_beyond_ceiling": _join(
                _one_change(p, label, value) for label, value in beyond.items()
            ),
        }
    )
    for change in ("TOx", "TOy", "TAy", "CoM3", "M3"):
        row = ranges.loc[change]
        out[f"table_4_14_{change.lower()}_inside"] = (
            f"{row['lowest']} to {row['highest']}" if row["lowest"] != row["highest"] else row["lowest"]
        )
    for change, value in zip(p.changes, vector):
        new = _new_value(p.design, change, value)
        key = f"table_4_14_identified_{change.label.lower()}"
        if change.unit == "%":
            out[f"{key}_change_pct"] = float(value)
        elif change.unit == "kg":
            out[f"{key}_kg"] = float(new)
        else:
            out[f"{key}_pct"] = float(100 * new)
    return out


def frozen_changes(problem_: idn.Problem, anchor) -> list[bool]:
    """Which allowed changes the discrete search anchored at ``anchor`` holds at zero: no
    round value moves the twelve numbers by :data:`FREEZE_BELOW` printed digit (norm,
    linearised at ``anchor``)."""
    jac = problem_.jacobian(anchor)
    return [
        float(np.max(np.abs(np.array(c.grid))) * np.linalg.norm(jac[:, j])) < FREEZE_BELOW
        for j, c in enumerate(problem_.changes)
    ]
