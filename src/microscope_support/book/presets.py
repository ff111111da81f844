"""Named sets of chapter parameters (presets), declared once for the command line, PARAMS
files and the tests.

``smoke`` makes every chapter quick (a few levels, a small Sobol sample, one SLSQP start,
coarse damper grids): the values the test suite's small book runs with
(tests/notebook_cases.py reads them from here). Use it with::

    microscope-support chapter ch4 --preset smoke -o out.ipynb

or in a PARAMS file, for the whole book or for one chapter::

    preset: smoke                 # every chapter
    notebooks:
      ch4_design_studies:
        preset: smoke             # this chapter only
        levels: 3                 # explicit values win over the preset

A preset's values are checked like any other parameter (type, range, choices); a chapter
the preset does not name keeps its defaults. The measured run time of each chapter at its
defaults and with the ``smoke`` preset is :func:`chapter_times` (from
benchmarks/benchmark_chapter_times.py).
"""

from __future__ import annotations

import copy
import csv
from importlib import resources
from typing import Any

__all__ = ["PRESETS", "preset_names", "preset_parameters", "chapter_times", "CHAPTER_TIMES_FILE"]

#: preset name -> chapter stem -> {parameter name -> value}.
PRESETS: dict[str, dict[str, dict[str, Any]]] = {
    "smoke": {
        "ch2_model": {"configurations": [4], "mode_shape_count": 2, "animate_first_mode": False},
        # a shorter synthetic record and less padding; the thesis comparisons are unchanged
        "ch3_validation": {"synthetic_duration_s": 8.0, "padding_factor": 4},
        # two levels, a small Sobol sample, one SLSQP start
        "ch4_design_studies": {"levels": 2, "yoke_length_levels": 3, "sobol_samples": 16, "optimisation_starts": 1},
        # all six configurations (the thesis's means need them); a small worst case and
        # coarse optimiser grids
        "ch5_tuned_mass_damper": {
            "microscope_masses_kg": [10.0, 12.0],
            "robust_mass_ratios": [0.1],
            "tradeoff_mass_ratios": [0.05, 0.1],
            "robust_grid_f2": 5,
            "robust_grid_zeta2": 4,
            "sensitivity_grid": 3,
            "bode_points": 100,
        },
    },
}

#: The measured chapter run times, shipped with the package (see :func:`chapter_times`).
CHAPTER_TIMES_FILE = "chapter_times.csv"


def preset_names() -> tuple[str, ...]:
    """The names of the presets, sorted."""
    return tuple(sorted(PRESETS))


def preset_parameters(name: str, stem: str) -> dict[str, Any]:
    """The parameters preset ``name`` gives chapter ``stem`` (a copy; empty if it names none).

    Parameters
    ----------
    name : str
        A preset of :data:`PRESETS` (e.g. ``"smoke"``).
    stem : str
        The chapter notebook (``"ch4_design_studies"``).

    Returns
    -------
    dict
        Parameter name -> value.

    Raises
    ------
    ValueError
        If ``name`` is not a preset (the message lists the presets).
    """
    if name not in PRESETS:
        import difflib

        close = difflib.get_close_matches(str(name), list(PRESETS), n=2, cutoff=0.5)
        hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
        raise ValueError(f"preset {name!r} is not one of {', '.join(preset_names())}{hint}")
    return copy.deepcopy(PRESETS[name].get(stem, {}))


def chapter_times() -> dict[str, dict[str, Any]]:
    """The measured run time of each chapter at its defaults and with the ``smoke`` preset.

    Read from ``chapter_times.csv`` shipped in :mod:`microscope_support.book`, written by
    ``benchmarks/benchmark_chapter_times.py`` (whose table is committed under
    benchmarks/results/).

    Returns
    -------
    dict
        Chapter stem -> {``"default_s"``: float or None, ``"smoke_s"``: float or None,
        ``"measured"``: str (date and machine)}; empty if the file is missing.
    """
    try:
        text = resources.files("microscope_support.book").joinpath(CHAPTER_TIMES_FILE).read_text(encoding="utf-8")
    except (FileNotFoundError, ModuleNotFoundError):
        return {}
    rows = csv.DictReader(line for line in text.splitlines() if line and not line.startswith("#"))
    times: dict[str, dict[str, Any]] = {}
    for row in rows:

        def seconds(text: str | None) -> float | None:
            return float(text) if text not in (None, "") else None

        times[row["chapter"]] = {
            "default_s": seconds(row.get("default_s")),
            "smoke_s": seconds(row.get("smoke_s")),
            "measured": row.get("measured", ""),
        }
    return times
