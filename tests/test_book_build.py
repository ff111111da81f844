"""The book pipeline: `make book` (microscope_support.book.build) builds every page with zero warnings,
shows the parameters it used, and refuses a bad PARAMS file before any notebook runs."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
import yaml

from tests.book_pipeline import REPO_ROOT, BookBuild, run_build, small_book, smoke_params_document, toc_files
from microscope_support.book.build import toc_notebooks
from microscope_support.book.parameters_page import render_build_parameters_page, render_override_note
from typing import Annotated, Literal

from pydantic import Field

from microscope_support.book.chapter_parameters import Chapter, _p
from microscope_support.book.parameters import (
    BuildParameterError,
    _check,
    declared,
    load_params_file,
    read_notebook_parameters,
    resolve_build_parameters,
)


@pytest.fixture(scope="session")
def book(tmp_path_factory) -> BookBuild:
    return small_book(tmp_path_factory.getbasetemp())


class _TextExtractor(HTMLParser):
    """Visible text of an HTML page: everything outside <script>, <style> and comments."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.parts: list[str] = []
        self._skip = 0

    def handle_starttag(self, tag, attrs):
        if tag in ("script", "style"):
            self._skip += 1

    def handle_endtag(self, tag):
        if tag in ("script", "style") and self._skip:
            self._skip -= 1

    def handle_data(self, data):
        if not self._skip:
            self.parts.append(data)


def _page_text(path: Path) -> str:
    """Visible text of the HTML page at ``path``, whitespace collapsed."""
    extractor = _TextExtractor()
    extractor.feed(path.read_text(encoding="utf-8"))
    return re.sub(r"\s+", " ", " ".join(extractor.parts))


# --- the small book, built once per session through the real pipeline ---------------------


@pytest.mark.book
def test_small_book_builds_without_warnings(book):
    assert book.returncode == 0, f"build failed:\n{book.stdout[-5000:]}\n{book.stderr[-10000:]}"
    log = (book.build_dir / "jupyter-book-build.log").read_text()
    warnings = [line for line in log.splitlines() if re.search(r"\b(WARNING|ERROR)\b", line)]
    assert warnings == []
    assert book.report()["html"]["warnings"] == []
    assert "build succeeded" in log


@pytest.mark.book
def test_small_book_prints_the_time_of_each_notebook(book):
    """The build prints a timing table (the 3-minute goal is measured by `make book`'s own
    table, not asserted here: a timed test would fail on a busy machine)."""
    assert re.search(r"total \(wall clock\)\s+[\d.]+", book.stdout)
    for stem in toc_notebooks():
        assert re.search(rf"notebooks/{stem}\.ipynb\s+[\d.]+\s+ok", book.stdout), stem


@pytest.mark.book
def test_every_page_of_the_toc_is_built(book):
    assert (book.html_dir / "index.html").is_file()
    for entry in toc_files():
        assert (book.html_dir / f"{entry}.html").is_file(), entry


@pytest.mark.book
def test_parameter_cells_are_removed_from_the_chapters(book):
    for stem in toc_notebooks():
        page = (book.html_dir / "notebooks" / f"{stem}.html").read_text(encoding="utf-8")
        assert "tag_parameters" not in page and "tag_injected-parameters" not in page, stem
        assert "design_overrides =" not in _page_text(book.html_dir / "notebooks" / f"{stem}.html"), stem


@pytest.mark.book
def test_build_parameters_page_shows_the_values_used(book):
    text = _page_text(book.html_dir / "book" / "build-parameters.html")
    assert "params.yaml" in text
    for stem, values in smoke_params_document()["notebooks"].items():
        section = text.split(f"notebooks/{stem}.ipynb")[1].split("notebooks/")[0]
        for name, value in values.items():
            row = re.search(rf"{re.escape(name)}\s+{re.escape(repr(value))}\s+\S.*?\s+PARAMS notebooks:", section, re.S)
            assert row, f"{stem}.{name} = {value!r} is not shown as set by the PARAMS file"


@pytest.mark.book
def test_chapters_built_with_overrides_say_so(book):
    for stem, values in smoke_params_document()["notebooks"].items():
        text = _page_text(book.html_dir / "notebooks" / f"{stem}.html")
        assert "built with values other than its defaults" in text, stem
        for name, value in values.items():
            assert f"{name} = {value!r}" in text, (stem, name)


@pytest.mark.book
def test_each_chapter_depends_on_the_package_modules_it_imports(book):
    """The build keys a chapter's reuse on the modules its kernel imported (issue 20): an
    edit in damper/ re-runs chapter 5 alone, an edit of the build's own modules no chapter."""
    modules = book.report()["chapter_modules"]
    assert sorted(modules) == sorted(toc_notebooks())
    for stem, files in modules.items():
        assert f"microscope_support/book/chapters/{stem}.py" in files, (stem, files)
        for unused in ("book/build.py", "book/results_page.py", "book/sphinx_api.py", "book/pdf.py"):
            assert f"microscope_support/{unused}" not in files, (stem, unused)
    damper = [stem for stem, files in modules.items() if any(f.startswith("microscope_support/damper/") for f in files)]
    assert damper == ["ch5_tuned_mass_damper"], "a docstring edit in damper/ would re-run more than chapter 5"


# --- a bad PARAMS file stops the build before any notebook runs ----------------------------


def _declarations():
    return {stem: read_notebook_parameters(REPO_ROOT / "notebooks" / f"{stem}.ipynb") for stem in toc_notebooks()}


def _ranged_parameter():
    """(notebook, parameter) of the first parameter that declares a range, or None."""
    for stem, model in _declarations().items():
        for parameter in declared(model).values():
            if parameter.limits[:1].isdigit():
                return stem, parameter
    return None


def _bad_files():
    """(id, PARAMS YAML text, substrings the error must contain), from the notebooks' declarations."""
    stem = toc_notebooks()[0]
    cases = [
        (
            "unknown-parameter",
            f"notebooks:\n  {stem}:\n    no_such_parameter: 3\n",
            [f"notebooks.{stem}.no_such_parameter = 3", "unknown parameter"],
        ),
        ("unknown-in-all", "all:\n  no_such_parameter: 1\n", ["all.no_such_parameter = 1", "unknown parameter"]),
        (
            "unknown-notebook",
            "notebooks:\n  ch9_nothing:\n    levels: 3\n",
            ["notebooks.ch9_nothing", "unknown notebook"],
        ),
        (
            "design-set-per-notebook",
            f"notebooks:\n  {stem}:\n    design_overrides: {{Mmic: 11.0}}\n",
            [f"notebooks.{stem}.design_overrides", "under 'design:'"],
        ),
        (
            "unknown-design-variable",
            "design:\n  NoSuchVariable: 1.0\n",
            ["design.NoSuchVariable = 1.0", "unknown design variable"],
        ),
        ("design-value-out-of-range", "design:\n  Mmic: -1.0\n", ["design.Mmic = -1.0", "allowed", "Mmic > 0 kg"]),
        ("design-value-wrong-type", "design:\n  Mmic: heavy\n", ["design.Mmic = 'heavy'", "must be a number"]),
    ]
    ranged = _ranged_parameter()
    if ranged is not None:
        stem, parameter = ranged
        is_list = parameter.type_name.startswith("list")
        high = float(parameter.limits.split("..")[1].split()[0].rstrip(","))
        too_big = int(high) + 1 if parameter.type_name.endswith("int") else high * 2 + 1
        where = f"notebooks.{stem}.{parameter.name}" + ("[0]" if is_list else "")
        cases += [
            (
                "wrong-type",
                f"notebooks:\n  {stem}:\n    {parameter.name}: not-a-number\n",
                [f"notebooks.{stem}.{parameter.name} = 'not-a-number'", "wrong type (str)", parameter.allowed],
            ),
            (
                "out-of-range",
                yaml.safe_dump({"notebooks": {stem: {parameter.name: [too_big] if is_list else too_big}}}),
                [f"{where} = {too_big!r}", "out of range", parameter.allowed],
            ),
        ]
    return cases


@pytest.mark.book
@pytest.mark.parametrize("name, text, expected", _bad_files(), ids=[case[0] for case in _bad_files()])
def test_bad_params_file_stops_before_any_notebook_runs(name, text, expected, tmp_path):
    build = run_build(tmp_path, params_text=text, timeout_s=120)
    assert build.returncode == 2, build.stdout + build.stderr
    assert "no notebook was executed" in build.stderr
    for fragment in expected:
        assert fragment in build.stderr, f"{name}: {fragment!r} missing from:\n{build.stderr}"
    assert not (tmp_path / "_build" / "src").exists(), "a staging tree was made: notebooks may have run"
    assert "executed notebooks/" not in build.stdout


@pytest.mark.book
def test_example_params_file_is_valid():
    parameters = resolve_build_parameters(
        load_params_file(REPO_ROOT / "examples" / "heavy-microscope.yaml"), _declarations()
    )
    assert parameters.design_overrides == {"Mmic": 12.0, "TAy": 1.1e5}
    # TAy is above its practical range on purpose, and the example says why: a warning, listed
    (warning,) = parameters.design_warnings
    assert warning.startswith("TAy = 110000 N*m/rad is above its practical range 55500..66600 N*m/rad")
    text = (REPO_ROOT / "examples" / "heavy-microscope.yaml").read_text()
    assert "above the\n  # practical range" in text or "above the practical range" in text.replace("\n  # ", " ")


# --- the parameter declarations and checks themselves (no notebook involved) ---------------


class _ChA(Chapter):
    levels: int = _p(5, "levels per variable", 2, 21)
    configurations: list[Annotated[int, Field(ge=1, le=6)]] = _p([1, 4], "configurations")
    ratio: float = _p(0.1, "a ratio", 0.01, 0.5)
    method: Literal["modal", "time"] = _p("modal", "a method")
    gain: float = _p(1.5, "a gain", 0, 10)


class _ChB(Chapter):
    levels: int = _p(4, "levels", 2, 9)


def test_parameters_declarations_are_read():
    parameters = declared(_ChA)
    assert list(parameters) == ["design_overrides", "reading", "levels", "configurations", "ratio", "method", "gain"]
    assert parameters["levels"].default == 5 and parameters["levels"].allowed == "int in 2..21"
    assert parameters["configurations"].allowed == "list of int in 1..6 (each element)"
    assert parameters["ratio"].allowed == "number in 0.01..0.5"
    assert parameters["method"].limits == "modal | time"
    assert parameters["design_overrides"].limits == "" and parameters["design_overrides"].type_name == "mapping"


@pytest.mark.parametrize(
    "name, value, expected",
    [
        ("levels", 3, 3),
        ("levels", 21, 21),
        ("gain", 2, 2.0),  # an int is accepted where the declaration is a real number
        ("configurations", [6, 1], [6, 1]),
        ("method", "time", "time"),
    ],
)
def test_good_values_pass(name, value, expected):
    checked, errors = _check(_ChA, "ch_a", name, value, name)
    assert errors == [] and checked == expected and type(checked) is type(expected)


@pytest.mark.parametrize(
    "name, value, fragment",
    [
        ("levels", 1, "levels = 1: out of range; allowed: int in 2..21"),
        ("levels", 22, "levels = 22: out of range"),
        ("levels", 3.0, "levels = 3.0: wrong type (float); allowed: int in 2..21"),
        ("levels", True, "levels = True: wrong type (bool)"),
        ("levels", "5", "levels = '5': wrong type (str)"),
        ("configurations", 4, "configurations = 4: wrong type (int); allowed: list of int"),
        ("configurations", [1, 7], "configurations[1] = 7: out of range; allowed: list of int in 1..6"),
        ("configurations", [1, 2.5], "configurations[1] = 2.5: wrong type (float)"),
        ("ratio", 0.6, "ratio = 0.6: out of range; allowed: number in 0.01..0.5"),
        ("ratio", float("nan"), "ratio = nan: out of range"),
        ("ratio", "0.2", "ratio = '0.2': wrong type (str)"),
        ("method", "fast", "method = 'fast': not an allowed choice; allowed: str one of modal | time"),
    ],
)
def test_bad_values_are_named_with_the_allowed_values(name, value, fragment):
    _, errors = _check(_ChA, "ch_a", name, value, name)
    assert len(errors) == 1 and fragment in errors[0], errors


def test_all_problems_of_a_params_file_are_reported_together():
    declarations = {"ch_a": _ChA, "ch_b": _ChB}
    document = {"all": {"levels": 12}, "notebooks": {"ch_a": {"method": "fast"}}, "extra": 1}
    with pytest.raises(BuildParameterError) as raised:
        resolve_build_parameters(document, declarations)
    messages = raised.value.messages
    assert any("all.levels (in ch_b) = 12: out of range; allowed: int in 2..9" in m for m in messages)
    assert not any("(in ch_a)" in m for m in messages)  # 12 is within ch_a's range 2..21
    assert any("notebooks.ch_a.method = 'fast'" in m for m in messages)
    assert any("unknown top-level key 'extra'" in m for m in messages)


def test_shared_and_per_notebook_values_are_resolved():
    declarations = {"ch_a": _ChA, "ch_b": _ChB}
    resolved = resolve_build_parameters({"all": {"levels": 3}, "notebooks": {"ch_b": {"levels": 9}}}, declarations)
    assert resolved.notebooks["ch_a"]["levels"] == 3 and resolved.sources["ch_a"]["levels"] == "all"
    assert resolved.notebooks["ch_b"]["levels"] == 9 and resolved.sources["ch_b"]["levels"] == "notebooks"
    assert resolved.overrides("ch_a") == {"levels": 3}
    assert resolved.notebooks["ch_a"]["configurations"] == [1, 4]


def test_yaml_exponent_without_dot_reads_as_a_number(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("design:\n  TAy: 1.1e5\n  Mmic: 12\nall:\n  tag: 1e5x\n")
    document = load_params_file(path)
    assert document["design"]["TAy"] == 110000.0 and isinstance(document["design"]["TAy"], float)
    assert document["all"]["tag"] == "1e5x"


def test_build_parameters_page_lists_design_overrides_beside_the_thesis_design():
    declarations = {"ch_a": _ChA}
    resolved = resolve_build_parameters(
        {"design": {"Mmic": 12.0}, "notebooks": {"ch_a": {"levels": 3}}},
        declarations,
        load_design=lambda: _FixedDesign({"Mmic": 10.0}),
    )
    page = render_build_parameters_page(resolved, {"ch_a": "2 A chapter"}, commit="abc1234")
    assert "| `Mmic` | **`12.0`** | `10.0` |" in page
    assert "| `levels` | **`3`** | `5` | int in 2..21 | PARAMS `notebooks:` |" in page
    assert "| `ratio` | `0.1` | `0.1` | number in 0.01..0.5 | default |" in page
    assert "commit `abc1234`" in page and "### 2 A chapter" in page
    note = render_override_note(resolved, "ch_a")
    assert "`Mmic = 12.0`" in note and "`levels = 3`" in note


class _FixedDesign(dict):
    """A design with fixed values whose with_values accepts known names and positive numbers."""

    def with_values(self, **overrides):
        for name, value in overrides.items():
            if name not in self:
                raise ValueError(f"unknown design variable {name!r}")
            if value <= 0:
                raise ValueError(f"{name} = {value} is out of range; allowed: {name} > 0")
        return _FixedDesign({**self, **overrides})


def test_executed_notebook_gets_hidden_parameter_cells_and_unique_ids(tmp_path):
    import nbformat

    from microscope_support.book.build import prepare_executed_notebook

    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        nbformat.v4.new_markdown_cell("# 2 A chapter"),
        nbformat.v4.new_code_cell("design_overrides = {}\nlevels = 5", metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell("levels = 3", metadata={"tags": ["injected-parameters"]}),
        nbformat.v4.new_code_cell("print(levels)"),
    ]
    stored = json.loads(nbformat.writes(notebook))
    stored["cells"][3]["id"] = "not a valid id"  # as a hand-edited notebook may have
    path = tmp_path / "ch_a.ipynb"
    path.write_text(json.dumps(stored))
    resolved = resolve_build_parameters({"notebooks": {"ch_a": {"levels": 3}}}, {"ch_a": _ChB})
    prepare_executed_notebook(path, resolved, "ch_a")
    cells = nbformat.read(path, as_version=4).cells
    assert cells[0].source == "# 2 A chapter" and "values other than its defaults" in cells[1].source
    assert "remove-cell" in cells[2].metadata.tags and "remove-cell" in cells[3].metadata.tags
    assert "remove-cell" not in cells[4].metadata.get("tags", [])
    assert len({cell["id"] for cell in cells}) == len(cells)
    assert all(re.fullmatch(r"[A-Za-z0-9_-]{1,64}", cell["id"]) for cell in cells)


@pytest.mark.book
def test_a_failing_notebook_is_reported_with_its_cell_and_error(tmp_path):
    import nbformat

    from microscope_support.book.build import _execute_notebook

    notebook = nbformat.v4.new_notebook()
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    notebook.cells = [
        nbformat.v4.new_code_cell("design_overrides = {}", metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell("x = 1"),
        nbformat.v4.new_code_cell("raise ValueError('Mmic = -1 is out of range')"),
    ]
    source = tmp_path / "failing.ipynb"
    nbformat.write(notebook, source)
    seconds, error = _execute_notebook(
        str(source), str(tmp_path / "out.ipynb"), {}, str(tmp_path), str(tmp_path / "kernel.log")
    )
    assert seconds > 0
    assert error is not None and "ValueError: Mmic = -1 is out of range" in error
    assert "In [3]: \"raise ValueError('Mmic = -1 is out of range')\"" in error, error
    executed = nbformat.read(tmp_path / "out.ipynb", as_version=4)
    assert any(output.get("output_type") == "error" for cell in executed.cells for output in cell.get("outputs", []))


def test_the_small_book_is_built_once_for_all_xdist_workers(tmp_path, monkeypatch):
    """Under pytest-xdist each worker asks for the small book: the first builds it in the
    session's shared folder, the others read its result (tests/book_pipeline.py)."""
    from tests import book_pipeline

    built = []

    def fake_run_build(build_root, params):
        built.append((build_root, params))
        return BookBuild(0, "the build's output", "", build_root)

    monkeypatch.setattr(book_pipeline, "run_build", fake_run_build)
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw1")
    for worker in ("popen-gw0", "popen-gw1"):
        (tmp_path / worker).mkdir()
        build = book_pipeline._shared_small_book(tmp_path / worker)
        assert build == BookBuild(0, "the build's output", "", tmp_path / "small-book")
    assert built == [(tmp_path / "small-book", smoke_params_document())]
