"""Glue declarations of notebooks/ch4_design_studies.ipynb (see :mod:`microscope_support.book.glue`)."""
from microscope_support.book.glue import Declared

GLUED: tuple[Declared, ...] = ()
