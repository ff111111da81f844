"""The whole book as a PDF (microscope_support.book.pdf, `make pdf`): built from the small
book's staged, executed tree with xelatex; numbered tables, figures and citations; chapter
titles without a second number; the HTML links to the copy next to it.

Needs TeX Live with XeLaTeX, latexmk and FreeSerif (Debian: texlive-latex-recommended
texlive-latex-extra texlive-fonts-recommended texlive-xetex latexmk fonts-freefont-otf;
.ci/run installs them) and poppler-utils (pdftotext, pdfinfo, pdfimages).
"""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from microscope_support.book import pdf
from tests.book_pipeline import small_book

POPPLER = ("pdftotext", "pdfinfo", "pdfimages")


def test_a_missing_book_is_refused(tmp_path):
    result = pdf.build_pdf(tmp_path)
    assert result.returncode == 2
    assert "run `make book` first" in result.error


def test_missing_tex_names_the_debian_packages(tmp_path, monkeypatch):
    (tmp_path / "_build" / "src" / "notebooks").mkdir(parents=True)
    (tmp_path / "_build" / "src" / "_config.yml").write_text("title: x\n")
    (tmp_path / "_build" / "src" / "notebooks" / "ch2_model.ipynb").write_text("{}")
    monkeypatch.setattr(pdf.shutil, "which", lambda tool: None if tool == "xelatex" else "/usr/bin/" + tool)
    result = pdf.build_pdf(tmp_path)
    assert result.returncode == 2
    assert "xelatex not found" in result.error
    assert all(package in result.error for package in pdf.DEBIAN_PACKAGES)


@pytest.fixture(scope="module")
def built_pdf(tmp_path_factory):
    missing = pdf.missing_tools() + [tool for tool in POPPLER if shutil.which(tool) is None]
    assert not missing, f"{missing} not installed: apt-get install -y {' '.join(pdf.DEBIAN_PACKAGES)} poppler-utils"
    book = small_book(tmp_path_factory.getbasetemp())
    assert book.returncode == 0, f"the small book did not build:\n{book.stderr[-5000:]}"
    result = pdf.build_pdf(book.build_root)
    assert result.returncode == 0, f"{result.error}\n" + "\n".join(result.warnings[:20])
    text = subprocess.run(["pdftotext", "-layout", result.pdf, "-"], capture_output=True, text=True, check=True).stdout
    return book, result, text


@pytest.mark.book
def test_the_pdf_is_built_and_linked_from_the_html(built_pdf):
    book, result, _ = built_pdf
    assert result.pdf == str(book.build_dir / "pdf" / "book.pdf")
    assert result.pages is not None and result.pages >= 40, result.pages
    copy = book.html_dir / "book.pdf"
    assert copy.is_file() and copy.stat().st_size == (book.build_dir / "pdf" / "book.pdf").stat().st_size
    intro = (book.html_dir / "book" / "intro.html").read_text(encoding="utf-8")
    links = re.findall(r'href="([^"]*book\.pdf)"', intro)
    assert links, "the introduction does not link to the PDF"
    for link in links:
        assert ((book.html_dir / "book") / link).resolve() == copy.resolve(), link


@pytest.mark.book
def test_tables_figures_and_citations_are_numbered(built_pdf):
    _, result, text = built_pdf
    numbers = [int(n) for n in re.findall(r"^\s*Table (\d+):", text, re.MULTILINE)]
    assert numbers[:3] == [1, 2, 3], numbers[:10]
    assert numbers == sorted(numbers) and len(numbers) >= 20, numbers
    figures = [int(n) for n in re.findall(r"^\s*Fig(?:ure|\.) (\d+):", text, re.MULTILINE)]
    assert figures and figures == sorted(figures), figures[:10]
    assert "Results at a glance" in text
    assert re.search(r"Anonymous\W+2017", text), "the thesis is not cited"
    images = subprocess.run(["pdfimages", "-list", result.pdf], capture_output=True, text=True, check=True).stdout
    assert len(images.splitlines()) - 2 >= len(figures), "fewer images than figure captions"


@pytest.mark.book
def test_chapter_titles_carry_one_number(built_pdf):
    """The chapters' titles carry the thesis's numbers ("4 Parametric analysis"); LaTeX must
    not add its own ("Chapter 6", "6. 4 Parametric analysis")."""
    _, _, text = built_pdf
    # a chapter label of LaTeX's own: "CHAPTER TWO" or "Chapter 2" on a line of its own
    assert not re.search(r"^[ \t]*(CHAPTER\b.*|Chapter \d+\.?)[ \t]*$", text, re.MULTILINE)
    for title in ("2 The model", "3 Model validation", "4 Parametric analysis", "6 Conclusions"):
        assert re.search(rf"^[ \t]*{re.escape(title)}", text, re.MULTILINE), title
        assert not re.search(rf"\d+\.?[ \t]+{re.escape(title)}", text), f"{title!r} has a second number"


def test_wide_tables_get_column_widths_from_their_content():
    from microscope_support.book.sphinx_print import LINE_CHARACTERS, column_widths

    assert column_widths([["a", "b"], ["1", "2"]]) is None  # fits: natural widths
    rows = [
        ["Variable", "Value", "What it is", "Notes"],
        [
            "support_inclination",
            "0.6032",
            "angle of the Support above the horizontal (configuration 4)",
            "not in Table 2.2; from l_s,x = 0.5464 cos(0.6032) = 0.45 m and l_s,y = 0.5464 sin(0.6032) = 0.31 m",
        ],
    ]
    widths = column_widths(rows)
    assert widths is not None and sum(widths) <= LINE_CHARACTERS
    assert widths[0] >= len("support_inclination") + 3 and widths[1] >= len("0.6032") + 3
    assert widths[3] > widths[1]  # the long notes get the room


def test_the_print_contents_start_with_the_introduction():
    import yaml

    from tests.book_pipeline import REPO_ROOT, toc_files

    toc = pdf.print_toc(yaml.safe_load((REPO_ROOT / "_toc.yml").read_text()))
    assert toc["root"] == pdf.PRINT_ROOT and "parts" not in toc
    printed = [toc["root"]]
    for chapter in toc["chapters"]:
        printed += [chapter["file"]] + [section["file"] for section in chapter.get("sections", [])]
    assert printed[1:] == toc_files(), "the PDF must hold every page of the book, in the book's order"
    with pytest.raises(ValueError, match="jb-book"):
        pdf.print_toc({"format": "jb-article"})
