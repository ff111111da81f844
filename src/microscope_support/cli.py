"""The command line: ``microscope-support`` (also ``python -m microscope_support``).

Commands::

    microscope-support evaluate [--configuration 1-6] [--set NAME=VALUE ...] [--reading literal|updated]
                                [--csv FILE | --json]
    microscope-support variables [--group stiffness] [--csv FILE | --json]
    microscope-support check-params FILE.yaml
    microscope-support chapter ch4 [--preset smoke] [--set levels=3 ...] [--design TAy=1.1e5 ...]
                               [--params FILE.yaml] -o out.ipynb
    microscope-support chapter --list-params ch4
    microscope-support results out.ipynb [--csv FILE | --json]
    microscope-support doe OUT.parquet --designs N [--configurations 1-6] [--seed S] [--method sobol|random]
                           [--scheduler ADDRESS | --n-jobs K] [--resume] [--objective] [--chunk-size C]

``evaluate`` prints, per configuration of thesis Table 2.1, the first (underdamped) mode's
frequency f1 and damping ratio zeta1, the static deflection of the microscope along the
force, the 2 % settling time of eq. 1.4.1 and the objective S of eq. 2.1.2: the numbers of
:meth:`microscope_support.Result.summary`. ``--csv -`` writes CSV to standard output. The
CSV starts with ``#`` comment lines recording what it was computed with (read it with
``pandas.read_csv(path, comment="#")``)::

    # microscope-support 0.1.0 evaluate
    # reading: "literal"
    # design_changes: {"TAy": 110000.0}
    # configurations: [1, 4]
    configuration,first_frequency_hz,...

(each value after the colon is JSON; ``design_changes`` are the ``--set`` overrides in SI
units, ``{}`` for the thesis design). ``--json`` gives the same record (``reading``, ``design_changes``,
``configurations``, ``units``) beside the results.

``chapter`` runs one chapter notebook of the book through papermill after the book build's
validation of its parameters (``--preset`` for a named set of them, see
:mod:`microscope_support.book.presets`; ``--set`` for the chapter's parameters, ``--design``
for design variables; values are read as YAML: ``levels=3``, ``configurations=[1,4]``; a
name given twice is an error); ``chapter --list-params CHAPTER`` lists the chapter's
parameters (type, default, allowed values, the smoke preset's value) and its measured run
time; ``results`` reads back the numbers an executed chapter glued (``--json``: each with
its unit, null where the value is dimensionless or a text).

Every path ends in a message and an exit code, never a traceback. Exit codes: 0 success;
1 a failure while running (a chapter failed, a file could not be written, an optional
extra is not installed: the message names the extra to install); 2 bad input (an unknown
command, option, variable, parameter, preset or value, a name given twice, a missing input
file or output folder: the message names it and its allowed values). No folder is created
for an output: its folder must exist. An error no check foresaw (a bug) is one line and
exit 1; ``MICROSCOPE_SUPPORT_TRACEBACK=1`` shows its traceback. ``doe`` exits with 130 after Ctrl-C, saying how many designs
are saved and the command that resumes the run.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import json
import math
import sys
from pathlib import Path
from typing import Any
from collections.abc import Sequence

__all__ = [
    "InputError",
    "Failure",
    "parse_configurations",
    "parse_assignments",
    "command_evaluate",
    "command_variables",
    "command_check_params",
    "command_chapter",
    "command_results",
    "build_parser",
    "main",
]

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2


class InputError(Exception):
    """Bad input on the command line (exit code 2)."""


class Failure(Exception):
    """Something failed while running (exit code 1)."""


# --------------------------------------------------------------------------- helpers


def parse_configurations(text: str) -> list[int]:
    """``"4"``, ``"1-6"``, ``"1,4"``, ``"1-3,6"`` or ``"all"`` -> configuration numbers.

    Parameters
    ----------
    text : str
        The command line's configurations.
    """
    from microscope_support import configuration_numbers

    allowed = list(configuration_numbers())
    if text.strip().lower() == "all":
        return allowed
    numbers: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part[1:]:
                low, high = (int(x) for x in part.split("-", 1))
                chosen = list(range(low, high + 1))
                if not chosen:
                    raise ValueError
            else:
                chosen = [int(part)]
        except ValueError:
            raise InputError(
                f"--configuration {text!r}: {part!r} is not a configuration number or range; "
                f"allowed: {allowed[0]}-{allowed[-1]} (Table 2.1), e.g. 4, 1-6, 1,4 or all"
            ) from None
        for number in chosen:
            if number not in allowed:
                raise InputError(
                    f"--configuration {text!r}: configuration {number} is not one of "
                    f"{', '.join(map(str, allowed))} (Table 2.1)"
                )
            if number not in numbers:
                numbers.append(number)
    return numbers


def parse_assignments(items: Sequence[str] | None, option: str, yaml_values: bool) -> dict[str, Any]:
    """``["NAME=VALUE", ...]`` -> {name: value}; values stay text, or are read as YAML.

    A name given twice is refused (no "last one wins"), as is a YAML value that gives a
    mapping key twice.

    Parameters
    ----------
    items : sequence of str or None
        The ``NAME=VALUE`` items.
    option : str
        The option they came with (for messages).
    yaml_values : bool
        Read the values as YAML (else keep them as text).
    """
    values: dict[str, Any] = {}
    given: dict[str, str] = {}
    for item in items or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(
                f"{option} {item!r}: write NAME=VALUE, e.g. {option} " + ("levels=3" if yaml_values else "TAy=1.1e5")
            )
        if name in given:
            raise InputError(f"{option} {name}: given twice ({given[name]!r} and {item!r}); give each name once")
        given[name] = item
        if yaml_values:
            yaml = optional_import("yaml", "book")
            parameters = optional_import("microscope_support.book.parameters", "book")
            try:
                values[name] = yaml.load(text, Loader=parameters._ParamsLoader)
            except parameters.DuplicateKeyError as error:
                raise InputError(f"{option} {item!r}: {error.problem}") from None
            except yaml.YAMLError as error:
                raise InputError(f"{option} {item!r}: the value is not valid YAML: {error}") from None
        else:
            values[name] = text.strip()
    return values


def output_path(text: str, option: str) -> Path:
    """The output file ``text`` of ``option``, refused (exit 2) if its folder does not exist:
    nothing is created for an output but the file itself."""
    path = Path(text).expanduser()
    folder = path.resolve().parent
    if not folder.exists():
        raise InputError(
            f"{option} {text}: the folder {folder} does not exist; create it first "
            "(no folders are created for an output)"
        )
    if not folder.is_dir():
        raise InputError(f"{option} {text}: {folder} is not a folder")
    if path.is_dir():
        raise InputError(f"{option} {text}: is a folder; give a file name")
    return path


def input_file(path: Path | str, option: str) -> Path:
    """An input file that must exist (exit 2 naming ``option`` otherwise)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(
            f"{option} {path}: " + ("is a folder, not a file" if path.is_dir() else "the file does not exist")
        )
    return path


def _write_table(
    frame, csv: str | None, as_json: bool, formats: dict[str, str] | None = None, index: bool = True, header: str = ""
) -> None:
    if as_json:
        print(json.dumps(_records(frame.reset_index() if index else frame), indent=2))
        return
    if csv is not None:
        text = frame.to_csv(index=index)
        if csv == "-":
            sys.stdout.write(header + text)
        else:
            try:
                output_path(csv, "--csv").write_text(header + text, encoding="utf-8")
            except OSError as error:
                raise Failure(f"cannot write {csv}: {error}") from None
            print(f"wrote {csv} ({len(frame)} rows)")
        return
    import pandas as pd

    shown = frame.copy()
    for column, spec in (formats or {}).items():
        if column in shown:
            shown[column] = [
                format(value, spec) if isinstance(value, (int, float)) and math.isfinite(value) else str(value)
                for value in shown[column]
            ]
    with pd.option_context(
        "display.width", 200, "display.max_columns", 50, "display.max_rows", 500, "display.max_colwidth", 80
    ):
        print(shown.to_string(index=index))


def _records(frame) -> list[dict]:
    """Rows of ``frame`` as JSON-ready dicts, numbers at full precision (NaN as null)."""
    import numpy as np

    def plain(value):
        if isinstance(value, np.generic):
            value = value.item()
        if isinstance(value, float) and not math.isfinite(value):
            return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return value

    return [{str(key): plain(value) for key, value in row.items()} for row in frame.to_dict("records")]


#: Third-party module -> the extra of microscope_support that installs it (pyproject.toml).
EXTRA_OF_MODULE = {
    "yaml": "book",
    "nbformat": "book",
    "papermill": "book",
    "myst_nb": "book",
    "jupyter_book": "book",
    "ipykernel": "book",
    "IPython": "book",
    "sphinx": "book",
    "docutils": "book",
    "psutil": "book",
    "matplotlib": "plot",
    "SALib": "studies",
    "joblib": "studies",
    "tqdm": "studies",
    "exudyn": "crosscheck",
    "dask": "cluster",
    "distributed": "cluster",
    "pyarrow": "cluster",
}

#: What each extra needs before the CLI imports a part of the package that uses it.
EXTRA_REQUIRES = {"book": ("yaml", "nbformat", "papermill", "ipykernel")}


def missing_extra(error: ImportError, extra: str | None = None) -> Failure | None:
    """The :class:`Failure` (exit 1) naming the extra to install for a missing module, or
    None if ``error`` is not about a third-party module of an extra (a bug: let it show)."""
    missing = (error.name or "").split(".")[0]
    if not missing or missing == "microscope_support":
        return None
    extra = EXTRA_OF_MODULE.get(missing, extra)
    if extra is None:
        return None
    return Failure(
        f"this needs the optional part microscope_support[{extra}] ({missing} is not installed): "
        f"install it with  pip install 'microscope_support[{extra}]'"
    )


def optional_import(module: str, extra: str):
    """Import ``module`` (a part of the package or a library of the optional ``extra``), or
    fail (exit 1) naming the extra to install: the one helper the CLI imports optional parts
    through.

    Parameters
    ----------
    module : str
        E.g. ``"microscope_support.book.results"`` or ``"yaml"``.
    extra : str
        The extra of pyproject.toml that installs what it needs (``"book"``).
    """
    try:
        for required in EXTRA_REQUIRES.get(extra, ()):  # the lazy imports inside the book layer too
            importlib.import_module(required)
        return importlib.import_module(module)
    except ImportError as error:
        failure = missing_extra(error, extra)
        if failure is None:
            raise
        raise failure from None


def _book_import(what: str):
    """Import a module of the book layer (the ``book`` extra); see :func:`optional_import`."""
    return optional_import(what, "book")


# --------------------------------------------------------------------------- commands


#: Unit of a column of ``evaluate`` by the suffix of its name (the package's naming rule);
#: a column without one of these suffixes is dimensionless (null).
_UNIT_SUFFIXES = {"_hz": "Hz", "_mm": "mm", "_s": "s", "_n": "N", "_kg": "kg", "_m": "m", "_rad": "rad", "_pct": "%"}


def column_units(columns) -> dict[str, str | None]:
    """Column name -> unit (None: dimensionless), from the suffix of each name."""
    return {
        str(column): next((unit for suffix, unit in _UNIT_SUFFIXES.items() if str(column).endswith(suffix)), None)
        for column in columns
    }


def evaluation_record(reading: str, overrides: dict[str, float], configurations: list[int]) -> dict[str, Any]:
    """What an ``evaluate`` output was computed with: the program and version, the model
    reading, the design overrides (SI units; empty for the thesis design) and the
    configurations. The CSV's leading ``#`` lines and the JSON's top-level keys."""
    from microscope_support import __version__

    return {
        "program": f"microscope-support {__version__} evaluate",
        "reading": reading,
        "design_changes": {name: float(value) for name, value in overrides.items()},
        "configurations": list(configurations),
    }


def command_evaluate(args: argparse.Namespace) -> int:
    """``microscope-support evaluate``: returns the exit code.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    import pandas as pd

    from microscope_support import DesignError, evaluate, load_design

    configurations = parse_configurations(args.configuration)
    changes = parse_assignments(args.set, "--set", yaml_values=False)
    try:
        base = load_design(args.reading)
        design = base.with_values(changes) if changes else base
    except DesignError as error:
        raise InputError(str(error)) from None
    for message in design.practical_range_problems(list(changes)):
        print(f"warning: {message}", file=sys.stderr)
    rows, caveats = [], []
    for configuration in configurations:
        try:
            result = evaluate(design, configuration)
            rows.append(result.to_frame())
        except DesignError as error:  # the library's validity check among them
            raise InputError(f"configuration {configuration}: {error}") from None
        caveats += list(result.warnings)
    for message in caveats:
        print(f"warning: {message}", file=sys.stderr)
    frame = pd.concat(rows)
    record = evaluation_record(args.reading, {name: design[name] for name in changes}, configurations)
    record["warnings"] = caveats
    if args.json:
        results = _records(frame.reset_index())
        summary = {**record, "units": column_units(results[0] if results else []), "results": results}
        print(json.dumps(summary, indent=2))
        return EXIT_OK
    if args.csv is not None:
        header = "".join(f"# {key}: {json.dumps(value)}\n" for key, value in record.items() if key != "program")
        _write_table(frame, args.csv, False, header=f"# {record['program']}\n" + header)
        return EXIT_OK
    shown = frame.rename(
        columns={
            "first_frequency_hz": "f1 [Hz]",
            "damping_ratio": "zeta1 [%]",
            "static_deflection_mm": "static deflection [mm]",
            "settling_time_s": "settling time [s]",
            "objective_s_mm": "S [mm]",
        }
    )
    shown["zeta1 [%]"] = shown["zeta1 [%]"] * 100
    changed = ", ".join(f"{name} = {design[name]:.6g}" for name in changes) or "none (the thesis design)"
    print(f"Design: {args.reading} reading; changed: {changed}")
    _write_table(
        shown,
        None,
        False,
        {
            "f1 [Hz]": ".3f",
            "zeta1 [%]": ".3f",
            "static deflection [mm]": ".4f",
            "settling time [s]": ".3f",
            "S [mm]": ".3f",
        },
    )
    return EXIT_OK


def command_variables(args: argparse.Namespace) -> int:
    """``microscope-support variables``: returns the exit code.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from microscope_support import DesignError, variables

    try:
        frame = variables(args.group)
    except DesignError as error:
        raise InputError(str(error)) from None
    if args.json or args.csv is not None:
        _write_table(frame, args.csv, args.json)
        return EXIT_OK
    ranges = {
        column: column.replace("_", " ") for column in ("study_min", "study_max", "practical_min", "practical_max")
    }
    shown = frame[["value", "unit", "allowed", *ranges, "description"]].rename(columns=ranges)
    for column in ("value", *ranges.values()):
        shown[column] = ["" if value != value else f"{value:.6g}" for value in shown[column]]
    _write_table(shown, None, False)
    return EXIT_OK


def _chapter_sources():
    """(stems in book order, {stem: notebook path}, source root or None) of the chapters."""
    build = _book_import("microscope_support.book.build")
    parameters = _book_import("microscope_support.book.parameters")
    if (build.REPO_ROOT / "_toc.yml").is_file() and (build.REPO_ROOT / "notebooks").is_dir():
        stems = build.toc_notebooks(build.REPO_ROOT)
        return stems, {stem: build.REPO_ROOT / "notebooks" / f"{stem}.ipynb" for stem in stems}
    from importlib import resources

    folder = Path(str(resources.files("microscope_support").joinpath("notebooks")))
    stems = sorted(path.stem for path in folder.glob("ch*.ipynb"))
    if not stems:
        raise Failure("no chapter notebooks found: run from a checkout of the repository")
    del parameters
    return stems, {stem: folder / f"{stem}.ipynb" for stem in stems}


def _declarations(paths: dict[str, Path]):
    parameters = _book_import("microscope_support.book.parameters")
    return {stem: parameters.read_notebook_parameters(path) for stem, path in paths.items()}


def command_check_params(args: argparse.Namespace) -> int:
    """``microscope-support check-params``: returns the exit code.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    parameters = _book_import("microscope_support.book.parameters")
    stems, paths = _chapter_sources()
    input_file(args.file, "check-params")
    try:
        document = parameters.load_params_file(args.file)
        resolved = parameters.resolve_build_parameters(document, _declarations(paths), params_file=args.file)
    except parameters.BuildParameterError as error:
        print(
            f"{args.file}: {len(error.messages)} problem(s); a book build would stop before any chapter runs:",
            file=sys.stderr,
        )
        for message in error.messages:
            print(f"  - {message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    for message in resolved.design_warnings:
        print(f"warning: {message}", file=sys.stderr)
    print(f"{args.file}: valid for the {len(stems)} chapters ({', '.join(stems)}).")
    if resolved.design_overrides:
        print("  design: " + ", ".join(f"{name} = {value:.6g}" for name, value in resolved.design_overrides.items()))
    for stem in stems:
        overrides = {
            name: value for name, value in resolved.overrides(stem).items() if name != parameters.DESIGN_PARAMETER
        }
        if overrides:
            print(f"  {stem}: " + ", ".join(f"{name} = {value!r}" for name, value in overrides.items()))
    return EXIT_OK


def _resolve_stem(name: str, stems: list[str]) -> str:
    if name in stems:
        return name
    matches = [stem for stem in stems if stem.split("_")[0] == name or stem.startswith(name + "_")]
    if len(matches) == 1:
        return matches[0]
    close = difflib.get_close_matches(name, stems, n=2, cutoff=0.5)
    hint = f"; did you mean {' or '.join(close)}?" if close else ""
    raise InputError(
        f"chapter {name!r} is not one of {', '.join(stems)} (or their short names "
        f"{', '.join(stem.split('_')[0] for stem in stems)}){hint}"
    )


def _format_seconds(seconds: float | None) -> str:
    if seconds is None:
        return "not measured"
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min ({seconds:.0f} s)"


def list_chapter_parameters(stem: str, model: Any) -> str:
    """The text of ``chapter --list-params``: each parameter of chapter ``stem`` with its type,
    default, allowed values and the smoke preset's value; then the measured run times."""
    presets = _book_import("microscope_support.book.presets")
    parameters = _book_import("microscope_support.book.parameters")
    smoke = presets.preset_parameters("smoke", stem)
    lines = [
        f"Parameters of {stem} (--set NAME=VALUE, values read as YAML; --preset {' | '.join(presets.preset_names())}):"
    ]
    for name, parameter in parameters.declared(model).items():
        limits = parameter.limits
        if name == parameters.DESIGN_PARAMETER:
            limits = "design variables (microscope-support variables), given with --design NAME=VALUE"
        smoke_text = f"; smoke: {smoke[name]!r}" if name in smoke else ""
        lines.append(f"  {name}: {parameter.type_name} = {parameter.default!r}{smoke_text}")
        lines.append(f"      allowed: {limits or 'any ' + parameter.type_name}")
        if parameter.description:
            lines.append(f"      {parameter.description}")
    times = presets.chapter_times().get(stem)
    if times is None:
        lines.append("Run time: not measured (benchmarks/benchmark_chapter_times.py).")
    else:
        lines.append(
            f"Run time: {_format_seconds(times['default_s'])} at the defaults, "
            f"{_format_seconds(times['smoke_s'])} with --preset smoke "
            f"(measured {times['measured']}, by benchmarks/benchmark_chapter_times.py)."
        )
    return "\n".join(lines)


def command_chapter(args: argparse.Namespace) -> int:
    """``microscope-support chapter``: returns the exit code.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    parameters = _book_import("microscope_support.book.parameters")
    build = _book_import("microscope_support.book.build")
    stems, paths = _chapter_sources()
    stem = _resolve_stem(args.chapter, stems)
    if args.list_params:
        print(list_chapter_parameters(stem, _declarations({stem: paths[stem]})[stem]))
        return EXIT_OK
    if not args.output:
        raise InputError(
            "the executed notebook to write is missing: give --output FILE.ipynb "
            "(or --list-params to list the chapter's parameters)"
        )
    output = output_path(args.output, "--output").resolve()
    if args.cwd and not Path(args.cwd).is_dir():
        raise InputError(f"--cwd {args.cwd}: the folder does not exist")
    chapter_values = parse_assignments(args.set, "--set", yaml_values=True)
    design_values = parse_assignments(args.design, "--design", yaml_values=False)
    try:
        document: dict[str, Any] = (
            parameters.load_params_file(input_file(args.params, "--params")) if args.params else {}
        )
        if args.preset:
            document.setdefault("notebooks", {}).setdefault(stem, {})[parameters.PRESET_KEY] = args.preset
        if chapter_values:
            document.setdefault("notebooks", {}).setdefault(stem, {}).update(chapter_values)
        if design_values:
            document.setdefault("design", {}).update(design_values)
        resolved = parameters.resolve_build_parameters(
            document, {stem: _declarations({stem: paths[stem]})[stem]}, params_file=args.params
        )
    except parameters.BuildParameterError as error:
        print(f"Bad parameters for {stem}; the chapter was not run:", file=sys.stderr)
        for message in error.messages:
            print(f"  - {message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (AttributeError, TypeError) as error:  # e.g. notebooks: a list, in the PARAMS file
        raise InputError(
            f"--params {args.params}: its sections must be mappings (see book/rerun.md): {error}"
        ) from None
    for message in resolved.design_warnings:
        print(f"warning: {message}", file=sys.stderr)
    log = output.with_suffix(".kernel-stderr.log")
    print(f"Running {paths[stem]} with papermill into {output}", flush=True)
    seconds, error = build._execute_notebook(
        str(paths[stem]),
        str(output),
        resolved.overrides(stem),
        str(Path(args.cwd).resolve() if args.cwd else output.parent),
        str(log),
    )
    if error is not None:
        print(
            f"Chapter {stem} failed after {seconds:.1f} s: {error}\n  (executed copy with the traceback: {output})",
            file=sys.stderr,
        )
        return EXIT_FAILURE
    log.unlink(missing_ok=True)
    print(f"Chapter {stem} ran in {seconds:.1f} s. Its numbers: microscope-support results {output}")
    return EXIT_OK


def command_results(args: argparse.Namespace) -> int:
    """``microscope-support results``: returns the exit code.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    results = _book_import("microscope_support.book.results")
    try:
        frame = results.glued_table(args.notebook)
    except FileNotFoundError as error:
        raise InputError(str(error)) from None
    except ValueError as error:
        raise InputError(str(error)) from None
    if frame.empty:
        print(f"{args.notebook}: no glued values (was the notebook executed?)", file=sys.stderr)
        return EXIT_FAILURE
    if args.json:
        print(json.dumps(results_record(frame), indent=2, default=str))
        return EXIT_OK
    _write_table(frame, args.csv, False, index=False)
    return EXIT_OK


def results_record(frame) -> dict[str, dict[str, Any]]:
    """``results --json``: name -> {"value", "unit", "what"}; the unit is the chapter's glue
    declaration's, null where the value is dimensionless, a text, a figure or a table."""
    record = {}
    for row in frame.to_dict("records"):
        value = row["value"]
        if isinstance(value, float) and not math.isfinite(value):
            value = None if math.isnan(value) else ("inf" if value > 0 else "-inf")
        record[row["name"]] = {"value": value, "unit": row["unit"] or None, "what": row["what"]}
    return record


# --------------------------------------------------------------------------- doe (issue 19)

#: Fields of a DoE's stored plan that an option of ``doe`` sets.
_DOE_OPTIONS = {
    "n_designs": "--designs",
    "configurations": "--configurations",
    "seed": "--seed",
    "method": "--method",
    "chunk_size": "--chunk-size",
    "objective": "--objective",
}

#: Exit code after Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130


def _integer_option(option: str, minimum: int, allow_all: bool = False):
    """An argparse ``type`` for an integer option >= ``minimum`` (or -1 with ``allow_all``)."""
    allowed = f"an integer >= {minimum}" + (" or -1 (all cores)" if allow_all else "")

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer; allowed: {allowed}") from None
        if value < minimum and not (allow_all and value == -1):
            raise argparse.ArgumentTypeError(f"{value} is out of range; allowed: {allowed}")
        return value

    parse.__name__ = option
    return parse


def _doe_command_line(args: argparse.Namespace, configurations: list[int]) -> str:
    """The command that runs (or resumes) the same DoE."""
    parts = [
        "microscope-support doe",
        str(args.out),
        f"--designs {args.designs}",
        f"--configurations {','.join(map(str, configurations))}",
        f"--seed {args.seed}",
        f"--method {args.method}",
        f"--chunk-size {args.chunk_size}",
    ]
    if args.objective:
        parts.append("--objective")
    if args.scheduler:
        parts.append(f"--scheduler {args.scheduler}")
    elif args.n_jobs != 1:
        parts.append(f"--n-jobs {args.n_jobs}")
    return " ".join(parts + ["--resume"])


def command_doe(args: argparse.Namespace) -> int:
    """Run (or resume) a design of experiments into a Parquet file, with a progress bar."""
    try:
        from microscope_support import parallel
        from microscope_support.studies import doe
    except ImportError as error:
        raise Failure(
            f"the doe command needs the studies' packages ({error.name} is missing): "
            "pip install 'microscope_support[cluster,studies]'"
        ) from None
    try:
        configurations = parse_configurations(args.configurations)
    except InputError as error:
        raise InputError(str(error).replace("--configuration ", "--configurations ", 1)) from None
    client = None
    try:
        if args.scheduler:
            try:
                distributed = parallel.require("dask.distributed", "cluster", "--scheduler")
            except parallel.MissingExtraError as error:
                raise Failure(str(error)) from None
            try:
                client = distributed.Client(args.scheduler, timeout=args.timeout)
            except (ValueError, TypeError) as error:
                raise InputError(
                    f"--scheduler {args.scheduler!r}: {error}; give the scheduler's address, e.g. tcp://HOST:8786"
                ) from None
            except (OSError, TimeoutError) as error:
                raise Failure(
                    f"cannot reach the Dask scheduler at {args.scheduler} "
                    f"(--scheduler, waited {args.timeout} s): {error}"
                ) from None
        result = doe.run_doe(
            args.out,
            args.designs,
            configurations=configurations,
            method=args.method,
            seed=args.seed,
            objective=bool(args.objective),
            chunk_size=args.chunk_size,
            n_jobs=args.n_jobs,
            client=client,
            resume=args.resume,
            progress=not args.no_progress,
        )
    except doe.DoEResumeError as error:
        problems = []
        for field, stored, asked in error.differences:
            option = _DOE_OPTIONS.get(field)
            if option:
                problems.append(f"{option} {asked!r} differs from the file's {stored!r}")
            else:
                problems.append(
                    f"its {field} differs from this run's"
                    if field == "design"
                    else f"its {field} ({stored!r}) differs from this run's ({asked!r})"
                )
        raise InputError(
            f"--resume: {args.out} holds another DoE: {'; '.join(problems)}. Give the same options "
            "to continue it, run without --resume to start it again, or write to another file"
        ) from None
    except doe.DoEInterrupted as error:
        print(
            f"\nmicroscope-support doe: interrupted (Ctrl-C): {error.designs_saved} of {error.n_designs} designs "
            f"are saved (in {error.parts}); {args.out} is written when all are done. Resume with:\n  "
            f"{_doe_command_line(args, configurations)}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except KeyboardInterrupt:
        print("\nmicroscope-support doe: interrupted (Ctrl-C) before any design was computed", file=sys.stderr)
        return EXIT_INTERRUPTED
    except parallel.WorkersLostError as error:
        raise Failure(f"{error}\n  Resume with: {_doe_command_line(args, configurations)}") from None
    except parallel.MissingExtraError as error:
        raise Failure(str(error)) from None
    except OSError as error:
        raise Failure(f"cannot write {args.out}: {error}") from None
    finally:
        if client is not None:
            client.close()
    kept = result.designs_resumed
    print(
        f"wrote {result.path}: {result.n_designs} designs x {len(result.configurations)} configuration(s) "
        f"({result.n_designs - kept} computed now"
        + (f", {kept} kept from the interrupted run" if kept else "")
        + f", {result.executor}) in {result.seconds:.1f} s"
    )
    return EXIT_OK


def _add_command(commands, name: str, run, help: str, description: str) -> argparse.ArgumentParser:
    """Add the command ``name`` (run by ``run``) to the ``commands`` of the parser."""
    sub = commands.add_parser(name, help=help, description=description)
    sub.set_defaults(run=run)
    return sub


def _add_assignments(sub: argparse.ArgumentParser, *flags: str, help: str) -> None:
    """A repeatable ``NAME=VALUE`` option (read by :func:`parse_assignments`)."""
    sub.add_argument(*flags, action="append", metavar="NAME=VALUE", help=help)


def _add_doe_command(commands) -> None:
    doe = _add_command(
        commands,
        "doe",
        command_doe,
        help="a design of experiments streamed to Parquet (resumable; on a Dask cluster or joblib)",
        description="Sample the chapter 4 study box of Table 4.2 (scrambled Sobol or random), evaluate every "
        "design in the configurations and write one row per design to OUT.parquet, chunk by chunk. "
        "An interrupted run (Ctrl-C, a killed job) keeps what it computed; run the same command with "
        "--resume to continue it. Exit codes: 0 done, 1 failure, 2 bad input, 130 interrupted.",
    )
    doe.add_argument("out", type=Path, metavar="OUT.parquet", help="the Parquet file to write")
    doe.add_argument(
        "--designs",
        "-n",
        required=True,
        type=_integer_option("--designs", 1),
        help="number of designs (a power of 2 keeps the Sobol sequence balanced)",
    )
    doe.add_argument(
        "--configurations", "-c", default="4", help="configurations of Table 2.1: 4, 1-6, 1,4 or all (default 4)"
    )
    doe.add_argument("--seed", type=_integer_option("--seed", 0), default=0, help="seed of the sampling (default 0)")
    doe.add_argument("--method", choices=("sobol", "random"), default="sobol", help="sampling (default sobol)")
    doe.add_argument(
        "--chunk-size",
        type=_integer_option("--chunk-size", 1),
        default=2048,
        help="designs per task and per row group (default 2048)",
    )
    doe.add_argument("--objective", action="store_true", help="also compute S (eq. 2.1.2; about 4x slower)")
    where = doe.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://HOST:8786")
    where.add_argument(
        "--n-jobs",
        "-j",
        type=_integer_option("--n-jobs", 1, allow_all=True),
        default=1,
        help="joblib processes on this machine (default 1; -1: every core)",
    )
    doe.add_argument(
        "--timeout",
        type=_integer_option("--timeout", 1),
        default=30,
        help="seconds to wait for the scheduler (default 30)",
    )
    doe.add_argument(
        "--resume",
        action="store_true",
        help="continue the unfinished run of the same DoE in OUT (or start it if there is none)",
    )
    doe.add_argument("--no-progress", action="store_true", help="no progress bar")


# --------------------------------------------------------------------------- the parser


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse exits 2 itself; keep its message and say where help is
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n(see {self.prog} --help)\n")


def _preset_names() -> tuple[str, ...]:
    from microscope_support.book.presets import preset_names  # no optional dependency

    return preset_names()


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="microscope-support",
        description="The model of the thesis 'Vibration dissipation in a surgical microscope support system' "
        "and its book, from the command line.",
        epilog="Exit codes: 0 success, 1 failure while running, 2 bad input. "
        "Axes: x and z horizontal, y vertical (up), as in the thesis's Adams model.",
    )
    from microscope_support import __version__

    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    commands.required = True

    def output_options(sub):
        group = sub.add_mutually_exclusive_group()
        group.add_argument("--csv", metavar="FILE", help="write CSV to FILE ('-': standard output)")
        group.add_argument("--json", action="store_true", help="print JSON")

    evaluate = _add_command(
        commands,
        "evaluate",
        command_evaluate,
        help="f1, zeta1, static deflection, settling time and S of a design",
        description="Evaluate a design in configurations of Table 2.1: the first underdamped mode's frequency "
        "f1 and damping ratio zeta1, the static deflection of the microscope along the force, the 2 %% "
        "settling time (eq. 1.4.1) and the objective S (eq. 2.1.2).",
    )
    evaluate.add_argument(
        "--configuration", "-c", default="1-6", help="configurations of Table 2.1: 4, 1-6, 1,4 or all (default 1-6)"
    )
    _add_assignments(
        evaluate,
        "--set",
        "-s",
        help="a design variable in SI units (repeatable), e.g. --set TAy=1.1e5; names: microscope-support variables",
    )
    evaluate.add_argument(
        "--reading",
        choices=("literal", "updated"),
        default="literal",
        help="model reading (default literal: the thesis as written)",
    )
    output_options(evaluate)

    variables = _add_command(
        commands,
        "variables",
        command_variables,
        help="design variables: units, values, allowed, study and practical ranges",
        description="List the design variables (Table 2.2 and the model-reading parameters) with their unit, "
        "value, allowed range, chapter 4 study range and section 4.3 practical range.",
    )
    variables.add_argument(
        "--group",
        "-g",
        help="one group: stiffness, damping, mass, length, force, inertia, angle, centre_of_mass, geometry or model",
    )
    output_options(variables)

    check = _add_command(
        commands,
        "check-params",
        command_check_params,
        help="validate a PARAMS file as `make book` does (exit 2 listing every problem)",
        description="Validate a book parameters file (see book/rerun.md) against the chapters' parameters cells, "
        "the design model and the design check, without running anything.",
    )
    check.add_argument("file", type=Path, help="the YAML file")

    chapter = _add_command(
        commands,
        "chapter",
        command_chapter,
        help="run one chapter notebook through papermill, validated first",
        description="Validate the parameters of one chapter as the book build does, then execute it with "
        "papermill. Values of --set are read as YAML (levels=3, configurations=[1,4]).",
    )
    chapter.add_argument("chapter", help="the chapter: ch2, ch3, ch4, ch5 or a full name such as ch4_design_studies")
    chapter.add_argument(
        "--list-params",
        action="store_true",
        help="list the chapter's parameters (type, default, allowed values, the smoke preset) "
        "and its measured run time, then stop",
    )
    chapter.add_argument(
        "--preset",
        choices=_preset_names(),
        help="a named set of the chapter's parameters (smoke: quick); --set values win over it",
    )
    _add_assignments(chapter, "--set", "-s", help="a chapter parameter (repeatable, each name once)")
    _add_assignments(
        chapter, "--design", "-d", help="a design variable in SI units (repeatable), e.g. --design TAy=1.1e5"
    )
    chapter.add_argument("--params", type=Path, help="a PARAMS file; --preset, --set and --design add to it")
    chapter.add_argument("--output", "-o", help="the executed notebook to write (its folder must exist)")
    chapter.add_argument("--cwd", help="working folder of the kernel (default: the output's folder)")

    results = _add_command(
        commands,
        "results",
        command_results,
        help="the numbers an executed chapter glued (table, CSV or JSON)",
        description="Read the values an executed chapter notebook glued (myst_nb.glue), with their units and "
        "descriptions where the chapter declares them.",
    )
    results.add_argument("notebook", type=Path, help="an executed chapter notebook")
    output_options(results)
    _add_doe_command(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (see the module docstring).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default ``sys.argv[1:]``).
    """
    from microscope_support import DesignError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "csv", None) not in (None, "-"):
            output_path(args.csv, "--csv")  # before anything runs
        return args.run(args)
    except InputError as error:
        print(f"microscope-support {args.command}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Failure as error:
        print(f"microscope-support {args.command}: {error}", file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:  # e.g. `microscope-support variables | head`
        return EXIT_OK
    except ImportError as error:  # a lazy import of an optional extra deeper down
        failure = missing_extra(error)
        if failure is None:
            return _unexpected(args.command, error)
        print(f"microscope-support {args.command}: {failure}", file=sys.stderr)
        return EXIT_FAILURE
    except DesignError as error:  # a design the library refuses, wherever it is found
        print(f"microscope-support {args.command}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as error:  # noqa: BLE001  (a message and exit 1, never a bare traceback)
        return _unexpected(args.command, error)


#: Set (to anything but "" or "0") to get the traceback of an unexpected error.
TRACEBACK_ENV_VAR = "MICROSCOPE_SUPPORT_TRACEBACK"


def _unexpected(command: str, error: BaseException) -> int:
    """An error no check foresaw (a bug): one line naming it, exit 1; the traceback with
    ``$MICROSCOPE_SUPPORT_TRACEBACK=1``."""
    import os

    if os.environ.get(TRACEBACK_ENV_VAR, "") not in ("", "0"):
        raise error
    print(
        f"microscope-support {command}: unexpected error {type(error).__name__}: {error}\n"
        f"  (a bug: please report it; {TRACEBACK_ENV_VAR}=1 shows the traceback)",
        file=sys.stderr,
    )
    return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
