"""Helpers of the book tests: run the real build script, share one small build per session.

``small_book(tmp_root)`` builds the book once per test session (once for all pytest-xdist workers) through
``microscope_support.book.build`` with the smoke parameters of tests/notebook_cases.py; the book
build, smoke and browser tests all read that one build.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from microscope_support.book import results
from tests.notebook_cases import NOTEBOOK_CASES, Glued

REPO_ROOT = Path(__file__).resolve().parents[1]
BUILD_MODULE = "microscope_support.book.build"
#: Seconds the small book build may take before the test fails.
SMALL_BUILD_TIMEOUT_S = 1500


@dataclass(frozen=True)
class BookBuild:
    """One run of microscope_support.book.build."""

    returncode: int
    stdout: str
    stderr: str
    build_root: Path

    @property
    def build_dir(self) -> Path:
        return self.build_root / "_build"

    @property
    def html_dir(self) -> Path:
        return self.build_dir / "html"

    @property
    def executed_dir(self) -> Path:
        return self.build_dir / "src" / "notebooks"

    def report(self) -> dict[str, Any]:
        return json.loads((self.build_dir / "book-build-report.json").read_text())


def run_build(
    build_root: Path,
    params: dict[str, Any] | None = None,
    params_text: str | None = None,
    timeout_s: float = SMALL_BUILD_TIMEOUT_S,
) -> BookBuild:
    """Run the real build script into ``build_root/_build`` with a PARAMS file made of ``params``."""
    build_root.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", BUILD_MODULE, "--build-root", str(build_root)]
    if params is not None or params_text is not None:
        params_file = build_root / "params.yaml"
        params_file.write_text(params_text if params_text is not None else yaml.safe_dump(params))
        command += ["--params", str(params_file)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO_ROOT)
    try:
        stdout, stderr = process.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        process.terminate()  # SIGTERM: the build stops its workers and kernels itself
        try:
            process.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
        raise
    return BookBuild(process.returncode, stdout, stderr, build_root)


def smoke_params_document() -> dict[str, Any]:
    """PARAMS document with the smoke parameters of every chapter (tests/notebook_cases.py)."""
    return {
        "notebooks": {
            stem: dict(case.smoke_parameters) for stem, case in NOTEBOOK_CASES.items() if case.smoke_parameters
        }
    }


_SMALL_BOOK: dict[str, BookBuild] = {}


def small_book(tmp_root: Path) -> BookBuild:
    """The small book of this test session (built on first use under ``tmp_root``).

    ``BOOK_TEST_BUILD_ROOT`` names the build root of a small book built already (with the
    smoke parameters, ``python -m microscope_support.book.build --build-root ROOT --params
    ...``): the tests then read that build instead of making their own (a check of one change
    without a second build of minutes; the build's own output is then not available)."""
    reuse = os.environ.get("BOOK_TEST_BUILD_ROOT")
    if reuse and "build" not in _SMALL_BOOK:
        root = Path(reuse)
        if not (root / "_build" / "html").is_dir():
            raise FileNotFoundError(f"BOOK_TEST_BUILD_ROOT={reuse}: no built book in {root / '_build' / 'html'}")
        _SMALL_BOOK["build"] = BookBuild(0, "", "", root)
    if "build" not in _SMALL_BOOK:
        _SMALL_BOOK["build"] = _shared_small_book(tmp_root)
    return _SMALL_BOOK["build"]


def _shared_small_book(tmp_root: Path) -> BookBuild:
    """The small book, built once for the whole test session: under pytest-xdist each
    worker process asks for it, the first builds it in the session's shared temporary
    folder (the parent of the workers' own) and the others wait for it (a file lock) and
    read its result."""
    from filelock import FileLock

    shared = tmp_root.parent if os.environ.get("PYTEST_XDIST_WORKER") else tmp_root
    root, result = shared / "small-book", shared / "small-book.json"
    with FileLock(shared / "small-book.lock"):
        if result.is_file():
            stored = json.loads(result.read_text(encoding="utf-8"))
            return BookBuild(stored["returncode"], stored["stdout"], stored["stderr"], root)
        build = run_build(root, smoke_params_document())
        stored = {"returncode": build.returncode, "stdout": build.stdout, "stderr": build.stderr}
        result.write_text(json.dumps(stored), encoding="utf-8")
        return build


def toc_files() -> list[str]:
    """Every file of _toc.yml (without extension), root first."""
    toc = yaml.safe_load((REPO_ROOT / "_toc.yml").read_text())
    files = [toc["root"]]

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            if "file" in node:
                files.append(node["file"])
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk(toc.get("parts", toc.get("chapters", [])))
    return files


def toc_notebook_stems() -> list[str]:
    """Stems of the chapter notebooks of _toc.yml."""
    return [Path(f).name for f in toc_files() if f.startswith("notebooks/")]


def read_glued_values(path: Path) -> dict[str, Any]:
    """Values glued in the executed notebook at ``path``: the package's reader
    (:func:`microscope_support.book.results.read_glued_values`), with figures and tables as
    :class:`notebook_cases.Glued` (the type the chapter checks expect)."""
    values = results.read_glued_values(path)
    return {
        name: Glued(value.name, value.mime_types, value.text)
        if isinstance(value, results.Glued) and Glued is not results.Glued
        else value
        for name, value in values.items()
    }


def notebook_without_check(stem: str, folder: Path) -> Path:
    """A copy of the chapter notebook ``stem`` in ``folder`` without its parameter-check cell.

    For designs the check refuses on purpose (beyond the linear range of the model, see
    ``microscope_support.validity.design_problems``): run without the check, every cell of the chapter
    must still complete and say in words what has no answer (issue 13)."""
    import nbformat

    notebook = nbformat.read(REPO_ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
    notebook.cells = [c for c in notebook.cells if "check_notebook_parameters(" not in c.source]
    path = folder / f"{stem}-unchecked.ipynb"
    nbformat.write(notebook, path)
    return path
