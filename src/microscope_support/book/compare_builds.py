"""Compare the glued values of two builds of the book (same inputs, same book; issue 8's
"numbers unchanged" check).

``python -m microscope_support.book.compare_builds BEFORE AFTER [--rel 1e-9]`` where each of
BEFORE and AFTER is a folder of executed chapter notebooks (``_build/src/notebooks`` or
``_build/cache``) or a JSON file ``{stem: {name: value}}``. Prints, per chapter, how many
names both builds glue, how many differ (numbers beyond the relative tolerance ``--rel``,
anything else when not equal), and the names only one of them glues; exit 1 if any differ
or if a name of BEFORE is missing AFTER (a name only AFTER glues is new, and allowed); exit 2
if BEFORE or AFTER holds no notebooks (a comparison of nothing proves nothing).
Figures and other rich outputs are compared by their MIME types only.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from microscope_support.book.results import Glued, read_glued_values

__all__ = ["load_glued", "compare_glued"]


def load_glued(source: str | Path) -> dict[str, dict]:
    """{stem: {name: value}} of a folder of executed notebooks or of a JSON file.

    Parameters
    ----------
    source : str or Path
        A folder of executed chapter notebooks (``*.ipynb``; a figure or other rich output
        is kept as ``{"mime": [its MIME types]}``) or a JSON file ``{stem: {name: value}}``.

    Raises
    ------
    FileNotFoundError
        If ``source`` is a folder without notebooks (or does not exist).
    """
    source = Path(source)
    if source.is_file():
        return json.loads(source.read_text())
    paths = sorted(source.glob("*.ipynb"))
    if not paths:  # a comparison of nothing would agree
        raise FileNotFoundError(f"{source} holds no executed notebooks (*.ipynb) nor is a JSON file of glued values")
    out = {}
    for path in paths:
        values = read_glued_values(path)
        out[path.stem] = {k: ({"mime": list(v.mime_types)} if isinstance(v, Glued) else v) for k, v in values.items()}
    return out


def _same(a, b, rel: float) -> bool:
    if isinstance(a, dict) and "mime" in a and isinstance(b, dict) and "mime" in b:
        return sorted(a["mime"]) == sorted(b["mime"])
    numbers = (int, float)
    if isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool) and not isinstance(b, bool):
        return math.isclose(a, b, rel_tol=rel, abs_tol=1e-300) or (a != a and b != b)
    return a == b


def compare_glued(before: dict, after: dict, rel: float = 1e-9) -> dict[str, dict]:
    """Per chapter: ``common``, ``differ`` (name -> (before, after)), ``only_before``, ``only_after``.

    Parameters
    ----------
    before, after : dict
        The glued values of the two builds, ``{stem: {name: value}}`` (:func:`load_glued`).
    rel : float
        Relative tolerance within which two numbers count as equal (dimensionless); any
        other value must be equal, a rich output must have the same MIME types.
    """
    report = {}
    for stem in sorted(set(before) | set(after)):
        b, a = before.get(stem, {}), after.get(stem, {})
        common = sorted(set(b) & set(a))
        report[stem] = {
            "common": len(common),
            "differ": {k: (b[k], a[k]) for k in common if not _same(b[k], a[k], rel)},
            "only_before": sorted(set(b) - set(a)),
            "only_after": sorted(set(a) - set(b)),
        }
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--rel", type=float, default=1e-9, help="relative tolerance for numbers")
    args = parser.parse_args(argv)
    try:
        report = compare_glued(load_glued(args.before), load_glued(args.after), args.rel)
    except (OSError, ValueError) as error:
        print(f"compare_builds: {error}", file=sys.stderr)
        return 2
    differing = 0
    for stem, r in report.items():
        differing += len(r["differ"])
        print(
            f"{stem}: {r['common']} names in both, {len(r['differ'])} differ "
            f"(rel {args.rel:g}), {len(r['only_before'])} only before, {len(r['only_after'])} only after"
        )
        for name, (b, a) in r["differ"].items():
            print(f"    {name}: {b!r} -> {a!r}")
        if r["only_before"]:
            differing += len(r["only_before"])
            print(f"    only before: {', '.join(r['only_before'])}")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
