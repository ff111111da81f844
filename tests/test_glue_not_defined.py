"""A value glued as "not defined" reads "not defined" on the page, under any format.

A chapter glues :data:`~microscope_support.book.glue.NOT_DEFINED` where its question has
no answer for a design (issue 13); its prose formats the name as a number
(``{glue:text}`t_s:.2f` ``). myst-nb alone shows nothing there and warns ("Failed to
format text/plain data"), which fails the book's ``-W`` build. The Sphinx extension
:mod:`microscope_support.book.glue` shows the words, on the chapter's page and in
references from other pages; numbers are formatted as before. A tiny Sphinx project is
built with and without the extension.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from microscope_support.book.glue import NOT_DEFINED, glued_text, is_not_defined

pytestmark = pytest.mark.book


def _glue_output(name: str, text_plain: str) -> nbformat.NotebookNode:
    """The display output ``myst_nb.glue(name, value, display=False)`` writes."""
    return nbformat.v4.new_output(
        "display_data",
        data={"application/papermill.record/text/plain": text_plain},
        metadata={"scrapbook": {"name": name, "mime_prefix": "application/papermill.record/"}},
    )


def _project(root: Path, extensions: list[str]) -> Path:
    source = root / "src"
    source.mkdir()
    (source / "conf.py").write_text(
        f"extensions = {extensions!r}\nnb_execution_mode = 'off'\nexclude_patterns = ['_build']\n"
    )
    (source / "index.md").write_text("# Index\n\n```{toctree}\nchapter\nother\n```\n")
    cell = nbformat.v4.new_code_cell(
        "glue(...)",
        outputs=[
            _glue_output("t_s", repr(NOT_DEFINED)),
            _glue_output("f1", "3.04123"),
            _glue_output("n", "7"),
            _glue_output("label", "'bending'"),
            _glue_output("change", "-17.4123"),
            _glue_output("stiffness", "278000.0"),
        ],
    )
    prose = nbformat.v4.new_markdown_cell(
        "# Chapter\n\nSettling [{glue:text}`t_s:.2f`] frequency [{glue:text}`f1:.2f`] "
        "count [{glue:text}`n:d`] change [{glue:text}`t_s:+.1f`] word [{glue:text}`label`] "
        "minus [{glue:text}`change:.1f`] power [{glue:text}`stiffness:.3g`] plain [{glue:text}`stiffness`]\n"
    )
    notebook = nbformat.v4.new_notebook(cells=[prose, cell])
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.validator.normalize(notebook)
    nbformat.write(notebook, source / "chapter.ipynb")
    (source / "other.md").write_text(
        "# Other\n\nElsewhere [{glue:text}`chapter.ipynb::t_s:.2f`] and "
        "[{glue:text}`chapter.ipynb::f1:.1f`] and [{glue:text}`chapter.ipynb::t_s:d`] and "
        "[{glue:text}`chapter.ipynb::change:+.1f`] and [{glue:text}`chapter.ipynb::stiffness:.2e`]\n"
    )
    return source


def _build(tmp_path: Path, extensions: list[str]) -> subprocess.CompletedProcess:
    source = _project(tmp_path, extensions)
    return subprocess.run(
        [sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q", str(source), str(tmp_path / "html")],
        capture_output=True,
        text=True,
        timeout=300,
    )


def _pasted(html_file: Path) -> list[str]:
    """The bracketed pasted values of a page, in order."""
    text = html_file.read_text()
    return re.findall(r"\[(?:<span class=\"pasted-text\">)?([^\]<]*)(?:</span>)?\]", text)


def test_not_defined_reads_in_words_under_any_format(tmp_path):
    built = _build(tmp_path, ["myst_nb", "microscope_support.book.glue"])
    assert built.returncode == 0, built.stderr
    assert "Failed to format" not in built.stderr
    # numbers in the book's one style (issue 17): U+2212 minus, powers of ten as ×10ⁿ
    chapter = [NOT_DEFINED, "3.04", "7", NOT_DEFINED, "bending", "\u221217.4", "2.78\u00a0×\u00a010⁵", "278000"]
    assert _pasted(tmp_path / "html" / "chapter.html") == chapter
    other = [NOT_DEFINED, "3.0", NOT_DEFINED, "\u221217.4", "2.78\u00a0×\u00a010⁵"]
    assert _pasted(tmp_path / "html" / "other.html") == other


def test_without_the_extension_myst_nb_shows_nothing_and_warns(tmp_path):
    """What the extension fixes (so that the test above can fail)."""
    built = _build(tmp_path, ["myst_nb"])
    assert built.returncode != 0
    assert "Failed to format text/plain" in built.stderr


def test_glued_text():
    assert glued_text(repr(NOT_DEFINED), ".2f") == NOT_DEFINED
    assert glued_text(repr(NOT_DEFINED), "d") == NOT_DEFINED
    assert glued_text("3.14159", ".2f") == "3.14"
    assert glued_text("'text'", "") == "text"
    with pytest.raises(ValueError):
        glued_text("'some other text'", ".2f")  # a real mistake still fails the build
    assert is_not_defined("'not defined'") and is_not_defined('"not defined"')
    assert not is_not_defined("'not defined here'") and not is_not_defined("nan") and not is_not_defined(None)
