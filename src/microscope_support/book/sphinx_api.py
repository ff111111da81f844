"""Sphinx extension of the book's API reference page (``book/api.md``, autodoc + napoleon).

Two things the package's plain-text docstrings need so that the page builds without a
warning (the book builds with ``-W -n``):

- A docstring writes an absolute value or a norm as ``|x0|`` and a ratio as ``|X/F|``;
  reStructuredText reads ``|...|`` as a substitution reference ("Undefined substitution
  referenced"). Every ``|`` of a docstring line is escaped, except in the lines of a
  reStructuredText grid or simple table (which start with ``|``, ``+-`` or ``=``).
- A module that re-exports a name in its ``__all__`` (``from .parameters import
  TunedMassDamper``) would document the object a second time ("duplicate object
  description", "more than one target found"); an object is documented only in the module
  that defines it, where :mod:`microscope_support`'s members are documented in their own
  modules; and a property that a class's "Attributes" section already describes is not
  documented again as a member.
- A docstring whose inline markup is broken (an inline literal or emphasis left open)
  would stop the build; it is shown verbatim instead, as a literal block, and listed
  (below). (Only docstrings with an odd number of backquotes or asterisks are checked.)
- Docstrings refer to other objects by short names (``:func:`codegen.generated_functions```)
  that Sphinx resolves only from the current module. On the API page a Python reference
  that Sphinx cannot resolve is looked up by its ending among the documented objects; one
  match becomes a link, anything else stays as plain code text. Those left unresolved are
  listed at the end of the build (``api: ... references name no documented object``).

Both lists are written to ``api-docstring-report.txt`` in the output folder, for the
docstrings' authors to fix.

It also provides the directive ``api-modules`` that the page uses, one per layer of the
package (``library``, ``thesis``, ``book``): it lists the layer's modules as they are in
the installed package (:func:`layer_modules`) and documents each with
``automodule :members:`` under its own heading, so that a module added, moved or renamed
is documented without editing the page.

Enabled in ``_config.yml`` (``sphinx.config.extensions``).
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

__all__ = ["LAYERS", "layer_modules", "setup"]

#: The layers of the package, by the first part of a module's name below the package.
LAYERS = ("library", "thesis", "book")

#: The pages of the API reference (one per layer).
API_DOCUMENTS = ("book/api-library", "book/api-thesis", "book/api-book")

_TABLE_LINE = re.compile(r"^\s*(\||\+[-=]|=+\s)")


#: docutils messages that mean the docstring's markup is broken (not a Sphinx role or
#: directive that plain docutils does not know)
_MARKUP_PROBLEMS = re.compile(
    r"start-string without end-string|Undefined substitution|Unexpected indentation|"
    r"ends without a blank line|Unknown target name|Duplicate explicit target|"
    r"Malformed table|Title underline too short|Unexpected section title|"
    r"Enumerated list start value|Explicit markup ends without|Inconsistent literal block"
)


_DIRECTIVE = re.compile(r"^(\s*)\.\. ([\w:-]+)::")


@functools.cache
def _rst_parser():
    """docutils' reStructuredText parser and its default settings (made once)."""
    from docutils.frontend import get_default_settings
    from docutils.parsers.rst import Parser

    return Parser(), get_default_settings(Parser)


def suspicious(lines: list[str]) -> bool:
    """A cheap test whether the docstring ``lines`` may hold unbalanced inline markup (an
    odd number of double or single backquotes or of asterisks outside inline literals):
    only those are parsed by :func:`markup_problems` (a full parse of every docstring would
    double the time the API page takes)."""
    text = "\n".join(lines)
    if text.count("``") % 2 or re.search(r"\s``(?:\s|$)|``\s", text):
        return True
    outside = re.sub(r"``.*?``", "", text, flags=re.DOTALL)
    if outside.count("`") % 2:
        return True
    return outside.replace("**", "").count("*") % 2 == 1


def markup_problems(lines: list[str], env=None) -> list[str]:
    """The docutils messages about broken markup in the docstring ``lines``, parsed on their
    own. Directives are left out (as comments: parsing them twice would register objects
    twice); roles are those of Sphinx when ``env`` (the build environment) is given."""
    import io

    from docutils.utils import new_document

    parser, defaults = _rst_parser()
    settings = defaults.copy()
    stream = io.StringIO()
    settings.report_level = 2
    settings.halt_level = 5
    settings.warning_stream = stream
    settings.file_insertion_enabled = False
    settings.raw_enabled = False
    if env is not None:
        settings.env = env
    text = "\n".join(_DIRECTIVE.sub(r"\1.. directive \2", line) for line in lines)
    document = new_document("<docstring>", settings)
    parser.parse(text, document)
    return [line for line in stream.getvalue().splitlines() if _MARKUP_PROBLEMS.search(line)]


def escape_bars(lines: list[str]) -> None:
    """Escape, in place, every ``|`` of the docstring ``lines`` outside reST tables and
    outside inline literals (double backquotes)."""
    for index, line in enumerate(lines):
        if "|" not in line or _TABLE_LINE.match(line):
            continue
        parts = re.split(r"(``.*?``)", line)
        lines[index] = "".join(part if part.startswith("``") else re.sub(r"(?<!\\)\|", r"\\|", part) for part in parts)


class _Current:
    module: str | None = None
    #: attributes the current class's docstring describes (its numpy "Attributes" section)
    attributes: frozenset[str] = frozenset()


_ATTRIBUTE = re.compile(r"^\.\. attribute:: (\S+)")


def _verbatim(env) -> dict[str, tuple[str, str]]:
    """The docstrings shown verbatim: name -> (page, problem). Kept in Sphinx's environment,
    so that pages read in parallel processes, or in an earlier build, are listed too."""
    if not hasattr(env, "api_verbatim"):
        env.api_verbatim = {}
    return env.api_verbatim


def _purge_verbatim(app, env, docname):
    for name in [name for name, (page, _) in _verbatim(env).items() if page == docname]:
        del env.api_verbatim[name]


def _merge_verbatim(app, env, docnames, other):
    _verbatim(env).update((name, entry) for name, entry in _verbatim(other).items() if entry[0] in docnames)


def _process_docstring(app, what, name, obj, options, lines):
    if what == "module":
        _Current.module = name
    elif what == "class":
        # napoleon (enabled before this extension) has turned "Attributes" into directives
        _Current.attributes = frozenset(m.group(1) for m in map(_ATTRIBUTE.match, lines) if m)
    escape_bars(lines)
    problems = markup_problems(lines, app.env) if lines and suspicious(lines) else []
    if problems:
        raw = (getattr(obj, "__doc__", None) or "\n".join(lines)).expandtabs()
        import inspect

        text = inspect.cleandoc(raw) if isinstance(raw, str) else "\n".join(lines)
        lines[:] = (
            ["(This docstring is not valid reStructuredText and is shown as written.)", "", "::", ""]
            + ["    " + line for line in text.splitlines()]
            + [""]
        )
        problem = problems[0].split(": ", 1)[-1] if ": " in problems[0] else problems[0]
        _verbatim(app.env)[name] = (app.env.docname, problem)


def _skip_member(app, what, name, obj, skip, options):
    if what == "class" and name in _Current.attributes:
        return True  # described in the class's "Attributes" section already
    if what != "module" or _Current.module is None:
        return None
    defined_in = getattr(obj, "__module__", None)
    if isinstance(defined_in, str) and defined_in.startswith("microscope_support") and defined_in != _Current.module:
        return True  # a re-export: documented where it is defined
    return None


_UNRESOLVED: set[tuple[str, str]] = set()


_INDEX: dict[str, object] = {}


def _by_last_name(domain) -> dict[str, list[str]]:
    """The documented Python objects by the last part of their name (rebuilt when the
    domain has more objects)."""
    if _INDEX.get("size") != len(domain.objects):
        index: dict[str, list[str]] = {}
        for name in domain.objects:
            index.setdefault(name.rsplit(".", 1)[-1], []).append(name)
        _INDEX.update(size=len(domain.objects), index=index)
    return _INDEX["index"]  # type: ignore[return-value]


def _missing_reference(app, env, node, contnode):
    if node.get("refdomain") != "py" or not node.get("api_reference"):
        return None
    target = node.get("reftarget", "")
    domain = env.get_domain("py")
    wanted = target.lstrip(".~")
    matches = sorted(
        name
        for name in _by_last_name(domain).get(wanted.rsplit(".", 1)[-1], ())
        if name == wanted or name.endswith("." + wanted)
    )
    if len(matches) == 1:
        resolved = domain.resolve_xref(env, node["refdoc"], app.builder, "obj", matches[0], node, contnode)
        if resolved is not None:
            return resolved
    if _worth_listing(target):
        source = str(node.source or "").split(":docstring of ")[-1] if node.source else ""
        _UNRESOLVED.add((node.get("reftype", ""), f"{target} (in {source})" if source else target))
    return contnode


_BUILTINS = set(dir(__import__("builtins")))


def _worth_listing(target: str) -> bool:
    """A reference that names something of the package (a dotted name or an identifier that
    is not a builtin), not a word of a type description ("float, m", "optional")."""
    name = target.lstrip(".~")
    if not re.fullmatch(r"[A-Za-z_][\w.]*", name) or name in _BUILTINS:
        return False
    return "." in name or not name.islower()


def _mark_api_references(app, doctree):
    """Mark the Python references of the API page (the LaTeX builder resolves them later in
    one assembled document, where the page they came from is no longer known)."""
    if app.env.docname not in API_DOCUMENTS:
        return
    from sphinx import addnodes

    for node in doctree.findall(addnodes.pending_xref):
        if node.get("refdomain") == "py":
            node["api_reference"] = True


REPORT_NAME = "api-docstring-report.txt"


def _report_unresolved(app, exception):
    if exception is not None or not (_UNRESOLVED or _verbatim(app.env)):
        return
    from sphinx.util import logging

    references = sorted(f"{kind}: {text}" for kind, text in _UNRESOLVED)
    verbatim = sorted(f"{name}: {problem}" for name, (_, problem) in _verbatim(app.env).items())
    report = Path(app.outdir, REPORT_NAME)
    report.write_text(
        f"Docstrings shown verbatim (not valid reStructuredText): {len(verbatim)}\n"
        + "".join(f"  {line}\n" for line in verbatim)
        + f"References that name no documented object (shown as plain text): {len(references)}\n"
        + "".join(f"  {line}\n" for line in references),
        encoding="utf-8",
    )
    logging.getLogger(__name__).info(
        f"api: {len(verbatim)} docstrings shown verbatim, {len(references)} references name no documented "
        f"object (listed in {report})"
    )


def layer_modules(layer: str, package: str = "microscope_support") -> list[str]:
    """The modules of one layer of the package, sorted: ``thesis`` is ``package.thesis.*``,
    ``book`` is ``package.book.*``, the ``library`` everything else (the package itself
    first). Packages (``__init__``) without a docstring are left out.

    Parameters
    ----------
    layer : str
        One of :data:`LAYERS`: ``library``, ``thesis`` or ``book``.
    package : str
        The top-level package whose modules are listed.

    Raises
    ------
    ValueError
        If ``layer`` is not one of :data:`LAYERS`.
    """
    import importlib
    import pkgutil

    if layer not in LAYERS:
        raise ValueError(f"layer={layer!r}: must be one of {LAYERS}")
    root = importlib.import_module(package)
    is_package = {package: True} | {
        info.name: info.ispkg for info in pkgutil.walk_packages(root.__path__, package + ".")
    }
    chosen = []
    for name in [package] + sorted(set(is_package) - {package}):
        first = name[len(package) + 1 :].split(".")[0] if name != package else ""
        in_layer = first == layer if layer != "library" else first not in ("thesis", "book")
        if not in_layer or name.rsplit(".", 1)[-1].startswith("_"):
            continue
        if is_package[name]:
            module = importlib.import_module(name)
            if not (module.__doc__ or "").strip():
                continue
        chosen.append(name)
    return chosen


def _api_modules_directive():
    from docutils import nodes
    from docutils.parsers.rst import Directive
    from docutils.statemachine import StringList
    from sphinx.util.nodes import nested_parse_with_titles

    class ApiModules(Directive):
        """``.. api-modules:: <layer>``: every module of the layer, each under its heading."""

        required_arguments = 1
        has_content = False

        def run(self):
            layer = self.arguments[0]
            try:
                modules = layer_modules(layer)
            except ValueError as error:
                raise self.error(str(error)) from None
            lines: list[str] = []
            for name in modules:
                title = f"``{name}``"
                # the package itself: its docstring only; its names are documented where defined
                lines += [title, "=" * len(title), "", f".. automodule:: {name}"]
                if name != "microscope_support":
                    lines.append("   :members:")
                lines.append("")
            container = nodes.container()
            nested_parse_with_titles(self.state, StringList(lines, source=f"api-modules {layer}"), container)
            return container.children

    return ApiModules


def setup(app):
    """Register the extension: the ``api-modules`` directive and the handlers of autodoc's
    docstrings, skipped members and unresolved references.

    Parameters
    ----------
    app : sphinx.application.Sphinx
    """
    app.add_directive("api-modules", _api_modules_directive())
    app.connect("autodoc-process-docstring", _process_docstring)
    app.connect("autodoc-skip-member", _skip_member)
    app.connect("doctree-read", _mark_api_references)
    app.connect("missing-reference", _missing_reference)
    app.connect("build-finished", _report_unresolved)
    app.connect("env-purge-doc", _purge_verbatim)
    app.connect("env-merge-info", _merge_verbatim)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
