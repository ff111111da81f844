"""Loader for the CSV files of the package's data folder.

``design_variables.csv`` holds Table 2.2 of the thesis (SI units) with the study and
practical ranges of chapter 4; ``configurations.csv`` holds Table 2.1;
``thesis/<name>.csv`` hold the thesis's own results (tables, listings and
``scalar_results.csv``) that the book compares against. See ``data/README.md`` for the schema.

Where the data folder is (read at every call, first match wins):

1. ``$MICROSCOPE_SUPPORT_DATA``, if set and non-empty (another folder with the same files);
2. the data installed with the package (``microscope_support/data`` inside an installed
   wheel, read through :mod:`importlib.resources`);
3. the repository's top-level ``data/`` folder (a checkout, or an editable install).

In the repository the data stay in the top-level ``data/`` folder; ``pyproject.toml`` maps
that folder into the wheel as the package data ``microscope_support/data``.
"""

from __future__ import annotations

import difflib
import os
import re
from importlib import resources
from pathlib import Path

import pandas as pd

__all__ = [
    "DATA_ENV_VAR",
    "CHECKOUT_DATA_DIR",
    "installed_data_dir",
    "default_data_dir",
    "DEFAULT_DATA_DIR",
    "data_dir",
    "DATA_DIR",
    "available_tables",
    "read_table",
    "scalar_table",
    "scalar",
    "design_variables_table",
    "design_value",
    "tied_variables",
    "configurations_table",
    "synthetic_laser_parameters",
]

DATA_ENV_VAR = "MICROSCOPE_SUPPORT_DATA"
"""Name of the environment variable that overrides the data folder."""

CHECKOUT_DATA_DIR = Path(__file__).resolve().parents[2] / "data"
"""The repository's ``data/`` folder (``src/microscope_support/../../data``)."""

#: A file every data folder holds (used to recognise one).
_MARKER = "design_variables.csv"


def installed_data_dir() -> Path | None:
    """The data folder installed inside the package (a wheel install), or None.

    Read through :func:`importlib.resources.files`; a wheel installs the package as plain
    files, so the folder is a real directory on disk.
    """
    try:
        folder = resources.files("microscope_support").joinpath("data")
    except (ModuleNotFoundError, TypeError):  # pragma: no cover - the package is always importable here
        return None
    if not folder.is_dir() or not folder.joinpath(_MARKER).is_file():
        return None
    return Path(str(folder))


def default_data_dir() -> Path:
    """The data folder used when ``$MICROSCOPE_SUPPORT_DATA`` is not set.

    The package's installed data if present, else the checkout's ``data/`` folder.
    """
    installed = installed_data_dir()
    return installed if installed is not None else CHECKOUT_DATA_DIR


DEFAULT_DATA_DIR = default_data_dir()
"""The data folder of this installation when no override is set (see :func:`default_data_dir`)."""


def data_dir() -> Path:
    """Return the data folder in use.

    Returns
    -------
    pathlib.Path
        ``$MICROSCOPE_SUPPORT_DATA`` if that variable is set and non-empty, else
        :func:`default_data_dir` (the installed package data, or the checkout's ``data/``).

    Raises
    ------
    FileNotFoundError
        If the folder does not exist.
    """
    override = os.environ.get(DATA_ENV_VAR, "")
    folder = Path(override).expanduser().resolve() if override else default_data_dir()
    if not folder.is_dir():
        source = f"${DATA_ENV_VAR}" if override else "the default location"
        hint = (
            ""
            if override
            else "; the package was installed without its data: reinstall it from a wheel built "
            f"by `pip wheel .`, or set ${DATA_ENV_VAR} to a copy of the repository's data/ folder"
        )
        raise FileNotFoundError(f"data folder {folder} (from {source}) does not exist{hint}")
    return folder


DATA_DIR = DEFAULT_DATA_DIR
"""The default data folder; functions call :func:`data_dir` so the override is honoured."""

_TIED_PATTERN = re.compile(r"tied_to=([^;\s]+)")


def _read_csv(path: Path) -> pd.DataFrame:
    return pd.read_csv(path, comment=None, skipinitialspace=False)


def available_tables() -> list[str]:
    """Return the names accepted by :func:`read_table`.

    Returns
    -------
    list of str
        File stems of ``data/thesis/*.csv``, sorted.
    """
    return sorted(p.stem for p in (data_dir() / "thesis").glob("*.csv"))


def read_table(name: str) -> pd.DataFrame:
    """Read one thesis table ``data/thesis/<name>.csv``.

    Parameters
    ----------
    name : str
        File stem, e.g. ``"table_4_12_initial_performance"``; a trailing ``.csv`` is accepted.

    Returns
    -------
    pandas.DataFrame
        The table as stored; column names carry the units (``_hz``, ``_mm``, ``_pct``, ...).

    Raises
    ------
    ValueError
        If ``name`` is not one of :func:`available_tables`.
    """
    stem = name[:-4] if name.endswith(".csv") else name
    path = data_dir() / "thesis" / f"{stem}.csv"
    if not path.is_file():
        names = available_tables()
        close = difflib.get_close_matches(stem, names, n=3, cutoff=0.3)
        raise ValueError(
            f"name={name!r} is not a table in {path.parent}; close matches: {close}; "
            f"allowed: {names} (Table 2.2 and the Table 4.13 joint ranges are in "
            f"design_variables.csv, Table 2.1 in configurations.csv)"
        )
    return _read_csv(path)


def scalar_table() -> pd.DataFrame:
    """Read ``data/thesis/scalar_results.csv``.

    Returns
    -------
    pandas.DataFrame
        Columns ``key, value, unit, configuration, source, note``.
    """
    return read_table("scalar_results")


def scalar(key: str) -> float:
    """Return one scalar result of the thesis.

    Parameters
    ----------
    key : str
        Row key in ``scalar_results.csv``, e.g. ``"objective_s_config4_mm"``; the unit is
        in the key's suffix and in the ``unit`` column.

    Returns
    -------
    float
        The value as printed in the thesis (in the unit of the row, not necessarily SI).

    Raises
    ------
    KeyError
        If ``key`` is not present; the message lists close matches.
    """
    return _lookup(scalar_table(), "key", key, "scalar result with key", "scalar_results.csv")


def _lookup(table: pd.DataFrame, column: str, key: str, what: str, file: str) -> float:
    """The ``value`` of the one row whose ``column`` is ``key``; KeyError with close matches."""
    match = table.loc[table[column] == key, "value"]
    if match.empty:
        close = difflib.get_close_matches(key, table[column].tolist(), n=5, cutoff=0.4)
        raise KeyError(f"no {what} {key!r} in {file}; close matches: {close}")
    if len(match) > 1:
        raise KeyError(f"{what} {key!r} occurs {len(match)} times in {file}")
    return float(match.iloc[0])


def design_variables_table() -> pd.DataFrame:
    """Read ``data/design_variables.csv`` (Table 2.2 in SI units plus geometry rows).

    Returns
    -------
    pandas.DataFrame
        Columns ``name, value, unit, group, element, description, study_mode, study_min,
        study_max, practical_min, practical_max, source, note``; empty range cells are NaN.
    """
    return _read_csv(data_dir() / "design_variables.csv")


def design_value(name: str) -> float:
    """Return the initial value (SI) of one design variable.

    Parameters
    ----------
    name : str
        Variable name as in Table 2.2, e.g. ``"TOx"``, ``"1-Ixx"``, ``"Mmic"``, ``"CoM3"``.

    Returns
    -------
    float
        Value in the unit of its ``unit`` column (SI; CoM as a fraction of link length).

    Raises
    ------
    KeyError
        If ``name`` is not present; the message lists close matches.
    """
    return _lookup(design_variables_table(), "name", name, "design variable named", "design_variables.csv")


def tied_variables() -> dict[str, str]:
    """Return the Table 4.2 ties: variable -> the variable it is set equal to.

    Parsed from ``tied_to=<name>`` in the ``note`` column of ``design_variables.csv``.

    Returns
    -------
    dict of str to str
        E.g. ``{"TOz": "TOx", "zOz": "zOx", "1-Izz": "1-Ixx", ...}``.
    """
    table = design_variables_table()
    ties: dict[str, str] = {}
    for name, note in zip(table["name"], table["note"].fillna("")):
        found = _TIED_PATTERN.search(str(note))
        if found:
            ties[str(name)] = found.group(1)
    return ties


def configurations_table() -> pd.DataFrame:
    """Read ``data/configurations.csv`` (Table 2.1).

    Returns
    -------
    pandas.DataFrame
        Columns ``number, axis1_2_deg, axis3_deg, name, source``.
    """
    return _read_csv(data_dir() / "configurations.csv")


def synthetic_laser_parameters() -> dict[str, float]:
    """Return the parameters of the synthetic laser-signal generator (``data/synthetic_laser.csv``).

    Returns
    -------
    dict of str to float
        Keys ``sampling_hz, resolution_m, range_m, noise_std_m, duration_s, seed``.
        These are generator settings, not measurements.
    """
    table = _read_csv(data_dir() / "synthetic_laser.csv")
    return {str(k): float(v) for k, v in zip(table["key"], table["value"])}
