"""The book's "Results at a glance" (``book/results.md``): its rows, computed by the chapters.

Each chapter module under :mod:`microscope_support.book.chapters` lists its headline results
in a tuple ``GLANCE`` of :class:`Row`; each :class:`Quantity` of a row names

- the glue name(s) of the chapter's value (declared in the chapter's ``GLUED``, whose unit
  it shows);
- the thesis's printed value, read through :mod:`microscope_support.thesis.headline` from
  ``data/thesis`` (never typed here);
- how it is compared (relative in %, or absolute) and the tolerance within which it counts
  as *reproduced*; the verdict when it is outside is the row's ``if_differs``.

At its end, a chapter notebook glues its rows' cells with :func:`glue_rows`; the page
``book/results.md`` is plain MyST that pastes them (``{glue:text}`` from each notebook),
its prose (what each row is, why a tolerance, the explanations) written there. The verdict
of a row and the chapter's count of verdicts are the only sentences made here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from microscope_support.book.glue import NOT_DEFINED, Declared
from microscope_support.book.tables import format_value
from microscope_support.thesis.headline import ThesisValue, column_range, thesis_value

__all__ = ["Quantity", "Row", "VERDICTS", "CELLS", "single_row", "largest_difference", "cell_name", "declarations"]
__all__ += ["row_cells", "summary", "glue_rows"]

#: The verdicts a row can carry, in words.
VERDICTS = ("reproduced", "differs, explained", "thesis erratum", "beyond the thesis", NOT_DEFINED)
#: The glued cells of a row (a row beyond the thesis has only its value, ``book``).
CELLS = ("thesis", "book", "difference", "within", "verdict")
#: A no-break space: a value and its unit never part.
NBSP = "\u00a0"


@dataclass(frozen=True)
class Quantity:
    """One number (or range, two glue names) of a row: the thesis's and the book's.

    ``difference`` is ``"relative"`` (in %) or ``"absolute"`` (in the unit; percentage
    points for a value in %), ``tolerance`` in the same terms. ``unit`` defaults to the
    declared unit of the first glue name. ``kind="text"`` is shown, never compared;
    ``kind="largest difference"``: the glued value *is* the largest absolute difference over
    a thesis table, ``thesis`` the range of that table's values. ``at_least``: a thesis claim
    of a lower bound, reproduced when the book's value is not below it. ``thesis_format``
    shows the thesis's value at its own precision.

    Parameters
    ----------
    book : tuple of str
        The glue name(s) of the chapter's value: one, or two for a range.
    thesis : tuple of ThesisValue or float, optional
        The thesis's printed value(s), one per glue name (for ``kind="largest difference"``
        the two ends of the thesis table's range); empty for a value the thesis does not
        give.
    format : str, optional
        The format spec of the values (the thesis's precision).
    difference : str, optional
        ``"relative"`` (in %) or ``"absolute"`` (in the unit).
    tolerance : float, optional
        The largest difference that counts as reproduced, in the terms of ``difference``
        (%, or the unit; percentage points for a value in %); 0: exact; None only where
        nothing is compared (a text, a row beyond the thesis).
    difference_format : str, optional
        The format spec of the difference; None: ``format`` with a sign.
    kind : str, optional
        ``"number"``, ``"text"`` (shown, never compared) or ``"largest difference"``.
    at_least : bool, optional
        Whether the thesis claims a lower bound (reproduced when the book's value is not
        below it).
    thesis_format : str, optional
        The format spec of the thesis's value; None: ``format``.
    unit : str, optional
        The unit shown beside the values; None: the declared unit of ``book[0]``.

    Raises
    ------
    ValueError
        If ``difference`` or ``kind`` is not one of its words, or the thesis values do not
        match the glue names in number.
    """

    book: tuple[str, ...]
    thesis: tuple[ThesisValue | float, ...] = ()
    format: str = ".2f"
    difference: str = "relative"
    tolerance: float | None = None
    difference_format: str | None = None
    kind: str = "number"
    at_least: bool = False
    thesis_format: str | None = None
    unit: str | None = None

    def __post_init__(self):
        if self.difference not in ("relative", "absolute"):
            raise ValueError(f"difference={self.difference!r}: must be 'relative' or 'absolute'")
        if self.kind not in ("number", "text", "largest difference"):
            raise ValueError(f"kind={self.kind!r}: must be 'number', 'text' or 'largest difference'")
        if self.thesis and len(self.thesis) != len(self.book) and self.kind != "largest difference":
            raise ValueError(f"{self.book}: {len(self.thesis)} thesis values for {len(self.book)} book values")


@dataclass(frozen=True)
class Row:
    """One line of the results table: ``key`` (its glue names are ``glance_<key>_<cell>``),
    its quantities, the verdict outside the tolerances, and whether it is new work.

    Parameters
    ----------
    key : str
        The row's key (``"t412-config1"``); its cells' glue names are
        ``glance_<key>_<cell>`` (:func:`cell_name`).
    quantities : tuple of Quantity
        The row's numbers (or texts), in the order shown.
    if_differs : str, optional
        The verdict when a quantity is outside its tolerance: ``"differs, explained"`` or
        ``"thesis erratum"``.
    beyond : bool, optional
        Whether the row is new work beyond the thesis: only the book's value is shown, never
        compared.

    Raises
    ------
    ValueError
        If ``if_differs`` is not one of its words, or a compared quantity of a row within the
        thesis has no tolerance.
    """

    key: str
    quantities: tuple[Quantity, ...]
    if_differs: str = "differs, explained"
    beyond: bool = False

    def __post_init__(self):
        if self.if_differs not in ("differs, explained", "thesis erratum"):
            raise ValueError(
                f"row {self.key!r}: if_differs={self.if_differs!r} must be 'differs, explained' or 'thesis erratum'"
            )
        if not self.beyond and any(q.tolerance is None and q.kind != "text" for q in self.quantities):
            raise ValueError(f"row {self.key!r}: every compared quantity needs a tolerance")

    @property
    def cells(self) -> tuple[str, ...]:
        return ("book",) if self.beyond else CELLS


def single_row(key: str, name: str, thesis, *comparison, if_differs: str = "differs, explained", **options) -> Row:
    """A row of one quantity: the glued value ``name`` against the thesis's.

    Parameters
    ----------
    key : str
        The row's key.
    name : str
        The glue name of the book's value.
    thesis : str or tuple of ThesisValue
        The name of a thesis scalar (:meth:`ThesisValue.scalar`), or the thesis values.
    *comparison
        :class:`Quantity`'s format, difference, tolerance and difference format.
    if_differs : str
        The row's verdict outside the tolerance.
    **options
        Further fields of the :class:`Quantity`.
    """
    values = (ThesisValue.scalar(thesis),) if isinstance(thesis, str) else tuple(thesis)
    return Row(key, (Quantity((name,), values, *comparison, **options),), if_differs)


def largest_difference(name: str, table: str, column: str, unit: str, *comparison) -> Quantity:
    """A quantity whose glued value is the largest difference over a column of a thesis table.

    Parameters
    ----------
    name : str
        The glue name of the largest difference.
    table, column : str
        The thesis table (a file stem of ``data/thesis``) and its column; the thesis's side of
        the row is that column's range.
    unit : str
        The unit of the column's values.
    *comparison
        :class:`Quantity`'s format, difference, tolerance and difference format.
    """
    return Quantity((name,), column_range(table, column), *comparison, kind="largest difference", unit=unit)


def cell_name(key: str, cell: str) -> str:
    """The glue name of one cell of row ``key`` (``t412-config1``, ``verdict`` ->
    ``glance_t412_config1_verdict``).

    Parameters
    ----------
    key : str
        The row's key (:attr:`Row.key`).
    cell : str
        One of :data:`CELLS`.
    """
    return f"glance_{key.replace('-', '_')}_{cell}"


def declarations(rows: Sequence[Row]) -> tuple[Declared, ...]:
    """The glue declarations of a chapter's rows' cells and of its summary (texts).

    Parameters
    ----------
    rows : sequence of Row
        The chapter's rows (its ``GLANCE``).
    """
    out = [
        Declared(cell_name(row.key, cell), "", "", f"results at a glance, {row.key}: {cell}", "text")
        for row in rows
        for cell in row.cells
    ]
    out.append(Declared("glance_summary", "", "", "results at a glance: the verdicts of the chapter's rows", "text"))
    out.append(Declared("glance_design", "", "", "results at a glance: the design the verdicts judge", "text"))
    return tuple(out)


def _number(value) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def _with_unit(text: str, unit: str) -> str:
    return f"{text}{NBSP}{unit}" if unit else text


def _fmt(value: float, spec: str) -> str:
    return format_value(int(round(value)) if spec.endswith("d") else float(value), spec)


def _thesis_number(where) -> float:
    return float(where) if isinstance(where, (int, float)) else thesis_value(where)


def _range_text(values, spec: str, unit: str) -> str:
    """One value, or the two ends of a range, formatted with ``spec`` and the unit."""
    return _with_unit("–".join(_fmt(v, spec) for v in values), unit)


def _inside(difference: float, tolerance: float) -> bool:
    """Whether a difference is within the tolerance (one that prints as the tolerance is)."""
    return abs(difference) <= tolerance * (1 + 1e-9) + 1e-12


def row_cells(row: Row, values: Mapping[str, object], units: Mapping[str, str]) -> dict[str, str]:
    """The cells of one row as text (``CELLS``; ``verdict`` one of :data:`VERDICTS`), from the
    chapter's glued ``values`` (name -> value; a missing name or :data:`NOT_DEFINED` makes
    the row "not defined") and the declared ``units`` (name -> unit).

    Parameters
    ----------
    row : Row
        The row.
    values : mapping of str to object
        The chapter's glued values, by glue name (numbers in their declared unit, or texts).
    units : mapping of str to str
        The declared unit of each glue name (``"Hz"``, ``"%"``, ``""``).
    """
    thesis, book, difference, within, inside = [], [], [], [], []
    missing = False
    for q in row.quantities:
        raw = [values.get(name) for name in q.book]
        unit = units.get(q.book[0], "") if q.unit is None else q.unit
        difference_unit = "%" if q.difference == "relative" else ("pp" if unit == "%" else unit)
        tolerance = "exact" if not q.tolerance else _with_unit(f"±{q.tolerance:g}", difference_unit)
        if q.kind == "text":
            texts = [v if isinstance(v, str) and v else NOT_DEFINED for v in raw]
            missing |= NOT_DEFINED in texts
            book.append(" – ".join(texts))
            continue
        numbers = [_number(v) for v in raw]
        printed = [_thesis_number(t) for t in q.thesis]
        shown = _range_text(printed, q.thesis_format or q.format, unit)
        if q.kind == "largest difference":
            thesis.append(shown)
            within.append(tolerance)
            if numbers[0] is None:
                missing = True
                difference.append(NOT_DEFINED)
            else:
                spec = (q.difference_format or q.format).lstrip("+")
                difference.append(f"at{NBSP}most {_with_unit(_fmt(abs(numbers[0]), spec), difference_unit)}")
                inside.append(_inside(numbers[0], q.tolerance))
            continue
        undefined = any(v is None for v in numbers)
        missing |= undefined
        book.append(NOT_DEFINED if undefined else _range_text(numbers, q.format, unit))
        if not q.thesis:
            continue
        thesis.append(f"at{NBSP}least {shown}" if q.at_least else shown)
        within.append(f"not{NBSP}below" if q.at_least else tolerance)
        if undefined:
            difference.append(NOT_DEFINED)
            continue
        if q.difference == "relative":
            diffs = [(b / t - 1.0) * 100.0 for b, t in zip(numbers, printed)]
        else:
            diffs = [b - t for b, t in zip(numbers, printed)]
        if q.at_least:
            inside.append(all(b >= t for b, t in zip(numbers, printed)))
        else:
            inside.append(all(_inside(d, q.tolerance) for d in diffs))
        spec = q.difference_format or ("+" + q.format)
        difference.append(_with_unit(" / ".join(_fmt(d, spec) for d in diffs), difference_unit))
    if row.beyond:
        verdict = "beyond the thesis"
    elif missing:
        verdict = NOT_DEFINED
    else:
        verdict = "reproduced" if all(inside) else row.if_differs
    dash = "–"
    return {
        "thesis": ", ".join(thesis) or dash,
        "book": dash if all(cell == dash for cell in book) else ", ".join(book),
        "difference": ", ".join(difference) or dash,
        "within": ", ".join(within) or dash,
        "verdict": verdict,
    }


def summary(verdicts: Sequence[str]) -> str:
    """How many rows got each verdict, in words (``"9 rows: 8 reproduced, 1 thesis erratum"``).

    Parameters
    ----------
    verdicts : sequence of str
        The verdict of each row, each one of :data:`VERDICTS`.
    """
    counts = [f"{verdicts.count(v)} {v}" for v in VERDICTS if verdicts.count(v)]
    return f"{len(verdicts)} row{'s' if len(verdicts) != 1 else ''}: {', '.join(counts) or 'none'}"


def _design(design_overrides: Mapping[str, object] | None) -> str:
    if not design_overrides:
        return "the thesis's design"
    names = ", ".join(f"{name}" for name in design_overrides)
    return f"a design with overrides ({names}), so its verdicts do not judge the reproduction"


def glue_rows(chapter, rows: Sequence[Row], design_overrides: Mapping[str, object] | None = None) -> dict[str, str]:
    """Glue the cells of ``rows`` from the values ``chapter``
    (a :class:`~microscope_support.book.glue.Chapter`) glued so far, the chapter's summary
    of the verdicts and the design they judge; returns the glued texts.

    Parameters
    ----------
    chapter : Chapter
        The chapter's glue (:class:`~microscope_support.book.glue.Chapter`), which declares
        the rows' cells and holds the values glued so far.
    rows : sequence of Row
        The chapter's rows (its ``GLANCE``).
    design_overrides : mapping of str to object, optional
        The notebook's design overrides (design variable name -> value, SI); any: the
        verdicts judge that design, not the thesis's, and ``glance_design`` says so.
    """
    units = {name: entry.unit for name, entry in chapter.declared.items()}
    texts: dict[str, str] = {}
    verdicts = []
    for row in rows:
        cells = row_cells(row, chapter.values, units)
        verdicts.append(cells["verdict"])
        texts.update({cell_name(row.key, cell): cells[cell] for cell in row.cells})
    texts["glance_summary"] = summary(verdicts)
    texts["glance_design"] = _design(design_overrides)
    chapter.glue_many(texts)
    return texts
