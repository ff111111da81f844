"""Every command-line path ends in a message and an exit code, never a traceback (issue 16):
a missing extra names the extra to install; a missing input file or output folder is
refused (no folder is created); a name or YAML key given twice is an error; the Sobol
sample size is checked as a power of two before anything runs; a wrongly cased design
variable gets its suggestion; ``results --json`` carries units; ``evaluate --csv/--json``
record the reading and the overrides; ``chapter --preset`` and ``--list-params``.

No notebook runs here: the papermill call of ``chapter`` is replaced by a recorder where a
test needs to see what would run.
"""

from __future__ import annotations

import io
import json
import sys

import nbformat
import pandas as pd
import pytest

from microscope_support import cli, evaluate, load_design
from microscope_support.book import presets
from tests.book_pipeline import REPO_ROOT, toc_notebook_stems


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``microscope-support *argv``."""
    try:
        code = cli.main(list(argv))
    except SystemExit as exit:
        code = exit.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture
def recorded_runs(monkeypatch):
    """Replace the papermill run of ``chapter`` by a recorder of (notebook, parameters)."""
    from microscope_support.book import build

    runs = []

    def fake_execute(source, output, parameters, cwd, log):
        runs.append((source, dict(parameters)))
        return 0.01, None

    monkeypatch.setattr(build, "_execute_notebook", fake_execute)
    return runs


# --- a missing optional extra names the extra to install (exit 1) -------------------------


@pytest.mark.parametrize("module", ["nbformat", "yaml", "papermill"])
@pytest.mark.parametrize(
    "argv",
    [
        ["results", "out.ipynb"],
        ["check-params", "examples/heavy-microscope.yaml"],
        ["chapter", "ch4", "-o", "out.ipynb"],
        ["chapter", "--list-params", "ch4"],
    ],
)
def test_a_missing_extra_names_the_extra_to_install(capsys, monkeypatch, module, argv):
    monkeypatch.setitem(sys.modules, module, None)  # `import module` now raises ModuleNotFoundError
    code, out, err = run(capsys, *argv)
    assert code == 1, err
    assert f"({module} is not installed)" in err and "pip install 'microscope_support[book]'" in err
    assert "Traceback" not in err


def test_a_lazy_import_of_an_extra_deep_down_is_caught_too(capsys, monkeypatch):
    def needs_pyarrow(args):
        import pyarrow  # noqa: F401  (as a study's code would)

    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setattr(cli, "command_variables", needs_pyarrow)  # build_parser looks it up at each call
    code, _, err = run(capsys, "variables")
    assert code == 1 and "microscope_support[cluster]" in err and "pyarrow is not installed" in err


def test_an_import_error_of_the_package_itself_is_not_disguised():
    error = ModuleNotFoundError("No module named 'microscope_support.nothing'", name="microscope_support.nothing")
    assert cli.missing_extra(error, "book") is None  # a bug shows as a bug, not as "install the extra"


# --- missing files and folders (exit 2, nothing created) -----------------------------------


def test_a_missing_params_file_is_refused(capsys, tmp_path, recorded_runs):
    code, _, err = run(
        capsys, "chapter", "ch3", "--params", str(tmp_path / "nonexist.yaml"), "-o", str(tmp_path / "x.ipynb")
    )
    assert code == 2 and f"--params {tmp_path / 'nonexist.yaml'}: the file does not exist" in err
    assert "Traceback" not in err and not recorded_runs
    code, _, err = run(capsys, "check-params", str(tmp_path / "nonexist.yaml"))
    assert code == 2 and "the file does not exist" in err


def test_an_output_in_a_missing_folder_is_refused_and_no_folder_is_created(capsys, tmp_path, recorded_runs):
    target = tmp_path / "nonexistent" / "dir" / "x.ipynb"
    code, _, err = run(capsys, "chapter", "ch4", "--preset", "smoke", "-o", str(target))
    assert code == 2 and f"--output {target}: the folder {target.parent} does not exist" in err
    assert not (tmp_path / "nonexistent").exists() and not recorded_runs
    for argv in (["evaluate", "-c", "4"], ["variables"], ["results", str(target)]):
        csv = tmp_path / "nonexistent" / "out.csv"
        code, out, err = run(capsys, *argv, "--csv", str(csv))
        assert code == 2 and f"--csv {csv}: the folder {csv.parent} does not exist" in err, (argv, err)
        assert not (tmp_path / "nonexistent").exists()
    code, _, err = run(capsys, "chapter", "ch4", "-o", str(tmp_path))
    assert code == 2 and "is a folder; give a file name" in err


def test_chapter_without_output_says_what_is_missing(capsys):
    code, _, err = run(capsys, "chapter", "ch4")
    assert code == 2 and "give --output FILE.ipynb" in err


# --- names and keys given twice (exit 2) ----------------------------------------------------


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["evaluate", "--set", "TAy=1e5", "--set", "TAy=1.2e5"], "--set TAy: given twice ('TAy=1e5' and 'TAy=1.2e5')"),
        (["chapter", "ch4", "-s", "levels=3", "-s", "levels=4", "-o", "x.ipynb"], "--set levels: given twice"),
        (["chapter", "ch4", "-d", "Mmic=11", "-d", "Mmic=12", "-o", "x.ipynb"], "--design Mmic: given twice"),
        (["chapter", "ch2", "-s", "configurations={a: 1, a: 2}", "-o", "x.ipynb"], "duplicate key 'a'"),
    ],
)
def test_a_name_given_twice_is_an_error(capsys, recorded_runs, argv, fragment):
    code, _, err = run(capsys, *argv)
    assert code == 2 and fragment in err, err
    assert not recorded_runs


def test_a_params_file_with_a_duplicate_key_names_the_key_and_its_lines(capsys, tmp_path, recorded_runs):
    path = tmp_path / "dup.yaml"
    path.write_text("design:\n  Mmic: 11.0\nnotebooks:\n  ch4_design_studies:\n    levels: 3\n    levels: 4\n")
    code, _, err = run(capsys, "check-params", str(path))
    assert code == 2
    assert f"PARAMS file {path}: duplicate key 'levels' at line 6 (first given at line 5)" in err
    path.write_text("design:\n  Mmic: 11.0\ndesign:\n  Mmic: 12.0\n")  # not "the last one wins"
    code, _, err = run(capsys, "check-params", str(path))
    assert code == 2 and "duplicate key 'design' at line 3 (first given at line 1)" in err
    code, _, err = run(capsys, "chapter", "ch4", "--params", str(path), "-o", str(tmp_path / "x.ipynb"))
    assert code == 2 and "duplicate key" in err and not recorded_runs


# --- the Sobol sample size, before anything runs --------------------------------------------


def test_sobol_samples_not_a_power_of_two_is_refused_before_the_chapter_runs(capsys, tmp_path, recorded_runs):
    code, _, err = run(capsys, "chapter", "ch4", "--set", "sobol_samples=100", "-o", str(tmp_path / "x.ipynb"))
    assert code == 2 and not recorded_runs
    assert "sobol_samples = 100: not a power of 2; allowed: int in 8..4096, a power of 2" in err
    params = tmp_path / "p.yaml"
    params.write_text("all:\n  sobol_samples: 100\n")
    code, _, err = run(capsys, "check-params", str(params))
    assert code == 2 and "all.sobol_samples (in ch4_design_studies) = 100: not a power of 2" in err
    code, _, err = run(capsys, "chapter", "ch4", "--set", "sobol_samples=128", "-o", str(tmp_path / "x.ipynb"))
    assert code == 0, err
    assert recorded_runs[-1][1]["sobol_samples"] == 128


# --- a wrongly cased design variable gets its suggestion -------------------------------------


@pytest.mark.parametrize(
    "argv", [["evaluate", "--set", "tay=1e5"], ["chapter", "ch4", "--design", "tay=1e5", "-o", "x.ipynb"]]
)
def test_a_lower_case_design_variable_gets_its_suggestion(capsys, recorded_runs, argv):
    code, _, err = run(capsys, *argv)
    assert code == 2 and "unknown design variable 'tay'; did you mean 'TAy'" in err, err
    assert "known: the" in err  # still says where the allowed names are


def test_a_wrongly_cased_chapter_parameter_gets_its_suggestion(capsys, recorded_runs):
    code, _, err = run(capsys, "chapter", "ch4", "--set", "Sobol_Samples=16", "-o", "x.ipynb")
    assert code == 2 and "(did you mean 'sobol_samples'?)" in err and "its parameters: reading" in err


# --- units and provenance in the machine-readable outputs -----------------------------------


def _executed_chapter(tmp_path, stem: str, glued: dict) -> str:
    """A notebook that looks like an executed run of chapter ``stem`` gluing ``glued``."""
    notebook = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell(f'chapter = Chapter("{stem}")')
    cell.outputs = [
        nbformat.v4.new_output(
            "display_data", data={"text/plain": repr(value)}, metadata={"scrapbook": {"name": name, "mime_prefix": ""}}
        )
        for name, value in glued.items()
    ]
    notebook.cells = [cell]
    path = tmp_path / "executed.ipynb"
    nbformat.write(notebook, path)
    return str(path)


def test_results_json_carries_the_unit_of_each_value(capsys, tmp_path):
    from microscope_support.book.glue import declarations

    declared = declarations("ch4_design_studies")
    assert declared["s_config4_mm"].unit == "mm" and declared["levels"].unit == ""
    path = _executed_chapter(
        tmp_path,
        "ch4_design_studies",
        {"s_config4_mm": 25.1, "levels": 5, "largest_length_effect": "L3", "l4_s_range_pct": 0.4},
    )
    code, out, err = run(capsys, "results", path, "--json")
    assert code == 0, err
    record = json.loads(out)
    assert record["s_config4_mm"] == {"value": 25.1, "unit": "mm", "what": declared["s_config4_mm"].what}
    assert record["l4_s_range_pct"]["unit"] == "%"
    assert record["levels"]["unit"] is None and record["levels"]["value"] == 5  # a count: dimensionless
    assert record["largest_length_effect"]["unit"] is None  # a text


def test_evaluate_csv_records_the_reading_and_the_overrides(capsys, tmp_path):
    path = tmp_path / "out.csv"
    code, _, err = run(
        capsys, "evaluate", "-c", "1,4", "--set", "TAy=1.1e5", "--reading", "updated", "--csv", str(path)
    )
    assert code == 0, err
    lines = path.read_text().splitlines()
    header = dict(line[2:].split(": ", 1) for line in lines if line.startswith("# ") and ": " in line)
    assert lines[0].startswith("# microscope-support ") and lines[0].endswith(" evaluate")
    assert json.loads(header["reading"]) == "updated"
    assert json.loads(header["design_changes"]) == {"TAy": 110000.0}
    assert json.loads(header["configurations"]) == [1, 4]
    frame = pd.read_csv(path, comment="#")  # the documented way to read it
    with pytest.warns(Warning):  # TAy is outside its practical range
        expected = evaluate(load_design("updated").with_values(TAy=1.1e5), 4).objective_s_mm
    assert list(frame["configuration"]) == [1, 4]
    assert frame["objective_s_mm"].iloc[1] == pytest.approx(expected, rel=1e-12)
    code, out, _ = run(capsys, "evaluate", "-c", "4", "--csv", "-")
    assert out.splitlines()[1:4] == ['# reading: "literal"', "# design_changes: {}", "# configurations: [4]"]
    assert list(pd.read_csv(io.StringIO(out), comment="#")["configuration"]) == [4]


def test_evaluate_json_records_reading_overrides_configurations_and_units(capsys):
    code, out, _ = run(capsys, "evaluate", "-c", "4", "--set", "Mmic=11", "--json")
    assert code == 0
    record = json.loads(out)
    assert record["reading"] == "literal" and record["design_changes"] == {"Mmic": 11.0}
    assert record["configurations"] == [4]
    assert record["units"]["objective_s_mm"] == "mm" and record["units"]["damping_ratio"] is None
    assert set(record["units"]) == set(record["results"][0])


# --- presets and --list-params ---------------------------------------------------------------


def test_chapter_preset_smoke_runs_with_the_presets_values_and_set_wins(capsys, tmp_path, recorded_runs):
    output = tmp_path / "out.ipynb"
    code, _, err = run(capsys, "chapter", "ch4", "--preset", "smoke", "-o", str(output))
    assert code == 0, err
    assert recorded_runs[-1][1] == presets.preset_parameters("smoke", "ch4_design_studies")
    code, _, err = run(capsys, "chapter", "ch4", "--preset", "smoke", "--set", "levels=3", "-o", str(output))
    assert code == 0, err
    assert recorded_runs[-1][1] == {**presets.preset_parameters("smoke", "ch4_design_studies"), "levels": 3}
    code, _, err = run(capsys, "chapter", "ch4", "--preset", "fast", "-o", str(output))
    assert code == 2 and "invalid choice: 'fast'" in err and "'smoke'" in err


def test_a_preset_key_in_a_params_file(capsys, tmp_path, recorded_runs):
    params = tmp_path / "p.yaml"
    params.write_text("preset: smoke\nnotebooks:\n  ch4_design_studies:\n    sobol_samples: 32\n")
    code, _, err = run(capsys, "chapter", "ch4", "--params", str(params), "-o", str(tmp_path / "x.ipynb"))
    assert code == 0, err
    assert recorded_runs[-1][1] == {**presets.preset_parameters("smoke", "ch4_design_studies"), "sobol_samples": 32}
    params.write_text("preset: smok\n")
    code, _, err = run(capsys, "check-params", str(params))
    assert code == 2 and "preset = 'smok': unknown preset (did you mean 'smoke'?); allowed: smoke" in err


def test_list_params_prints_type_default_allowed_and_the_measured_times(capsys):
    code, out, err = run(capsys, "chapter", "--list-params", "ch4")
    assert code == 0, err
    assert "  sobol_samples: int = 256; smoke: 16" in out
    assert "      allowed: 8..4096, a power of 2" in out
    assert "  reading: str = 'literal'" in out and "      allowed: literal | updated" in out
    assert "  configurations: list of int = []" in out  # the annotation gives the element type
    times = presets.chapter_times()["ch4_design_studies"]
    assert f"{times['default_s'] / 60:.1f} min" in out or f"{times['default_s']:.0f} s" in out
    assert f"{times['smoke_s']:.0f} s with --preset smoke" in out and times["measured"] in out


def test_every_chapter_has_its_measured_times_shipped_with_the_package():
    times = presets.chapter_times()
    for stem in toc_notebook_stems():
        # Measured times: the smoke preset is quick, but not always quicker (chapter 3's
        # padded spectra take about as long as its default); within 20 % of the default.
        assert 0 < times[stem]["smoke_s"] <= 1.2 * times[stem]["default_s"], stem
        assert times[stem]["measured"][:4].isdigit()  # the date, then the machine
    results = sorted((REPO_ROOT / "benchmarks" / "results").glob("chapter-times-*.txt"))
    assert results, "the benchmark's table is committed under benchmarks/results/"
    # the heavy chapter is where the preset matters: chapter 4's smoke run is at most half
    assert times["ch4_design_studies"]["smoke_s"] <= 0.5 * times["ch4_design_studies"]["default_s"]


# --- the last resorts: a refused design and an unforeseen error ------------------------------


def test_a_design_refused_deep_down_is_bad_input_and_a_bug_is_one_line_with_exit_1(capsys, monkeypatch):
    from microscope_support import DesignError

    def refuses(args):
        raise DesignError("design variable 'Mmic' = 1e+06 is beyond the model's linear range; allowed: ...")

    monkeypatch.setattr(cli, "command_variables", refuses)
    code, _, err = run(capsys, "variables")
    assert code == 2 and "error: design variable 'Mmic' = 1e+06" in err

    def breaks(args):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(cli, "command_variables", breaks)
    monkeypatch.delenv(cli.TRACEBACK_ENV_VAR, raising=False)
    code, _, err = run(capsys, "variables")
    assert code == 1 and "unexpected error ZeroDivisionError: division by zero" in err and "Traceback" not in err
    monkeypatch.setenv(cli.TRACEBACK_ENV_VAR, "1")
    with pytest.raises(ZeroDivisionError):
        cli.main(["variables"])
