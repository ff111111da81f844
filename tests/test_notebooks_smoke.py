"""Every chapter notebook runs with its smoke parameters and glues the values it promises.

The notebooks are executed once per session by the small book build (tests/book_pipeline.py,
the real pipeline: papermill with the smoke parameters of tests/notebook_cases.py); these
tests read the executed copies back. What each notebook must glue is declared in
tests/notebook_cases.py.
"""

from __future__ import annotations

import ast

import nbformat
import pytest

from tests.book_pipeline import read_glued_values, small_book, toc_notebook_stems
from tests.notebook_cases import NOTEBOOK_CASES

pytestmark = pytest.mark.book


@pytest.fixture(scope="session")
def book(tmp_path_factory):
    return small_book(tmp_path_factory.getbasetemp())


def test_every_chapter_notebook_has_a_case():
    assert sorted(NOTEBOOK_CASES) == sorted(toc_notebook_stems()), (
        "tests/notebook_cases.py must have exactly one NotebookCase per notebook of _toc.yml"
    )


@pytest.mark.parametrize("stem", toc_notebook_stems())
def test_notebook_runs_with_smoke_parameters(book, stem):
    runs = {run["stem"]: run for run in book.report()["notebooks"]}
    assert stem in runs, f"{stem} was not executed:\n{book.stderr[-5000:]}"
    assert runs[stem]["error"] is None, f"notebooks/{stem}.ipynb failed: {runs[stem]['error']}"
    executed = nbformat.read(book.executed_dir / f"{stem}.ipynb", as_version=4)
    errors = [
        output for cell in executed.cells for output in cell.get("outputs", []) if output.get("output_type") == "error"
    ]
    assert errors == []
    injected = [cell for cell in executed.cells if "injected-parameters" in cell.metadata.get("tags", [])]
    smoke = NOTEBOOK_CASES[stem].smoke_parameters
    if smoke:
        assert len(injected) == 1, f"papermill injected no parameters into {stem}"
        tree = ast.parse(injected[0].source)  # papermill's `name = literal` lines
        values = {node.targets[0].id: ast.literal_eval(node.value) for node in tree.body}
        for name, value in smoke.items():
            assert values.get(name) == value, f"{name} = {value!r} was not injected into {stem}"


@pytest.mark.parametrize("stem", toc_notebook_stems())
def test_notebook_glues_expected_values(book, stem):
    case = NOTEBOOK_CASES[stem]
    assert case.glue, f"tests/notebook_cases.py: {stem} checks no glued value"
    glued = read_glued_values(book.executed_dir / f"{stem}.ipynb")
    missing = sorted(set(case.glue) - set(glued))
    assert not missing, f"{stem} does not glue {missing}; it glues {sorted(glued)}"
    failures = []
    for name, check in case.glue.items():
        try:
            check(glued[name])
        except AssertionError as error:
            failures.append(f"{name}: {error}")
    assert not failures, f"{stem}: " + "; ".join(failures)
