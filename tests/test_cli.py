"""The command line ``microscope-support`` (issue 11): same numbers as the Python API, errors
that name the input and its allowed values, documented exit codes (0 ok, 1 failure, 2 bad input)."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys

import nbformat
import pytest

from microscope_support import cli, evaluate, load_design
from tests.book_pipeline import REPO_ROOT


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``microscope-support *argv`` (argparse's own errors included)."""
    try:
        code = cli.main(list(argv))
    except SystemExit as exit:
        code = exit.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_python_m_microscope_support_evaluates_configuration_4():
    completed = subprocess.run(
        [sys.executable, "-m", "microscope_support", "evaluate", "--configuration", "4", "--json"],
        capture_output=True,
        text=True,
        cwd=REPO_ROOT,
        timeout=120,
    )
    assert completed.returncode == 0, completed.stderr
    (row,) = json.loads(completed.stdout)["results"]
    assert row.pop("configuration") == 4
    assert row == evaluate(load_design(), 4).summary()  # the same numbers, to the last digit


def test_evaluate_prints_the_five_headline_numbers_of_every_configuration(capsys):
    code, out, err = run(capsys, "evaluate", "--configuration", "1-6", "--set", "TAy=1.1e5", "--reading", "updated")
    assert code == 0
    assert "TAy = 110000 N*m/rad is above its practical range 55500..66600 N*m/rad" in err  # a warning only
    for header in ("f1 [Hz]", "zeta1 [%]", "static deflection [mm]", "settling time [s]", "S [mm]"):
        assert header in out
    lines = {int(line.split()[0]): line.split()[1:] for line in out.splitlines() if line[:1].isdigit()}
    assert sorted(lines) == [1, 2, 3, 4, 5, 6]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = evaluate(load_design("updated").with_values(TAy=1.1e5), 5)
    f1, zeta1, static, settling, s = (float(x) for x in lines[5])
    assert f1 == pytest.approx(result.first_frequency_hz, abs=5e-4)
    assert zeta1 == pytest.approx(100 * result.first_damping_ratio, abs=5e-4)
    assert static == pytest.approx(result.static_deflection_mm, abs=5e-5)
    assert settling == pytest.approx(result.settling_time_s, abs=5e-4)
    assert s == pytest.approx(result.objective_s_mm, abs=5e-4)


def test_evaluate_csv_to_a_file_and_to_stdout(capsys, tmp_path):
    path = tmp_path / "out.csv"
    code, out, _ = run(capsys, "evaluate", "-c", "1,4", "--csv", str(path))
    assert code == 0 and "wrote" in out
    rows = list(csv.DictReader(line for line in path.open() if not line.startswith("#")))
    assert [row["configuration"] for row in rows] == ["1", "4"]
    assert float(rows[1]["objective_s_mm"]) == pytest.approx(evaluate(load_design(), 4).objective_s_mm, rel=1e-9)
    code, out, _ = run(capsys, "evaluate", "-c", "4", "--csv", "-")
    table = "\n".join(line for line in out.splitlines() if not line.startswith("#"))
    assert code == 0 and list(csv.DictReader(io.StringIO(table)))[0]["configuration"] == "4"
    assert "# warnings: []" in out  # the library's caveats travel with the numbers


@pytest.mark.parametrize(
    "argv, fragments",
    [
        (["evaluate", "-c", "7"], ["configuration 7 is not one of 1, 2, 3, 4, 5, 6"]),
        (["evaluate", "-c", "one"], ["'one' is not a configuration number", "e.g. 4, 1-6, 1,4 or all"]),
        (["evaluate", "--set", "TAY=1e5"], ["unknown design variable 'TAY'", "did you mean", "'TAy'"]),
        (["evaluate", "--set", "Mmic=true"], ["'Mmic' must be a number, got the text 'true'"]),
        (["evaluate", "--set", "Mmic=-1"], ["'Mmic' = -1 is out of range; allowed: Mmic > 0 kg"]),
        (["evaluate", "--set", "Mmic"], ["write NAME=VALUE"]),
        (["evaluate", "--reading", "fitted"], ["invalid choice: 'fitted'", "'literal', 'updated'"]),
        (["variables", "--group", "stifness"], ["did you mean 'stiffness'"]),
        (["nonsense"], ["invalid choice: 'nonsense'"]),
        (["chapter", "ch9", "-o", "x.ipynb"], ["chapter 'ch9' is not one of"]),
        (["results", "no-such-notebook.ipynb"], ["no-such-notebook.ipynb does not exist"]),
    ],
)
def test_bad_input_exits_2_naming_it(capsys, argv, fragments):
    code, _, err = run(capsys, *argv)
    assert code == 2, err
    for fragment in fragments:
        assert fragment in err, err


def test_variables_lists_units_and_ranges(capsys):
    code, out, _ = run(capsys, "variables", "--group", "stiffness")
    assert code == 0
    row = next(line for line in out.splitlines() if line.startswith("TAy"))
    for text in ("55500", "N*m/rad", "TAy > 0 N*m/rad", "44400", "66600"):
        assert text in row, row
    code, out, _ = run(capsys, "variables", "--json")
    records = {record["name"]: record for record in json.loads(out)}
    assert records["Mmic"]["practical_min"] == 9.0 and records["Mmic"]["unit"] == "kg"


def test_check_params_accepts_the_example_and_lists_every_problem_of_a_bad_file(capsys, tmp_path):
    code, out, err = run(capsys, "check-params", str(REPO_ROOT / "examples" / "heavy-microscope.yaml"))
    assert code == 0 and "valid for the 4 chapters" in out and "ch2_model: configurations = [1, 4]" in out
    assert "TAy = 110000 N*m/rad is above its practical range" in err
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "design:\n  Mmic: -2.0\n  TAY: 1e5\nnotebooks:\n  ch2_model:\n    configurations: [1, 9]\n"
        "    configuratons: [1]\n"
    )
    code, out, err = run(capsys, "check-params", str(bad))
    assert code == 2
    assert "3 problem(s)" in err or "4 problem(s)" in err
    assert "design.Mmic = -2.0" in err and "Mmic > 0 kg" in err
    assert "design.TAY = 100000.0: unknown design variable 'TAY'" in err
    assert "notebooks.ch2_model.configurations[1] = 9: out of range" in err
    assert (
        "notebooks.ch2_model.configuratons = [1]: unknown parameter of ch2_model (did you mean 'configurations'?)"
        in err
    )


def test_chapter_refuses_bad_parameters_before_running(capsys, tmp_path):
    output = tmp_path / "out.ipynb"
    code, _, err = run(
        capsys, "chapter", "ch2", "--set", "mode_shape_count=20", "--design", "TAy=1e-3", "-o", str(output)
    )
    assert code == 2
    assert "Bad parameters for ch2_model; the chapter was not run" in err
    assert "notebooks.ch2_model.mode_shape_count = 20: out of range; allowed: int in 1..12" in err
    assert not output.exists()


def _fake_chapter(tmp_path, monkeypatch):
    """A chapter ch7_fake with its declaration (a model beside the book's chapters)."""
    from typing import Annotated

    from pydantic import Field

    from microscope_support.book import chapter_parameters, parameters

    class Ch7Fake(chapter_parameters.Chapter):
        levels: int = chapter_parameters._p(5, "levels", 2, 21)
        configurations: list[Annotated[int, Field(ge=1, le=6)]] = chapter_parameters._p([1, 4], "configurations")

    monkeypatch.setitem(chapter_parameters.CHAPTERS, "ch7_fake", Ch7Fake)
    notebook = nbformat.v4.new_notebook()
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    notebook.cells = [
        nbformat.v4.new_code_cell(parameters.parameters_cell(Ch7Fake), metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell(
            "from myst_nb import glue\nglue('levels_used', levels)\n"
            "glue('first_configuration', configurations[0])\nglue('mass_kg', 10.0 + design_overrides.get('Mmic', 0))"
        ),
    ]
    path = tmp_path / "ch7_fake.ipynb"
    nbformat.write(notebook, path)
    return path


@pytest.mark.book
def test_chapter_runs_one_notebook_and_results_reads_its_numbers(capsys, tmp_path, monkeypatch):
    source = _fake_chapter(tmp_path, monkeypatch)
    monkeypatch.setattr(cli, "_chapter_sources", lambda: (["ch7_fake"], {"ch7_fake": source}))
    (tmp_path / "run").mkdir()  # the output's folder must exist (no folder is created for it)
    output = tmp_path / "run" / "out.ipynb"
    code, out, err = run(
        capsys,
        "chapter",
        "ch7",
        "--set",
        "levels=3",
        "--set",
        "configurations=[6, 2]",
        "--design",
        "Mmic=1.5",
        "-o",
        str(output),
    )
    assert code == 0, err
    assert "microscope-support results" in out
    code, out, _ = run(capsys, "results", str(output), "--json")
    assert code == 0
    assert {name: entry["value"] for name, entry in json.loads(out).items()} == {
        "levels_used": 3,
        "first_configuration": 6,
        "mass_kg": 11.5,
    }
    code, out, _ = run(capsys, "results", str(output), "--csv", "-")
    assert code == 0 and out.splitlines()[0] == "name,value,unit,what" and "levels_used,3" in out


def test_results_of_a_notebook_without_glue_is_a_failure(capsys, tmp_path):
    path = tmp_path / "empty.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), path)
    code, _, err = run(capsys, "results", str(path))
    assert code == 1 and "no glued values" in err


def test_help_documents_the_exit_codes_and_the_axes(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0
    assert "Exit codes: 0 success, 1 failure while running, 2 bad input" in out
    assert "y vertical (up)" in out
    for command in ("evaluate", "variables", "check-params", "chapter", "results"):
        assert command in out
