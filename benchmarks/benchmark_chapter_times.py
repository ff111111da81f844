"""Run time of each chapter notebook at its defaults and with the ``smoke`` preset.

Run from the repository root (a benchmark, not a test: chapter 4 at its defaults takes
about two minutes), under ``nice`` on a shared machine::

    nice .venv/bin/python benchmarks/benchmark_chapter_times.py [--chapters ch4_design_studies ...]
        [--write-package-data]

Each chapter runs through the book build's papermill runner
(:func:`microscope_support.book.build._execute_notebook`, the same call as
``microscope-support chapter``) in a fresh temporary folder, once with its defaults and once
with the parameters of :data:`microscope_support.book.presets.PRESETS` ``["smoke"]``. The
wall time includes the kernel start. The table (with the date and the machine) is printed
and written to ``benchmarks/results/chapter-times-<date>.txt``; with
``--write-package-data`` the numbers also go to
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


def run_chapter(stem: str, parameters: dict, folder: Path) -> tuple[float, str | None]:
    """(seconds, error or None) of one papermill run of chapter ``stem``."""
    from microscope_support.book import build

    folder.mkdir(parents=True)
    output = folder / f"{stem}.ipynb"
    return build._execute_notebook(
        str(REPO / "notebooks" / f"{stem}.ipynb"),
        str(output),
        parameters,
        str(folder),
        str(folder / "kernel-stderr.log"),
    )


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
            times = {}
            for setting, parameters in (("default", {}), ("smoke", preset_parameters("smoke", stem))):
                seconds, error = run_chapter(stem, parameters, Path(temporary) / f"{stem}-{setting}")
                if error is not None:
                    print(f"{stem} ({setting}) failed after {seconds:.1f} s: {error}", file=sys.stderr)
                    return 1
                times[setting] = seconds
                print(f"  {stem:24s} {setting:8s} {seconds:7.1f} s", flush=True)
            rows.append((stem, times["default"], times["smoke"]))

    lines = [
        f"Chapter run times (papermill, kernel start included), {today}",
        f"machine: {where}; load average at the start {load:.1f} (2 cores shared with other jobs)",
        "",
        f"{'chapter':24s} {'default [s]':>12s} {'smoke [s]':>10s}",
    ]
    lines += [f"{stem:24s} {default:12.1f} {smoke:10.1f}" for stem, default, smoke in rows]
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
            + "".join(f"{stem},{default:.0f},{smoke:.0f},{measured}\n" for stem, default, smoke in rows)
        )
        PACKAGE_DATA.write_text(text, encoding="utf-8")
        print(f"wrote {PACKAGE_DATA.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
