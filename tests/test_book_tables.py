"""The book's tables (microscope_support.book.tables): formats per column, signs, words.

A table column keeps its own type (an integer column in a frame that also holds floats is
formatted as integers), a number that rounds to zero never shows a sign, a minus is U+2212,
booleans are refused, a missing value is an en dash and a value the chapter's question
does not define reads "not defined".
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from microscope_support.book.glue import NOT_DEFINED
from microscope_support.book.tables import MISSING, Column, format_value, table, table_markdown

MINUS = "\u2212"
REPO_ROOT = Path(__file__).resolve().parents[1]


def _body_rows(markdown: str) -> list[list[str]]:
    """The cells of the table's body rows (after the header and the rule)."""
    lines = [line for line in markdown.splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in line.strip("|").split("|")] for line in lines[2:]]


def test_a_mixed_frame_keeps_integer_columns_integer():
    """With iterrows() a frame of ints and floats gave float rows, and "d" raised."""
    frame = pd.DataFrame({"configuration": [1, 4], "f1_hz": [2.6712, 3.0449]})
    text = table_markdown(
        frame,
        "Caption.",
        "tab-x",
        [Column("configuration", "Configuration", "d"), Column("f1_hz", "First frequency (Hz)", ".2f")],
    )
    assert _body_rows(text) == [["1", "2.67"], ["4", "3.04"]]


def test_a_mixed_frame_with_text_keeps_every_type():
    frame = pd.DataFrame(
        {"mode": [1, 2, 3], "what": ["bending", NOT_DEFINED, "torsion"], "zeta": [0.05123, np.nan, 1.25]}
    )
    text = table_markdown(
        frame,
        "Caption.",
        "tab-x",
        [Column("mode", "Mode", "d"), Column("what", "Kind"), Column("zeta", "Damping ratio (%)", ".3f")],
    )
    assert _body_rows(text) == [["1", "bending", "0.051"], ["2", NOT_DEFINED, MISSING], ["3", "torsion", "1.250"]]


def test_the_markdown_is_a_numbered_myst_table():
    frame = pd.DataFrame({"a": [1.0]})
    text = table_markdown(frame, "A caption.", "tab-name", [Column("a", "A (mm)", ".1f")])
    lines = text.splitlines()
    assert lines[0] == ":::{table} A caption."
    assert lines[1] == ":name: tab-name"
    assert lines[2] == ":class: table-book"
    assert "| A (mm) |" in lines
    assert "| ---: |" in lines  # numbers align right
    assert lines[-1] == ":::" and text.endswith(":::\n")
    wide = table_markdown(frame, "A caption.", "tab-name", [Column("a", "A (mm)", ".1f")], wide=True)
    assert ":class: table-wide" in wide.splitlines()


def test_text_columns_align_left_and_number_columns_right():
    frame = pd.DataFrame({"name": ["x", "y"], "value": [-1.5, 2.0]})
    text = table_markdown(frame, "C.", "tab-x", [Column("name", "Name"), Column("value", "Value", ".1f")])
    assert "| :--- | ---: |" in text.splitlines()


def test_a_missing_column_is_named():
    with pytest.raises(KeyError, match="'nope'"):
        table_markdown(pd.DataFrame({"a": [1]}), "C.", "tab-x", [Column("nope", "Nope", "d")])


@pytest.mark.parametrize(
    "value, spec, expected",
    [
        (3.14159, ".2f", "3.14"),
        (-3.14159, ".2f", MINUS + "3.14"),
        (2.5, "+.1f", "+2.5"),
        (-2.5, "+.1f", MINUS + "2.5"),
        (12345.678, ".3g", "1.23\u00a0×\u00a010⁴"),  # powers of ten as ×10ⁿ, no E-notation (issue 17)
        (-6.3e-4, ".1e", MINUS + "6.3\u00a0×\u00a010⁻⁴"),
        (1e-14, "", "1\u00a0×\u00a010⁻¹⁴"),
        (2.78e5, ".2E", "2.78\u00a0×\u00a010⁵"),
        (0.1234, ".1%", "12.3%"),
        (7, "d", "7"),
        (-7, "d", MINUS + "7"),
        (np.int64(12), "d", "12"),
        (np.float64(0.5), ".3f", "0.500"),
        (4.0, "d", "4"),  # a whole float in an integer column with a missing value
        (3, ".2f", "3.00"),
        (1.0, "", "1"),
        ("text", "", "text"),
        ("a | b", "", "a \\| b"),  # a pipe would end the cell
    ],
)
def test_formats(value, spec, expected):
    assert format_value(value, spec) == expected


@pytest.mark.parametrize(
    "value, spec",
    [
        *[(v, s) for v in (-0.0, -0.001, -0.0049, 0.004, -1e-300) for s in (".2f", "+.2f", "+.0f", ".0f")],
        (-0.0004, ".1%"),
        (0.0004, "+.1%"),
        (-0.0, ".2e"),
        (-0.0, "+.3g"),
        (-0.4, "+.0f"),
    ],
)
def test_a_value_that_rounds_to_zero_shows_no_sign(value, spec):
    text = format_value(value, spec)
    assert not text.startswith(("-", "+", MINUS)), text
    assert float(text.rstrip("%")) == 0.0


def test_minus_zero_is_never_shown_in_a_table():
    frame = pd.DataFrame({"change": [-0.001, -0.0, 0.0, -0.5]})
    text = table_markdown(frame, "C.", "tab-x", [Column("change", "Change (%)", "+.2f")])
    cells = [row[0] for row in _body_rows(text)]
    assert cells == ["0.00", "0.00", "0.00", MINUS + "0.50"]
    assert "-0.00" not in text and MINUS + "0.00" not in text


@pytest.mark.parametrize("value", [True, False, np.bool_(True), np.bool_(False)])
def test_booleans_are_refused(value):
    with pytest.raises(TypeError, match="booleans"):
        format_value(value, "")


def test_a_boolean_column_is_refused():
    frame = pd.DataFrame({"n": [1, 2], "ok": [True, False]})
    with pytest.raises(TypeError, match="booleans"):
        table_markdown(frame, "C.", "tab-x", [Column("n", "N", "d"), Column("ok", "OK")])


@pytest.mark.parametrize("value", [None, math.nan, np.nan, np.float64("nan"), math.inf, -math.inf, pd.NA])
def test_missing_values_are_an_en_dash(value):
    assert format_value(value, ".2f") == MISSING == "\u2013"


def test_a_nullable_integer_column_shows_an_en_dash_for_its_missing_value():
    frame = pd.DataFrame({"n": pd.array([1, None, 3], dtype="Int64")})
    text = table_markdown(frame, "C.", "tab-x", [Column("n", "N", "d")])
    assert [row[0] for row in _body_rows(text)] == ["1", MISSING, "3"]


def test_not_defined_is_shown_in_words_in_a_number_column():
    frame = pd.DataFrame({"t_s": [1.234, NOT_DEFINED]}, dtype=object)
    text = table_markdown(frame, "C.", "tab-x", [Column("t_s", "Settling time (s)", ".2f")])
    assert [row[0] for row in _body_rows(text)] == ["1.23", "not defined"]


def test_an_integer_format_refuses_a_fraction():
    with pytest.raises(ValueError, match="integer format 'd'.*2.5"):
        format_value(2.5, "d")


def test_a_callable_format_gets_the_value_of_the_columns_own_type():
    seen = []

    def show(value):
        seen.append(type(value))
        return f"<{value}>"

    frame = pd.DataFrame({"n": [1, 2], "x": [0.5, 1.5]})
    table_markdown(frame, "C.", "tab-x", [Column("n", "N", show), Column("x", "X", ".1f")])
    assert seen == [int, int]


def test_table_is_displayable_markdown():
    shown = table(pd.DataFrame({"a": [1]}), "C.", "tab-x", [Column("a", "A", "d")])
    markdown, metadata = shown._repr_markdown_()
    assert markdown.startswith(":::{table} C.")
    assert 'href="../_static/tables/tab-x.csv"' in markdown
    assert metadata["book_table"]["name"] == "tab-x"
    assert repr(shown) == markdown  # text/plain the same on every run


def test_table_data_is_written_as_csv_next_to_the_html(tmp_path):
    """Issue 17, "Download the data": the shown columns under their headers, unrounded."""
    import io

    import nbformat
    from IPython.core.formatters import DisplayFormatter

    from microscope_support.book.tables import write_table_data

    frame = pd.DataFrame({"f_hz": [2.912345678901, 3.1], "thesis_hz": [2.91, np.nan], "hidden": [1, 2]})
    shown = table(
        frame, "C.", "tab-data", [Column("f_hz", "Model [Hz]", ".2f"), Column("thesis_hz", "Thesis [Hz]", ".2f")]
    )
    data, metadata = DisplayFormatter().format(shown)
    notebook = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("t")
    cell.outputs = [nbformat.v4.new_output("execute_result", data=data, metadata=metadata, execution_count=1)]
    notebook.cells = [cell]
    path = tmp_path / "ch.ipynb"
    nbformat.write(notebook, str(path))
    written = write_table_data([path], tmp_path / "_static")
    assert written == [tmp_path / "_static" / "tables" / "tab-data.csv"]
    back = pd.read_csv(io.StringIO(written[0].read_text()))
    assert list(back.columns) == ["Model [Hz]", "Thesis [Hz]"]
    assert back["Model [Hz]"].tolist() == [2.912345678901, 3.1]
    assert np.isnan(back["Thesis [Hz]"][1])


@pytest.mark.parametrize(
    "text, expected",
    [
        ("90 degree, axis 3 -20", "90 degree, axis 3 \u221220"),
        ("a shift of (-20 % to +20 %)", "a shift of (\u221220 % to +20 %)"),
        ("10 %-90 % of the link", "10 %-90 % of the link"),  # a range keeps its hyphen
        ("sections 4.1-4.3", "sections 4.1-4.3"),
        ("tab-ch4-table-4-4", "tab-ch4-table-4-4"),
        ("a -10..+10 V input", "a \u221210..+10 V input"),
    ],
)
def test_text_cells_get_the_minus_sign(text, expected):
    assert format_value(text) == expected


def test_a_frame_of_words_is_shown_under_its_own_column_names():
    frame = pd.DataFrame({"Change": ["TAy +20 %"], "Step": ["5 %"]})
    text = table_markdown(frame, "C.", "tab-x")
    assert "| Change | Step |" in text and "| TAy +20 % | 5 % |" in text


# --------------------------------------------------------------------------- declared tables
CHAPTER_STEMS = ("ch2_model", "ch3_validation", "ch4_design_studies", "ch5_tuned_mass_damper")


@pytest.mark.parametrize("stem", CHAPTER_STEMS)
def test_every_declared_table_is_shown_by_its_chapter(stem):
    """Each table of book/chapters/<stem>_tables.yaml is named in the chapter's module or
    notebook (no declaration left behind), with a caption and columns of two or three texts."""
    from microscope_support.book import chapters
    from microscope_support.book.tables import declared_tables

    module, notebook = Path(chapters.__file__).parent / f"{stem}.py", REPO_ROOT / "notebooks" / f"{stem}.ipynb"
    source = module.read_text(encoding="utf-8") + notebook.read_text(encoding="utf-8").replace('\\"', '"')
    for name, spec in declared_tables(stem).items():
        assert f'"{name}"' in source, f"{stem}: table {name} is declared but not shown"
        assert spec["caption"] and set(spec) <= {"caption", "columns", "wide", "align"}, (stem, name)
        columns = spec.get("columns", [])
        assert all(len(c) in (2, 3) and all(isinstance(x, str) for x in c) for c in columns), (stem, name)


def test_a_declared_table_fills_its_fields_formats_and_placeholder(monkeypatch):
    from microscope_support.book import tables

    spec = {
        "tab-{which}": {
            "caption": "Values of {what}.",
            "columns": [["name", "Name", "code"], ["x_{unit}", "X ({unit})", "defined .1f"], ["w", "W", "twice"]],
            "wide": True,
        }
    }
    monkeypatch.setattr(tables, "declared_tables", lambda stem: spec)
    frame = pd.DataFrame({"name": ["a", "b"], "x_mm": [1.25, math.nan], "w": [1, 2]})
    shown = tables.declared_table(
        "chx", "tab-{which}", frame, formats={"twice": lambda v: str(2 * v)}, which="t", what="it", unit="mm"
    )
    assert ":::{table} Values of it.\n:name: tab-t\n:class: table-wide" in shown.markdown
    assert _body_rows(shown.markdown) == [["`a`", "1.2", "2"], ["`b`", NOT_DEFINED, "4"]]
    assert "| Name | X (mm) | W |" in shown.markdown
    empty = tables.declared_table(
        "chx", "tab-{which}", placeholder=("not run", " (Not run.)"), which="t", what="it", unit="mm"
    )
    assert "Values of it. (Not run.)" in empty.markdown and _body_rows(empty.markdown) == [["not run"] * 3]
    with pytest.raises(KeyError, match="declares no table 'tab-nope'"):
        tables.declared_table("chx", "tab-nope", frame)
