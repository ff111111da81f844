"""Sphinx extension for the PDF of the book: tables that fit the page.

Sphinx's LaTeX writer sets a table of more than 30 rows (a ``longtable``) in columns of
their natural width, which run off the page when the text is long (Table 2.2 of chapter 2
with its descriptions), and a shorter one with ``tabulary``, which cannot break a long word
(a parameter name) and lets it run into the next column. For the LaTeX builder only, every
table whose text would not fit the line gets column widths from its content
(:func:`column_widths`: each column at least as wide as its longest word, at most a share
of the line), and the preamble of ``_config.yml`` sets such columns ragged-right instead of
justified. A table with its own ``tabularcolumns`` or ``:widths:`` keeps them.

Enabled in ``_config.yml`` (``sphinx.config.extensions``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["LINE_CHARACTERS", "SMALL_LINE_CHARACTERS", "HEADER_WIDTH", "column_widths", "setup"]

#: Characters of body text that fit one line of the PDF's text block (A4, 10 pt FreeSerif).
LINE_CHARACTERS = 105
#: The widest a column may be, in characters, when the table is too wide for the line.
MAX_COLUMN_CHARACTERS = 48
#: How much wider a header's letters are than the body's (the headers are set in bold sans).
HEADER_WIDTH = 1.3
#: Characters of a line in the small type a table gets when its longest words do not fit the
#: line in the normal table type (``\footnotesize`` against 10 pt body text).
SMALL_LINE_CHARACTERS = 130
#: The cell padding of such a table: half Sphinx's (about two characters of its type a cell).
SMALL_TABCOLSEP, SMALL_PADDING = "3pt", 2


def _unbreakable(word: str) -> int:
    """Characters of the longest piece of ``word`` that a line cannot break: LaTeX hyphenates
    a long word of letters (about in half), not a short one nor a number or a name."""
    if len(word) >= 8 and word.isalpha():
        return max(6, math.ceil(len(word) / 2) + 1)
    return len(word)


def column_widths(
    rows: Sequence[Sequence[str]],
    line: int = LINE_CHARACTERS,
    widest: int = MAX_COLUMN_CHARACTERS,
    header_rows: int = 0,
    padding: int = 3,
) -> list[int] | None:
    """Column widths, in characters, for a table with cells ``rows`` (header rows
    included), or None if its text fits the line in natural widths.

    Every column first gets its longest word (half of a long word of letters, which LaTeX
    hyphenates; a fifth more: figures are wider than the
    average letter; a header's words, the first ``header_rows`` rows, :data:`HEADER_WIDTH`
    times more, so that no header word is cut) and its padding; the rest of the line goes to
    the columns whose text is longer than that, in proportion to the excess, none beyond its
    longest cell or ``widest``. The widths include the cell padding ``padding`` (three
    characters at Sphinx's ``\\tabcolsep``).

    Parameters
    ----------
    rows : sequence of sequence of str
        The text of each cell, row by row, the header rows first.
    line : int
        Width of the line the table must fit [characters] (default :data:`LINE_CHARACTERS`).
    widest : int
        The widest a column may be [characters].
    header_rows : int
        How many of the first rows are header rows (their words set :data:`HEADER_WIDTH` times wider).
    padding : int
        The padding of each cell [characters].
    """
    if not rows:
        return None
    columns = max(len(row) for row in rows)
    natural = [1] * columns
    word = [1.0] * columns
    for number, row in enumerate(rows):
        scale = HEADER_WIDTH if number < header_rows else 1.0
        for index, cell in enumerate(row):
            text = " ".join(cell.split())
            natural[index] = max(natural[index], math.ceil(len(text) * scale))
            word[index] = max([word[index]] + [_unbreakable(w) * scale for w in text.split(" ")])
    # LaTeX takes the cell padding (2 \tabcolsep) out of each width
    if sum(natural) + padding * columns <= line:
        return None
    least = [min(natural[i], math.ceil(word[i] * 1.2)) + padding for i in range(columns)]
    most = [max(least[i], min(natural[i], widest) + padding) for i in range(columns)]
    spare = line - sum(least)
    excess = [most[i] - least[i] for i in range(columns)]
    if spare <= 0 or sum(excess) == 0:
        return least
    share = min(1.0, spare / sum(excess))
    return [least[i] + int(excess[i] * share) for i in range(columns)]


def _table_cells(table) -> tuple[list[list[str]], int]:
    """The cells of ``table`` row by row and the number of its header rows."""
    from docutils import nodes

    rows, headers = [], 0
    for row in table.findall(nodes.row):
        rows.append([entry.astext() for entry in row.children if isinstance(entry, nodes.entry)])
        headers += isinstance(row.parent, nodes.thead)
    return rows, headers


def _fit_tables(app, doctree, docname):
    if app.builder.format != "latex":
        return
    from docutils import nodes
    from sphinx import addnodes

    for table in list(doctree.findall(nodes.table)):
        if "colwidths-given" in table.get("classes", []):
            continue
        parent = table.parent
        index = parent.index(table) if parent is not None else 0
        if index > 0 and isinstance(parent[index - 1], addnodes.tabular_col_spec):
            continue
        groups = [child for child in table.children if isinstance(child, nodes.tgroup)]
        if len(groups) != 1:
            continue
        specs = [child for child in groups[0].children if isinstance(child, nodes.colspec)]
        cells, headers = _table_cells(table)
        widths = column_widths(cells, header_rows=headers)
        if widths is None or len(widths) != len(specs):
            continue
        if sum(widths) > LINE_CHARACTERS and parent is not None:
            # its longest words do not fit the line: smaller type, so that no word is cut
            widths = column_widths(cells, line=SMALL_LINE_CHARACTERS, header_rows=headers, padding=SMALL_PADDING)
            widths = widths or column_widths(cells, header_rows=headers)
            small = f"\\begingroup\\footnotesize\\setlength{{\\tabcolsep}}{{{SMALL_TABCOLSEP}}}"
            parent.insert(index, nodes.raw("", small, format="latex"))
            parent.insert(index + 2, nodes.raw("", "\\endgroup", format="latex"))
        for spec, width in zip(specs, widths):
            spec["colwidth"] = width
        table["classes"] = list(table.get("classes", [])) + ["colwidths-given"]


def setup(app):
    """Register the extension: fit the tables of the LaTeX builder's doctrees.

    Parameters
    ----------
    app : sphinx.application.Sphinx
    """
    app.connect("doctree-resolved", _fit_tables)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
