"""The shared numpydoc entries (microscope_support._docstrings): a placeholder line becomes
the entry, indented as the placeholder; an unknown placeholder fails at definition."""

import importlib
import inspect

import pytest

from microscope_support._docstrings import shared_entries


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


@pytest.mark.parametrize("module", ["appendix_e", "model_updating", "readings", "static_equalisation", "table_4_14"])
def test_the_thesis_functions_show_no_placeholder(module):
    mod = importlib.import_module(f"microscope_support.thesis.{module}")
    functions = [f for f in vars(mod).values() if inspect.isfunction(f) and f.__module__ == mod.__name__]
    filled = [f.__name__ for f in functions if "Parameters" in (f.__doc__ or "")]
    assert filled and not [f.__name__ for f in functions if "%(" in (f.__doc__ or "")]
