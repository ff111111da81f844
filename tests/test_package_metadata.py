"""The package's metadata keeps its promises (issue 16, part 4): one licence, stated the same
way in LICENSE, pyproject.toml and CITATION.cff; CITATION.cff valid against the Citation File
Format 1.2.0 schema; the BibTeX of the book's page *How to cite* the same work as
CITATION.cff; the version stated once and the same in the changelog and the citation.

The CFF schema is a fixture so that the check runs offline:
tests/fixtures/cff-schema-1.2.0.json is the file ``cffconvert/schemas/1.2.0/schema.json`` of
the PyPI wheel cffconvert 2.0.0 (a copy of the schema published by the Citation File Format
project at https://citation-file-format.github.io/1.2.0/schema.json), sha256 below. It is
read with jsonschema (pinned in environment.txt); cffconvert itself is not installed because
it requires jsonschema < 4, which the book's Jupyter packages do not allow.
"""

from __future__ import annotations

import copy
import hashlib
import json
import re
import tomllib
from pathlib import Path

import jsonschema
import pytest
import yaml

import microscope_support

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = Path(__file__).parent / "fixtures" / "cff-schema-1.2.0.json"
SCHEMA_SHA256 = "0b8d22140da702d766df318dcff3a91af2f39521298dcf36d76315fd99cc169b"


@pytest.fixture(scope="module")
def citation() -> dict:
    return yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def validator() -> jsonschema.Draft7Validator:
    assert hashlib.sha256(SCHEMA.read_bytes()).hexdigest() == SCHEMA_SHA256, "the schema fixture changed"
    schema = json.loads(SCHEMA.read_text(encoding="utf-8"))
    jsonschema.Draft7Validator.check_schema(schema)
    return jsonschema.Draft7Validator(schema, format_checker=jsonschema.Draft7Validator.FORMAT_CHECKER)


@pytest.fixture(scope="module")
def pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def bibtex_fields(text: str) -> dict[str, str]:
    """The fields of the one ``@misc`` entry of a Markdown page, whitespace collapsed."""
    block = re.search(r"```bibtex\n(.*?)```", text, re.S)
    assert block, "no ```bibtex block"
    fields = {}
    for name, value in re.findall(r"(\w+)\s*=\s*\{((?:[^{}]|\{[^{}]*\})*)\}", block.group(1)):
        fields[name] = " ".join(value.split())
    return fields


def test_citation_cff_is_valid_against_the_cff_1_2_0_schema(citation, validator):
    errors = sorted(validator.iter_errors(citation), key=lambda e: list(e.path))
    assert not errors, "\n".join(f"{list(e.path)}: {e.message}" for e in errors)
    assert citation["cff-version"] == "1.2.0"


def test_the_schema_check_can_fail(citation, validator):
    # Without this, a validator that accepts everything would pass the test above.
    broken = copy.deepcopy(citation)
    del broken["authors"]
    assert not validator.is_valid(broken)
    broken = copy.deepcopy(citation)
    broken["date-released"] = "20 December 2026"
    assert not validator.is_valid(broken)


def test_one_licence_everywhere(citation, pyproject):
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").startswith("MIT License\n")
    assert pyproject["project"]["license"] == "MIT"  # an SPDX expression (PEP 639)
    assert citation["license"] == "MIT"
    assert "LICENSE" in pyproject["project"]["license-files"]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "MIT licence" in readme and "not" in readme.split("## Licence and citation")[1]


def test_the_version_is_stated_once(citation, pyproject):
    version = microscope_support.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", version)
    assert "version" not in pyproject["project"], "pyproject.toml must not state the version itself"
    assert "version" in pyproject["project"]["dynamic"]
    assert pyproject["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "microscope_support.__version__"}
    assert str(citation["version"]) == version
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    released = re.findall(r"^## \[(\d+\.\d+\.\d+)\] - (\d{4}-\d{2}-\d{2})$", changelog, re.M)
    assert released, "no released section in CHANGELOG.md"
    assert released[0] == (version, citation["date-released"]), "newest changelog entry != version, date"
    assert "## [Unreleased]" in changelog


def test_no_stale_version_in_the_readme_or_the_cite_page():
    version = microscope_support.__version__
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert not re.search(r"microscope_support-\d+\.\d+\.\d+", readme), "a wheel name with a hard-coded version"
    other_versions = set(re.findall(r"[Vv]ersion (\d+\.\d+\.\d+)", readme + (ROOT / "book/cite.md").read_text()))
    assert other_versions <= {version}


def test_the_books_bibtex_cites_the_same_work_as_citation_cff(citation):
    fields = bibtex_fields((ROOT / "book" / "cite.md").read_text(encoding="utf-8"))
    assert fields["title"] == citation["title"]
    assert fields["author"] == "{" + citation["authors"][0]["name"] + "}"  # an entity: one braced name
    assert fields["year"] == citation["date-released"][:4]
    assert f"Version {citation['version']} of the package" in fields["note"]
