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

__all__ = ["LINE_CHARACTERS", "column_widths", "setup"]

#: Characters of body text that fit one line of the PDF's text block (A4, 10 pt FreeSerif).
LINE_CHARACTERS = 105
#: The widest a column may be, in characters, when the table is too wide for the line.
MAX_COLUMN_CHARACTERS = 48


def column_widths(
    rows: Sequence[Sequence[str]], line: int = LINE_CHARACTERS, widest: int = MAX_COLUMN_CHARACTERS
) -> list[int] | None:
    """Column widths, in characters, for a table with cells ``rows`` (header rows
    included), or None if its text fits the line in natural widths.

    Every column first gets its longest word (a fifth more: figures are wider than the
    average letter) and its padding; the rest of the line goes to the columns whose text is
    longer than that, in proportion to the excess, none beyond its longest cell or
    ``widest``. The widths include the cell padding (three characters).
    """
    if not rows:
        return None
    columns = max(len(row) for row in rows)
    natural = [1] * columns
    word = [1] * columns
    for row in rows:
        for index, cell in enumerate(row):
            text = " ".join(cell.split())
            natural[index] = max(natural[index], len(text))
            word[index] = max([word[index]] + [len(w) for w in text.split(" ")])
    # LaTeX takes the cell padding (2 \tabcolsep, about three characters) out of each width
    padding = 3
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


def _table_cells(table) -> list[list[str]]:
    from docutils import nodes

    rows = []
    for row in table.findall(nodes.row):
        rows.append([entry.astext() for entry in row.children if isinstance(entry, nodes.entry)])
    return rows


def _fit_tables(app, doctree, docname):
    if app.builder.format != "latex":
        return
    from docutils import nodes
    from sphinx import addnodes

    for table in doctree.findall(nodes.table):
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
        widths = column_widths(_table_cells(table))
        if widths is None or len(widths) != len(specs):
            continue
        for spec, width in zip(specs, widths):
            spec["colwidth"] = width
        table["classes"] = list(table.get("classes", [])) + ["colwidths-given"]


def setup(app):
    app.connect("doctree-resolved", _fit_tables)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
