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


#: The most pages the PDF of the book may have (issue 17: "at most about 120"; it had 251
#: to 303, 150 of them the API reference).
MAX_PAGES = 125


@pytest.mark.book
def test_the_pdf_is_built_and_linked_from_the_html(built_pdf):
    book, result, _ = built_pdf
    assert result.pdf == str(book.build_dir / "pdf" / "book.pdf")
    assert result.pages is not None and 40 <= result.pages <= MAX_PAGES, result.pages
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
    expected = [page for page in toc_files() if page not in pdf.PRINT_EXCLUDED]
    assert printed[1:] == expected, "the PDF must hold every page of the book but the API reference, in order"
    assert set(pdf.PRINT_EXCLUDED) <= set(toc_files()) and "book/api" in pdf.PRINT_EXCLUDED
    with pytest.raises(ValueError, match="jb-book"):
        pdf.print_toc({"format": "jb-article"})


@pytest.mark.book
def test_the_api_reference_is_not_in_the_pdf(built_pdf):
    """The API reference stays in the HTML; the PDF says where it is (issue 17)."""
    _, _, text = built_pdf
    for title in ("API reference", "The library", "The thesis layer", "The book layer"):
        assert not re.search(rf"^\s*{title}\s*$", text, re.MULTILINE | re.IGNORECASE), f"an API chapter {title!r}"
    # the modules' documentation is not printed (each API page documents every module)
    assert "microscope_support.model.codegen" not in text
    assert "the API reference of the HTML book" in text


@pytest.mark.book
def test_the_pdf_has_one_date_and_no_copyright_year(built_pdf):
    """The title page is dated by the commit, not by the build; no "© 2025" (issue 17)."""
    _, result, text = built_pdf
    assert "©" not in text and "Copyright" not in text
    first = subprocess.run(
        ["pdftotext", "-f", "1", "-l", "2", result.pdf, "-"], capture_output=True, text=True, check=True
    ).stdout
    date = pdf.commit_date()
    assert date is not None and date in first, first[:500]


@pytest.mark.book
def test_no_figure_is_printed_twice(built_pdf, tmp_path):
    """Each image of the PDF is a different picture (issue 17: Figures 4 and 5 were the same
    two pages, the animation's first frame)."""
    import hashlib

    _, result, _ = built_pdf
    listing = subprocess.run(["pdfimages", "-list", result.pdf], capture_output=True, text=True, check=True).stdout
    # the pictures, not their transparency masks (all alike: fully opaque)
    pictures = {int(line.split()[1]) for line in listing.splitlines()[2:] if line.split()[2] == "image"}
    subprocess.run(["pdfimages", "-png", result.pdf, str(tmp_path / "image")], check=True)
    digests = {}
    for image in sorted(tmp_path.glob("image-*.png")):
        if int(image.stem.split("-")[1]) not in pictures:
            continue
        digest = hashlib.sha256(image.read_bytes()).hexdigest()
        assert digest not in digests, f"{image.name} repeats {digests[digest]}"
        digests[digest] = image.name
    assert len(digests) >= 10


@pytest.mark.book
def test_the_stand_drawing_opens_the_pdf(built_pdf):
    """The introduction's drawing of the stand (made by the package) is Figure 1, before the
    findings and the results at a glance."""
    _, _, text = built_pdf
    drawing = re.search(r"Fig(?:ure|\.) 1: The stand as the thesis models it", text)
    assert drawing, "no Figure 1: the drawing of the stand"
    findings = text.find("The open model reproduces the thesis")
    assert -1 < findings and drawing.start() < text.find("Table 1:")  # Table 1: the results at a glance


def test_the_print_configuration_drops_the_copyright_and_dates_by_the_commit():
    config = {"title": "t", "copyright": "2025", "sphinx": {"config": {"numfig": True}}}
    printed = pdf.print_config(config, "2026-12-20")
    assert "copyright" not in printed and printed["sphinx"]["config"]["today"] == "2026-12-20"
    assert printed["sphinx"]["config"]["numfig"] is True
    assert config["copyright"] == "2025"  # the book's own configuration is not changed


def test_links_to_the_api_reference_become_words(tmp_path):
    staging = tmp_path / "src"
    (staging / "book").mkdir(parents=True)
    (staging / "_toc.yml").write_text("format: jb-book\nroot: book/intro\nchapters:\n- file: book/api\n")
    (staging / "_config.yml").write_text("title: T\ncopyright: '2025'\n")
    references = "\n## References\n\n```{bibliography}\n```\n"
    (staging / "book" / "intro.md").write_text(
        "See {doc}`api` and {doc}`the library <api-library>`; {doc}`cite`.\n" + references
    )
    target = pdf.stage_for_print(staging, tmp_path / "print")
    text = (target / "book" / "intro.md").read_text()
    # the links become words; the bibliography (set at the end by LaTeX) loses its empty heading
    assert text == (
        "See the API reference of the HTML book and the API reference of the HTML book; {doc}`cite`.\n"
        "\n```{bibliography}\n```\n"
    )
    assert "book/api" not in (target / "_toc.yml").read_text()


def test_no_header_word_of_a_wide_table_is_cut():
    """Table 39 ("Table 4.14 beside the identified design", 13 columns) had its headers cut
    in the PDF ("Axe", "mode"): each column, at the share of the line LaTeX gives it, holds
    its longest header word that cannot be hyphenated (set in bold sans)."""
    from microscope_support.book import sphinx_print as sp

    header = [
        "Configuration", "Axes 1 and 2 (°)", "Axis 3 (°)", "f₁, Table 4.14 (Hz)", "f₁, model (Hz)",
        "Difference (Hz)", "Difference of the rise (Hz)", "ζ₁, Table 4.14 (%)", "ζ₁, model (%)", "Difference (pp)",
        "Difference of the rise (pp)", "Settling time, eq. 1.4.1 on Table 4.14 (s)", "Settling time, model (s)",
    ]  # fmt: skip
    row = ["1", "90", "0", "3.64", "3.69", "+0.051", "−0.006", "4.2", "3.85", "−0.35", "−0.05", "4.07", "4.38"]
    normal = sp.column_widths([header, row], header_rows=1)
    assert sum(normal) > sp.LINE_CHARACTERS  # too wide for the normal type: set small
    widths = sp.column_widths([header, row], line=sp.SMALL_LINE_CHARACTERS, header_rows=1, padding=sp.SMALL_PADDING)
    scale = min(1.0, sp.SMALL_LINE_CHARACTERS / sum(widths))  # LaTeX's \X columns share the line
    for width, title in zip(widths, header):
        longest = max(sp._unbreakable(word) for word in title.split())
        assert width * scale - sp.SMALL_PADDING >= longest * sp.HEADER_WIDTH, (title, width * scale)
