"""Global sensitivity of the stand: Sobol indices over the 44 variables of Table 4.2.

Chapter 4 varies one variable at a time and explicitly leaves "the coupling effects of all
parameters" uninvestigated (section 4, after Table 4.2). Variance-based (Sobol)
sensitivity analysis measures, over the whole chapter 4 study box at once,

- the first-order index S_1 of a variable: the share of the output's variance explained
  by that variable alone, and
- the total index S_T: the share including every interaction it takes part in,

so S_T - S_1 is what a one-at-a-time study cannot see. Sampling: Saltelli's scheme on a
scrambled Sobol sequence (``SALib.sample.sobol``, seeded), ``n_samples x (D + 2)`` model
runs for D variables without second-order indices; confidence intervals by bootstrap
(``SALib.analyze.sobol``, seeded).

Tied variables of Table 4.2 (TOz with TOx, ...) move together: they are one input.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd

from microscope_support.design import Design, load_design
from microscope_support.dynamics.engine import MEASURES, evaluate_parameter_table
from microscope_support.model.matrices import check_configurations
from microscope_support.studies.sweeps import oat_ranking, study_range, study_variables, with_ties

__all__ = [
    "CONFIDENCE_LEVEL",
    "sobol_problem",
    "sobol_sample",
    "sobol_analyse",
    "sobol_indices",
    "RANGES",
    "model_problem",
    "sample_parameter_table",
    "model_outputs",
    "model_sensitivity",
    "rank_indices",
    "ranks_resolved",
    "compare_with_one_at_a_time",
]

#: Confidence level of the bootstrap intervals.
CONFIDENCE_LEVEL = 0.95


def _check_samples(n_samples) -> int:
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 8:
        raise ValueError(f"n_samples = {n_samples!r} must be an integer >= 8 (a power of 2 for Sobol balance)")
    if n_samples & (n_samples - 1):
        raise ValueError(
            f"n_samples = {n_samples} must be a power of 2 (Sobol sequence balance), e.g. "
            f"{2 ** int(math.log2(n_samples))} or {2 ** math.ceil(math.log2(n_samples))}"
        )
    return int(n_samples)


def sobol_problem(names: Sequence[str], bounds: Sequence[tuple[float, float]]) -> dict:
    """A SALib problem definition.

    Parameters
    ----------
    names : sequence of str
        Input names.
    bounds : sequence of (float, float)
        (low, high) of each input, low < high.
    """
    names = list(names)
    bounds_list = [[float(lo), float(hi)] for lo, hi in bounds]
    if len(names) != len(bounds_list) or not names:
        raise ValueError(f"names ({len(names)}) and bounds ({len(bounds_list)}) must be non-empty and of equal length")
    for name, (lo, hi) in zip(names, bounds_list):
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            raise ValueError(f"bounds of {name!r} = ({lo}, {hi}) must be finite with low < high")
    return {"num_vars": len(names), "names": names, "bounds": bounds_list}


def sobol_sample(problem: dict, n_samples: int, seed: int) -> np.ndarray:
    """Saltelli sample of ``n_samples x (D + 2)`` points (first- and total-order indices).

    Parameters
    ----------
    problem : dict
        A SALib problem (:func:`sobol_problem`).
    n_samples : int
        Base sample N, a power of 2.
    seed : int
        Seed of the scrambled Sobol sequence.
    """
    from SALib.sample import sobol as sobol_sampler

    return sobol_sampler.sample(problem, _check_samples(n_samples), calc_second_order=False, scramble=True, seed=seed)


def sobol_analyse(problem: dict, outputs: np.ndarray, seed: int, num_resamples: int = 200) -> pd.DataFrame:
    """First-order and total Sobol indices with bootstrap confidence intervals.

    Parameters
    ----------
    problem : dict
        The SALib problem the sample was drawn for.
    outputs : (N (D + 2),) array
        The model output at each sample point.
    seed : int
        Seed of the bootstrap.
    num_resamples : int
        Bootstrap resamples of the confidence intervals.

    Returns
    -------
    pandas.DataFrame
        Indexed by name: ``S1, S1_conf, ST, ST_conf`` (half-widths of the
        :data:`CONFIDENCE_LEVEL` intervals) and ``interaction`` = ST - S1.
    """
    from SALib.analyze import sobol as sobol_analyser

    y = np.asarray(outputs, dtype=float)
    if not np.all(np.isfinite(y)):
        raise ValueError(f"{int(np.sum(~np.isfinite(y)))} model outputs are not finite")
    result = sobol_analyser.analyze(
        problem,
        y,
        calc_second_order=False,
        num_resamples=num_resamples,
        conf_level=CONFIDENCE_LEVEL,
        print_to_console=False,
        seed=seed,
    )
    frame = pd.DataFrame(
        {"S1": result["S1"], "S1_conf": result["S1_conf"], "ST": result["ST"], "ST_conf": result["ST_conf"]},
        index=problem["names"],
    )
    frame.index.name = "variable"
    frame["interaction"] = frame["ST"] - frame["S1"]
    return frame


def sobol_indices(
    function: Callable[[np.ndarray], np.ndarray],
    names: Sequence[str],
    bounds: Sequence[tuple[float, float]],
    n_samples: int = 1024,
    seed: int = 1,
    num_resamples: int = 200,
) -> dict[str, pd.DataFrame]:
    """Sobol indices of any vectorised function of independent uniform inputs.

    Parameters
    ----------
    function : callable
        ``function(X)`` with X of shape (n, D) returns (n,) or (n, k) outputs.
    names, bounds : the inputs and their uniform ranges.
    n_samples : int
        Base sample size N (power of 2); N (D + 2) evaluations.
    seed : int
        Seed of the sample and of the bootstrap.
    num_resamples : int
        Bootstrap resamples of the confidence intervals.

    Returns
    -------
    dict
        Output name (``"y"`` or ``"y0"``, ``"y1"``, ...) -> table of :func:`sobol_analyse`.
    """
    problem = sobol_problem(names, bounds)
    x = sobol_sample(problem, n_samples, seed)
    y = np.asarray(function(x), dtype=float)
    if y.ndim == 1:
        return {"y": sobol_analyse(problem, y, seed, num_resamples)}
    return {f"y{k}": sobol_analyse(problem, y[:, k], seed, num_resamples) for k in range(y.shape[1])}


#: The boxes a Sobol analysis can run over (:func:`model_problem`).
RANGES = ("study", "practical")


def model_problem(design: Design | None = None, ranges: str = "study") -> dict:
    """The SALib problem of the stand.

    Parameters
    ----------
    design : Design, optional
        Centre of the relative ranges (default Table 2.2).
    ranges : {"study", "practical"}
        ``"study"``: the 44 variables of Table 4.2 over their chapter 4 study ranges (the
        centres of mass over 10-90 % of their links, the others over +-20 %). ``"practical"``:
        only the variables section 4.3 lets change, over its practical ranges (the
        optimisation's box, :func:`~microscope_support.studies.optimisation.practical_bounds`;
        the lengths it fixes and the microscope mass are left out), so the ranking is the one
        a designer can act on.
    """
    design = design or load_design()
    if ranges == "study":
        names = list(study_variables().index)
        return sobol_problem(names, [study_range(n, design) for n in names])
    if ranges == "practical":
        from microscope_support.studies.optimisation import practical_bounds

        box = practical_bounds(design)
        return sobol_problem(list(box.index), list(zip(box["lower"], box["upper"])))
    raise ValueError(f"ranges = {ranges!r} must be one of {RANGES}")


def sample_parameter_table(problem: dict, x: np.ndarray, design: Design) -> pd.DataFrame:
    """The parameter table of a sample: the design with the problem's variables set to the
    columns of ``x`` (one row per sample point; tied variables of Table 4.2 follow).

    Parameters
    ----------
    problem : dict
        The SALib problem (:func:`model_problem`).
    x : (n, D) array
        The sample, one column per variable of the problem (SI units).
    design : Design
        The design the other variables come from.
    """
    base = design.as_series()
    table = pd.DataFrame(np.tile(base.to_numpy(dtype=float), (x.shape[0], 1)), columns=base.index)
    for j, name in enumerate(problem["names"]):
        for target in with_ties({name: 0.0}):
            table[target] = x[:, j]
    return table


def model_outputs(
    x: np.ndarray,
    problem: dict,
    design: Design,
    configurations,
    objective_configuration: int | None,
    n_jobs: int = 1,
    progress="auto",
    client=None,
) -> pd.DataFrame:
    """Mean settling time over the configurations and S in one configuration for each
    row of a sample (columns ``mean_settling_time_s`` and ``objective_s_mm``).

    Parameters
    ----------
    x : (n, D) array
        The sample (SI units).
    problem : dict
        The SALib problem (:func:`model_problem`).
    design : Design
        The design the other variables come from.
    configurations : sequence of int
        Configurations the settling time is averaged over.
    objective_configuration : int or None
        Configuration of S (None: no S).
    n_jobs : int
        joblib worker processes.
    progress : bool or "auto"
        Show a progress bar ("auto": only on a terminal).
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    """
    table = sample_parameter_table(problem, x, design)
    objective = () if objective_configuration is None else (objective_configuration,)
    long = evaluate_parameter_table(
        table,
        configurations,
        reading=design.reading,
        objective=objective,
        n_jobs=n_jobs,
        chunk_size=256,
        progress=progress,
        client=client,
    )
    out = pd.DataFrame({"mean_settling_time_s": long.groupby("design", sort=True)["settling_time_s"].mean()})
    if objective_configuration is not None:
        s = long[long["configuration"] == objective_configuration].set_index("design")["objective_s_mm"]
        out["objective_s_mm"] = s
    return out.reset_index(drop=True)


def model_sensitivity(
    n_samples: int = 256,
    seed: int = 1,
    design: Design | None = None,
    *,
    configurations=None,
    objective_configuration: int | None = 4,
    n_jobs: int = 1,
    num_resamples: int = 200,
    progress="auto",
    client=None,
    ranges: str = "study",
) -> dict:
    """Sobol indices of the mean settling time (and of S in one configuration).

    Parameters
    ----------
    n_samples : int
        Base sample N (power of 2): N x 46 designs, each in every configuration.
    seed : int
        Seed of the Sobol scrambling and of the bootstrap.
    design : Design, optional
        Centre of the relative ranges (default Table 2.2).
    configurations : sequence of int, optional
        Configurations averaged (default all six, eq. 1.4.1 averaged as in section 4.4).
    objective_configuration : int or None
        Configuration in which S is also analysed (default 4, as chapter 4); None skips S.
    n_jobs : int
        joblib workers.
    client : dask.distributed.Client, optional
        Evaluate the Sobol sample on this Dask cluster (same results as serial, bit for bit).
    num_resamples : int
        Bootstrap resamples of the confidence intervals.
    progress : bool or "auto"
        Show a progress bar ("auto": only on a terminal).
    ranges : {"study", "practical"}
        The box the variables are sampled over (:func:`model_problem`).

    Returns
    -------
    dict
        ``"mean_settling_time_s"`` (and ``"objective_s_mm"``): index tables of
        :func:`sobol_analyse` with the group of each variable, sorted by S_T;
        ``"n_designs"``: designs evaluated; ``"outputs"``: the sampled outputs.
    """
    design = design or load_design()
    configurations = check_configurations(configurations)
    if objective_configuration is not None:
        objective_configuration = check_configurations(objective_configuration)[0]
        if objective_configuration not in configurations:
            raise ValueError(f"objective_configuration {objective_configuration} must be one of {configurations}")
    problem = model_problem(design, ranges)
    x = sobol_sample(problem, n_samples, seed)
    outputs = model_outputs(x, problem, design, configurations, objective_configuration, n_jobs, progress, client)
    groups = study_variables()["group"]
    out = {"n_designs": int(x.shape[0]), "outputs": outputs, "problem": problem}
    for column in outputs.columns:
        table = sobol_analyse(problem, outputs[column].to_numpy(), seed, num_resamples)
        table.insert(0, "group", groups.reindex(table.index).to_numpy())
        out[column] = rank_indices(table)
    return out


def rank_indices(table: pd.DataFrame) -> pd.DataFrame:
    """Sort by S_T and say whether each variable's S_T interval lies wholly above the next one's.

    Adds ``rank`` (1 = largest S_T) and ``separated_from_next`` (ST - ST_conf > next ST +
    next ST_conf: the confidence intervals put the two in this order).

    Parameters
    ----------
    table : pandas.DataFrame
        Indices with ``ST`` and ``ST_conf`` columns (:func:`sobol_analyse`).
    """
    table = table.sort_values("ST", ascending=False).copy()
    table["rank"] = np.arange(1, len(table) + 1)
    low = (table["ST"] - table["ST_conf"]).to_numpy()
    high_next = np.append((table["ST"] + table["ST_conf"]).to_numpy()[1:], -np.inf)
    table["separated_from_next"] = low > high_next
    return table


def ranks_resolved(table: pd.DataFrame, top: int = 10) -> int:
    """How many of the ``top`` consecutive pairs of a ranked table the intervals separate.

    Parameters
    ----------
    table : pandas.DataFrame
        A table of :func:`rank_indices`.
    top : int
        Pairs counted from the top.
    """
    return int(table["separated_from_next"].iloc[:top].sum())


def compare_with_one_at_a_time(
    indices: pd.DataFrame, study: pd.DataFrame, measure: str, configuration: int | str
) -> pd.DataFrame:
    """The Sobol ranking (by S_T) beside the one-at-a-time ranking (range of the measure).

    ``measure`` is a column of the one-at-a-time study (``objective_s_mm`` or
    ``settling_time_s``) in ``configuration`` (a number, or ``"mean"`` for the average
    over the study's configurations, matching the mean settling time).

    Parameters
    ----------
    indices : pandas.DataFrame
        Ranked Sobol indices (:func:`rank_indices`).
    study : pandas.DataFrame
        A one-at-a-time study (:func:`~microscope_support.studies.sweeps.one_at_a_time`).
    measure : str
        The study's measure column (e.g. ``"settling_time_s"``).
    configuration : int or "mean"
        The study's configuration compared.
    """
    if measure not in MEASURES:
        raise ValueError(f"measure = {measure!r} is not one of {MEASURES}")
    oat = oat_ranking(study, measure, configuration)[["range", "rank"]].rename(
        columns={"range": f"oat_range_{measure}", "rank": "oat_rank"}
    )
    table = indices[["group", "S1", "S1_conf", "ST", "ST_conf", "interaction", "rank"]].rename(
        columns={"rank": "sobol_rank"}
    )
    return table.join(oat, how="left")
