"""The glue contract between the chapter notebooks, the book's pages and the tests.

Every value a chapter pastes into its prose (``{glue:text}`name:.2f` ``), into another
page (``{glue:text}`../notebooks/ch2_model.ipynb::name:.2f` ``) or that the smoke tests
check is *declared once*, in the chapter's module under
:mod:`microscope_support.book.chapters` (a tuple ``GLUED`` of :class:`Declared`): its
name, unit, display format and what it is. A notebook glues through :class:`Chapter`::

    from microscope_support.book.glue import Chapter
    chapter = Chapter("ch2_model")
    chapter.glue("f1_config4_model", result.frequencies_hz[0])

which refuses a name that is not declared. ``tests/test_glue_contract.py`` checks the other
direction: every declared name is produced by the executed notebook, and every glue
reference in the notebooks' markdown and in ``book/*.md`` is declared with the same format.

A value that the chapter's question does not define for a design (a settling time beyond
the simulated window, a mode that does not exist) is glued as :data:`NOT_DEFINED`, the text
"not defined", never as NaN.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["Declared", "Chapter", "NOT_DEFINED", "declarations", "glue_value"]

#: What a glued number shows where the chapter's question has no answer for the design.
NOT_DEFINED = "not defined"

KINDS = ("number", "integer", "text", "figure", "table")


@dataclass(frozen=True)
class Declared:
    """One glued name of a chapter.

    ``format`` is the format spec the pages use for it (``".2f"``, ``"+.1f"``, ``"d"``;
    empty for text, figures and tables); ``unit`` is the unit shown beside it (``"Hz"``,
    ``"%"``, ``"pp"``, ``""``); ``what`` says what it is, in words.
    """

    name: str
    unit: str
    format: str
    what: str
    kind: str = "number"

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"glued name {self.name!r}: kind {self.kind!r} is not one of {KINDS}")


@lru_cache(maxsize=None)
def declarations(stem: str) -> dict[str, Declared]:
    """The declared glue names of chapter ``stem`` (e.g. ``"ch2_model"``), by name."""
    try:
        module = importlib.import_module(f"microscope_support.book.chapters.{stem}")
    except ModuleNotFoundError as error:
        raise ValueError(f"chapter {stem!r} has no glue declaration module "
                         f"microscope_support.book.chapters.{stem}") from error
    table: dict[str, Declared] = {}
    for entry in module.GLUED:
        if entry.name in table:
            raise ValueError(f"chapter {stem!r} declares glue name {entry.name!r} twice")
        table[entry.name] = entry
    return table


def glue_value(name: str, value, display: bool = False):
    """Glue a value with myst-nb: numpy scalars as plain Python numbers (a glued
    ``np.float64`` cannot be formatted by ``{glue:text}``), NaN/None as :data:`NOT_DEFINED`."""
    from myst_nb import glue

    if isinstance(value, np.generic):
        value = value.item()
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        value = NOT_DEFINED
    glue(name, value, display=display)
    return value


class Chapter:
    """The glue of one chapter notebook: only declared names can be glued."""

    def __init__(self, stem: str):
        self.stem = stem
        self.declared = declarations(stem)
        self.glued: set[str] = set()

    def _check(self, name: str) -> Declared:
        try:
            return self.declared[name]
        except KeyError:
            import difflib
            close = difflib.get_close_matches(name, list(self.declared), n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise KeyError(f"glue name {name!r} is not declared in "
                           f"microscope_support.book.chapters.{self.stem}{hint}") from None

    def glue(self, name: str, value, display: bool = False):
        """Glue a declared number or text (see :func:`glue_value`)."""
        entry = self._check(name)
        if entry.kind == "integer" and not isinstance(value, str) and value is not None:
            value = int(value)
        self.glued.add(name)
        return glue_value(name, value, display=display)

    def glue_many(self, values: dict):
        """Glue several declared values (name -> value)."""
        for name, value in values.items():
            self.glue(name, value)

    def glue_figure(self, name: str, figure):
        """Glue a declared figure (not displayed in place) and close it."""
        self._check(name)
        self.glued.add(name)
        from myst_nb import glue
        glue(name, figure, display=False)
        try:
            import matplotlib.pyplot as plt
            plt.close(figure)
        except (ImportError, TypeError):
            pass
