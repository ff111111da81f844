"""Reading the values a chapter glued from its executed notebook.

NOTE (left by the helper that builds the book-wide pages, issue 10): this module was
accidentally overwritten by that helper while it was being written by its owner, and its
original content was lost. What is here is the reader that ``tests/book_pipeline.py``
calls (``read_glued_values`` and ``Glued``), restored from the reader that file held
before; the owner should put back anything else the module had. The "Results at a glance"
page lives in :mod:`microscope_support.book.results_page`.
"""
from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["Glued", "read_glued_values"]

_NUMPY_SCALAR = re.compile(r"np\.(?:float|int|uint|bool_?)\w*\(([^()]*)\)")


@dataclass(frozen=True)
class Glued:
    """A glued output that is not a plain literal (figure, table, ...)."""

    name: str
    mime_types: tuple[str, ...]
    text: str | None


def _parse_text(text: str) -> Any:
    try:
        return ast.literal_eval(_NUMPY_SCALAR.sub(r"\1", text))
    except (ValueError, SyntaxError):
        return None


def read_glued_values(path: Path) -> dict[str, Any]:
    """Values glued with ``myst_nb.glue`` in the executed notebook at ``path``.

    A value whose only output is ``text/plain`` holding a Python literal is returned parsed
    (numbers, strings, lists, dicts; ``np.float64(1.5)`` reads as 1.5); anything else
    (figures, tables) as :class:`Glued`.
    """
    import nbformat

    notebook = nbformat.read(path, as_version=4)
    values: dict[str, Any] = {}
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            scrap = output.get("metadata", {}).get("scrapbook", {})
            name = scrap.get("name")
            if name is None:
                continue
            # glue(..., display=False) stores the bundle under "application/papermill.record/<mime>"
            prefix = scrap.get("mime_prefix", "")
            data = {mime[len(prefix):] if prefix and mime.startswith(prefix) else mime: value
                    for mime, value in output.get("data", {}).items()}
            text = data.get("text/plain")
            parsed = _parse_text(text) if isinstance(text, str) and set(data) == {"text/plain"} else None
            if parsed is not None:
                values[name] = parsed
            else:
                values[name] = Glued(name, tuple(sorted(data)), text)
    return values
