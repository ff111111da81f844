"""Findings first (issue 17): every chapter of the small book (tests/book_pipeline.py) opens,
before its first section, with a findings box (a MyST admonition of class ``findings``) of
three to six verdicts, each with a number computed by this build and a link to its evidence;
the first page opens with what the thesis asked (section 1.4) and five to eight findings,
before the results table.

Reads the built HTML (BeautifulSoup, which pydata-sphinx-theme depends on) and the executed
notebooks.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from tests.book_pipeline import small_book, toc_files, toc_notebook_stems

pytestmark = pytest.mark.book

#: Verdicts a chapter's box may hold, and the first page's.
CHAPTER_ITEMS = (3, 6)
INTRO_ITEMS = (5, 8)
_DIGIT = re.compile(r"\d")


@pytest.fixture(scope="module")
def book(tmp_path_factory):
    built = small_book(tmp_path_factory.getbasetemp())
    assert built.returncode == 0, f"the small book did not build:\n{built.stderr[-3000:]}"
    return built


def _article(path: Path):
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(path.read_text(encoding="utf-8"), "html.parser")
    article = soup.select_one("article.bd-article")
    assert article is not None, path
    return article


def _position(article, element) -> int:
    for i, node in enumerate(article.descendants):
        if node is element:
            return i
    raise AssertionError("element not in the article")


def _check_box(article, where: str, items_range: tuple[int, int], before) -> list:
    boxes = article.select("div.admonition.findings")
    assert len(boxes) == 1, f"{where}: {len(boxes)} findings boxes, expected one"
    box = boxes[0]
    assert before is not None, f"{where}: nothing for the findings box to come before"
    assert _position(article, box) < _position(article, before), f"{where}: the findings box is not first"
    items = box.select(":scope > ul > li")
    low, high = items_range
    assert low <= len(items) <= high, f"{where}: {len(items)} findings, expected {low}-{high}"
    for item in items:
        text = " ".join(item.get_text(" ").split())
        numbers = [s.get_text() for s in item.select("span.pasted-text") if _DIGIT.search(s.get_text())]
        assert numbers, f"{where}: no number of this build in the finding {text[:100]!r}"
        assert item.select("a.reference"), f"{where}: no link to the evidence in {text[:100]!r}"
    return items


@pytest.mark.parametrize("stem", toc_notebook_stems())
def test_each_chapter_opens_with_its_findings(book, stem):
    article = _article(book.html_dir / "notebooks" / f"{stem}.html")
    first_section = article.find("h2")
    _check_box(article, stem, CHAPTER_ITEMS, first_section)
    # the executed notebook: the box is in the markdown before the first section heading
    notebook = nbformat.read(book.executed_dir / f"{stem}.ipynb", as_version=4)
    markdown = "\n".join(c.source for c in notebook.cells if c.cell_type == "markdown")
    heading = re.search(r"^## ", markdown, re.M)
    assert heading and markdown.find(":class: findings") < heading.start(), stem


def test_no_boilerplate_sentence_remains(book):
    for stem in toc_notebook_stems():
        text = _article(book.html_dir / "notebooks" / f"{stem}.html").get_text(" ")
        assert "every question of the chapter has an answer" not in text, stem
        assert "This build studies the initial design" not in text, stem


def test_the_first_page_opens_with_the_question_and_the_findings(book):
    article = _article(book.html_dir / f"{toc_files()[0]}.html")
    results = article.select_one("table#tab-results-at-a-glance")
    _check_box(article, "the first page", INTRO_ITEMS, results)
    box = article.select_one("div.admonition.findings")
    before = []
    for node in box.find_all_previous("p"):
        before.append(node.get_text(" "))
    question = " ".join(" ".join(before).split())
    assert "section 1.4" in question and "20 %" in question, question[:300]
