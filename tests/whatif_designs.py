"""Seeded random what-if designs, as an engineer exploring the book would write them (issue 13).

A what-if design changes a few design variables of the thesis's design (Table 2.2) by up to
+-50 % each: joint stiffnesses and damping, link and microscope masses, lengths, inertias,
centres of mass and the held force. The values are rounded to four significant digits (as
one writes them into a PARAMS file) and clipped to the allowed ranges
(:func:`microscope_support.design.allowed_range`); a link's principal inertias are kept
inside the triangle inequality (the largest at most the sum of the other two), which
:class:`~microscope_support.Design` requires. The same seed gives the same design.

Used by tests/test_whatif_chapters.py (every chapter on a few designs) and
benchmarks/benchmark_whatif_books.py (the whole book on twenty).
"""

from __future__ import annotations

import math

import numpy as np

from microscope_support import load_design
from microscope_support.design import allowed_range, variables

#: Groups of design variables a what-if design changes (not the configuration angles,
#: which each chapter sets per configuration, nor the model-reading parameters).
GROUPS = ("stiffness", "damping", "mass", "length", "inertia", "centre_of_mass", "force")

#: Largest relative change of one variable.
MAX_CHANGE = 0.5

_INERTIA = {body: (f"{body}-Ixx", f"{body}-Iyy", f"{body}-Izz") for body in "1234"}


def candidates() -> list[str]:
    """The variables a what-if design may change (non-zero thesis value, one of :data:`GROUPS`)."""
    table = variables()
    return [name for name, row in table.iterrows() if row["group"] in GROUPS and row["value"] != 0]


def _clip(name: str, value: float) -> float:
    low, high, low_open, high_open, _ = allowed_range(name)
    tiny = 1e-12 * max(abs(low), abs(high) if math.isfinite(high) else 1.0, 1.0)
    if value < low or (low_open and value <= low):
        value = low + tiny if low_open else low
    if value > high or (high_open and value >= high):
        value = high - tiny if high_open else high
    return value


def whatif_design(seed: int, changed: tuple[int, int] = (3, 8), max_change: float = MAX_CHANGE) -> dict[str, float]:
    """A what-if design: ``{name: value}`` overrides of the thesis's design (module docstring).

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``.
    changed : (int, int)
        Fewest and most variables changed.
    max_change : float
        Largest relative change of a variable (0.5: +-50 %).
    """
    rng = np.random.default_rng(seed)
    base = load_design()
    names = candidates()
    count = int(rng.integers(changed[0], changed[1] + 1))
    chosen = sorted(str(name) for name in rng.choice(names, size=count, replace=False))
    overrides: dict[str, float] = {}
    for name in chosen:
        factor = 1.0 + rng.uniform(-max_change, max_change)
        overrides[name] = _clip(name, float(f"{base[name] * factor:.4g}"))
    for triple in _INERTIA.values():
        if not any(name in overrides for name in triple):
            continue
        values = {name: overrides.get(name, base[name]) for name in triple}
        largest = max(values, key=values.get)
        others = sum(v for n, v in values.items() if n != largest)
        if values[largest] > others:
            overrides[largest] = others
    return overrides


def params_document(overrides: dict[str, float], notebooks: dict | None = None) -> dict:
    """A PARAMS document (book/rerun.md) with the design ``overrides`` and, optionally,
    per-chapter parameters."""
    document: dict = {"design": dict(overrides)}
    if notebooks:
        document["notebooks"] = {stem: dict(values) for stem, values in notebooks.items() if values}
    return document
