"""Citations in one style: author and year in the text and in the list of references.

The book cites author-year in its text (``bibtex_reference_style: author_year``); BibTeX's
``plain`` style would number the list of references ([1], [2], ...), a second style next to
the text's and easily confused with the pages' numbered footnotes. This Sphinx extension
registers the pybtex style ``authoryear`` (``plain``'s entries, labelled "Den Hartog 1956",
"Abubakar and Farid 2009"), which ``_config.yml`` selects as ``bibtex_default_style``.
"""

from __future__ import annotations

__all__ = ["entry_label", "setup"]


def entry_label(entry) -> str:
    """ "Last 1956", "Last and Other 2009" or "Last et al. 2001" for a pybtex entry.

    Parameters
    ----------
    entry : pybtex.database.Entry
    """
    people = entry.persons.get("author") or entry.persons.get("editor") or []
    names = [" ".join(p.prelast_names + p.last_names) for p in people]
    names = [n.replace("{", "").replace("}", "") for n in names]
    if not names:
        who = entry.fields.get("organization", entry.key)
    elif len(names) == 1:
        who = names[0]
    elif len(names) == 2:
        who = f"{names[0]} and {names[1]}"
    else:
        who = f"{names[0]} et al."
    return f"{who} {entry.fields.get('year', 'n.d.')}"


def setup(app):
    """Sphinx extension: register the pybtex formatting style ``authoryear``.

    Parameters
    ----------
    app : sphinx.application.Sphinx
    """
    import pybtex.plugin
    from pybtex.style.formatting.plain import Style as PlainStyle
    from pybtex.style.labels import BaseLabelStyle

    class AuthorYearLabels(BaseLabelStyle):
        def format_labels(self, sorted_entries):
            for entry in sorted_entries:
                yield entry_label(entry)

    class AuthorYearStyle(PlainStyle):
        default_label_style = AuthorYearLabels

    pybtex.plugin.register_plugin("pybtex.style.formatting", "authoryear", AuthorYearStyle)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
