"""Every command README.md shows works as written (issue 16, part 4).

The ```sh and ```python blocks of README.md are read from the file itself: a command that
is changed, added or broken there changes what runs here. Each shell command is either run
(a subprocess in a scratch directory holding a link to examples/, exit code 0 required) or
listed in SKIPPED below with the reason and the test that covers it instead; a command that
is neither fails the test, so a new README command cannot go unchecked. Python blocks run
in a fresh interpreter each, unless listed in SKIPPED_PYTHON.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

# Shell commands run by this test: the cheap command-line calls (seconds each).
RUN_PREFIXES = (
    "microscope-support evaluate",
    "microscope-support variables",
    "microscope-support check-params",
    "microscope-support chapter --list-params",
)

# Shell commands not run here (first words -> why, and what covers them instead).
SKIPPED = {
    "make book": "builds the whole book (minutes); tests/test_book_build.py builds a small book",
    "make test": "the test suite itself",
    "make wheel": "builds the wheel; tests/test_wheel.py builds it and installs it in a fresh venv",
    "make pdf": "typesets the whole book (minutes, needs TeX); tests/test_pdf.py",
    "pip install": "installs into the current environment; tests/test_wheel.py installs the wheel",
    "microscope-support chapter": "runs a chapter through papermill (chapter 4's smoke preset: about 40 s, "
    "benchmarks/results/chapter-times-*.txt); tests/test_cli.py runs `chapter`",
    "microscope-support results": "reads the notebook that `chapter` or papermill wrote above; "
    "tests/test_cli.py runs `results` on an executed chapter",
    "papermill": "executes chapter 2 (tens of seconds); tests/test_notebooks_smoke.py runs every chapter",
    "microscope-support doe": "a DoE of 65,536 designs (about a minute per configuration here); "
    "tests/test_cli_doe.py runs `doe` on small sizes, with --resume",
}

# Python blocks not run here (a string in the block -> why).
SKIPPED_PYTHON = {
    'Client("tcp://scheduler.example:8786")': "needs a running Dask scheduler; tests/test_parallel_dask.py "
    "runs model_sensitivity(client=...) on a LocalCluster",
    "client=client, resume=True": "resumes a DoE of 2^20 designs on a Dask cluster (`client` from the block "
    "above); tests/test_doe_resume.py resumes killed runs on small sizes",
    "from dask_jobqueue import SLURMCluster": "needs a batch system and dask-jobqueue / dask-kubernetes "
    "(not dependencies of the project)",
}


def readme_blocks(language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", README.read_text(encoding="utf-8"), re.M | re.S)


def shell_commands() -> list[str]:
    commands = []
    for block in readme_blocks("sh"):
        for line in block.splitlines():
            words = shlex.split(line, comments=True)
            if words:
                commands.append(shlex.join(words))
    return list(dict.fromkeys(commands))  # the quick start repeats a command of the CLI section


def classify(command: str) -> str:
    if command.startswith(RUN_PREFIXES):
        return "run"
    for prefix in SKIPPED:
        if command == prefix or command.startswith(prefix + " "):
            return "skip"
    return "unknown"


def run_command(command: str, cwd: Path) -> subprocess.CompletedProcess:
    """Run a README shell command as a user would: the console script of this environment."""
    words = shlex.split(command)
    script = Path(sys.executable).parent / words[0]
    words[0] = str(script) if script.exists() else words[0]
    completed = subprocess.run(
        words, cwd=cwd, capture_output=True, text=True, timeout=300, env=dict(os.environ, PYTHONWARNINGS="default")
    )
    assert completed.returncode == 0, (
        f"README command failed (exit {completed.returncode}): {command}\n{completed.stderr[-2000:]}"
    )
    return completed


@pytest.fixture
def scratch(tmp_path) -> Path:
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    return tmp_path


def test_the_readme_shows_commands_and_code():
    assert len(shell_commands()) >= 10 and len(readme_blocks("python")) >= 3


def test_every_readme_command_is_run_or_skipped_with_a_reason():
    unknown = [c for c in shell_commands() if classify(c) == "unknown"]
    assert not unknown, f"README commands neither run nor skipped here: {unknown}"
    blocks = readme_blocks("python")
    skipped = [key for key in SKIPPED_PYTHON if not any(key in block for block in blocks)]
    assert not skipped, f"SKIPPED_PYTHON names blocks the README no longer has: {skipped}"


@pytest.mark.parametrize("command", [c for c in shell_commands() if classify(c) == "run"])
def test_readme_shell_command(command, scratch):
    completed = run_command(command, scratch)
    assert completed.stdout.strip(), "the command printed nothing"
    for output in re.findall(r"--csv (\S+)", command):
        assert (scratch / output).stat().st_size > 0, f"{output} not written"


@pytest.mark.parametrize(
    "block",
    [b for b in readme_blocks("python") if not any(k in b for k in SKIPPED_PYTHON)],
    ids=lambda b: b.splitlines()[0][:40],
)
def test_readme_python_block(block, scratch):
    completed = subprocess.run([sys.executable, "-c", block], cwd=scratch, capture_output=True, text=True, timeout=300)
    assert completed.returncode == 0, completed.stderr[-2000:]


def test_a_broken_command_fails(scratch):
    # The check above must be able to fail: a configuration the model does not have.
    with pytest.raises(AssertionError, match="README command failed"):
        run_command("microscope-support evaluate --configuration 7", scratch)
