"""Build the book: validate the parameters, execute the chapter notebooks, build the HTML.

Usage (normally through ``make book [PARAMS=file.yaml]``)::

    .venv/bin/python -m microscope_support.book.build [--params FILE.yaml] [--build-root DIR] [--jobs N]

Steps:

1. Read the optional PARAMS file and validate it against the ``parameters`` cell of every
   chapter notebook listed in ``_toc.yml`` and against the design model, before any
   notebook runs (see ``notebook_parameters.py``). A bad file stops the build with exit
   code 2 and one message per problem.
2. Execute every chapter notebook with papermill (kernel ``python3``) into the staging
   tree ``DIR/_build/src/notebooks/``, two at a time on this 2-core machine. Any error
   stops the build with exit code 1 and names the notebook, the cell and the exception.
3. In the executed copies, tag the ``parameters`` and ``injected-parameters`` cells
   ``remove-cell`` and, for chapters built with non-default values, add a note on top.
4. Write ``book/build-parameters.md`` in the staging tree (every parameter used).
5. ``jupyter-book build`` the staging tree with ``-W -n --keep-going`` into
   ``DIR/_build/html`` (exit code 1 on any warning).
6. Print how long each notebook and the HTML build took.

A JSON report of the run is written to ``DIR/_build/book-build-report.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
import uuid
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import nbformat
import yaml

from microscope_support.book.parameters_page import render_build_parameters_page, render_override_note  # noqa: E402
from microscope_support.book.parameters import (  # noqa: E402
    BuildParameterError,
    BuildParameters,
    load_params_file,
    read_notebook_parameters,
    resolve_build_parameters,
)

REPO_ROOT = Path(__file__).resolve().parents[3]
REMOVED_CELL_TAGS = ("parameters", "injected-parameters")
#: Seconds one notebook cell may run before the build fails.
CELL_TIMEOUT_S = 600


@dataclass
class NotebookRun:
    """Outcome of executing one chapter notebook."""

    stem: str
    seconds: float
    error: str | None = None


def toc_notebooks(repo_root: Path = REPO_ROOT) -> list[str]:
    """Stems of the chapter notebooks listed in ``_toc.yml``, in book order.

    Raises
    ------
    ValueError
        If a file listed under ``notebooks/`` does not exist as ``.ipynb``, or a notebook is
        listed outside ``notebooks/`` (it would not be executed).
    """
    toc = yaml.safe_load((repo_root / "_toc.yml").read_text(encoding="utf-8"))
    files: list[str] = []

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            if isinstance(node.get("file"), str):
                files.append(node["file"])
            for value in node.values():
                if isinstance(value, (list, dict)):
                    walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk(toc)
    if isinstance(toc.get("root"), str):
        files.insert(0, toc["root"])
    stems = []
    for entry in files:
        path = Path(entry)
        if path.parts[0] != "notebooks":
            if (repo_root / path.with_suffix(".ipynb")).is_file():
                raise ValueError(
                    f"_toc.yml lists the notebook {entry}.ipynb outside notebooks/: the book build executes "
                    "only notebooks/*.ipynb, so it would be shown unexecuted; move it to notebooks/"
                )
            continue
        notebook = repo_root / path.with_suffix(".ipynb")
        if not notebook.is_file():
            raise ValueError(f"_toc.yml lists {entry}, but {notebook.relative_to(repo_root)} does not exist")
        stems.append(path.stem)
    return stems


def notebook_title(path: Path) -> str:
    """First level-1 markdown heading of the notebook at ``path`` (its file stem if none)."""
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            match = re.search(r"^#\s+(.+?)\s*$", cell.source, re.MULTILINE)
            if match:
                return match.group(1)
    return path.stem


def _execute_notebook(source: str, output: str, parameters: dict[str, Any], cwd: str, log: str) -> tuple[float, str | None]:
    """Run one notebook with papermill; returns (seconds, error text or None).

    Runs in a worker process. The kernel's own stderr (ipykernel 7 prints a harmless
    "running over TCP without encryption" at each start) goes to the file ``log``.
    """
    import papermill
    from papermill.exceptions import PapermillExecutionError

    start = time.perf_counter()
    saved_stderr = os.dup(2)
    with open(log, "w", encoding="utf-8") as log_file:
        os.dup2(log_file.fileno(), 2)
        try:
            papermill.execute_notebook(
                source,
                output,
                parameters=parameters,
                kernel_name="python3",
                progress_bar=False,
                log_output=False,
                cwd=cwd,
                execution_timeout=CELL_TIMEOUT_S,
            )
        except PapermillExecutionError as error:
            first_line = next((line for line in (error.source or "").splitlines() if line.strip()), "")
            cell = f"cell {error.cell_index} (In [{error.exec_count}]: {first_line[:80]!r})"
            return time.perf_counter() - start, f"{cell}: {error.ename}: {error.evalue}"
        except Exception as error:  # kernel death, timeout, unreadable notebook: all fail the build
            return time.perf_counter() - start, f"{type(error).__name__}: {error}"
        finally:
            sys.stderr.flush()
            os.dup2(saved_stderr, 2)
            os.close(saved_stderr)
    return time.perf_counter() - start, None


def execute_notebooks(
    stems: list[str], parameters: BuildParameters, staging: Path, jobs: int, previous_seconds: dict[str, float]
) -> list[NotebookRun]:
    """Execute the chapter notebooks into ``staging/notebooks``, ``jobs`` at a time.

    The longest notebooks of the previous run (``previous_seconds``) start first.
    """
    out_dir = staging / "notebooks"
    out_dir.mkdir(parents=True, exist_ok=True)
    log_dir = staging.parent / "logs"
    log_dir.mkdir(parents=True, exist_ok=True)
    order = sorted(stems, key=lambda stem: -previous_seconds.get(stem, 0.0))
    tasks = {
        stem: (
            str(REPO_ROOT / "notebooks" / f"{stem}.ipynb"),
            str(out_dir / f"{stem}.ipynb"),
            parameters.overrides(stem),
            str(out_dir),
            str(log_dir / f"{stem}.kernel-stderr.log"),
        )
        for stem in order
    }
    runs: dict[str, NotebookRun] = {}
    if jobs <= 1 or len(order) <= 1:
        for stem in order:
            seconds, error = _execute_notebook(*tasks[stem])
            runs[stem] = NotebookRun(stem, seconds, error)
            _report_run(runs[stem])
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = {stem: pool.submit(_execute_notebook, *tasks[stem]) for stem in order}
            for stem in order:
                seconds, error = futures[stem].result()
                runs[stem] = NotebookRun(stem, seconds, error)
                _report_run(runs[stem])
    return [runs[stem] for stem in stems]


def _report_run(run: NotebookRun) -> None:
    status = "ok" if run.error is None else "FAILED"
    print(f"  executed notebooks/{run.stem}.ipynb in {run.seconds:6.1f} s: {status}", flush=True)


def _unique_cell_ids(notebook: nbformat.NotebookNode, stem: str) -> None:
    seen: set[str] = set()
    for index, cell in enumerate(notebook.cells):
        cell_id = cell.get("id")
        if not cell_id or cell_id in seen or not re.fullmatch(r"[A-Za-z0-9_-]{1,64}", cell_id):
            cell_id = f"{stem[:40]}-{index}-{uuid.uuid4().hex[:8]}"
            cell["id"] = cell_id
        seen.add(cell_id)


def prepare_executed_notebook(path: Path, parameters: BuildParameters, stem: str) -> None:
    """Hide the parameter cells of an executed notebook and note non-default parameters."""
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        tags = cell.setdefault("metadata", {}).setdefault("tags", [])
        if any(tag in tags for tag in REMOVED_CELL_TAGS) and "remove-cell" not in tags:
            tags.append("remove-cell")
    note = render_override_note(parameters, stem)
    if note is not None:
        position = 1 if notebook.cells and notebook.cells[0].cell_type == "markdown" else 0
        notebook.cells.insert(position, nbformat.v4.new_markdown_cell(note))
    _unique_cell_ids(notebook, stem)
    nbformat.validate(notebook)
    nbformat.write(notebook, path)


def git_commit(repo_root: Path = REPO_ROOT) -> str | None:
    """Short commit hash of ``repo_root`` (with '+ local changes' if the tree is dirty), or None."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=repo_root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo_root, capture_output=True, text=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit + (" + local changes" if dirty else "")


def make_staging_tree(staging: Path) -> None:
    """Fresh staging tree: _config.yml, _toc.yml, book/, examples/ and the vendored MathJax."""
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir(parents=True)
    for name in ("_config.yml", "_toc.yml"):
        shutil.copy2(REPO_ROOT / name, staging / name)
    shutil.copytree(REPO_ROOT / "book", staging / "book", ignore=shutil.ignore_patterns("_generated", ".*"))
    shutil.copytree(REPO_ROOT / "examples", staging / "examples")  # shown by book/rerun.md
    mathjax = REPO_ROOT / "_vendor" / "mathjax" / "tex-mml-chtml.js"
    if not mathjax.is_file():
        raise FileNotFoundError(f"{mathjax} is missing: run `make mathjax` (or `make book`) to vendor MathJax")
    (staging / "_vendor").symlink_to(REPO_ROOT / "_vendor", target_is_directory=True)


def build_html(staging: Path, build_root: Path) -> tuple[int, list[str], float]:
    """Run ``jupyter-book build -W -n --keep-going``; returns (exit code, warning lines, seconds)."""
    command = [
        str(Path(sys.executable).with_name("jupyter-book")),
        "build",
        str(staging),
        "--path-output",
        str(build_root),
        "--all",
        "-W",
        "-n",
        "--keep-going",
    ]
    start = time.perf_counter()
    completed = subprocess.run(command, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    output = re.sub(r"\x1b\[[0-9;]*m", "", completed.stdout + completed.stderr)  # no terminal colours
    log = build_root / "_build" / "jupyter-book-build.log"
    log.write_text(output, encoding="utf-8")
    warnings = [line for line in output.splitlines() if re.search(r"\b(WARNING|ERROR)\b", line)]
    if completed.returncode != 0 or warnings:
        print(output[-20000:], file=sys.stderr)
    return completed.returncode, warnings, seconds


def print_timings(runs: list[NotebookRun], html_seconds: float | None, total_seconds: float) -> None:
    width = max([len(f"notebooks/{run.stem}.ipynb") for run in runs] + [24])
    print()
    print(f"{'step':<{width}}  {'seconds':>8}  status")
    print(f"{'-' * width}  {'-' * 8}  ------")
    for run in runs:
        print(f"{'notebooks/' + run.stem + '.ipynb':<{width}}  {run.seconds:8.1f}  {'ok' if run.error is None else 'FAILED'}")
    if html_seconds is not None:
        print(f"{'jupyter-book build':<{width}}  {html_seconds:8.1f}")
    print(f"{'total (wall clock)':<{width}}  {total_seconds:8.1f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--params", type=Path, help="YAML file of parameter overrides (see book/rerun.md)")
    parser.add_argument(
        "--build-root", type=Path, default=REPO_ROOT, help="directory that receives _build/ (default: the repository)"
    )
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), help="notebooks executed at once")
    args = parser.parse_args(argv)
    start = time.perf_counter()

    build_dir = args.build_root.resolve() / "_build"
    report_path = build_dir / "book-build-report.json"
    try:
        previous = json.loads(report_path.read_text())
        previous_seconds = {run["stem"]: run["seconds"] for run in previous.get("notebooks", [])}
    except (OSError, ValueError, KeyError, TypeError):
        previous_seconds = {}

    # 1. validate every parameter before anything runs
    try:
        stems = toc_notebooks()
        declarations = {stem: read_notebook_parameters(REPO_ROOT / "notebooks" / f"{stem}.ipynb") for stem in stems}
        document = load_params_file(args.params) if args.params is not None else {}
        parameters = resolve_build_parameters(document, declarations, params_file=args.params)
    except BuildParameterError as error:
        where = f" in {args.params}" if args.params else ""
        print(f"Bad build parameters{where}; no notebook was executed:", file=sys.stderr)
        for message in error.messages:
            print(f"  - {message}", file=sys.stderr)
        return 2
    except ValueError as error:
        print(f"Cannot read the table of contents or the notebooks' parameters cells; no notebook was executed:\n  - {error}", file=sys.stderr)
        return 2

    # 2. execute the notebooks into the staging tree
    staging = build_dir / "src"
    make_staging_tree(staging)
    build_dir.mkdir(parents=True, exist_ok=True)
    print(f"Executing {len(stems)} chapter notebooks into {staging / 'notebooks'} ({args.jobs} at a time)", flush=True)
    runs = execute_notebooks(stems, parameters, staging, args.jobs, previous_seconds)
    report = {
        "params_file": str(args.params) if args.params else None,
        "design_overrides": parameters.design_overrides,
        "parameters": parameters.notebooks,
        "notebooks": [asdict(run) for run in runs],
        "html": None,
    }
    failures = [run for run in runs if run.error is not None]
    if failures:
        report_path.write_text(json.dumps(report, indent=2, default=repr))
        for run in failures:
            print(
                f"Notebook notebooks/{run.stem}.ipynb failed: {run.error}\n"
                f"  (executed copy with the traceback: {staging / 'notebooks' / (run.stem + '.ipynb')})",
                file=sys.stderr,
            )
        print_timings(runs, None, time.perf_counter() - start)
        return 1

    # 3-4. hide parameter cells, note overrides, write the build-parameters page
    for stem in stems:
        prepare_executed_notebook(staging / "notebooks" / f"{stem}.ipynb", parameters, stem)
    titles = {stem: notebook_title(REPO_ROOT / "notebooks" / f"{stem}.ipynb") for stem in stems}
    (staging / "book" / "build-parameters.md").write_text(
        render_build_parameters_page(parameters, titles, git_commit()), encoding="utf-8"
    )

    # 5. build the HTML
    print("Building the HTML with jupyter-book (-W -n --keep-going)", flush=True)
    returncode, warnings, html_seconds = build_html(staging, args.build_root.resolve())
    report["html"] = {"returncode": returncode, "warnings": warnings, "seconds": html_seconds}
    report_path.write_text(json.dumps(report, indent=2, default=repr))

    # 6. timings
    print_timings(runs, html_seconds, time.perf_counter() - start)
    if returncode != 0 or warnings:
        print(f"\nThe HTML build failed with {len(warnings)} warning(s)/error(s):", file=sys.stderr)
        for line in warnings:
            print(f"  {line}", file=sys.stderr)
        return 1
    print(f"\nThe book is in {build_dir / 'html' / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
