"""Helpers of the book tests: run the real build script, share one small build per session.

``small_book(tmp_root)`` builds the book once per test session through
``microscope_support.book.build`` with the smoke parameters of tests/notebook_cases.py; the book
build, smoke and browser tests all read that one build.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import nbformat
import yaml

from tests.notebook_cases import NOTEBOOK_CASES, Glued

REPO_ROOT = Path(__file__).resolve().parents[1]
BUILD_MODULE = "microscope_support.book.build"
#: Seconds the small book build may take before the test fails.
SMALL_BUILD_TIMEOUT_S = 600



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


def run_build(build_root: Path, params: dict[str, Any] | None = None, params_text: str | None = None,
              timeout_s: float = SMALL_BUILD_TIMEOUT_S) -> BookBuild:
    """Run the real build script into ``build_root/_build`` with a PARAMS file made of ``params``."""
    build_root.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", BUILD_MODULE, "--build-root", str(build_root)]
    if params is not None or params_text is not None:
        params_file = build_root / "params.yaml"
        params_file.write_text(params_text if params_text is not None else yaml.safe_dump(params))
        command += ["--params", str(params_file)]
    completed = subprocess.run(command, capture_output=True, text=True, cwd=REPO_ROOT, timeout=timeout_s)
    return BookBuild(completed.returncode, completed.stdout, completed.stderr, build_root)


def smoke_params_document() -> dict[str, Any]:
    """PARAMS document with the smoke parameters of every chapter (tests/notebook_cases.py)."""
    return {"notebooks": {stem: dict(case.smoke_parameters) for stem, case in NOTEBOOK_CASES.items() if case.smoke_parameters}}


_SMALL_BOOK: dict[str, BookBuild] = {}


def small_book(tmp_root: Path) -> BookBuild:
    """The small book of this test session (built on first use under ``tmp_root``)."""
    if "build" not in _SMALL_BOOK:
        _SMALL_BOOK["build"] = run_build(tmp_root / "small-book", smoke_params_document())
    return _SMALL_BOOK["build"]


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


_NUMPY_SCALAR = re.compile(r"np\.(?:float|int|uint|bool_?)\w*\(([^()]*)\)")


def _parse_text(text: str) -> Any:
    try:
        return ast.literal_eval(_NUMPY_SCALAR.sub(r"\1", text))
    except (ValueError, SyntaxError):
        return None


def read_glued_values(path: Path) -> dict[str, Any]:
    """Values glued with ``myst_nb.glue`` in the executed notebook at ``path``.

    A value whose only output is ``text/plain`` holding a Python literal is returned parsed
    (numbers, strings, lists, dicts; ``np.float64(1.5)`` reads as 1.5); anything else
    (figures, tables) as :class:`notebook_cases.Glued`.
    """
    notebook = nbformat.read(path, as_version=4)
    values: dict[str, Any] = {}
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            scrap = output.get("metadata", {}).get("scrapbook", {})
            name = scrap.get("name")
            if name is None:
                continue
            # glue(..., display=False) stores the bundle under "application/papermill.record/<mime>"
            prefix = scrap.get("mime_prefix", "")
            data = {mime[len(prefix):] if prefix and mime.startswith(prefix) else mime: value
                    for mime, value in output.get("data", {}).items()}
            text = data.get("text/plain")
            parsed = _parse_text(text) if isinstance(text, str) and set(data) == {"text/plain"} else None
            if parsed is not None:
                values[name] = parsed
            else:
                values[name] = Glued(name, tuple(sorted(data)), text)
    return values
