"""Parameters of the chapter notebooks and validation of a build-parameters (PARAMS) file.

A chapter notebook declares its parameters in one code cell tagged ``parameters``
(papermill's convention). Each parameter is one assignment of a Python literal, annotated
with its type (which ``papermill --help-notebook`` shows), with an optional trailing comment
that may declare the allowed values::

    design_overrides: dict = {}        # design variable name -> value
    configurations: list[int] = [1, 4] # configurations to simulate; range: 1..6
    levels: int = 5                    # levels per design variable; range: 2..21
    method: str = "modal"              # choices: modal | time
    samples: int = 256                 # base sample; range: 8..4096; power of 2

The type of a parameter is the type of its default (the annotation, when given, must agree
with it). ``range: LO..HI`` bounds a number, or each element of a list of numbers
(inclusive); ``choices: a | b`` lists the allowed values of a string (or of each element of
a list of strings); ``power of 2`` asks for an integer power of two (a Sobol sample size).
A plain ``name = literal  # comment`` is read too.

A PARAMS file (YAML) overrides them for a whole book build::

    preset: smoke           # a preset of microscope_support.book.presets, for every notebook
    design:                 # design variable overrides, applied to every notebook
      Mmic: 12.0
    all:                    # parameters applied to every notebook that has them
      levels: 3
    notebooks:              # parameters of one notebook, by file stem
      ch2_model:
        preset: smoke       # a preset for this notebook only
        configurations: [1, 4]

Later sources win: the defaults, the top-level preset, a notebook's preset, ``all``, then
the notebook's own values. A key given twice in the file is an error (naming the key and
its lines), not "the last one wins".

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
from typing import Any
from collections.abc import Callable, Mapping

import nbformat
import yaml

__all__ = [
    "DESIGN_PARAMETER",
    "BuildParameterError",
    "NotebookParameter",
    "BuildParameters",
    "parse_parameters_source",
    "read_notebook_parameters",
    "DuplicateKeyError",
    "load_params_file",
    "check_parameter_value",
    "validate_design_overrides",
    "design_problems",
    "design_defaults",
    "PRESET_KEY",
    "resolve_build_parameters",
    "check_design",
    "PAPERMILL_NAMES",
    "NotebookParameterError",
    "check_cell_source",
    "chapter_notebook",
    "check_notebook_parameters",
    "insert_check_cell",
    "main",
]

#: Name of the parameter through which every chapter notebook receives the design overrides.
DESIGN_PARAMETER = "design_overrides"

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE_PATTERN = re.compile(rf"range:\s*({_NUMBER})\s*\.\.\s*({_NUMBER})")
_CHOICES_PATTERN = re.compile(r"choices:\s*(.+?)\s*(?:;|$)")
_POWER_OF_TWO_PATTERN = re.compile(r"\bpower of (?:2|two)\b", re.IGNORECASE)
#: Annotation (base name) -> the Python types a default of that annotation may have.
_ANNOTATION_TYPES: dict[str, tuple[type, ...]] = {
    "int": (int,),
    "float": (float, int),
    "str": (str,),
    "bool": (bool,),
    "list": (list, tuple),
    "tuple": (tuple, list),
    "dict": (dict,),
}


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
    power_of_two : bool
        Declared with ``power of 2``: the value (or each element) must be 2**k, k >= 0.
    annotation : str, optional
        The annotation of the assignment (``"int"``, ``"list[int]"``), if any.
    """

    name: str
    default: Any
    comment: str = ""
    value_range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    power_of_two: bool = False
    annotation: str | None = None

    @property
    def type_name(self) -> str:
        """Human-readable type, e.g. ``int`` or ``list of int`` (from the annotation if the
        default gives no element type, as an empty list does)."""
        described = _describe_type(self.default)
        if self.annotation and described in ("list", "mapping", "any value"):
            match = re.fullmatch(r"(?:list|tuple)\[(\w+)\]", self.annotation.replace(" ", ""))
            if match:
                element = {"float": "number"}.get(match.group(1), match.group(1))
                return f"list of {element}"
        return described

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
        if self.power_of_two:
            text += ", a power of 2"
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
        Notebook stem -> {parameter name -> 'default' | 'preset' | 'all' | 'notebooks' | 'design'}.
    declarations : dict
        Notebook stem -> {parameter name -> :class:`NotebookParameter`}.
    params_file : Path, optional
        The PARAMS file these came from.
    design_warnings : list of str
        Design variables outside their practical range (thesis section 4.3): the build
        goes on, and the build-parameters page lists them.
    """

    design_overrides: dict[str, Any] = field(default_factory=dict)
    design_defaults: dict[str, Any] = field(default_factory=dict)
    notebooks: dict[str, dict[str, Any]] = field(default_factory=dict)
    sources: dict[str, dict[str, str]] = field(default_factory=dict)
    declarations: dict[str, dict[str, NotebookParameter]] = field(default_factory=dict)
    params_file: Path | None = None
    design_warnings: list[str] = field(default_factory=list)

    def overrides(self, stem: str) -> dict[str, Any]:
        """Parameters of notebook ``stem`` that differ from its defaults (what papermill injects)."""
        return {name: value for name, value in self.notebooks[stem].items() if self.sources[stem][name] != "default"}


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
        annotation = None
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            name, value_node = node.targets[0].id, node.value
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.value is not None:
            name, value_node = node.target.id, node.value
            annotation = ast.unparse(node.annotation)
        else:
            raise ValueError(
                f"{where}: line {node.lineno}: the parameters cell may hold only assignments "
                "'name: type = literal  # comment'"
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
            raise ValueError(
                f"{where}: parameter '{name}': cannot read the range in '# {comment}' (write 'range: LO..HI')"
            )
        choices = None
        match = _CHOICES_PATTERN.search(comment)
        if match:
            choices = tuple(part.strip().strip("'\"") for part in match.group(1).split("|") if part.strip())
        if annotation is not None:
            base = annotation.split("[", 1)[0].strip()
            allowed_types = _ANNOTATION_TYPES.get(base)
            if (
                allowed_types is not None
                and default is not None
                and not (isinstance(default, allowed_types) and (base == "bool" or not isinstance(default, bool)))
            ):
                raise ValueError(
                    f"{where}: parameter '{name}' (line {node.lineno}): its annotation {annotation} "
                    f"does not match its default {default!r}"
                )
        power_of_two = bool(_POWER_OF_TWO_PATTERN.search(comment))
        parameters[name] = NotebookParameter(name, default, comment, value_range, choices, power_of_two, annotation)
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


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A YAML mapping gives the same key twice (the loader refuses it: no "last one wins")."""


class _ParamsLoader(yaml.SafeLoader):
    """YAML loader that also reads ``1.1e5`` (no dot or sign in the exponent) as a number,
    and refuses a mapping that gives a key twice (:class:`DuplicateKeyError`)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            first_line: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    continue  # the base class reports an unhashable key
                line = key_node.start_mark.line + 1
                if key in first_line:
                    raise DuplicateKeyError(
                        f"while reading a mapping (line {node.start_mark.line + 1})",
                        None,
                        f"duplicate key {key!r} at line {line} (first given at line {first_line[key]}); "
                        "give each key once",
                        key_node.start_mark,
                    )
                first_line[key] = line
        return super().construct_mapping(node, deep=deep)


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
        If the file is missing, is not valid YAML, gives a key twice, or its top level is
        not a mapping.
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
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise BuildParameterError(
            [f"PARAMS file {path}: the top level must be a mapping with keys {', '.join(_TOP_LEVEL_KEYS)}"]
        )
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
        if template is None and parameter.annotation:  # an empty default: the annotation gives the type
            match = re.fullmatch(r"(?:list|tuple)\[(int|float|str|bool)\]", parameter.annotation.replace(" ", ""))
            template = {"int": 0, "float": 0.0, "str": "", "bool": False}[match.group(1)] if match else None
        elements, errors = [], []
        for index, element in enumerate(value):
            element_parameter = NotebookParameter(
                parameter.name,
                template,
                parameter.comment,
                parameter.value_range,
                parameter.choices,
                parameter.power_of_two,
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
    if parameter.power_of_two and not (
        isinstance(value, int) and not isinstance(value, bool) and value > 0 and value & (value - 1) == 0
    ):
        return value, [f"{where} = {value!r}: not a power of 2; allowed: {allowed}"]
    return checked, []


def _design_number(value: Any) -> float | None:
    """``value`` as a design value: a number, or a string holding one (as
    :class:`~microscope_support.Design` takes it); None for anything else (booleans too)."""
    if isinstance(value, bool):
        return None
    if _is_number(value):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value.strip().replace("_", ""))
        except ValueError:
            return None
    return None


def validate_design_overrides(
    design: Any, load_design: Callable[[], Any] | None = None, where: str = "design"
) -> tuple[dict[str, Any], list[str]]:
    """Check design variable overrides with the design model before any notebook runs.

    Each variable is applied alone with ``load_design().with_values(name=value)`` (so that
    every bad variable is reported), then all together. A value may be a number or a
    string holding one (``"1.1e5"``), exactly as :meth:`Design.with_values` takes it; it is
    returned as a float. Booleans are refused.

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
        The overrides (empty if none), values as floats.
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
            return dict(design), [
                f"{where}: cannot check the design overrides: microscope_support is not importable ({error})"
            ]
    errors = []
    base = load_design()
    numbers: dict[str, Any] = {}
    for name, value in design.items():
        if not isinstance(name, str):
            errors.append(f"{where}: design variable name {name!r} is not a string")
            continue
        number = _design_number(value)
        if number is None:
            errors.append(
                f"{where}.{name} = {value!r}: wrong type ({_value_type(value)}); allowed: a number"
                + (" (booleans are not taken as 0/1)" if isinstance(value, bool) else "")
            )
            continue
        numbers[name] = number
    checked: dict[str, Any] = {}
    try:
        # Together first: variables that constrain each other (the principal inertias of
        # one link) may be valid together though one of them alone is not.
        base.with_values(**numbers)
        together = None
    except (ValueError, KeyError, TypeError) as error:
        together = error
    if together is None:
        checked = dict(numbers)
    else:
        # Name every bad variable (alongside any wrong types found above), each alone.
        for name, number in numbers.items():
            try:
                base.with_values(**{name: number})
            except (ValueError, KeyError, TypeError) as error:
                errors.append(f"{where}.{name} = {design[name]!r}: {_error_text(error)}")
        if not errors:  # only the combination is bad
            errors.append(f"{where} (all overrides together) = {design!r}: {_error_text(together)}")
    return (checked if not errors else dict(design)), errors


def design_problems(design: Any, configurations: tuple[int, ...] | None = None) -> list[str]:
    """Why the model cannot answer for ``design``: the library's validity check
    (:func:`microscope_support.validity.design_problems`; the book holds none of it)."""
    from microscope_support.validity import design_problems as library_design_problems

    return library_design_problems(design, configurations)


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


_TOP_LEVEL_KEYS = ("preset", "design", "all", "notebooks")

#: The key of a PARAMS file (top level or per notebook) that names a preset.
PRESET_KEY = "preset"


def _did_you_mean(name: str, known: list[str]) -> str:
    """``"; did you mean 'x'?"`` for the names of ``known`` close to ``name`` ('' if none)."""
    import difflib

    same_but_case = [candidate for candidate in known if candidate.casefold() == name.casefold()]
    close = list(dict.fromkeys(same_but_case + difflib.get_close_matches(name, known, n=3, cutoff=0.6)))[:3]
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""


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
        Listing every problem: unknown top-level key, preset, notebook or parameter name;
        wrong type; value out of the declared range; bad design variable or value; a
        notebook without a ``design_overrides`` parameter.
    """
    errors: list[str] = []
    for key in document:
        if key not in _TOP_LEVEL_KEYS:
            errors.append(
                f"unknown top-level key {key!r} = {document[key]!r}{_did_you_mean(str(key), list(_TOP_LEVEL_KEYS))}; "
                f"allowed keys: {', '.join(_TOP_LEVEL_KEYS)}"
            )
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

    def apply_preset(preset: Any, stems: list[str], where: str) -> None:
        from microscope_support.book import presets

        if not isinstance(preset, str) or preset not in presets.PRESETS:
            errors.append(
                f"{where} = {preset!r}: unknown preset{_did_you_mean(str(preset), list(presets.preset_names()))}; "
                f"allowed: {' | '.join(presets.preset_names())}"
            )
            return
        for stem in stems:
            for name, value in presets.preset_parameters(preset, stem).items():
                if name not in declarations[stem]:
                    errors.append(f"{where} = {preset!r}: the preset sets {name!r}, which {stem} does not declare")
                    continue
                apply(stem, name, value, "preset", f"{where} ({preset}: {stem}.{name})")

    if document.get(PRESET_KEY) is not None:
        apply_preset(document[PRESET_KEY], list(declarations), PRESET_KEY)
    per_notebook_presets = document.get("notebooks")
    if isinstance(per_notebook_presets, dict):
        for stem, values in per_notebook_presets.items():
            if stem in declarations and isinstance(values, dict) and values.get(PRESET_KEY) is not None:
                apply_preset(values[PRESET_KEY], [stem], f"notebooks.{stem}.{PRESET_KEY}")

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
            errors.append(
                f"{where} = {value!r}: unknown parameter, no notebook declares it{_did_you_mean(name, known)}; "
                f"known parameters: {', '.join(known)}"
            )
        for stem in having:
            apply(stem, name, value, "all", f"{where} (in {stem})")

    per_notebook = document.get("notebooks") or {}
    if not isinstance(per_notebook, dict):
        errors.append(f"notebooks = {per_notebook!r}: must be a mapping of notebook name -> parameters")
        per_notebook = {}
    for stem, values in per_notebook.items():
        if stem not in declarations:
            errors.append(
                f"notebooks.{stem}: unknown notebook{_did_you_mean(str(stem), list(declarations))}; "
                f"notebooks of the book: {', '.join(declarations)}"
            )
            continue
        if not isinstance(values, dict):
            errors.append(f"notebooks.{stem} = {values!r}: must be a mapping of parameter name -> value")
            continue
        for name, value in values.items():
            where = f"notebooks.{stem}.{name}"
            if name == PRESET_KEY and name not in declarations[stem]:
                continue  # applied above, before every explicit value
            if name == DESIGN_PARAMETER:
                errors.append(f"{where}: set design variables under 'design:', not per notebook")
            elif name not in declarations[stem]:
                known = [n for n in declarations[stem] if n != DESIGN_PARAMETER]
                errors.append(
                    f"{where} = {value!r}: unknown parameter of {stem}{_did_you_mean(name, known)}; "
                    f"its parameters: {', '.join(known) or '(none)'}"
                )
            else:
                apply(stem, name, value, "notebooks", where)

    if design_overrides and not design_errors and load_design is None:
        readings = sorted({str(values.get("reading", "literal")) for values in result.notebooks.values()})
        problems, warnings_found = check_design(design_overrides, readings)
        errors += [f"design: {problem}" for problem in problems]
        result.design_warnings = warnings_found

    if errors:
        raise BuildParameterError(errors)
    return result


def check_design(
    overrides: Mapping[str, Any], readings: list[str] | tuple[str, ...] = ("literal",)
) -> tuple[list[str], list[str]]:
    """The design check of a build: (problems, warnings) of the design ``overrides``.

    ``problems`` are :func:`design_problems` of ``load_design(reading).with_values(overrides)``
    for every reading the chapters use (each message says which reading if they differ);
    ``warnings`` the variables outside their practical range (thesis section 4.3).
    """
    from microscope_support import load_design
    from microscope_support.design import READINGS

    problems: list[str] = []
    warnings_found: list[str] = []
    for reading in readings:
        if reading not in READINGS:
            continue  # the reading parameter itself is checked as a choice
        design = load_design(reading).with_values(**dict(overrides))
        prefix = f"(reading {reading!r}) " if len(readings) > 1 else ""
        problems += [prefix + problem for problem in design_problems(design) if prefix + problem not in problems]
        for message in design.practical_range_problems(list(overrides)):
            if message not in warnings_found:
                warnings_found.append(message)
    return problems, warnings_found


# --------------------------------------------------------------------------------------
# The same validation inside a chapter notebook (papermill -p / -y run on its own)
# --------------------------------------------------------------------------------------

#: Names papermill itself may inject (``papermill --inject-paths`` and friends).
PAPERMILL_NAMES = ("PAPERMILL_INPUT_PATH", "PAPERMILL_OUTPUT_PATH")

#: First line of the cell papermill injects (``# Parameters``).
_INJECTED_MARKER = "# Parameters"


class NotebookParameterError(BuildParameterError):
    """Parameters given to one chapter notebook (papermill ``-p``/``-y``) do not fit its
    ``parameters`` cell or the design model; ``messages`` lists every problem."""

    def __init__(self, stem: str, messages: list[str]):
        self.stem = stem
        super().__init__(messages)

    def __str__(self) -> str:
        lines = "\n".join(f"  - {message}" for message in self.messages)
        return f"bad parameters for chapter {self.stem}; nothing was computed:\n{lines}"


def check_cell_source(stem: str) -> str:
    """Source of the check cell of chapter ``stem`` (see :func:`insert_check_cell`)."""
    return (
        "from microscope_support.book.parameters import check_notebook_parameters\n"
        f'check_notebook_parameters("{stem}", globals())'
    )


def _history_cells(namespace: Mapping[str, Any]) -> list[str]:
    """The sources executed so far in the kernel (IPython's input history), oldest first."""
    history = namespace.get("In") or namespace.get("_ih") or []
    return [source for source in history if isinstance(source, str) and source.strip()]


def chapter_notebook(stem: str) -> Path:
    """The stored notebook of chapter ``stem``: ``notebooks/<stem>.ipynb`` of the checkout,
    else the copy installed with the package (``microscope_support/notebooks``).

    Raises
    ------
    ValueError
        If no chapter ``stem`` exists (the message lists the chapters found).
    """
    from importlib import resources

    folders = []
    checkout = Path(__file__).resolve().parents[3] / "notebooks"
    if checkout.is_dir():
        folders.append(checkout)
    try:
        installed = resources.files("microscope_support").joinpath("notebooks")
        if installed.is_dir():
            folders.append(Path(str(installed)))
    except (ModuleNotFoundError, TypeError):  # pragma: no cover
        pass
    for folder in folders:
        if (folder / f"{stem}.ipynb").is_file():
            return folder / f"{stem}.ipynb"
    known = sorted({path.stem for folder in folders for path in folder.glob("ch*.ipynb")})
    raise ValueError(
        f"chapter {stem!r} is not one of {known or '(no chapter notebooks found)'}{_did_you_mean(stem, known)}"
    )


def _declaration_and_injected(
    stem: str, namespace: Mapping[str, Any]
) -> tuple[dict[str, NotebookParameter], dict[str, Any]]:
    """(declared parameters, {name: value} injected by papermill) of a running notebook."""
    declared: dict[str, NotebookParameter] | None = None
    injected_names: list[str] = []
    for source in _history_cells(namespace):
        if source.lstrip().startswith(_INJECTED_MARKER) and declared is not None:
            try:
                tree = ast.parse(source)
            except SyntaxError:
                continue
            for node in tree.body:
                if isinstance(node, ast.Assign):
                    injected_names += [target.id for target in node.targets if isinstance(target, ast.Name)]
        elif declared is None and "check_notebook_parameters" not in source:
            try:
                parsed = parse_parameters_source(source, where=f"chapter {stem}")
            except ValueError:
                continue
            if DESIGN_PARAMETER in parsed:
                declared = parsed
        elif "check_notebook_parameters" in source:
            break
    if declared is None:  # not run in IPython (or history off): the stored notebook declares them
        declared = read_notebook_parameters(chapter_notebook(stem))
    injected = {name: namespace[name] for name in dict.fromkeys(injected_names) if name in namespace}
    return declared, injected


def _parse_string_value(parameter: NotebookParameter, value: Any) -> Any:
    """A list/dict/bool/number given as a string (``-p configurations "[1, 4]"``) parsed as YAML,
    if the declared type is not a string; the value itself otherwise."""
    if not isinstance(value, str) or isinstance(parameter.default, str) or parameter.default is None:
        return value
    try:
        parsed = yaml.load(value, Loader=_ParamsLoader)
    except yaml.YAMLError:
        return value
    return parsed if _type_matches(parameter.default, parsed) else value


def check_notebook_parameters(stem: str, namespace: dict[str, Any]) -> dict[str, Any]:
    """Validate the parameters of a running chapter notebook, as the book build does.

    Called in the cell right after papermill's injected cell::

        from microscope_support.book.parameters import check_notebook_parameters
        check_notebook_parameters("ch2_model", globals())

    so that ``papermill notebooks/ch2_model.ipynb out.ipynb -p ...`` (or ``-y``) stops at
    once, before any work, with the message the build would give. It checks:

    - names: every name papermill injected must be declared in the chapter's
      ``parameters`` cell (or be one of :data:`PAPERMILL_NAMES`); an unknown name is
      named with the closest declared ones ("did you mean");
    - values: type, range and choices of every parameter (:func:`check_parameter_value`);
      a list, mapping, number or boolean given as a string (``-p configurations "[1, 4]"``)
      is parsed as YAML first; an int where the default is a float becomes a float;
    - ``design_overrides``: known names, numbers (or numeric strings) inside the allowed
      ranges, and a design the book can analyse (:func:`design_problems`).

    The checked values are written back into ``namespace``. Design overrides outside their
    practical range are named here, once (printed in this cell's output, which the book
    hides); after the check the notebook silences
    :class:`~microscope_support.design.PracticalRangeWarning` (the chapters' studies leave
    the practical range on purpose, and the build-parameters page lists the overrides
    outside it), so no warning reaches a chapter's page.

    Parameters
    ----------
    stem : str
        The chapter (``"ch2_model"``, ...).
    namespace : dict
        The notebook's ``globals()``.

    Returns
    -------
    dict
        The checked parameters, name -> value.

    Raises
    ------
    NotebookParameterError
        Listing every problem, each naming the parameter, the value and the allowed values.
    """
    import warnings

    declared, injected = _declaration_and_injected(stem, namespace)
    errors: list[str] = []
    known = [name for name in declared if name != DESIGN_PARAMETER]
    for name, value in injected.items():
        if name not in declared and name not in PAPERMILL_NAMES:
            errors.append(
                f"{name} = {value!r}: unknown parameter of {stem}{_did_you_mean(name, known + [DESIGN_PARAMETER])}; "
                f"its parameters: {', '.join(known) or '(none)'} and {DESIGN_PARAMETER}"
            )
    checked: dict[str, Any] = {}
    for name, parameter in declared.items():
        if name not in namespace:
            errors.append(f"{name}: declared in the parameters cell of {stem} but not defined")
            continue
        value = namespace[name]
        if name == DESIGN_PARAMETER:
            value = _parse_string_value(parameter, value)
            overrides, design_errors = validate_design_overrides(value, where=DESIGN_PARAMETER)
            errors += design_errors
            checked[name] = overrides if not design_errors else value
            continue
        value = _parse_string_value(parameter, value)
        value, value_errors = check_parameter_value(parameter, value, name)
        errors += value_errors
        checked[name] = value
    if not errors and checked.get(DESIGN_PARAMETER):
        reading = checked.get("reading", "literal")
        problems, practical = check_design(checked[DESIGN_PARAMETER], [str(reading)])
        errors += [f"{DESIGN_PARAMETER}: {problem}" for problem in problems]
        if practical and not errors:  # said once, here (a hidden cell), not on the chapter's page
            for message in practical:
                print(f"Warning: {message}")
    if errors:
        raise NotebookParameterError(stem, errors)
    namespace.update(checked)
    # The chapters explore designs beyond the practical range on purpose (the studies of
    # section 4.1): no warning in the book's pages; the reader's own overrides outside the
    # range were warned about above and are listed on the build-parameters page.
    from microscope_support.design import PracticalRangeWarning

    warnings.filterwarnings("ignore", category=PracticalRangeWarning)
    return checked


def insert_check_cell(path: str | Path, stem: str | None = None) -> bool:
    """Put the check cell (:func:`check_cell_source`) right after the ``parameters`` cell
    of the notebook at ``path``, tagged ``remove-cell``; papermill injects its cell between
    the two. Replaces an existing check cell. Returns whether the file changed.

    Parameters
    ----------
    path : path
        The notebook (edited in place with nbformat; nbformat 4.5 with cell ids).
    stem : str, optional
        The chapter name the cell passes; default the file stem.
    """
    path = Path(path)
    stem = stem or path.stem
    notebook = nbformat.read(path, as_version=4)
    indices = [i for i, cell in enumerate(notebook.cells) if "parameters" in cell.get("metadata", {}).get("tags", [])]
    if len(indices) != 1:
        raise ValueError(f"{path}: needs exactly one code cell tagged 'parameters', found {len(indices)}")
    source = check_cell_source(stem)
    existing = [
        i
        for i, cell in enumerate(notebook.cells)
        if cell.cell_type == "code" and "check_notebook_parameters(" in cell.source
    ]
    position = indices[0] + 1
    if (
        existing == [position]
        and notebook.cells[position].source == source
        and "remove-cell" in notebook.cells[position].metadata.get("tags", [])
    ):
        return False
    for index in reversed(existing):
        del notebook.cells[index]
    cell = nbformat.v4.new_code_cell(source, metadata={"tags": ["remove-cell"]})
    notebook.cells.insert(position, cell)
    notebook.nbformat, notebook.nbformat_minor = 4, max(5, notebook.get("nbformat_minor", 5))
    nbformat.validate(notebook)
    nbformat.write(notebook, path)
    return True


def main(argv: list[str] | None = None) -> int:
    """``python -m microscope_support.book.parameters insert-check-cell NOTEBOOK...``"""
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m microscope_support.book.parameters",
        description="Maintenance of the chapter notebooks' parameter checks.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    insert = commands.add_parser("insert-check-cell", help="put check_notebook_parameters after the parameters cell")
    insert.add_argument("notebooks", nargs="+", type=Path)
    args = parser.parse_args(argv)
    for path in args.notebooks:
        changed = insert_check_cell(path)
        print(f"{path}: {'check cell inserted' if changed else 'already has the check cell'}")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
