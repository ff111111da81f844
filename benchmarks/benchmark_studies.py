"""Timings of the chapter 4 engine: one-at-a-time study, optimisation, Sobol, joblib speed-up.

Usage::

    .venv/bin/python benchmarks/benchmark_studies.py [--sobol-samples 2048] [--repeat 3]

Prints one table (task, designs, model evaluations = designs x configurations, seconds,
target) and then the Sobol ranking with its confidence intervals and the optimum. Threads
of BLAS/OpenMP are pinned to one per process (set before numpy is imported): on two cores,
oversubscribed threads distort the timings, especially with two joblib workers.
Timings are wall-clock seconds, the best of ``--repeat`` runs where a task is repeated.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"

import argparse  # noqa: E402

import pandas as pd  # noqa: E402

import sys  # noqa: E402
from pathlib import Path  # noqa: E402

# Run as a script (python benchmarks/benchmark_studies.py): the repository root is not on the path.
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.timing import best_of  # noqa: E402
from microscope_support import load_design  # noqa: E402
from microscope_support.dynamics import engine  # noqa: E402
from microscope_support.model.matrices import configuration_numbers  # noqa: E402
from microscope_support.studies import optimisation, sensitivity  # noqa: E402
from microscope_support.studies import sweeps as studies  # noqa: E402
from microscope_support.thesis import ch4  # noqa: E402

SIX = configuration_numbers()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sobol-samples", type=int, default=2048, help="base sample N of the Sobol run (power of 2)")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions of the short tasks (best is reported)")
    args = parser.parse_args()
    rows = []

    def record(task, designs, configurations, seconds, target):
        rows.append(
            {
                "task": task,
                "designs": designs,
                "evaluations": designs * configurations,
                "seconds": seconds,
                "target_s": target,
                "ok": "" if target is None else ("yes" if seconds <= target else "NO"),
            }
        )
        print(f"  {task}: {seconds:.2f} s", flush=True)

    studies.one_at_a_time(["TAy"], 2, configurations=SIX)  # warm-up: generated model, caches
    n_oat = len(studies.study_variables()) * 5

    t, _ = best_of(args.repeat, lambda: studies.one_at_a_time(configurations=SIX, objective=False))
    record("one-at-a-time 44 x 5 x 6, modal measures only (no S)", n_oat, 6, t, 2.0)
    t, _ = best_of(args.repeat, lambda: studies.one_at_a_time(configurations=SIX, objective=True))
    record("one-at-a-time 44 x 5 x 6, with S (eq. 2.1.2)", n_oat, 6, t, 2.0)
    labels, table = studies.one_at_a_time_table(levels=5)
    names, values = tuple(table.columns), table.to_numpy()
    t, _ = best_of(1, lambda: engine.evaluate_rows(names, values, SIX, objective=True, vectorised=False))
    record("  same, design by design through evaluate() (reference path)", n_oat, 6, t, None)
    t, _ = best_of(1, lambda: studies.one_at_a_time(configurations=SIX, objective=True, n_jobs=2))
    record("one-at-a-time with S, 2 joblib workers (first call: spawns workers)", n_oat, 6, t, None)
    t, _ = best_of(args.repeat, lambda: studies.one_at_a_time(configurations=SIX, objective=True, n_jobs=2))
    record("one-at-a-time with S, 2 joblib workers (warm)", n_oat, 6, t, None)

    # joblib speed-up on a sweep large enough to amortise the workers: a Sobol sample.
    problem = sensitivity.model_problem()
    x = sensitivity.sobol_sample(problem, 256, seed=1)
    sweep = sensitivity.sample_parameter_table(problem, x, load_design())
    serial, _ = best_of(1, lambda: engine.evaluate_parameter_table(sweep, SIX, objective=(4,), chunk_size=256))
    record("sweep of 11776 designs (6 configurations, S in 4), 1 process", len(sweep), 6, serial, None)
    parallel, _ = best_of(
        1, lambda: engine.evaluate_parameter_table(sweep, SIX, objective=(4,), chunk_size=256, n_jobs=2)
    )
    record("same sweep, 2 joblib workers", len(sweep), 6, parallel, None)
    speed_up = serial / parallel

    t, opt = best_of(1, lambda: optimisation.minimise_settling_time(n_starts=6))
    record("optimisation: multi-start SLSQP, 6 starts, 15 variables", opt.n_evaluations, 6, t, 120.0)
    t, de = best_of(1, lambda: optimisation.minimise_settling_time(method="differential_evolution"))
    record("optimisation: differential evolution (check)", de.n_evaluations, 6, t, 120.0)

    n = args.sobol_samples
    t, sobol = best_of(1, lambda: sensitivity.model_sensitivity(n, seed=1, objective_configuration=4, n_jobs=2))
    record(
        f"Sobol N = {n}: mean settling time (6 configurations) and S (configuration 4), 2 workers",
        sobol["n_designs"],
        6,
        t,
        120.0,
    )

    pd.set_option("display.width", 200)
    pd.set_option("display.max_columns", 20)
    print(
        f"\nTimings (wall clock, OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=1; best of {args.repeat} for the repeated tasks)"
    )
    frame = pd.DataFrame(rows)
    frame["seconds"] = frame["seconds"].round(3)
    print(frame.to_string(index=False))
    print(f"\njoblib speed-up on 2 cores (11776-design sweep): {speed_up:.2f}x")

    print(
        f"\nOptimum (SLSQP): mean settling time {opt.initial_mean_settling_time_s:.3f} s -> "
        f"{opt.mean_settling_time_s:.3f} s ({opt.change_pct:+.1f} %); differential evolution "
        f"{de.mean_settling_time_s:.3f} s; goal of -20 % reached: {ch4.goal_reached(opt.change_pct)}"
    )
    print("active bounds:", ", ".join(opt.active_bounds()))
    print("active constraints:", ", ".join(opt.active_constraints()) or "none")

    for key in ("mean_settling_time_s", "objective_s_mm"):
        ranked = sobol[key]
        print(
            f"\nSobol indices of {key} (N = {n}, {sobol['n_designs']} designs; 95 % intervals); "
            f"neighbouring pairs of the top ten separated by the intervals: "
            f"{sensitivity.ranks_resolved(ranked)} of 10"
        )
        print(
            ranked.head(12)[["group", "S1", "S1_conf", "ST", "ST_conf", "interaction", "separated_from_next"]]
            .round(4)
            .to_string()
        )


if __name__ == "__main__":
    main()
