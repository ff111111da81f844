"""Chapter 4 for what-if designs at the edge of the allowed ranges (issue 13).

The chapter must complete for every design the inputs allow, say in words what is unusual
about the design, and glue "not defined" (never NaN) where a question has no answer. Two
designs of the issue, run through papermill with the smoke parameters of
tests/notebook_cases.py without the three variants of the optimisation (their values then
read "not defined", which the page says in words), both at once (two processes):

- ``TAy = 1e-3 N m/rad`` with a 0.5 kg microscope: joint A is almost free about y; in every
  configuration the lowest mode is overdamped (the first mode of eq. 1.4.1 is then the first
  underdamped one) and the static deflection is kilometres, far outside the linear model's
  small rotations;
- ``TBx = 2000 N m/rad`` (a softer joint B; chapter 4 itself studies TBx/2): some modes are
  overdamped, the first mode is underdamped everywhere.

What must not depend on the design does not: the thesis's own numbers, the errata's
arithmetic, and the redistribution masks (which follow from the kinematics and the masses,
not from the stiffnesses).
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
import yaml

from microscope_support.book.glue import NOT_DEFINED, declarations
from microscope_support.thesis import ch4
from tests.book_pipeline import notebook_without_check, read_glued_values
from tests.notebook_cases import NOTEBOOK_CASES

pytestmark = pytest.mark.book

STEM = "ch4_design_studies"
ROOT = Path(__file__).resolve().parents[1]
DESIGNS = {"soft-joint-A": {"TAy": 1.0e-3, "Mmic": 0.5, "Fz": -5.0e-5}, "soft-joint-B": {"TBx": 2.0e3}}
#: The designs the chapter's parameter check refuses before any work (the static deflection is
#: beyond the linear range; tests/test_whatif_ch2.py checks the refusal): run without the check.
UNCHECKED: set[str] = set()  # the force keeps soft-joint-A inside the linear range


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """Both designs executed at once: name -> (path, glued values)."""
    runs = {}
    for name, overrides in DESIGNS.items():
        folder = tmp_path_factory.mktemp(name)
        params = folder / "parameters.yaml"
        params.write_text(
            yaml.safe_dump(
                {**NOTEBOOK_CASES[STEM].smoke_parameters, "optimisation_variants": False, "design_overrides": overrides}
            )
        )
        out = folder / f"{STEM}.ipynb"
        source = notebook_without_check(STEM, folder) if name in UNCHECKED else ROOT / "notebooks" / f"{STEM}.ipynb"
        command = [
            sys.executable,
            "-m",
            "papermill",
            str(source),
            str(out),
            "-k",
            "python3",
            "-f",
            str(params),
            "--cwd",
            str(folder),
            "--no-progress-bar",
            "--execution-timeout",
            "900",
        ]
        runs[name] = (out, subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
    results = {}
    for name, (out, process) in runs.items():
        log, _ = process.communicate(timeout=1800)
        assert process.returncode == 0, f"{name}: papermill failed:\n{log[-4000:]}"
        results[name] = (out, read_glued_values(out))
    return results


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_chapter_completes_and_glues_every_declared_name(executed, name):
    """No error output; every declared name glued; no number glued as NaN or infinity."""
    path, glued = executed[name]
    notebook = nbformat.read(path, as_version=4)
    errors = [o for c in notebook.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert errors == []
    assert sorted(set(declarations(STEM)) - set(glued)) == []
    for key, value in glued.items():
        assert not (isinstance(value, float) and not math.isfinite(value)), f"{key} glued as {value!r}"
        assert value not in ("nan", "inf", "NaN"), f"{key} glued as {value!r}"


def test_the_page_says_what_is_unusual_about_each_design(executed):
    _, a = executed["soft-joint-A"]
    note = a["design_note"]
    assert "TAy = 0.001 (Table 2.2: 5.55\u00a0×\u00a010⁴)" in note and "Mmic" in note
    assert "the lowest mode is overdamped" in note and "first underdamped mode" in note
    assert "small joint rotations" in note
    _, b = executed["soft-joint-B"]
    note = b["design_note"]
    assert "TBx = 2.0\u00a0×\u00a010³ (Table 2.2: 9.25\u00a0×\u00a010³)" in note
    assert "Some modes are overdamped" in note and "the lowest mode is overdamped" not in note
    # the figures of section 4.1.3 are labelled with this design's values, not the thesis's
    assert b["tbx_initial_text"] == "2.0\u00a0×\u00a010³" and b["tbx_changed_text"] == "1.0\u00a0×\u00a010³"
    # the variants left out: "not defined" values, and the page says why in words
    for glued in (a, b):
        assert glued["robust_change_pct"] == NOT_DEFINED and glued["mass_opt_total_kg"] == NOT_DEFINED
        assert "not run in this build" in glued["variants_note"]


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_what_does_not_depend_on_the_design_does_not(executed, name):
    _, glued = executed[name]
    thesis = ch4.thesis_scalars()
    assert glued["thesis_s_config4_mm"] == thesis["objective_s_config4_mm"]
    assert glued["thesis_combined_change_pct"] == thesis["improved_settling_time_change_pct"]
    errata = ch4.errata_values()
    assert glued["erratum_eq441_unrounded_pct"] == pytest.approx(errata["eq441_unrounded_pct"], rel=1e-12)
    # Tables 4.4, 4.5, 4.7: the kinematics and masses decide, as for the initial design
    for kind in ("horizontal", "vertical", "mass"):
        assert glued[f"n_valid_{kind}"] == 5
    assert glued["masks_match_all"] is True
