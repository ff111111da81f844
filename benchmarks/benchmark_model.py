"""Speed of the stand model: prints a table of measured times against the goals.

Run: .venv/bin/python benchmarks/benchmark_model.py
(One BLAS thread: on a 2-core machine threads only add noise to sub-millisecond timings.)
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys  # noqa: E402
import argparse  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

# Run as a script (python benchmarks/benchmark_model.py): the repository root is not on the path.
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.timing import median_time, subprocess_time  # noqa: E402


def _typical_use(result):
    """What a caller reads from a result: the first mode, the settling time, S, the summary
    (the tables stay unread: they are computed on first use)."""
    return (
        result.first_frequency_hz,
        result.first_damping_ratio,
        result.settling_time_s,
        result.objective_s_mm,
        result.summary(),
    )


def main():
    from microscope_support import evaluate, load_design
    from microscope_support.dynamics.analysis import state_matrix

    design = load_design()
    result = evaluate(design, 4)
    a = state_matrix(result.matrices.mass, result.matrices.damping, result.matrices.stiffness)
    grid_1khz = result.time_grid(1e-3)

    # The goal of issue 16: evaluate() with the validity check within 2.5 x a bare 24x24
    # numpy.linalg.eig (eigenvalues and vectors), both timed in this run, interleaved so that
    # the machine's load affects both alike.
    eig_s, evaluate_s = [], []
    for _ in range(5):
        eig_s.append(median_time(lambda: np.linalg.eig(a)))
        evaluate_s.append(median_time(lambda: evaluate(design, 4)))
    eig_time, evaluate_time = float(np.median(eig_s)), float(np.median(evaluate_s))
    rows = [
        ("bare 24x24 eigenvalues only (numpy.linalg.eigvals)", median_time(lambda: np.linalg.eigvals(a)), None),
        ("bare 24x24 eigenproblem (numpy.linalg.eig)", eig_time, None),
        ("evaluate(): matrices + validity check + modes + static + settling time", evaluate_time, 0.3e-3),
        ("evaluate() / numpy.linalg.eig [ratio, goal <= 2.5]", evaluate_time / eig_time, 2.5),
        (
            "objective S (response on the 0.02 s grid)",
            median_time(lambda: evaluate(design, 4).objective_s_mm, repeat=50),
            None,
        ),
        (
            "typical use: evaluate() + f1, zeta1, settling time, S, summary()",
            median_time(lambda: _typical_use(evaluate(design, 4)), repeat=50),
            None,
        ),
        ("20 s response at 1 kHz output", median_time(lambda: result.response(grid_1khz), repeat=30), 5e-3),
    ]
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, MICROSCOPE_SUPPORT_CACHE=cache)
        code = "from microscope_support import evaluate, load_design; evaluate(load_design(), 4)"
        rows.append(("cold start: import + derive + lambdify + first evaluate", subprocess_time(code, env), 5.0))
        rows.append(("warm start: import with the cache + first evaluate", subprocess_time(code, env), 2.0))
        rows.append(("bare python start (for reference)", subprocess_time("pass", env), None))

    print(f"load average: {os.getloadavg()[0]:.2f} (2 cores); one BLAS thread")
    print(f"{'what':72s} {'measured':>12s} {'goal':>10s}  ok")
    for name, value, goal in rows:
        if "[ratio" in name:
            measured, goal_text = f"{value:.2f} x", f"{goal:.1f} x"
        else:
            unit = (1e3, "ms") if value < 1 else (1, "s")
            measured = f"{value * unit[0]:.3f} {unit[1]}"
            goal_text = "" if goal is None else (f"{goal * 1e3:.1f} ms" if goal < 1 else f"{goal:.1f} s")
        ok = "" if goal is None else ("yes" if value <= goal else "NO")
        print(f"{name:72s} {measured:>12s} {goal_text:>10s}  {ok}")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # --help; no options
    main()
