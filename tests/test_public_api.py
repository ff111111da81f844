"""Habits of a maintained library (issue 16, part 5): every public module says what it
exports (``__all__``, every name in it defined), and every public function, method and
class in an ``__all__`` documents each parameter of its signature in a numpydoc
"Parameters" section (parsed with numpydoc's own parser, so a misspelt section or a
parameter named wrongly fails).

A public module is a ``.py`` file under src/microscope_support none of whose path parts
starts with an underscore (``__init__.py`` counts: it is its package's module;
``__main__.py`` does not: it is the ``python -m`` entry, not an importable API).
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import warnings
from pathlib import Path

import pytest
from numpydoc.docscrape import NumpyDocString

PACKAGE_ROOT = Path(__file__).resolve().parents[1] / "src" / "microscope_support"


def public_modules() -> list[str]:
    names = []
    for path in sorted(PACKAGE_ROOT.rglob("*.py")):
        parts = path.relative_to(PACKAGE_ROOT.parent).with_suffix("").parts
        if any(part.startswith("_") and part != "__init__" for part in parts):
            continue
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


MODULES = public_modules()


def declares_all(path: Path) -> bool:
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        targets = (
            node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        )
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return True
    return False


def module_path(name: str) -> Path:
    relative = Path(*name.split("."))
    package = PACKAGE_ROOT.parent / relative / "__init__.py"
    return package if package.exists() else (PACKAGE_ROOT.parent / relative).with_suffix(".py")


def import_module(name: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return importlib.import_module(name)


def test_the_package_has_its_public_modules():
    assert len(MODULES) > 60 and "microscope_support.dynamics.evaluation" in MODULES


def test_every_public_module_declares_all():
    missing = [name for name in MODULES if not declares_all(module_path(name))]
    assert not missing, f"public modules without __all__: {missing}"


@pytest.mark.parametrize("name", MODULES)
def test_every_name_in_all_exists(name):
    module = import_module(name)
    exported = getattr(module, "__all__", None)
    assert isinstance(exported, (list, tuple)), f"{name}.__all__ must be a list"
    assert len(set(exported)) == len(exported), f"{name}.__all__ repeats a name"
    absent = [item for item in exported if not hasattr(module, item)]
    assert not absent, f"{name}.__all__ names what the module does not define: {absent}"


# --------------------------------------------------------------------------- parameters


def signature_parameters(function) -> list[str]:
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):  # a builtin without a signature
        return []
    names = []
    for parameter in signature.parameters.values():
        if parameter.name in ("self", "cls") or parameter.name.startswith("_"):
            continue  # private fields of a dataclass are not its API
        names.append(parameter.name)
    return names


def documented_parameters(docstring: str | None, sections=("Parameters", "Other Parameters")) -> set[str]:
    if not docstring:
        return set()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpydoc warns of unknown sections
        parsed = NumpyDocString(inspect.cleandoc(docstring))
    names = set()
    for section in sections:
        for entry in parsed[section]:
            for item in entry.name.split(","):
                names.add(item.strip().lstrip("*"))
    return names


def undocumented(function, extra: set[str] = frozenset()) -> list[str]:
    wanted = signature_parameters(function)
    have = documented_parameters(inspect.getdoc(function)) | extra
    return [name for name in wanted if name not in have]


def own_callables(module):
    """(qualified name, function, names documented elsewhere) for each function and class
    this module exports and defines, and each public method of those classes."""
    for item in module.__all__:
        obj = getattr(module, item)
        if getattr(obj, "__module__", None) != module.__name__:
            continue  # a re-export: checked where it is defined
        if inspect.isfunction(obj):
            yield item, obj, set()
        elif inspect.isclass(obj):
            if issubclass(obj, BaseException):
                continue  # exceptions take a message
            class_doc = inspect.getdoc(obj) or ""
            if obj.__init__ is not object.__init__ or dataclasses.is_dataclass(obj):
                # A class's constructor may be documented in the class docstring (Parameters,
                # or Attributes for a dataclass whose fields are its parameters) or in __init__.
                documented = documented_parameters(class_doc, ("Parameters", "Other Parameters", "Attributes"))
                init = obj.__init__ if "__init__" in vars(obj) else None
                if init is not None and init.__doc__:
                    documented |= documented_parameters(init.__doc__)
                missing = [p for p in signature_parameters(obj) if p not in documented]
                yield f"{item}()", missing, None
            for attribute, member in vars(obj).items():
                if attribute.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if inspect.isfunction(member):
                    yield f"{item}.{attribute}", member, set()


# Modules whose docstrings are not yet complete, and why they were left for now. The test is
# an expected failure for them (strict: once a module is complete the test says so, and it
# must leave this list). Every other public module is checked.
NOT_YET_DOCUMENTED: dict[str, str] = {}


def test_the_not_yet_list_names_real_modules():
    assert set(NOT_YET_DOCUMENTED) <= set(MODULES)


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(m, marks=pytest.mark.xfail(strict=True, reason=f"not yet documented: {NOT_YET_DOCUMENTED[m]}"))
        if m in NOT_YET_DOCUMENTED
        else m
        for m in MODULES
    ],
)
def test_every_exported_callable_documents_its_parameters(name):
    module = import_module(name)
    problems = []
    for qualified, function, extra in own_callables(module):
        missing = function if extra is None else undocumented(function, extra)
        if missing:
            problems.append(f"{qualified}: {', '.join(missing)}")
    assert not problems, f"{name}: parameters without a numpydoc 'Parameters' entry:\n" + "\n".join(problems)


def test_the_parameter_check_can_fail():
    def documented(a, b):
        """Add.

        Parameters
        ----------
        a : float
            First [m].
        """

    assert undocumented(documented) == ["b"]

    def no_section(length_m):
        """A docstring that names ``length_m`` only in its text."""

    assert undocumented(no_section) == ["length_m"]
