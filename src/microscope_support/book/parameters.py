"""Checks of the chapter parameters declared in :mod:`~microscope_support.book.chapter_parameters`:
of a PARAMS file before a book build, and of a chapter run on its own under papermill.

A PARAMS file (YAML, see book/rerun.md) has the keys ``preset`` (of
:mod:`microscope_support.book.presets`), ``design`` (design variables, every chapter),
``all`` (parameters of every chapter that has them) and ``notebooks`` (per chapter, which
may name its own ``preset``). Later sources win: the defaults, the top-level preset, a
chapter's preset, ``all``, the chapter's values. Every problem is reported at once, naming
the parameter, the value and the allowed values; the design is checked by the library
(``Design.with_values`` and :mod:`microscope_support.validity`).
"""

from __future__ import annotations

import difflib
import functools
import json
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import nbformat
import yaml
from pydantic import ValidationError

from microscope_support.book.chapter_parameters import CHAPTERS, Chapter

__all__ = ["DESIGN_PARAMETER", "PRESET_KEY", "PAPERMILL_NAMES", "BuildParameterError", "NotebookParameterError"]
__all__ += ["Declared", "declared", "BuildParameters", "DuplicateKeyError", "load_params_file", "chapter_model"]
__all__ += ["validate_design_overrides", "check_design", "resolve_build_parameters", "check_notebook_parameters"]
__all__ += ["parameters_cell", "read_notebook_parameters", "check_cell_source", "write_cells", "main"]

DESIGN_PARAMETER, PRESET_KEY = "design_overrides", "preset"
PAPERMILL_NAMES = ("PAPERMILL_INPUT_PATH", "PAPERMILL_OUTPUT_PATH")  # papermill --inject-paths
_TOP_LEVEL_KEYS = ("preset", "design", "all", "notebooks")
_RANGE = dict.fromkeys(("greater_than_equal", "less_than_equal", "finite_number"), "out of range")
_KINDS = {**_RANGE, "literal_error": "not an allowed choice", "power_of_two": "not a power of 2"}
_TYPES = {"integer": ("int", "int"), "number": ("number", "float"), "string": ("str", "str")}
_TYPES |= {"boolean": ("bool", "bool"), "object": ("mapping", "dict")}


class BuildParameterError(ValueError):
    """Parameters that do not fit the chapters or the design; ``messages`` lists every problem."""

    def __init__(self, messages: list[str]):
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))


class NotebookParameterError(BuildParameterError):
    """Parameters given to one chapter (papermill ``-p``/``-y``) that do not fit it."""

    def __init__(self, stem: str, messages: list[str]):
        self.stem = stem
        super().__init__(messages)

    def __str__(self) -> str:
        lines = "".join(f"\n  - {message}" for message in self.messages)
        return f"bad parameters for chapter {self.stem}; nothing was computed:{lines}"


@dataclass(frozen=True)
class Declared:
    """One parameter as messages and pages show it: ``annotation`` as the parameters cell
    writes it (``list[int]``), ``type_name`` as a reader reads it (``list of int``)."""

    name: str
    default: Any
    description: str
    annotation: str
    type_name: str
    value_range: str | None = None  # "1..6 (each element)"
    choices: str | None = None  # "literal | updated"
    power_of_two: bool = False

    def limits(self) -> str:
        """The allowed values without the type (``8..4096, a power of 2``; '' if any)."""
        return ", ".join(filter(None, [self.value_range, self.choices, "a power of 2" * self.power_of_two]))

    def allowed(self) -> str:
        """The allowed values (``int in 8..4096, a power of 2``)."""
        text = self.type_name + (f" in {self.value_range}" if self.value_range else "")
        return text + (f" one of {self.choices}" if self.choices else "") + (", a power of 2" * self.power_of_two)


def _number(value: float) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e15 else repr(float(value))


@functools.cache
def declared(model: type[Chapter]) -> dict[str, Declared]:
    """Each parameter of a chapter's ``model``, in declaration order (from its JSON schema)."""
    result = {}
    for name, prop in model.model_json_schema()["properties"].items():
        item, is_list = prop.get("items", prop), prop["type"] == "array"
        kind, annotation = _TYPES[item["type"]]
        span = f"{_number(item['minimum'])}..{_number(item['maximum'])}" if "maximum" in item else None
        result[name] = Declared(
            name,
            model.model_fields[name].default,
            prop.get("description", ""),
            f"list[{annotation}]" if is_list else annotation,
            f"list of {kind}" if is_list else kind,
            span and span + " (each element)" * is_list,
            " | ".join(item["enum"]) if "enum" in item else None,
            bool(item.get("powerOfTwo")),
        )
    return result


def _type_of(value: Any) -> str:
    return {dict: "mapping", list: "list", type(None): "null"}.get(type(value), type(value).__name__)


def _did_you_mean(name: Any, known: list[str]) -> str:
    close = [k for k in known if k.casefold() == str(name).casefold()]
    close = list(dict.fromkeys(close + difflib.get_close_matches(str(name), known, n=3, cutoff=0.6)))[:3]
    return f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""


def _check(model: type[Chapter], name: str, value: Any, where: str) -> tuple[Any, list[str]]:
    """(the value as the chapter gets it, the problems of ``value`` for parameter ``name``)."""
    try:
        return getattr(model.model_validate({name: value}), name), []
    except ValidationError as error:
        allowed = declared(model)[name].allowed()
        problems = [(e, _KINDS.get(e["type"], f"wrong type ({_type_of(e['input'])})")) for e in error.errors()]
        return value, [
            f"{where}{''.join(f'[{i}]' for i in e['loc'][1:])} = {e['input']!r}: {kind}; allowed: {allowed}"
            for e, kind in problems
        ]


def _unknown(where: str, value: Any, stem: str, model: type[Chapter]) -> str:
    known = [name for name in model.model_fields if name != DESIGN_PARAMETER]
    name = where.rsplit(".", 1)[-1]
    return f"{where} = {value!r}: unknown parameter of {stem}{_did_you_mean(name, known)}; its parameters: " + (
        ", ".join(known) or "(none)"
    )


def chapter_model(stem: str) -> type[Chapter]:
    """The parameters of chapter ``stem`` (ValueError naming the chapters if there is none)."""
    if stem not in CHAPTERS:
        raise ValueError(f"chapter {stem!r} is not one of {', '.join(CHAPTERS)}{_did_you_mean(stem, list(CHAPTERS))}")
    return CHAPTERS[stem]


@dataclass
class BuildParameters:
    """Validated parameters of a book build: ``notebooks`` stem -> {name: value used};
    ``sources`` stem -> {name: 'default' | 'preset' | 'all' | 'notebooks' | 'design'};
    ``declarations`` stem -> its model; ``design_defaults`` the thesis design's values of the
    overridden variables; ``design_warnings`` those outside the practical range (section 4.3)."""

    design_overrides: dict[str, Any] = field(default_factory=dict)
    design_defaults: dict[str, Any] = field(default_factory=dict)
    notebooks: dict[str, dict[str, Any]] = field(default_factory=dict)
    sources: dict[str, dict[str, str]] = field(default_factory=dict)
    declarations: dict[str, type[Chapter]] = field(default_factory=dict)
    params_file: Path | None = None
    design_warnings: list[str] = field(default_factory=list)

    def overrides(self, stem: str) -> dict[str, Any]:
        """Parameters of ``stem`` that differ from its defaults (what papermill injects)."""
        return {name: value for name, value in self.notebooks[stem].items() if self.sources[stem][name] != "default"}


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A YAML mapping gives a key twice (refused: no "last one wins")."""


class _ParamsLoader(yaml.SafeLoader):
    """SafeLoader that reads ``1.1e5`` as a number and refuses a key given twice."""

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        lines: dict[Any, int] = {}
        for key_node, _ in node.value if isinstance(node, yaml.MappingNode) else []:
            key, line = self.construct_object(key_node, deep=True), key_node.start_mark.line + 1
            if key_node.tag.endswith(":merge") or not isinstance(key, (str, int, float, bool, type(None))):
                continue
            if key in lines:
                problem = f"duplicate key {key!r} at line {line} (first given at line {lines[key]}); give each key once"
                raise DuplicateKeyError("while reading a mapping", node.start_mark, problem, key_node.start_mark)
            lines[key] = line
        return super().construct_mapping(node, deep=deep)


_ParamsLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789")
)


def load_params_file(path: str | Path) -> dict[str, Any]:
    """Read a PARAMS file ({} if empty); BuildParameterError if missing, not YAML, a key twice."""
    path = Path(path)
    if not path.is_file():
        raise BuildParameterError([f"PARAMS file {path} does not exist"])
    try:
        document = yaml.load(path.read_text(encoding="utf-8"), Loader=_ParamsLoader)
    except DuplicateKeyError as error:
        raise BuildParameterError([f"PARAMS file {path}: {error.problem}"]) from error
    except yaml.YAMLError as error:
        raise BuildParameterError([f"PARAMS file {path} is not valid YAML: {error}"]) from error
    if not isinstance(document, dict | None):
        raise BuildParameterError([f"PARAMS file {path}: the top level must be a mapping with keys {_TOP_LEVEL_KEYS}"])
    return document or {}


def _design_number(value: Any) -> float | None:
    """A number or a string holding one (as ``Design.with_values`` takes it); None otherwise."""
    try:
        return None if isinstance(value, bool) else float(str(value).strip().replace("_", ""))
    except ValueError:
        return None


def validate_design_overrides(
    design: Any, load_design: Callable[[], Any] | None = None, where: str = "design"
) -> tuple[dict[str, Any], list[str]]:
    """(the overrides as floats, the problems): each checked by the library's design model, all
    together first (variables may constrain each other), then each alone to name every bad one."""
    if design is None or design == {}:
        return {}, []
    if not isinstance(design, dict):
        return {}, [f"{where} = {design!r}: must be a mapping of design variable name -> value"]
    if load_design is None:
        from microscope_support import load_design
    base, numbers, errors = load_design(), {}, []
    for name, value in design.items():
        if (number := _design_number(value)) is None:
            bool_note = " (booleans are not taken as 0/1)" * isinstance(value, bool)
            errors.append(f"{where}.{name} = {value!r}: wrong type ({_type_of(value)}); allowed: a number{bool_note}")
        else:
            numbers[name] = number
    try:
        base.with_values(**numbers)
    except (ValueError, TypeError) as together:
        for name, number in numbers.items():
            try:
                base.with_values(**{name: number})
            except (ValueError, TypeError) as error:
                errors.append(f"{where}.{name} = {design[name]!r}: {error}")
        errors += [] if errors else [f"{where} (all overrides together) = {design!r}: {together}"]
    return (numbers if not errors else dict(design)), errors


def check_design(overrides: Mapping[str, Any], readings: list[str] | tuple[str, ...] = ("literal",)):
    """(problems, warnings) of the design ``overrides`` in each reading: the library's
    :func:`~microscope_support.validity.design_problems`, and the variables outside their
    practical range (thesis section 4.3)."""
    from microscope_support import load_design
    from microscope_support.validity import design_problems

    problems: list[str] = []
    warnings_found: list[str] = []
    for reading in readings:
        design = load_design(reading).with_values(**dict(overrides))
        prefix = f"(reading {reading!r}) " if len(readings) > 1 else ""
        problems += [prefix + p for p in design_problems(design) if prefix + p not in problems]
        warnings_found += [m for m in design.practical_range_problems(list(overrides)) if m not in warnings_found]
    return problems, warnings_found


def resolve_build_parameters(
    document: Mapping[str, Any],
    declarations: Mapping[str, type[Chapter]],
    load_design: Callable[[], Any] | None = None,
    params_file: Path | None = None,
) -> BuildParameters:
    """Check a PARAMS ``document`` against the chapters' ``declarations`` (stem -> model) and
    the design model; BuildParameterError lists every problem."""
    from microscope_support.book import presets

    errors = [
        f"unknown top-level key {key!r} = {value!r}{_did_you_mean(key, list(_TOP_LEVEL_KEYS))}; allowed keys: "
        + ", ".join(_TOP_LEVEL_KEYS)
        for key, value in document.items()
        if key not in _TOP_LEVEL_KEYS
    ]
    overrides, design_errors = validate_design_overrides(document.get("design"), load_design)
    errors += design_errors
    result = BuildParameters(overrides, params_file=params_file, declarations=dict(declarations))
    if overrides and not design_errors:
        base = load_design() if load_design else __import__("microscope_support").load_design()
        result.design_defaults = {name: base[name] for name in overrides}
    for stem, model in declarations.items():
        result.notebooks[stem] = model().model_dump() | ({DESIGN_PARAMETER: dict(overrides)} if overrides else {})
        result.sources[stem] = dict.fromkeys(result.notebooks[stem], "default")
        result.sources[stem] |= {DESIGN_PARAMETER: "design"} if overrides else {}

    def apply(stem: str, name: str, value: Any, source: str, where: str) -> None:
        if name not in declarations[stem].model_fields:
            errors.append(_unknown(where, value, stem, declarations[stem]))
            return
        result.notebooks[stem][name], value_errors = _check(declarations[stem], name, value, where)
        errors.extend(value_errors)
        result.sources[stem][name] = source

    def apply_preset(preset: Any, stems: list[str], where: str) -> None:
        known = isinstance(preset, str) and preset in presets.PRESETS
        if not known:
            allowed = f"; allowed: {' | '.join(presets.preset_names())}"
            errors.append(
                f"{where} = {preset!r}: unknown preset{_did_you_mean(preset, list(presets.PRESETS))}{allowed}"
            )
        for stem in stems if known else []:
            for name, value in presets.preset_parameters(preset, stem).items():
                apply(stem, name, value, "preset", f"{where} ({preset}: {stem}.{name})")

    if document.get(PRESET_KEY) is not None:
        apply_preset(document[PRESET_KEY], list(declarations), PRESET_KEY)
    sections = {key: document.get(key) or {} for key in ("all", "notebooks")}
    for key, section in sections.items():
        if not isinstance(section, dict):
            errors.append(f"{key} = {section!r}: must be a mapping of {'parameter' if key == 'all' else 'notebook'}s")
            sections[key] = {}
    for stem, values in sections["notebooks"].items():
        if stem in declarations and isinstance(values, dict) and values.get(PRESET_KEY) is not None:
            apply_preset(values[PRESET_KEY], [stem], f"notebooks.{stem}.{PRESET_KEY}")
    for name, value in sections["all"].items():
        having = [stem for stem, model in declarations.items() if name in model.model_fields]
        if name == DESIGN_PARAMETER or not having:
            known = sorted({n for model in declarations.values() for n in model.model_fields} - {DESIGN_PARAMETER})
            errors.append(
                f"all.{name}: set design variables under 'design:', not as a notebook parameter"
                if name == DESIGN_PARAMETER
                else f"all.{name} = {value!r}: unknown parameter, no notebook declares it"
                f"{_did_you_mean(name, known)}; known parameters: {', '.join(known)}"
            )
        for stem in having if name != DESIGN_PARAMETER else []:
            apply(stem, name, value, "all", f"all.{name} (in {stem})")
    for stem, values in sections["notebooks"].items():
        if stem not in declarations:
            known = ", ".join(declarations)
            errors.append(
                f"notebooks.{stem}: unknown notebook{_did_you_mean(stem, list(declarations))}; notebooks: {known}"
            )
        elif not isinstance(values, dict):
            errors.append(f"notebooks.{stem} = {values!r}: must be a mapping of parameter name -> value")
        for name, value in values.items() if stem in declarations and isinstance(values, dict) else []:
            if name == DESIGN_PARAMETER:
                errors.append(f"notebooks.{stem}.{name}: set design variables under 'design:', not per notebook")
            elif name != PRESET_KEY:
                apply(stem, name, value, "notebooks", f"notebooks.{stem}.{name}")
    if overrides and not design_errors and load_design is None:
        readings = sorted({str(values.get("reading", "literal")) for values in result.notebooks.values()})
        problems, result.design_warnings = check_design(overrides, readings)
        errors += [f"design: {problem}" for problem in problems]
    if errors:
        raise BuildParameterError(errors)
    return result


def _from_text(model: type[Chapter], name: str, value: Any) -> Any:
    """A list, mapping or number given as a string (``papermill -p configurations "[1, 4]"``)
    read as YAML, unless the parameter is a string."""
    if not isinstance(value, str) or declared(model)[name].annotation == "str":
        return value
    try:
        parsed = yaml.load(value, Loader=_ParamsLoader)
    except yaml.YAMLError:
        return value
    return value if isinstance(parsed, str) else parsed


def check_notebook_parameters(stem: str, namespace: dict[str, Any]) -> dict[str, Any]:
    """The check cell of chapter ``stem``, run right after papermill's injected cell::

        check_notebook_parameters("ch2_model", globals())

    checks the parameters as a PARAMS file's (NotebookParameterError naming every problem) and
    writes the checked values back. A data value (number, string, list, mapping) defined
    before the check cell and not declared is named as an unknown parameter: nothing but the
    parameters cell and papermill's injected cell runs before it. Design overrides outside
    their practical range are printed here once; after the check the notebook silences
    :class:`~microscope_support.design.PracticalRangeWarning` (the studies leave that range
    on purpose; the build-parameters page lists the reader's overrides outside it)."""
    import warnings

    from microscope_support.design import PracticalRangeWarning

    model = chapter_model(stem)
    errors = [
        _unknown(name, value, stem, model)
        for name, value in namespace.items()
        if isinstance(value, int | float | str | list | dict | None) and name not in model.model_fields
        if not name.startswith("_") and name not in PAPERMILL_NAMES + ("In", "Out")
    ]
    errors += [f"{name}: declared by {stem} but not defined" for name in model.model_fields if name not in namespace]
    values = {name: _from_text(model, name, namespace[name]) for name in model.model_fields if name in namespace}
    overrides, design_errors = validate_design_overrides(values.pop(DESIGN_PARAMETER, {}), where=DESIGN_PARAMETER)
    checked = {}
    for name, value in values.items():
        checked[name], value_errors = _check(model, name, value, name)
        errors += value_errors
    errors += design_errors
    if overrides and not errors:
        problems, practical = check_design(overrides, [str(checked.get("reading", "literal"))])
        errors += [f"{DESIGN_PARAMETER}: {problem}" for problem in problems]
        print("".join(f"Warning: {message}\n" for message in practical if not problems), end="")
    if errors:
        raise NotebookParameterError(stem, errors)
    namespace.update(checked, **{DESIGN_PARAMETER: overrides})
    warnings.filterwarnings("ignore", category=PracticalRangeWarning)
    return {DESIGN_PARAMETER: overrides, **checked}


def parameters_cell(model: type[Chapter]) -> str:
    """A chapter's ``parameters`` cell: ``name: type = default  # meaning`` (papermill reads the types)."""
    literal = {
        d.name: json.dumps(d.default) if isinstance(d.default, str) else repr(d.default)
        for d in declared(model).values()
    }
    return "\n".join(
        f"{d.name}: {d.annotation} = {literal[d.name]}  # {d.description}" for d in declared(model).values()
    )


def read_notebook_parameters(path: str | Path) -> type[Chapter]:
    """The model of the chapter notebook at ``path``, after checking that its ``parameters``
    cell is the one the model writes (ValueError if not)."""
    path = Path(path)
    model = chapter_model(path.stem)
    cells = [c.source for c in nbformat.read(path, as_version=4).cells if "parameters" in c.metadata.get("tags", [])]
    if cells != [parameters_cell(model)]:
        raise ValueError(
            f"{path}: its parameters cell is not its declaration's (write it: python -m microscope_support.book.parameters {path})"
        )
    return model


def check_cell_source(stem: str) -> str:
    """The source of chapter ``stem``'s check cell."""
    return f'from microscope_support.book.parameters import check_notebook_parameters\ncheck_notebook_parameters("{stem}", globals())'


def write_cells(path: str | Path) -> bool:
    """Write the notebook's ``parameters`` cell from its model and the check cell right after it
    (tagged ``remove-cell``; papermill injects its cell between the two); whether it changed."""
    path = Path(path)
    notebook = nbformat.read(path, as_version=4)
    before = nbformat.writes(notebook)
    checks = [c for c in notebook.cells if c.cell_type == "code" and "check_notebook_parameters(" in c.source]
    notebook.cells = [c for c in notebook.cells if all(c is not check for check in checks)]
    found = [i for i, c in enumerate(notebook.cells) if "parameters" in c.metadata.get("tags", [])]
    if len(found) != 1:
        raise ValueError(f"{path}: needs exactly one code cell tagged 'parameters', found {len(found)}")
    notebook.cells[found[0]].source = parameters_cell(chapter_model(path.stem))
    check = checks[0] if checks else nbformat.v4.new_code_cell()
    check.source, check.metadata["tags"] = check_cell_source(path.stem), ["remove-cell"]
    notebook.cells.insert(found[0] + 1, check)
    if nbformat.writes(notebook) == before:
        return False
    nbformat.write(notebook, path)
    return True


def main(argv: list[str] | None = None) -> int:
    """``python -m microscope_support.book.parameters FILE...``: the parameters and check cells
    of chapter notebooks, the parameters table of book/rerun.md, written from the models."""
    from microscope_support.book.parameters_page import write_parameters_table

    for path in map(Path, argv if argv is not None else __import__("sys").argv[1:]):
        changed = write_cells(path) if path.suffix == ".ipynb" else write_parameters_table(path)
        print(f"{path}: {'written' if changed else 'unchanged'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
