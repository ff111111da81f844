"""Chapters that check themselves (issue 11): a chapter run on its own with papermill
(``papermill notebooks/<chapter>.ipynb out.ipynb -p ...``) gets the build's validation in
the cell right after papermill's injected cell: a list given as a string is parsed, a
misspelt name or an out-of-range value stops the notebook at that cell with a message
naming it, before any work.

The check reads the chapter's declaration (its pydantic model), not IPython's input
history. The papermill runs use copies of the chapters with their cells written by
:func:`microscope_support.book.parameters.write_cells` (idempotent: the same once the
chapters carry them), cut after the check cell and one cell that prints the checked values.
"""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import nbformat
import pytest

from microscope_support.book.parameters import (
    NotebookParameterError,
    chapter_model,
    check_cell_source,
    check_notebook_parameters,
    declared,
    write_cells,
)
from tests.book_pipeline import REPO_ROOT, toc_notebook_stems

STEMS = toc_notebook_stems()


def _declared(stem):
    return declared(chapter_model(stem))


def _namespace(stem, injected: dict) -> dict:
    """The globals of the chapter's kernel after papermill injected ``injected`` (with what
    IPython and the check cell's import put there)."""
    namespace = {name: copy.deepcopy(parameter.default) for name, parameter in _declared(stem).items()}
    namespace |= {"__name__": "__main__", "_ih": [], "In": ["", "levels = 5"], "Out": {}, "_": "", "_i1": "x = 1"}
    namespace |= {"get_ipython": print, "exit": print, "nbformat": nbformat, "check_notebook_parameters": print}
    namespace.update(injected)
    return namespace


def _misspelt(stem) -> tuple[str, str]:
    """(a declared name, the same name with one letter dropped)."""
    name = next(name for name in _declared(stem) if name != "design_overrides" and len(name) > 4)
    return name, name[:3] + name[4:]


def _too_big(stem):
    """(name, value out of range, the allowed text) of the chapter's first ranged parameter."""
    for name, parameter in _declared(stem).items():
        if parameter.limits[:1].isdigit():
            high = float(parameter.limits.split("..")[1].split()[0].rstrip(","))
            value = int(high) + 1 if parameter.type_name.endswith("int") else high * 2 + 1
            return name, [value] if parameter.type_name.startswith("list") else value, parameter.allowed
    raise AssertionError(f"{stem} declares no range")


def _list_parameter(stem):
    return next((name for name, p in _declared(stem).items() if isinstance(p.default, list)), None)


def _list_value(stem, name) -> list:
    """Two allowed elements of the list parameter ``name`` (from its default or its range)."""
    parameter = _declared(stem)[name]
    if len(parameter.default) >= 2:
        return parameter.default[:2]
    low, high = (float(x) for x in parameter.limits.split()[0].split(".."))
    return [int(low), int(high)] if parameter.type_name == "list of int" else [low, high]


# --- the check itself, on the namespace a papermill run gives --------------------------------


@pytest.mark.parametrize("stem", STEMS)
def test_defaults_pass_the_check(stem):
    checked = check_notebook_parameters(stem, _namespace(stem, {}))
    assert checked == {name: parameter.default for name, parameter in _declared(stem).items()}


@pytest.mark.parametrize("stem", [stem for stem in STEMS if _list_parameter(stem)])
def test_a_list_given_as_a_string_is_parsed(stem):
    name = _list_parameter(stem)
    value = _list_value(stem, name)
    namespace = _namespace(stem, {name: str(value)})  # what `papermill -p name "[1, 4]"` injects
    check_notebook_parameters(stem, namespace)
    assert namespace[name] == value and isinstance(namespace[name], list)


@pytest.mark.parametrize("stem", STEMS)
def test_a_misspelt_name_and_an_out_of_range_value_are_both_named(stem):
    name, wrong = _misspelt(stem)
    ranged, value, allowed = _too_big(stem)
    with pytest.raises(NotebookParameterError) as raised:
        check_notebook_parameters(stem, _namespace(stem, {wrong: 1, ranged: value}))
    text = str(raised.value)
    assert f"bad parameters for chapter {stem}; nothing was computed" in text
    assert f"{wrong} = 1: unknown parameter of {stem} (did you mean '{name}'" in text
    assert f"out of range; allowed: {allowed}" in text and ranged in text


def test_wrong_types_strings_that_are_no_list_and_papermill_names():
    stem = "ch2_model" if "ch2_model" in STEMS else STEMS[0]
    name = _list_parameter(stem) or next(iter(_declared(stem)))
    with pytest.raises(NotebookParameterError, match=rf"{name} = '1, 4\]': wrong type \(str\); allowed: list of"):
        check_notebook_parameters(stem, _namespace(stem, {name: "1, 4]"}))
    namespace = _namespace(stem, {"PAPERMILL_INPUT_PATH": "in.ipynb", "PAPERMILL_OUTPUT_PATH": "out.ipynb"})
    check_notebook_parameters(stem, namespace)  # papermill --inject-paths names are known


def test_design_overrides_are_checked_like_a_params_file():
    stem = STEMS[0]
    with pytest.raises(NotebookParameterError) as raised:
        check_notebook_parameters(stem, _namespace(stem, {"design_overrides": {"TAY": 1e5, "Mmic": True}}))
    text = str(raised.value)
    assert "design_overrides.TAY = 100000.0: unknown design variable 'TAY'; did you mean" in text
    assert "design_overrides.Mmic = True: design variable 'Mmic' must be a number, got the boolean True" in text
    with pytest.raises(NotebookParameterError, match="beyond the linear range of the model.*TAy = 0.001"):
        check_notebook_parameters(stem, _namespace(stem, {"design_overrides": "{TAy: 1.0e-3, Mmic: 0.5}"}))
    namespace = _namespace(stem, {"design_overrides": {"TAy": "6.0e4"}})
    check_notebook_parameters(stem, namespace)
    assert namespace["design_overrides"] == {"TAy": 60000.0}


def test_a_value_of_the_wrong_type_is_named_without_any_input_history():
    stem = STEMS[0]
    namespace = _namespace(stem, {})
    del namespace["In"], namespace["_ih"]
    name = next(n for n, p in _declared(stem).items() if n != "design_overrides" and p.annotation != "str")
    namespace[name] = "not the declared type"
    with pytest.raises(NotebookParameterError, match=rf"{name} = 'not the declared type': wrong type \(str\)"):
        check_notebook_parameters(stem, namespace)


def test_the_chapters_cells_are_the_ones_their_declarations_write():
    """The stored chapters carry the cells write_cells makes (nothing to rewrite)."""
    for stem in STEMS:
        path = REPO_ROOT / "notebooks" / f"{stem}.ipynb"
        before = path.read_bytes()
        assert write_cells(path) is False, f"{stem}: run python -m microscope_support.book.parameters_page {path}"
        assert path.read_bytes() == before


def test_write_cells_puts_the_check_cell_after_the_parameters_cell_once(tmp_path):
    for stem in STEMS:
        copy = tmp_path / f"{stem}.ipynb"
        stored = nbformat.read(REPO_ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
        before = nbformat.read(REPO_ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
        before.cells = [cell for cell in before.cells if "check_notebook_parameters(" not in cell.source]
        next(c for c in before.cells if "parameters" in c.metadata.get("tags", [])).source = "levels = 3"
        nbformat.write(before, copy)
        assert write_cells(copy) is True
        assert write_cells(copy) is False  # idempotent
        notebook = nbformat.read(copy, as_version=4)
        assert [c.source for c in notebook.cells] == [c.source for c in stored.cells]
        nbformat.validate(notebook)
        index = next(i for i, cell in enumerate(notebook.cells) if "parameters" in cell.metadata.get("tags", []))
        cell = notebook.cells[index + 1]
        assert cell.source == check_cell_source(stem) and cell.metadata.tags == ["remove-cell"]
        assert sum("check_notebook_parameters(" in c.source for c in notebook.cells) == 1
        assert len({c.id for c in notebook.cells}) == len(notebook.cells)
        assert len(notebook.cells) == len(before.cells) + 1


# --- papermill on the chapters, as a user runs them ------------------------------------------


def _short_copy(stem: str, folder: Path) -> Path:
    """The chapter with its check cell, cut after it plus a cell that prints the parameters."""
    path = folder / f"{stem}.ipynb"
    shutil.copy(REPO_ROOT / "notebooks" / f"{stem}.ipynb", path)
    write_cells(path)
    notebook = nbformat.read(path, as_version=4)
    index = next(i for i, cell in enumerate(notebook.cells) if "check_notebook_parameters(" in cell.source)
    names = list(_declared(stem))
    notebook.cells = notebook.cells[: index + 1] + [
        nbformat.v4.new_code_cell("print({" + ", ".join(f"{name!r}: {name}" for name in names) + "})")
    ]
    nbformat.write(notebook, path)
    return path


def _papermill(source: Path, output: Path, parameters: dict):
    import papermill

    return papermill.execute_notebook(
        str(source),
        str(output),
        parameters=parameters,
        kernel_name="python3",
        progress_bar=False,
        cwd=str(source.parent),
        execution_timeout=300,
    )


@pytest.mark.book
@pytest.mark.parametrize("stem", STEMS)
def test_papermill_run_parses_a_list_given_as_a_string(stem, tmp_path):
    name = _list_parameter(stem)
    declared = _declared(stem)
    if name is not None:
        value = _list_value(stem, name)
        given = {name: str(value)}  # papermill -p configurations "[1, 4]"
    else:  # a chapter without a list: an int where the default is a float
        name = next(n for n, p in declared.items() if isinstance(p.default, float) and p.limits)
        value = float(int(declared[name].limits.split("..")[0]) + 1)
        given = {name: int(value)}
    executed = _papermill(_short_copy(stem, tmp_path), tmp_path / "out.ipynb", given)
    printed = executed.cells[-1].outputs[0]["text"]
    assert f"{name!r}: {value!r}" in printed, printed


@pytest.mark.book
@pytest.mark.parametrize("stem", STEMS)
def test_papermill_run_stops_at_the_check_cell_naming_the_parameters(stem, tmp_path):
    from papermill.exceptions import PapermillExecutionError

    name, wrong = _misspelt(stem)
    ranged, value, allowed = _too_big(stem)
    with pytest.raises(PapermillExecutionError) as raised:
        _papermill(_short_copy(stem, tmp_path), tmp_path / "out.ipynb", {wrong: 4, ranged: value})
    error = raised.value
    assert error.ename == "NotebookParameterError"
    assert f"{wrong} = 4: unknown parameter of {stem} (did you mean '{name}'" in error.evalue
    assert f"out of range; allowed: {allowed}" in error.evalue
    executed = nbformat.read(tmp_path / "out.ipynb", as_version=4)
    failed = [cell for cell in executed.cells if any(o.get("output_type") == "error" for o in cell.get("outputs", []))]
    assert len(failed) == 1 and "check_notebook_parameters(" in failed[0].source
    assert executed.cells[-1].get("execution_count") is None  # nothing after the check ran


def test_an_override_outside_the_practical_range_is_named_once_then_silenced(capsys):
    """Said once in the (hidden) check cell, then silenced: the chapters' studies leave the
    practical range on purpose, and no warning may reach a chapter's page."""
    import warnings

    from microscope_support import PracticalRangeWarning, load_design

    stem = STEMS[0]
    check_notebook_parameters(stem, _namespace(stem, {"design_overrides": {"TBx": 2000.0}}))
    out = capsys.readouterr().out
    assert "Warning: TBx = 2000 N*m/rad is below its practical range 9250..11100 N*m/rad" in out
    with warnings.catch_warnings(record=True) as caught:
        load_design().with_values(TBx=0.5 * 9250)  # as a chapter's own study cell does
    assert not [w for w in caught if issubclass(w.category, PracticalRangeWarning)]
