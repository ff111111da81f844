"""Chapter 5 for what-if designs at the edge of the allowed ranges (issue 13).

The chapter must complete for every design the inputs allow, and where its question has no
answer it must say so in words, with the glued value "not defined". Two designs of the
issue, run through papermill with small parameters:

- ``TAy = 1e-3 N m/rad`` with a 0.5 kg microscope: joint A is almost free about y, the first
  mode is overdamped and almost static, no oscillating mode reaches the 2 % band, the stand
  does not settle within the simulated window and the worst case of any damper does not
  either (it used to stop the chapter with ``DamperError: no underdamped mode has an
  amplitude above the 2 % band``);
- ``TBx = 2000 N m/rad`` (a softer joint B): one mode of configuration 1 is overdamped, every
  question has an answer.
"""

from __future__ import annotations

import math

import nbformat
import pytest

from microscope_support import data_files
from microscope_support.book.glue import declarations
from tests.book_pipeline import notebook_without_check, read_glued_values

pytestmark = pytest.mark.book

STEM = "ch5_tuned_mass_damper"
#: Small but complete: two configurations, one microscope mass, the smallest optimiser grids.
PARAMETERS = {
    "configurations": [1, 4],
    "microscope_masses_kg": [10.0],
    "mass_ratios": [0.1],
    "robust_mass_ratios": [0.1],
    "tradeoff_mass_ratios": [0.1],
    "robust_grid_f2": 3,
    "robust_grid_zeta2": 3,
    "sensitivity_grid": 3,
    "bode_points": 100,
}
DESIGNS = {"soft-joint-A": {"TAy": 1.0e-3, "Mmic": 0.5, "Fz": -5.0e-5}, "soft-joint-B": {"TBx": 2.0e3}}
#: The designs the chapter's parameter check refuses before any work (the static deflection is
#: beyond the linear range; tests/test_whatif_ch2.py checks the refusal): run without the check.
UNCHECKED: set[str] = set()  # the force keeps soft-joint-A inside the linear range


@pytest.fixture(scope="module", params=sorted(DESIGNS))
def executed(request, tmp_path_factory):
    import papermill
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    out = tmp_path_factory.mktemp(request.param) / f"{STEM}.ipynb"
    source = (
        notebook_without_check(STEM, out.parent) if request.param in UNCHECKED else root / "notebooks" / f"{STEM}.ipynb"
    )
    papermill.execute_notebook(
        str(source),
        str(out),
        kernel_name="python3",
        parameters={**PARAMETERS, "design_overrides": DESIGNS[request.param]},
        cwd=str(out.parent),
        progress_bar=False,
        execution_timeout=600,
    )
    return request.param, out, read_glued_values(out)


def test_chapter_completes_and_glues_every_declared_name(executed):
    """No error output; every declared name glued; no number glued as NaN or infinity (those
    are "not defined")."""
    _, path, glued = executed
    notebook = nbformat.read(path, as_version=4)
    errors = [o for c in notebook.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert errors == []
    assert sorted(set(declarations(STEM)) - set(glued)) == []
    for name, value in glued.items():
        assert not (isinstance(value, float) and not math.isfinite(value)), f"{name} glued as {value!r}"
        assert value not in ("nan", "inf", "NaN"), f"{name} glued as {value!r}"


def test_questions_without_an_answer_say_so(executed):
    """The soft joint A: the chapter says in words that no oscillating mode reaches the band and
    which definitions have no answer; the means and worst cases of the response-based
    definitions and the robust tuning are numbers beyond the thesis's window (followed there); the thesis's own numbers (errata,
    Table 5.1 from its numbers) are unchanged. The soft joint B: every question has an answer."""
    name, _, glued = executed
    if name == "soft-joint-A":
        assert glued["release_note"].startswith("no oscillating mode reaches the 2 % band")
        assert glued["defined_note"].startswith("Some definitions have no answer for this design")
        assert "configuration" in glued["first_mode_note"] and "not the slowest" in glued["first_mode_note"]
        # The response-based settling times are followed past the thesis's 20 s window as long
        # as the design needs (issue 16): the overdamped mechanism of joint A takes days.
        window = 20.0 - 5.01
        for key in (
            "mean_envelope_practical",
            "worst_envelope_practical",
            "worst_envelope_robust01",
            "practical_half_damping_s",
            "mean_measured_none",
        ):
            assert isinstance(glued[key], float) and glued[key] > window, f"{key} = {glued[key]!r}"
        assert isinstance(glued["robust01_f2"], float) and isinstance(glued["robust01_zeta2"], float)
        assert "not defined" not in glued["robust_note"]
        assert isinstance(glued["mean_first_practical"], float)  # eq. 1.4.1 on the first mode
    else:
        assert glued["defined_note"] == "Every definition has an answer in every configuration here."
        for key in (
            "mean_envelope_practical",
            "mean_measured_practical",
            "worst_envelope_robust01",
            "robust01_f2",
            "practical_half_damping_s",
        ):
            assert isinstance(glued[key], float) and glued[key] > 0, f"{key} = {glued[key]!r}"
    # the thesis's own arithmetic does not depend on the design: Table 5.1's m1 from Table 3.2
    # (to 0.05 kg, as in tests/test_damper.py) and (6.42 - 2.26)/6.42 (to 1e-9)
    t51 = data_files.read_table("table_5_1_sdof").set_index("quantity")["value"].astype(float)
    assert glued["m1_from_numbers"] == pytest.approx(t51["m1"], abs=0.05)
    before, after = (data_files.scalar(k) for k in ("model_settling_time_s", "tmd_optimal_mu005_settling_time_s"))
    assert glued["erratum_mu005_reduction_pct"] == pytest.approx((before - after) / before * 100, rel=1e-9)
