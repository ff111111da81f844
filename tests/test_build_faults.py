"""Faults during a book build (issue 13) and rebuilds that redo only what changed (issue 11).

A failing chapter, an interrupted build (SIGINT/SIGTERM) or two builds at once in one
build root never leave a half-written or mixed book: the previous complete book stays
until a new one is complete, and no kernel is left behind. The tests run the real build
script (``python -m microscope_support.book.build``) on a tiny book of their own
(``--source-root``), so they take seconds, not minutes.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from microscope_support.book import build as book_build
from tests.book_pipeline import REPO_ROOT

CONFIG = """\
title: A tiny book
author: the tests
only_build_toc_files: true
exclude_patterns: [_build]
execute:
  execute_notebooks: "off"
"""


def make_book(root: Path, chapters: dict[str, str]) -> Path:
    """A book at ``root`` whose chapters ``{stem: code of its one work cell}`` each declare
    ``design_overrides: dict = {}`` and ``x: int = 1`` (a notebook that is not one of the book's
    chapters: its parameters cell declares it)."""
    (root / "notebooks").mkdir(parents=True, exist_ok=True)
    (root / "book").mkdir(exist_ok=True)
    (root / "_config.yml").write_text(CONFIG)
    toc = (
        "format: jb-book\nroot: book/intro\nchapters:\n"
        + "".join(f"  - file: notebooks/{stem}\n" for stem in chapters)
        + "  - file: book/rerun\n  - file: book/build-parameters\n"
    )
    (root / "_toc.yml").write_text(toc)
    (root / "book" / "intro.md").write_text("# A tiny book\n")
    (root / "book" / "rerun.md").write_text("(rerun)=\n# Re-running\n")
    (root / "book" / "build-parameters.md").write_text("(build-parameters)=\n# Parameters of this build\n")
    for stem, code in chapters.items():
        notebook = nbformat.v4.new_notebook()
        notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        notebook.cells = [
            nbformat.v4.new_markdown_cell(f"# Chapter {stem}"),
            nbformat.v4.new_code_cell(
                "design_overrides: dict = {}\nx: int = 1  # a number", metadata={"tags": ["parameters"]}
            ),
            nbformat.v4.new_code_cell(code),
        ]
        nbformat.write(notebook, root / "notebooks" / f"{stem}.ipynb")
    return root


@pytest.fixture(scope="module")
def package_copy(tmp_path_factory) -> Path:
    """A snapshot of the package and its data (``<copy>/src/microscope_support``, ``<copy>/data``)
    that the builds of this module import: the HTML's key includes the package's files
    (and a chapter's cache check the modules it imports), which must not change under a
    test that checks what is reused."""
    return _copy_package(tmp_path_factory.mktemp("package-copy"))


def _copy_package(root: Path) -> Path:
    """The package's source and data copied to ``root`` (for builds whose chapters import it)."""
    shutil.copytree(
        REPO_ROOT / "src" / "microscope_support",
        root / "src" / "microscope_support",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    shutil.copytree(REPO_ROOT / "data", root / "data")
    return root


def start_build(source: Path, build_root: Path, *args: str, package: Path | None = None) -> subprocess.Popen:
    env = dict(os.environ)
    if package is not None:  # the build, its workers and their kernels import the snapshot
        env["PYTHONPATH"] = str(package / "src")
        env.pop("MICROSCOPE_SUPPORT_DATA", None)
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "microscope_support.book.build",
            "--source-root",
            str(source),
            "--build-root",
            str(build_root),
            *args,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=source,
        env=env,
    )


def run_build(
    source: Path, build_root: Path, *args: str, timeout: float = 240, package: Path | None = None
) -> subprocess.CompletedProcess:
    process = start_build(source, build_root, *args, package=package)
    stdout, stderr = process.communicate(timeout=timeout)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


def previous_book(build_root: Path) -> dict[Path, str]:
    """A 'previous complete book' in ``build_root/_build``: marker files to check afterwards."""
    files = {
        build_root / "_build" / "html" / "index.html": "<html>the previous book</html>",
        build_root / "_build" / "src" / "notebooks" / "ch_a.ipynb": "previous executed copy",
        build_root / "_build" / "book-build-report.json": json.dumps({"book_key": "previous"}),
    }
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return files


def assert_unchanged(files: dict[Path, str]) -> None:
    for path, text in files.items():
        assert path.read_text() == text, f"{path} was changed"


def assert_no_leftovers(build_root: Path) -> None:
    build_dir = build_root / "_build"
    assert not list(build_dir.glob(".work-*")), "a work folder was left behind"
    assert not (build_dir / ".previous").exists()


def alive(pid: int) -> bool:
    return book_build._alive(pid)


# --- a failing chapter ---------------------------------------------------------------------


def test_a_failing_chapter_leaves_the_previous_book(tmp_path):
    source = make_book(tmp_path / "book", {"ch_a": "x = 2", "ch_b": "raise ValueError('Mmic = -1 is out of range')"})
    build_root = tmp_path / "out"
    previous = previous_book(build_root)
    completed = run_build(source, build_root)
    assert completed.returncode == 1, completed.stdout + completed.stderr
    assert "Notebook notebooks/ch_b.ipynb failed: cell" in completed.stderr
    assert "ValueError: Mmic = -1 is out of range" in completed.stderr
    assert "The previous book, if any, is unchanged" in completed.stderr
    assert_unchanged(previous)
    assert_no_leftovers(build_root)
    failed = nbformat.read(build_root / "_build" / "failed" / "ch_b.ipynb", as_version=4)
    assert any(output.get("output_type") == "error" for cell in failed.cells for output in cell.get("outputs", []))
    cache = build_root / "_build" / "cache"
    assert (cache / "ch_a.json").is_file() and not (cache / "ch_b.json").exists()  # the good chapter is kept


# --- interrupts ----------------------------------------------------------------------------


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_build_stops_its_kernels_and_leaves_the_previous_book(tmp_path, signum):
    pid_file = tmp_path / "kernel.pid"
    code = (
        "import os, subprocess, time\n"
        "helper = subprocess.Popen(['sleep', '300'])  # as a chapter's own worker process would\n"
        f"open({str(pid_file)!r}, 'w').write(f'{{os.getpid()}} {{helper.pid}}')\n"
        "time.sleep(300)"
    )
    source = make_book(tmp_path / "book", {"ch_a": code})
    build_root = tmp_path / "out"
    previous = previous_book(build_root)
    process = start_build(source, build_root)
    deadline = time.monotonic() + 120
    while not (pid_file.is_file() and len(pid_file.read_text().split()) == 2):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the chapter did not start"
        time.sleep(0.2)
    kernel, helper = (int(pid) for pid in pid_file.read_text().split())
    assert alive(kernel) and alive(helper)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 128 + signum, stdout + stderr
    assert f"Build interrupted by {signal.Signals(signum).name}" in stderr
    deadline = time.monotonic() + 10
    while (alive(kernel) or alive(helper)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not alive(kernel), "the kernel was left running"
    assert not alive(helper), "a process the kernel started was left running"
    assert_unchanged(previous)
    assert_no_leftovers(build_root)
    # the lock was released: a check of the same build root does not wait
    again = run_build(source, build_root, "--no-wait", "--check-only", timeout=120)
    assert again.returncode == 0, again.stderr


# --- two builds at once, and rebuilds that reuse what did not change -------------------------


def test_two_builds_at_once_never_mix_and_an_unchanged_rebuild_reuses_everything(tmp_path, package_copy):
    go = tmp_path / "go"
    started = tmp_path / "started"
    code = (
        "import os, time\n"
        f"open({str(started)!r}, 'w').write('1')\n"
        f"while not os.path.exists({str(go)!r}):\n"
        "    time.sleep(0.1)\n"
        "print('chapter a', x)"
    )
    source = make_book(tmp_path / "book", {"ch_a": code, "ch_b": "print('chapter b', x)"})
    build_root = tmp_path / "out"
    first = start_build(source, build_root, package=package_copy)
    deadline = time.monotonic() + 120
    while not started.is_file():
        assert first.poll() is None, first.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.2)

    refused = run_build(source, build_root, "--no-wait", timeout=120, package=package_copy)
    assert refused.returncode == 1
    assert "another book build is running" in refused.stderr and f"pid {first.pid}" in refused.stderr
    assert not (build_root / "_build" / "html").exists()

    waiting = start_build(source, build_root, package=package_copy)
    deadline = time.monotonic() + 120
    lines = []
    while not any("Waiting for the book build already running" in line for line in lines):
        assert waiting.poll() is None and time.monotonic() < deadline, waiting.communicate()
        lines.append(waiting.stdout.readline())
    go.write_text("go")
    stdout, stderr = first.communicate(timeout=240)
    assert first.returncode == 0, stdout + stderr
    assert re.search(r"notebooks/ch_a\.ipynb\s+[\d.]+\s+ok", stdout)
    second_out, second_err = waiting.communicate(timeout=240)
    assert waiting.returncode == 0, second_out + second_err
    # the second build, waiting for the first, found nothing changed: nothing re-executed
    assert "reused notebooks/ch_a.ipynb" in second_out and "reused notebooks/ch_b.ipynb" in second_out
    assert "Nothing changed since the last build" in second_out and "executed notebooks/" not in second_out
    page = (build_root / "_build" / "html" / "notebooks" / "ch_a.html").read_text()
    assert "chapter a" in page
    assert_no_leftovers(build_root)

    # one chapter's parameter changed: that chapter alone is re-executed, the HTML rebuilt
    params = tmp_path / "params.yaml"
    params.write_text("notebooks:\n  ch_b:\n    x: 7\n")
    changed = run_build(source, build_root, "--params", str(params), package=package_copy)
    assert changed.returncode == 0, changed.stdout + changed.stderr
    assert re.search(r"executed notebooks/ch_b\.ipynb in\s+[\d.]+ s: ok", changed.stdout)
    assert "chapter b 7" in (build_root / "_build" / "html" / "notebooks" / "ch_b.html").read_text()
    report = json.loads((build_root / "_build" / "book-build-report.json").read_text())
    assert "reused notebooks/ch_a.ipynb" in changed.stdout
    assert "executed notebooks/ch_a.ipynb" not in changed.stdout
    assert [run["reused"] for run in report["notebooks"]] == [True, False]

    assert_no_leftovers(build_root)


def test_a_module_edit_re_runs_the_chapters_that_import_it_and_a_book_edit_only_the_html(tmp_path):
    """A docstring edited in damper/ re-runs the chapter whose kernel imported it and not
    the other; an edit of a package file no kernel imports (book/pdf.py) re-runs no
    chapter, only the HTML; a prose edit reads that page again, not the book."""
    package = _copy_package(tmp_path / "package")
    code_a = "import microscope_support.damper.parameters\nprint('chapter a', x)"
    source = make_book(tmp_path / "book", {"ch_a": code_a, "ch_b": "print('chapter b', x)"})
    (source / "book" / "prose.md").write_text("# Prose\n\nFirst words.\n")
    toc = (source / "_toc.yml").read_text() + "  - file: book/prose\n"
    (source / "_toc.yml").write_text(toc)
    build_root = tmp_path / "out"
    first = run_build(source, build_root, package=package)
    assert first.returncode == 0, first.stdout + first.stderr
    report = json.loads((build_root / "_build" / "book-build-report.json").read_text())
    assert "microscope_support/damper/parameters.py" in report["chapter_modules"]["ch_a"]
    assert report["chapter_modules"]["ch_b"] == []  # the chapter imports nothing of the package

    damper = package / "src" / "microscope_support" / "damper" / "parameters.py"
    damper.write_text(damper.read_text().replace('"""', '"""(A docstring edited.) ', 1))
    again = run_build(source, build_root, package=package)
    assert again.returncode == 0, again.stdout + again.stderr
    assert re.search(r"executed notebooks/ch_a\.ipynb in\s+[\d.]+ s: ok", again.stdout)
    assert "reused notebooks/ch_b.ipynb" in again.stdout and "executed notebooks/ch_b" not in again.stdout

    pdf = package / "src" / "microscope_support" / "book" / "pdf.py"
    pdf.write_text(pdf.read_text() + "\n# an edit no chapter imports\n")
    html_only = run_build(source, build_root, package=package)
    assert html_only.returncode == 0, html_only.stdout + html_only.stderr
    assert "executed notebooks/" not in html_only.stdout and "Nothing changed" not in html_only.stdout
    assert "Building the HTML" in html_only.stdout

    (source / "book" / "prose.md").write_text("# Prose\n\nOther words.\n")
    prose = run_build(source, build_root, package=package)
    assert prose.returncode == 0, prose.stdout + prose.stderr
    assert "executed notebooks/" not in prose.stdout
    assert "Other words." in (build_root / "_build" / "html" / "book" / "prose.html").read_text()
    report = json.loads((build_root / "_build" / "book-build-report.json").read_text())
    assert report["html"]["read"] == "0 added, 1 changed, 0 removed", report["html"]
    assert_no_leftovers(build_root)


def test_a_module_edited_while_its_chapter_ran_still_publishes_the_book_and_re_runs_next_time(tmp_path):
    """The run is kept for this book but not cached: the next build runs the chapter again."""
    package = _copy_package(tmp_path / "package")
    # the chapter saves a module it imported while it runs (as an editor would)
    code_a = (
        "import os, time, microscope_support.damper.parameters as module\n"
        "os.utime(module.__file__, (time.time() + 2, time.time() + 2))\nprint('chapter a', x)"
    )
    source = make_book(tmp_path / "book", {"ch_a": code_a, "ch_b": "print('chapter b', x)"})
    build_root = tmp_path / "out"
    first = run_build(source, build_root, package=package)
    assert first.returncode == 0, first.stdout + first.stderr
    assert "not cached notebooks/ch_a.ipynb" in first.stdout and "Traceback" not in first.stderr
    assert "chapter a" in (build_root / "_build" / "html" / "notebooks" / "ch_a.html").read_text()
    time.sleep(2.5)  # past the module's new time: the next run's edit check passes
    again = run_build(source, build_root, package=package)
    assert again.returncode == 0, again.stdout + again.stderr
    assert re.search(r"executed notebooks/ch_a\.ipynb in\s+[\d.]+ s: ok", again.stdout)
    assert "reused notebooks/ch_b.ipynb" in again.stdout
    assert_no_leftovers(build_root)


# --- the pieces: the cache check, recovery, the lock, make book's order ---------------------


def _fake_chapter(tmp_path: Path, monkeypatch) -> tuple[Path, list[Path], Path]:
    """A notebook, three 'package modules' of which the chapter imported the first two, and
    a data folder (the one in use)."""
    notebook = tmp_path / "ch.ipynb"
    notebook.write_text("{}")
    modules = []
    for name in ("imported.py", "also_imported.py", "not_imported.py"):
        modules.append(tmp_path / "package" / name)
        modules[-1].parent.mkdir(exist_ok=True)
        modules[-1].write_text('"""A module."""\n')
    data = tmp_path / "data"
    data.mkdir()
    (data / "design_variables.csv").write_text("name,value\n")
    monkeypatch.setenv("MICROSCOPE_SUPPORT_DATA", str(data))
    executed = tmp_path / "executed.ipynb"
    executed.write_text('{"cells": []}')
    return notebook, modules, executed


def test_a_chapter_is_reused_until_a_module_it_imported_changes(tmp_path, monkeypatch):
    """The cache check is keyed on exactly the modules the chapter's run imported (plus its
    notebook, parameters, data and environment): a module it did not import changes nothing."""
    notebook, (imported, also_imported, not_imported), executed = _fake_chapter(tmp_path, monkeypatch)
    cache = book_build.ChapterCache(tmp_path / "_build")

    def inputs(parameters=None, environment="env 1"):
        return book_build.ChapterInputs.of(notebook, parameters or {"x": 1}, environment)

    assert cache.lookup("ch", inputs()) is None  # never run
    cache.store("ch", inputs(), executed, 2.5, [str(imported), str(also_imported)])
    copy = cache.lookup("ch", inputs())
    assert copy is not None and copy.read_text() == executed.read_text()
    assert cache.modules("ch") == [imported, also_imported] and cache.seconds() == {"ch": 2.5}

    not_imported.write_text('"""A module, its docstring edited."""\n')
    assert cache.lookup("ch", inputs()) == copy
    # a new cache object reads the same database: the next build decides the same
    assert book_build.ChapterCache(tmp_path / "_build").lookup("ch", inputs()) == copy

    also_imported.write_text('"""A module, its docstring edited."""\n')
    assert cache.lookup("ch", inputs()) is None
    cache.store("ch", inputs(), executed, 2.5, [str(imported), str(also_imported)])
    assert cache.lookup("ch", inputs()) == copy

    assert cache.lookup("ch", inputs({"x": 2})) is None  # another parameter
    assert cache.lookup("ch", inputs(environment="env 2")) is None  # another package installed
    (tmp_path / "data" / "design_variables.csv").write_text("name,value\nTAy,1\n")
    assert cache.lookup("ch", inputs()) is None  # the data
    cache.store("ch", inputs(), executed, 2.5, [str(imported)])
    (tmp_path / "data" / "new.csv").write_text("a\n")
    assert cache.lookup("ch", inputs()) is None  # a data file added
    cache.store("ch", inputs(), executed, 2.5, [str(imported)])
    notebook.write_text('{"cells": []}')
    assert cache.lookup("ch", inputs()) is None  # the notebook
    cache.store("ch", inputs(), executed, 2.5, [str(imported)])
    imported.unlink()
    assert cache.lookup("ch", inputs()) is None  # a module it imported is gone


def test_a_module_edited_while_the_chapter_ran_leaves_it_uncached(tmp_path, monkeypatch):
    notebook, (imported, _, _), executed = _fake_chapter(tmp_path, monkeypatch)
    cache = book_build.ChapterCache(tmp_path / "_build")
    inputs = book_build.ChapterInputs.of(notebook, {}, "env")
    started = time.time()
    os.utime(imported, (started + 5, started + 5))  # saved while the run was going on
    cache.store("ch", inputs, executed, 1.0, [str(imported)], since=started)
    assert cache.lookup("ch", inputs) is None and not (cache.folder / "ch.json").exists()
    cache.store("ch", inputs, executed, 1.0, [str(imported)], since=started + 10)
    assert cache.lookup("ch", inputs) is not None


def test_a_run_that_did_not_record_its_imports_depends_on_the_whole_package(tmp_path, monkeypatch):
    notebook, (imported, _, not_imported), executed = _fake_chapter(tmp_path, monkeypatch)
    monkeypatch.setattr(book_build, "PACKAGE_DIR", imported.parent)
    cache = book_build.ChapterCache(tmp_path / "_build")
    inputs = book_build.ChapterInputs.of(notebook, {}, "env")
    cache.store("ch", inputs, executed, 1.0, None)
    assert cache.lookup("ch", inputs) is not None
    not_imported.write_text("K = 2\n")
    assert cache.lookup("ch", inputs) is None


def test_a_damaged_dependency_database_runs_every_chapter_again(tmp_path, monkeypatch):
    notebook, (imported, _, _), executed = _fake_chapter(tmp_path, monkeypatch)
    cache = book_build.ChapterCache(tmp_path / "_build")
    inputs = book_build.ChapterInputs.of(notebook, {}, "env")
    cache.store("ch", inputs, executed, 1.0, [str(imported)])
    (cache.folder / cache.DB_NAME).write_text('{"chapter:ch": {"_val')  # cut short
    assert book_build.ChapterCache(tmp_path / "_build").lookup("ch", inputs) is None


def test_the_kernel_records_the_package_modules_it_imported(tmp_path):
    """The cell the build appends to a chapter, run as a kernel runs it."""
    record = tmp_path / "imports.json"
    source = book_build._IMPORTS_CELL.format(path=str(record))
    code = "import json, microscope_support.validity, microscope_support.book.chapters.ch2_model\n" + source
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120, cwd=tmp_path)
    files = json.loads(record.read_text())
    names = {book_build._package_relative(file) for file in files}
    assert "microscope_support/validity.py" in names and "microscope_support/__init__.py" in names
    # a chapter module's declarations, read as resources, count as what the chapter used
    assert {
        "microscope_support/book/chapters/ch2_model.csv",
        "microscope_support/book/chapters/ch2_model_tables.yaml",
    } <= names
    assert "microscope_support/book/chapter_times.csv" not in names
    assert "microscope_support/damper/robust.py" not in names and "microscope_support/book/build.py" not in names
    assert all(Path(file).is_file() for file in files)


def test_sync_rewrites_only_what_changed(tmp_path):
    source, target = tmp_path / "source", tmp_path / "target"
    (source / "book").mkdir(parents=True)
    (source / "book" / "intro.md").write_text("# Intro\n")
    (source / "book" / "prose.md").write_text("# Prose\n")
    (source / "vendor-target").mkdir()
    (source / "_vendor").symlink_to(source / "vendor-target", target_is_directory=True)
    assert sorted(book_build.sync_tree(source, target)) == ["_vendor", "book/intro.md", "book/prose.md"]
    os.utime(target / "book" / "intro.md", (1_000_000, 1_000_000))
    (source / "book" / "prose.md").write_text("# Prose, edited\n")
    (source / "book" / "new.md").write_text("# New\n")
    (target / "book" / "stale.md").write_text("# Removed from the book\n")
    changed = book_build.sync_tree(source, target)
    assert sorted(changed) == ["book/new.md", "book/prose.md", "book/stale.md"]
    assert (target / "book" / "intro.md").stat().st_mtime == 1_000_000  # untouched: Sphinx does not read it again
    assert (target / "book" / "prose.md").read_text() == "# Prose, edited\n"
    assert not (target / "book" / "stale.md").exists() and (target / "_vendor").is_symlink()
    assert book_build.sync_tree(source, target) == []


def test_pages_pasting_values_of_a_changed_notebook_are_read_again(tmp_path):
    (tmp_path / "book").mkdir()
    pages = {
        "conclusions.md": "see {glue:text}`../notebooks/ch4_design_studies.ipynb::gain:.1f` %\n",
        "figure.md": ":::{glue:figure} ../notebooks/ch5_tuned_mass_damper.ipynb::response\n:::\n",
        "prose.md": "No glue here; a colon fence :::{note}\n:::\n",
    }
    for name, text in pages.items():
        (tmp_path / "book" / name).write_text(text)
        os.utime(tmp_path / "book" / name, (1_000_000, 1_000_000))
    assert book_build._touch_cross_glue_pages(tmp_path, ["book/prose.md"]) == []
    touched = book_build._touch_cross_glue_pages(tmp_path, ["notebooks/ch4_design_studies.ipynb"])
    assert touched == ["book/conclusions.md"]
    assert (tmp_path / "book" / "conclusions.md").stat().st_mtime > 1_000_000
    assert (tmp_path / "book" / "figure.md").stat().st_mtime == 1_000_000


def test_shared_key_changes_with_a_package_file_and_with_the_data(tmp_path, monkeypatch):
    package = tmp_path / "package"
    package.mkdir()
    (package / "model.py").write_text("K = 1\n")
    (package / "__pycache__").mkdir()
    data = tmp_path / "data"
    data.mkdir()
    (data / "design_variables.csv").write_text("name,value\n")
    monkeypatch.setattr(book_build, "PACKAGE_DIR", package)
    monkeypatch.setenv("MICROSCOPE_SUPPORT_DATA", str(data))
    key = book_build.shared_inputs_key()
    (package / "__pycache__" / "model.cpython-311.pyc").write_bytes(b"compiled")
    assert book_build.shared_inputs_key() == key  # compiled files are not sources
    (package / "model.py").write_text("K = 2\n")
    package_changed = book_build.shared_inputs_key()
    assert package_changed != key
    (data / "design_variables.csv").write_text("name,value\nTAy,1\n")
    assert book_build.shared_inputs_key() != package_changed


def test_recover_moves_back_a_book_left_half_swapped(tmp_path):
    build_dir = tmp_path / "_build"
    (build_dir / ".previous" / "html").mkdir(parents=True)
    (build_dir / ".previous" / "html" / "index.html").write_text("old book")
    (build_dir / ".work-1-2" / "src").mkdir(parents=True)
    book_build.recover(build_dir)
    assert (build_dir / "html" / "index.html").read_text() == "old book"
    assert not (build_dir / ".previous").exists() and not list(build_dir.glob(".work-*"))


def test_publish_replaces_the_whole_book(tmp_path):
    build_dir = tmp_path / "_build"
    for name in ("html", "src", "logs"):
        (build_dir / name).mkdir(parents=True)
        (build_dir / name / "old.txt").write_text("old")
    work = build_dir / ".work-1-2"
    for name in ("html", "src"):
        (work / name).mkdir(parents=True)
        (work / name / "new.txt").write_text("new")
    (work / "report.json").write_text("{}")
    book_build.publish(work, build_dir, {"book-build-report.json": work / "report.json"})
    assert (build_dir / "html" / "new.txt").is_file() and not (build_dir / "html" / "old.txt").exists()
    assert (build_dir / "src" / "new.txt").is_file() and not (build_dir / "logs").exists()
    assert (build_dir / "book-build-report.json").read_text() == "{}"
    assert not (build_dir / ".previous").exists()


def test_the_lock_refuses_a_second_holder(tmp_path):
    with book_build.build_lock(tmp_path / "_build"):
        holder = (tmp_path / "_build" / ".build.lock").read_text()
        assert holder.startswith(f"pid {os.getpid()}")
        child = subprocess.run(
            [
                sys.executable,
                "-c",
                "import sys; from pathlib import Path; from microscope_support.book.build import build_lock, BuildLocked\n"
                "try:\n"
                f"    with build_lock(Path({str(tmp_path / '_build')!r}), wait=False): sys.exit(0)\n"
                "except BuildLocked as error:\n"
                "    print(error); sys.exit(3)",
            ],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert child.returncode == 3 and f"pid {os.getpid()}" in child.stdout
    with book_build.build_lock(tmp_path / "_build", wait=False):
        pass  # released


def test_make_book_validates_params_before_vendoring_mathjax(tmp_path):
    dry = subprocess.run(
        ["make", "-n", "book", f"PARAMS={tmp_path / 'p.yaml'}"],
        capture_output=True,
        text=True,
        cwd=REPO_ROOT,
        timeout=60,
    )
    lines = dry.stdout.splitlines()
    check = next(i for i, line in enumerate(lines) if "--check-only" in line and "p.yaml" in line)
    vendor = next(i for i, line in enumerate(lines) if "mathjax" in line or "npm pack" in line)
    build = next(i for i, line in enumerate(lines) if "book.build" in line and "--check-only" not in line)
    assert check < vendor < build, dry.stdout


def test_check_only_stops_after_the_validation(tmp_path):
    source = make_book(tmp_path / "book", {"ch_a": "x"})
    bad = tmp_path / "bad.yaml"
    bad.write_text("notebooks:\n  ch_a:\n    y: 3\n    x: eleven\n")
    completed = run_build(source, tmp_path / "out", "--check-only", "--params", str(bad), timeout=120)
    assert completed.returncode == 2
    assert "notebooks.ch_a.y = 3: unknown parameter of ch_a" in completed.stderr
    assert "notebooks.ch_a.x = 'eleven': wrong type (str); allowed: int" in completed.stderr
    assert not (tmp_path / "out" / "_build").exists()


def test_a_killed_build_leaves_no_kernel_and_the_next_build_cleans_up(tmp_path):
    """SIGKILL cannot be caught: the workers notice their build is gone and stop their
    kernels; the next build removes the work folder the killed one left."""
    pid_file = tmp_path / "kernel.pid"
    code = (
        "import os, subprocess, time\n"
        "helper = subprocess.Popen(['sleep', '300'])\n"
        f"open({str(pid_file)!r}, 'w').write(f'{{os.getpid()}} {{helper.pid}}')\n"
        "time.sleep(300)"
    )
    source = make_book(tmp_path / "book", {"ch_a": code})
    build_root = tmp_path / "out"
    previous = previous_book(build_root)
    process = start_build(source, build_root)
    deadline = time.monotonic() + 120
    while not (pid_file.is_file() and len(pid_file.read_text().split()) == 2):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the chapter did not start"
        time.sleep(0.2)
    kernel, helper = (int(pid) for pid in pid_file.read_text().split())
    process.kill()
    process.communicate(timeout=60)
    deadline = time.monotonic() + 20
    while (alive(kernel) or alive(helper)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not alive(kernel) and not alive(helper), "a kernel outlived its killed build"
    assert_unchanged(previous)
    assert list((build_root / "_build").glob(".work-*")), "expected the killed build's work folder"
    (source / "notebooks" / "ch_a.ipynb").unlink()
    make_book(source, {"ch_a": "raise RuntimeError('stop here')"})
    again = run_build(source, build_root, timeout=240)
    assert again.returncode == 1 and "RuntimeError: stop here" in again.stderr
    assert_unchanged(previous)
    assert_no_leftovers(build_root)
