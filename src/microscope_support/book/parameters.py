"""Parameters of the chapter notebooks and validation of a build-parameters (PARAMS) file.

A chapter notebook declares its parameters in one code cell tagged ``parameters``
(papermill's convention). Each parameter is one assignment of a Python literal, with an
optional trailing comment that may declare the allowed values::

    design_overrides = {}          # design variable name -> value
    configurations = [1, 4]        # configurations to simulate; range: 1..6
    levels = 5                     # levels per design variable; range: 2..21
    method = "modal"               # choices: modal | time

The type of a parameter is the type of its default. ``range: LO..HI`` bounds a number, or
each element of a list of numbers (inclusive); ``choices: a | b`` lists the allowed
values of a string (or of each element of a list of strings).

A PARAMS file (YAML) overrides them for a whole book build::

    design:                 # design variable overrides, applied to every notebook
      Mmic: 12.0
    all:                    # parameters applied to every notebook that has them
      levels: 3
    notebooks:              # parameters of one notebook, by file stem
      ch2_model:
        configurations: [1, 4]

:func:`resolve_build_parameters` checks such a file against the notebooks' declarations and
the design model *before* anything is executed, and reports every problem at once, each
message naming the parameter, the value given and the allowed values.
"""

from __future__ import annotations

import ast
import io
import math
import re
import tokenize
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import nbformat
import yaml

#: Name of the parameter through which every chapter notebook receives the design overrides.
DESIGN_PARAMETER = "design_overrides"

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE_PATTERN = re.compile(rf"range:\s*({_NUMBER})\s*\.\.\s*({_NUMBER})")
_CHOICES_PATTERN = re.compile(r"choices:\s*(.+?)\s*(?:;|$)")


class BuildParameterError(ValueError):
    """A PARAMS file does not fit the notebooks or the design; ``messages`` lists every problem."""

    def __init__(self, messages: list[str]):
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))


@dataclass(frozen=True)
class NotebookParameter:
    """One parameter declared in a notebook's ``parameters`` cell.

    Attributes
    ----------
    name : str
        Variable name.
    default : Any
        Default value (a Python literal).
    comment : str
        Trailing comment of the assignment ('' if none).
    value_range : tuple of float, optional
        Inclusive (low, high) bounds declared with ``range: LO..HI``.
    choices : tuple of str, optional
        Allowed strings declared with ``choices: a | b``.
    """

    name: str
    default: Any
    comment: str = ""
    value_range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None

    @property
    def type_name(self) -> str:
        """Human-readable type of the default, e.g. ``int`` or ``list of int``."""
        return _describe_type(self.default)

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        text = self.type_name
        if self.value_range is not None:
            low, high = self.value_range
            text += f" in {_format_number(low)}..{_format_number(high)}"
            if isinstance(self.default, (list, tuple)):
                text += " (each element)"
        if self.choices is not None:
            text += " one of " + " | ".join(self.choices)
        return text


@dataclass
class BuildParameters:
    """Validated parameters of one book build.

    Attributes
    ----------
    design_overrides : dict
        Design variable name -> value, passed to every notebook as ``design_overrides``.
    design_defaults : dict
        Design variable name -> its value in the thesis design, for the overridden ones.
    notebooks : dict
        Notebook stem -> {parameter name -> value used}, defaults included.
    sources : dict
        Notebook stem -> {parameter name -> 'default' | 'all' | 'notebooks' | 'design'}.
    declarations : dict
        Notebook stem -> {parameter name -> :class:`NotebookParameter`}.
    params_file : Path, optional
        The PARAMS file these came from.
    """

    design_overrides: dict[str, Any] = field(default_factory=dict)
    design_defaults: dict[str, Any] = field(default_factory=dict)
    notebooks: dict[str, dict[str, Any]] = field(default_factory=dict)
    sources: dict[str, dict[str, str]] = field(default_factory=dict)
    declarations: dict[str, dict[str, NotebookParameter]] = field(default_factory=dict)
    params_file: Path | None = None

    def overrides(self, stem: str) -> dict[str, Any]:
        """Parameters of notebook ``stem`` that differ from its defaults (what papermill injects)."""
        return {
            name: value
            for name, value in self.notebooks[stem].items()
            if self.sources[stem][name] != "default"
        }


def _format_number(value: float) -> str:
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(float(value))


def _describe_type(value: Any) -> str:
    if value is None:
        return "any value"
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "number"
    if isinstance(value, str):
        return "str"
    if isinstance(value, (list, tuple)):
        element_types = {_describe_type(element) for element in value}
        if element_types == {"int", "number"}:
            element_types = {"number"}
        if len(element_types) == 1:
            return f"list of {element_types.pop()}"
        return "list"
    if isinstance(value, dict):
        return "mapping"
    return type(value).__name__


def _value_type(value: Any) -> str:
    """Name of the type of a value read from YAML (for error messages)."""
    return {dict: "mapping", list: "list", type(None): "null"}.get(type(value), type(value).__name__)


def _line_comments(source: str) -> dict[int, str]:
    """Map line number (1-based) -> comment text (without '#') of ``source``."""
    comments: dict[int, str] = {}
    try:
        for token in tokenize.generate_tokens(io.StringIO(source).readline):
            if token.type == tokenize.COMMENT:
                comments[token.start[0]] = token.string.lstrip("#").strip()
    except (tokenize.TokenError, IndentationError):
        pass
    return comments


def parse_parameters_source(source: str, where: str = "parameters cell") -> dict[str, NotebookParameter]:
    """Parse the source of a ``parameters`` cell.

    Parameters
    ----------
    source : str
        Python source: one assignment of a literal per parameter.
    where : str
        Used in error messages, e.g. the notebook path.

    Returns
    -------
    dict
        Parameter name -> :class:`NotebookParameter`, in source order.

    Raises
    ------
    ValueError
        If the cell is not valid Python, assigns something that is not a literal, or
        declares a malformed range.
    """
    try:
        tree = ast.parse(source)
    except SyntaxError as error:
        raise ValueError(f"{where}: the parameters cell is not valid Python: {error}") from error
    comments = _line_comments(source)
    parameters: dict[str, NotebookParameter] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            name, value_node = node.targets[0].id, node.value
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.value is not None:
            name, value_node = node.target.id, node.value
        else:
            raise ValueError(
                f"{where}: line {node.lineno}: the parameters cell may hold only assignments "
                "'name = literal  # comment'"
            )
        try:
            default = ast.literal_eval(value_node)
        except ValueError as error:
            raise ValueError(
                f"{where}: parameter '{name}' (line {node.lineno}) must have a literal default "
                "(number, string, list, dict, True/False/None) so that its type can be checked"
            ) from error
        comment = comments.get(node.end_lineno or node.lineno, "")
        value_range = None
        match = _RANGE_PATTERN.search(comment)
        if match:
            low, high = float(match.group(1)), float(match.group(2))
            if low > high:
                raise ValueError(f"{where}: parameter '{name}': range {low}..{high} is empty")
            value_range = (low, high)
        elif "range:" in comment:
            raise ValueError(f"{where}: parameter '{name}': cannot read the range in '# {comment}' (write 'range: LO..HI')")
        choices = None
        match = _CHOICES_PATTERN.search(comment)
        if match:
            choices = tuple(part.strip().strip("'\"") for part in match.group(1).split("|") if part.strip())
        parameters[name] = NotebookParameter(name, default, comment, value_range, choices)
    return parameters


def read_notebook_parameters(path: str | Path) -> dict[str, NotebookParameter]:
    """Read the parameters declared in the ``parameters`` cell of the notebook at ``path``.

    Raises
    ------
    ValueError
        If the notebook has no (or more than one) cell tagged ``parameters``, or the cell
        cannot be parsed (see :func:`parse_parameters_source`).
    """
    path = Path(path)
    notebook = nbformat.read(path, as_version=4)
    cells = [cell for cell in notebook.cells if "parameters" in cell.get("metadata", {}).get("tags", [])]
    if len(cells) != 1:
        raise ValueError(f"{path}: needs exactly one code cell tagged 'parameters', found {len(cells)}")
    return parse_parameters_source(cells[0].source, where=str(path))


class _ParamsLoader(yaml.SafeLoader):
    """YAML loader that also reads ``1.1e5`` (no dot or sign in the exponent) as a number."""


_ParamsLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def load_params_file(path: str | Path) -> dict[str, Any]:
    """Read a PARAMS YAML file (an empty file means no overrides).

    Raises
    ------
    BuildParameterError
        If the file is missing, is not valid YAML, or its top level is not a mapping.
    """
    path = Path(path)
    if not path.is_file():
        raise BuildParameterError([f"PARAMS file {path} does not exist"])
    try:
        document = yaml.load(path.read_text(encoding="utf-8"), Loader=_ParamsLoader)
    except yaml.YAMLError as error:
        raise BuildParameterError([f"PARAMS file {path} is not valid YAML: {error}"]) from error
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise BuildParameterError([f"PARAMS file {path}: the top level must be a mapping with keys design, all, notebooks"])
    return document


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _type_matches(default: Any, value: Any) -> bool:
    if default is None:
        return True
    if isinstance(default, bool):
        return isinstance(value, bool)
    if isinstance(default, int):
        return isinstance(value, int) and not isinstance(value, bool)
    if isinstance(default, float):
        return _is_number(value)
    if isinstance(default, str):
        return isinstance(value, str)
    if isinstance(default, (list, tuple)):
        return isinstance(value, (list, tuple))
    if isinstance(default, dict):
        return isinstance(value, dict)
    return isinstance(value, type(default))


def _element_template(default: list | tuple) -> Any:
    """Value whose type every list element must have (None if the default gives no type)."""
    if not default:
        return None
    if all(_is_number(element) for element in default) and any(isinstance(e, float) for e in default):
        return 0.0
    types = {type(element) for element in default}
    return default[0] if len(types) == 1 else None


def check_parameter_value(parameter: NotebookParameter, value: Any, where: str) -> tuple[Any, list[str]]:
    """Check ``value`` against the declaration of ``parameter``.

    Parameters
    ----------
    parameter : NotebookParameter
        The declaration (default, range, choices).
    value : Any
        The value read from the PARAMS file.
    where : str
        Where the value was given, e.g. ``notebooks.ch2_model.configurations``.

    Returns
    -------
    value : Any
        The value, with ints converted to float where the default is a float.
    errors : list of str
        One message per problem, each naming the parameter, the value and the allowed values.
    """
    allowed = parameter.allowed()
    if not _type_matches(parameter.default, value):
        return value, [f"{where} = {value!r}: wrong type ({_value_type(value)}); allowed: {allowed}"]
    if isinstance(parameter.default, (list, tuple)):
        template = _element_template(parameter.default)
        elements, errors = [], []
        for index, element in enumerate(value):
            element_parameter = NotebookParameter(
                parameter.name, template, parameter.comment, parameter.value_range, parameter.choices
            )
            checked, element_errors = _check_scalar(element_parameter, element, f"{where}[{index}]", allowed)
            elements.append(checked)
            errors += element_errors
        return elements, errors
    return _check_scalar(parameter, value, where, allowed)


def _check_scalar(parameter: NotebookParameter, value: Any, where: str, allowed: str) -> tuple[Any, list[str]]:
    if not _type_matches(parameter.default, value):
        return value, [f"{where} = {value!r}: wrong type ({_value_type(value)}); allowed: {allowed}"]
    checked = float(value) if isinstance(parameter.default, float) and isinstance(value, int) else value
    if parameter.value_range is not None:
        if not _is_number(value):
            return value, [f"{where} = {value!r}: not a number; allowed: {allowed}"]
        low, high = parameter.value_range
        if not (math.isfinite(value) and low <= value <= high):
            return value, [f"{where} = {value!r}: out of range; allowed: {allowed}"]
    if parameter.choices is not None and str(value) not in parameter.choices:
        return value, [f"{where} = {value!r}: not an allowed choice; allowed: {allowed}"]
    return checked, []


def validate_design_overrides(
    design: Any, load_design: Callable[[], Any] | None = None, where: str = "design"
) -> tuple[dict[str, Any], list[str]]:
    """Check design variable overrides with the design model before any notebook runs.

    Each variable is applied alone with ``load_design().with_values(name=value)`` (so that
    every bad variable is reported), then all together.

    Parameters
    ----------
    design : Any
        The ``design`` section of the PARAMS file (expected: mapping name -> number).
    load_design : callable, optional
        Returns the default design; defaults to ``microscope_support.load_design``.
    where : str
        Prefix of the error messages.

    Returns
    -------
    overrides : dict
        The overrides (empty if none).
    errors : list of str
        One message per problem, naming the variable, the value and the allowed range
        (as worded by the design model's ValueError/KeyError).
    """
    if design is None:
        return {}, []
    if not isinstance(design, dict):
        return {}, [f"{where} = {design!r}: must be a mapping of design variable name -> value"]
    if not design:
        return {}, []
    if load_design is None:
        try:
            from microscope_support import load_design
        except ImportError as error:
            return dict(design), [f"{where}: cannot check the design overrides: microscope_support is not importable ({error})"]
    errors = []
    base = load_design()
    for name, value in design.items():
        if not isinstance(name, str):
            errors.append(f"{where}: design variable name {name!r} is not a string")
            continue
        if not _is_number(value):
            errors.append(f"{where}.{name} = {value!r}: wrong type ({_value_type(value)}); allowed: a number")
            continue
        try:
            base.with_values(**{name: value})
        except (ValueError, KeyError, TypeError) as error:
            errors.append(f"{where}.{name} = {value!r}: {_error_text(error)}")
    if not errors:
        try:
            base.with_values(**design)
        except (ValueError, KeyError, TypeError) as error:
            errors.append(f"{where} (all overrides together) = {design!r}: {_error_text(error)}")
    return dict(design), errors


def design_defaults(names: list[str], load_design: Callable[[], Any] | None = None) -> dict[str, Any]:
    """Values of the design variables ``names`` in the default design (empty if unavailable)."""
    if not names:
        return {}
    try:
        if load_design is None:
            from microscope_support import load_design
        base = load_design()
        return {name: base[name] for name in names}
    except (ImportError, KeyError, TypeError, ValueError):
        return {}


def _error_text(error: BaseException) -> str:
    if isinstance(error, KeyError) and error.args:
        return f"unknown design variable: {error.args[0]}"
    return str(error)


_TOP_LEVEL_KEYS = ("design", "all", "notebooks")


def resolve_build_parameters(
    document: Mapping[str, Any],
    declarations: Mapping[str, Mapping[str, NotebookParameter]],
    load_design: Callable[[], Any] | None = None,
    params_file: Path | None = None,
) -> BuildParameters:
    """Validate a PARAMS document and compute the parameters every notebook will run with.

    Parameters
    ----------
    document : mapping
        Parsed PARAMS file (see :func:`load_params_file`); ``{}`` for the defaults.
    declarations : mapping
        Notebook stem -> its declared parameters (:func:`read_notebook_parameters`).
    load_design : callable, optional
        Returns the default design (see :func:`validate_design_overrides`).
    params_file : Path, optional
        Recorded in the result for the build-parameters page.

    Returns
    -------
    BuildParameters

    Raises
    ------
    BuildParameterError
        Listing every problem: unknown top-level key, notebook or parameter name; wrong
        type; value out of the declared range; bad design variable or value; a notebook
        without a ``design_overrides`` parameter.
    """
    errors: list[str] = []
    for key in document:
        if key not in _TOP_LEVEL_KEYS:
            errors.append(f"unknown top-level key {key!r} = {document[key]!r}; allowed keys: {', '.join(_TOP_LEVEL_KEYS)}")
    for stem, declared in declarations.items():
        if DESIGN_PARAMETER not in declared:
            errors.append(f"notebook {stem}: its parameters cell must declare '{DESIGN_PARAMETER} = {{}}'")

    design_overrides, design_errors = validate_design_overrides(document.get("design"), load_design)
    errors += design_errors

    result = BuildParameters(design_overrides=design_overrides, params_file=params_file)
    if not design_errors:
        result.design_defaults = design_defaults(list(design_overrides), load_design)
    for stem, declared in declarations.items():
        result.declarations[stem] = dict(declared)
        result.notebooks[stem] = {name: parameter.default for name, parameter in declared.items()}
        result.sources[stem] = {name: "default" for name in declared}
        if design_overrides and DESIGN_PARAMETER in declared:
            result.notebooks[stem][DESIGN_PARAMETER] = dict(design_overrides)
            result.sources[stem][DESIGN_PARAMETER] = "design"

    def apply(stem: str, name: str, value: Any, source: str, where: str) -> None:
        checked, value_errors = check_parameter_value(declarations[stem][name], value, where)
        errors.extend(value_errors)
        result.notebooks[stem][name] = checked
        result.sources[stem][name] = source

    shared = document.get("all") or {}
    if not isinstance(shared, dict):
        errors.append(f"all = {shared!r}: must be a mapping of parameter name -> value")
        shared = {}
    for name, value in shared.items():
        where = f"all.{name}"
        if name == DESIGN_PARAMETER:
            errors.append(f"{where}: set design variables under 'design:', not as a notebook parameter")
            continue
        having = [stem for stem, declared in declarations.items() if name in declared]
        if not having:
            known = sorted({n for declared in declarations.values() for n in declared} - {DESIGN_PARAMETER})
            errors.append(f"{where} = {value!r}: unknown parameter, no notebook declares it; known parameters: {', '.join(known)}")
        for stem in having:
            apply(stem, name, value, "all", f"{where} (in {stem})")

    per_notebook = document.get("notebooks") or {}
    if not isinstance(per_notebook, dict):
        errors.append(f"notebooks = {per_notebook!r}: must be a mapping of notebook name -> parameters")
        per_notebook = {}
    for stem, values in per_notebook.items():
        if stem not in declarations:
            errors.append(f"notebooks.{stem}: unknown notebook; notebooks of the book: {', '.join(declarations)}")
            continue
        if not isinstance(values, dict):
            errors.append(f"notebooks.{stem} = {values!r}: must be a mapping of parameter name -> value")
            continue
        for name, value in values.items():
            where = f"notebooks.{stem}.{name}"
            if name == DESIGN_PARAMETER:
                errors.append(f"{where}: set design variables under 'design:', not per notebook")
            elif name not in declarations[stem]:
                known = [n for n in declarations[stem] if n != DESIGN_PARAMETER]
                errors.append(f"{where} = {value!r}: unknown parameter of {stem}; its parameters: {', '.join(known) or '(none)'}")
            else:
                apply(stem, name, value, "notebooks", where)

    if errors:
        raise BuildParameterError(errors)
    return result
