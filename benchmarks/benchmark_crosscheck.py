"""The model against Exudyn: the agreement table and the cost of each route, in one run.

Usage::

    .venv/bin/python -m benchmarks.benchmark_crosscheck [--random 25] [--repeat 20] [--richardson]
        [--write benchmarks/results/crosscheck_cost.csv]

Prints (1) the agreement table of ``crosscheck.compare.agreement_table`` for the thesis
design in all six configurations and ``--random`` seeded random designs (each in all six
configurations), both readings, with the 20 s release response integrated by Exudyn for
the literal and updated thesis design (configurations 4 and 1); with ``--richardson`` also
at half the step and the Richardson extrapolation of the two; (2) the cost per design and
configuration of Exudyn's route beside the package's (medians of ``--repeat`` runs).
One BLAS thread (set before numpy is imported): the timings are of one core. They are
wall-clock times and vary with the load of the machine: state the load with them.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import pandas as pd  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=25, help="random designs per reading")
    parser.add_argument("--repeat", type=int, default=20, help="repetitions of each timed step")
    parser.add_argument("--step", type=float, default=1e-3, help="Exudyn's time step [s]")
    parser.add_argument("--richardson", action="store_true", help="also integrate with half the step")
    parser.add_argument(
        "--write",
        metavar="CSV",
        help="also write the cost table (ms) to this CSV file, with the "
        "load average and the date, for a page that shows measured costs without timing itself",
    )
    args = parser.parse_args()
    warnings.simplefilter("ignore", DeprecationWarning)  # Exudyn's renamed settings

    from microscope_support.crosscheck import compare

    pd.set_option("display.width", 220)
    pd.set_option("display.max_colwidth", 70)
    print(f"load average before: {os.getloadavg()[0]:.2f} (2 cores)")
    start = time.perf_counter()
    study = compare.agreement_study(
        n_random=args.random,
        response_cases=(("literal", 4), ("updated", 1)),
        response_step_s=args.step,
        richardson=args.richardson,
    )
    seconds = time.perf_counter() - start
    table = compare.agreement_table(study)
    print(
        f"\nAgreement with Exudyn ({len(study.checks)} design-configuration cases, "
        f"{len(study.responses)} time integrations with a {args.step * 1e3:g} ms step; {seconds:.1f} s):"
    )
    shown = table[["quantity", "cases", "max_difference", "median_difference", "worst_case", "limited_by"]].copy()
    for column in ("max_difference", "median_difference"):
        shown[column] = shown[column].map(lambda v: f"{v:.2e}")
    print(shown.to_string(index=False))
    for r in study.responses:
        print(
            f"  response {r.reading}, configuration {r.configuration}: along the force max |Δx| = "
            f"{abs(r.along_force() - r.along_force('package')).max() * 1e9:.1f} nm on a peak of "
            f"{abs(r.along_force('package')).max() * 1e3:.4f} mm ({r.difference:.2e}); all components "
            f"{r.max_difference_m * 1e9:.1f} nm ({r.difference_all:.2e}); Exudyn's integration {r.seconds:.2f} s"
        )
    for (reading, c), value in study.richardson.items():
        print(
            f"  Richardson extrapolation ({args.step * 1e3:g} ms and {args.step * 5e2:g} ms), {reading}, "
            f"configuration {c}: {value:.2e} along the force"
        )
    if args.richardson:
        from microscope_support import load_design

        print(
            "  with the load scaled by 1e-3 (and the response back by 1e3: Exudyn's finite-rotation "
            "part then 1000x smaller):"
        )
        for reading, c in (("literal", 4), ("updated", 1)):
            coarse = compare.response_check(load_design(reading), c, step_s=args.step, force_scale=1e-3)
            fine = compare.response_check(load_design(reading), c, step_s=args.step / 2, force_scale=1e-3)
            print(
                f"    {reading}, configuration {c}: along the force {coarse.difference:.2e} "
                f"({args.step * 1e3:g} ms), {fine.difference:.2e} ({args.step * 5e2:g} ms), ratio "
                f"{coarse.difference / fine.difference:.2f}; Richardson {compare.richardson_difference(coarse, fine):.2e}; "
                f"all components {fine.difference_all:.2e}"
            )

    cost = compare.cost_table(repeat=args.repeat, response=True)
    if args.write:
        import datetime
        import platform

        out = cost.assign(
            load_average=round(os.getloadavg()[0], 2),
            cores=os.cpu_count(),
            machine=platform.processor() or platform.machine(),
            date=datetime.date.today().isoformat(),
            repeat=args.repeat,
        )
        out.to_csv(args.write, index=False, float_format="%.4g")
        print(f"cost table written to {args.write}")
    print(
        f"\nCost per design and configuration (ms, median of {args.repeat}; the response of {max(1, args.repeat // 10)}):"
    )
    cost = cost.copy()
    for column in ("exudyn_ms", "package_ms"):
        cost[column] = cost[column].map(lambda v: "–" if pd.isna(v) else f"{v:.3f}")
    cost["ratio"] = cost["ratio"].map(lambda v: "–" if pd.isna(v) else f"{v:.0f}x")
    print(cost.to_string(index=False))
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
