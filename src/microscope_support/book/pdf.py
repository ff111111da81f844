"""Build the whole book as one PDF from the staged, executed tree of ``make book``.

Usage (normally through ``make pdf``, after ``make book``)::

    .venv/bin/python -m microscope_support.book.pdf [--build-root DIR]

``make book`` leaves the executed chapter notebooks and the generated pages (the results
at a glance, the build parameters) in the staging tree ``DIR/_build/src``; this command
typesets that same tree with Jupyter Book's LaTeX builder (``jupyter-book build --builder
pdflatex``, which runs ``latexmk`` with the engine of ``_config.yml``: xelatex, because
the text is Unicode, and the FreeSerif font). Nothing is executed again, so the PDF shows
the numbers of the HTML. Tables, figures, equations and citations are numbered as in the
HTML (``numfig_secnum_depth: 0``: through the whole book); the chapters' titles carry the
thesis's numbers themselves, so LaTeX does not number chapters and sections again.

Steps: check that the staging tree and TeX are there; copy it to ``DIR/_build/pdf/src``
with a table of contents for print (:func:`print_toc`: the introduction is the first
chapter, then every page of ``_toc.yml`` in order, without the parts, which LaTeX would
set before the introduction); ``jupyter-book build -W -n --keep-going --builder pdflatex``
into ``DIR/_build/pdf/_build/latex``; copy the PDF to ``DIR/_build/pdf/book.pdf`` and next
to the HTML as ``DIR/_build/html/book.pdf`` (the introduction links to it). Exit code 1 on a LaTeX error or any Sphinx warning, 2 if the
staging tree or TeX is missing. A JSON report is written to ``DIR/_build/pdf/pdf-build-report.json``.

Debian packages needed: ``texlive-latex-recommended texlive-latex-extra
texlive-fonts-recommended texlive-xetex latexmk fonts-freefont-otf``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from microscope_support.book.build import git_output, jupyter_book_build

__all__ = [
    "PdfBuild",
    "REQUIRED_TOOLS",
    "DEBIAN_PACKAGES",
    "missing_tools",
    "PRINT_EXCLUDED",
    "print_toc",
    "print_config",
    "commit_date",
    "stage_for_print",
    "build_pdf",
    "main",
]

REPO_ROOT = Path(__file__).resolve().parents[3]
#: Programs the LaTeX build calls.
REQUIRED_TOOLS = ("xelatex", "latexmk", "makeindex")
#: The Debian packages that provide them and the font.
DEBIAN_PACKAGES = (
    "texlive-latex-recommended",
    "texlive-latex-extra",
    "texlive-fonts-recommended",
    "texlive-xetex",
    "latexmk",
    "fonts-freefont-otf",
)
#: Name of the PDF (``latex_documents.targetname`` in ``_config.yml``, without ``.tex``).
PDF_NAME = "book.pdf"
#: Seconds the LaTeX build may take.
TIMEOUT_S = 1800


@dataclass
class PdfBuild:
    """Outcome of one PDF build.

    Parameters
    ----------
    returncode : int
        0 if the PDF was built without a warning, 1 on a LaTeX error or a Sphinx warning, 2 if
        the staging tree or TeX is missing.
    seconds : float
        Wall time of the build [s].
    pdf : str, optional
        Path of the PDF built (None if none).
    pages : int, optional
        Its number of pages (None if unknown: no ``pdfinfo``, or no PDF).
    warnings : list of str
        The Sphinx warnings of the build.
    error : str, optional
        Why the build failed or warned (None if it did neither).
    """

    returncode: int
    seconds: float
    pdf: str | None = None
    pages: int | None = None
    warnings: list[str] = field(default_factory=list)
    error: str | None = None


def missing_tools() -> list[str]:
    """The programs of :data:`REQUIRED_TOOLS` that are not on the PATH."""
    return [tool for tool in REQUIRED_TOOLS if shutil.which(tool) is None]


#: Pages of the HTML book that the PDF leaves out: the API reference (about 150 pages of
#: docstrings; issue 17: the PDF is the book, the API is read in the HTML).
PRINT_EXCLUDED = ("book/api", "book/api-library", "book/api-thesis", "book/api-book")
#: What a link to a left-out page becomes in the PDF's text.
_EXCLUDED_LINK = re.compile(r"\{doc\}`(?:[^`<]*<)?(?:\.\./)?(?:book/)?api(?:-library|-thesis|-book)?>?`")
_EXCLUDED_TEXT = "the API reference of the HTML book"
#: The heading of the bibliography in the introduction (the HTML's; see stage_for_print).
_REFERENCES_HEADING = re.compile(r"\n#+ References\s*\n+```\{bibliography\}")

#: The page the print table of contents starts from (holds only the book's title: LaTeX
#: sets the first document's title as the document's own, and its pages as chapters).
PRINT_ROOT = "book/print-root"


def print_toc(toc: dict) -> dict:
    """The table of contents of the PDF from the book's ``_toc.yml`` (a ``jb-book``
    mapping): :data:`PRINT_ROOT` as the root, then the book's root (the introduction) and
    every chapter of every part, in order, as chapters (with their sections).

    Parameters
    ----------
    toc : dict
        The book's ``_toc.yml`` as read (``format: jb-book``, ``root``, ``parts`` or ``chapters``).

    Raises
    ------
    ValueError
        If ``toc`` is not a ``jb-book`` table of contents with a root.
    """
    if toc.get("format") != "jb-book" or not isinstance(toc.get("root"), str):
        raise ValueError(f"not a jb-book table of contents with a root: {sorted(toc)}")
    chapters = [{"file": toc["root"]}]
    for part in toc.get("parts", [{"chapters": toc.get("chapters", [])}]):
        for chapter in part.get("chapters", []):
            if chapter.get("file") in PRINT_EXCLUDED:
                continue
            chapter = dict(chapter)
            if "sections" in chapter:
                chapter["sections"] = [s for s in chapter["sections"] if s.get("file") not in PRINT_EXCLUDED]
                if not chapter["sections"]:
                    del chapter["sections"]
            chapters.append(chapter)
    return {"format": "jb-book", "root": PRINT_ROOT, "chapters": chapters}


def commit_date(repo: Path = REPO_ROOT) -> str | None:
    """The date (YYYY-MM-DD) of the checked-out commit, or None outside a git checkout: the
    one date the PDF prints (issue 17: no build date).

    Parameters
    ----------
    repo : Path
        The git checkout (default: this repository).
    """
    date = git_output(repo, "log", "-1", "--format=%cs")
    return date if date is not None and re.fullmatch(r"\d{4}-\d{2}-\d{2}", date) else None


def print_config(config: dict, date: str | None) -> dict:
    """The book's ``_config.yml`` for print: no copyright year, the title page dated by the
    commit (``date``; no date if None), never by the build.

    Parameters
    ----------
    config : dict
        The book's ``_config.yml`` as read (not changed).
    date : str or None
        The commit's date (YYYY-MM-DD, :func:`commit_date`), or None for no date.
    """
    config = dict(config)
    config.pop("copyright", None)
    sphinx = dict(config.get("sphinx") or {})
    options = dict(sphinx.get("config") or {})
    options["today"] = date or ""
    options["copyright"] = ""
    sphinx["config"] = options
    config["sphinx"] = sphinx
    return config


def stage_for_print(staging: Path, target: Path) -> Path:
    """Copy the staged book ``staging`` to ``target`` with the print table of contents and
    its root page; returns ``target``.

    Parameters
    ----------
    staging : Path
        The staged, executed book of ``make book`` (``_build/src``).
    target : Path
        The folder of the print copy (``_build/pdf/src``); replaced if it exists.
    """
    import yaml

    if target.exists():
        shutil.rmtree(target)
    shutil.copytree(staging, target, symlinks=True, ignore=shutil.ignore_patterns("_build", ".*"))
    toc = yaml.safe_load((staging / "_toc.yml").read_text(encoding="utf-8"))
    (target / "_toc.yml").write_text(yaml.safe_dump(print_toc(toc), sort_keys=False), encoding="utf-8")
    config = yaml.safe_load((staging / "_config.yml").read_text(encoding="utf-8"))
    (target / "_config.yml").write_text(
        yaml.safe_dump(print_config(config, commit_date()), sort_keys=False), encoding="utf-8"
    )
    title = config.get("title", "The book")
    (target / f"{PRINT_ROOT}.md").write_text(f"# {title}\n", encoding="utf-8")
    # links to the pages left out become words
    for page in target.rglob("*.md"):
        text = page.read_text(encoding="utf-8")
        if _EXCLUDED_LINK.search(text):
            page.write_text(_EXCLUDED_LINK.sub(_EXCLUDED_TEXT, text), encoding="utf-8")
    # LaTeX sets the bibliography at the end of the book under its own title: the heading
    # above the directive would stand empty in the introduction
    intro = target / f"{toc['root']}.md"
    if intro.is_file():
        text = intro.read_text(encoding="utf-8")
        intro.write_text(_REFERENCES_HEADING.sub("\n```{bibliography}", text), encoding="utf-8")
    return target


def _pdf_pages(path: Path) -> int | None:
    """Number of pages of the PDF at ``path`` (read with ``pdfinfo`` if it is installed)."""
    if shutil.which("pdfinfo") is None:
        return None
    completed = subprocess.run(["pdfinfo", str(path)], capture_output=True, text=True)
    match = re.search(r"^Pages:\s+(\d+)", completed.stdout, re.MULTILINE)
    return int(match.group(1)) if match else None


def _latex_errors(latex_dir: Path) -> list[str]:
    """The first lines of the LaTeX errors ("! ...") in the log of the book."""
    log = latex_dir / PDF_NAME.replace(".pdf", ".log")
    if not log.is_file():
        return []
    lines = log.read_text(encoding="utf-8", errors="replace").splitlines()
    return [line for line in lines if line.startswith("! ")][:20]


def build_pdf(build_root: Path) -> PdfBuild:
    """Typeset ``build_root/_build/src`` into ``build_root/_build/pdf/book.pdf`` (see the module docstring).

    Parameters
    ----------
    build_root : Path
        The folder whose ``_build/src`` holds the book made by ``make book`` (the repository
        or a fresh clone).
    """
    build_dir = build_root.resolve() / "_build"
    staging = build_dir / "src"
    start = time.perf_counter()
    if not (staging / "_config.yml").is_file() or not any((staging / "notebooks").glob("*.ipynb")):
        return PdfBuild(2, 0.0, error=f"{staging} holds no executed book: run `make book` first")
    missing = missing_tools()
    if missing:
        return PdfBuild(
            2, 0.0, error=(f"{', '.join(missing)} not found: install the Debian packages {' '.join(DEBIAN_PACKAGES)}")
        )
    pdf_dir = build_dir / "pdf"
    pdf_dir.mkdir(parents=True, exist_ok=True)
    source = stage_for_print(staging, pdf_dir / "src")
    # LaTeX stops at an error instead of asking (latexmkrc passes $LATEXOPTS to xelatex)
    environment = dict(os.environ, LATEXOPTS=os.environ.get("LATEXOPTS", "-interaction=nonstopmode -halt-on-error"))
    try:
        returncode, warnings, _, _ = jupyter_book_build(
            source,
            pdf_dir,
            pdf_dir / "jupyter-book-pdf.log",
            ("--builder", "pdflatex", "--all"),
            env=environment,
            timeout_s=TIMEOUT_S,
        )
    except subprocess.TimeoutExpired:
        return PdfBuild(1, time.perf_counter() - start, error=f"the LaTeX build took longer than {TIMEOUT_S} s")
    latex_dir = pdf_dir / "_build" / "latex"
    built = latex_dir / PDF_NAME
    seconds = time.perf_counter() - start
    if returncode != 0 or not built.is_file():
        errors = _latex_errors(latex_dir)
        return PdfBuild(
            1,
            seconds,
            warnings=warnings,
            error="LaTeX build failed"
            + (
                ": " + "; ".join(errors)
                if errors
                else f" (exit code {returncode}); see {pdf_dir / 'jupyter-book-pdf.log'}"
            ),
        )
    target = pdf_dir / PDF_NAME
    shutil.copy2(built, target)
    html_dir = build_dir / "html"
    if html_dir.is_dir():
        shutil.copy2(built, html_dir / PDF_NAME)
    return PdfBuild(
        1 if warnings else 0,
        seconds,
        pdf=str(target),
        pages=_pdf_pages(target),
        warnings=warnings,
        error=f"{len(warnings)} warning(s)" if warnings else None,
    )


def main(argv: list[str] | None = None) -> int:
    """The command ``python -m microscope_support.book.pdf``: build the PDF, write its JSON
    report, print the outcome; the exit code of :class:`PdfBuild`.

    Parameters
    ----------
    argv : list of str, optional
        The command-line arguments (``--build-root DIR``); default ``sys.argv[1:]``.
    """
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--build-root",
        type=Path,
        default=REPO_ROOT,
        help="directory whose _build/src holds the book made by `make book` (default: the repository)",
    )
    args = parser.parse_args(argv)
    print(f"Typesetting {args.build_root.resolve() / '_build' / 'src'} with xelatex", flush=True)
    result = build_pdf(args.build_root)
    report = args.build_root.resolve() / "_build" / "pdf" / "pdf-build-report.json"
    if report.parent.is_dir():
        report.write_text(json.dumps(asdict(result), indent=2))
    for line in result.warnings:
        print(f"  {line}", file=sys.stderr)
    if result.returncode != 0:
        print(f"The PDF build failed: {result.error}", file=sys.stderr)
        return result.returncode
    pages = f", {result.pages} pages" if result.pages else ""
    print(f"The PDF is in {result.pdf}{pages} ({result.seconds:.0f} s); a copy is next to the HTML.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
