"""The errata page (book/errata.md) is triaged: a severity per erratum, chapters in order.

Issue 17: misprints, roundings, conventions and findings that change a conclusion must not
stand side by side unlabelled, and the sections run in the thesis's chapter order.
"""

import re
from pathlib import Path

ERRATA = Path(__file__).resolve().parents[1] / "book" / "errata.md"
SEVERITIES = ("changes a conclusion", "wrong value", "misprint", "convention", "rounding")


def _tables() -> dict[str, list[list[str]]]:
    """Rows of each errata table, keyed by the table's label."""
    tables: dict[str, list[list[str]]] = {}
    label = None
    for line in ERRATA.read_text(encoding="utf-8").splitlines():
        if line.startswith(":name:"):
            label = line.split(":name:")[1].strip()
            tables[label] = []
        elif label and line.startswith("| ") and not line.startswith(("| Severity", "| ---")):
            tables[label].append([cell.strip() for cell in line.strip().strip("|").split("|")])
        elif line.startswith(":::"):
            label = None if label and tables[label] else label
    return tables


def test_sections_follow_the_thesis_chapters():
    chapters = [int(m) for m in re.findall(r"^## Chapter (\d)", ERRATA.read_text(encoding="utf-8"), re.M)]
    assert chapters == [2, 3, 4, 5]


def test_every_erratum_has_a_severity_and_rows_are_sorted_by_it():
    tables = _tables()
    assert set(tables) == {f"tab-errata-summary-ch{n}" for n in (2, 3, 4, 5)}
    for label, rows in tables.items():
        assert rows, label
        severities = [row[0] for row in rows]
        assert all(s in SEVERITIES for s in severities), (label, severities)
        ranks = [SEVERITIES.index(s) for s in severities]
        assert ranks == sorted(ranks), (label, severities)
        assert all(len(row) == 5 for row in rows), label


def test_conclusion_changing_errata_are_the_known_ones():
    # The four findings the book argues change a conclusion of the thesis (chapters 4, 5).
    serious = {row[1] for rows in _tables().values() for row in rows if row[0] == "changes a conclusion"}
    assert "Section 5.2, Figure 5.2, section 6.1" in serious  # the 6 % added-damping claim
    assert "Table 5.4, eq. 5.2.1" in serious  # eq. 1.4.1 underestimates the damped settling time
    assert 'Section 4.4, "all improvements combined"' in serious
