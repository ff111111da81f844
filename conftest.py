"""pytest configuration of the repository root: what ``--doctest-modules`` (pyproject.toml)
does not import from src/microscope_support, and why."""

collect_ignore = [
    # `python -m microscope_support`: importing it runs the command line and exits.
    "src/microscope_support/__main__.py",
]
