"""Every chapter on seeded random what-if designs (issue 13).

The book exists to be re-run with other designs. For a few seeded random what-if designs of
:func:`tests.whatif_designs.whatif_design` (three to eight variables changed by up to +-50 %,
clipped to the allowed ranges) every chapter notebook of ``_toc.yml`` runs through papermill
with its smoke parameters (tests/notebook_cases.py) and the design as ``design_overrides``,
two chapters at a time, as the build runs them. For each design either

- the PARAMS validation of the build refuses it before any chapter runs (the design
  overrides, :func:`~microscope_support.book.parameters.validate_design_overrides`, then the
  design check, :func:`~microscope_support.book.parameters.check_design`; the chapters'
  parameter cell runs the same), with a message that names the changed variables involved
  and says why; or
- every chapter completes: no error output, every declared glue name glued, no number glued
  as NaN or infinity (a value without an answer is glued as "not defined").
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import nbformat
import pytest
import yaml

from microscope_support.book.glue import declarations
from microscope_support.book.parameters import check_design, validate_design_overrides
from microscope_support.design import PracticalRangeWarning
from tests.book_pipeline import read_glued_values, toc_notebook_stems
from tests.notebook_cases import NOTEBOOK_CASES
from tests.whatif_designs import whatif_design

pytestmark = pytest.mark.book

ROOT = Path(__file__).resolve().parents[1]
#: Seeds of the what-if designs (``WHATIF_SEEDS=1,2,3,4`` runs others).
SEEDS = tuple(int(s) for s in os.environ.get("WHATIF_SEEDS", "1,2,3").split(","))
#: Chapters executed at once (the book build's two on a 2-core machine).
PARALLEL = 2
#: Seconds one chapter may take.
CHAPTER_TIMEOUT_S = 1800
STEMS = toc_notebook_stems()


def _refusal(overrides: dict) -> list[str]:
    """What the build's PARAMS validation says of the design (empty: it runs the chapters)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        checked, errors = validate_design_overrides(overrides)
        if errors:
            return errors
        problems, _ = check_design(checked, ["literal"])
    return problems


def _command(stem: str, overrides: dict, folder: Path) -> tuple[Path, list[str]]:
    params = folder / "parameters.yaml"
    params.write_text(yaml.safe_dump({**NOTEBOOK_CASES[stem].smoke_parameters, "design_overrides": overrides}))
    out = folder / f"{stem}.ipynb"
    return out, [
        sys.executable,
        "-m",
        "papermill",
        str(ROOT / "notebooks" / f"{stem}.ipynb"),
        str(out),
        "-k",
        "python3",
        "-f",
        str(params),
        "--cwd",
        str(folder),
        "--no-progress-bar",
        "--execution-timeout",
        str(CHAPTER_TIMEOUT_S),
    ]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """seed -> {"overrides", "refused" (messages), "chapters": stem -> (returncode, log, path, seconds)}."""
    out: dict[int, dict] = {}
    queue = []
    for seed in SEEDS:
        overrides = whatif_design(seed)
        problems = _refusal(overrides)
        out[seed] = {"overrides": overrides, "refused": problems, "chapters": {}}
        if problems:
            continue
        for stem in STEMS:
            folder = tmp_path_factory.mktemp(f"seed{seed}-{stem}")
            queue.append((seed, stem, *_command(stem, overrides, folder)))
    running: list = []
    while queue or running:
        while queue and len(running) < PARALLEL:
            seed, stem, path, command = queue.pop(0)
            process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            running.append((seed, stem, path, process, time.monotonic()))
        seed, stem, path, process, started = running.pop(0)
        log, _ = process.communicate(timeout=CHAPTER_TIMEOUT_S + 60)
        out[seed]["chapters"][stem] = (process.returncode, log, path, time.monotonic() - started)
    return out


@pytest.mark.parametrize("seed", SEEDS)
def test_a_refused_design_names_its_variables(runs, seed):
    run = runs[seed]
    if not run["refused"]:
        pytest.skip(f"design {seed} ({run['overrides']}) passes the design check; its chapters are run below")
    for message in run["refused"]:
        named = [name for name in run["overrides"] if f"{name} = " in message]
        assert named, f"design {seed}: the refusal names none of the changed variables: {message}"
        assert any(
            word in message
            for word in ("so ", "no equation", "beyond", "overdamped", "violate", "out of range", "precision")
        ), message


@pytest.mark.parametrize("stem", STEMS)
@pytest.mark.parametrize("seed", SEEDS)
def test_every_chapter_completes_for_a_whatif_design(runs, seed, stem):
    run = runs[seed]
    if run["refused"]:
        pytest.skip(f"design {seed} is refused before any chapter runs: {run['refused'][0][:200]}")
    returncode, log, path, _ = run["chapters"][stem]
    assert returncode == 0, f"design {seed} {run['overrides']}: {stem} failed:\n{log[-4000:]}"
    notebook = nbformat.read(path, as_version=4)
    errors = [
        output for cell in notebook.cells for output in cell.get("outputs", []) if output.get("output_type") == "error"
    ]
    assert errors == [], f"design {seed}: {stem} has error outputs {errors[:1]}"
    glued = read_glued_values(path)
    assert sorted(set(declarations(stem)) - set(glued)) == [], f"design {seed}: {stem} did not glue them"
    for name, value in glued.items():
        assert not (isinstance(value, float) and not math.isfinite(value)), f"{stem}: {name} glued as {value!r}"
        assert value not in ("nan", "inf", "-inf", "NaN"), f"{stem}: {name} glued as {value!r}"


def test_the_designs_are_whatif_designs(runs):
    """Several variables changed by at most +-50 %, the same design for the same seed."""
    from microscope_support import load_design

    base = load_design()
    for seed, run in runs.items():
        overrides = run["overrides"]
        assert 3 <= len(overrides) <= 10 and overrides == whatif_design(seed)
        for name, value in overrides.items():
            assert abs(value / base[name] - 1) <= 0.5 + 1e-3, (name, value)
    print(
        "\nwhat-if designs:",
        {
            seed: ("refused" if run["refused"] else {stem: round(entry[3]) for stem, entry in run["chapters"].items()})
            for seed, run in runs.items()
        },
    )


# --------------------------------------------------------------------------- found elsewhere
# What the random designs found in modules of other parts of the package (failing until fixed).
def test_two_inertias_of_one_link_changed_together_are_accepted():
    """book/parameters.py validate_design_overrides applies each override alone to the thesis's
    design, so a consistent change of two principal inertias of link 2 (what-if design 3:
    2-Ixx = 0.4499, 2-Izz = 0.3299 kg m^2; Table 4.2 itself ties 2-Izz to 2-Ixx) was refused
    because 2-Izz = 0.3299 alone violates the triangle inequality with 2-Ixx = 0.5."""
    overrides = {"2-Ixx": 0.4499, "2-Izz": 0.3299}
    from microscope_support import load_design

    load_design().with_values(overrides)  # a valid design
    checked, errors = validate_design_overrides(overrides)
    assert errors == [] and checked == overrides


def test_a_study_level_that_is_not_a_physical_design_does_not_stop_the_study():
    """studies/sweeps.py one_at_a_time (chapter 4's first study) for what-if design 2: its
    2-Izz = 0.3875 kg m^2 with 2-Ixx = 0.5 leaves room for 2-Iyy >= 0.1125 only, and the study
    level 2-Iyy = 0.8 x 0.12 = 0.096 violates the triangle inequality: the whole chapter
    stopped with "DesignError: parameter table row 69: principal inertias of link 2 ...
    violate the triangle inequality". The study must go on, that level not defined (NaN)."""
    import numpy as np

    from microscope_support import load_design
    from microscope_support.studies import sweeps

    design = load_design().with_values({"2-Izz": 0.3875})
    study = sweeps.one_at_a_time(["2-Iyy", "TAy"], 2, (4,), design, objective=False, progress=False)
    assert len(study) == 4
    low = study[(study["variable"] == "2-Iyy") & (study["level"] == 1)]
    assert np.isnan(low["settling_time_s"]).all()
    assert np.isfinite(study[study["variable"] == "TAy"]["settling_time_s"]).all()
