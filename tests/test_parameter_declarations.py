"""The chapters' parameter declarations (pydantic models, issue 20) and the package's presets
(issue 16): typed parameters cells papermill reads, written from the models; ranges, choices
and the power of 2 (the Sobol sample size) checked by the build and by the chapter itself;
presets declared once (the tests take their smoke values from there), duplicate YAML keys
refused, case-insensitive suggestions. Nothing runs a notebook here."""

from __future__ import annotations

import ast
from typing import Literal

import nbformat
import pytest
import yaml
from pydantic import ValidationError

from microscope_support import DesignError, load_design
from microscope_support.book import presets
from microscope_support.book.parameters import (
    BuildParameterError,
    DuplicateKeyError,
    NotebookParameterError,
    _ParamsLoader,
    chapter_model,
    check_notebook_parameters,
    declared,
    parameters_cell,
    read_notebook_parameters,
    resolve_build_parameters,
)
from microscope_support.book.chapter_parameters import CHAPTERS, Chapter, PowerOfTwo, _p
from tests.book_pipeline import REPO_ROOT, toc_notebook_stems
from tests.notebook_cases import NOTEBOOK_CASES

STEMS = toc_notebook_stems()


def _notebook(stem):
    return REPO_ROOT / "notebooks" / f"{stem}.ipynb"


def _parameters_source(stem) -> str:
    notebook = nbformat.read(_notebook(stem), as_version=4)
    return next(cell.source for cell in notebook.cells if "parameters" in cell.metadata.get("tags", []))


# --- typed parameters cells -------------------------------------------------------------------


@pytest.mark.parametrize("stem", STEMS)
def test_every_parameter_is_annotated_and_papermill_reads_its_type(stem):
    import papermill

    tree = ast.parse(_parameters_source(stem))
    assert all(isinstance(node, ast.AnnAssign) for node in tree.body), "every line `name: type = literal  # ...`"
    inferred = papermill.inspect_notebook(str(_notebook(stem)))
    parameters = declared(chapter_model(stem))
    assert list(inferred) == list(parameters)
    for name, parameter in parameters.items():
        assert inferred[name]["inferred_type_name"] == parameter.annotation, name  # not "None" (Unknown type)
        assert inferred[name]["inferred_type_name"] not in (None, "None")
        assert inferred[name]["help"] == parameter.description
        assert ast.literal_eval(inferred[name]["default"]) == parameter.default


@pytest.mark.parametrize("stem", STEMS)
def test_the_notebook_s_parameters_cell_is_its_declaration_s(stem):
    assert _parameters_source(stem) == parameters_cell(CHAPTERS[stem])
    assert chapter_model(stem) is CHAPTERS[stem]


def test_a_parameters_cell_that_disagrees_with_its_declaration_stops_the_build(tmp_path):
    notebook = nbformat.read(_notebook("ch2_model"), as_version=4)
    cell = next(c for c in notebook.cells if "parameters" in c.metadata.get("tags", []))
    cell.source = cell.source.replace("= 12", "= 11")
    nbformat.write(notebook, tmp_path / "ch2_model.ipynb")
    with pytest.raises(ValueError, match="its parameters cell is not its declaration's"):
        read_notebook_parameters(tmp_path / "ch2_model.ipynb")


class _Example(Chapter):
    levels: int = _p(5, "levels", 2, 21)
    method: Literal["modal", "time"] = _p("modal", "method")
    samples: PowerOfTwo = _p(256, "base sample", 8, 4096)
    configurations: list[int] = _p([], "configurations")


def test_a_declaration_gives_range_choices_and_power_of_two():
    parameters = declared(_Example)
    assert parameters["levels"].limits == "2..21" and parameters["levels"].annotation == "int"
    assert parameters["method"].limits == "modal | time" and parameters["method"].allowed == "str one of modal | time"
    assert parameters["samples"].allowed == "int in 8..4096, a power of 2"
    assert (
        parameters["configurations"].type_name == "list of int"
        and parameters["configurations"].annotation == "list[int]"
    )
    assert parameters_cell(_Example).splitlines()[3] == "method: str = 'modal'  # method"


@pytest.mark.parametrize("annotation, default", [(str, 5), (int, True), (dict, [1])])
def test_a_default_that_contradicts_its_type_is_refused(annotation, default):
    model = type("Bad", (Chapter,), {"__annotations__": {"x": annotation}, "x": _p(default, "x")})
    with pytest.raises(ValidationError, match="x"):
        model()


# --- the Sobol sample size: a power of two, checked before anything runs ------------------------


def test_sobol_samples_is_declared_a_power_of_two():
    parameter = declared(chapter_model("ch4_design_studies"))["sobol_samples"]
    assert parameter.limits == "8..4096, a power of 2"


@pytest.mark.parametrize(
    "value, error", [(100, "not a power of 2"), (4097, "out of range"), (16.0, "wrong type"), (128, None), (8, None)]
)
def test_the_build_checks_the_sobol_sample_size(value, error):
    declarations = {"ch4_design_studies": chapter_model("ch4_design_studies")}
    document = {"notebooks": {"ch4_design_studies": {"sobol_samples": value}}}
    if error is None:
        assert (
            resolve_build_parameters(document, declarations).notebooks["ch4_design_studies"]["sobol_samples"] == value
        )
        return
    with pytest.raises(BuildParameterError) as raised:
        resolve_build_parameters(document, declarations)
    (message,) = raised.value.messages
    assert message.startswith(f"notebooks.ch4_design_studies.sobol_samples = {value!r}: {error}")
    assert message.endswith("allowed: int in 8..4096, a power of 2")


def test_the_chapter_itself_refuses_sobol_samples_100_in_its_check_cell():
    stem = "ch4_design_studies"
    namespace = {name: p.default for name, p in declared(chapter_model(stem)).items()}
    namespace["sobol_samples"] = 100  # what `papermill -p sobol_samples 100` gives
    with pytest.raises(NotebookParameterError) as raised:
        check_notebook_parameters(stem, namespace)
    assert "sobol_samples = 100: not a power of 2; allowed: int in 8..4096, a power of 2" in str(raised.value)


# --- presets -----------------------------------------------------------------------------------


@pytest.mark.parametrize("stem", STEMS)
def test_the_tests_take_their_smoke_parameters_from_the_package(stem):
    assert NOTEBOOK_CASES[stem].smoke_parameters == presets.PRESETS["smoke"][stem]


@pytest.mark.parametrize("stem", STEMS)
def test_the_smoke_preset_passes_the_chapters_declarations(stem):
    declarations = {stem: chapter_model(stem)}
    resolved = resolve_build_parameters({"preset": "smoke"}, declarations)
    assert resolved.overrides(stem) == presets.preset_parameters("smoke", stem)
    assert set(resolved.sources[stem][name] for name in resolved.overrides(stem)) == {"preset"}


def test_preset_precedence_top_level_then_notebook_then_all_then_notebook_values():
    stem = "ch4_design_studies"
    declarations = {stem: chapter_model(stem)}
    smoke = presets.preset_parameters("smoke", stem)
    resolved = resolve_build_parameters(
        {"preset": "smoke", "all": {"levels": 3}, "notebooks": {stem: {"preset": "smoke", "sobol_samples": 64}}},
        declarations,
    )
    assert resolved.overrides(stem) == {**smoke, "levels": 3, "sobol_samples": 64}
    assert resolved.sources[stem]["levels"] == "all" and resolved.sources[stem]["optimisation_starts"] == "preset"
    assert resolved.sources[stem]["sobol_samples"] == "notebooks"


def test_an_unknown_preset_is_named_with_the_allowed_ones():
    stem = "ch2_model"
    declarations = {stem: chapter_model(stem)}
    with pytest.raises(BuildParameterError) as raised:
        resolve_build_parameters({"notebooks": {stem: {"preset": "Smoke"}}}, declarations)
    assert raised.value.messages == [
        f"notebooks.{stem}.preset = 'Smoke': unknown preset (did you mean 'smoke'?); allowed: smoke"
    ]
    with pytest.raises(ValueError, match="preset 'quick' is not one of smoke"):
        presets.preset_parameters("quick", stem)


def test_preset_parameters_is_a_copy():
    values = presets.preset_parameters("smoke", "ch2_model")
    values["configurations"].append(6)
    assert presets.PRESETS["smoke"]["ch2_model"]["configurations"] == [4]


# --- duplicate YAML keys and case-insensitive suggestions --------------------------------------


def test_the_params_loader_refuses_duplicate_keys_at_any_depth_naming_key_and_lines():
    with pytest.raises(DuplicateKeyError) as raised:
        yaml.load(
            "all:\n  levels: 3\nnotebooks:\n  ch2_model:\n    configurations: [1]\n    configurations: [4]\n",
            Loader=_ParamsLoader,
        )
    assert raised.value.problem.startswith("duplicate key 'configurations' at line 6 (first given at line 5)")
    assert yaml.load("a: 1.1e5\nb: {x: 1}\n", Loader=_ParamsLoader) == {"a": 110000.0, "b": {"x": 1}}


@pytest.mark.parametrize("wrong, right", [("tay", "TAy"), ("TAY", "TAy"), ("mmic", "Mmic"), ("MMIC", "Mmic")])
def test_a_wrongly_cased_design_variable_gets_its_suggestion(wrong, right):
    with pytest.raises(DesignError) as raised:
        load_design().with_values(**{wrong: 1.0})
    message = str(raised.value)
    assert message.startswith(f"unknown design variable {wrong!r}; did you mean {right!r}")
    assert "(known: the" in message


def test_the_build_parameters_page_says_a_value_came_from_the_preset():
    from microscope_support.book.parameters_page import render_build_parameters_page

    stem = "ch4_design_studies"
    resolved = resolve_build_parameters({"preset": "smoke", "all": {"levels": 3}}, {stem: chapter_model(stem)})
    page = render_build_parameters_page(resolved, {stem: "4 Design studies"}, commit="abc1234")
    assert "| `sobol_samples` | **`16`** | `256` | int in 8..4096, a power of 2 | PARAMS `preset:` |" in page
    assert "| `levels` | **`3`** | `5` | int in 2..21 | PARAMS `all:` |" in page


def test_an_empty_list_default_takes_its_element_type_from_the_annotation():
    stem = "ch4_design_studies"  # configurations: list[int] = []
    declarations = {stem: chapter_model(stem)}
    with pytest.raises(BuildParameterError) as raised:
        resolve_build_parameters({"notebooks": {stem: {"configurations": [1.5, 4]}}}, declarations)
    assert raised.value.messages == [
        f"notebooks.{stem}.configurations[0] = 1.5: wrong type (float); allowed: list of int in 1..6 (each element)"
    ]
    resolved = resolve_build_parameters({"notebooks": {stem: {"configurations": [1, 4]}}}, declarations)
    assert resolved.notebooks[stem]["configurations"] == [1, 4]


def test_the_rerun_page_s_table_is_written_from_the_declarations(tmp_path):
    """book/rerun.md carries the table parameters_table makes (every chapter parameter, with
    its default and allowed values); a stale table is rewritten in place."""
    from microscope_support.book.parameters_page import parameters_table, write_parameters_table

    page = (REPO_ROOT / "book" / "rerun.md").read_text(encoding="utf-8")
    assert parameters_table() in page
    ch4 = page[page.index(":name: tab-rerun-parameters-ch4-design-studies") :].split(":::")[0]
    assert "| `sobol_samples` | `256` | int in 8..4096, a power of 2 |" in ch4
    stale = tmp_path / "rerun.md"
    stale.write_text(page.replace("| `256` |", "| `128` |"), encoding="utf-8")
    assert write_parameters_table(stale) is True and stale.read_text(encoding="utf-8") == page
    assert write_parameters_table(stale) is False
