"""The benchmark commands work as the README writes them (issue 16): every
``benchmarks/benchmark_*.py`` runs as a script, ``.venv/bin/python benchmarks/<name>.py``,
from any working directory (not only as ``python -m benchmarks.<name>``). ``--help`` imports
everything the script imports at module level and parses its options, without timing
anything (the benchmarks themselves take minutes and are not tests)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
SCRIPTS = sorted(BENCHMARKS.glob("benchmark_*.py"))


def test_there_are_benchmark_scripts():
    assert len(SCRIPTS) >= 7


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_the_benchmark_runs_as_a_script(script, tmp_path):
    run = subprocess.run(
        [sys.executable, str(script), "--help"], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith("usage:"), run.stdout[:500]
