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

A chapter's tables are declared as data, ``book/chapters/<stem>_tables.yaml`` (caption,
columns, layout; :func:`declared_tables`), and shown with :func:`declared_table`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "TIMES_TEN",
    "Column",
    "table",
    "declared_table",
    "declared_tables",
    "table_markdown",
    "table_csv",
    "write_table_data",
    "format_value",
    "defined",
    "finite",
    "words_list",
    "MISSING",
    "NOT_DEFINED",
    "DATA_FOLDER",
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
    text) or a function of the value returning the cell text.

    Parameters
    ----------
    key : str
        The name of the frame's column the cells come from.
    header : str
        The column's header on the page: words, the unit in parentheses
        (``"First frequency (Hz)"``).
    format : str or callable, optional
        A format spec of :func:`format_value` (the thesis's precision), or a function of one
        value returning its cell text; ``""``: text as it is, numbers in ``g`` style.
    """

    key: str
    header: str
    format: str | Callable[[object], str] = ""


def format_value(value, spec: str | Callable[[object], str] = "") -> str:
    """One cell's text: ``spec`` applied to numbers, text as it is, booleans refused.

    - a missing value (None, NaN, pandas' NA) and an infinite number show as :data:`MISSING`
      (an en dash); the text :data:`~microscope_support.book.glue.NOT_DEFINED` shows as it is;
    - negative numbers carry a minus sign (U+2212), and a number that rounds to zero never
      shows a sign ("0.00", not "−0.00" or "+0.0");
    - a power of ten shows as ×10ⁿ, never in E-notation (``".3g"`` of 278000.0 is
      "2.78 × 10⁵", of 1e-14 "1 × 10⁻¹⁴");
    - an integer format (``"d"``, ``"+d"``, ``",d"``) takes an integer, or a float that holds
      a whole number (an integer column with a missing value is a float column in pandas);
      any other float raises ValueError, naming the value and the format;
    - booleans raise TypeError: a book table shows words, not True/False.

    Parameters
    ----------
    value : object
        The cell's value: a number (in the unit of its column's header), a text, or missing
        (None, NaN, pandas' NA).
    spec : str or callable, optional
        A format spec (``".2f"``, ``"+.1f"``, ``".3g"``, ``"d"``; ``""``: ``g`` style for a
        float, ``d`` for an integer), or a function of the value returning the cell text
        (then applied to every value as it is).
    """
    if callable(spec):
        return spec(value)
    if value is None or value is pd.NA or value is pd.NaT:
        return MISSING
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"a book table shows no booleans (got {value!r}): map them to words first")
    if isinstance(value, str):
        return minus_signs(value).replace("|", "\\|")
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
    """Whether ``value`` is a finite number (not None, NaN, infinite or a text).

    Parameters
    ----------
    value : object
        Any value (a cell of a table, a glued value).
    """
    try:
        return value is not None and not isinstance(value, str) and math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def defined(spec: str, missing: str = NOT_DEFINED, unit: str = "") -> Callable[[object], str]:
    """A cell format: ``spec`` (and ``unit``) for a finite number, ``missing`` for anything
    else (by default "not defined": a value the design does not define).

    Parameters
    ----------
    spec : str
        The format spec of a finite number (as :func:`format_value`).
    missing : str, optional
        The cell text of anything else (None, NaN, infinite, a text).
    unit : str, optional
        Text appended to a formatted number as it is (with any space it needs); empty for a
        column whose header carries the unit.
    """
    return lambda value: format_value(float(value), spec) + unit if finite(value) else missing


def words_list(items, empty: str = "none") -> str:
    """``["A", "B", "C"]`` -> "A, B and C"; ``empty`` for no items.

    Parameters
    ----------
    items : iterable
        The items, in order; each shown as its ``str``.
    empty : str, optional
        The text for no items.
    """
    items = [str(i) for i in items]
    if not items:
        return empty
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


#: A hyphen that stands for a minus: before a digit, not inside a word, a range or a number.
_HYPHEN_MINUS = re.compile(r"(?<![\w\-−.)\]%])-(?=\.?\d)")


def minus_signs(text: str) -> str:
    """``text`` with the minus sign U+2212 where a hyphen stands for one ("axis 3 -20" reads
    "axis 3 −20"; "10-90 %", "tab-4-4" and "1e-14" keep theirs).

    >>> minus_signs("from -20 % to +20 %, 10-90 %")
    'from −20 % to +20 %, 10-90 %'
    """
    return _HYPHEN_MINUS.sub("−", text)


_SUPERSCRIPT = str.maketrans("0123456789-+", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺")

#: Between a mantissa and its power of ten: no-break spaces, so that "2.78 × 10⁵" never
#: breaks across two lines of a narrow table column.
TIMES_TEN = "\u00a0×\u00a010"


def _powers_of_ten(text: str) -> str:
    """``2.78e+05`` as ``2.78 × 10⁵`` (and ``1e-14`` as ``1 × 10⁻¹⁴``): the book writes no
    E-notation."""
    mantissa, sep, exponent = text.replace("E", "e").partition("e")
    if not sep:
        return text
    if _reads_as_zero(mantissa):
        return mantissa.lstrip("+-")
    power = str(int(exponent)).translate(_SUPERSCRIPT)
    return f"{mantissa}{TIMES_TEN}{power}"


def _signed(text: str) -> str:
    """The sign of a formatted number as the book shows it: no sign on a zero ("-0.0" reads
    as a sign error), U+2212 for a minus, powers of ten as ×10ⁿ."""
    if _reads_as_zero(text):
        text = text.lstrip("+-")
    text = _powers_of_ten(text)
    return "−" + text[1:] if text.startswith("-") else text


def table_markdown(
    frame,
    caption: str,
    name: str,
    columns: Sequence[Column] | None = None,
    wide: bool = False,
    align: Sequence[str] | None = None,
) -> str:
    """The MyST markdown of a numbered table (see the module docstring); ``columns`` None:
    every column of ``frame`` under its own name (a frame of cells already in words).

    Parameters
    ----------
    frame : pandas.DataFrame
        The table's data, one row a table row; its columns include every ``Column.key``.
    caption : str
        The table's caption (after "Table N").
    name : str
        The table's label, for ``{numref}`` (``"tab-headline"``).
    columns : sequence of Column, optional
        The shown columns, in order (key, header, format); None: every column of ``frame``.
    wide : bool, optional
        Whether the table scrolls inside its own box (class ``table-wide``) instead of
        fitting the text's width (``table-book``).
    align : sequence of str, optional
        One of ``"left"``, ``"right"``, ``"center"`` per column; None: left for a column of
        text, right for a column of numbers.

    Raises
    ------
    KeyError
        If a column's key is not a column of ``frame`` (the message names them).
    """
    if columns is None:
        columns = [Column(c, c) for c in frame.columns]
    missing = [c.key for c in columns if c.key not in frame.columns]
    if missing:
        raise KeyError(f"table {name!r}: columns {missing} are not in the frame (it has {list(frame.columns)})")
    headers = [c.header for c in columns]
    # by column, as Python objects of the column's own type (iterating by row would turn
    # the integers of a frame that mixes integers and floats into floats)
    cells = [[format_value(value, c.format) for value in frame[c.key].tolist()] for c in columns]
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
    stripped = cell.split(TIMES_TEN)[0].replace("−", "-").replace("+", "").replace("%", "").replace(",", "").strip()
    if stripped in (MISSING, NOT_DEFINED, ""):
        return True
    try:
        float(stripped)
        return False
    except ValueError:
        return True


#: Where the build writes each table's data, relative to the HTML root (``book/_static``
#: is a static path of the book, so ``_static/tables/<name>.csv``; not ``data``, which the
#: book's ``exclude_patterns`` keep out of the build).
DATA_FOLDER = "_static/tables"
#: Key of a table's data in its notebook output's metadata.
DATA_KEY = "book_table"


def code(name) -> str:
    """A name the reader types (a design variable, a file) in code font, as a column format:
    ``Column("name", "Variable", code)``.

    >>> code("support_inclination")
    '`support_inclination`'
    """
    return f"`{name}`"


def table_csv(frame, columns: Sequence[Column]) -> str:
    """The data of a book table as CSV: the shown columns under their headers (words and
    units), numbers unrounded, missing values empty.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table's data, one row a table row.
    columns : sequence of Column
        The shown columns, in order; their keys select the frame's columns, their headers
        name the CSV's (their formats are not applied).
    """
    data = frame[[c.key for c in columns]].copy()
    data.columns = [c.header for c in columns]
    return data.to_csv(index=False, lineterminator="\n")  # floats as their shortest repr


def _download_link(name: str) -> str:
    # Raw HTML: the HTML book links the file; the PDF (LaTeX) drops the line.
    href = f"../{DATA_FOLDER}/{name}.csv"
    return f'<p class="table-download"><a href="{href}" download>Download the data of this table (CSV)</a></p>'


class _BookTable:
    """A displayable table: its MyST markdown, and its data (CSV) in the output's metadata,
    which the build writes next to the HTML (:func:`write_table_data`)."""

    def __init__(self, markdown: str, name: str, csv: str):
        self.markdown, self.name, self.csv = markdown, name, csv

    def _repr_markdown_(self):
        return self.markdown, {DATA_KEY: {"name": self.name, "csv": self.csv}}

    def __repr__(self) -> str:  # text/plain: the same on every run (no object address)
        return self.markdown

    @property
    def data(self) -> str:
        """The markdown, as :class:`IPython.display.Markdown` names it (the tests read it)."""
        return self.markdown


def table(frame, caption: str, name: str, columns: Sequence[Column] | None = None, **layout):
    """A numbered book table as a displayable ``text/markdown`` object, with a link to its
    data as CSV (written by the build, :func:`write_table_data`); ``columns`` and ``layout``
    (``wide``, ``align``) as in :func:`table_markdown`.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table's data, one row a table row.
    caption : str
        The table's caption.
    name : str
        The table's label, for ``{numref}``, and the stem of its CSV file.
    columns : sequence of Column, optional
        The shown columns, in order; None: every column of ``frame`` under its own name.
    **layout
        ``wide`` and ``align`` of :func:`table_markdown`.
    """
    columns = [Column(c, c) for c in frame.columns] if columns is None else columns
    markdown = table_markdown(frame, caption, name, columns, **layout)
    return _BookTable(markdown + "\n" + _download_link(name) + "\n", name, table_csv(frame, columns))


@cache
def declared_tables(stem: str) -> dict[str, dict]:
    """The table declarations of chapter ``stem``: ``book/chapters/<stem>_tables.yaml``, one
    entry a table (by its name), with its ``caption``, its ``columns`` (each ``[key, header]``
    or ``[key, header, format]``; none: every column of a frame of words under its own name)
    and optionally ``wide`` and ``align``.

    Parameters
    ----------
    stem : str
        The chapter's stem (``"ch2_model"``).
    """
    from importlib.resources import files

    import yaml

    text = files("microscope_support.book.chapters").joinpath(f"{stem}_tables.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


def _declared_format(spec: str, formats: Mapping[str, Callable[[object], str]]):
    """A column format of a declaration: a name of ``formats``, ``"defined SPEC [MISSING]"``
    for :func:`defined`, else a format spec."""
    if spec in formats:
        return formats[spec]
    if spec.startswith("defined "):
        return defined(*spec.split(" ", 2)[1:])
    return spec


def declared_table(
    stem: str,
    name: str,
    frame=None,
    formats: Mapping[str, Callable[[object], str]] | None = None,
    placeholder: tuple[str, str] | None = None,
    extra_columns: Sequence[Column] = (),
    align: Sequence[str] | None = None,
    **fields,
):
    """Table ``name`` of chapter ``stem`` as its declaration says (:func:`declared_tables`),
    on ``frame``.

    ``fields`` fill the ``{placeholders}`` of the name, caption, keys, headers and formats
    (:meth:`str.format`); ``formats`` are the chapter's named column formats;
    ``extra_columns`` follow the declared ones; ``align`` replaces the declared alignment
    (for a table whose columns the chapter adds). ``placeholder`` (cell text, caption note)
    stands for a table that was not computed: one row of that text under the same headers,
    the note after the caption.

    Parameters
    ----------
    stem : str
        The chapter's stem (``"ch2_model"``): its declarations are
        ``book/chapters/<stem>_tables.yaml``.
    name : str
        The table's name in that file (with ``{placeholders}`` filled by ``fields``, also
        its label).
    frame : pandas.DataFrame, optional
        The table's data; not used with ``placeholder``.
    formats : mapping of str to callable, optional
        The chapter's named column formats (name -> function of the value returning the cell
        text), used where a declared column's format is that name.
    placeholder : tuple of (str, str), optional
        For a table that was not computed: the text of its one row's cells, and a note
        appended to the caption.
    extra_columns : sequence of Column, optional
        Columns shown after the declared ones (columns the chapter computes).
    align : sequence of str, optional
        One of ``"left"``, ``"right"``, ``"center"`` per column, replacing the declared
        alignment.
    **fields
        Values of the ``{placeholders}`` of the declaration's name, caption, keys, headers
        and formats.

    Raises
    ------
    KeyError
        If the chapter declares no table ``name``.
    """
    spec = declared_tables(stem).get(name)
    if spec is None:
        raise KeyError(f"chapter {stem!r} declares no table {name!r} (book/chapters/{stem}_tables.yaml)")
    name, caption = name.format(**fields), spec["caption"].format(**fields)
    named = {"code": code, **(formats or {})}  # the chapter's formats and code font
    columns = None
    if "columns" in spec:
        columns = [
            Column(key.format(**fields), header.format(**fields), _declared_format(fmt.format(**fields), named))
            for key, header, fmt in (c if len(c) == 3 else (*c, "") for c in spec["columns"])
        ] + list(extra_columns)
    layout = {"wide": spec.get("wide", False), "align": spec.get("align") if align is None else align}
    if placeholder is not None:
        cell, note = placeholder
        frame = pd.DataFrame([{c.key: cell for c in columns}])
        columns, caption, layout = [Column(c.key, c.header) for c in columns], caption + note, {}
    return table(frame, caption, name, columns, **layout)


def write_table_data(notebooks: Sequence, html_static: Path) -> list[Path]:
    """Write the data of every book table of the executed ``notebooks`` as
    ``<html_static>/tables/<name>.csv`` (the targets of the tables' download links).

    Parameters
    ----------
    notebooks : sequence of path
        Executed chapter notebooks.
    html_static : path
        The book's static folder (``book/_static`` of the tree Sphinx builds).
    """
    import nbformat

    folder = Path(html_static) / Path(DATA_FOLDER).name
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for path in notebooks:
        notebook = nbformat.read(str(path), as_version=4)
        for cell in notebook.cells:
            for output in cell.get("outputs", []):
                # IPython keys the metadata of a _repr_markdown_ by its MIME type.
                data = output.get("metadata", {}).get("text/markdown", {}).get(DATA_KEY)
                if data:
                    target = folder / f"{data['name']}.csv"
                    target.write_text(data["csv"], encoding="utf-8")
                    written.append(target)
    return written
