"""Chapter 2 run with papermill for what-if designs (issue 13), with its smoke parameters.

- the thesis's design: the small book's run of the chapter (tests/book_pipeline.py: the same
  notebook, design and smoke parameters, so it is not run a second time);
- ``TBx = 2000 N m/rad`` given as papermill's command line gives it (``-p design_overrides
  '{"TBx": 2000.0}'``, a string the notebook's parameter check parses): one mode of
  configuration 1 is overdamped; the page lists it as such, compares the modes that exist
  and says "not defined" for the Adams mode without a counterpart;
- ``TAy = 1e-3 N m/rad, Mmic = 0.5 kg``: beyond the model's linear range (a static
  deflection of kilometres). The notebook's parameter check refuses it before any work, as
  the book build does, with a message naming both variables (the library refuses it too:
  microscope_support.validity); with a force of 5e-5 N it is inside the linear range and
  every cell of the chapter completes.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from microscope_support.book.glue import NOT_DEFINED, declarations
from tests.book_pipeline import REPO_ROOT, read_glued_values, small_book
from tests.notebook_cases import NOTEBOOK_CASES

pytestmark = pytest.mark.book

NOTEBOOK = REPO_ROOT / "notebooks" / "ch2_model.ipynb"
SMOKE = NOTEBOOK_CASES["ch2_model"].smoke_parameters
TIMEOUT_S = 600


def _execute(source: Path, output: Path, parameters: dict, cwd: Path) -> None:
    import papermill

    papermill.execute_notebook(
        str(source),
        str(output),
        parameters=parameters,
        kernel_name="python3",
        progress_bar=False,
        log_output=False,
        cwd=str(cwd),
        execution_timeout=TIMEOUT_S,
    )


def _outputs(path: Path) -> tuple[str, list[dict]]:
    """All text/markdown and text/plain of the executed notebook, and its error outputs."""
    notebook = nbformat.read(path, as_version=4)
    texts, errors = [], []
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "error":
                errors.append(output)
            for mime in ("text/markdown", "text/plain"):
                value = output.get("data", {}).get(mime)
                if value:
                    texts.append(value if isinstance(value, str) else "".join(value))
    return "\n".join(texts), errors


def _check_complete(path: Path) -> dict:
    glued = read_glued_values(path)
    missing = sorted(set(declarations("ch2_model")) - set(glued))
    assert not missing, f"declared but not glued: {missing}"
    text, errors = _outputs(path)
    assert errors == []
    assert "Traceback" not in text and not re.search(r"\bnan\b", text, re.IGNORECASE)
    return glued


def test_chapter_2_runs_for_the_thesis_design(tmp_path_factory):
    book = small_book(tmp_path_factory.getbasetemp())
    assert book.report()["parameters"]["ch2_model"]["design_overrides"] == {}
    assert all(book.report()["parameters"]["ch2_model"][name] == value for name, value in SMOKE.items())
    out = book.executed_dir / "ch2_model.ipynb"
    glued = _check_complete(out)
    for name, check in NOTEBOOK_CASES["ch2_model"].glue.items():
        check(glued[name])
    text, _ = _outputs(out)
    assert "(overdamped)" not in text and NOT_DEFINED not in text


def test_chapter_2_with_an_overdamped_mode_from_the_command_line(tmp_path):
    out = tmp_path / "ch2_tbx.ipynb"
    command = [
        sys.executable,
        "-m",
        "papermill",
        str(NOTEBOOK),
        str(out),
        "-k",
        "python3",
        "--cwd",
        str(tmp_path),
        "--no-progress-bar",
        "--log-level",
        "ERROR",
        "-p",
        "design_overrides",
        '{"TBx": 2000.0}',
        "-y",
        json.dumps(SMOKE),
    ]
    completed = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S, cwd=REPO_ROOT)
    assert completed.returncode == 0, completed.stderr[-3000:]
    glued = _check_complete(out)
    text, _ = _outputs(out)
    # the overdamped mode is listed as such, and its Adams counterpart is "not defined"
    assert "(overdamped)" in text and "model only" in text and NOT_DEFINED in text
    assert "one mode is overdamped" in text and "has no underdamped counterpart" in text
    # the questions that have an answer still get a number
    assert 0 <= glued["listing_within_1pct_literal"] <= 11
    assert glued["f1_config1_model"] < 3.45 and glued["mean_ts_model"] > 0


def test_chapter_2_refuses_a_design_beyond_the_linear_range_before_any_work(tmp_path):
    from papermill.exceptions import PapermillExecutionError

    out = tmp_path / "ch2_extreme_checked.ipynb"
    with pytest.raises(PapermillExecutionError) as refused:
        _execute(NOTEBOOK, out, {**SMOKE, "design_overrides": {"TAy": 1.0e-3, "Mmic": 0.5}}, tmp_path)
    error = refused.value
    assert error.ename == "NotebookParameterError"
    assert "TAy" in error.evalue and "Mmic" in error.evalue and "linear range" in error.evalue
    executed = nbformat.read(out, as_version=4)
    check = next(i for i, c in enumerate(executed.cells) if "check_notebook_parameters(" in c.source)
    assert all(c.get("execution_count") is None for c in executed.cells[check + 1 :] if c.cell_type == "code")


def test_chapter_2_runs_through_for_a_joint_a_nearly_free_inside_the_linear_range(tmp_path):
    """The same joint A (1e-3 N m/rad) and microscope under a force that keeps the rotations
    linear (0.07 rad): the check passes it and every cell completes, the first mode being an
    overdamped mechanism (listed as such; its Adams counterpart "not defined")."""
    out = tmp_path / "ch2_soft_linear.ipynb"
    _execute(NOTEBOOK, out, {**SMOKE, "design_overrides": {"TAy": 1.0e-3, "Mmic": 0.5, "Fz": -5.0e-5}}, tmp_path)
    _check_complete(out)
    text, _ = _outputs(out)
    assert "(overdamped)" in text and NOT_DEFINED in text
