"""Chapter 3 for what-if designs at the edges of the allowed ranges (issue 13).

The chapter notebook runs (papermill, the smoke parameters of tests/notebook_cases.py) for

* ``TAy = 300 N m/rad, Mmic = 0.5 kg``: joint A soft about the vertical; the thesis
  load moves the microscope far beyond the laser's 5 mm range, so the synthetic records are
  clipped and every estimate of the Appendix E section is "not defined" (and the page says
  why), while the statics still have answers;
* ``TBx = 2000 N m/rad``: joint C would need a negative compliance to give Table 3.1, so the
  stand softened joint by joint does not exist ("not defined", with the reason).

Each run must complete, glue every declared name, print nothing to stderr (no warnings or
tracebacks on the page) and say in words what is not defined. The two runs go in parallel
(about a minute together on this machine).

Both designs stay inside the model's linear range under Table 3.1's 10 N (a softer joint A,
1e-3 N m/rad, would not: the library refuses its static deflections, and the book's check
refuses such a design under its own load). The tests run a copy without a parameter-check
cell, as they always did: they are about the chapter itself.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import pytest

from microscope_support.book.glue import NOT_DEFINED, declarations
from tests.book_pipeline import read_glued_values
from tests.notebook_cases import NOTEBOOK_CASES

STEM = "ch3_validation"
REPO = Path(__file__).resolve().parents[1]
NOTEBOOK = REPO / "notebooks" / f"{STEM}.ipynb"
# soft_joint_a: joint A soft (300 N m/rad: 0.045 rad under Table 3.1's 10 N, inside the linear range)
# and a 0.5 kg microscope: the microscope moves far beyond the laser's 5 mm range.
WHAT_IFS = {"soft_joint_a": {"TAy": 300.0, "Mmic": 0.5}, "soft_joint_b": {"TBx": 2.0e3}}


def _chapter_copy(out_dir: Path) -> Path:
    """The chapter without a parameter-check cell (see the module docstring)."""
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    notebook.cells = [
        cell
        for cell in notebook.cells
        if not (cell.cell_type == "code" and "check_notebook_parameters(" in cell.source)
    ]
    path = out_dir / f"{STEM}.ipynb"
    nbformat.write(notebook, path)
    return path


def _run(name: str, overrides: dict, out_dir: Path) -> tuple[Path, subprocess.CompletedProcess]:
    output = out_dir / f"{name}.ipynb"
    command = [
        sys.executable,
        "-m",
        "papermill",
        str(out_dir / f"{STEM}.ipynb"),
        str(output),
        "-k",
        "python3",
        "--cwd",
        str(out_dir),
        # the two chapters start their kernels at once: allow a loaded machine more than 60 s
        "--start-timeout",
        "300",
        "-y",
        json.dumps({"design_overrides": overrides}),
    ]
    for key, value in NOTEBOOK_CASES[STEM].smoke_parameters.items():
        command += ["-p", key, str(value)]
    return output, subprocess.run(command, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def executed(tmp_path_factory) -> dict[str, Path]:
    out_dir = tmp_path_factory.mktemp("whatif_ch3")
    _chapter_copy(out_dir)
    with ThreadPoolExecutor(max_workers=len(WHAT_IFS)) as pool:
        runs = {name: pool.submit(_run, name, overrides, out_dir) for name, overrides in WHAT_IFS.items()}
        results = {name: run.result() for name, run in runs.items()}
    for name, (_, process) in results.items():
        assert process.returncode == 0, f"chapter 3 failed for {name} {WHAT_IFS[name]}:\n{process.stderr[-3000:]}"
    return {name: path for name, (path, _) in results.items()}


def _stderr(path: Path) -> list[str]:
    notebook = nbformat.read(path, as_version=4)
    return [
        f"{cell.id}: {output.get('text', '')[:300]}"
        for cell in notebook.cells
        if cell.cell_type == "code"
        for output in cell.get("outputs", [])
        if output.get("name") == "stderr" or output.get("output_type") == "error"
    ]


@pytest.mark.book
@pytest.mark.parametrize("name", sorted(WHAT_IFS))
def test_chapter_3_completes_and_glues_every_declared_name(executed, name):
    values = read_glued_values(executed[name])
    missing = sorted(set(declarations(STEM)) - set(values))
    assert not missing, f"{name}: declared but not glued: {missing}"
    assert not _stderr(executed[name]), _stderr(executed[name])


@pytest.mark.book
def test_a_stand_beyond_the_sensor_range_has_no_estimates_and_says_why(executed):
    values = read_glued_values(executed["soft_joint_a"])
    estimates = [k for k in values if k.startswith("est_")]
    assert estimates and all(values[k] == NOT_DEFINED for k in estimates)
    stiffness = [k for k in values if k.startswith("stiffness_") and k.endswith("_error_pct")]
    assert stiffness and all(values[k] == NOT_DEFINED for k in stiffness)
    assert values["stiffness_script_n_per_m"] == NOT_DEFINED
    assert "leave the measuring range" in values["record_note"]
    assert "saturated" in values["staircase_note"]
    # the questions that do have answers keep numbers
    for key in (
        "uniform_factor",
        "static_ratio_max",
        "f1_config4_model_hz",
        "model_settling_time_s",
        "truth_frequency_hz",
        "clipped_pct",
        "fumu_eq_3_2_1_hz",
    ):
        assert isinstance(values[key], float), (key, values[key])
    assert values["clipped_pct"] > 50


@pytest.mark.book
def test_no_softened_stand_for_a_negative_joint_factor_and_the_page_says_why(executed):
    values = read_glued_values(executed["soft_joint_b"])
    assert values["joint_f1_hz"] == NOT_DEFINED
    assert values["joint_factor_C"] < 0
    assert "joint C" in values["joint_stand_sentence"] and "not positive" in values["joint_stand_sentence"]
    # its synthetic record stays in range: the estimators answer
    assert values["record_note"] == "" and isinstance(values["est_fitn_damping_error"], float)


_GLUE_REFERENCE = re.compile(r"\{glue:text\}`(?:\.\./notebooks/ch3_validation\.ipynb::)?([A-Za-z0-9_]+):?([^`]*)`")


def _references() -> list[tuple[str, str, str]]:
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    found = [
        ("notebook", m.group(1), m.group(2))
        for cell in notebook.cells
        if cell.cell_type == "markdown"
        for m in _GLUE_REFERENCE.finditer(cell.source)
    ]
    for line in (REPO / "book" / "errata.md").read_text().splitlines():
        found += [
            ("book/errata.md", m.group(1), m.group(2))
            for m in _GLUE_REFERENCE.finditer(line)
            if "ch3_validation.ipynb::" in m.group(0)
        ]
    return found


def test_every_glue_reference_of_chapter_3_is_declared_with_its_format():
    declared = declarations(STEM)
    references = _references()
    assert len(references) > 200
    wrong = [
        (where, name, fmt) for where, name, fmt in references if name not in declared or declared[name].format != fmt
    ]
    assert not wrong, f"undeclared names or formats other than declared: {wrong}"
