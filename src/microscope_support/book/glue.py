"""The glue contract between the chapter notebooks, the book's pages and the tests.

Every value a chapter pastes into its prose (``{glue:text}`name:.2f` ``), into another
page (``{glue:text}`../notebooks/ch2_model.ipynb::name:.2f` ``) or that the smoke tests
check is *declared once*, in the chapter's table ``book/chapters/<stem>.csv`` (read by
:func:`read_declarations` into the tuple ``GLUED`` of :class:`Declared` of the chapter's
module, with the cells of its rows of "Results at a glance"): its name, unit, display
format, kind and what it is. A notebook glues through :class:`Chapter`::

    from microscope_support.book.glue import Chapter
    chapter = Chapter("ch2_model")
    chapter.glue("f1_config4_model", result.frequencies_hz[0])

which refuses a name that is not declared. ``tests/test_glue_contract.py`` checks the other
direction: every declared name is produced by the executed notebook, and every glue
reference in the notebooks' markdown and in ``book/*.md`` is declared with the same format.

A value that the chapter's question does not define for a design (a settling time of a mode
that does not decay, a mode that does not exist) is glued as :data:`NOT_DEFINED`, the text
"not defined", never as NaN.

A page shows such a value in words even where it formats the name as a number
(``{glue:text}`name:.2f` ``): myst-nb's ``{glue:text}`` would try ``float("not defined")``,
show nothing and warn. This module is also a Sphinx extension (:func:`setup`; listed in
``_config.yml`` as ``microscope_support.book.glue``) that shows :data:`NOT_DEFINED` as it is
under any format, on the chapter's own page and in references from other pages
(``path::name:.2f``), and formats every number in the book's one style, the same function as
its tables (:func:`glued_text`).
"""

from __future__ import annotations

import importlib
import math
from ast import literal_eval
from dataclasses import dataclass
from functools import cache

import numpy as np

from microscope_support.book.tables import NOT_DEFINED

__all__ = [
    "Declared",
    "Chapter",
    "NOT_DEFINED",
    "declarations",
    "read_declarations",
    "glue_value",
    "is_not_defined",
    "glued_text",
    "setup",
]


KINDS = ("number", "integer", "text", "figure", "table")


@dataclass(frozen=True)
class Declared:
    """One glued name of a chapter.

    ``format`` is the format spec the pages use for it (``".2f"``, ``"+.1f"``, ``"d"``;
    empty for text, figures and tables); ``unit`` is the unit shown beside it (``"Hz"``,
    ``"%"``, ``"pp"``, ``""``); ``what`` says what it is, in words; ``part`` names the part of
    the chapter that computes it where a parameter can switch that part off (empty otherwise).

    Parameters
    ----------
    name : str
        The glue name (``"f1_config4_model"``).
    unit : str
        The unit shown beside the value (``"Hz"``, ``"%"``, ``"pp"``; ``""`` for none).
    format : str
        The format spec the pages use (``".2f"``, ``"+.1f"``, ``"d"``; ``""`` for text,
        figures and tables).
    what : str
        What the value is, in words.
    kind : str, optional
        One of ``"number"``, ``"integer"``, ``"text"``, ``"figure"``, ``"table"``.
    part : str, optional
        The part of the chapter that computes the value, where a parameter can switch that
        part off; empty otherwise.

    Raises
    ------
    ValueError
        If ``kind`` is not one of its words.
    """

    name: str
    unit: str
    format: str
    what: str
    kind: str = "number"
    part: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"glued name {self.name!r}: kind {self.kind!r} is not one of {KINDS}")


def read_declarations(stem: str) -> tuple[Declared, ...]:
    """The declarations of chapter ``stem`` in its table ``book/chapters/<stem>.csv`` (columns
    name, unit, format, kind, what and optionally part; one row a glued name).

    Parameters
    ----------
    stem : str
        The chapter's stem (``"ch2_model"``).
    """
    import csv
    from importlib.resources import files

    text = files("microscope_support.book.chapters").joinpath(f"{stem}.csv").read_text(encoding="utf-8")
    return tuple(
        Declared(r["name"], r["unit"], r["format"], r["what"], r["kind"], r.get("part") or "")
        for r in csv.DictReader(text.splitlines())
    )


@cache
def declarations(stem: str) -> dict[str, Declared]:
    """The declared glue names of chapter ``stem`` (e.g. ``"ch2_model"``), by name.

    Parameters
    ----------
    stem : str
        The chapter's stem: its module ``microscope_support.book.chapters.<stem>`` holds
        the declarations (``GLUED``).

    Raises
    ------
    ValueError
        If the chapter has no such module, or declares a name twice.
    """
    try:
        module = importlib.import_module(f"microscope_support.book.chapters.{stem}")
    except ModuleNotFoundError as error:
        raise ValueError(
            f"chapter {stem!r} has no glue declaration module microscope_support.book.chapters.{stem}"
        ) from error
    table: dict[str, Declared] = {}
    for entry in module.GLUED:
        if entry.name in table:
            raise ValueError(f"chapter {stem!r} declares glue name {entry.name!r} twice")
        table[entry.name] = entry
    return table


def glue_value(name: str, value, display: bool = False):
    """Glue a value with myst-nb: numpy scalars as plain Python numbers (a glued
    ``np.float64`` cannot be formatted by ``{glue:text}``), NaN/None as :data:`NOT_DEFINED`.

    Parameters
    ----------
    name : str
        The glue name.
    value : object
        The value: a number (in its declared unit), a text, None or NaN.
    display : bool, optional
        Whether the value is also shown in the cell's output (myst-nb's ``display``).
    """
    from myst_nb import glue

    if isinstance(value, np.generic):
        value = value.item()
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        value = NOT_DEFINED
    glue(name, value, display=display)
    return value


class Chapter:
    """The glue of one chapter notebook: only declared names can be glued.

    Parameters
    ----------
    stem : str
        The chapter's stem (``"ch2_model"``), whose declarations (:func:`declarations`) say
        which names it may glue.
    """

    def __init__(self, stem: str):
        self.stem = stem
        self.declared = declarations(stem)
        self.glued: set[str] = set()
        #: The numbers and texts glued so far (name -> value as glued), read by
        #: :func:`microscope_support.book.glance.glue_rows`.
        self.values: dict[str, object] = {}

    def _check(self, name: str) -> Declared:
        try:
            return self.declared[name]
        except KeyError:
            import difflib

            close = difflib.get_close_matches(name, list(self.declared), n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise KeyError(
                f"glue name {name!r} is not declared in microscope_support/book/chapters/{self.stem}.csv{hint}"
            ) from None

    def glue(self, name: str, value, display: bool = False):
        """Glue a declared number or text (see :func:`glue_value`).

        Parameters
        ----------
        name : str
            A glue name the chapter declares.
        value : object
            The value: a number (in its declared unit; an ``"integer"`` is glued as an int),
            a text, None or NaN.
        display : bool, optional
            Whether the value is also shown in the cell's output.

        Raises
        ------
        KeyError
            If the chapter does not declare ``name`` (the message suggests close names).
        """
        entry = self._check(name)
        if entry.kind == "integer" and not isinstance(value, str) and value is not None:
            value = int(value)
        self.glued.add(name)
        self.values[name] = glue_value(name, value, display=display)
        return self.values[name]

    def glue_many(self, values: dict):
        """Glue several declared values (name -> value).

        Parameters
        ----------
        values : dict
            Glue name -> value, each glued as by :meth:`glue`.
        """
        for name, value in values.items():
            self.glue(name, value)

    def glue_figure(self, name: str, figure):
        """Glue a declared figure (not displayed in place) and close it.

        Parameters
        ----------
        name : str
            A glue name the chapter declares (of kind ``"figure"``).
        figure : matplotlib.figure.Figure
            The figure (closed after it is glued).

        Raises
        ------
        KeyError
            If the chapter does not declare ``name``.
        """
        self._check(name)
        self.glued.add(name)
        from myst_nb import glue

        glue(name, figure, display=False)
        try:
            import matplotlib.pyplot as plt

            plt.close(figure)
        except (ImportError, TypeError):
            pass


# ------------------------------------------------------------------ the book's rendering
def _literal(text_plain: str):
    """The Python literal a ``text/plain`` representation holds, else the text itself."""
    try:
        return literal_eval(text_plain)
    except (SyntaxError, ValueError):
        return text_plain


def is_not_defined(text_plain) -> bool:
    """Whether a glued value's ``text/plain`` representation is :data:`NOT_DEFINED`
    (``"'not defined'"``, as IPython shows the string).

    Parameters
    ----------
    text_plain : object
        The ``text/plain`` representation of a glued value (anything else is not).
    """
    return isinstance(text_plain, str) and _literal(text_plain) == NOT_DEFINED


def glued_text(text_plain: str, fmt_spec: str) -> str:
    """What ``{glue:text}`name:fmt_spec` `` shows for a value glued with ``text_plain``:
    :data:`NOT_DEFINED` in words under any format; a number in the book's one style
    (:func:`microscope_support.book.tables.format_value`: the minus sign, powers of ten as
    ×10ⁿ, no signed zero); a text as it is (under a number format it raises, as myst-nb).

    Parameters
    ----------
    text_plain : str
        The ``text/plain`` representation of the glued value (``"2.5"``, ``"'not defined'"``).
    fmt_spec : str
        The format spec of the reference (``".2f"``; ``""`` for none).
    """
    from microscope_support.book.tables import format_value, minus_signs

    value = _literal(text_plain)
    if value == NOT_DEFINED:
        return NOT_DEFINED
    kind = fmt_spec[-1:] if fmt_spec else ""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and kind == "s":
        kind = fmt_spec = ""  # a number pasted as text still reads in the book's style
    if kind == "s" or (isinstance(value, str) and not kind):
        return minus_signs(str(value))
    if kind in ("b", "c", "d", "o", "x", "X"):
        value = int(value)
    elif kind in ("e", "E", "f", "F", "g", "G", "n", "%") or isinstance(value, float):
        value = float(value)
    elif not isinstance(value, int) or isinstance(value, bool):
        return format(value, fmt_spec)
    return format_value(value, fmt_spec)


def _pasted_node(text_plain: str, fmt_spec: str):
    """The node of a pasted value (:func:`glued_text`), or None for a format error (myst-nb
    reports it)."""
    from docutils import nodes

    try:
        text = glued_text(text_plain, fmt_spec)
    except (TypeError, ValueError):
        return None
    # The class myst-nb gives pasted text (the book's CSS styles computed values by it).
    return nodes.inline(text, text, classes=["pasted-text"])


def _text_role():
    """``{glue:text}`` of myst-nb, formatting with :func:`glued_text`."""
    from myst_nb.core.variables import RetrievalError
    from myst_nb.ext.glue.roles import PasteTextRole
    from myst_nb.ext.glue.utils import retrieve_glue_data

    class BookTextRole(PasteTextRole):
        def run(self):
            if "::" in self.text:
                return super().run()  # another page's value: the post-transform below
            key, sep, fmt_spec = self.text.rpartition(":")
            if not sep:
                key, fmt_spec = self.text, ""
            try:
                result = retrieve_glue_data(self.document, key)
            except RetrievalError:
                return super().run()  # myst-nb reports the missing name
            node = _pasted_node(result.data.get("text/plain", ""), fmt_spec)
            if node is None:
                return super().run()  # myst-nb reports the format error
            self.set_source_info(node)
            return [node], []

    return BookTextRole()


def _pending_references_transform():
    """A post-transform that fills the ``{glue:text}`` references to another page with
    :func:`glued_text` before myst-nb's (priority 5) would format them its own way."""
    from sphinx.transforms.post_transforms import SphinxPostTransform
    from myst_nb.ext.glue.crossref import read_glue_cache
    from myst_nb.ext.glue.utils import PendingGlueReference

    class BookGlueReferences(SphinxPostTransform):
        default_priority = 4

        def run(self, **kwargs):
            folder = self.env.mystnb_config.output_folder
            for node in list(self.document.findall(PendingGlueReference)):
                if node.gtype != "text":
                    continue
                output = read_glue_cache(folder, node.refdoc).get(node.key)
                if output is None or "text/plain" not in output.get("data", {}):
                    continue  # myst-nb warns
                replacement = _pasted_node(output["data"]["text/plain"], node["fmt_spec"])
                if replacement is None:
                    continue  # myst-nb warns
                replacement.source, replacement.line = node.source, node.line
                node.replace_self(replacement)

    return BookGlueReferences


def setup(app):
    """Sphinx extension: ``{glue:text}`` formats numbers in the book's style and shows
    :data:`NOT_DEFINED` in words under any format (see the module docstring). Loads myst-nb
    first.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The Sphinx application building the book.
    """
    app.setup_extension("myst_nb")
    app.add_role_to_domain("glue", "text", _text_role(), override=True)
    app.add_post_transform(_pending_references_transform())
    return {"parallel_read_safe": True, "parallel_write_safe": True}
