"""Display helpers shared by the chapter notebooks (glue and table styling only; no model logic)."""
from __future__ import annotations

import numpy as np


def glue_value(name: str, value, display: bool = False):
    """Glue a value for the text (myst-nb), numpy scalars as plain Python numbers
    (a glued ``np.float64`` cannot be formatted by ``{glue:text}`` roles)."""
    from myst_nb import glue

    glue(name, value.item() if isinstance(value, np.generic) else value, display=display)


def styled_table(table, precision: int = 3, columns: dict | None = None, formatter=None,
                 wide=(), na_rep: str = "-"):
    """A DataFrame styled for the book: columns selected and renamed (``columns``: old ->
    new), booleans as yes/no, ``precision`` decimals, ``wide`` text columns, no index."""
    if columns is not None:
        table = table[list(columns)].rename(columns=columns)
    table = table.apply(lambda c: c.map({True: "yes", False: "no"}) if c.dtype == bool else c)
    style = table.style.format(formatter, precision=precision, na_rep=na_rep)
    if wide:
        style = style.set_properties(subset=list(wide), **{"min-width": "16em", "text-align": "left"})
    return style.hide(axis="index")
