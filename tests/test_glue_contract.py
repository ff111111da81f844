"""The glue contract (microscope_support.book.glue): every glued name is declared once.

- Every ``{glue:...}`` reference in a chapter's markdown cells and in ``book/*.md`` names a
  value declared in ``microscope_support.book.chapters.<stem>`` (with the declared format,
  where the reference gives one).
- Every name that ``tests/notebook_cases.py`` checks is declared.
- Every declared name is produced by the executed notebook, and every produced name is
  declared (the small book of tests/book_pipeline.py).
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from microscope_support.book.glue import declarations
from microscope_support.book.results import read_glued_values
from tests.book_pipeline import REPO_ROOT, small_book, toc_notebook_stems
from tests.notebook_cases import NOTEBOOK_CASES

# {glue:text}`name:.2f`, {glue:}`name`, {glue:md}`../notebooks/ch2_model.ipynb::name`,
# and the ```{glue:figure} name``` directive.
ROLE = re.compile(r"\{glue(?::(?:text|md|any))?\}`([^`]+)`")
DIRECTIVE = re.compile(r"```\{glue(?::figure|:math)?\}\s+(\S+)\n((?::[\w-]+:.*\n)*)")
DOC_OPTION = re.compile(r"^:doc:\s*(\S+)", re.M)


def _references(text: str, default_stem: str | None):
    """(stem, name, format or None) of every glue reference in ``text``."""
    found = []
    for match in ROLE.finditer(text):
        target = match.group(1)
        stem = default_stem
        if "::" in target:
            path, target = target.split("::", 1)
            stem = Path(path).stem
        name, _, spec = target.partition(":")
        found.append((stem, name, spec or None))
    for match in DIRECTIVE.finditer(text):
        target = match.group(1)
        doc = DOC_OPTION.search(match.group(2))
        stem = Path(doc.group(1)).stem if doc else default_stem
        if "::" in target:
            path, target = target.split("::", 1)
            stem = Path(path).stem
        found.append((stem, target, None))
    return found


def _all_references():
    refs = []
    for stem in toc_notebook_stems():
        notebook = nbformat.read(REPO_ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
        for cell in notebook.cells:
            if cell.cell_type == "markdown":
                refs += [(f"notebooks/{stem}.ipynb", *ref) for ref in _references(cell.source, stem)]
    for page in sorted((REPO_ROOT / "book").glob("*.md")):
        refs += [(f"book/{page.name}", *ref) for ref in _references(page.read_text(), None)]
    return refs


def test_every_glue_reference_is_declared_with_its_format():
    problems = []
    for where, stem, name, spec in _all_references():
        if stem is None:
            problems.append(f"{where}: {name!r} has no notebook path")
            continue
        declared = declarations(stem)
        if name not in declared:
            problems.append(f"{where}: {stem}::{name} is not declared in book/chapters/{stem}.csv")
        elif spec is not None and declared[name].format and spec != declared[name].format:
            problems.append(f"{where}: {stem}::{name} is shown as {spec!r}, declared {declared[name].format!r}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("stem", toc_notebook_stems())
def test_checked_names_are_declared(stem):
    missing = sorted(set(NOTEBOOK_CASES[stem].glue) - set(declarations(stem)))
    assert not missing, f"tests/notebook_cases.py checks undeclared names of {stem}: {missing}"


@pytest.fixture(scope="session")
def book(tmp_path_factory):
    return small_book(tmp_path_factory.getbasetemp())


@pytest.mark.book
@pytest.mark.parametrize("stem", toc_notebook_stems())
def test_declared_names_are_exactly_the_glued_ones(book, stem):
    glued = set(read_glued_values(book.executed_dir / f"{stem}.ipynb"))
    declared = set(declarations(stem))
    assert not glued - declared, f"{stem} glues undeclared names: {sorted(glued - declared)}"
    assert not declared - glued, f"{stem} declares names it does not glue: {sorted(declared - glued)}"
