"""The book page that lists the parameters a book build was made with.

``make book`` writes this page (book/build-parameters.md in the staging tree) so that a
reader knows what the numbers and figures of each chapter were computed from: the design
overrides, and for every chapter notebook each parameter with the value used, its
default, its allowed values and where the value came from.
"""

from __future__ import annotations

from typing import Any

from microscope_support.book.parameters import DESIGN_PARAMETER, BuildParameters

__all__ = ["render_build_parameters_page", "render_override_note"]

_SOURCE_TEXT = {
    "default": "default",
    "preset": "PARAMS `preset:`",
    "all": "PARAMS `all:`",
    "notebooks": "PARAMS `notebooks:`",
    "design": "PARAMS `design:`",
}


def _code(value: Any) -> str:
    text = repr(value).replace("|", "\\|").replace("`", "'")
    return f"`{text}`"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render_build_parameters_page(
    parameters: BuildParameters,
    titles: dict[str, str],
    commit: str | None = None,
) -> str:
    """Markdown (MyST) of the build-parameters page.

    Parameters
    ----------
    parameters : BuildParameters
        Validated parameters of the build.
    titles : dict
        Notebook stem -> chapter title, for the headings.
    commit : str, optional
        Git commit the book was built from (with ``+ local changes`` when dirty).

    Returns
    -------
    str
        The page source.
    """
    lines = ["(build-parameters)=", "# Parameters of this build", ""]
    source = (
        f"the parameters file `{parameters.params_file.name}`"
        if parameters.params_file is not None
        else "no parameters file (every chapter with its defaults)"
    )
    lines.append(f"This book was built with {source}" + (f", from commit `{commit}`." if commit else "."))
    lines.append(
        "Every chapter notebook was executed by papermill with the values below before the "
        "book was built; {ref}`rerun` explains how to build it with other values."
    )
    lines.append("")

    lines += ["## Design overrides", ""]
    if parameters.design_overrides:
        lines.append(
            "These design variables differ from the design of the thesis in every chapter "
            "(so thesis values shown beside the results are for the thesis design, not this one):"
        )
        lines += ["", "| Design variable | Value used | Thesis design |", "| --- | --- | --- |"]
        for name, value in parameters.design_overrides.items():
            default = parameters.design_defaults.get(name)
            lines.append(
                f"| `{_cell(str(name))}` | **{_code(value)}** | {_code(default) if default is not None else ''} |"
            )
    else:
        lines.append("None: every chapter uses the design of the thesis as stored in `data/`.")
    lines.append("")
    if parameters.design_warnings:
        lines += [
            ":::{warning}",
            "Outside the practical range of thesis section 4.3 (the model still evaluates these "
            "values; the thesis would not choose them):",
            "",
        ]
        lines += [f"- {_cell(message)}" for message in parameters.design_warnings]
        lines += [":::", ""]

    lines += ["## Chapter parameters", ""]
    for stem, values in parameters.notebooks.items():
        title = titles.get(stem, stem)
        lines += [
            f"### {_cell(title)}",
            "",
            f"Notebook `notebooks/{stem}.ipynb`, page {{doc}}`../notebooks/{stem}`.",
            "",
        ]
        shown = [name for name in values if name != DESIGN_PARAMETER]
        if not shown:
            lines += ["This chapter has no parameters other than the design overrides.", ""]
            continue
        lines += [
            f":::{{table}} Parameters of {_cell(title)} in this build",
            f":name: tab-build-parameters-{stem.replace('_', '-')}",
            "",
            "| Parameter | Value used | Default | Allowed | Set by |",
            "| --- | --- | --- | --- | --- |",
        ]
        for name in shown:
            declaration = parameters.declarations[stem][name]
            changed = parameters.sources[stem][name] != "default"
            used = _code(values[name])
            lines.append(
                f"| `{name}` | {'**' + used + '**' if changed else used} | {_code(declaration.default)} "
                f"| {_cell(declaration.allowed())} | {_SOURCE_TEXT[parameters.sources[stem][name]]} |"
            )
        lines += [":::", ""]
    return "\n".join(lines)


def render_override_note(parameters: BuildParameters, stem: str) -> str | None:
    """Markdown of the note put at the top of a chapter built with non-default values (None if defaults)."""
    overrides = parameters.overrides(stem)
    if not overrides:
        return None
    parts = []
    design = overrides.pop(DESIGN_PARAMETER, None)
    if design:
        parts.append("the design variables " + ", ".join(f"`{name} = {value!r}`" for name, value in design.items()))
    if overrides:
        parts.append(
            "the chapter parameters " + ", ".join(f"`{name} = {value!r}`" for name, value in overrides.items())
        )
    return (
        ":::{note}\n"
        f"This chapter was built with values other than its defaults: {' and '.join(parts)}. "
        "The numbers and figures below are for these values, not for the thesis design or the chapter "
        "defaults; see {ref}`build-parameters`.\n"
        ":::"
    )
