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


def main():
    from microscope_support import evaluate, load_design
    from microscope_support.dynamics.analysis import state_matrix

    design = load_design()
    result = evaluate(design, 4)
    a = state_matrix(result.matrices.mass, result.matrices.damping, result.matrices.stiffness)
    grid_1khz = result.time_grid(1e-3)

    rows = [
        ("bare 24x24 eigenvalue problem (floor)", median_time(lambda: np.linalg.eigvals(a)), None),
        ("evaluate(): matrices + modes + static + settling time",
         median_time(lambda: evaluate(design, 4)), 0.3e-3),
        ("objective S (response on the 0.02 s grid)",
         median_time(lambda: evaluate(design, 4).objective_s_mm, repeat=50), None),
        ("20 s response at 1 kHz output", median_time(lambda: result.response(grid_1khz), repeat=30), 5e-3),
    ]
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, MICROSCOPE_SUPPORT_CACHE=cache)
        code = "from microscope_support import evaluate, load_design; evaluate(load_design(), 4)"
        rows.append(("cold start: import + derive + lambdify + first evaluate",
                     subprocess_time(code, env), 5.0))
        rows.append(("warm start: import with the cache + first evaluate", subprocess_time(code, env), 2.0))
        rows.append(("bare python start (for reference)", subprocess_time("pass", env), None))

    print(f"{'what':58s} {'measured':>12s} {'goal':>10s}  ok")
    for name, seconds, goal in rows:
        unit = (1e3, "ms") if seconds < 1 else (1, "s")
        measured = f"{seconds * unit[0]:.3f} {unit[1]}"
        goal_text = "" if goal is None else (f"{goal * 1e3:.1f} ms" if goal < 1 else f"{goal:.1f} s")
        ok = "" if goal is None else ("yes" if seconds <= goal else "NO")
        print(f"{name:58s} {measured:>12s} {goal_text:>10s}  {ok}")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # --help; no options
    main()
