"""Build the book: validate the parameters, execute the chapters that changed, build the HTML.

Usage (normally through ``make book [PARAMS=file.yaml]``)::

    .venv/bin/python -m microscope_support.book.build [--params FILE.yaml] [--build-root DIR]
        [--jobs N] [--check-only] [--no-wait] [--force]

Steps:

1. Read the optional PARAMS file and validate it against the ``parameters`` cell of every
   chapter notebook listed in ``_toc.yml``, against the design model and with the design
   check (:func:`~microscope_support.validity.design_problems`), before anything
   else runs. A bad file stops the build with exit code 2 and one message per problem.
   ``--check-only`` stops here (``make book`` runs it before vendoring MathJax).
2. Take the build lock ``DIR/_build/.build.lock``: a second build in the same checkout
   waits for the first (or, with ``--no-wait``, refuses at once with exit code 1).
3. For every chapter, doit's dependency check (:class:`ChapterCache`, :func:`chapter_task`)
   of what its executed copy depends on: the notebook file, the parameters it runs with,
   the files of the data folder, the installed packages and the package's modules that
   its kernel imported when it last ran (the run records them itself: a docstring edited
   in ``damper/`` re-runs the chapters that import ``damper`` and no other). A chapter
   that is up to date is reused from ``DIR/_build/cache/``; the others are executed with
   papermill (kernel ``python3``), two at a time on this 2-core machine, each in a worker
   process of its own. The build prints which chapters it reused.
4. In the executed copies, tag the ``parameters`` and ``injected-parameters`` cells
   ``remove-cell`` and, for chapters built with non-default values, add a note on top;
   write ``book/build-parameters.md`` (every parameter used, design warnings) and the pages
   made from the chapters' results (:func:`write_generated_pages`).
5. ``jupyter-book build`` with ``-W -n --keep-going`` (exit code 1 on any warning), as
   Sphinx's incremental build: its source tree and environment are kept in
   ``DIR/_build/sphinx/`` (:func:`sync_tree` rewrites only the files that changed), so a
   prose edit reads that page again, not the book. When every chapter was reused and
   nothing else of the book changed, the HTML of the last build is kept as it is.
6. Print how long each notebook and the HTML build took.

Faults never leave a half-written or mixed book. Everything is built in a private work
folder ``DIR/_build/.work-<pid>-<time>/``; only a complete book replaces the published one
(``DIR/_build/html`` and ``DIR/_build/src``), moved in with SIGINT/SIGTERM blocked. A failing
chapter leaves the previous book in place, its executed copy with the traceback in
``DIR/_build/failed/``. SIGINT (Ctrl-C) or SIGTERM stops the workers and their kernels (and
anything the kernels started), removes the work folder and exits with 130 / 143.

Exit codes: 0 built (or up to date), 1 a chapter or the HTML build failed (or another build
holds the lock, with ``--no-wait``), 2 bad parameters, 130/143 interrupted.

A JSON report of the published build is ``DIR/_build/book-build-report.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import filecmp
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any
from collections.abc import Callable, Iterator

import nbformat
import psutil

from microscope_support.book.parameters import (
    BuildParameterError,
    BuildParameters,
    load_params_file,
    read_notebook_parameters,
    resolve_build_parameters,
)
from microscope_support.book.parameters_page import render_build_parameters_page, render_override_note

__all__ = [
    "REPO_ROOT",
    "PACKAGE_DIR",
    "KERNEL_THREADS_ENV",
    "BuildLocked",
    "toc_notebooks",
    "validate",
    "execute_notebooks",
    "prepare_executed_notebook",
    "shared_inputs_key",
    "ChapterInputs",
    "ChapterCache",
    "build_lock",
    "recover",
    "publish",
    "make_staging_tree",
    "sync_tree",
    "jupyter_book_build",
    "git_output",
    "build",
    "main",
]

REPO_ROOT = Path(__file__).resolve().parents[3]
PACKAGE_DIR = Path(__file__).resolve().parents[1]
REMOVED_CELL_TAGS = ("parameters", "injected-parameters")
#: Seconds one notebook cell may run before the build fails.
CELL_TIMEOUT_S = 600
#: Seconds a stopped worker or kernel gets to exit before it is killed.
STOP_GRACE_S = 5.0
#: Version of the cache layout and key recipe (a change invalidates every cached chapter).
CACHE_VERSION = "1"
#: What the published book consists of, moved in together.
PUBLISHED = ("html", "src", "logs")


class BuildInterrupted(BaseException):
    """SIGINT or SIGTERM arrived during the build (a BaseException: no ``except Exception`` eats it)."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


class BuildLocked(RuntimeError):
    """Another build holds the build lock of this build root."""


@dataclass
class NotebookRun:
    """Outcome of one chapter: executed (seconds, error) or reused from the cache."""

    stem: str
    seconds: float
    error: str | None = None
    reused: bool = False
    #: The package's source files the chapter's kernel imported (None: not recorded).
    modules: list[str] | None = None


# --------------------------------------------------------------------------- the table of contents


def toc_notebooks(repo_root: Path = REPO_ROOT) -> list[str]:
    """Stems of the chapter notebooks listed in ``_toc.yml``, in book order (read with
    sphinx-external-toc's parser, as Jupyter Book reads it).

    Parameters
    ----------
    repo_root : Path
        The folder of the book's sources: ``_toc.yml`` and ``notebooks/``.

    Raises
    ------
    ValueError
        If ``_toc.yml`` is malformed, a file listed under ``notebooks/`` does not exist as
        ``.ipynb``, or a notebook is listed outside ``notebooks/`` (it would not be executed).
    """
    from sphinx_external_toc.parsing import MalformedError, parse_toc_yaml

    try:
        site_map = parse_toc_yaml(repo_root / "_toc.yml")
    except MalformedError as error:
        raise ValueError(f"_toc.yml is malformed: {error}") from error
    stems = []
    for entry in site_map:  # every page, the root first, in book order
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


def validate(params_file: Path | None, source_root: Path = REPO_ROOT) -> tuple[list[str], BuildParameters]:
    """Step 1: the chapters of ``source_root`` and the validated parameters of a build.

    Parameters
    ----------
    params_file : Path or None
        The PARAMS file (YAML, see ``book/rerun.md``) of the values to change; None builds
        with the chapters' defaults.
    source_root : Path
        The folder of the book's sources: ``_toc.yml`` and ``notebooks/``.

    Raises
    ------
    BuildParameterError
        Every problem of the PARAMS file (or of the table of contents / parameters cells).
    """
    try:
        stems = toc_notebooks(source_root)
        declarations = {stem: read_notebook_parameters(source_root / "notebooks" / f"{stem}.ipynb") for stem in stems}
    except (ValueError, OSError) as error:
        raise BuildParameterError(
            [f"cannot read the table of contents or the notebooks' parameters cells: {error}"]
        ) from error
    document = load_params_file(params_file) if params_file is not None else {}
    return stems, resolve_build_parameters(document, declarations, params_file=params_file)


# --------------------------------------------------------------------------- executing one notebook


#: Tag of the cell appended to a chapter before it runs in the build: it writes which of the
#: package's modules the kernel imported (removed from the executed copy afterwards).
IMPORTS_CELL_TAG = "build-record-imports"

# The kernel's own record of the package's source files it used: every module of
# microscope_support it imported, the data files named after one (a chapter module's glue and
# table declarations, book/chapters/<stem>.csv and <stem>_tables.yaml, read as resources) and
# the derivation files the generated model code stands for (codegen serves the model from
# its cache without importing the derivation).
_IMPORTS_CELL = """\
def _record_imports(path):
    import json, sys
    from pathlib import Path

    files = {{
        str(Path(module.__file__).resolve())
        for name, module in list(sys.modules.items())
        if (name == "microscope_support" or name.startswith("microscope_support."))
        and getattr(module, "__file__", None)
    }}
    files.update(
        str(data.resolve())
        for module in [Path(file) for file in files]
        for data in module.parent.glob(module.stem + "*")
        if data.is_file() and data.suffix not in (".py", ".pyc")
    )
    codegen = sys.modules.get("microscope_support.model.codegen")
    files.update(str(Path(file).resolve()) for file in getattr(codegen, "_DERIVATION_FILES", ()))
    Path(path).write_text(json.dumps(sorted(files)), encoding="utf-8")


_record_imports({path!r})
del _record_imports
"""


def _with_imports_cell(source: str, imports_file: str, folder: Path) -> str:
    """A copy of the notebook ``source`` in ``folder`` with the imports cell appended."""
    notebook = nbformat.read(source, as_version=4)
    cell = nbformat.v4.new_code_cell(
        _IMPORTS_CELL.format(path=imports_file), metadata={"tags": [IMPORTS_CELL_TAG, "remove-cell"]}
    )
    cell["id"] = IMPORTS_CELL_TAG
    notebook.cells.append(cell)
    path = folder / f"{Path(source).stem}.with-imports.ipynb"
    nbformat.write(notebook, path)
    return str(path)


def _without_imports_cell(output: str, source: str) -> None:
    """Remove the imports cell from the executed copy ``output`` (the chapter as it is in
    ``source``, with papermill's record of its input pointing at ``source``)."""
    notebook = nbformat.read(output, as_version=4)
    notebook.cells = [cell for cell in notebook.cells if IMPORTS_CELL_TAG not in cell.metadata.get("tags", [])]
    if "papermill" in notebook.metadata:
        notebook.metadata.papermill["input_path"] = source
    nbformat.write(notebook, output)


#: The kernel's BLAS and OpenMP threads: one. The chapters evaluate stacks of small
#: matrices, where OpenBLAS's extra threads only spin (chapter 4 took three times the CPU
#: time with two), and the build runs two chapters at once. A value already set is kept.
KERNEL_THREADS_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@contextlib.contextmanager
def _kernel_threads_env() -> Iterator[None]:
    """:data:`KERNEL_THREADS_ENV` in the environment the kernel inherits, restored after."""
    added = [name for name in KERNEL_THREADS_ENV if name not in os.environ]
    os.environ.update({name: KERNEL_THREADS_ENV[name] for name in added})
    try:
        yield
    finally:
        for name in added:
            os.environ.pop(name, None)


def _execute_notebook(
    source: str, output: str, parameters: dict[str, Any], cwd: str, log: str, imports_file: str | None = None
) -> tuple[float, str | None]:
    """Run one notebook with papermill; returns (seconds, error text or None).

    The kernel's own stderr (ipykernel 7 prints a harmless "running over TCP without
    encryption" at each start) goes to the file ``log``; it runs with one BLAS thread
    (:data:`KERNEL_THREADS_ENV`). With ``imports_file``, the kernel writes there at the end
    (JSON) the source files of the package it imported.
    """
    import papermill
    from papermill.exceptions import PapermillExecutionError

    start = time.perf_counter()
    run_source = source if imports_file is None else _with_imports_cell(source, imports_file, Path(imports_file).parent)
    saved_stderr = os.dup(2)
    with open(log, "w", encoding="utf-8") as log_file:
        os.dup2(log_file.fileno(), 2)
        try:
            with _kernel_threads_env():
                papermill.execute_notebook(
                    run_source,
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
            if run_source != source and Path(output).is_file():
                with contextlib.suppress(Exception):  # an unreadable copy is reported as the failure it is
                    _without_imports_cell(output, source)
    return time.perf_counter() - start, None


def _watch_parent() -> None:
    """In a worker: if the build that started it dies without stopping it (SIGKILL), stop
    the worker's kernel and whatever it started, and exit (checked every second)."""
    import threading

    try:
        parent = psutil.Process(os.getppid())
    except psutil.Error:  # the build is gone already
        os._exit(1)

    def watch():
        while True:
            time.sleep(1.0)
            if _parent_gone(parent):
                for child in psutil.Process().children(recursive=True):
                    with contextlib.suppress(psutil.Error):
                        child.kill()
                os._exit(1)

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()


def _parent_gone(parent: psutil.Process) -> bool:
    """True once ``parent`` has exited: re-parented (POSIX), a zombie, or gone (any OS)."""
    if os.name == "posix" and os.getppid() != parent.pid:
        return True
    try:
        return not parent.is_running() or parent.status() == psutil.STATUS_ZOMBIE
    except psutil.Error:
        return True


def _worker_main(task_file: str) -> int:
    """Entry of a worker process: execute the notebook described by ``task_file`` (JSON)
    and write ``{"seconds", "error"}`` next to it."""
    _watch_parent()
    task = json.loads(Path(task_file).read_text(encoding="utf-8"))
    seconds, error = _execute_notebook(
        task["source"], task["output"], task["parameters"], task["cwd"], task["log"], task.get("imports")
    )
    result = Path(task["result"])
    result.with_suffix(".tmp").write_text(json.dumps({"seconds": seconds, "error": error}), encoding="utf-8")
    os.replace(result.with_suffix(".tmp"), result)
    return 0


# --------------------------------------------------------------------------- processes


def _tree(pid: int) -> list[psutil.Process]:
    """``pid`` and every process below it (children, grandchildren, ...): kernels run in a
    session of their own, so a process group does not reach them."""
    try:
        process = psutil.Process(pid)
        return [process, *process.children(recursive=True)]
    except psutil.Error:  # the process is gone already
        return []


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, exited but not yet reaped, does not)."""
    try:
        return psutil.Process(pid).status() not in (psutil.STATUS_ZOMBIE, psutil.STATUS_DEAD)
    except psutil.Error:
        return False


def _own_session() -> dict[str, Any]:
    """Popen arguments that start a process outside the build's process group (Ctrl-C in a
    terminal reaches the build only; it stops the process itself)."""
    if os.name == "posix":
        return {"start_new_session": True}
    return {"creationflags": getattr(subprocess, "CREATE_NEW_PROCESS_GROUP", 0)}


def stop_process_tree(process: subprocess.Popen) -> None:
    """Stop a worker and everything below it (its kernel and the kernel's own workers):
    SIGTERM, then SIGKILL after :data:`STOP_GRACE_S` for whatever is still alive."""
    if process.poll() is not None:
        return
    tree = _tree(process.pid)
    for member in tree:
        with contextlib.suppress(psutil.Error):
            member.terminate()
    deadline = time.monotonic() + STOP_GRACE_S
    while time.monotonic() < deadline and any(_alive(member.pid) for member in tree):
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(timeout=0.1)
    for member in tree + _tree(process.pid):  # and whatever started meanwhile
        if _alive(member.pid):
            with contextlib.suppress(psutil.Error):
                member.kill()
    with contextlib.suppress(subprocess.TimeoutExpired):
        process.wait(timeout=STOP_GRACE_S)


@contextlib.contextmanager
def interrupts_raise() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise :class:`BuildInterrupted`."""

    def handler(signum, frame):
        raise BuildInterrupted(signum)

    previous = {signum: signal.signal(signum, handler) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)


@contextlib.contextmanager
def signals_blocked() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM wait (they are delivered after it)."""
    blocked = {signal.SIGINT, signal.SIGTERM}
    if hasattr(signal, "pthread_sigmask"):
        old = signal.pthread_sigmask(signal.SIG_BLOCK, blocked)
        try:
            yield
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        return
    # no signal masks (Windows): hold the signal back and deliver it after the block
    arrived: list[int] = []
    previous = {signum: signal.signal(signum, lambda signum, frame: arrived.append(signum)) for signum in blocked}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if arrived:
            signal.raise_signal(arrived[0])


def execute_notebooks(
    stems: list[str],
    parameters: BuildParameters,
    notebooks_dir: Path,
    out_dir: Path,
    log_dir: Path,
    jobs: int,
    previous_seconds: dict[str, float],
    finished: Callable[[NotebookRun], None] | None = None,
) -> list[NotebookRun]:
    """Execute the chapter notebooks ``stems`` into ``out_dir``, ``jobs`` at a time.

    Each runs in a worker process of its own (``python -m microscope_support.book.build
    --worker TASK``); the longest notebooks of the previous runs start first, and
    ``finished`` is called with each run as it ends (the build caches a chapter then, so an
    interrupt later keeps it). On an interrupt every worker and its kernel are stopped
    (:func:`stop_process_tree`).

    Parameters
    ----------
    stems : list of str
        The chapters to execute (``ch2_model``, ...); the runs are returned in this order.
    parameters : BuildParameters
        The build's validated parameters; each chapter runs with those of its own that
        differ from its defaults (:meth:`BuildParameters.overrides`, what papermill injects).
    notebooks_dir : Path
        The folder of the chapter notebooks, ``<stem>.ipynb``.
    out_dir : Path
        The folder that receives the executed copies, ``<stem>.ipynb`` (created); the
        kernels run in it.
    log_dir : Path
        The folder of each kernel's stderr, ``<stem>.kernel-stderr.log`` (created); the
        workers' task and result files go to ``tasks/`` beside it.
    jobs : int
        How many notebooks run at once (at least one).
    previous_seconds : dict of str to float
        Execution time of each chapter's last run [s] (``ChapterCache.seconds()``): the
        longest start first. A chapter not in it starts last.
    finished : callable or None
        Called with each ``NotebookRun`` as it ends (None: nothing is called).
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    log_dir.mkdir(parents=True, exist_ok=True)
    task_dir = log_dir.parent / "tasks"  # beside the staging tree, not in it: Sphinx must not see these
    task_dir.mkdir(parents=True, exist_ok=True)
    order = sorted(stems, key=lambda stem: -previous_seconds.get(stem, 0.0))
    pending = list(order)
    running: dict[str, tuple[subprocess.Popen, Path, float]] = {}
    runs: dict[str, NotebookRun] = {}
    try:
        while pending or running:
            while pending and len(running) < max(1, jobs):
                stem = pending.pop(0)
                task = {
                    "source": str(notebooks_dir / f"{stem}.ipynb"),
                    "output": str(out_dir / f"{stem}.ipynb"),
                    "parameters": parameters.overrides(stem),
                    "cwd": str(out_dir),
                    "log": str(log_dir / f"{stem}.kernel-stderr.log"),
                    "result": str(task_dir / f"{stem}.result.json"),
                    "imports": str(task_dir / f"{stem}.imports.json"),
                }
                task_file = task_dir / f"{stem}.task.json"
                task_file.write_text(json.dumps(task, default=repr), encoding="utf-8")
                process = subprocess.Popen(
                    [sys.executable, "-m", "microscope_support.book.build", "--worker", str(task_file)],
                    **_own_session(),
                )
                running[stem] = (process, Path(task["result"]), time.perf_counter())
            time.sleep(0.1)
            for stem, (process, result_file, started) in list(running.items()):
                if process.poll() is None:
                    continue
                del running[stem]
                try:
                    result = json.loads(result_file.read_text(encoding="utf-8"))
                    run = NotebookRun(stem, float(result["seconds"]), result["error"])
                    with contextlib.suppress(OSError, ValueError):
                        run.modules = json.loads(Path(task_dir / f"{stem}.imports.json").read_text(encoding="utf-8"))
                except (OSError, ValueError, KeyError):
                    run = NotebookRun(
                        stem,
                        time.perf_counter() - started,
                        f"the worker process ended with exit code {process.returncode} without a result",
                    )
                runs[stem] = run
                _report_run(run)
                if finished is not None:
                    finished(run)
    finally:
        with signals_blocked():  # a second Ctrl-C must not cut the clean-up short
            for process, _, _ in running.values():
                stop_process_tree(process)
    return [runs[stem] for stem in stems]


def _report_run(run: NotebookRun) -> None:
    status = "ok" if run.error is None else "FAILED"
    print(f"  executed notebooks/{run.stem}.ipynb in {run.seconds:6.1f} s: {status}", flush=True)


# --------------------------------------------------------------------------- the executed copies


def _unique_cell_ids(notebook: nbformat.NotebookNode, stem: str) -> None:
    seen: set[str] = set()
    for index, cell in enumerate(notebook.cells):
        cell_id = cell.get("id")
        if not cell_id or cell_id in seen or not re.fullmatch(r"[A-Za-z0-9_-]{1,64}", cell_id):
            # the same id in every build: an unchanged chapter stays byte for byte the same,
            # and Sphinx does not read it again
            cell_id = f"{stem[:40]}-{index}"
            while cell_id in seen:
                cell_id += "x"
            cell["id"] = cell_id
        seen.add(cell_id)


def prepare_executed_notebook(path: Path, parameters: BuildParameters, stem: str) -> None:
    """Hide the parameter cells of an executed notebook and note non-default parameters.

    Parameters
    ----------
    path : Path
        The executed chapter notebook, rewritten in place.
    parameters : BuildParameters
        The build's validated parameters: the note on top lists those of ``stem`` that
        differ from the defaults (none: no note).
    stem : str
        The chapter the notebook is (``ch2_model``, ...); it also names the cells that have
        no valid, unique id.
    """
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        tags = cell.setdefault("metadata", {}).setdefault("tags", [])
        if any(tag in tags for tag in REMOVED_CELL_TAGS) and "remove-cell" not in tags:
            tags.append("remove-cell")
    note = render_override_note(parameters, stem)
    if note is not None:
        position = 1 if notebook.cells and notebook.cells[0].cell_type == "markdown" else 0
        cell = nbformat.v4.new_markdown_cell(note)
        cell["id"] = f"{stem[:40]}-parameters-note"
        notebook.cells.insert(position, cell)
    _unique_cell_ids(notebook, stem)
    nbformat.validate(notebook)
    nbformat.write(notebook, path)


def git_output(repo_root: Path, *arguments: str) -> str | None:
    """What ``git ARGUMENTS`` prints in ``repo_root`` (stripped), or None where it fails
    (outside a git checkout, no git).

    Parameters
    ----------
    repo_root : Path
        The folder git runs in.
    *arguments : str
        The git command and its arguments (``"rev-parse", "--short", "HEAD"``).
    """
    try:
        completed = subprocess.run(["git", *arguments], cwd=repo_root, capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return completed.stdout.strip() if completed.returncode == 0 else None


def git_commit(repo_root: Path = REPO_ROOT) -> str | None:
    """Short commit hash of ``repo_root`` (with '+ local changes' if the tree is dirty), or None."""
    commit = git_output(repo_root, "rev-parse", "--short", "HEAD")
    if commit is None:
        return None
    dirty = git_output(repo_root, "status", "--porcelain", "--untracked-files=no")
    return commit + (" + local changes" if dirty else "")


# --------------------------------------------------------------------------- what a chapter depends on


def _tree_files(root: Path, skip: tuple[str, ...] = ("__pycache__",)) -> list[Path]:
    """Every file below ``root``, sorted, without hidden ones, ``skip`` folders and compiled Python."""
    if not root.is_dir():
        return []
    return [
        path
        for path in sorted(root.rglob("*"))
        if path.is_file()
        and path.suffix not in (".pyc", ".pyo")
        and not any(part in skip or part.startswith(".") for part in path.relative_to(root).parts)
    ]


def _hash_tree(digest: hashlib._Hash, root: Path, skip: tuple[str, ...] = ("__pycache__",)) -> None:
    """Feed every file below ``root`` (relative path and bytes, sorted) into ``digest``."""
    if not root.exists():
        digest.update(f"<missing {root.name}>".encode())
        return
    for path in _tree_files(root, skip):
        digest.update(str(path.relative_to(root)).encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())


def environment_fingerprint() -> str:
    """Hash of the Python version and every installed distribution (name and version)."""
    from importlib import metadata

    names = sorted(
        {f"{dist.metadata['Name']}=={dist.version}" for dist in metadata.distributions() if dist.metadata["Name"]}
    )
    digest = hashlib.sha256(sys.version.encode())
    for name in names:
        digest.update(name.encode() + b"\n")
    return digest.hexdigest()


def shared_inputs_key(environment: str | None = None) -> str:
    """Hash of the whole package's source (every file of ``microscope_support``), the data
    folder in use and the installed packages: what the HTML build reads besides the
    chapters (the API pages, the Sphinx extensions and the generated pages come from the
    package). The chapters depend on less (:class:`ChapterInputs`).

    Parameters
    ----------
    environment : str or None
        The hash of the installed packages (:func:`environment_fingerprint`), if already
        taken; None takes it.
    """
    from microscope_support import data_files

    digest = hashlib.sha256(f"cache {CACHE_VERSION}\n".encode())
    _hash_tree(digest, PACKAGE_DIR)
    digest.update(b"data\0")
    _hash_tree(digest, data_files.data_dir())
    digest.update((environment_fingerprint() if environment is None else environment).encode())
    return digest.hexdigest()


@dataclass(frozen=True)
class ChapterInputs:
    """What a chapter's executed copy depends on, besides the package's modules its kernel
    imported (recorded by the run itself, :data:`IMPORTS_CELL_TAG`): its notebook, the
    parameters it runs with, the files of the data folder and the installed packages.

    Attributes
    ----------
    notebook : Path
        The chapter notebook (resolved).
    parameters : dict of str to Any
        The parameters it runs with that differ from its defaults (what papermill injects).
    data_files : tuple of Path
        Every file of the data folder in use (resolved, sorted).
    environment : str
        The hash of the Python version and installed packages (:func:`environment_fingerprint`).
    """

    notebook: Path
    parameters: dict[str, Any]
    data_files: tuple[Path, ...]
    environment: str

    @classmethod
    def of(cls, notebook: Path, parameters: dict[str, Any], environment: str | None = None) -> ChapterInputs:
        """The inputs of ``notebook`` run with ``parameters`` in this environment and data folder.

        Parameters
        ----------
        notebook : Path
            The chapter notebook.
        parameters : dict of str to Any
            The parameters it runs with that differ from its defaults
            (:meth:`BuildParameters.overrides`).
        environment : str or None
            The hash of the installed packages (:func:`environment_fingerprint`), if already
            taken; None takes it.
        """
        from microscope_support import data_files

        return cls(
            notebook.resolve(),
            parameters,
            tuple(path.resolve() for path in _tree_files(data_files.data_dir())),
            environment_fingerprint() if environment is None else environment,
        )


def chapter_task(stem: str, inputs: ChapterInputs, modules: list[Path] | tuple[Path, ...]):
    """The chapter as a :class:`doit.task.Task` for doit's dependency check: its files
    (``file_dep``: the notebook, the data, the package's ``modules`` it imports; compared by
    modification time, then by MD5) and, as a ``config_changed`` up-to-date check, its
    parameters, the installed packages and :data:`CACHE_VERSION`."""
    from doit.task import Task
    from doit.tools import config_changed

    config = {
        "parameters": json.dumps(inputs.parameters, sort_keys=True, default=repr),
        "environment": inputs.environment,
        "cache": CACHE_VERSION,
    }
    files = [inputs.notebook, *inputs.data_files, *modules]
    return Task(f"chapter:{stem}", None, file_dep=[str(path) for path in files], uptodate=[config_changed(config)])


def book_sources_key(source_root: Path, page: str, shared: str) -> str:
    """Hash of what the HTML is built from besides the executed chapters: the markdown
    pages and configuration of ``source_root``, the build-parameters page, MathJax and
    :func:`shared_inputs_key` (the package: the API pages, the Sphinx extensions). Taken
    before anything is copied, so that an edit during a build counts for the next one."""
    digest = hashlib.sha256(shared.encode())
    for name in ("_config.yml", "_toc.yml"):
        path = source_root / name
        digest.update(path.read_bytes() if path.is_file() else b"-")
    for folder in ("book", "examples", "explorer"):
        digest.update(folder.encode())
        _hash_tree(digest, source_root / folder, skip=("__pycache__", "_generated", "node_modules"))
    digest.update(page.encode())
    mathjax = source_root / "_vendor" / "mathjax" / "tex-mml-chtml.js"
    digest.update(str(mathjax.stat().st_size if mathjax.is_file() else 0).encode())
    return digest.hexdigest()


def book_key(chapter_copies: dict[str, Path], sources_key: str) -> str:
    """Hash of everything the HTML is built from: the executed chapters and :func:`book_sources_key`."""
    digest = hashlib.sha256(sources_key.encode())
    for stem, copy in sorted(chapter_copies.items()):
        digest.update(stem.encode() + b"\0" + hashlib.sha256(copy.read_bytes()).digest())
    return digest.hexdigest()


def _mtime(path: str | Path) -> float:
    try:
        return os.stat(path).st_mtime
    except OSError:
        return float("inf")  # gone: as good as changed


class ChapterCache:
    """The executed copies of the chapters under ``build_dir/cache`` and what says they are
    up to date.

    ``<stem>.ipynb`` is the last successful run of a chapter and ``<stem>.json`` its
    execution time; doit's dependency database ``doit-db.json`` holds, per chapter, the
    signatures of the files it depended on (:func:`chapter_task`), the digest of its
    parameters and environment, and (as the task's saved values) the package's modules its
    kernel imported. A chapter is reused when doit finds that task up to date; the next
    check is keyed on exactly the modules the last run imported, so an edit of a module no
    chapter imports re-runs none.

    Parameters
    ----------
    build_dir : Path
        The build's ``_build`` folder; the cache is its ``cache/`` (created when first used).
    """

    DB_NAME = "doit-db.json"

    def __init__(self, build_dir: Path):
        self.folder = build_dir / "cache"
        self._dependency: Any = None

    def _db(self):
        from doit.dependency import DatabaseException, Dependency, JsonDB

        if self._dependency is None:
            self.folder.mkdir(parents=True, exist_ok=True)
            path = self.folder / self.DB_NAME
            try:
                self._dependency = Dependency(JsonDB, str(path))
            except DatabaseException:  # cut short (power loss while writing): every chapter runs again
                path.unlink()
                self._dependency = Dependency(JsonDB, str(path))
        return self._dependency

    def _save(self) -> None:
        with signals_blocked():
            self._db().backend.dump()

    def modules(self, stem: str) -> list[Path] | None:
        """The package's source files the last successful run of ``stem`` imported (None if unknown).

        Parameters
        ----------
        stem : str
            The chapter (``ch2_model``, ...).
        """
        values = self._db().get_values(f"chapter:{stem}")
        return [Path(file) for file in values["modules"]] if "modules" in values else None

    def lookup(self, stem: str, inputs: ChapterInputs) -> Path | None:
        """The cached executed copy of ``stem`` if nothing it depends on changed, else None.

        Parameters
        ----------
        stem : str
            The chapter (``ch2_model``, ...).
        inputs : ChapterInputs
            What it depends on now, besides the modules its last run imported.
        """
        copy = self.folder / f"{stem}.ipynb"
        modules = self.modules(stem)
        if modules is None or not copy.is_file() or not all(module.is_file() for module in modules):
            return None
        task = chapter_task(stem, inputs, modules)
        return copy if self._db().get_status(task, {task.name: task}).status == "up-to-date" else None

    def seconds(self) -> dict[str, float]:
        found = {}
        for meta in self.folder.glob("*.json"):
            with contextlib.suppress(OSError, ValueError, KeyError, TypeError):
                found[meta.stem] = float(json.loads(meta.read_text(encoding="utf-8"))["seconds"])
        return found

    def store(
        self,
        stem: str,
        inputs: ChapterInputs,
        executed: Path,
        seconds: float,
        modules: list[str] | None,
        since: float | None = None,
    ) -> None:
        """Keep ``executed`` as the copy of ``stem``, up to date for ``inputs`` and ``modules``
        (None: the run did not say what it imported; then every module of the package counts).
        With ``since`` (the time the run started), nothing is kept if one of those files was
        modified after it.

        Parameters
        ----------
        stem : str
            The chapter (``ch2_model``, ...).
        inputs : ChapterInputs
            What the run depended on, besides the modules it imported.
        executed : Path
            The executed copy of the successful run (copied, not moved).
        seconds : float
            Its execution time [s] (the next build starts the longest chapters first).
        modules : list of str or None
            The package's source files its kernel imported (paths); None: not recorded.
        since : float or None
            The time the run started [s since the epoch, ``time.time()``]; None: the files'
            modification times are not compared.
        """
        imported = [Path(file) for file in modules] if modules is not None else _tree_files(PACKAGE_DIR)
        task = chapter_task(stem, inputs, imported)
        self._db().remove_success(task)  # the copy and its record change together: none for a half-replaced copy
        self._save()
        edited = [path for path in task.file_dep if since is not None and _mtime(path) > since]
        if edited:  # doit would record the edited state for a run that read the one before
            print(f"  not cached notebooks/{stem}.ipynb: {edited[0]} changed while it ran", flush=True)
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        meta = self.folder / f"{stem}.json"
        meta.unlink(missing_ok=True)
        tmp = self.folder / f".{stem}.{os.getpid()}.tmp"
        shutil.copy2(executed, tmp)
        os.replace(tmp, self.folder / f"{stem}.ipynb")
        tmp.write_text(json.dumps({"seconds": seconds, "stored": time.time()}), encoding="utf-8")
        os.replace(tmp, meta)
        self._db().get_status(task, {task.name: task})  # doit's order: the check (it digests the parameters) ...
        task.values = {"modules": [str(path) for path in imported]}
        task.save_extra_values()  # ... then, after the run, the values to keep (that digest)
        self._db().save_success(task)
        self._save()


# --------------------------------------------------------------------------- the lock and the swap


@contextlib.contextmanager
def build_lock(build_dir: Path, wait: bool = True) -> Iterator[None]:
    """Hold the build lock of ``build_dir``: an OS file lock on ``.build.flock``
    (:class:`filelock.FileLock`; the OS releases it when the holder dies, so a crashed build
    never leaves a stale lock), with the holder's pid and start time in ``.build.lock``
    (apart from the lock file, which a waiting build may open and truncate).

    Parameters
    ----------
    build_dir : Path
        The build's ``_build`` folder (created) that holds the lock.
    wait : bool
        Whether to wait for a build that holds the lock (printing that it waits) rather
        than refuse at once.

    Raises
    ------
    BuildLocked
        If another build holds it and ``wait`` is false.
    """
    from filelock import FileLock, Timeout

    build_dir.mkdir(parents=True, exist_ok=True)
    holder_file = build_dir / ".build.lock"
    lock = FileLock(build_dir / ".build.flock")
    try:
        lock.acquire(timeout=0)
    except Timeout:
        holder = (holder_file.read_text(encoding="utf-8").strip() if holder_file.is_file() else "") or "another process"
        if not wait:
            raise BuildLocked(
                f"another book build is running in {build_dir.parent} ({holder}); "
                "wait for it to finish, or run again without --no-wait to wait for it"
            ) from None
        print(f"Waiting for the book build already running in {build_dir.parent} ({holder}) ...", flush=True)
        lock.acquire(poll_interval=0.5)
    try:
        holder_file.write_text(f"pid {os.getpid()}, started {time.strftime('%Y-%m-%d %H:%M:%S')}", encoding="utf-8")
        yield
    finally:
        with contextlib.suppress(OSError):
            holder_file.write_text("", encoding="utf-8")
        lock.release()


def recover(build_dir: Path) -> None:
    """Undo what an abruptly killed build (SIGKILL, power loss) may have left: a published
    folder moved aside but not replaced is moved back; work folders are removed.
    Called with the build lock held, so no other build is using them.

    Parameters
    ----------
    build_dir : Path
        The build's ``_build`` folder.
    """
    previous = build_dir / ".previous"
    for name in PUBLISHED:
        if not (build_dir / name).exists() and (previous / name).exists():
            os.replace(previous / name, build_dir / name)
    shutil.rmtree(previous, ignore_errors=True)
    for work in build_dir.glob(".work-*"):
        shutil.rmtree(work, ignore_errors=True)


def publish(work: Path, build_dir: Path, files: dict[str, Path]) -> None:
    """Move a complete build from ``work`` into ``build_dir``: the folders ``work/<name>``
    for ``name`` in :data:`PUBLISHED` and the ``files`` (target name -> source), with
    SIGINT/SIGTERM blocked, so an interrupt leaves either the old book or the new one.

    Parameters
    ----------
    work : Path
        The private work folder of the complete build.
    build_dir : Path
        The build's ``_build`` folder, where the published book is replaced.
    files : dict of str to Path
        The files to move into ``build_dir``: its name there -> the file (moved, not copied).
    """
    previous = build_dir / ".previous"
    shutil.rmtree(previous, ignore_errors=True)
    previous.mkdir(parents=True)
    with signals_blocked():
        for name in PUBLISHED:
            if (build_dir / name).exists():
                os.replace(build_dir / name, previous / name)
            if (work / name).exists():
                os.replace(work / name, build_dir / name)
        for name, source in files.items():
            os.replace(source, build_dir / name)
    shutil.rmtree(previous, ignore_errors=True)


# --------------------------------------------------------------------------- staging and HTML


def make_staging_tree(staging: Path, source_root: Path = REPO_ROOT) -> None:
    """Fresh staging tree: _config.yml, _toc.yml, book/, examples/, the vendored MathJax and
    the design explorer's scripts (:func:`microscope_support.book.explorer.write_explorer`).

    Parameters
    ----------
    staging : Path
        The staging tree to write (removed first if it exists).
    source_root : Path
        The folder of the book's sources: ``_config.yml``, ``_toc.yml``, ``book/``,
        ``examples/`` and ``_vendor/``.

    Raises
    ------
    FileNotFoundError
        If ``_config.yml`` uses the vendored MathJax and it is not there (``make mathjax``).
    """
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir(parents=True)
    for name in ("_config.yml", "_toc.yml"):
        shutil.copy2(source_root / name, staging / name)
    shutil.copytree(source_root / "book", staging / "book", ignore=shutil.ignore_patterns("_generated", ".*"))
    if (source_root / "examples").is_dir():
        shutil.copytree(source_root / "examples", staging / "examples")  # shown by book/rerun.md
    config = (source_root / "_config.yml").read_text(encoding="utf-8")
    if "_vendor" in config:
        mathjax = source_root / "_vendor" / "mathjax" / "tex-mml-chtml.js"
        if not mathjax.is_file():
            raise FileNotFoundError(f"{mathjax} is missing: run `make mathjax` (or `make book`) to vendor MathJax")
        (staging / "_vendor").symlink_to(source_root / "_vendor", target_is_directory=True)
    if (staging / "book" / "explorer.md").is_file():
        # the design explorer's scripts (the model generated from the derivation, ml-matrix):
        # book/_static is a static path, so they are served as _static/explorer/
        from microscope_support.book.explorer import write_explorer

        write_explorer(staging / "book" / "_static" / "explorer")


#: A value pasted from another notebook (``{glue:text}`path::name```, ``{glue:figure} path::name``):
#: myst-nb reads the other notebook's values when it writes the page, so Sphinx does not
#: know that the page depends on that notebook.
_CROSS_GLUE = re.compile(r"\{glue(?::[a-z]+)?\}(?:`|\s+)([^`\s]+?)::")


def _remove(path: Path) -> None:
    if path.is_symlink() or path.is_file():
        path.unlink()
    elif path.is_dir():
        shutil.rmtree(path)


def sync_tree(source: Path, target: Path) -> list[str]:
    """Make ``target`` a copy of ``source``, writing only the files (and symbolic links)
    that differ and removing those ``source`` does not have; returns the relative paths
    written or removed. Files left alone keep their modification time, so that Sphinx
    reads again only the pages that changed.

    Parameters
    ----------
    source : Path
        The tree to copy (symbolic links are copied as links).
    target : Path
        The copy to bring up to date (created).
    """
    changed: list[str] = []
    seen: set[Path] = set()
    target.mkdir(parents=True, exist_ok=True)
    for folder, dirs, files in os.walk(source):
        relative = Path(folder).relative_to(source)
        links = [name for name in dirs if (Path(folder) / name).is_symlink()]
        dirs[:] = [name for name in dirs if name not in links]
        for name in dirs:
            seen.add(relative / name)
            if not (target / relative / name).is_dir() or (target / relative / name).is_symlink():
                _remove(target / relative / name)
                (target / relative / name).mkdir()
        for name in files + links:
            seen.add(relative / name)
            here, there = Path(folder) / name, target / relative / name
            if here.is_symlink():
                if there.is_symlink() and os.readlink(there) == os.readlink(here):
                    continue
                _remove(there)
                there.symlink_to(os.readlink(here), target_is_directory=here.is_dir())
            elif there.is_file() and not there.is_symlink() and filecmp.cmp(here, there, shallow=False):
                continue
            else:
                _remove(there)
                shutil.copyfile(here, there)  # a new modification time: newer than Sphinx's last reading
            changed.append(str(relative / name))
    for folder, dirs, files in os.walk(target, topdown=False):
        relative = Path(folder).relative_to(target)
        for name in files + dirs:
            if relative / name not in seen:
                _remove(target / relative / name)
                changed.append(str(relative / name))
    return changed


def _touch_cross_glue_pages(tree: Path, changed: list[str]) -> list[str]:
    """Mark for reading (a new modification time) the markdown pages of ``tree`` that paste
    values from a notebook among ``changed``; returns them."""
    notebooks = {Path(name).stem for name in changed if name.endswith(".ipynb")}
    touched = []
    if notebooks:
        for page in tree.rglob("*.md"):
            with contextlib.suppress(OSError, UnicodeDecodeError):
                sources = {
                    Path(match.group(1)).stem for match in _CROSS_GLUE.finditer(page.read_text(encoding="utf-8"))
                }
                if sources & notebooks:
                    os.utime(page)
                    touched.append(str(page.relative_to(tree)))
    return touched


def jupyter_book_build(
    source: Path,
    output_root: Path,
    log: Path,
    options: tuple[str, ...] = (),
    env: dict[str, str] | None = None,
    timeout_s: float | None = None,
) -> tuple[int, list[str], float, str]:
    """Run ``jupyter-book build SOURCE --path-output OUTPUT_ROOT OPTIONS -W -n --keep-going``
    (Sphinx on every core: :mod:`microscope_support.book.sphinx_parallel`) in a session of
    its own, stopped with everything it started if the build is interrupted; returns (exit
    code, warning lines, seconds, output). The output (without terminal colours) goes to ``log``.

    The HTML build (``output_root/_build/html``, reading again only what changed since the
    last build: Sphinx's environment is in ``output_root/_build/.doctrees``) and the PDF
    (:mod:`microscope_support.book.pdf`) run it.

    Parameters
    ----------
    source : Path
        The book's source tree (``_config.yml``, ``_toc.yml``, the pages and the executed
        chapters).
    output_root : Path
        The folder that receives ``_build/`` (jupyter-book's ``--path-output``).
    log : Path
        The file the build's output is written to.
    options : tuple of str
        Further options of ``jupyter-book build`` (e.g. ``("--builder", "pdflatex")``).
    env : dict of str to str or None
        The environment the build runs in; None: this process's.
    timeout_s : float or None
        Wall-clock time the build may take [s]; None: no limit.

    Raises
    ------
    subprocess.TimeoutExpired
        If it takes longer than ``timeout_s`` (then it is stopped).
    """
    command = [
        sys.executable,
        "-m",
        "microscope_support.book.sphinx_parallel",
        "build",
        str(source),
        "--path-output",
        str(output_root),
        *options,
        "-W",
        "-n",
        "--keep-going",
    ]
    start = time.perf_counter()
    process = subprocess.Popen(
        command,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
        **_own_session(),
    )
    try:
        output, _ = process.communicate(timeout=timeout_s)
    finally:
        with signals_blocked():
            stop_process_tree(process)
    seconds = time.perf_counter() - start
    output = re.sub(r"\x1b\[[0-9;]*m", "", output or "")  # no terminal colours
    log.write_text(output, encoding="utf-8")
    warnings = [line for line in output.splitlines() if re.search(r"\b(WARNING|ERROR)\b", line)]
    return process.returncode, warnings, seconds, output


def _pages_read(log: Path) -> str | None:
    """Sphinx's count of the pages it read again ("0 added, 1 changed, 0 removed"), from its log."""
    with contextlib.suppress(OSError):
        match = re.search(
            r"updating environment: (?:\[[^\]]*\] )?(\d+ added, \d+ changed, \d+ removed)", log.read_text()
        )
        return match.group(1) if match else None
    return None


def write_generated_pages(staging: Path) -> None:
    """What the build writes from the executed chapters into the staging tree: each book
    table's data (CSV) and the design explorer's order of its inputs (the Sobol rankings of
    chapter 4). (Their inputs are the chapters' outputs and the package, both in the
    chapters' content hashes.)"""
    from microscope_support.book.tables import write_table_data

    write_table_data(sorted((staging / "notebooks").glob("*.ipynb")), staging / "book" / "_static")
    explorer_dir = staging / "book" / "_static" / "explorer"
    if explorer_dir.is_dir():
        from microscope_support.book.explorer import SOBOL_CHAPTER, add_influence

        add_influence(explorer_dir, staging / "notebooks" / f"{SOBOL_CHAPTER}.ipynb")


def print_timings(
    runs: list[NotebookRun], html_seconds: float | None, total_seconds: float, pages_read: str | None = None
) -> None:
    width = max([len(f"notebooks/{run.stem}.ipynb") for run in runs] + [24])
    print()
    print(f"{'step':<{width}}  {'seconds':>8}  status")
    print(f"{'-' * width}  {'-' * 8}  ------")
    for run in runs:
        status = "reused" if run.reused else ("ok" if run.error is None else "FAILED")
        print(f"{'notebooks/' + run.stem + '.ipynb':<{width}}  {run.seconds:8.1f}  {status}")
    if html_seconds is not None:
        read = f"  pages read: {pages_read}" if pages_read else ""
        print(f"{'jupyter-book build':<{width}}  {html_seconds:8.1f}{read}")
    print(f"{'total (wall clock)':<{width}}  {total_seconds:8.1f}")


# --------------------------------------------------------------------------- the build


def _published_report(build_dir: Path) -> dict[str, Any]:
    try:
        return json.loads((build_dir / "book-build-report.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _package_relative(file: str | Path) -> str:
    """``microscope_support/damper/robust.py`` for any path of a package file (checkout or copy)."""
    parts = Path(file).parts
    return (
        "/".join(parts[len(parts) - 1 - parts[::-1].index("microscope_support") :])
        if "microscope_support" in parts
        else str(file)
    )


def _keep_failed(build_dir: Path, report: dict[str, Any], files: list[Path]) -> Path:
    """Move ``files`` (those that exist: a failed chapter's executed copy, the HTML build's
    log) and the build's ``report`` into ``build_dir/failed``; returns that folder."""
    failed_dir = build_dir / "failed"
    failed_dir.mkdir(parents=True, exist_ok=True)
    for file in files:
        if file.is_file():
            os.replace(file, failed_dir / file.name)
    (failed_dir / "book-build-report.json").write_text(json.dumps(report, indent=2, default=repr))
    return failed_dir


def build(
    parameters: BuildParameters,
    stems: list[str],
    build_root: Path,
    source_root: Path = REPO_ROOT,
    jobs: int = 2,
    force: bool = False,
    start: float | None = None,
) -> int:
    """Steps 3-6 with the build lock held; returns the exit code (0 or 1).

    Parameters
    ----------
    parameters : BuildParameters
        The validated parameters of the build (:func:`validate`).
    stems : list of str
        The chapters of the book, in book order (:func:`validate`).
    build_root : Path
        The folder that receives ``_build/``.
    source_root : Path
        The folder of the book's sources: ``_toc.yml``, ``_config.yml``, ``book/`` and
        ``notebooks/``.
    jobs : int
        How many notebooks run at once.
    force : bool
        Re-execute every chapter and build the HTML afresh, reusing nothing.
    start : float or None
        When the build started [s, ``time.perf_counter()``], for the total time printed;
        None: now.
    """
    start = time.perf_counter() if start is None else start
    build_dir = build_root / "_build"
    recover(build_dir)
    if force:  # nothing reused: Sphinx starts afresh too
        shutil.rmtree(build_dir / "sphinx", ignore_errors=True)
    cache = ChapterCache(build_dir)
    environment = environment_fingerprint()
    notebooks_dir = source_root / "notebooks"
    inputs = {
        stem: ChapterInputs.of(notebooks_dir / f"{stem}.ipynb", parameters.overrides(stem), environment)
        for stem in stems
    }
    cached = {stem: None if force else cache.lookup(stem, inputs[stem]) for stem in stems}
    titles = {stem: notebook_title(notebooks_dir / f"{stem}.ipynb") for stem in stems}
    page = render_build_parameters_page(parameters, titles, git_commit(source_root))
    sources = book_sources_key(source_root, page, shared_inputs_key(environment))
    reused = [stem for stem in stems if cached[stem] is not None]
    for stem in reused:
        print(
            f"  reused notebooks/{stem}.ipynb: unchanged since its last run (same notebook, parameters, data, "
            "installed packages and imported modules)",
            flush=True,
        )
    if len(reused) == len(stems) and (build_dir / "html" / "index.html").is_file():
        key = book_key({stem: copy for stem, copy in cached.items() if copy is not None}, sources)
        if _published_report(build_dir).get("book_key") == key:
            print("Nothing changed since the last build: every chapter and the HTML are reused.")
            print(f"\nThe book is in {build_dir / 'html' / 'index.html'}")
            return 0

    work = build_dir / f".work-{os.getpid()}-{int(time.time())}"
    try:
        return _build_in(
            work, parameters, stems, build_dir, source_root, jobs, cache, inputs, cached, page, sources, start
        )
    finally:
        with signals_blocked():
            shutil.rmtree(work, ignore_errors=True)


def _build_in(
    work: Path,
    parameters: BuildParameters,
    stems: list[str],
    build_dir: Path,
    source_root: Path,
    jobs: int,
    cache: ChapterCache,
    inputs: dict[str, ChapterInputs],
    cached: dict[str, Path | None],
    page: str,
    sources: str,
    start: float,
) -> int:
    staging = work / "src"
    make_staging_tree(staging, source_root)
    executed_dir = staging / "notebooks"
    executed_dir.mkdir(parents=True, exist_ok=True)
    for stem, copy in cached.items():
        if copy is not None:
            shutil.copy2(copy, executed_dir / f"{stem}.ipynb")
    to_run = [stem for stem in stems if cached[stem] is None]
    if to_run:
        print(f"Executing {len(to_run)} chapter notebook(s) into {executed_dir} ({jobs} at a time)", flush=True)
    runs_by_stem = {
        stem: NotebookRun(stem, 0.0, None, reused=True, modules=[str(file) for file in cache.modules(stem) or []])
        for stem in stems
        if cached[stem] is not None
    }
    started = time.time()

    def keep(run: NotebookRun) -> None:
        if run.error is None:
            executed = executed_dir / f"{run.stem}.ipynb"
            cache.store(run.stem, inputs[run.stem], executed, run.seconds, run.modules, since=started)

    for run in execute_notebooks(
        to_run, parameters, source_root / "notebooks", executed_dir, work / "logs", jobs, cache.seconds(), keep
    ):
        runs_by_stem[run.stem] = run
    runs = [runs_by_stem[stem] for stem in stems]
    report: dict[str, Any] = {
        "params_file": str(parameters.params_file) if parameters.params_file else None,
        "design_overrides": parameters.design_overrides,
        "design_warnings": parameters.design_warnings,
        "parameters": parameters.notebooks,
        "notebooks": [asdict(run) for run in runs],
        "chapter_modules": {
            run.stem: sorted({_package_relative(file) for file in run.modules})
            for run in runs
            if run.modules is not None
        },
        "book_key": None,
        "html": None,
    }
    failures = [run for run in runs if run.error is not None]
    if failures:
        failed_dir = _keep_failed(build_dir, report, [executed_dir / f"{run.stem}.ipynb" for run in failures])
        for run in failures:
            print(
                f"Notebook notebooks/{run.stem}.ipynb failed: {run.error}\n"
                f"  (executed copy with the traceback: {failed_dir / (run.stem + '.ipynb')})",
                file=sys.stderr,
            )
        print_timings(runs, None, time.perf_counter() - start)
        print(f"\nThe previous book, if any, is unchanged in {build_dir / 'html'}.", file=sys.stderr)
        return 1
    # the executed copies as run or reused (a run not cached, because a file it read was
    # edited while it ran, has no copy in the cache, or an older one)
    report["book_key"] = book_key({stem: executed_dir / f"{stem}.ipynb" for stem in stems}, sources)

    for stem in stems:
        prepare_executed_notebook(executed_dir / f"{stem}.ipynb", parameters, stem)
    (staging / "book" / "build-parameters.md").write_text(page, encoding="utf-8")
    write_generated_pages(staging)

    # Sphinx's own incremental build: the tree it reads and its environment are kept in
    # build_dir/sphinx between builds; only the pages whose files changed are read again.
    # A build that failed or was cut short there leaves the marker, and the next one starts afresh.
    sphinx = build_dir / "sphinx"
    incomplete = sphinx / ".incomplete"
    if incomplete.exists():
        shutil.rmtree(sphinx)
    sphinx.mkdir(parents=True, exist_ok=True)
    incomplete.write_text("an HTML build is running or failed here; the next build starts afresh\n")
    changed = sync_tree(staging, sphinx / "src")
    _touch_cross_glue_pages(sphinx / "src", changed)

    print("Building the HTML with jupyter-book (-W -n --keep-going)", flush=True)
    log = work / "jupyter-book-build.log"
    returncode, warnings, html_seconds, output = jupyter_book_build(sphinx / "src", sphinx, log)
    if returncode != 0 or warnings:
        print(output[-20000:], file=sys.stderr)
    report["html"] = {"returncode": returncode, "warnings": warnings, "seconds": html_seconds, "read": _pages_read(log)}
    print_timings(runs, html_seconds, time.perf_counter() - start, report["html"]["read"])
    built = sphinx / "_build" / "html"
    if returncode != 0 or warnings or not (built / "index.html").is_file():
        failed_dir = _keep_failed(build_dir, report, [log])
        print(
            f"\nThe HTML build failed with {len(warnings)} warning(s)/error(s) (log: {failed_dir / log.name}):",
            file=sys.stderr,
        )
        for line in warnings:
            print(f"  {line}", file=sys.stderr)
        print(f"The previous book, if any, is unchanged in {build_dir / 'html'}.", file=sys.stderr)
        return 1

    incomplete.unlink()  # Sphinx's state is complete: the next build starts from it
    shutil.copytree(built, work / "html", symlinks=True)  # a copy: the next build updates Sphinx's in place
    report_file = work / "book-build-report.json"
    report_file.write_text(json.dumps(report, indent=2, default=repr))
    publish(work, build_dir, {"book-build-report.json": report_file, "jupyter-book-build.log": log})
    shutil.rmtree(build_dir / "failed", ignore_errors=True)
    print(f"\nThe book is in {build_dir / 'html' / 'index.html'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module's docstring); returns the exit code.

    Parameters
    ----------
    argv : list of str or None
        The command-line arguments, without the program's name; None: ``sys.argv[1:]``.
    """
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--worker"]:
        return _worker_main(argv[1])
    parser = argparse.ArgumentParser(
        prog="python -m microscope_support.book.build",
        description=__doc__.split("\n")[0],
        epilog="Exit codes: 0 built or up to date, 1 a chapter or the HTML failed (or the build lock is taken, "
        "with --no-wait), 2 bad parameters, 130/143 interrupted (SIGINT/SIGTERM).",
    )
    parser.add_argument("--params", type=Path, help="YAML file of parameter overrides (see book/rerun.md)")
    parser.add_argument(
        "--build-root", type=Path, default=REPO_ROOT, help="directory that receives _build/ (default: the repository)"
    )
    parser.add_argument(
        "--source-root",
        type=Path,
        default=REPO_ROOT,
        help="directory with _toc.yml, _config.yml, book/ and notebooks/ (default: the repository)",
    )
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), help="notebooks executed at once")
    parser.add_argument("--check-only", action="store_true", help="validate the parameters and stop (exit 0 or 2)")
    parser.add_argument(
        "--no-wait",
        action="store_true",
        help="refuse at once (exit 1) if another build is running in the same build root",
    )
    parser.add_argument(
        "--force", action="store_true", help="re-execute every chapter and build the HTML afresh, reusing nothing"
    )
    args = parser.parse_args(argv)
    start = time.perf_counter()
    source_root = args.source_root.resolve()
    build_root = args.build_root.resolve()

    # 1. validate every parameter before anything runs
    try:
        stems, parameters = validate(args.params, source_root)
    except BuildParameterError as error:
        where = f" in {args.params}" if args.params else ""
        print(f"Bad build parameters{where}; no notebook was executed:", file=sys.stderr)
        for message in error.messages:
            print(f"  - {message}", file=sys.stderr)
        return 2
    for message in parameters.design_warnings:
        print(f"Warning: {message}", file=sys.stderr)
    if args.check_only:
        where = f"{args.params}" if args.params else "The defaults"
        print(f"{where}: valid for the {len(stems)} chapters ({', '.join(stems)}).")
        return 0

    interrupted: BuildInterrupted | None = None
    try:
        with interrupts_raise():
            with build_lock(build_root / "_build", wait=not args.no_wait):
                return build(parameters, stems, build_root, source_root, args.jobs, args.force, start)
    except BuildLocked as error:
        print(f"Not building: {error}", file=sys.stderr)
        return 1
    except BuildInterrupted as error:
        interrupted = error
    print(
        f"\nBuild interrupted by {interrupted}: the workers and kernels were stopped; "
        f"the previous book, if any, is unchanged in {build_root / '_build' / 'html'}.",
        file=sys.stderr,
    )
    return 128 + interrupted.signum


if __name__ == "__main__":
    sys.exit(main())
