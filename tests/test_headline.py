"""The thesis's headline −17.5 % (eq. 4.4.1) is told honestly (issue 17).

- The conclusions page does not say that the recommendations of sections 4.1-4.3 "match"
  the −17.5 %, and it pastes the numbers that decide it: the subsets closest to Table 4.14,
  how many combinations of the recommendations reproduce Table 4.14, how many directions
  of change Table 4.14 determines, the identified design and its change.
- On the small book (tests/book_pipeline.py), the claims of the conclusions hold for the
  numbers of that build: the thesis's change lies outside the range the closest subsets
  give, no combination of the recommendations lies inside the 95 % region of the fit, and
  the conclusions page shows those numbers as the build computed them.
- The results table has one row for the −17.5 %.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from microscope_support.book.chapters import ch2_model, ch3_validation, ch4_design_studies, ch5_tuned_mass_damper
from microscope_support.book.glue import glued_text
from microscope_support.thesis.headline import ThesisValue, thesis_value
from tests.book_pipeline import REPO_ROOT, read_glued_values, small_book

CONCLUSIONS = REPO_ROOT / "book" / "conclusions.md"
CH4 = "ch4_design_studies"
#: The glue names the conclusions' paragraph on the −17.5 % must paste (from chapter 4).
HEADLINE_NAMES = (
    "combined_change_pct",
    "subset_top5_min_pct",
    "subset_top5_max_pct",
    "thesis_combined_change_pct",
    "table_4_14_recommendation_combinations_inside",
    "table_4_14_recommendation_combinations",
    "table_4_14_determined_directions",
    "table_4_14_identified_changes",
    "table_4_14_identified_change_pct",
    "table_4_14_identified_beyond_ceiling",
)
#: The change of the mean settling time within which the book's value counts as reproduced
#: (the results table's tolerance for a change, in percentage points).
CHANGE_TOLERANCE_PP = 3.0
#: A sentence that claims the recommendations reach the thesis's −17.5 %.
MATCH_CLAIM = re.compile(r"(is|are) matched by|matches the thesis|reproduces? the thesis's −17\.5", re.I)


def _headline_paragraph(text: str) -> str:
    start = text.index('**"An improvement of 17,5 %')
    return re.sub(r"\s+", " ", text[start : text.index("\n\n", start)])


def test_the_conclusions_do_not_claim_a_match():
    paragraph = _headline_paragraph(CONCLUSIONS.read_text(encoding="utf-8"))
    assert not MATCH_CLAIM.search(paragraph), MATCH_CLAIM.search(paragraph).group(0)
    for name in HEADLINE_NAMES:
        assert f"ch4_design_studies.ipynb::{name}" in paragraph, f"the paragraph does not paste {name}"
    assert "no independent confirmation" in paragraph


def test_one_row_of_the_results_table_is_the_minus_17_5_percent():
    change = ThesisValue.scalar("improved_settling_time_change_pct")
    mean = ThesisValue.scalar("improved_settling_time_s")
    every_row = [
        row for m in (ch2_model, ch3_validation, ch4_design_studies, ch5_tuned_mass_damper) for row in m.GLANCE
    ]
    rows = [row for row in every_row for q in row.quantities for t in q.thesis if t in (change, mean)]
    assert [row.key for row in rows] == ["t414-change"]


# --- on the small book -------------------------------------------------------------------


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    book = small_book(tmp_path_factory.getbasetemp())
    assert book.returncode == 0, book.stderr[-3000:]
    return book


def _html_text(path: Path) -> str:
    from tests.test_book_build import _page_text

    return _page_text(path)


@pytest.mark.book
def test_the_claims_hold_for_the_numbers_of_the_build(built):
    glued = read_glued_values(built.executed_dir / f"{CH4}.ipynb")
    thesis = thesis_value(ThesisValue.scalar("improved_settling_time_change_pct"))
    low, high = sorted((glued["subset_top5_min_pct"], glued["subset_top5_max_pct"]))
    # "against the thesis's -17.5 %": the closest subsets do not reach it in this build
    assert not low <= thesis <= high, (low, thesis, high)
    # "No combination of those recommendations inside their own limits reproduces Table 4.14"
    assert glued["table_4_14_recommendation_combinations"] > 0
    assert glued["table_4_14_recommendation_combinations_inside"] == 0
    # "Not reproduced": the reconstruction is outside the table's tolerance
    assert abs(glued["combined_change_pct"] - thesis) > CHANGE_TOLERANCE_PP
    # the page shows this build's numbers, as {glue:text} formats them
    text = _html_text(built.html_dir / "book" / "conclusions.html")
    paragraph = text[text.index("An improvement of 17,5 %") :]
    paragraph = paragraph[: paragraph.index("The model showed great insight")]
    assert not MATCH_CLAIM.search(paragraph)
    for name, spec in (
        ("subset_top5_min_pct", ".1f"),
        ("subset_top5_max_pct", ".1f"),
        ("combined_change_pct", ".1f"),
        ("table_4_14_identified_change_pct", ".1f"),
        ("table_4_14_determined_directions", "d"),
        ("table_4_14_recommendation_combinations", "d"),
    ):
        shown = glued_text(repr(glued[name]), spec)
        assert shown in paragraph, (name, shown, paragraph[:400])
    assert glued["table_4_14_identified_changes"] in paragraph


@pytest.mark.parametrize("reading", ("literal", "updated"))
def test_the_identified_changes_beyond_the_ceiling_are_those_above_it(reading):
    """beyond_practical_ranges names exactly the identified stiffness changes above the
    practical maximum of data/design_variables.csv (the +20 % the book reads elsewhere)."""
    from microscope_support.design import load_design, variable_table
    from microscope_support.thesis import table_4_14

    design, variables = load_design(reading), variable_table()
    identified = table_4_14.identified_changes(reading)
    beyond = table_4_14.beyond_practical_ranges(reading)
    for change in table_4_14.allowed_changes(design):
        if change.unit != "%":
            continue
        name = change.variables[0]
        ceiling_pct = (variables.loc[name, "practical_max"] / design[name] - 1) * 100
        value = float(identified.get(change.label, 0.0))
        assert (change.label in beyond) == (value > ceiling_pct + 1e-9), (change.label, value, ceiling_pct)


def test_no_combination_of_the_recommendations_fits_table_4_14():
    """Every non-empty combination of the seven choices is tried, each against the committed
    fit's 95 % limit (the claim of chapter 4 and the conclusions for the book's reading)."""
    from microscope_support.thesis import table_4_14

    combinations = table_4_14.recommendation_combinations("literal")
    assert len(combinations) == 2 ** len(table_4_14.RECOMMENDATION_GROUPS) - 1
    assert combinations["changes"].is_unique
    assert not combinations["inside"].any()
    assert (combinations["cost"] > combinations["limit"]).all()
