"""The book's parameter pages, from the chapters' declarations: the page "Parameters of this
build" (book/build-parameters.md, written by ``make book``: the design overrides and each
chapter parameter with the value used, its default, its allowed values and where the value
came from), the note atop a chapter built with other values, and the table of every chapter
parameter on book/rerun.md (:func:`write_parameters_table`, checked by the tests)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from microscope_support.book.chapter_parameters import CHAPTERS
from microscope_support.book.parameters import DESIGN_PARAMETER, BuildParameters, declared

__all__ = ["render_build_parameters_page", "render_override_note", "parameters_table", "write_parameters_table"]

_SOURCE_TEXT = {"default": "default"} | {key: f"PARAMS `{key}:`" for key in ("preset", "all", "notebooks", "design")}
_TABLE_START, _TABLE_END = "<!-- parameters table: from microscope_support.book.chapter_parameters -->", "<!-- end -->"


def _code(value: Any) -> str:
    return "`" + repr(value).replace("|", "\\|").replace("`", "'") + "`"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(columns: list[str], rows: list[list[str]], directive: list[str] | None = None) -> list[str]:
    """A markdown table of ``rows`` under ``columns``; in a ``{table}`` directive (its caption
    and options first) unless ``directive`` is None."""
    lines = ["| " + " | ".join(columns) + " |", "| --- " * len(columns) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines if directive is None else [f":::{{table}} {directive[0]}", *directive[1:], "", *lines, ":::"]


def render_build_parameters_page(parameters: BuildParameters, titles: dict[str, str], commit: str | None = None) -> str:
    """The MyST source of the page "Parameters of this build" (``titles``: stem -> chapter title;
    ``commit``: the git commit the book was built from).

    Parameters
    ----------
    parameters : BuildParameters
        The checked parameters of the build (:func:`~microscope_support.book.parameters.resolve_build_parameters`).
    titles : dict of str to str
        Chapter stem -> chapter title (a chapter without one is headed by its stem).
    commit : str, optional
        The git commit the book was built from (not shown if None).
    """
    file = parameters.params_file
    source = f"the parameters file `{file.name}`" if file else "no parameters file (every chapter with its defaults)"
    source += f", from commit `{commit}`" if commit else ""
    lines = ["(build-parameters)=", "# Parameters of this build", "", f"This book was built with {source}."]
    lines += ["Every chapter notebook was executed by papermill with the values below before the book was built;"]
    lines += ["{ref}`rerun` explains how to build it with other values.", "", "## Design overrides", ""]
    if parameters.design_overrides:
        lines += ["These design variables differ from the design of the thesis in every chapter (so thesis values"]
        lines += ["shown beside the results are for the thesis design, not this one):", ""]
        thesis = {name: parameters.design_defaults.get(name) for name in parameters.design_overrides}
        rows = [
            [f"`{_cell(k)}`", f"**{_code(v)}**", "" if thesis[k] is None else _code(thesis[k])]
            for k, v in parameters.design_overrides.items()
        ]
        lines += _table(["Design variable", "Value used", "Thesis design"], rows)
    else:
        lines += ["None: every chapter uses the design of the thesis as stored in `data/`."]
    if parameters.design_warnings:
        lines += ["", ":::{warning}", "Outside the practical range of thesis section 4.3 (the model still evaluates"]
        lines += ["these values; the thesis would not choose them):", ""]
        lines += [f"- {_cell(message)}" for message in parameters.design_warnings] + [":::"]
    lines += ["", "## Chapter parameters", ""]
    for stem, values in parameters.notebooks.items():
        title, sources = _cell(titles.get(stem, stem)), parameters.sources[stem]
        lines += [f"### {title}", "", f"Notebook `notebooks/{stem}.ipynb`, page {{doc}}`../notebooks/{stem}`.", ""]
        used = {
            name: _code(value) if sources[name] == "default" else f"**{_code(value)}**"
            for name, value in values.items()
        }
        rows = [
            [f"`{name}`", used[name], _code(d.default), _cell(d.allowed), _SOURCE_TEXT[sources[name]]]
            for name, d in declared(parameters.declarations[stem]).items()
            if name != DESIGN_PARAMETER
        ]
        directive = [f"Parameters of {title} in this build", ":name: tab-build-parameters-" + stem.replace("_", "-")]
        lines += _table(["Parameter", "Value used", "Default", "Allowed", "Set by"], rows, directive) + [""]
    return "\n".join(lines)


def render_override_note(parameters: BuildParameters, stem: str) -> str | None:
    """The note atop a chapter built with values other than its defaults (None if none).

    Parameters
    ----------
    parameters : BuildParameters
        The checked parameters of the build.
    stem : str
        The chapter (a key of ``parameters.notebooks``).
    """
    overrides = parameters.overrides(stem)
    parts = {"the design variables": overrides.pop(DESIGN_PARAMETER, {}), "the chapter parameters": overrides}
    said = [
        f"{what} " + ", ".join(f"`{k} = {v!r}`" for k, v in given.items()) for what, given in parts.items() if given
    ]
    note = f"This chapter was built with values other than its defaults: {' and '.join(said)}. The numbers and figures"
    note += (
        " below are for these values, not for the thesis design or the chapter defaults; see {ref}`build-parameters`."
    )
    return f":::{{note}}\n{note}\n:::" if said else None


def parameters_table() -> str:
    """One numbered table per chapter of its parameters: default, allowed values, meaning."""
    blocks = []
    for stem, model in CHAPTERS.items():
        caption = f"The parameters of `{stem}`: default, allowed values and meaning."
        directive = [caption, f":name: tab-rerun-parameters-{stem.replace('_', '-')}", ":class: table-book"]
        rows = [
            [f"`{d.name}`", _code(d.default), _cell(d.allowed), _cell(d.description)]
            for d in declared(model).values()
            if d.name != DESIGN_PARAMETER
        ]
        blocks.append("\n".join(_table(["Parameter", "Default", "Allowed", "Meaning"], rows, directive)))
    return "\n\n".join(blocks)


def write_parameters_table(path: Path) -> bool:
    """Write :func:`parameters_table` between the markers of the page at ``path``; whether it changed.

    Parameters
    ----------
    path : Path
        The page (book/rerun.md) holding the table's start and end markers, rewritten in place.
    """
    text = path.read_text(encoding="utf-8")
    head, _, rest = text.partition(_TABLE_START)
    new = f"{head}{_TABLE_START}\n{parameters_table()}\n{_TABLE_END}{rest.partition(_TABLE_END)[2]}"
    if new == text:
        return False
    path.write_text(new, encoding="utf-8")
    return True


if __name__ == "__main__":  # python -m microscope_support.book.parameters_page notebooks/ch*.ipynb book/rerun.md
    import sys

    from microscope_support.book.parameters import write_cells

    for path in map(Path, sys.argv[1:]):
        changed = write_cells(path) if path.suffix == ".ipynb" else write_parameters_table(path)
        print(f"{path}: {'written' if changed else 'unchanged'}")
