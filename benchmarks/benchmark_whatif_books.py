"""The whole book for seeded random what-if designs (issue 13): how many build.

Run from the repository root (a benchmark, not a test: it takes long)::

    .venv/bin/python -m benchmarks.benchmark_whatif_books [--designs 20] [--first-seed 1]
        [--full] [--keep DIR] [--jobs 2]

For each seed, :func:`tests.whatif_designs.whatif_design` gives a what-if design (three to
eight design variables of Table 2.2 changed by up to +-50 %, clipped to the allowed ranges),
written as the ``design:`` section of a PARAMS file (book/rerun.md), and the real build runs::

    python -m microscope_support.book.build --build-root DIR/seed-N --params DIR/seed-N/params.yaml

in a build root of its own (nothing reused between designs). By default the chapters run
with their smoke parameters (tests/notebook_cases.py: fewer levels, samples and grid points;
the output says so); ``--full`` runs them with their defaults, as ``make book PARAMS=...`` would
(about ten times slower).

Each design ends in one of three ways, from the build's exit code:

- ``built`` (0): every chapter ran and the HTML built without a warning;
- ``refused`` (2): the PARAMS validation refused the design before any chapter ran
  (:func:`microscope_support.validity.design_problems`); the reason is printed;
- ``failed`` (1): a chapter or the HTML build failed; the failing chapter (from the build's
  ``_build/failed/book-build-report.json``) and the last lines of its error are printed.

The summary line gives how many of each; the goal is every design built (or, where the
design check refuses a design, refused with a reason in the engineer's terms).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

# Run as a script (python benchmarks/benchmark_whatif_books.py): the repository root is not on the path.
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

REPO = Path(__file__).resolve().parents[1]


def _failure(build_root: Path, stderr: str) -> str:
    """The failing chapter(s) and why, from the build's report of the failed build."""
    report_file = build_root / "_build" / "failed" / "book-build-report.json"
    try:
        report = json.loads(report_file.read_text())
    except (OSError, ValueError):
        return "no report: " + " | ".join(stderr.strip().splitlines()[-3:])
    failed = [
        f"{run['stem']}: {str(run['error']).strip().splitlines()[-1][:300]}"
        for run in report.get("notebooks", [])
        if run.get("error")
    ]
    if failed:
        return "; ".join(failed)
    html = report.get("html") or {}
    warnings = html.get("warnings") or []
    return f"HTML build (exit {html.get('returncode')}): " + " | ".join(str(w)[:200] for w in warnings[:3])


def _refusal(stderr: str) -> str:
    lines = [line.strip()[2:] for line in stderr.splitlines() if line.strip().startswith("- ")]
    return " | ".join(lines) if lines else " | ".join(stderr.strip().splitlines()[-3:])


def run_design(seed: int, root: Path, full: bool, jobs: int, timeout_s: float) -> dict:
    from tests.notebook_cases import NOTEBOOK_CASES
    from tests.whatif_designs import params_document, whatif_design

    overrides = whatif_design(seed)
    notebooks = None if full else {stem: case.smoke_parameters for stem, case in NOTEBOOK_CASES.items()}
    build_root = root / f"seed-{seed}"
    build_root.mkdir(parents=True, exist_ok=True)
    params = build_root / "params.yaml"
    params.write_text(yaml.safe_dump(params_document(overrides, notebooks), sort_keys=False))
    command = [
        sys.executable,
        "-m",
        "microscope_support.book.build",
        "--build-root",
        str(build_root),
        "--params",
        str(params),
        "--jobs",
        str(jobs),
    ]
    started = time.monotonic()
    try:
        completed = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=timeout_s)
        code, stderr = completed.returncode, completed.stderr
    except subprocess.TimeoutExpired as error:
        code, stderr = None, f"timed out after {timeout_s:.0f} s: {error}"
    seconds = time.monotonic() - started
    if code == 0:
        outcome, detail = "built", ""
    elif code == 2:
        outcome, detail = "refused", _refusal(stderr)
    elif code is None:
        outcome, detail = "failed", stderr
    else:
        outcome, detail = "failed", _failure(build_root, stderr)
    return {
        "seed": seed,
        "design": overrides,
        "outcome": outcome,
        "detail": detail,
        "seconds": seconds,
        "build_root": build_root,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--designs", type=int, default=20, help="number of what-if designs (default 20)")
    parser.add_argument("--first-seed", type=int, default=1, help="seed of the first design (default 1)")
    parser.add_argument(
        "--full", action="store_true", help="the chapters' default parameters instead of the smoke ones"
    )
    parser.add_argument(
        "--keep", type=Path, help="keep every build under this folder (default: a temporary one, removed)"
    )
    parser.add_argument("--jobs", type=int, default=2, help="chapters executed at once by each build (default 2)")
    parser.add_argument("--timeout", type=float, default=3600.0, help="seconds one build may take (default 3600)")
    args = parser.parse_args(argv)

    root = args.keep or Path(tempfile.mkdtemp(prefix="whatif-books-"))
    seeds = list(range(args.first_seed, args.first_seed + args.designs))
    print(
        f"Whole-book builds for {len(seeds)} seeded random what-if designs (seeds {seeds[0]}..{seeds[-1]}; "
        f"3-8 variables changed by up to +-50 %), chapters with their "
        f"{'default' if args.full else 'SMOKE (tests/notebook_cases.py)'} parameters, {args.jobs} at a time.",
        flush=True,
    )
    results = []
    try:
        for seed in seeds:
            result = run_design(seed, root, args.full, args.jobs, args.timeout)
            results.append(result)
            changed = ", ".join(f"{k} = {v:.4g}" for k, v in result["design"].items())
            print(f"seed {seed:3d}  {result['outcome']:<8} {result['seconds']:7.0f} s  {changed}", flush=True)
            if result["detail"]:
                print(f"           {result['detail']}", flush=True)
            if args.keep is None:
                shutil.rmtree(result["build_root"], ignore_errors=True)
    finally:
        if args.keep is None:
            shutil.rmtree(root, ignore_errors=True)
    counts = {outcome: sum(r["outcome"] == outcome for r in results) for outcome in ("built", "refused", "failed")}
    print(
        f"\n{counts['built']} of {len(results)} built, {counts['refused']} refused before any chapter, "
        f"{counts['failed']} failed ({'smoke' if not args.full else 'default'} parameters; "
        f"{sum(r['seconds'] for r in results) / 60:.0f} min in all)."
    )
    for r in results:
        if r["outcome"] != "built":
            print(f"  seed {r['seed']}: {r['outcome']}: {r['detail']}")
    return 0 if counts["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
