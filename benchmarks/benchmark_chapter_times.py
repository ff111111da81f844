"""Run time of each chapter notebook at its defaults and with the ``smoke`` preset.

Run from the repository root (a benchmark, not a test: chapter 4 at its defaults takes
about two minutes), under ``nice`` on a shared machine::

    nice .venv/bin/python benchmarks/benchmark_chapter_times.py [--chapters ch4_design_studies ...]
        [--write-package-data]

Each chapter runs through the book build's papermill runner
(:func:`microscope_support.book.build._execute_notebook`, the same call as
``microscope-support chapter``) in a fresh temporary folder, once with its defaults and once
with the parameters of :data:`microscope_support.book.presets.PRESETS` ``["smoke"]``. The
wall time includes the kernel start; the CPU time (user + system of this process and of the
kernel it starts, from :func:`resource.getrusage`; NaN where that is not available) is what
a chapter costs whatever else the machine runs: compare it on a shared machine. The table
(with the date and the machine) is printed and written to
``benchmarks/results/chapter-times-<date>.txt``; with ``--write-package-data`` the wall
times also go to
``src/microscope_support/book/chapter_times.csv``, which ``microscope-support chapter
--list-params`` reads.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGE_DATA = REPO / "src" / "microscope_support" / "book" / "chapter_times.csv"


def machine() -> str:
    """CPU model, cores and Python of this machine, in one line."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}"


def _cpu_seconds() -> float:
    """User + system CPU time of this process and its finished children [s] (NaN where
    :mod:`resource` is not available)."""
    try:
        import resource
    except ImportError:  # not on Windows
        return float("nan")
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def run_chapter(stem: str, parameters: dict, folder: Path) -> tuple[float, str | None]:
    """(seconds, error or None) of one papermill run of chapter ``stem``."""
    seconds, _, error = run_chapter_timed(stem, parameters, folder)
    return seconds, error


def run_chapter_timed(stem: str, parameters: dict, folder: Path) -> tuple[float, float, str | None]:
    """(wall seconds, CPU seconds of this process and the kernel, error or None) of one
    papermill run of chapter ``stem``."""
    from microscope_support.book import build

    folder.mkdir(parents=True)
    output = folder / f"{stem}.ipynb"
    cpu = _cpu_seconds()
    seconds, error = build._execute_notebook(
        str(REPO / "notebooks" / f"{stem}.ipynb"),
        str(output),
        parameters,
        str(folder),
        str(folder / "kernel-stderr.log"),
    )
    return seconds, _cpu_seconds() - cpu, error


def main(argv: list[str] | None = None) -> int:
    from microscope_support.book import build
    from microscope_support.book.presets import preset_parameters

    stems = build.toc_notebooks(REPO)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chapters", nargs="+", choices=stems, default=stems)
    parser.add_argument(
        "--write-package-data", action="store_true", help=f"also write {PACKAGE_DATA.relative_to(REPO)}"
    )
    args = parser.parse_args(argv)

    today = datetime.date.today().isoformat()
    where = machine()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    rows = []
    with tempfile.TemporaryDirectory(prefix="chapter-times-") as temporary:
        for stem in args.chapters:
            times, cpus = {}, {}
            for setting, parameters in (("default", {}), ("smoke", preset_parameters("smoke", stem))):
                seconds, cpu, error = run_chapter_timed(stem, parameters, Path(temporary) / f"{stem}-{setting}")
                if error is not None:
                    print(f"{stem} ({setting}) failed after {seconds:.1f} s: {error}", file=sys.stderr)
                    return 1
                times[setting], cpus[setting] = seconds, cpu
                print(f"  {stem:24s} {setting:8s} {seconds:7.1f} s  (CPU {cpu:.1f} s)", flush=True)
            rows.append((stem, times["default"], times["smoke"], cpus["default"], cpus["smoke"]))

    lines = [
        f"Chapter run times (papermill, kernel start included), {today}",
        f"machine: {where}; load average at the start {load:.1f} (2 cores shared with other jobs)",
        "",
        f"{'chapter':24s} {'default [s]':>12s} {'smoke [s]':>10s} {'default CPU [s]':>16s} {'smoke CPU [s]':>14s}",
    ]
    lines += [
        f"{stem:24s} {default:12.1f} {smoke:10.1f} {cpu_default:16.1f} {cpu_smoke:14.1f}"
        for stem, default, smoke, cpu_default, cpu_smoke in rows
    ]
    table = "\n".join(lines)
    print()
    print(table)
    results = REPO / "benchmarks" / "results" / f"chapter-times-{today}.txt"
    results.write_text(table + "\n", encoding="utf-8")
    print(f"\nwrote {results.relative_to(REPO)}")
    if args.write_package_data:
        measured = f"{today}; {where}".replace(",", ";")
        text = (
            "# Chapter run times measured by benchmarks/benchmark_chapter_times.py "
            f"(table: benchmarks/results/{results.name})\n"
            "chapter,default_s,smoke_s,measured\n"
            + "".join(f"{stem},{default:.0f},{smoke:.0f},{measured}\n" for stem, default, smoke, _, _ in rows)
        )
        PACKAGE_DATA.write_text(text, encoding="utf-8")
        print(f"wrote {PACKAGE_DATA.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
