import re
from functools import cache
from pathlib import Path

import pytest
from hypothesis import settings  # noqa: E402

# Property tests draw the same examples on every run (same inputs, same results).
settings.register_profile("reproducible", derandomize=True, deadline=None)
settings.load_profile("reproducible")

#: The work unit of the modules that read the session's small book (tests/book_pipeline.py).
SMALL_BOOK_GROUP = "small-book"


@cache
def _reads_small_book(module: Path) -> bool:
    try:
        return (
            re.search(r"from tests\.book_pipeline import (\([^)]*|[^\n]*)\bsmall_book\b", module.read_text("utf-8"))
            is not None
        )
    except (OSError, UnicodeDecodeError):
        return False


@pytest.hookimpl(tryfirst=True)
def pytest_xdist_make_scheduler(config, log):
    """``make test`` runs ``pytest -n 2 --dist loadscope``: a module's tests run on one
    worker, so that a module's fixtures (the what-if chapters a module executes once for
    all its tests) are not made again on the other; and every module that reads the
    session's small book is one work unit too, so one worker builds it once while the
    other runs the rest. (pytest-xdist's own ``loadgroup`` marks do not reach its scheduler
    under pytest 9: it rewrites a node id attribute pytest 9 no longer has.)"""
    if config.getvalue("dist") != "loadscope":
        return None
    from xdist.scheduler import LoadScopeScheduling

    root = Path(config.rootpath)

    class ModuleScheduling(LoadScopeScheduling):
        def _split_scope(self, nodeid: str) -> str:
            module = nodeid.split("::", 1)[0]
            return SMALL_BOOK_GROUP if _reads_small_book(root / module) else module

    return ModuleScheduling(config, log)
