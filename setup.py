"""The wheel's package list: every package under src/ (found, so that a new subpackage
cannot be forgotten) plus the two folders pyproject.toml maps into the package: the
repository's data/ (as microscope_support.data) and notebooks/ (microscope_support.notebooks).
Everything else is in pyproject.toml."""
from setuptools import find_packages, setup

setup(packages=find_packages("src") + [
    "microscope_support.data",
    "microscope_support.data.thesis",
    "microscope_support.data.designs",
    "microscope_support.notebooks",
])
