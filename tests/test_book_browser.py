"""The built book in a real browser (Debian's headless chromium, driven by playwright),
opened from file:// with no network: figures load, maths is typeset by the vendored
MathJax, and every internal link points at a file and anchor that exist.

Needs /usr/bin/chromium (`apt-get install -y chromium`; .ci/run installs it).
"""

from __future__ import annotations

import os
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


@pytest.fixture(scope="session")
def book(tmp_path_factory):
    built = small_book(tmp_path_factory.getbasetemp())
    assert built.returncode == 0, f"the small book did not build:\n{built.stderr[-5000:]}"
    return built


@pytest.fixture(scope="session")
def browser():
    assert CHROMIUM.is_file(), f"{CHROMIUM} is missing: install it with `apt-get install -y chromium`"
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        yield launched
        launched.close()


@pytest.fixture(scope="session")
def rendered(book, browser):
    """toc file -> what the page showed in the browser (images, maths, links, errors)."""
    results = {}
    context = browser.new_context(offline=True)
    for entry in toc_files():
        page = context.new_page()
        problems: list[str] = []
        page.on("pageerror", lambda error, problems=problems: problems.append(f"page error: {error}"))
        page.on("requestfailed", lambda request, problems=problems: problems.append(
            f"request failed: {request.url} ({request.failure})"))
        path = book.html_dir / f"{entry}.html"
        page.goto(path.as_uri(), wait_until="load", timeout=PAGE_TIMEOUT_MS)
        has_mathjax = page.evaluate("() => typeof window.MathJax !== 'undefined'")
        if has_mathjax:
            page.wait_for_function(
                "() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=PAGE_TIMEOUT_MS
            )
            page.evaluate("() => MathJax.startup.promise")
        results[entry] = page.evaluate(
            """() => {
                const body = document.querySelector('main') || document.body;
                const images = Array.from(body.querySelectorAll('img')).map(img => ({
                    src: img.currentSrc || img.src, complete: img.complete, width: img.naturalWidth}));
                const clone = body.cloneNode(true);
                clone.querySelectorAll('pre, code, mjx-container, script, style').forEach(e => e.remove());
                return {
                    images: images,
                    math_sources: body.querySelectorAll('.math').length,
                    mjx: body.querySelectorAll('mjx-container').length,
                    mjx_errors: body.querySelectorAll('mjx-merror').length,
                    text: clone.innerText,
                    links: Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href')),
                };
            }"""
        )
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
            if "remove-output" not in cell.metadata.get("tags", []) and "remove-cell" not in cell.metadata.get("tags", [])
            for output in cell.get("outputs", [])
            if any(mime in output.get("data", {}) for mime in ("image/png", "image/jpeg", "image/svg+xml"))
            and not output.get("metadata", {}).get("scrapbook")
        )
        loaded = [image for image in rendered[entry]["images"] if image["width"] > 0]
        assert len(loaded) >= images, f"{entry}: {images} figure outputs, {len(loaded)} loaded images"


def test_maths_is_typeset(rendered):
    pages_with_maths = 0
    for entry, result in rendered.items():
        if result["math_sources"]:
            pages_with_maths += 1
            assert result["mathjax_loaded"], f"{entry}: has maths but MathJax did not load"
            assert result["mjx"] >= result["math_sources"], f"{entry}: {result['math_sources']} formulas, {result['mjx']} typeset"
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
