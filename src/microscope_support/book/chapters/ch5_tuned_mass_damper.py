"""Glue declarations of notebooks/ch5_tuned_mass_damper.ipynb (see :mod:`microscope_support.book.glue`)."""
from microscope_support.book.glue import Declared

GLUED: tuple[Declared, ...] = ()
