"""Tables of the book: real, numbered tables in the HTML and in the PDF.

A chapter shows a table by displaying :func:`table` in a cell tagged ``remove-input``::

    from microscope_support.book.tables import Column, table
    table(frame, "The initial design beside the thesis's model.", "tab-headline",
          [Column("configuration", "Configuration", "d"),
           Column("f1_hz", "First frequency (Hz)", ".2f"), ...])

The output is a ``text/markdown`` MyST ``{table}`` block around a pipe table (rendered with
``nb_render_markdown_format: myst``): Sphinx numbers it "Table N", ``{numref}`tab-headline```
refers to it, and the LaTeX builder typesets it as a table. Headers are words with units;
each column has its own format (the thesis's precision); booleans, index columns and
internal keys never reach the page; a missing value shows as an en dash, a value the
chapter's question does not define as "not defined". Wide tables scroll inside their own
box (the ``table-wide`` class) instead of running under the sidebar.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = [
    "Column",
    "table",
    "table_markdown",
    "format_value",
    "defined",
    "finite",
    "words_list",
    "MISSING",
    "NOT_DEFINED",
]

#: Shown for a missing value.
MISSING = "–"
#: Shown for a value the chapter's question does not define for the design (a settling time
#: of a mode that does not decay); glued as it is (:mod:`microscope_support.book.glue`).
NOT_DEFINED = "not defined"


@dataclass(frozen=True)
class Column:
    """One column of a book table: the frame's column, its header (words, unit in
    parentheses) and its format spec (``".2f"``, ``"+.1f"``, ``".3g"``, ``"d"``, ``""`` for
    text) or a function of the value returning the cell text."""

    key: str
    header: str
    format: str | Callable[[object], str] = ""


def format_value(value, spec: str | Callable[[object], str] = "") -> str:
    """One cell's text: ``spec`` applied to numbers, text as it is, booleans refused.

    - a missing value (None, NaN, pandas' NA) and an infinite number show as :data:`MISSING`
      (an en dash); the text :data:`~microscope_support.book.glue.NOT_DEFINED` shows as it is;
    - negative numbers carry a minus sign (U+2212), and a number that rounds to zero never
      shows a sign ("0.00", not "−0.00" or "+0.0");
    - an integer format (``"d"``, ``"+d"``, ``",d"``) takes an integer, or a float that holds
      a whole number (an integer column with a missing value is a float column in pandas);
      any other float raises ValueError, naming the value and the format;
    - booleans raise TypeError: a book table shows words, not True/False.
    """
    if callable(spec):
        return spec(value)
    if value is None or value is pd.NA or value is pd.NaT:
        return MISSING
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"a book table shows no booleans (got {value!r}): map them to words first")
    if isinstance(value, str):
        return value.replace("|", "\\|")
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if not math.isfinite(value):
            return MISSING
        if spec and spec[-1] == "d":
            if not value.is_integer():
                raise ValueError(f"the integer format {spec!r} cannot show the number {value!r}")
            return _signed(format(int(value), spec))
        return _signed(format(value, spec) if spec else f"{value:g}")
    if isinstance(value, (int, np.integer)):
        return _signed(format(int(value), spec if spec else "d"))
    return str(value)


def finite(value) -> bool:
    """Whether ``value`` is a finite number (not None, NaN, infinite or a text)."""
    try:
        return value is not None and not isinstance(value, str) and math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def defined(spec: str, missing: str = NOT_DEFINED, unit: str = "") -> Callable[[object], str]:
    """A cell format: ``spec`` (and ``unit``) for a finite number, ``missing`` for anything
    else (by default "not defined": a value the design does not define)."""
    return lambda value: format_value(float(value), spec) + unit if finite(value) else missing


def words_list(items, empty: str = "none") -> str:
    """``["A", "B", "C"]`` -> "A, B and C"; ``empty`` for no items."""
    items = [str(i) for i in items]
    if not items:
        return empty
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _signed(text: str) -> str:
    """The sign of a formatted number as the book shows it: no sign on a zero ("-0.0" reads
    as a sign error), U+2212 for a minus."""
    if _reads_as_zero(text):
        text = text.lstrip("+-")
    return "−" + text[1:] if text.startswith("-") else text


def _column_values(frame, key: str) -> list:
    """The values of one column as Python objects of the column's own type (iterating by
    row would turn the integers of a frame that mixes integers and floats into floats)."""
    return frame[key].tolist()


def table_markdown(
    frame,
    caption: str,
    name: str,
    columns: Sequence[Column] | None = None,
    wide: bool = False,
    align: Sequence[str] | None = None,
) -> str:
    """The MyST markdown of a numbered table (see the module docstring); ``columns`` None:
    every column of ``frame`` under its own name (a frame of cells already in words)."""
    if columns is None:
        columns = [Column(c, c) for c in frame.columns]
    missing = [c.key for c in columns if c.key not in frame.columns]
    if missing:
        raise KeyError(f"table {name!r}: columns {missing} are not in the frame (it has {list(frame.columns)})")
    headers = [c.header for c in columns]
    cells = [[format_value(value, c.format) for value in _column_values(frame, c.key)] for c in columns]
    rows = [list(row) for row in zip(*cells)] if cells else []
    if align is None:
        align = ["left" if all(_is_text(r[i]) for r in rows) else "right" for i in range(len(columns))]
    rule = {"left": ":---", "right": "---:", "center": ":---:"}
    lines = ["| " + " | ".join(headers) + " |", "| " + " | ".join(rule[a] for a in align) + " |"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    classes = "table-wide" if wide else "table-book"
    return "\n".join([f":::{{table}} {caption}", f":name: {name}", f":class: {classes}", "", *lines, ":::", ""])


def _reads_as_zero(text: str) -> bool:
    digits = text.lstrip("+-").rstrip("%").strip()
    try:
        return float(digits) == 0.0
    except ValueError:
        return False


def _is_text(cell: str) -> bool:
    stripped = cell.replace("−", "-").replace("+", "").replace("%", "").replace(",", "").strip()
    if stripped in (MISSING, NOT_DEFINED, ""):
        return True
    try:
        float(stripped)
        return False
    except ValueError:
        return True


def table(
    frame,
    caption: str,
    name: str,
    columns: Sequence[Column] | None = None,
    wide: bool = False,
    align: Sequence[str] | None = None,
):
    """A numbered book table as a displayable ``text/markdown`` object."""
    from IPython.display import Markdown

    return Markdown(table_markdown(frame, caption, name, columns, wide=wide, align=align))
