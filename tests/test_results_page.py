"""The "Results at a glance" page (microscope_support.book.results_page): rendered from fake
glued values, its rows, verdicts and "not defined"; its glue names are declared by the
chapters; its links point at tables the chapters make; it reads an executed notebook."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from microscope_support.book import results_page as rp
from microscope_support.book.glue import NOT_DEFINED, declarations
from microscope_support.thesis.headline import ThesisValue, thesis_value

REPO_ROOT = Path(__file__).resolve().parents[1]


def _thesis(q: rp.Quantity) -> list[float]:
    return [t if isinstance(t, float) else thesis_value(t) for t in q.thesis]


def exact_glue(rows=rp.ROWS) -> dict[str, dict[str, object]]:
    """Glued values equal to the thesis's (differences zero), text for text, 1.0 elsewhere."""
    glued: dict[str, dict[str, object]] = {}
    for row in rows:
        for q in row.quantities:
            values = glued.setdefault(q.stem, {})
            if q.kind == "text":
                values.update({name: "CoM3" for name in q.book})
            elif q.kind == "largest difference":
                values.update({name: 0.0 for name in q.book})
            elif q.thesis:
                values.update(dict(zip(q.book, _thesis(q))))
            else:
                values.update({name: 1.0 for name in q.book})
        for stem, name, _ in rp._PLACEHOLDER.findall(row.explanation):
            glued.setdefault(stem, {}).setdefault(name, 1.0)
    return glued


def table_rows(page: str) -> list[list[str]]:
    """The body rows of the page's pipe table, as cells."""
    lines = [line for line in page.splitlines() if line.startswith("| ")]
    return [[cell.strip() for cell in line.strip("|").split(" | ")] for line in lines[2:]]


def by_key(page: str) -> dict[str, list[str]]:
    rows = table_rows(page)
    assert len(rows) == len(rp.ROWS)
    return {row.key: cells for row, cells in zip(rp.ROWS, rows)}


def test_the_table_has_every_headline_result():
    page = rp.render_results_page(exact_glue())
    assert f":name: {rp.TABLE_NAME}" in page and page.count(":::{table}") == 1
    rows = table_rows(page)
    assert len(rows) >= 15
    assert all(len(cells) == 7 for cells in rows)
    text = " ".join(cells[0] for cells in rows)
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


def test_thesis_values_are_read_from_data_thesis():
    cells = by_key(rp.render_results_page(exact_glue()))
    assert cells["t412-config1"][1] == "3.45\u00a0Hz, 3.6\u00a0%"
    assert cells["t412-config4"][1] == "3.01\u00a0Hz, 2.6\u00a0%"
    assert cells["t414-change"][1] == "−17.5\u00a0%"
    assert cells["t54-change"][1] == "−77.4\u00a0%"
    assert cells["t412-all"][1] == "2.80–3.63\u00a0Hz, 2.1–5.3\u00a0%"


def test_equal_values_are_reproduced_and_errata_stay_errata():
    cells = by_key(rp.render_results_page(exact_glue()))
    for row in rp.ROWS:
        verdict = cells[row.key][5]
        if row.beyond:
            assert verdict.startswith("beyond the thesis"), row.key
        else:
            assert verdict == "reproduced", (row.key, verdict)


def test_a_difference_beyond_the_tolerance_gets_the_rows_verdict():
    glued = exact_glue()
    glued["ch2_model"]["f1_config1_model"] = 3.45 * 1.03  # +3 % against 2.5 %
    glued["ch5_tuned_mass_damper"]["k2_mu01"] = 857.4  # Table 5.2 prints 853
    glued["ch4_design_studies"]["combined_change_pct"] = -26.3  # thesis -17.5 %
    glued["ch5_tuned_mass_damper"]["added_min_eig_pct"] = 5.6  # "at least 6 %"
    page = rp.render_results_page(glued)
    cells = by_key(page)
    assert cells["t412-config1"][5] == "differs, explained"
    assert cells["t412-config1"][3] == "+3.0\u00a0%, 0.0\u00a0pp"
    assert cells["t52-k2"][5] == "thesis erratum[^r-t52-k2]"
    assert cells["t414-change"][5] == "differs, explained[^r-t414-change]"
    assert cells["t414-change"][3] == "−8.8\u00a0pp"
    assert cells["six-percent"][5].startswith("thesis erratum")
    assert cells["six-percent"][1] == "at\u00a0least 6\u00a0%"
    # the notes of the rows that differ are on the page, their values filled in
    for label in ("r-t52-k2", "r-t414-change", "r-six-percent"):
        assert f"[^{label}]: " in page
    assert not re.search(r"\{ch\d_", page), "a placeholder of an explanation was left unfilled"


def test_a_missing_value_shows_not_defined():
    glued = exact_glue()
    del glued["ch2_model"]["zeta1_config4_model"]
    glued["ch5_tuned_mass_damper"]["mean_first_practical"] = NOT_DEFINED
    glued["ch4_design_studies"].pop("sobol_first_ts")
    del glued["ch3_validation"]
    cells = by_key(rp.render_results_page(glued))
    assert cells["t412-config4"][2] == f"3.01\u00a0Hz, {NOT_DEFINED}"
    assert cells["t412-config4"][5] == NOT_DEFINED
    assert cells["t54-mean"][2] == NOT_DEFINED and cells["t54-mean"][3] == NOT_DEFINED
    assert cells["t54-mean"][5] == NOT_DEFINED
    assert cells["sobol"][2] == NOT_DEFINED
    assert cells["f2-config4"][5] == NOT_DEFINED
    assert cells["com-ratio"][2] == NOT_DEFINED


def test_the_summary_counts_the_verdicts():
    page = rp.render_results_page(exact_glue())
    beyond = sum(row.beyond for row in rp.ROWS)
    assert (
        f"of its {len(rp.ROWS)} rows, {len(rp.ROWS) - beyond} are reproduced and {beyond} go beyond the thesis." in page
    )


def test_design_overrides_are_said():
    page = rp.render_results_page(exact_glue(), design_overrides={"TAy": 1e-3})
    assert "design overrides (`TAy`)" in page


def test_every_glue_name_is_declared_by_its_chapter():
    for stem, names in rp.glued_names().items():
        declared = declarations(stem)
        missing = sorted(names - set(declared))
        assert not missing, f"{stem} does not declare {missing}"
        figures = sorted(name for name in names if declared[name].kind in ("figure", "table"))
        assert not figures, f"{stem}: {figures} are figures or tables, not values"


def _chapter_sources(stem: str) -> str:
    notebook = nbformat.read(REPO_ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
    module = REPO_ROOT / "src" / "microscope_support" / "book" / "chapters" / f"{stem}.py"
    return "\n".join(cell.source for cell in notebook.cells) + module.read_text(encoding="utf-8")


def test_links_point_at_tables_of_the_chapters():
    sources = {stem: _chapter_sources(stem) for stem in rp.glued_names()}
    everything = "\n".join(sources.values())
    for row in rp.ROWS:
        for name in re.findall(r"\{numref\}`([^`<]+)`", row.shown):
            assert f'"{name}"' in everything or f":name: {name}" in everything, (row.key, name)
        for target in re.findall(r"\{doc\}`[^<`]*<\.\./(notebooks/\w+)>`", row.shown):
            assert (REPO_ROOT / f"{target}.ipynb").is_file(), (row.key, target)


def test_the_page_is_written_from_executed_notebooks(tmp_path):
    """write_results_page reads the glue records of the notebooks in staging/notebooks."""
    glued = exact_glue()
    (tmp_path / "notebooks").mkdir()
    (tmp_path / "book").mkdir()
    for stem, values in glued.items():
        notebook = nbformat.v4.new_notebook()
        cell = nbformat.v4.new_code_cell("glue")
        cell.outputs = [
            nbformat.v4.new_output(
                "display_data",
                data={"application/papermill.record/text/plain": repr(value)},
                metadata={"scrapbook": {"name": name, "mime_prefix": "application/papermill.record/"}},
            )
            for name, value in values.items()
        ]
        notebook.cells.append(cell)
        nbformat.write(notebook, tmp_path / "notebooks" / f"{stem}.ipynb")
    path = rp.write_results_page(tmp_path)
    assert path == tmp_path / "book" / "results.md"
    assert path.read_text(encoding="utf-8") == rp.render_results_page(glued)


def test_rows_refuse_bad_definitions():
    q = rp.Quantity(
        "ch2_model",
        ("f1_config1_model",),
        (ThesisValue.scalar("first_frequency_config1_hz"),),
        "Hz",
        ".2f",
        "relative",
        None,
    )
    with pytest.raises(ValueError, match="needs a tolerance"):
        rp.Row("x", "x", (q,), "x")
    with pytest.raises(ValueError, match="if_differs"):
        rp.Row("x", "x", (), "x", if_differs="wrong")
    with pytest.raises(ValueError, match="difference="):
        rp.Quantity("ch2_model", ("a",), difference="ratio")


def test_the_book_wide_pages_link_to_existing_targets():
    """Every {numref} of the conclusions and the introduction names a table or figure a
    chapter makes, every {ref} a label of a page, every {doc} a page of the book."""
    pages = {
        name: (REPO_ROOT / "book" / f"{name}.md").read_text(encoding="utf-8")
        for name in ("intro", "conclusions", "cite", "api")
    }
    chapters = "\n".join(_chapter_sources(stem) for stem in rp.glued_names())
    labels = set(
        re.findall(
            r"^\(([\w-]+)\)=",
            "\n".join(p.read_text(encoding="utf-8") for p in (REPO_ROOT / "book").glob("*.md")),
            re.MULTILINE,
        )
    )
    labels |= set(re.findall(r"\(([\w-]+)\)=", chapters)) | {"build-parameters", rp.RESULTS_LABEL}
    # figures of the pages themselves (the introduction's drawing of the stand)
    named = chapters + "\n" + "\n".join(pages.values())
    for name, text in pages.items():
        for target in re.findall(r"\{numref\}`(?:[^`<]*<)?([\w-]+)>?`", text):
            assert target == rp.TABLE_NAME or f'"{target}"' in chapters or f":name: {target}" in named, (
                name,
                target,
            )
        for target in re.findall(r"\{ref\}`(?:[^`<]*<)?([\w-]+)>?`", text):
            assert target in labels, (name, target)
        for target in re.findall(r"\{doc\}`(?:[^`<]*<)?([\w./-]+)>?`", text):
            path = (REPO_ROOT / "book" / target).resolve()
            assert path.with_suffix(".md").is_file() or path.with_suffix(".ipynb").is_file(), (name, target)
