"""Speed of the stand with a tuned mass damper and of chapter 5: prints a table of timings.

Run: .venv/bin/python benchmarks/benchmark_damper.py [--no-chapter]
(One BLAS thread: on a 2-core machine threads only add noise to sub-millisecond timings.)

Rows: the first derivation of the extended mass matrix (sympy, into an empty cache), the
warm start (loading the cached source), evaluate_with_damper and its settling times,
one worst-case evaluation (18 cases), the robust optimisations of mu = 0.10, 0.05, 0.01,
and the whole chapter notebook at its default parameters (papermill; goal 60 s).
"""

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402


# Run as a script (python benchmarks/benchmark_damper.py): the repository root is not on the path.
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.timing import median_time, subprocess_time  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main(run_chapter=True):
    from microscope_support import load_design
    from microscope_support.damper import robust as rd
    from microscope_support.damper import stand_damper as dm
    from microscope_support.thesis import ch5

    design = load_design()
    practical = ch5.practical_damper()

    def run(**extra):
        return dm.evaluate_with_damper(
            design, 4, practical.mass_kg, practical.frequency_hz, practical.damping_ratio, **extra
        )

    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, MICROSCOPE_SUPPORT_CACHE=cache)
        code = (
            "from microscope_support.damper import stand_damper as dm; "
            "[dm.generated_damper_functions(n) for n in (1, 2, 3)]"
        )
        cold = subprocess_time(code, env)
        warm = subprocess_time(code, env)

    m1 = dm.stand_equivalent_sdof(design, 4)[0].mass_kg
    cases = rd.robust_cases(design, 0.1 * m1)
    rows = [
        ("derive + generate the three extended mass matrices (empty cache, incl. start-up)", cold),
        ("load them from the cache (incl. interpreter start-up)", warm),
        ("evaluate_with_damper (matrices, modes, static, first-mode t_s), median", median_time(run, 200)),
        ("  + envelope settling time, median", median_time(lambda: run().settling_time("envelope"), 100)),
        (
            "  + measured settling time (exact response, 2 ms grid), median",
            median_time(lambda: run().settling_time("measured"), 20),
        ),
        (
            "worst-case envelope settling time over 18 cases, median",
            median_time(lambda: rd.worst_case_settling_time(cases, 2.8, 0.29), 30),
        ),
    ]
    for mu in (0.10, 0.05, 0.01):
        start = time.perf_counter()
        r = rd.robust_damper(mu, design, m1_kg=m1)
        rows.append(
            (f"robust_damper mu = {mu:.2f} ({r.evaluations} worst-case evaluations)", time.perf_counter() - start)
        )
    tunings = [(2.8, 0.29), (2.6, 0.25)]
    grid = rd.case_grid()
    rows.append(
        (
            "evaluate_case_grid, 2 tunings x 18 cases (a chunk's work, incl. matrices), median",
            median_time(lambda: rd.evaluate_case_grid(design, 0.1 * m1, tunings, grid), 5, warmup=1),
        )
    )
    if run_chapter:
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "papermill",
                    str(REPO / "notebooks" / "ch5_tuned_mass_damper.ipynb"),
                    str(Path(out) / "ch5.ipynb"),
                    "-k",
                    "python3",
                    "--cwd",
                    str(REPO / "notebooks"),
                    "--no-progress-bar",
                ],
                check=True,
                capture_output=True,
            )
            rows.append(
                ("chapter 5 notebook at default parameters (papermill, goal <= 60 s)", time.perf_counter() - start)
            )

    width = max(len(name) for name, _ in rows)
    print(f"{'what':<{width}}  time")
    print("-" * (width + 12))
    for name, seconds in rows:
        text = f"{seconds * 1e3:8.2f} ms" if seconds < 1 else f"{seconds:8.2f} s"
        print(f"{name:<{width}}  {text}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-chapter", action="store_true", help="skip the chapter 5 notebook run")
    main(run_chapter=not parser.parse_args().no_chapter)
