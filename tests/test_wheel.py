"""An installable library (issue 11): the wheel carries its data and chapters, declares
every dependency, and works in a fresh virtual environment with no checkout.

The fresh environment is made without the network: a new venv (no packages of its own)
sees the *dependencies* already installed in the project's environment through a folder
of links that leaves out ``microscope_support`` itself (and the editable install's path
file), then ``pip install --no-index`` installs the wheel with its extras. pip resolves
every declared requirement against what is installed, so an undeclared or unsatisfiable
requirement fails here. The checks then run from a temporary folder with neither the
repository on ``sys.path`` nor ``MICROSCOPE_SUPPORT_DATA`` set.
"""

from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

from microscope_support import evaluate, load_design
from tests.book_pipeline import REPO_ROOT

SOURCES = ("pyproject.toml", "setup.py", "README.md", "src", "data", "notebooks")


def _clean_env(**extra: str) -> dict[str, str]:
    env = {
        key: value
        for key, value in os.environ.items()
        if not key.startswith(("PIP_", "PYTHON", "MICROSCOPE_SUPPORT_", "VIRTUAL_ENV"))
    }
    env.update({"PIP_CONFIG_FILE": os.devnull, "PIP_DISABLE_PIP_VERSION_CHECK": "1"}, **extra)
    return env


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built from a copy of the project's files (the checkout is left untouched)."""
    root = tmp_path_factory.mktemp("wheel")
    source = root / "source"
    for name in SOURCES:
        path = REPO_ROOT / name
        if path.is_dir():
            shutil.copytree(path, source / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            source.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, source / name)
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "--no-index",
            "-q",
            "-w",
            str(root / "dist"),
            str(source),
        ],
        capture_output=True,
        text=True,
        env=_clean_env(),
        timeout=300,
    )
    assert completed.returncode == 0, completed.stdout + completed.stderr
    (built,) = (root / "dist").glob("microscope_support-*.whl")
    return built


@pytest.fixture(scope="module")
def fresh_venv(wheel, tmp_path_factory) -> Path:
    """A new venv with the wheel (all extras) installed; its dependencies linked, not copied."""
    root = tmp_path_factory.mktemp("venv")
    venv = root / "venv"
    subprocess.run([sys._base_executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    links = root / "dependencies"
    links.mkdir()
    site = Path(sysconfig.get_paths()["purelib"])
    for entry in site.iterdir():
        if entry.name.startswith(("microscope_support", "__editable__")) or entry.suffix == ".pth":
            continue
        (links / entry.name).symlink_to(entry)
    purelib = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    Path(purelib, "zz_dependencies.pth").write_text(f"{links}\n")
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--no-index",
            "-q",
            "--find-links",
            str(wheel.parent),
            "microscope_support[all]",
        ],
        capture_output=True,
        text=True,
        env=_clean_env(),
        timeout=600,
    )
    assert completed.returncode == 0, completed.stdout + completed.stderr
    return venv


def _run(venv: Path, *command: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        list(command),
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
        env=_clean_env(PATH=f"{venv / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}"),
    )


def test_the_wheel_carries_the_package_its_data_and_its_chapters(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    sources = {
        f"microscope_support/{path.relative_to(REPO_ROOT / 'src' / 'microscope_support').as_posix()}"
        for path in (REPO_ROOT / "src" / "microscope_support").rglob("*.py")
        if "__pycache__" not in path.parts
    }
    assert sources - names == set(), "modules missing from the wheel (a package without __init__.py?)"
    data = {
        f"microscope_support/data/{path.relative_to(REPO_ROOT / 'data').as_posix()}"
        for path in (REPO_ROOT / "data").rglob("*")
        if path.is_file()
    }
    assert data - names == set() and "microscope_support/data/thesis/scalar_results.csv" in names
    chapters = {f"microscope_support/notebooks/{path.name}" for path in (REPO_ROOT / "notebooks").glob("*.ipynb")}
    assert chapters and chapters - names == set()
    assert "microscope_support/py.typed" in names
    assert "microscope_support/book/chapter_times.csv" in names  # for `chapter --list-params`
    folder = REPO_ROOT / "src" / "microscope_support" / "book" / "chapters"
    declared = {f"microscope_support/book/chapters/{p.name}" for p in folder.iterdir() if p.suffix in (".csv", ".yaml")}
    assert declared and declared - names == set(), "the chapters' glue and table declarations"
    entry_points = next(name for name in names if name.endswith(".dist-info/entry_points.txt"))
    assert "microscope-support = microscope_support.cli:main" in zipfile.ZipFile(wheel).read(entry_points).decode()


_PROBE = r"""
import json, sys, warnings
import microscope_support
from microscope_support import data_files, evaluate, load_design
from microscope_support.studies.sweeps import one_at_a_time
from microscope_support.studies.sensitivity import sobol_problem, sobol_sample
from microscope_support.damper.stand_damper import evaluate_with_damper
checkout = sys.argv[1]
assert not any(p.startswith(checkout) for p in sys.path if p), sys.path
design = load_design()
study = one_at_a_time(["TAy"], levels=3, configurations=(4,), progress=False)
damped = evaluate_with_damper(design, 4)
print(json.dumps({
    "package": microscope_support.__file__,
    "data": str(data_files.data_dir()),
    "summary": evaluate(design, 4).summary(),
    "study_rows": len(study),
    "study_columns": sorted(study.columns),
    "sobol_shape": list(sobol_sample(sobol_problem(["a", "b"], [(0, 1), (0, 1)]), 8, 1).shape),
    "damper_settling_s": damped.settling_time_s,
}))
"""


def test_evaluation_study_and_damper_work_in_a_fresh_venv_without_the_checkout(fresh_venv, tmp_path):
    completed = _run(fresh_venv, str(fresh_venv / "bin" / "python"), "-c", _PROBE, str(REPO_ROOT), cwd=tmp_path)
    assert completed.returncode == 0, completed.stderr
    found = json.loads(completed.stdout.strip().splitlines()[-1])
    assert found["package"].startswith(str(fresh_venv)) and found["data"].startswith(str(fresh_venv))
    assert found["summary"] == evaluate(load_design(), 4).summary()
    assert found["study_rows"] >= 3 and "objective_s_mm" in found["study_columns"]
    assert found["sobol_shape"][1] == 2
    from microscope_support.damper.stand_damper import evaluate_with_damper

    assert found["damper_settling_s"] == evaluate_with_damper(load_design(), 4).settling_time_s


def test_the_command_line_works_in_a_fresh_venv_without_the_checkout(fresh_venv, tmp_path):
    completed = _run(fresh_venv, "microscope-support", "evaluate", "--configuration", "4", "--json", cwd=tmp_path)
    assert completed.returncode == 0, completed.stderr
    (row,) = json.loads(completed.stdout)["results"]
    assert row.pop("configuration") == 4
    assert row == evaluate(load_design(), 4).summary()  # the same values as evaluate() in the checkout
    table = _run(fresh_venv, "microscope-support", "evaluate", "-c", "4", cwd=tmp_path)
    assert table.returncode == 0 and "S [mm]" in table.stdout and "settling time [s]" in table.stdout
    params = tmp_path / "study.yaml"
    params.write_text("design:\n  Mmic: 12.0\nnotebooks:\n  ch2_model:\n    configuratons: [1]\n")
    checked = _run(fresh_venv, "microscope-support", "check-params", str(params), cwd=tmp_path)
    assert checked.returncode == 2, checked.stdout + checked.stderr
    assert "notebooks.ch2_model.configuratons = [1]: unknown parameter of ch2_model (did you mean" in checked.stderr


# --- every import of the package is declared ----------------------------------------------


def _declared_distributions() -> dict[str, set[str]]:
    project = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())["project"]

    def name(requirement: str) -> str:
        for stop in "[<>=!~; ":
            requirement = requirement.split(stop)[0]
        return requirement.strip().lower().replace("_", "-")

    declared = {"core": {name(r) for r in project["dependencies"]}}
    for extra, requirements in project.get("optional-dependencies", {}).items():
        declared[extra] = {name(r) for r in requirements if not r.startswith("microscope_support")}
    return declared


def _third_party_imports() -> dict[str, set[str]]:
    """Top-level module name -> the package files that import it (outside the standard library)."""
    found: dict[str, set[str]] = {}
    for path in (REPO_ROOT / "src" / "microscope_support").rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                modules = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                modules = [node.module]
            else:
                continue
            for module in modules:
                top = module.split(".")[0]
                if top in sys.stdlib_module_names or top in ("microscope_support", "__future__"):
                    continue
                found.setdefault(top, set()).add(str(path.relative_to(REPO_ROOT)))
    return found


def test_every_import_of_the_package_is_declared_in_pyproject():
    providers = metadata.packages_distributions()
    declared = _declared_distributions()
    everything = set().union(*declared.values())
    missing = {}
    for module, files in _third_party_imports().items():
        distributions = {d.lower().replace("_", "-") for d in providers.get(module, [])}
        if not distributions:
            missing[module] = f"not installed (imported by {sorted(files)})"
        elif not distributions & everything:
            missing[module] = f"distribution {sorted(distributions)} is not declared (imported by {sorted(files)})"
    assert missing == {}, missing
    # the core (evaluate, the sweeps, the damper) needs nothing beyond numpy, scipy, sympy, pandas
    assert declared["core"] == {"numpy", "scipy", "sympy", "pandas"}
    assert {"salib", "joblib", "tqdm"} <= declared["studies"] and "matplotlib" in declared["plot"]
    assert {"papermill", "myst-nb", "pyyaml", "nbformat", "jupyter-book"} <= declared["book"]
