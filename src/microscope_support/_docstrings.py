"""Numpydoc entries shared by several functions: one text where the meaning is the same.

A docstring line that is only ``%(name)s`` is replaced by the entry ``name``, each of its
lines indented as the placeholder (the convention of ``scipy``'s and ``matplotlib``'s
docstring helpers). The substitution happens when the function is defined, so ``help()``,
Sphinx's autodoc and numpydoc's parser see the whole text.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TypeVar

__all__ = ["COMMON_ENTRIES", "shared_entries"]

_F = TypeVar("_F", bound=Callable)
_PLACEHOLDER = re.compile(r"^(?P<indent>[ \t]*)%\((?P<name>\w+)\)s[ \t]*$", re.MULTILINE)

#: Entries of arguments many modules share: a design
#: (:class:`~microscope_support.design.Design`), required or defaulting to Table 2.2, and a
#: configuration given as a number of Table 2.1 or as axis angles.
COMMON_ENTRIES = {
    "design": "design : Design\n    The design.",
    "design_or_initial": "design : Design, optional\n    The design (default Table 2.2).",
    "configuration_or_angles": "configuration : int or mapping\n    A configuration of Table 2.1, or axis angles [rad].",
}


def shared_entries(**entries: str) -> Callable[[_F], _F]:
    """A decorator filling the placeholders ``%(name)s`` of a docstring with ``entries``.

    Parameters
    ----------
    **entries
        Numpydoc text by placeholder name, unindented (``"x : float\\n    Meaning."``).

    Raises
    ------
    KeyError
        When a docstring names a placeholder that ``entries`` does not hold (at import).
    """

    def fill(match: re.Match) -> str:
        indent = match["indent"]
        return "\n".join(indent + line if line else line for line in entries[match["name"]].splitlines())

    def decorate(function: _F) -> _F:
        if function.__doc__:
            function.__doc__ = _PLACEHOLDER.sub(fill, function.__doc__)
        return function

    return decorate
