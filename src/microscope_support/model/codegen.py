"""Numeric functions generated once from the sympy derivation and cached on disk.

Deriving and lambdifying takes about a second; importing the cached source takes
milliseconds. The cache key is a hash of the deriving code (derivation.py, naming.py,
this file and the caller's module), the sympy version and the reading options, so a
change to the derivation re-derives on the next use and never serves a stale model.
The same mechanism serves the stand (:func:`generated_functions`) and the stand with a
tuned mass damper (:mod:`microscope_support.damper.stand_damper`).

The generated source can be compiled two ways: with the ``math`` module (fast for one
design) or with numpy's ufuncs (:func:`vectorised_functions`, for arrays of designs).

The same expressions are also printed as JavaScript (:func:`javascript_source`, sympy's
JavaScript printer with common-subexpression elimination) for the book's design explorer,
cached the same way (:func:`cached_source` with ``suffix=".js"``).

The cache folder is ``$MICROSCOPE_SUPPORT_CACHE`` if set, else
``~/.cache/microscope_support``.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from collections.abc import Callable, Iterable
from functools import cache
from pathlib import Path

import numpy as np

from microscope_support.model import naming

__all__ = [
    "cache_dir",
    "cache_key",
    "lambdify_source",
    "cached_source",
    "compile_functions",
    "generated_functions",
    "vectorised_functions",
    "javascript_source",
    "STAND_FUNCTIONS",
    "FUSED_FUNCTIONS",
    "fused_source",
    "common_subexpressions",
    "reading_options",
    "stand_system",
]

_DERIVATION_FILES = (Path(__file__).with_name("derivation.py"), Path(__file__), Path(naming.__file__))

STAND_FUNCTIONS = ("mass_matrix", "point_jacobians", "point_positions", "spring_axes")

#: The fused function of one design (:func:`stand_system`) and its layout constant, generated
#: into the same source as :data:`STAND_FUNCTIONS`.
FUSED_FUNCTIONS = ("mass_and_jacobians", "mass_and_jacobians_layout")


def cache_dir() -> Path:
    """Folder holding generated model sources."""
    root = os.environ.get("MICROSCOPE_SUPPORT_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "microscope_support"


def cache_key(options, extra_files: Iterable[Path] = ()) -> str:
    """Hash of the deriving code, the sympy version and the options.

    Parameters
    ----------
    options : object
        Options of the derivation that change the generated code (their repr is hashed).
    extra_files : iterable of Path
        Further source files whose contents the generated code depends on.
    """
    from importlib.metadata import version

    h = hashlib.sha256()
    for module_file in (*_DERIVATION_FILES, *extra_files):
        h.update(Path(module_file).read_bytes())
    h.update(version("sympy").encode())
    h.update(repr(options).encode())
    return h.hexdigest()[:20]


def common_subexpressions(expr, prefix: str = "x"):
    """sympy's common-subexpression elimination of one expression or matrix, as
    :func:`sympy.lambdify` does it with ``cse=True`` (the same replacements, so the same
    arithmetic), with the temporaries named ``<prefix>0``, ``<prefix>1``, ...

    Parameters
    ----------
    expr : sympy expression or Matrix
        The expression.
    prefix : str
        Prefix of the temporaries' names (distinct prefixes let two results share a function).

    Returns
    -------
    (replacements, reduced)
        As :func:`sympy.cse` with ``list=False``.
    """
    import sympy as sp

    return sp.cse(expr, symbols=sp.numbered_symbols(prefix), list=False)


def lambdify_source(functions: dict, header: str, subexpressions: dict | None = None) -> str:
    """Python source of named functions lambdified (with common subexpressions) from
    ``{name: (arguments, sympy expression)}``.

    Parameters
    ----------
    functions : dict
        ``{name: (arguments, sympy expression)}`` of the functions to generate.
    header : str
        Text put at the top of the generated module (a comment naming its origin).
    subexpressions : dict, optional
        ``{name: common_subexpressions(expression)}`` already computed for some of the
        functions (they are then not eliminated again).
    """
    import inspect

    import sympy as sp

    subexpressions = subexpressions or {}
    parts = [f"# {header}; do not edit.\n"]
    for name, (args, expr) in functions.items():
        cse = (lambda _, done=subexpressions[name]: done) if name in subexpressions else True
        f = sp.lambdify(args, expr, modules=[{"ImmutableDenseMatrix": np.array}, "math"], cse=cse, docstring_limit=0)
        parts.append(inspect.getsource(f).replace("def _lambdifygenerated(", f"def {name}(", 1))
    return "\n".join(parts)


def fused_source(name: str, args, mass, jacobians) -> str:
    """Python source of one function returning the mass matrix and the point Jacobians
    together, as one flat tuple, and of the constant ``<name>_layout`` that says where the
    Jacobians' entries go.

    The tuple holds the mass matrix's entries row by row, then the structurally non-zero
    entries of the Jacobian matrix; ``<name>_layout`` is the tuple of their row-major indices
    in it. One ``numpy.array`` of a flat tuple is several times cheaper than one of nested
    lists, and the zeros are not computed at all. Each matrix keeps its own common
    subexpressions (:func:`common_subexpressions`), so the numbers are those of the
    matrices' own lambdified functions, to the last bit.

    Parameters
    ----------
    name : str
        Name of the generated function.
    args : tuple of sympy symbols
        Its arguments.
    mass, jacobians : (replacements, reduced matrix)
        :func:`common_subexpressions` of the mass matrix and of the Jacobian matrix, with
        distinct prefixes.
    """
    import inspect

    import sympy as sp

    (mass_replacements, mass_reduced), (jacobian_replacements, jacobian_reduced) = mass, jacobians
    nonzero = [(index, entry) for index, entry in enumerate(jacobian_reduced) if entry != 0]
    reduced = tuple(list(mass_reduced) + [entry for _, entry in nonzero])
    f = sp.lambdify(
        args,
        reduced,
        modules=[{"ImmutableDenseMatrix": np.array}, "math"],
        cse=lambda _: (mass_replacements + jacobian_replacements, reduced),
        docstring_limit=0,
    )
    source = inspect.getsource(f).replace("def _lambdifygenerated(", f"def {name}(", 1)
    return f"{source}\n{name}_layout = {tuple(index for index, _ in nonzero)!r}\n"


def javascript_source(functions: dict, header: str) -> str:
    """JavaScript source of named functions printed (with common subexpressions) from
    ``{name: (arguments, sympy matrix)}``.

    Each function takes one array of the arguments' values (in order) and returns the
    matrix's entries row-major in a ``Float64Array`` (zeros not assigned); it is stored in
    the object ``functions`` of the source, with its shape in ``shapes`` and its argument
    names in ``arguments``. The source is a plain script (no module syntax, so that a page
    opened from ``file://`` can load it) defining ``MICROSCOPE_GENERATED_MODEL`` for the
    browser and ``module.exports`` for Node.

    Parameters
    ----------
    functions : dict
        ``{name: (arguments, sympy matrix)}``.
    header : str
        A comment put at the top of the source.
    """
    import json

    import sympy as sp
    from sympy.printing.jscode import jscode

    lines = [
        f"// {header}; do not edit.",
        "(function (root) {",
        '"use strict";',
        "const functions = {};",
        "const shapes = {};",
        "const argumentNames = {};",
    ]
    for name, (args, expr) in functions.items():
        matrix = sp.Matrix(expr)
        rows, cols = matrix.shape
        entries = [(i, e) for i, e in enumerate(matrix) if e != 0]
        replacements, reduced = sp.cse([e for _, e in entries], symbols=sp.numbered_symbols("x"))
        names = [str(a) for a in args]
        lines.append(f"functions[{json.dumps(name)}] = function (p) {{")
        lines.append(f"  const [{', '.join(names)}] = p;")
        for symbol, value in replacements:
            lines.append(f"  const {symbol} = {jscode(value)};")
        lines.append(f"  const out = new Float64Array({rows * cols});")
        for (index, _), value in zip(entries, reduced):
            lines.append(f"  out[{index}] = {jscode(value)};")
        lines.append("  return out;")
        lines.append("};")
        lines.append(f"shapes[{json.dumps(name)}] = [{rows}, {cols}];")
        lines.append(f"argumentNames[{json.dumps(name)}] = {json.dumps(names)};")
    lines += [
        "const generated = {functions, shapes, argumentNames};",
        'if (typeof module === "object" && module.exports) { module.exports = generated; }',
        "else { root.MICROSCOPE_GENERATED_MODEL = generated; }",
        '})(typeof globalThis !== "undefined" ? globalThis : this);',
        "",
    ]
    return "\n".join(lines)


def cached_source(stem: str, key: str, generate: Callable[[], str], suffix: str = ".py") -> Path:
    """Path of the cached source ``<stem>_<key><suffix>``, generating it if it is missing.

    Written atomically, so parallel workers never read half a file; a read-only cache
    folder still works (the source is then kept in a temporary file).

    Parameters
    ----------
    stem : str
        File name stem of the generated module.
    key : str
        Hash from :func:`cache_key` (a new key writes a new file).
    generate : callable
        Returns the module's source when it is not cached yet.
    suffix : str
        File name suffix (``".py"``, or ``".js"`` for the JavaScript model).
    """
    path = cache_dir() / f"{stem}_{key}{suffix}"
    if path.is_file():
        return path
    source = generate()
    for folder in (path.parent, Path(tempfile.gettempdir()) / "microscope_support"):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, suffix=".tmp") as tmp:
                tmp.write(source)
            target = folder / path.name
            os.replace(tmp.name, target)
            return target
        except OSError:
            continue
    raise OSError(f"cannot write the generated model source {path.name} anywhere")


def _dense(rows):
    """``ImmutableDenseMatrix`` for array arguments: entries broadcast, matrix axes last."""
    flat = [v for row in rows for v in row]
    # Filled entry by entry (constant entries, e.g. the zeros of a Jacobian, broadcast by
    # the assignment): the values of broadcast_arrays + stack without their copies.
    shape = np.broadcast_shapes(*(v.shape for v in flat if isinstance(v, np.ndarray)))
    out = np.empty(shape + (len(flat),))
    for k, v in enumerate(flat):
        out[..., k] = v
    return out.reshape(shape + (len(rows), len(rows[0])))


def _namespace(vectorised: bool) -> dict:
    ns = {}
    for name in dir(math):
        if name.startswith("_"):
            continue
        candidate = getattr(np, name, None) if vectorised else None
        ns[name] = candidate if isinstance(candidate, np.ufunc) else getattr(math, name)
    ns["ImmutableDenseMatrix"] = _dense if vectorised else np.array
    return ns


@cache
def compile_functions(path: Path, names: tuple, vectorised: bool = False) -> dict:
    """The named functions of a generated source file.

    ``vectorised=False``: scalar arguments, evaluated with ``math`` (fastest for one
    design). ``vectorised=True``: array arguments of one shape (n,), results with the
    matrix axes last, e.g. (n, 12, 12).
    """
    namespace = _namespace(vectorised)
    exec(compile(Path(path).read_text(), str(path), "exec"), namespace)
    return {name: namespace[name] for name in names}


def _stand_source(frames: tuple, inertia_frame: str, yoke: str) -> Path:
    def generate():
        from microscope_support.model import derivation

        model = derivation.derive(dict(frames), inertia_frame, yoke)
        args = model["parameters"]
        # Eliminated once, used by the matrices' own functions and by the fused one.
        shared = {
            "mass_matrix": common_subexpressions(model["mass_matrix"], "x"),
            "point_jacobians": common_subexpressions(model["point_jacobians"], "y"),
        }
        source = lambdify_source(
            {name: (args, model[name]) for name in STAND_FUNCTIONS},
            "Generated by microscope_support.model.codegen from derivation.py",
            shared,
        )
        fused = fused_source(FUSED_FUNCTIONS[0], args, shared["mass_matrix"], shared["point_jacobians"])
        return source + "\n" + fused

    return cached_source("model", cache_key((frames, inertia_frame, yoke)), generate)


def reading_options(spring_frames, support_inertia_frame, yoke_orientation):
    """The reading's choices with the defaults of :mod:`~microscope_support.model.naming`
    filled in (part of every cache key).

    Parameters
    ----------
    spring_frames : tuple of (joint, frame), optional
        The frame each joint's springs act in (default ``naming.JOINT_SPRING_FRAMES``).
    support_inertia_frame : str, optional
        The Support's inertia axes (default ``naming.SUPPORT_INERTIA_FRAME``).
    yoke_orientation : str, optional
        The Yoke's orientation (default ``naming.YOKE_ORIENTATION``).
    """
    frames = tuple(sorted(spring_frames or tuple(naming.JOINT_SPRING_FRAMES.items())))
    return (frames, support_inertia_frame or naming.SUPPORT_INERTIA_FRAME, yoke_orientation or naming.YOKE_ORIENTATION)


@cache
def generated_functions(
    spring_frames: tuple | None = None, support_inertia_frame: str | None = None, yoke_orientation: str | None = None
) -> dict:
    """The generated numeric functions, each taking the arguments of
    ``naming.PARAMETER_NAMES`` positionally.

    Parameters
    ----------
    spring_frames : tuple of (joint, frame) pairs, optional
        Reading of the joints' spring frames; default ``naming.JOINT_SPRING_FRAMES``.
    support_inertia_frame : str, optional
        Frame of the Support's principal inertia axes; default
        ``naming.SUPPORT_INERTIA_FRAME``.
    yoke_orientation : {"vertical", "arm"}, optional
        Default ``naming.YOKE_ORIENTATION``.

    Returns
    -------
    dict
        ``mass_matrix`` -> (12, 12), ``point_jacobians`` -> (3 * len(POINTS), 12),
        ``point_positions`` -> (3, len(POINTS)), ``spring_axes`` -> (3, 12).
    """
    path = _stand_source(*reading_options(spring_frames, support_inertia_frame, yoke_orientation))
    return compile_functions(path, STAND_FUNCTIONS)


@cache
def stand_system(
    spring_frames: tuple | None = None, support_inertia_frame: str | None = None, yoke_orientation: str | None = None
) -> Callable:
    """The fused numeric function of one design: ``stand_system()(*parameters)`` returns
    ``(mass, point_jacobians)``, the (12, 12) mass matrix and the (len(POINTS), 3, 12)
    point Jacobians, equal to :func:`generated_functions`'s ``mass_matrix`` and
    ``point_jacobians`` to the last bit (one function, :func:`fused_source`, cheaper for
    one design: no nested lists, no zeros computed).

    Parameters
    ----------
    spring_frames, support_inertia_frame, yoke_orientation
        The reading, as for :func:`generated_functions`.
    """
    path = _stand_source(*reading_options(spring_frames, support_inertia_frame, yoke_orientation))
    functions = compile_functions(path, FUSED_FUNCTIONS)
    flat = functions[FUSED_FUNCTIONS[0]]
    layout = np.array(functions[FUSED_FUNCTIONS[1]], dtype=np.intp)
    n = len(naming.COORDINATES)
    n_points = len(naming.POINTS)
    count = n * n + layout.size

    def mass_and_jacobians(*parameters):
        values = np.fromiter(flat(*parameters), dtype=float, count=count)
        jacobians = np.zeros(n_points * 3 * n)
        jacobians[layout] = values[n * n :]
        return values[: n * n].reshape(n, n), jacobians.reshape(n_points, 3, n)

    return mass_and_jacobians


def vectorised_functions() -> dict:
    """:func:`generated_functions` of the chosen reading for arrays of designs: each
    argument an array of shape (n,), results (n, 12, 12), (n, 3 * len(POINTS), 12), ..."""
    return compile_functions(_stand_source(*reading_options(None, None, None)), STAND_FUNCTIONS, vectorised=True)
