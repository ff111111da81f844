"""The "Results at a glance" page (book/results.md, rows in microscope_support.book.glance and
the chapters' GLANCE): the cells computed from fake glued values, their verdicts and "not
defined"; the page pastes every cell of every row from the chapter that glues it; its glue
names are declared; its links point at tables the chapters make."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from microscope_support.book import glance
from microscope_support.book.glue import NOT_DEFINED, Chapter, declarations
from microscope_support.thesis.headline import ThesisValue, thesis_value

REPO_ROOT = Path(__file__).resolve().parents[1]
PAGE = REPO_ROOT / "book" / "results.md"
STEMS = ("ch2_model", "ch3_validation", "ch4_design_studies", "ch5_tuned_mass_damper")
ROWS = {stem: __import__(f"microscope_support.book.chapters.{stem}", fromlist=["GLANCE"]).GLANCE for stem in STEMS}
BY_KEY = {row.key: (stem, row) for stem, rows in ROWS.items() for row in rows}
GLUE = re.compile(r"\{glue:text\}`\.\./notebooks/(\w+)\.ipynb::(\w+)(?::[^`]*)?`")


def _thesis(q: glance.Quantity) -> list[float]:
    return [t if isinstance(t, float) else thesis_value(t) for t in q.thesis]


def exact_values(stem: str) -> dict[str, object]:
    """Glued values of chapter ``stem`` equal to the thesis's (differences zero), text for
    text, 1.0 elsewhere."""
    values: dict[str, object] = {}
    for row in ROWS[stem]:
        for q in row.quantities:
            if q.kind == "text":
                values.update({name: "CoM3" for name in q.book})
            elif q.kind == "largest difference":
                values.update({name: 0.0 for name in q.book})
            elif q.thesis:
                values.update(dict(zip(q.book, _thesis(q))))
            else:
                values.update({name: 1.0 for name in q.book})
    return values


def cells(key: str, **changes) -> dict[str, str]:
    """The cells of row ``key`` with the exact values, ``changes`` (name -> value) applied."""
    stem, row = BY_KEY[key]
    values = {**exact_values(stem), **changes}
    units = {name: entry.unit for name, entry in declarations(stem).items()}
    return glance.row_cells(row, values, units)


def test_the_page_has_every_headline_result():
    page = PAGE.read_text(encoding="utf-8")
    assert ":name: tab-results-at-a-glance" in page and page.count(":::{table}") == 1
    lines = [line for line in page.splitlines() if line.startswith("| ")][2:]
    assert len(lines) == len(BY_KEY) >= 15
    text = " ".join(lines)
    for place in (
        "Table 4.12",
        "Section 2.2",
        "12-mode listing",
        "static deflection",
        "objective $S$",
        "Section 3.1.2",
        "Table 4.14",
        "Eq. 4.4.1",
        "Table 5.2",
        "Table 5.4",
        "Eq. 5.2.1",
    ):
        assert place in text, place
    # each table row pastes the cells of one row, in the order of the chapters' GLANCE
    for line, (key, (stem, row)) in zip(lines, BY_KEY.items()):
        pasted = {name for s, name in GLUE.findall(line) if s == stem}
        assert {glance.cell_name(key, cell) for cell in row.cells} <= pasted, (key, line[:120])
        assert row.beyond == ("beyond the thesis" in line), key
    for stem in STEMS:
        for name in ("glance_summary", "glance_design"):
            assert f"../notebooks/{stem}.ipynb::{name}:`" in page, (stem, name)


def test_every_reference_ends_with_a_format_or_a_colon():
    """myst-nb splits ``{glue:text}`path::name` `` at its last colon, so a reference without a
    format ends with one (``path::name:``)."""
    page = PAGE.read_text(encoding="utf-8")
    bare = re.findall(r"\{glue:text\}`[^`:]*\.ipynb::\w+`", page)
    assert not bare, bare[:3]


def test_every_footnote_is_referenced_and_defined():
    page = PAGE.read_text(encoding="utf-8")
    referenced = set(re.findall(r"\[\^([\w-]+)\](?!:)", page))
    defined = set(re.findall(r"^\[\^([\w-]+)\]:", page, re.M))
    assert referenced == defined and referenced


def test_every_glue_name_of_the_page_is_declared():
    page = PAGE.read_text(encoding="utf-8")
    for stem, name in GLUE.findall(page):
        assert name in declarations(stem), f"book/results.md pastes {stem}::{name}, which is not declared"
        assert declarations(stem)[name].kind not in ("figure", "table"), (stem, name)
    for stem, rows in ROWS.items():
        for row in rows:
            for q in row.quantities:
                missing = sorted(set(q.book) - set(declarations(stem)))
                assert not missing, f"{stem}: row {row.key} reads undeclared {missing}"


def test_thesis_values_are_read_from_data_thesis():
    assert cells("t412-config1")["thesis"] == "3.45\u00a0Hz, 3.6\u00a0%"
    assert cells("t412-config4")["thesis"] == "3.01\u00a0Hz, 2.6\u00a0%"
    assert cells("t414-change")["thesis"] == "−17.5\u00a0%"
    assert cells("t54-change")["thesis"] == "−77.4\u00a0%"
    assert cells("t412-all")["thesis"] == "2.80–3.63\u00a0Hz, 2.1–5.3\u00a0%"


def test_equal_values_are_reproduced():
    for key, (_, row) in BY_KEY.items():
        verdict = cells(key)["verdict"]
        assert verdict == ("beyond the thesis" if row.beyond else "reproduced"), (key, verdict)


def test_a_difference_beyond_the_tolerance_gets_the_rows_verdict():
    first = cells("t412-config1", f1_config1_model=3.45 * 1.03)  # +3 % against 2.5 %
    assert first["verdict"] == "differs, explained"
    assert first["difference"] == "+3.0\u00a0%, 0.0\u00a0pp"
    assert cells("t52-k2", k2_mu01=857.4)["verdict"] == "thesis erratum"  # Table 5.2 prints 853
    change = cells("t414-change", combined_change_pct=-26.3)  # thesis -17.5 %
    assert change["verdict"] == "differs, explained" and change["difference"] == "−8.8\u00a0pp"
    six = cells("six-percent", added_min_eig_pct=5.6)  # "at least 6 %"
    assert six["verdict"] == "thesis erratum" and six["thesis"] == "at\u00a0least 6\u00a0%"
    assert cells("six-percent", added_min_eig_pct=6.0)["verdict"] == "reproduced"
    # a difference that prints as the tolerance counts as inside
    assert cells("t412-all", t412_max_freq_pct=2.5)["verdict"] == "reproduced"
    assert cells("t412-all", t412_max_freq_pct=2.51)["verdict"] == "differs, explained"


def test_a_missing_value_shows_not_defined():
    config4 = cells("t412-config4", zeta1_config4_model=None)
    assert config4["book"] == f"3.01\u00a0Hz, {NOT_DEFINED}" and config4["verdict"] == NOT_DEFINED
    mean = cells("t54-mean", mean_first_practical=NOT_DEFINED)
    assert mean["book"] == mean["difference"] == mean["verdict"] == NOT_DEFINED
    assert cells("sobol", sobol_first_ts=NOT_DEFINED)["book"] == NOT_DEFINED
    stem, row = BY_KEY["com-ratio"]
    empty = glance.row_cells(row, {}, {})
    assert empty["book"] == NOT_DEFINED and empty["verdict"] == NOT_DEFINED


def test_a_chapter_glues_its_rows_its_summary_and_its_design(monkeypatch):
    glued = {}
    monkeypatch.setattr(
        "microscope_support.book.glue.glue_value",
        lambda name, value, display=False: glued.__setitem__(name, value) or value,
    )
    chapter = Chapter("ch5_tuned_mass_damper")
    chapter.glue_many(exact_values("ch5_tuned_mass_damper"))
    chapter.glue("k2_mu01", 857.4)
    texts = glance.glue_rows(chapter, ROWS["ch5_tuned_mass_damper"])
    rows = ROWS["ch5_tuned_mass_damper"]
    beyond = sum(row.beyond for row in rows)
    assert texts["glance_summary"] == (
        f"{len(rows)} rows: {len(rows) - beyond - 1} reproduced, 1 thesis erratum, {beyond} beyond the thesis"
    )
    assert texts["glance_t52_k2_verdict"] == "thesis erratum"
    assert texts["glance_design"] == "the thesis's design"
    assert "TAy" in glance.glue_rows(chapter, rows, {"TAy": 1e-3})["glance_design"]
    assert set(texts) <= set(glued)


def test_the_rows_read_the_chapters_declared_units():
    assert cells("t51-m1")["book"].endswith("\u00a0kg") and cells("t52-k2")["book"].endswith("\u00a0N/m")
    assert cells("t52-zeta2")["within"] == "±0.0005"


def _chapter_sources(stem: str) -> str:
    notebook = nbformat.read(REPO_ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
    folder = REPO_ROOT / "src" / "microscope_support" / "book" / "chapters"
    sources = [folder / f"{stem}.py", folder / f"{stem}_tables.yaml"]  # the module, its tables' declarations
    return "\n".join([*(cell.source for cell in notebook.cells), *(p.read_text(encoding="utf-8") for p in sources)])


def test_every_chapter_glues_its_rows():
    for stem in STEMS:
        assert "glance.glue_rows(chapter" in _chapter_sources(stem), stem


def test_rows_refuse_bad_definitions():
    q = glance.Quantity(("f1_config1_model",), (ThesisValue.scalar("first_frequency_config1_hz"),), ".2f", "relative")
    with pytest.raises(ValueError, match="needs a tolerance"):
        glance.Row("x", (q,))
    with pytest.raises(ValueError, match="if_differs"):
        glance.Row("x", (), if_differs="wrong")
    with pytest.raises(ValueError, match="difference="):
        glance.Quantity(("a",), difference="ratio")


def test_the_book_wide_pages_link_to_existing_targets():
    """Every {numref} of the results, the conclusions and the introduction names a table or
    figure a chapter makes, every {ref} a label of a page, every {doc} a page of the book."""
    pages = {
        name: (REPO_ROOT / "book" / f"{name}.md").read_text(encoding="utf-8")
        for name in ("intro", "results", "conclusions", "cite", "api")
    }
    chapters = "\n".join(_chapter_sources(stem) for stem in STEMS)
    labels = set(
        re.findall(
            r"^\(([\w-]+)\)=",
            "\n".join(p.read_text(encoding="utf-8") for p in (REPO_ROOT / "book").glob("*.md")),
            re.MULTILINE,
        )
    )
    labels |= set(re.findall(r"\(([\w-]+)\)=", chapters)) | {"build-parameters"}
    # figures of the pages themselves (the introduction's drawing of the stand)
    named = chapters + "\n" + "\n".join(pages.values())
    for name, text in pages.items():
        for target in re.findall(r"\{numref\}`(?:[^`<]*<)?([\w-]+)>?`", text):
            declared = re.search(rf"^{target}:", chapters, re.MULTILINE)  # a key of a chapter's tables
            shown = f'"{target}"' in chapters or f":name: {target}" in named or declared
            assert target == "tab-results-at-a-glance" or shown, (
                name,
                target,
            )
        for target in re.findall(r"\{ref\}`(?:[^`<]*<)?([\w-]+)>?`", text):
            assert target in labels, (name, target)
        for target in re.findall(r"\{doc\}`(?:[^`<]*<)?([\w./-]+)>?`", text):
            path = (REPO_ROOT / "book" / target).resolve()
            assert path.with_suffix(".md").is_file() or path.with_suffix(".ipynb").is_file(), (name, target)
