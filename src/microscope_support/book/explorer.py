"""The book's design explorer: the stand's model in the browser (book/explorer.md).

:func:`write_explorer` writes the folder the page loads, all plain scripts (a page opened
from ``file://`` cannot load ES modules or fetch JSON):

- ``model.js``: the mass matrices (the stand, and the stand with a two-direction damper at
  the Yoke), point positions and Jacobians, printed as JavaScript from the sympy
  derivation by :func:`microscope_support.damper.javascript.javascript_model_source` (cached
  like the Python code generation, keyed on the derivation);
- ``data.js``: :func:`explorer_data` (the design variables with units, groups as Table
  2.2, allowed, study and practical ranges, both readings' values, the configurations of
  Table 2.1, the load of eq. 2.1.1, the damper of Table 5.3 and the library's numeric
  validity limits; also as plain ``data.json``);
- the hand-written sources of ``explorer/src`` (the engine, the page) and the vendored
  ml-matrix (``explorer/node_modules``, installed by ``npm ci`` from the committed
  ``explorer/package-lock.json``);
- ``harness.html``: a bare page that loads only the engine (for the agreement tests and
  the benchmark); ``explorer.html``: the whole explorer on a page of its own (what the
  book's page shows, without the book around it); ``explorer-release.png``: the static
  figure that stands for the page in the PDF (:func:`write_figure`).

Usage: ``python -m microscope_support.book.explorer OUTDIR``.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
from pathlib import Path

__all__ = [
    "EXPLORER_SOURCE",
    "ML_MATRIX",
    "SCRIPTS",
    "SOBOL_CHAPTER",
    "FIGURE_NAME",
    "page_snippet",
    "write_figure",
    "influential_variables",
    "add_influence",
    "validity_limits",
    "explorer_data",
    "write_explorer",
    "main",
]

REPO_ROOT = Path(__file__).resolve().parents[3]
#: The hand-written JavaScript, CSS and its Node tests, and the npm set-up.
EXPLORER_SOURCE = REPO_ROOT / "explorer"
#: ml-matrix's browser bundle as npm installs it (``make explorer-vendor``).
ML_MATRIX = EXPLORER_SOURCE / "node_modules" / "ml-matrix" / "matrix.umd.js"
#: Scripts of the page in load order (file names inside the written folder).
SCRIPTS = ("ml-matrix.umd.js", "model.js", "data.js", "engine.js", "explorer.js")

#: Groups of design variables in the order of Table 2.2.
GROUP_ORDER = ("stiffness", "damping", "mass", "length", "force", "inertia", "angle", "centre_of_mass", "geometry")


def validity_limits() -> dict:
    """The library's numeric limits of the model's validity, JSON-serialisable
    (:func:`microscope_support.validity.limits`: the explorer repeats the library's check)."""
    from microscope_support import validity

    return json.loads(json.dumps(validity.limits(), default=float))


def _number(value):
    value = float(value)
    return None if math.isnan(value) or math.isinf(value) else value


def explorer_data() -> dict:
    """Everything the explorer needs besides the model's matrices, as JSON-ready data."""
    from microscope_support import design as design_module
    from microscope_support.damper.parameters import DIRECTIONS
    from microscope_support.dynamics import settling
    from microscope_support.model import naming
    from microscope_support.model.loads import thesis_load
    from microscope_support.model.matrices import configuration_angles, configuration_numbers

    table = design_module.variable_table()
    readings = {r: dict(design_module.load_design(r)) for r in design_module.READINGS}
    variables = []
    for name in design_module.variable_names():
        low, high, low_open, high_open, text = design_module.allowed_range(name)
        row = table.loc[name] if name in table.index else None
        entry = {
            "name": name,
            "unit": str(row["unit"]) if row is not None else ("m" if name == "mic_offset" else "1"),
            "group": str(row["group"]) if row is not None else "model_reading",
            "element": "" if row is None or not isinstance(row["element"], str) else row["element"],
            "description": str(row["description"])
            if row is not None
            else {
                "mic_offset": "distance of the microscope's centre of mass below point D (model reading)",
                "mic_inertia_ratio_x": "ratio of the microscope's inertia about its x axis to Imic (model reading)",
                "mic_inertia_ratio_z": "ratio of the microscope's inertia about its z axis to Imic (model reading)",
            }[name],
            "allowed": {
                "low": _number(low),
                "high": _number(high),
                "low_open": bool(low_open),
                "high_open": bool(high_open),
                "text": text,
            },
            "study_min": _number(row["study_min"]) if row is not None else None,
            "study_max": _number(row["study_max"]) if row is not None else None,
            "practical_min": _number(row["practical_min"]) if row is not None else None,
            "practical_max": _number(row["practical_max"]) if row is not None else None,
            "values": {r: readings[r][name] for r in readings},
        }
        variables.append(entry)
    load = thesis_load()
    return {
        "version": 1,
        "parameter_names": list(naming.PARAMETER_NAMES),
        "stiffness_names": list(naming.STIFFNESS_NAMES),
        "damping_names": list(naming.DAMPING_NAMES),
        "coordinates": list(naming.COORDINATES),
        "points": list(naming.POINTS),
        "groups": list(GROUP_ORDER) + ["model_reading"],
        "variables": variables,
        "readings": readings,
        "configurations": {str(c): configuration_angles(c) for c in configuration_numbers()},
        "load": {
            "terms": [list(term) for term in load.terms],
            "t_end_s": 20.0,
            "t_step_s": 0.02,
            "measure_step_s": 0.002,
            "band": settling.BAND,
        },
        "damper": {
            "directions": "horizontal",
            "directions_in_yoke_frame": DIRECTIONS["horizontal"].tolist(),
            "table_5_3": {"m2_kg": 3.22, "f2_hz": 2.80, "zeta2": 0.29},
        },
        "limits": validity_limits(),
        # set by add_influence from the executed chapter 4 (the book's Sobol rankings)
        "influential": None,
    }


#: The explorer's element and scripts, as the book's page includes them (``prefix``: the
#: folder of the scripts relative to the page).
PAGE_SNIPPET = """<link rel="stylesheet" href="{prefix}explorer.css">
<div id="microscope-explorer"><noscript>The design explorer needs JavaScript.</noscript></div>
{scripts}
"""


def page_snippet(prefix: str = "") -> str:
    """HTML of the explorer for a page whose scripts are at ``prefix``.

    Parameters
    ----------
    prefix : str
        Relative address of the explorer's scripts (e.g. ``../_static/explorer/``).
    """
    scripts = "\n".join(f'<script src="{prefix}{name}"></script>' for name in SCRIPTS)
    return PAGE_SNIPPET.format(prefix=prefix, scripts=scripts)


_STANDALONE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Explore a design</title></head>
<body><h1>Explore a design</h1>
{snippet}
</body></html>
"""

_HARNESS = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Design explorer: engine harness</title></head>
<body><p>The explorer's engine alone (for tests and the benchmark): window.microscopeExplorer.</p>
{scripts}
</body></html>
"""


#: The PDF's static figure of the page (book/explorer.md, ``{only} latex``).
FIGURE_NAME = "explorer-release.png"


def write_figure(path: Path) -> Path:
    """The static figure the PDF shows in place of the page: the release response of the
    microscope in configuration 4, thesis design and with the damper of Table 5.3, as the
    page draws it by default (computed by the library).

    Parameters
    ----------
    path : Path
        The image file to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from microscope_support.damper.stand_damper import evaluate_with_damper
    from microscope_support.dynamics.evaluation import evaluate

    figure, axes = plt.subplots(figsize=(6.4, 2.6), dpi=150)
    for result, label, style in (
        (evaluate(None, 4), "thesis design", "-"),
        (evaluate_with_damper(None, 4), "with the damper of Table 5.3", "--"),
    ):
        response = result.response()
        axes.plot(response.time_s, result.force_direction @ response.displacement * 1e3, style, lw=1, label=label)
    axes.set_xlabel("time [s]")
    axes.set_ylabel("displacement [mm]")  # along the held force; short, so that it fits the panel
    axes.set_title("Microscope in configuration 4, released at 5 s", fontsize=9)
    axes.legend(loc="upper right", fontsize=8)
    axes.grid(alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, bbox_inches="tight")
    plt.close(figure)
    return Path(path)


def _write_data_js(target: Path, data: dict, source: str) -> None:
    """``target/data.js``: ``data`` as the script variable the page reads, made from ``source``."""
    (target / "data.js").write_text(
        f"// Generated by microscope_support.book.explorer from {source}; do not edit.\n"
        f"var MICROSCOPE_EXPLORER_DATA = {json.dumps(data, separators=(',', ':'))};\n",
        encoding="utf-8",
    )


def write_explorer(target: Path) -> Path:
    """Write the explorer's scripts into ``target`` (created); returns ``target``.

    Parameters
    ----------
    target : Path
        The folder (e.g. the staged book's ``_static/explorer``).

    Raises
    ------
    FileNotFoundError
        If ml-matrix has not been installed (``make explorer-vendor``: ``npm ci`` in explorer/).
    """
    from microscope_support.damper import javascript

    target = Path(target)
    if not ML_MATRIX.is_file():
        raise FileNotFoundError(f"{ML_MATRIX} is missing: run `make explorer-vendor` (npm ci in explorer/)")
    target.mkdir(parents=True, exist_ok=True)
    shutil.copy2(javascript.javascript_model_source(), target / "model.js")
    data = explorer_data()
    # the same data as plain JSON, for tools (the page reads data.js: file:// cannot fetch)
    (target / "data.json").write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    _write_data_js(target, data, "data/")
    shutil.copy2(ML_MATRIX, target / "ml-matrix.umd.js")
    shutil.copy2(ML_MATRIX.parent / "LICENSE", target / "ml-matrix.LICENSE")
    for name in ("engine.js", "explorer.js", "explorer.css"):
        source = EXPLORER_SOURCE / "src" / name
        if source.is_file():
            shutil.copy2(source, target / name)
    scripts = "\n".join(f'<script src="{name}"></script>' for name in SCRIPTS if name != "explorer.js")
    boot = (
        "<script>window.microscopeExplorer = createMicroscopeExplorer(mlMatrix, "
        "MICROSCOPE_GENERATED_MODEL, MICROSCOPE_EXPLORER_DATA);</script>"
    )
    (target / "harness.html").write_text(_HARNESS.format(scripts=scripts + "\n" + boot), encoding="utf-8")
    (target / "explorer.html").write_text(_STANDALONE.format(snippet=page_snippet()), encoding="utf-8")
    write_figure(target / FIGURE_NAME)
    return target


#: The chapter whose glued Sobol rankings order the explorer's inputs.
SOBOL_CHAPTER = "ch4_design_studies"


def influential_variables(executed_notebook: Path) -> dict | None:
    """The most influential design variables by the book's Sobol indices (chapter 4, total
    indices of the mean settling time and of S), as the executed chapter glued them
    (``sobol_top_ts``, ``sobol_top_s``: the first three of each ranking); None where the
    chapter did not run the analysis.

    Parameters
    ----------
    executed_notebook : Path
        Chapter 4 as executed by the build.
    """
    from microscope_support.book.results import read_glued_values
    from microscope_support.design import variable_names

    try:
        glued = read_glued_values(executed_notebook)
    except (FileNotFoundError, ValueError):
        return None
    known = set(variable_names())
    out = {}
    for key, glue in (("settling_time", "sobol_top_ts"), ("objective_s", "sobol_top_s")):
        names = [n.strip() for n in str(glued.get(glue, "")).split(",")]
        names = [n for n in names if n in known]
        if names:
            out[key] = names
    return out or None


def add_influence(target: Path, executed_notebook: Path) -> bool:
    """Put :func:`influential_variables` of the executed chapter into ``target/data.js``
    (the explorer shows them first); returns whether there were any.

    Parameters
    ----------
    target : Path
        The folder :func:`write_explorer` wrote.
    executed_notebook : Path
        Chapter 4 as executed by the build.
    """
    influential = influential_variables(executed_notebook)
    if influential is None:
        return False
    data = explorer_data()
    data["influential"] = influential
    _write_data_js(Path(target), data, "data/ and the executed chapter 4")
    return True


def main(argv=None) -> int:
    """``python -m microscope_support.book.explorer TARGET``: :func:`write_explorer`.

    Parameters
    ----------
    argv : list of str, optional
        The command line (default ``sys.argv[1:]``).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("target", type=Path, help="folder to write the explorer's scripts into")
    args = parser.parse_args(argv)
    print(write_explorer(args.target))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
