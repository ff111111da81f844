"""The shared numpydoc entries (microscope_support._docstrings): a placeholder line becomes
the entry, indented as the placeholder; an unknown placeholder fails at definition."""

import inspect

import pytest

from microscope_support._docstrings import shared_entries
from microscope_support.thesis import table_4_14


def test_a_placeholder_becomes_the_indented_entry():
    @shared_entries(x="x : float\n    Meaning [m].")
    def f(x, y):
        """Summary.

        Parameters
        ----------
        %(x)s
        y : int
            Other.
        """

    assert inspect.getdoc(f).splitlines()[4:8] == ["x : float", "    Meaning [m].", "y : int", "    Other."]


def test_an_unknown_placeholder_fails_where_the_function_is_defined():
    with pytest.raises(KeyError, match="z"):

        @shared_entries(x="x : float\n    Meaning.")
        def f(z):
            """Summary.

            Parameters
            ----------
            %(z)s
            """


def test_the_thesis_functions_show_no_placeholder():
    for name in table_4_14.__all__:
        assert "%(" not in (getattr(getattr(table_4_14, name), "__doc__", "") or ""), name
