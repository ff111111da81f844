"""One number style and whole data (issue 17), checked over the built HTML of the small book
(tests/book_pipeline.py):

- every number in the rendered text uses the book's style: powers of ten as ×10ⁿ (no
  E-notation such as ``2.78E+05`` or ``1e-14``), the minus sign U+2212 (not a hyphen) before
  a number, never a signed zero ("−0.000");
- no raw Python structure (a dict or a list literal) and no snake_case identifier in the
  rendered text, outside code, maths and the page that lists the build's parameters by name;
- every book table links its data as CSV, and the file exists with one row per table row.

Code cells, code spans, maths (MathJax's TeX source) and the API pages are not prose and
are skipped.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from tests.book_pipeline import small_book

pytestmark = pytest.mark.book

#: Pages whose text lists parameters by their names (the names are what a user types).
NAME_PAGES = ("book/build-parameters.html", "book/rerun.html")
E_NOTATION = re.compile(r"\b\d+(?:\.\d+)?[eE][+-]?\d+\b")
HYPHEN_MINUS = re.compile(r"(?<![\w\-−.)\]%])-\d")
SIGNED_ZERO = re.compile(r"[−+-]0(?:\.0+)?(?![\d.])(?!\s*×)")
RAW_PYTHON = re.compile(r"\{'[^']*':|\[\]|\(\d+(?:\.\d+)?, \d+(?:\.\d+)?\)")
SNAKE_CASE = re.compile(r"\b[a-z]+(?:_[a-z0-9]+)+\b")


@pytest.fixture(scope="module")
def book(tmp_path_factory):
    built = small_book(tmp_path_factory.getbasetemp())
    assert built.returncode == 0, f"the small book did not build:\n{built.stderr[-3000:]}"
    return built


def _pages(html: Path) -> list[Path]:
    return sorted(
        p
        for p in html.rglob("*.html")
        if not p.relative_to(html).as_posix().startswith(("api", "_", "genindex", "search", "py-modindex"))
        and "/api" not in p.as_posix()
    )


def _prose(path: Path) -> str:
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(path.read_text(encoding="utf-8"), "html.parser")
    article = soup.select_one("article.bd-article")
    if article is None:
        return ""
    for node in article.select(
        "pre, code, .highlight, .cell_input, script, style, .math, span.math, div.math, .MathJax"
    ):
        node.decompose()
    return " ".join(article.get_text(" ").split())


def _offences(pattern: re.Pattern, pages: list[Path], html: Path) -> list[str]:
    found = []
    for page in pages:
        text = _prose(page)
        for match in pattern.finditer(text):
            context = text[max(0, match.start() - 40) : match.end() + 40]
            found.append(f"{page.relative_to(html)}: ...{context}...")
    return found


@pytest.mark.parametrize(
    "name, pattern",
    [("E-notation", E_NOTATION), ("a hyphen as minus", HYPHEN_MINUS), ("a signed zero", SIGNED_ZERO)],
)
def test_numbers_in_one_style(book, name, pattern):
    found = _offences(pattern, _pages(book.html_dir), book.html_dir)
    assert not found, f"{len(found)} numbers with {name}:\n" + "\n".join(found[:20])


def test_no_raw_python_or_snake_case_in_the_text(book):
    pages = [p for p in _pages(book.html_dir) if p.relative_to(book.html_dir).as_posix() not in NAME_PAGES]
    found = _offences(RAW_PYTHON, pages, book.html_dir) + _offences(SNAKE_CASE, pages, book.html_dir)
    assert not found, f"{len(found)} raw Python structures or snake_case names:\n" + "\n".join(found[:20])


def test_every_table_links_its_data(book):
    from bs4 import BeautifulSoup

    html = book.html_dir
    checked = 0
    for page in (html / "notebooks").glob("*.html"):
        soup = BeautifulSoup(page.read_text(encoding="utf-8"), "html.parser")
        for table in soup.select("table.table-book, table.table-wide"):
            link = table.find_next("p", class_="table-download")
            assert link is not None and link.a is not None, f"{page.name}: a table without its data link"
            target = (page.parent / link.a["href"]).resolve()
            assert target.is_file(), f"{page.name}: {link.a['href']} does not exist"
            with target.open(encoding="utf-8") as f:
                rows = list(csv.reader(f))
            body = table.select("tbody > tr")
            assert len(rows) - 1 == len(body), f"{target.name}: {len(rows) - 1} data rows, the table has {len(body)}"
            checked += 1
    assert checked >= 20, f"only {checked} tables found"


def test_references_are_labelled_by_author_and_year(book):
    """Citations in one style (issue 17): the text cites author-year, so the list of
    references is labelled the same way, never [1], [2] (which the pages' footnotes use)."""
    from bs4 import BeautifulSoup

    from microscope_support.book.citations import entry_label

    pages = [p for p in book.html_dir.rglob("*.html") if "citation" in p.read_text(encoding="utf-8")]
    labels = []
    for page in pages:
        soup = BeautifulSoup(page.read_text(encoding="utf-8"), "html.parser")
        labels += [s.get_text(strip=True).strip("[]") for s in soup.select("div.citation span.label, dl.citation dt")]
    assert labels, "no list of references found"
    assert not [lab for lab in labels if lab.isdigit()], labels
    from pybtex.database import parse_file

    bib = parse_file(str(Path(__file__).resolve().parents[1] / "book" / "references.bib"))
    assert entry_label(bib.entries["denhartog1956"]) in labels
