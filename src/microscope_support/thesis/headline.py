"""The thesis's headline results as printed, read from ``data/thesis`` (for the book's
"Results at a glance", :mod:`microscope_support.book.results`).

One accessor, :func:`thesis_value`, names a printed value by its table (a file stem of
``data/thesis``), its column and the row it sits in, so that a page can say *which* printed
number it compares with; :func:`table_3_2_ratio_range` is the one value of the page that the
thesis gives only in words (section 3.1.1: "about two to three times") and that is
recomputed here from its Table 3.2.
"""

from __future__ import annotations

from dataclasses import dataclass

from microscope_support import data_files

__all__ = ["ThesisValue", "thesis_value", "column_range", "table_3_2_ratio_range"]


@dataclass(frozen=True)
class ThesisValue:
    """Where one printed value of the thesis is stored.

    ``table`` is a file stem of ``data/thesis`` (``"scalar_results"`` for the scalars, read
    by ``key``); ``column`` the column holding the value; ``row`` a (column, value) pair that
    selects the row (e.g. ``("configuration", 4)``, ``("mu", 0.10)``, ``("quantity", "m1")``),
    or ``None`` for the number of rows of the table. ``source`` is the place in the thesis
    in words (``"Table 4.12"``).

    Parameters
    ----------
    table : str
        File stem of ``data/thesis``.
    column : str
        The column holding the value.
    row : (str, object) or None
        (column, value) selecting the row; None: the number of rows.
    source : str
        The place in the thesis, in words.
    """

    table: str
    column: str = "value"
    row: tuple[str, object] | None = None
    source: str = ""

    @classmethod
    def scalar(cls, key: str, source: str = "") -> ThesisValue:
        """A value of ``data/thesis/scalar_results.csv`` by its key.

        Parameters
        ----------
        key : str
            Key of ``data/thesis/scalar_results.csv``.
        source : str
            The place in the thesis, in words.
        """
        return cls("scalar_results", "value", ("key", key), source)


def thesis_value(where: ThesisValue) -> float:
    """The printed value stored at ``where``.

    Parameters
    ----------
    where : ThesisValue
        Where the value is stored.

    Raises
    ------
    ValueError
        If the table does not exist (the message lists the tables).
    KeyError
        If the column or the row does not exist, or the row is not unique.
    """
    if where.table == "scalar_results" and where.row is not None and where.row[0] == "key":
        return data_files.scalar(str(where.row[1]))
    table = data_files.read_table(where.table)
    if where.row is None:
        return float(len(table))
    key_column, key = where.row
    if key_column not in table.columns or where.column not in table.columns:
        raise KeyError(
            f"{where.table}.csv has no column {key_column!r} or {where.column!r}; columns: {list(table.columns)}"
        )
    keys = table[key_column]
    if isinstance(key, float):
        match = table[(keys.astype(float) - key).abs() < 1e-9]
    else:
        match = table[keys.astype(str) == str(key)]
    if len(match) != 1:
        raise KeyError(
            f"{where.table}.csv: {len(match)} rows with {key_column} = {key!r} (one expected); values: {keys.tolist()}"
        )
    return float(match[where.column].iloc[0])


def column_range(table: str, column: str) -> tuple[float, float]:
    """Smallest and largest value of one column of a thesis table (e.g. the first natural
    frequencies of Table 4.12 over its six configurations).

    Parameters
    ----------
    table : str
        File stem of ``data/thesis``.
    column : str
        The column.

    Raises
    ------
    KeyError
        If the table has no such column.
    """
    frame = data_files.read_table(table)
    if column not in frame.columns:
        raise KeyError(f"{table}.csv has no column {column!r}; columns: {list(frame.columns)}")
    values = frame[column].astype(float)
    return float(values.min()), float(values.max())


def table_3_2_ratio_range() -> tuple[float, float]:
    """Smallest and largest ratio of measured to modelled centre-of-mass deflection in the
    thesis's Table 3.2 (configuration 4, F_z = -10 N), over the five bodies; the thesis
    words it as "about two to three times" (section 3.1.1)."""
    table = data_files.read_table("table_3_2_com_deflection")
    ratio = table["measured_mm"].astype(float) / table["modelled_mm"].astype(float)
    return float(ratio.min()), float(ratio.max())
