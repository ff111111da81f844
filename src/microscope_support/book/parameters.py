"""Checks of the chapter parameters declared in :mod:`~microscope_support.book.chapter_parameters`:
of a PARAMS file before a book build (book/rerun.md), and of a chapter run under papermill.
Every problem is reported at once, naming the parameter, the value and the allowed values;
the design overrides are checked by the library (:func:`microscope_support.validity.validate_design_overrides`,
:func:`~microscope_support.validity.check_design`). Also the notebooks' cells written from the declarations.
"""

from __future__ import annotations

import ast
import difflib
import functools
import re
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import nbformat
import yaml
from pydantic import ValidationError, create_model

import microscope_support
from microscope_support.book.chapter_parameters import CHAPTERS, Chapter, _p
from microscope_support.design import PracticalRangeWarning
from microscope_support.validity import check_design, validate_design_overrides  # also importable from here

__all__ = ["DESIGN_PARAMETER", "PRESET_KEY", "BuildParameterError", "NotebookParameterError", "Declared"]
__all__ += ["declared", "chapter_model", "BuildParameters", "DuplicateKeyError", "load_params_file"]
__all__ += ["resolve_build_parameters", "check_notebook_parameters", "parameters_cell", "read_notebook_parameters"]
__all__ += ["check_cell_source", "write_cells"]

DESIGN_PARAMETER, PRESET_KEY, _TOP_LEVEL_KEYS = "design_overrides", "preset", ("preset", "design", "all", "notebooks")
_KINDS = dict.fromkeys(("greater_than_equal", "less_than_equal", "finite_number"), "out of range")
_KINDS |= {"literal_error": "not an allowed choice", "power_of_two": "not a power of 2"}
#: JSON schema type -> (as a reader reads it, as the parameters cell writes it)
_TYPES = {"integer": ("int", "int"), "number": ("number", "float"), "string": ("str", "str")}
_TYPES |= {"boolean": ("bool", "bool"), "object": ("mapping", "dict"), "array": ("list", "list")}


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


class Declared(NamedTuple):
    """A parameter as messages and pages show it: ``annotation`` as the parameters cell writes
    it (``list[int]``), ``type_name`` as a reader reads it (``list of int``), ``limits`` the
    allowed values without the type (``8..4096, a power of 2``; '' if any), ``allowed`` with it."""

    name: str
    default: Any
    description: str
    annotation: str
    type_name: str
    limits: str
    allowed: str


def _number(value: float) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e15 else repr(float(value))


@functools.cache
def declared(model: type[Chapter]) -> dict[str, Declared]:
    """Each parameter of a chapter's ``model``, in declaration order (from its JSON schema).

    Parameters
    ----------
    model : type of Chapter
        The chapter's parameters (a :class:`~microscope_support.book.chapter_parameters.Chapter`
        model, one of ``CHAPTERS`` or a notebook's own).
    """
    result = {}
    for name, prop in model.model_json_schema()["properties"].items():
        item = prop.get("items") or prop  # a list of anything: {"type": "array", "items": {}}
        kind, annotation = _TYPES.get(item.get("type", ""), ("any value", "object"))
        if item is not prop:
            kind, annotation = f"list of {kind}", f"list[{annotation}]"
        span = f"{_number(item['minimum'])}..{_number(item['maximum'])}" if "maximum" in item else ""
        span += " (each element)" * bool(span and item is not prop)
        choices, power = " | ".join(item.get("enum", [])), "a power of 2" * bool(item.get("powerOfTwo"))
        allowed = kind + f" in {span}" * bool(span) + f" one of {choices}" * bool(choices) + f", {power}" * bool(power)
        limits = ", ".join(filter(None, [span, choices, power]))
        default = model.model_fields[name].default
        result[name] = Declared(name, default, prop.get("description", ""), annotation, kind, limits, allowed)
    return result


def _type_of(value: Any) -> str:
    return {dict: "mapping", list: "list", type(None): "null"}.get(type(value), type(value).__name__)


def _did_you_mean(name: Any, known: list[str]) -> str:
    close = [k for k in known if k.casefold() == str(name).casefold()]
    close = list(dict.fromkeys(close + difflib.get_close_matches(str(name), known, n=3, cutoff=0.6)))[:3]
    return f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""


def chapter_model(stem: str) -> type[Chapter]:
    """The parameters of chapter ``stem`` (ValueError naming the chapters if there is none).

    Parameters
    ----------
    stem : str
        The chapter notebook's file name without ``.ipynb`` (``ch2_model``).
    """
    if stem not in CHAPTERS:
        raise ValueError(f"chapter {stem!r} is not one of {', '.join(CHAPTERS)}{_did_you_mean(stem, list(CHAPTERS))}")
    return CHAPTERS[stem]


@dataclass
class BuildParameters:
    """Validated parameters of a book build: ``notebooks`` stem -> {name: value used};
    ``sources`` stem -> {name: 'default' | 'preset' | 'all' | 'notebooks' | 'design'};
    ``declarations`` stem -> its model; ``design_defaults`` the thesis design's values of the
    overridden variables; ``design_warnings`` those outside the practical range (section 4.3).

    Parameters
    ----------
    design_overrides : dict of str to float
        The design variables the build changes in every chapter (name -> value, SI).
    design_defaults : dict of str to float
        The thesis design's values of those variables (SI).
    notebooks : dict of str to dict
        Chapter stem -> {parameter name: value used}.
    sources : dict of str to dict of str to str
        Chapter stem -> {parameter name: where its value came from: ``'default'``,
        ``'preset'``, ``'all'``, ``'notebooks'`` or ``'design'``}.
    declarations : dict of str to type of Chapter
        Chapter stem -> the model declaring its parameters.
    params_file : Path or None
        The PARAMS file read (None: every chapter with its defaults).
    design_warnings : list of str
        A message for each override outside its practical range (thesis section 4.3).
    """

    design_overrides: dict[str, Any] = field(default_factory=dict)
    design_defaults: dict[str, Any] = field(default_factory=dict)
    notebooks: dict[str, dict[str, Any]] = field(default_factory=dict)
    sources: dict[str, dict[str, str]] = field(default_factory=dict)
    declarations: dict[str, type[Chapter]] = field(default_factory=dict)
    params_file: Path | None = None
    design_warnings: list[str] = field(default_factory=list)

    def overrides(self, stem: str) -> dict[str, Any]:
        """Parameters of ``stem`` that differ from its defaults (what papermill injects).

        Parameters
        ----------
        stem : str
            A chapter of the build (a key of ``notebooks``).
        """
        return {name: value for name, value in self.notebooks[stem].items() if self.sources[stem][name] != "default"}


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A YAML mapping gives a key twice (refused: no "last one wins")."""


class _ParamsLoader(yaml.SafeLoader):
    """SafeLoader that reads ``1.1e5`` as a number and refuses a key given twice."""

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        lines: dict[Any, int] = {}
        for key_node, _ in node.value if isinstance(node, yaml.MappingNode) else []:
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag.endswith(":merge"):
                continue  # a merge (<<) or a complex key: the base class handles it
            key, line = self.construct_object(key_node), key_node.start_mark.line + 1
            if key in lines:
                problem = f"duplicate key {key!r} at line {line} (first given at line {lines[key]}); give each key once"
                raise DuplicateKeyError("while reading a mapping", node.start_mark, problem, key_node.start_mark)
            lines[key] = line
        return super().construct_mapping(node, deep=deep)


_ParamsLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789")
)


def load_params_file(path: str | Path) -> dict[str, Any]:
    """Read a PARAMS file ({} if empty); BuildParameterError if missing, not YAML, a key twice.

    Parameters
    ----------
    path : str or Path
        The PARAMS file (YAML, book/rerun.md).
    """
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


def resolve_build_parameters(
    document: Mapping[str, Any],
    declarations: Mapping[str, type[Chapter]],
    load_design: Callable[[], Any] | None = None,
    params_file: Path | None = None,
) -> BuildParameters:
    """Check a PARAMS ``document`` against the chapters' ``declarations`` (stem -> model) and the
    design model; BuildParameterError lists every problem. Later sources win: the defaults,
    the top-level preset, a chapter's preset, ``all``, the chapter's own values.

    Parameters
    ----------
    document : mapping of str to object
        The PARAMS file as read (:func:`load_params_file`): ``preset``, ``design``, ``all``,
        ``notebooks``.
    declarations : mapping of str to type of Chapter
        Chapter stem -> the model declaring its parameters.
    load_design : callable, optional
        Returns the design the overrides change; default :func:`microscope_support.load_design`
        (a design given here, a test's stand-in, gets no validity check).
    params_file : Path, optional
        Where ``document`` was read from (shown on the build-parameters page).
    """
    from microscope_support.book.presets import PRESETS, preset_names, preset_parameters

    errors = [
        f"unknown top-level key {key!r} = {value!r}{_did_you_mean(key, list(_TOP_LEVEL_KEYS))}; allowed keys: "
        + ", ".join(_TOP_LEVEL_KEYS)
        for key, value in document.items()
        if key not in _TOP_LEVEL_KEYS
    ]
    base = (load_design or microscope_support.load_design)()
    overrides, design_errors = validate_design_overrides(document.get("design"), base)
    errors += design_errors
    mappings = {key: document.get(key) or {} for key in ("all", "notebooks")}
    errors += [
        f"{key} = {value!r}: must be a mapping of names to values"
        for key, value in mappings.items()
        if not isinstance(value, dict)
    ]
    shared, notebooks = (value if isinstance(value, dict) else {} for value in mappings.values())
    good = {stem: values for stem, values in notebooks.items() if stem in declarations and isinstance(values, dict)}
    for stem, values in notebooks.items():
        if stem not in good:
            known = f"{_did_you_mean(stem, list(declarations))}; notebooks of the book: {', '.join(declarations)}"
            problem = f"unknown notebook{known}" if stem not in declarations else "must be a mapping of names to values"
            errors.append(f"notebooks.{stem} = {values!r}: {problem}")
    layers: dict[str, list[tuple[str, str, Any, str]]] = {stem: [] for stem in declarations}  # name, source, ...
    chosen = [(PRESET_KEY, document.get(PRESET_KEY), list(declarations))]  # where, preset, the chapters it sets
    chosen += [(f"notebooks.{stem}.{PRESET_KEY}", values.get(PRESET_KEY), [stem]) for stem, values in good.items()]
    for where, name, stems in chosen:
        if name is not None and not (isinstance(name, str) and name in PRESETS):
            allowed = f"{_did_you_mean(name, list(PRESETS))}; allowed: {' | '.join(preset_names())}"
            errors.append(f"{where} = {name!r}: unknown preset{allowed}")
        for stem in stems if isinstance(name, str) and name in PRESETS else []:
            parameters = preset_parameters(name, stem).items()
            layers[stem] += [(key, "preset", value, f"{where} ({name}: {stem}.{key})") for key, value in parameters]
    known = sorted({name for model in declarations.values() for name in model.model_fields} - {DESIGN_PARAMETER})
    for name, value in shared.items():
        having = [stem for stem, model in declarations.items() if name in model.model_fields]
        if not having:
            known_text = f"{_did_you_mean(name, known)}; known parameters: {', '.join(known)}"
            errors.append(f"all.{name} = {value!r}: unknown parameter, no notebook declares it{known_text}")
        for stem in having:
            layers[stem].append((name, "all", value, f"all.{name} (in {stem})"))
    for stem, values in good.items():
        layers[stem] += [(k, "notebooks", v, f"notebooks.{stem}.{k}") for k, v in values.items() if k != PRESET_KEY]
    result = BuildParameters(overrides, params_file=params_file, declarations=dict(declarations))
    for stem, model in declarations.items():
        result.notebooks[stem] = model().model_dump()
        result.sources[stem] = dict.fromkeys(model.model_fields, "default")
        for name, source, value, where in layers[stem]:
            value, problems = _check(model, stem, name, value, where)
            errors += problems
            result.notebooks[stem][name], result.sources[stem][name] = value, source
        if overrides:
            result.notebooks[stem][DESIGN_PARAMETER], result.sources[stem][DESIGN_PARAMETER] = dict(overrides), "design"
    if overrides and not design_errors:
        result.design_defaults = {name: base[name] for name in overrides}
        if load_design is None:  # a stand-in design (a test's) has no validity check
            readings = sorted({str(values.get("reading", "literal")) for values in result.notebooks.values()})
            problems, result.design_warnings = check_design(overrides, readings)
            errors += [f"design: {problem}" for problem in problems]
    if errors:
        raise BuildParameterError(errors)
    return result


def _check(model: type[Chapter], stem: str, name: str, value: Any, where: str) -> tuple[Any, list[str]]:
    """(the value as the chapter gets it, the problems of ``value`` for parameter ``name``)."""
    known = [key for key in model.model_fields if key != DESIGN_PARAMETER]
    if name == DESIGN_PARAMETER:
        return value, [f"{where} = {value!r}: set design variables under 'design:', not per notebook"]
    if name not in known:
        parameters = f"{_did_you_mean(name, known)}; its parameters: {', '.join(known)}"
        return value, [f"{where} = {value!r}: unknown parameter of {stem}{parameters}"]
    try:
        return getattr(model.model_validate({name: value}), name), []
    except ValidationError as error:
        problems = [(e, _KINDS.get(e["type"], f"wrong type ({_type_of(e['input'])})")) for e in error.errors()]
        return value, [
            f"{where}{''.join(f'[{i}]' for i in e['loc'][1:])} = {e['input']!r}: {kind}; allowed: "
            + declared(model)[name].allowed
            for e, kind in problems
        ]


def _from_text(model: type[Chapter], name: str, value: Any) -> Any:
    """A list, mapping or number given as a string (``papermill -p configurations "[1, 4]"``)
    read as YAML, unless the parameter is a string."""
    if not isinstance(value, str) or name not in model.model_fields or declared(model)[name].annotation == "str":
        return value
    try:
        parsed = yaml.load(value, Loader=_ParamsLoader)
    except yaml.YAMLError:
        return value
    return value if isinstance(parsed, str) else parsed


def check_notebook_parameters(stem: str, namespace: dict[str, Any]) -> dict[str, Any]:
    """The check cell of chapter ``stem``, run right after papermill's injected cell
    (``check_notebook_parameters("ch2_model", globals())``): the parameters in ``namespace``
    checked as a PARAMS file's (NotebookParameterError naming every problem; a data value
    defined before this cell and not declared is an unknown parameter) and written back.
    Design overrides outside their practical range are printed here once; then
    :class:`~microscope_support.design.PracticalRangeWarning` is silenced (the studies leave
    that range on purpose; the build-parameters page lists the reader's overrides outside it).

    Parameters
    ----------
    stem : str
        The chapter notebook's file name without ``.ipynb`` (``ch2_model``).
    namespace : dict of str to object
        The notebook's globals; its parameters are replaced by the checked values.
    """
    model, hidden = chapter_model(stem), ("In", "Out", "PAPERMILL_INPUT_PATH", "PAPERMILL_OUTPUT_PATH")
    given = {
        name: _from_text(model, name, value)
        for name, value in namespace.items()
        if isinstance(value, int | float | str | list | dict | None) and not name.startswith("_") and name not in hidden
    }
    try:
        document = {"design": given.pop(DESIGN_PARAMETER, {}), "notebooks": {stem: given}}
        result = resolve_build_parameters(document, {stem: model})
    except BuildParameterError as error:
        messages = [
            re.sub(r"^design\b", DESIGN_PARAMETER, m.removeprefix(f"notebooks.{stem}.")) for m in error.messages
        ]
        raise NotebookParameterError(stem, messages) from None
    print("".join(f"Warning: {message}\n" for message in result.design_warnings), end="")
    checked = {**result.notebooks[stem], DESIGN_PARAMETER: result.design_overrides}
    namespace.update(checked)
    warnings.filterwarnings("ignore", category=PracticalRangeWarning)
    return checked


def parameters_cell(model: type[Chapter]) -> str:
    """A chapter's ``parameters`` cell: ``name: type = default  # meaning`` (papermill reads the types).

    Parameters
    ----------
    model : type of Chapter
        The model declaring the chapter's parameters.
    """
    return "\n".join(f"{d.name}: {d.annotation} = {d.default!r}  # {d.description}" for d in declared(model).values())


def read_notebook_parameters(path: str | Path) -> type[Chapter]:
    """The model of the chapter notebook at ``path``, after checking that its ``parameters``
    cell is the one the model writes (ValueError if not: :func:`write_cells` writes it). A
    notebook that is not a chapter of the book (a test's, a reader's own) is declared by its
    cell alone, as papermill reads it: each parameter typed by its default, without ranges.

    Parameters
    ----------
    path : str or Path
        The notebook (``.ipynb``); its file name without the suffix is the chapter's stem.
    """
    path = Path(path)
    cells = [c.source for c in nbformat.read(path, as_version=4).cells if "parameters" in c.metadata.get("tags", [])]
    if path.stem in CHAPTERS:
        if cells != [parameters_cell(CHAPTERS[path.stem])]:
            command = f"python -m microscope_support.book.parameters_page {path}"
            raise ValueError(f"{path}: its parameters cell is not its declaration's ({command} writes it)")
        return CHAPTERS[path.stem]
    from papermill.translators import PythonTranslator

    fields = {}
    for p in PythonTranslator.inspect(nbformat.v4.new_code_cell(cells[0])) if cells else []:
        default = ast.literal_eval(p.default)
        kind = Any if default is None else float if p.inferred_type_name == "float" else type(default)
        fields[p.name] = (kind, _p(default, p.help))
    return create_model(path.stem, __base__=Chapter, **fields)


def check_cell_source(stem: str) -> str:
    """The source of chapter ``stem``'s check cell.

    Parameters
    ----------
    stem : str
        The chapter notebook's file name without ``.ipynb`` (``ch2_model``).
    """
    return f'from {__name__} import check_notebook_parameters\ncheck_notebook_parameters("{stem}", globals())'


def write_cells(path: Path) -> bool:
    """Write the notebook's ``parameters`` cell from its model and the check cell right after it
    (tagged ``remove-cell``; papermill injects its cell between the two); whether it changed.

    Parameters
    ----------
    path : Path
        A chapter notebook (``.ipynb``, one of ``CHAPTERS`` by its stem), rewritten in place.
    """
    notebook = nbformat.read(path, as_version=4)
    before = nbformat.writes(notebook)
    checks = [c for c in notebook.cells if c.cell_type == "code" and "check_notebook_parameters(" in c.source]
    notebook.cells = [c for c in notebook.cells if all(c is not check for check in checks)]
    (index,) = [i for i, c in enumerate(notebook.cells) if "parameters" in c.metadata.get("tags", [])]
    notebook.cells[index].source = parameters_cell(chapter_model(path.stem))
    check = checks[0] if checks else nbformat.v4.new_code_cell()
    check.source, check.metadata["tags"] = check_cell_source(path.stem), ["remove-cell"]
    notebook.cells.insert(index + 1, check)
    changed = nbformat.writes(notebook) != before
    if changed:
        nbformat.write(notebook, path)
    return changed
