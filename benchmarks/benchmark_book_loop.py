"""Speed of the book's edit-build loop (issue 20): how long `make book` takes after each kind of change.

Run from the repository root on a quiet machine (a benchmark, not a test: it takes minutes)::

    .venv/bin/python benchmarks/benchmark_book_loop.py [--smoke] [--jobs 2] [--keep DIR]
        [--fresh-clone-test] [--output FILE]

The real build (``python -m microscope_support.book.build``) runs on a copy of the book's
sources (``_config.yml``, ``_toc.yml``, ``book/``, ``examples/``, ``explorer/``,
``notebooks/``; the package is the one installed, MathJax the vendored one) into one build
root, one scenario after the other, each starting from what the one before left:

1. the whole book from an empty cache (a new build root);
2. nothing changed (the same command again);
3. one prose page edited (a sentence added to ``book/intro.md``);
4. a what-if: one design variable changed in a PARAMS file (``design: {Mmic: 11.0}``);
5. with ``--fresh-clone-test``: ``make test`` in a fresh clone of the repository's HEAD
   (the venv made from the pip cache, as on CI).

For each it prints the wall-clock time, the CPU time of the build and everything it started
(user + sys, from ``getrusage``; on a loaded machine the wall clock means little), how many
chapters ran and were reused, and how many pages Sphinx read again, beside the goal of the
issue. ``--smoke`` runs the chapters with their smoke parameters (tests/notebook_cases.py),
to check the script in a few minutes; the goals are for the defaults. The table is not
committed by the script: ``--output FILE`` writes it to a file.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

# Run as a script (python benchmarks/benchmark_book_loop.py): the repository root is not on the path.
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

REPO = Path(__file__).resolve().parents[1]
#: What the build reads from the checkout besides the package (copied, so edits stay there).
SOURCES = ("_config.yml", "_toc.yml", "book", "examples", "explorer", "notebooks")
#: The page edited in scenario 3 and the design variable changed in scenario 4.
PROSE_PAGE = Path("book") / "intro.md"
WHATIF_DESIGN = {"Mmic": 11.0}


@dataclass
class Step:
    """One scenario's measurement."""

    name: str
    goal_s: float
    wall_s: float
    cpu_s: float
    returncode: int
    executed: int | None = None
    reused: int | None = None
    pages_read: str | None = None


def _children_cpu_s() -> float:
    """User + sys CPU seconds of the finished child processes so far (nan where unknown)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - Windows
        return float("nan")
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def copy_sources(target: Path) -> Path:
    """A copy of the book's sources at ``target`` (``_vendor`` linked, not copied)."""
    target.mkdir(parents=True)
    for name in SOURCES:
        path = REPO / name
        if path.is_dir():
            shutil.copytree(
                path, target / name, ignore=shutil.ignore_patterns("_generated", "__pycache__", "node_modules")
            )
        elif path.is_file():
            shutil.copy2(path, target / name)
    if (REPO / "_vendor").is_dir():
        (target / "_vendor").symlink_to(REPO / "_vendor", target_is_directory=True)
    return target


def run_build(name: str, goal_s: float, source: Path, build_root: Path, params: dict | None, jobs: int) -> Step:
    """Run the real build once and measure it."""
    command = [sys.executable, "-m", "microscope_support.book.build", "--source-root", str(source)]
    command += ["--build-root", str(build_root), "--jobs", str(jobs)]
    if params:
        params_file = build_root / "params.yaml"
        build_root.mkdir(parents=True, exist_ok=True)
        params_file.write_text(yaml.safe_dump(params))
        command += ["--params", str(params_file)]
    cpu = _children_cpu_s()
    start = time.perf_counter()
    completed = subprocess.run(command, cwd=source, capture_output=True, text=True)
    step = Step(name, goal_s, time.perf_counter() - start, _children_cpu_s() - cpu, completed.returncode)
    log = build_root / f"{name.split(':')[0].replace(' ', '-')}.log"
    log.write_text(completed.stdout + "\n--- stderr ---\n" + completed.stderr)
    if completed.returncode != 0:
        print(f"{name}: the build failed (exit {completed.returncode}); its output: {log}", file=sys.stderr)
        return step
    step.executed = completed.stdout.count("executed notebooks/")
    step.reused = completed.stdout.count("reused notebooks/")
    if "Nothing changed since the last build" in completed.stdout:
        step.pages_read = "none (HTML kept)"
    else:
        report = json.loads((build_root / "_build" / "book-build-report.json").read_text())
        step.pages_read = (report.get("html") or {}).get("read")
    return step


def fresh_clone_test(folder: Path) -> Step:
    """``make test`` in a fresh clone of HEAD (the venv made anew, from the pip cache)."""
    clone = folder / "clone"
    subprocess.run(["git", "clone", "--quiet", str(REPO), str(clone)], check=True)
    cpu = _children_cpu_s()
    start = time.perf_counter()
    completed = subprocess.run(["make", "test"], cwd=clone, capture_output=True, text=True)
    step = Step(
        "make test, fresh clone", 720.0, time.perf_counter() - start, _children_cpu_s() - cpu, completed.returncode
    )
    (folder / "make-test.log").write_text(completed.stdout + "\n--- stderr ---\n" + completed.stderr)
    summary = [line for line in completed.stdout.splitlines() if " passed" in line or " failed" in line]
    step.pages_read = summary[-1].strip("= ") if summary else None
    return step


def table(steps: list[Step], header: str) -> str:
    lines = [
        header,
        "",
        f"{'scenario':<34} {'wall s':>8} {'cpu s':>8} {'goal s':>7}  {'met':<4} {'run':>4} {'reused':>6}  pages read",
        f"{'-' * 34} {'-' * 8} {'-' * 8} {'-' * 7}  {'-' * 4} {'-' * 4} {'-' * 6}  ----------",
    ]
    for step in steps:
        met = "FAIL" if step.returncode != 0 else ("yes" if step.wall_s <= step.goal_s else "no")
        run = "-" if step.executed is None else str(step.executed)
        reused = "-" if step.reused is None else str(step.reused)
        lines.append(
            f"{step.name:<34} {step.wall_s:8.1f} {step.cpu_s:8.1f} {step.goal_s:7.0f}  {met:<4} {run:>4} {reused:>6}  "
            f"{step.pages_read or '-'}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="the chapters with their smoke parameters (a quick check)")
    parser.add_argument("--jobs", type=int, default=2, help="chapters executed at once (default 2)")
    parser.add_argument("--keep", type=Path, help="build in this folder and keep it (default: a temporary one)")
    parser.add_argument("--fresh-clone-test", action="store_true", help="also time `make test` in a fresh clone")
    parser.add_argument("--output", type=Path, help="also write the table to this file")
    args = parser.parse_args(argv)

    base: dict = {}
    if args.smoke:
        from tests.book_pipeline import smoke_params_document

        base = smoke_params_document()
    folder = args.keep or Path(tempfile.mkdtemp(prefix="book-loop-"))
    folder.mkdir(parents=True, exist_ok=True)
    source = copy_sources(folder / "source")
    build_root = folder / "build"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    steps = []
    try:
        steps.append(run_build("whole book, empty cache", 120.0, source, build_root, base, args.jobs))
        steps.append(run_build("nothing changed", 5.0, source, build_root, base, args.jobs))
        page = source / PROSE_PAGE
        page.write_text(page.read_text(encoding="utf-8") + "\nA sentence added to the page (benchmark).\n")
        steps.append(run_build("one prose page edited", 30.0, source, build_root, base, args.jobs))
        whatif = {**base, "design": dict(WHATIF_DESIGN)}
        steps.append(run_build("what-if: one design variable", 120.0, source, build_root, whatif, args.jobs))
        if args.fresh_clone_test:
            steps.append(fresh_clone_test(folder))
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)
    header = (
        f"Book edit-build loop, {datetime.date.today().isoformat()}, {platform.node()}, {os.cpu_count()} cores, "
        f"load {load:.1f} at the start, Python {platform.python_version()}; chapters with "
        + ("their smoke parameters" if args.smoke else "their defaults")
        + f", {args.jobs} at a time"
    )
    text = table(steps, header)
    print(text)
    if args.output:
        args.output.write_text(text + "\n")
    return 0 if all(step.returncode == 0 for step in steps) else 1


if __name__ == "__main__":
    sys.exit(main())
