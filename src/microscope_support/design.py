"""Design variables of the stand: Table 2.2 of the thesis, validated.

A :class:`Design` is an immutable mapping from a variable's thesis name (``TOx``, ``zAy``,
``M3``, ``L2``, ``3-Iyy``, ``CoM4``, ``axis3``, ...) to its value in SI units (damping in
N m s/rad, centres of mass as a fraction of the link length, angles in rad). Besides the
59 variables of Table 2.2 it holds the Support's inclination (section 4.1.1) and the
model-reading parameter ``mic_offset`` (where the microscope's mass sits below point D,
see book/model-readings.md), whose value depends on the chosen *reading*:

- ``"literal"`` (default): the text as written; the microscope is a sphere centred at D
  with Imic = 0.1 kg m^2 (section 4.1.5).
- ``"updated"``: ``mic_offset`` and ``Imic`` fitted to the thesis's own Adams results
  (section 2.2 listing, Table 4.12, static deflections); see
  :mod:`microscope_support.thesis.model_updating`. Fitted values are never thesis data.
"""

from __future__ import annotations

import difflib
import math
import numbers
import sys
import warnings
from collections.abc import Mapping, Sequence
from functools import cache, lru_cache

import numpy as np
import pandas as pd

from microscope_support import data_files

__all__ = [
    "READINGS",
    "DesignError",
    "PracticalRangeWarning",
    "variable_table",
    "reading_table",
    "variable_names",
    "allowed_range",
    "practical_range",
    "practical_range_message",
    "Design",
    "variables",
    "load_design",
]

READINGS = ("literal", "updated")

#: Bodies whose three principal inertias must satisfy the triangle inequality.
_INERTIA_TRIPLES = {body: (f"{body}-Ixx", f"{body}-Iyy", f"{body}-Izz") for body in "1234"}

#: Variables that are not in Table 2.2 but that the model needs.
_MODEL_VARIABLES = ("mic_offset", "mic_inertia_ratio_x", "mic_inertia_ratio_z")


class DesignError(ValueError):
    """A design variable is unknown, missing or outside its allowed range."""


class PracticalRangeWarning(UserWarning):
    """A design variable was set outside its practical range (thesis section 4.3).

    The model still evaluates such a design (the value is inside its allowed range); the
    warning says that the thesis would not build it. Silence it with
    ``warnings.simplefilter("ignore", PracticalRangeWarning)``.
    """


@lru_cache(maxsize=1)
def variable_table() -> pd.DataFrame:
    """Table 2.2 with units, groups and ranges (``data/design_variables.csv``), by name."""
    return data_files.design_variables_table().set_index("name")


@lru_cache(maxsize=1)
def reading_table() -> pd.DataFrame:
    """Values of the model-reading parameters per reading (``data/model_readings.csv``)."""
    return pd.read_csv(data_files.data_dir() / "model_readings.csv")


@lru_cache(maxsize=1)
def variable_names() -> tuple[str, ...]:
    """Every variable a :class:`Design` holds, in table order."""
    return tuple(variable_table().index) + _MODEL_VARIABLES


@cache
def allowed_range(name: str) -> tuple[float, float, bool, bool, str]:
    """The values a variable may take: (low, high, low excluded, high excluded, text)."""
    if name == "mic_offset":
        return -0.5, 0.5, False, False, "-0.5 m <= mic_offset <= 0.5 m"
    if name.startswith("mic_inertia_ratio"):
        return 0.0, 100.0, True, False, f"0 < {name} <= 100"
    row = variable_table().loc[name]
    group = row["group"]
    if group in ("stiffness", "mass", "length", "inertia"):
        return 0.0, math.inf, True, False, f"{name} > 0 {row['unit']}"
    if group == "damping":
        return 0.0, math.inf, False, False, f"{name} >= 0 {row['unit']}"
    if group == "centre_of_mass":
        return 0.0, 1.0, False, False, f"0 <= {name} <= 1 (0-100 % of the link length)"
    if group == "angle":
        lo, hi = float(row["practical_min"]), float(row["practical_max"])
        return (
            lo,
            hi,
            False,
            False,
            (
                f"{lo:.6g} rad <= {name} <= {hi:.6g} rad "
                f"({math.degrees(lo):.0f} to {math.degrees(hi):.0f} deg, Table 4.13)"
            ),
        )
    if group == "geometry":
        return -math.pi / 2, math.pi / 2, True, True, f"-pi/2 < {name} < pi/2 rad"
    return -math.inf, math.inf, False, False, f"{name} finite"


def practical_range(name: str) -> tuple[float, float] | None:
    """The practical range (low, high) of a variable (thesis section 4.3), or None if the
    thesis gives none (``practical_min/max`` of ``data/design_variables.csv``).

    Parameters
    ----------
    name : str
        A design variable's name (``data/design_variables.csv``).
    """
    if name not in variable_table().index:
        if name in _MODEL_VARIABLES:
            return None
        raise _unknown(name)
    row = variable_table().loc[name]
    low, high = row["practical_min"], row["practical_max"]
    if pd.isna(low) or pd.isna(high):
        return None
    return float(low), float(high)


def practical_range_message(name: str, value: float) -> str | None:
    """Why ``value`` is outside the practical range of ``name`` (None if inside or no range).

    Parameters
    ----------
    name : str
        A design variable's name.
    value : float
        The value to check, in the variable's SI unit.
    """
    bounds = practical_range(name)
    if bounds is None:
        return None
    low, high = bounds
    tolerance = 1e-9 * max(abs(low), abs(high), 1e-300)
    if low - tolerance <= value <= high + tolerance:
        return None
    unit = variable_table().loc[name, "unit"]
    unit = "" if unit == "1" else f" {unit}"
    span = f"{low:.6g}{unit}" if low == high else f"{low:.6g}..{high:.6g}{unit}"
    side = "above" if value > high else "below"
    fixed = " (the thesis keeps it at its initial value)" if low == high else ""
    return (
        f"{name} = {value:.6g}{unit} is {side} its practical range {span}{fixed} "
        f"(thesis section 4.3, as stored in data/design_variables.csv); the model still evaluates it"
    )


def _check_value(name: str, value) -> float:
    if isinstance(value, (bool, np.bool_)):
        raise DesignError(
            f"design variable {name!r} must be a number, got the boolean {value!r} (booleans are not taken as 0/1)"
        )
    if isinstance(value, str):
        text = value.strip().replace("_", "")
        try:
            value = float(text)
        except ValueError:
            raise DesignError(f"design variable {name!r} must be a number, got the text {value!r}") from None
    elif isinstance(value, numbers.Real):
        value = float(value)
    else:
        raise DesignError(f"design variable {name!r} must be a number, got {value!r} ({type(value).__name__})")
    lo, hi, low_open, high_open, text = allowed_range(name)
    if not math.isfinite(value):
        raise DesignError(f"design variable {name!r} = {value} is not finite; allowed: {text}")
    if (value <= lo if low_open else value < lo) or (value >= hi if high_open else value > hi):
        raise DesignError(f"design variable {name!r} = {value:.6g} is out of range; allowed: {text}")
    return value


def _suggestions(name: str, known: Sequence[str], n: int = 3) -> list[str]:
    """The names of ``known`` closest to ``name``: those equal but for case first (``tay``
    -> ``TAy``), then the close ones by spelling, compared without case too."""
    folded: dict[str, list[str]] = {}
    for candidate in known:
        folded.setdefault(candidate.casefold(), []).append(candidate)
    same = folded.get(name.casefold(), [])
    close = difflib.get_close_matches(name, list(known), n=n, cutoff=0.5)
    close_folded = [
        candidate
        for key in difflib.get_close_matches(name.casefold(), list(folded), n=n, cutoff=0.5)
        for candidate in folded[key]
    ]
    return list(dict.fromkeys(same + close + close_folded))[:n]


def _unknown(name: str) -> DesignError:
    close = _suggestions(name, variable_names())
    hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
    return DesignError(
        f"unknown design variable {name!r}{hint} "
        f"(known: the {len(variable_names())} names of data/design_variables.csv "
        f"and model_readings.csv)"
    )


class Design(Mapping):
    """A validated, immutable set of design variables (SI units).

    Use :func:`load_design` to get the thesis's initial design and :meth:`with_values`
    to derive new ones; :func:`variables` lists every name with its unit, allowed range
    and practical range.

    A value may be given as a number or as a string holding one (``"1.1e5"``, as a YAML
    file or the command line gives it); booleans are refused. A value outside the allowed
    range raises :class:`DesignError`; a value inside it but outside the practical range of
    thesis section 4.3 gives a :class:`PracticalRangeWarning` from :meth:`with_values`.

    Parameters
    ----------
    values : mapping of str to float
        Every design variable (name -> value in SI units); numeric strings are taken as numbers.
    reading : str
        The model reading, one of :data:`READINGS` (default ``"literal"``).
    """

    __slots__ = ("_values", "reading", "_vector_cache")

    def __init__(self, values: Mapping[str, float], reading: str = "literal"):
        if reading not in READINGS:
            raise DesignError(f"reading {reading!r} is not one of {READINGS}")
        names = variable_names()
        for name in values:
            if name not in names:
                raise _unknown(name)
        missing = [n for n in names if n not in values]
        if missing:
            raise DesignError(f"design is missing variable(s) {missing}")
        checked = {n: _check_value(n, values[n]) for n in names}
        for body, triple in _INERTIA_TRIPLES.items():
            a, b, c = (checked[n] for n in triple)
            for big, (s1, s2) in ((a, (b, c)), (b, (a, c)), (c, (a, b))):
                if big > s1 + s2 * (1 + 1e-12):
                    raise DesignError(
                        f"principal inertias of link {body} {dict(zip(triple, (a, b, c)))} violate "
                        f"the triangle inequality (each must be <= the sum of the other two)"
                    )
        mic = (
            checked["Imic"] * checked["mic_inertia_ratio_x"],
            checked["Imic"],
            checked["Imic"] * checked["mic_inertia_ratio_z"],
        )
        if max(mic) > sum(mic) - max(mic) + 1e-12 * max(mic):
            raise DesignError(
                f"principal inertias of the microscope {mic} (Imic times mic_inertia_ratio_x, 1, "
                "mic_inertia_ratio_z) violate the triangle inequality"
            )
        self._values = checked
        self.reading = reading
        self._vector_cache: dict[tuple[str, ...], tuple[float, ...]] | None = None

    # Mapping interface
    def __getitem__(self, name: str) -> float:
        try:
            return self._values[name]
        except KeyError:
            raise _unknown(name) from None

    def __iter__(self):
        return iter(self._values)

    def values_of(self, names: tuple[str, ...]) -> tuple[float, ...]:
        """The values of ``names``, in order (kept per tuple of names: a design is immutable,
        and the model asks for the same tuples on every evaluation).

        Parameters
        ----------
        names : tuple of str
            Design variable names.
        """
        cache = self._vector_cache
        if cache is None:
            cache = {}
            self._vector_cache = cache
        values = cache.get(names)
        if values is None:
            values = cache[names] = tuple(self[name] for name in names)
        return values

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        changed = {k: v for k, v in self._values.items() if v != _initial(self.reading)[k]}
        return f"Design(reading={self.reading!r}, changed={changed})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Design) and self.reading == other.reading and self._values == other._values

    def __hash__(self):
        return hash((self.reading, tuple(self._values.values())))

    def with_values(self, values: Mapping[str, float] | None = None, **overrides) -> Design:
        """A new validated design with some variables changed.

        Names that are not Python identifiers (``3-Iyy``) go in the mapping argument:
        ``design.with_values({"3-Iyy": 2.5}, TAy=1.1e5)``.

        Parameters
        ----------
        values : mapping of str to float, optional
            Variables to change (name -> value in SI units); for names that are not identifiers.
        **overrides : float
            More variables to change, as keywords (``TAy=1.1e5``).
        """
        new = dict(self._values)
        changes = {**(values or {}), **overrides}
        for name, value in changes.items():
            if name not in new:
                raise _unknown(name)
            new[name] = value
        design = Design(new, self.reading)
        if _called_from_outside():
            messages = design.practical_range_problems(list(changes))
            if messages:
                warnings.warn("; ".join(messages), PracticalRangeWarning, stacklevel=2)
        return design

    def practical_range_problems(self, names=None) -> list[str]:
        """One message per variable (of ``names``, default all) outside its practical range
        (thesis section 4.3), naming the value and the range; empty if none.

        Parameters
        ----------
        names : sequence of str, optional
            The variables to check (default: all).
        """
        names = list(self._values) if names is None else names
        found = [practical_range_message(name, self[name]) for name in names]
        return [message for message in found if message is not None]

    @property
    def force_magnitude_n(self) -> float:
        """The magnitude of the held force (Fx, Fy, Fz) [N]."""
        return float(np.linalg.norm(self.values_of(("Fx", "Fy", "Fz"))))

    def as_series(self) -> pd.Series:
        """The values as a pandas Series indexed by name."""
        return pd.Series(self._values, name="value")

    def changes(self) -> dict[str, tuple[float, float]]:
        """Variables that differ from the initial design of the same reading: name -> (initial, now)."""
        base = _initial(self.reading)
        return {k: (base[k], v) for k, v in self._values.items() if v != base[k]}


def _called_from_outside() -> bool:
    """Whether the caller of ``with_values`` is user code (not this package's own studies,
    which sweep beyond the practical ranges on purpose)."""
    caller = sys._getframe(2).f_globals.get("__name__", "")
    return not (caller == "microscope_support" or caller.startswith("microscope_support."))


def variables(group: str | None = None) -> pd.DataFrame:
    """Every design variable with its unit, thesis value, allowed range and ranges of chapter 4.

    Parameters
    ----------
    group : str, optional
        Keep one group: stiffness, damping, mass, length, force, inertia, angle,
        centre_of_mass, geometry (``data/design_variables.csv``), or ``model`` for the
        model-reading parameters (``data/model_readings.csv``).

    Returns
    -------
    pandas.DataFrame
        Indexed by name; columns ``value`` (literal reading, SI), ``unit``, ``group``,
        ``description``, ``allowed`` (what :class:`Design` accepts), ``study_min``,
        ``study_max`` (chapter 4's one-at-a-time range), ``practical_min``,
        ``practical_max`` (section 4.3; NaN where the thesis gives none).
    """
    table = variable_table()
    frame = table[
        ["value", "unit", "group", "description", "study_min", "study_max", "practical_min", "practical_max"]
    ].copy()
    frame["value"] = [_initial("literal")[name] for name in frame.index]
    model = pd.DataFrame(
        {
            "value": [_initial("literal")[name] for name in _MODEL_VARIABLES],
            "unit": ["m", "1", "1"],
            "group": "model",
            "description": [
                "offset of the microscope's centre of mass below point D (model reading)",
                "microscope inertia about x as a multiple of Imic (model reading)",
                "microscope inertia about z as a multiple of Imic (model reading)",
            ],
        },
        index=pd.Index(_MODEL_VARIABLES, name="name"),
    )
    frame = pd.concat([frame, model])
    frame.index.name = "name"
    frame.insert(4, "allowed", [allowed_range(name)[4] for name in frame.index])
    frame = frame[
        ["value", "unit", "group", "description", "allowed", "study_min", "study_max", "practical_min", "practical_max"]
    ]
    if group is not None:
        groups = sorted(set(frame["group"]))
        if group not in groups:
            close = difflib.get_close_matches(group, groups, n=2, cutoff=0.5)
            hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
            raise DesignError(f"group {group!r} is not one of {groups}{hint}")
        frame = frame[frame["group"] == group]
    return frame


@cache
def _initial(reading: str) -> dict[str, float]:
    values = {name: float(v) for name, v in variable_table()["value"].items()}
    table = reading_table()
    rows = table[table["reading"] == reading]
    if rows.empty:
        raise DesignError(f"reading {reading!r} is not one of {sorted(set(table['reading']))}")
    for name, value in zip(rows["name"], rows["value"]):
        values[name] = float(value)
    return values


def load_design(reading: str = "literal") -> Design:
    """The thesis's initial design (Table 2.2), validated.

    Parameters
    ----------
    reading : {"literal", "updated"}
        ``"literal"``: the text as written. ``"updated"``: the microscope's offset below D
        and its effective rotary inertia fitted to the thesis's Adams results.
    """
    if reading not in READINGS:
        raise DesignError(f"reading {reading!r} is not one of {READINGS}")
    return Design(_initial(reading), reading)
