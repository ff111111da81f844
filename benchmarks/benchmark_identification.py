"""Speed of the Table 4.14 identification (issue 9): prints a table of measured times.

The book's section 4.4 loads the committed identified designs and re-verifies them (the
"book" rows; goal: well under 30 s together); the full identification re-runs in the tests
and when the committed files are rewritten (the "identify" rows).

Run: .venv/bin/python benchmarks/benchmark_identification.py [--full]
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

# Run as a script (python benchmarks/benchmark_identification.py): the repository root is not on the path.
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.timing import best_of  # noqa: E402


def main(full: bool = False):
    from microscope_support.thesis import table_4_14 as t

    rows = [
        (
            "book: reproduction table + summary (both readings)",
            best_of(1, lambda: [t.summary(r) for r in ("literal", "updated")])[0],
        ),
        ("book: search path re-evaluated", best_of(1, lambda: t.path_table("literal"))[0]),
        (
            "book: singular values at the least-squares optimum",
            best_of(1, lambda: t.identifiability_table("literal"))[0],
        ),
        (
            "book: screening (the recommendations forced)",
            best_of(1, lambda: t.screening_table("literal", alone=False))[0],
        ),
        ("book: committed profiles re-evaluated", best_of(1, lambda: t.profile_table("literal"))[0]),
    ]
    book = sum(seconds for _, seconds in rows)
    rows.append(("book: all of the above", book))
    if full:
        rows.append(
            (
                "identify: literal reading (least squares, SVD, round search)",
                best_of(1, lambda: t.identify("literal"))[0],
            )
        )
    width = max(len(name) for name, _ in rows)
    print(f"{'step':<{width}}  time [s]")
    for name, seconds in rows:
        print(f"{name:<{width}}  {seconds:8.2f}")
    print(f"goal: the book's rows together well under 30 s ({'met' if book < 30 else 'NOT met'})")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also time the full identification (slow)")
    main(full=parser.parse_args().full)
