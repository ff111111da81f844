"""Read back the numbers an executed chapter notebook glued.

A chapter executed by papermill (by the book build, by ``microscope-support chapter`` or by
hand, ``papermill notebooks/ch2_model.ipynb out.ipynb``) stores its results as *glue
records* (``myst_nb.glue``): outputs whose metadata name the value. Jupyter shows little of
them, so this module reads them back::

    from microscope_support.book.results import glued_table, read_glued_values
    values = read_glued_values("out.ipynb")          # {name: value}
    glued_table("out.ipynb")                          # name, value, unit, what (a DataFrame)

or from the command line: ``microscope-support results out.ipynb [--csv FILE | --json]``.
The book-wide page "Results at a glance" (``book/results.md``) pastes the cells each chapter
glues with :mod:`microscope_support.book.glance`.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["Glued", "read_glued_values", "glued_table", "chapter_stem"]


@dataclass(frozen=True)
class Glued:
    """A glued output that is not a plain literal (figure, table, ...).

    Attributes
    ----------
    name : str
        The glue name.
    mime_types : tuple of str
        The MIME types of the stored output (``image/png``, ``text/html``, ...).
    text : str or None
        Its ``text/plain`` representation, if any.
    """

    name: str
    mime_types: tuple[str, ...]
    text: str | None


_NUMPY_SCALAR = re.compile(r"np\.(?:float|int|uint|bool_?)\w*\(([^()]*)\)")


def _parse_text(text: str) -> Any:
    try:
        return ast.literal_eval(_NUMPY_SCALAR.sub(r"\1", text))
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return None


def read_glued_values(path: str | Path) -> dict[str, Any]:
    """Values glued with ``myst_nb.glue`` in the executed notebook at ``path``.

    A value whose only output is ``text/plain`` holding a Python literal is returned parsed
    (numbers, strings, lists, dicts; ``np.float64(1.5)`` reads as 1.5); anything else
    (figures, tables) as :class:`Glued`.

    Parameters
    ----------
    path : str or Path
        The executed notebook (papermill's output, or a chapter of the built book).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If the file is not a notebook.
    """
    import nbformat

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"notebook {path} does not exist")
    try:
        notebook = nbformat.read(path, as_version=4)
    except Exception as error:  # nbformat raises several types for a file that is not a notebook
        raise ValueError(f"{path} is not a Jupyter notebook: {error}") from error
    values: dict[str, Any] = {}
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            scrap = output.get("metadata", {}).get("scrapbook", {})
            name = scrap.get("name")
            if name is None:
                continue
            # glue(..., display=False) stores the bundle under "application/papermill.record/<mime>"
            prefix = scrap.get("mime_prefix", "")
            data = {
                mime[len(prefix) :] if prefix and mime.startswith(prefix) else mime: value
                for mime, value in output.get("data", {}).items()
            }
            text = data.get("text/plain")
            parsed = _parse_text(text) if isinstance(text, str) and set(data) == {"text/plain"} else None
            if parsed is not None:
                values[name] = parsed
            else:
                values[name] = Glued(name, tuple(sorted(data)), text)
    return values


def chapter_stem(path: str | Path) -> str | None:
    """The chapter an executed notebook is a run of (None if unknown): the name its check
    cell (``check_notebook_parameters("ch2_model", ...)``) or its glue
    (``Chapter("ch2_model")``) gives, else its file name when that names a chapter.

    Parameters
    ----------
    path : str or Path
        The executed notebook (any file name: papermill's output may be ``out.ipynb``).
    """
    import nbformat

    notebook = nbformat.read(Path(path), as_version=4)
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        for pattern in (
            r"check_notebook_parameters\(\s*['\"]([A-Za-z0-9_]+)['\"]",
            r"Chapter\(\s*['\"]([A-Za-z0-9_]+)['\"]\s*\)",
        ):
            match = re.search(pattern, cell.source)
            if match:
                return match.group(1)
    stem = Path(path).stem
    return stem if re.fullmatch(r"ch\d+_[a-z0-9_]+", stem) else None


def _shown(value: Any) -> Any:
    if not isinstance(value, Glued):
        return value
    if any(mime.startswith("image/") for mime in value.mime_types):
        return "<figure>"
    if any(mime in ("text/html", "text/markdown") for mime in value.mime_types):
        return "<table>"
    return value.text if value.text is not None else "<output>"


def glued_table(path: str | Path, stem: str | None = None):
    """The glued values of an executed chapter as a table (one row per name).

    Parameters
    ----------
    path : path
        The executed notebook.
    stem : str, optional
        The chapter (``ch2_model``, ...) whose glue declarations
        (:mod:`microscope_support.book.chapters`) give the units and descriptions; found from
        the notebook when not given (see :func:`chapter_stem`).

    Returns
    -------
    pandas.DataFrame
        Columns ``name, value, unit, what``; a figure shows as ``<figure>``, a table as
        ``<table>``. Declared names come first, in declaration order.
    """
    import pandas as pd

    values = read_glued_values(path)
    if stem is None:
        stem = chapter_stem(path)
    declared: dict = {}
    if stem is not None:
        try:
            from microscope_support.book.glue import declarations

            declared = declarations(stem)
        except (ValueError, ImportError, AttributeError):
            declared = {}
    names = [name for name in declared if name in values] + [name for name in values if name not in declared]
    rows = []
    for name in names:
        entry = declared.get(name)
        rows.append(
            {
                "name": name,
                "value": _shown(values[name]),
                "unit": entry.unit if entry else "",
                "what": entry.what if entry else "",
            }
        )
    return pd.DataFrame(rows, columns=["name", "value", "unit", "what"])
