"""The built book in a real browser (Debian's headless chromium, driven by playwright),
opened from file:// with no network, every page at 1400x900 px: figures load, maths is
typeset by the vendored MathJax, every internal link points at a file and anchor that exist,
nothing of the main text is wider than its column, no table needs sideways scrolling
and no caption is cut (issue 17), no "True"/"False" or snake_case header reaches the reader, and every table is
captioned "Table N".

Needs /usr/bin/chromium (`apt-get install -y chromium`; .ci/run installs it).
"""

from __future__ import annotations

import os
import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urldefrag, urlparse

import pytest

from tests.book_pipeline import small_book, toc_files

pytestmark = pytest.mark.book

CHROMIUM = Path(os.environ.get("BOOK_TEST_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]
#: Milliseconds a page may take to load and typeset.
PAGE_TIMEOUT_MS = 30_000
#: The window the pages are checked in (issue 10: "in a real browser at 1400 px").
VIEWPORT = {"width": 1400, "height": 900}
#: Pixels an element may stick out of the text column (rounding of sub-pixel layouts).
OVERFLOW_SLACK_PX = 1.5
#: Pages whose prose may say True/False: the API reference quotes Python's values.
PYTHON_VALUE_PAGES = ("book/api", "book/api-library", "book/api-thesis", "book/api-book")
#: Links to files that a separate build step makes: the PDF (`make pdf`) next to the HTML.
SEPARATE_BUILD_FILES = ("book.pdf",)

#: What the page shows, measured in the browser (see ``rendered``).
_MEASURE = """() => {
    const body = document.querySelector('main') || document.body;
    const article = document.querySelector('article.bd-article') || body;
    const images = Array.from(body.querySelectorAll('img')).map(img => ({
        src: img.currentSrc || img.src, complete: img.complete, width: img.naturalWidth,
        shown_width: img.getBoundingClientRect().width, alt: img.getAttribute('alt') || '',
        in_figure: !!img.closest('figure'), in_animation: !!img.closest('.animation')}));
    const clone = body.cloneNode(true);
    clone.querySelectorAll('pre, code, mjx-container, script, style').forEach(e => e.remove());

    // elements of the text column that stick out of it, unless a scrolling box inside the
    // column clips them (a wide table in its own scroll box is fine)
    const column = article.getBoundingClientRect();
    const clipped = (element) => {
        for (let a = element.parentElement; a && a !== article; a = a.parentElement) {
            const style = getComputedStyle(a);
            if (['auto', 'scroll', 'hidden', 'clip'].includes(style.overflowX)) {
                const box = a.getBoundingClientRect();
                if (box.left >= column.left - SLACK && box.right <= column.right + SLACK) return true;
            }
        }
        return false;
    };
    const overflowing = [];
    article.querySelectorAll('*').forEach(e => {
        const box = e.getBoundingClientRect();
        if (box.width === 0 || box.height === 0) return;
        if (getComputedStyle(e).visibility === 'hidden') return;
        if ((box.right > column.right + SLACK || box.left < column.left - SLACK) && !clipped(e)) {
            const parentOver = e.parentElement && overflowing.length &&
                overflowing[overflowing.length - 1].element === e.parentElement;
            overflowing.push({element: e, tag: e.tagName.toLowerCase(), cls: e.className && e.className.baseVal === undefined ? e.className : '',
                              right: Math.round(box.right), left: Math.round(box.left),
                              text: (e.innerText || '').trim().slice(0, 60), nested: !!parentOver});
        }
    });

    const visible = (e) => { const b = e.getBoundingClientRect(); return b.width > 0 && b.height > 0; };
    const tables = Array.from(article.querySelectorAll('table')).filter(visible).map(t => {
        const caption = t.querySelector('caption');
        const number = caption ? caption.querySelector('.caption-number') : null;
        // the table against the box it sits in (the theme's scrolling container): a table
        // wider than that box needs sideways scrolling; a caption wider than it is cut
        const box = t.parentElement;
        return {id: t.id || '', caption: caption ? caption.innerText.trim().slice(0, 80) : '',
                number: number ? number.innerText.trim() : '',
                scroll_width: t.scrollWidth, box_width: box.clientWidth,
                caption_width: caption ? caption.scrollWidth : 0,
                headers: Array.from(t.querySelectorAll('th')).map(th => th.innerText.trim()),
                cells: Array.from(t.querySelectorAll('td')).map(td => {
                    const c = td.cloneNode(true);
                    c.querySelectorAll('pre, code, mjx-container').forEach(e => e.remove());
                    return c.innerText.trim();
                })};
    });
    const prose = Array.from(clone.querySelectorAll('p, li, dd, figcaption, caption')).map(e => e.innerText);
    return {
        images: images,
        math_sources: body.querySelectorAll('.math').length,
        mjx: body.querySelectorAll('mjx-container').length,
        mjx_errors: body.querySelectorAll('mjx-merror').length,
        text: clone.innerText,
        prose: prose,
        links: Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href')),
        column: [Math.round(column.left), Math.round(column.right)],
        overflowing: overflowing.filter(o => !o.nested).map(({element, ...rest}) => rest),
        tables: tables,
    };
}""".replace("SLACK", str(OVERFLOW_SLACK_PX))


@pytest.fixture(scope="session")
def book(tmp_path_factory):
    built = small_book(tmp_path_factory.getbasetemp())
    assert built.returncode == 0, f"the small book did not build:\n{built.stderr[-5000:]}"
    return built


# Module scope: a live sync_playwright() keeps its event loop running in the main thread, so
# another test module (test_explorer.py) could not start its own while this one lasted.
@pytest.fixture(scope="module")
def browser():
    assert CHROMIUM.is_file(), f"{CHROMIUM} is missing: install it with `apt-get install -y chromium`"
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        yield launched
        launched.close()


@pytest.fixture(scope="module")
def rendered(book, browser):
    """toc file -> what the page showed in the browser (images, maths, links, errors)."""
    results = {}
    context = browser.new_context(offline=True, viewport=VIEWPORT)
    for entry in toc_files():
        page = context.new_page()
        problems: list[str] = []
        page.on("pageerror", lambda error, problems=problems: problems.append(f"page error: {error}"))
        page.on(
            "requestfailed",
            lambda request, problems=problems: problems.append(f"request failed: {request.url} ({request.failure})"),
        )
        path = book.html_dir / f"{entry}.html"
        page.goto(path.as_uri(), wait_until="load", timeout=PAGE_TIMEOUT_MS)
        has_mathjax = page.evaluate("() => typeof window.MathJax !== 'undefined'")
        if has_mathjax:
            page.wait_for_function(
                "() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=PAGE_TIMEOUT_MS
            )
            page.evaluate("() => MathJax.startup.promise")
        results[entry] = page.evaluate(_MEASURE)
        results[entry]["mathjax_loaded"] = has_mathjax
        results[entry]["problems"] = problems
        page.close()
    context.close()
    return results


def test_pages_load_without_errors(rendered):
    for entry, result in rendered.items():
        assert result["problems"] == [], entry


def test_figures_are_loaded(rendered):
    for entry, result in rendered.items():
        for image in result["images"]:
            assert image["complete"] and image["width"] > 0, f"{entry}: image {image['src']} did not load"


def test_chapter_figures_are_in_the_page(book, rendered):
    """Every figure output of an executed chapter notebook shows as a loaded image."""
    import nbformat

    for entry in toc_files():
        if not entry.startswith("notebooks/"):
            continue
        notebook = nbformat.read(book.executed_dir / f"{Path(entry).name}.ipynb", as_version=4)
        images = sum(
            1
            for cell in notebook.cells
            if "remove-output" not in cell.metadata.get("tags", [])
            and "remove-cell" not in cell.metadata.get("tags", [])
            for output in cell.get("outputs", [])
            if any(mime in output.get("data", {}) for mime in ("image/png", "image/jpeg", "image/svg+xml"))
            and not output.get("metadata", {}).get("scrapbook")
        )
        loaded = [image for image in rendered[entry]["images"] if image["width"] > 0]
        assert len(loaded) >= images, f"{entry}: {images} figure outputs, {len(loaded)} loaded images"


#: Words the alternative text of a figure has at least (a sentence, not a file name).
ALT_MIN_WORDS = 8
#: The least a figure may be scaled down by the page (issue 17: multi-panel figures were
#: shown at 70 %; a figure made at the column's width at 100 dpi is shown at 100 %).
SHOWN_MIN_FRACTION = 0.95


def test_every_figure_says_what_it_shows(rendered):
    """A numbered figure's image has alternative text in words (issue 17: it was the image's
    hash file name)."""
    checked = 0
    for entry, result in rendered.items():
        for image in result["images"]:
            if not image["in_figure"] and not image["in_animation"]:
                continue
            checked += 1
            alt = image["alt"]
            assert not re.search(r"\.(png|jpe?g|svg)\b|[0-9a-f]{16}", alt), f"{entry}: alt text {alt!r} is a file name"
            assert len(alt.split()) >= ALT_MIN_WORDS, f"{entry}: alt text {alt!r} of {image['src'][-60:]}"
    assert checked >= 10, f"only {checked} figures found"


def test_figures_are_shown_at_reading_size(rendered):
    """Every figure is shown (nearly) at its own size, so its 9 pt labels read as 9 pt; the
    figures are made at most the column's width at 100 dpi (microscope_support.plotting)."""
    for entry, result in rendered.items():
        for image in result["images"]:
            if not image["in_figure"] or not image["width"]:
                continue
            fraction = image["shown_width"] / image["width"]
            assert fraction >= SHOWN_MIN_FRACTION, (
                f"{entry}: {image['src'][-50:]} is {image['width']} px wide, shown at {fraction:.0%}"
            )


def test_the_first_page_opens_with_the_question_the_drawing_and_the_findings(book):
    """The introduction: what the thesis asked, the drawing of the stand (made by the package),
    the findings box, then the results at a glance (issue 17)."""
    html = (book.html_dir / "book" / "intro.html").read_text(encoding="utf-8")
    question = html.find("reduce the settling time")
    drawing = html.find('id="fig-stand"')
    box = re.search(r'<div class="[^"]*\bfindings\b[^"]*"', html)
    findings = box.start() if box else -1
    table = html.find('id="tab-results-at-a-glance"')
    assert -1 not in (question, drawing, findings, table), (question, drawing, findings, table)
    assert question < drawing < findings < table
    image = re.search(r'<figure[^>]*id="fig-stand".*?<img[^>]*src="([^"]+)"', html, re.S)
    assert image and (book.html_dir / "book" / image.group(1)).is_file()


def test_maths_is_typeset(rendered):
    pages_with_maths = 0
    for entry, result in rendered.items():
        if result["math_sources"]:
            pages_with_maths += 1
            assert result["mathjax_loaded"], f"{entry}: has maths but MathJax did not load"
            assert result["mjx"] >= result["math_sources"], (
                f"{entry}: {result['math_sources']} formulas, {result['mjx']} typeset"
            )
            assert result["mjx_errors"] == 0, f"{entry}: MathJax reported errors"
        for raw in ("$$", "\\begin{", "\\frac", "\\("):
            assert raw not in result["text"], f"{entry}: raw TeX {raw!r} left in the page"
    assert pages_with_maths >= 1, "no page of the book has maths: the MathJax check checked nothing"


class _Anchors(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name == "id" or (tag == "a" and name == "name"):
                self.ids.add(value)


def _anchors(path: Path, cache: dict[Path, set[str]]) -> set[str]:
    if path not in cache:
        parser = _Anchors()
        parser.feed(path.read_text(encoding="utf-8"))
        cache[path] = parser.ids
    return cache[path]


def test_internal_links_resolve(book, rendered):
    cache: dict[Path, set[str]] = {}
    checked = 0
    for entry, result in rendered.items():
        page = book.html_dir / f"{entry}.html"
        for href in result["links"]:
            parsed = urlparse(href)
            if parsed.scheme in ("http", "https", "mailto", "javascript") or parsed.netloc:
                continue
            target, anchor = urldefrag(href)
            if Path(unquote(target)).name in SEPARATE_BUILD_FILES:
                continue  # checked by tests/test_pdf.py, which builds it
            target_path = (page.parent / unquote(target)).resolve() if target else page
            if parsed.scheme == "file":
                target_path = Path(unquote(parsed.path))
            assert target_path.exists(), f"{entry}: link {href!r} points at a missing file {target_path}"
            if target_path.is_dir():
                target_path = target_path / "index.html"
                assert target_path.exists(), f"{entry}: link {href!r} points at a folder without index.html"
            if anchor and target_path.suffix == ".html":
                assert unquote(anchor) in _anchors(target_path, cache), f"{entry}: link {href!r}: no anchor #{anchor}"
            checked += 1
    assert checked > 0


def _failures(rendered, check) -> list[str]:
    failures = []
    for entry, result in rendered.items():
        failures += [f"{entry}: {problem}" for problem in check(entry, result)]
    return failures


def test_nothing_is_wider_than_the_text_column(rendered):
    """At 1400 px no element of the main text runs past its column (under the right-hand
    contents column or off the screen); a wide table may scroll inside its own box."""

    def check(entry, result):
        left, right = result["column"]
        return [
            f"<{o['tag']} class='{o['cls']}'> spans {o['left']}-{o['right']} px, the column "
            f"{left}-{right} px ({o['text']!r})"
            for o in result["overflowing"][:5]
        ]

    failures = _failures(rendered, check)
    assert not failures, "\n".join(failures)


def test_every_table_is_whole_at_1400_px(rendered):
    """At 1400 px no table needs sideways scrolling and no caption is cut (issue 17): each
    table's scrollWidth fits the clientWidth of the box it sits in, and so does its caption."""

    def check(entry, result):
        problems = []
        for t in result["tables"]:
            name = t["number"] or t["id"] or "(no caption)"
            if t["scroll_width"] > t["box_width"] + OVERFLOW_SLACK_PX:
                problems.append(f"table {name} is {t['scroll_width']} px wide in a box of {t['box_width']} px")
            if t["caption_width"] > t["box_width"] + OVERFLOW_SLACK_PX:
                problems.append(
                    f"table {name}: its caption is {t['caption_width']} px wide in a box of {t['box_width']} px"
                )
        return problems

    tables = sum(len(result["tables"]) for result in rendered.values())
    assert tables > 0, "no table was measured: the check checked nothing"
    failures = _failures(rendered, check)
    assert not failures, "\n".join(failures)


_BOOLEAN = re.compile(r"\b(True|False)\b")
#: an internal key (``can_change``, ``eq_1_4_1_s``, ``thesis_frequency_hz``); a symbol with a
#: one-letter stem and a subscript written plainly (``t_s``, ``q_min``, ``m_j``) is not one
_SNAKE_CASE = re.compile(r"\b[a-z][a-z0-9]+(?:_[a-z0-9]+)+\b")


def test_no_booleans_reach_the_reader(rendered):
    """No table cell, and no sentence outside the API reference, shows True or False."""

    def check(entry, result):
        problems = [
            f"table {t['number'] or t['id'] or '(no caption)'}: cell {cell!r}"
            for t in result["tables"]
            for cell in t["cells"]
            if _BOOLEAN.search(cell)
        ]
        if entry not in PYTHON_VALUE_PAGES:
            problems += [
                f"text {m.group(0)!r} in {text.strip()[:80]!r}"
                for text in result["prose"]
                for m in [_BOOLEAN.search(text)]
                if m
            ]
        return problems[:5]

    failures = _failures(rendered, check)
    assert not failures, "\n".join(failures)


def test_table_headers_are_words(rendered):
    """No table header is a snake_case key (``rms_frequency_rise_difference_pct``)."""

    def check(entry, result):
        return [
            f"table {t['number'] or t['id'] or '(no caption)'}: header {h!r}"
            for t in result["tables"]
            for h in t["headers"]
            if _SNAKE_CASE.search(h)
        ][:5]

    failures = _failures(rendered, check)
    assert not failures, "\n".join(failures)


_TABLE_NUMBER = re.compile(r"^Table \d+$")


def test_every_table_is_a_numbered_table(rendered):
    """Every table of the book is captioned "Table N" (numbered, referable)."""

    def check(entry, result):
        return [
            f'table {t["id"] or "(no id)"} has the caption {t["caption"]!r}, not "Table N ..." '
            f"(headers {t['headers'][:4]})"
            for t in result["tables"]
            if not _TABLE_NUMBER.match(t["number"].rstrip(":. "))
        ][:5]

    failures = _failures(rendered, check)
    assert not failures, "\n".join(failures)


def test_the_results_at_a_glance_are_on_the_first_page(rendered):
    """The introduction shows the results table (at least 15 rows, each with a verdict) and
    the book has a conclusions page."""
    intro = rendered[toc_files()[0]]
    results = [t for t in intro["tables"] if t["id"] == "tab-results-at-a-glance"]
    assert len(results) == 1, [t["id"] for t in intro["tables"]]
    table = results[0]
    assert _TABLE_NUMBER.match(table["number"].rstrip(":. ")), table["number"]
    rows = len(table["cells"]) // len(table["headers"])
    assert rows >= 15, rows
    verdicts = table["cells"][table["headers"].index("Verdict") :: len(table["headers"])]
    allowed = ("reproduced", "differs, explained", "thesis erratum", "beyond the thesis", "not defined")
    assert all(v.startswith(allowed) for v in verdicts), verdicts
    assert "book/conclusions" in rendered
