"""Jupyter Book's ``build`` command as the book runs it: pages read and written on every core,
with fewer garbage collections.

Two settings that ``jupyter-book build`` does not offer on its command line:

- **Parallel reading and writing** (Sphinx's ``-j``, :func:`sphinx_jobs`). Sphinx reads in
  parallel only where every extension declares itself safe for it, and
  ``sphinx_multitoc_numbering`` declares nothing. It is safe: it replaces the section
  numbering of Sphinx's toctree collector at ``builder-inited``, in the main process before
  the readers fork, and the numbering runs in the main process after reading. :func:`main`
  declares it so (for any book: Jupyter Book adds the extension to every configuration). A
  book with another extension that declares nothing is read and written serially, as Sphinx
  would, without Sphinx's warning.
- **Fewer cyclic garbage collections** (:data:`GC_THRESHOLDS`). Every ``{numref}`` makes
  Sphinx unpickle the doctree of the page it points to; each unpickling allocates enough
  objects to start full collections over the whole environment, which took about a third of
  the HTML build's CPU time (the book's doctrees are about 10 MB, its process under 1 GB).

Run as ``python -m microscope_support.book.sphinx_parallel build SOURCE ...`` with the
arguments of ``jupyter-book``, as :func:`microscope_support.book.build.jupyter_book_build`
does for the HTML and the PDF.
"""

from __future__ import annotations

import functools
import gc
import os
from collections.abc import Callable
from typing import Any

__all__ = ["GC_THRESHOLDS", "MAX_JOBS", "sphinx_jobs", "main"]

#: Allocations before a young-generation collection, and the two older generations' counts
#: (Python's defaults are 700, 10, 10).
GC_THRESHOLDS = (100_000, 50, 1_000)

#: At most this many Sphinx processes (each holds a copy of the environment).
MAX_JOBS = 4

_multitoc_setup: Callable[[Any], Any]


def sphinx_jobs() -> int:
    """The number of Sphinx processes: the cores this process may use, at most :data:`MAX_JOBS`."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, min(cores, MAX_JOBS))


def _numbering_setup(app) -> dict[str, bool]:
    _multitoc_setup(app)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


def _parallel_allowed(app, typ: str) -> bool:
    """Sphinx's check of the extensions for parallel reading or writing, without its warning
    (which ``-W`` makes an error): a book with an extension that does not declare itself safe
    (Jupyter Book's default configuration has two) is read and written serially."""
    unsafe = [ext.name for ext in app.extensions.values() if not getattr(ext, f"parallel_{typ}_safe", None)]
    if unsafe:
        print(f"Sphinx {typ}s serially: {', '.join(unsafe)} not declared safe for parallel {typ}ing", flush=True)
    return not unsafe


def main(argv: list[str] | None = None) -> None:
    """``jupyter-book`` with ``argv``, Sphinx on :func:`sphinx_jobs` processes.

    Parameters
    ----------
    argv : list of str, optional
        The arguments of ``jupyter-book`` (``["build", SOURCE, "--path-output", OUT, ...]``;
        default the command line's).
    """
    global _multitoc_setup
    gc.set_threshold(*GC_THRESHOLDS)
    import jupyter_book.sphinx
    import sphinx.application
    import sphinx_multitoc_numbering
    from jupyter_book.cli.main import main as command_line

    _multitoc_setup = sphinx_multitoc_numbering.setup
    sphinx_multitoc_numbering.setup = _numbering_setup
    sphinx.application.Sphinx.is_parallel_allowed = _parallel_allowed  # type: ignore[method-assign]
    # The command line calls build_sphinx without jobs (one process); it looks the function
    # up in its module at each build.
    jupyter_book.sphinx.build_sphinx = functools.partial(jupyter_book.sphinx.build_sphinx, jobs=sphinx_jobs())
    command_line(argv)


if __name__ == "__main__":
    main()
