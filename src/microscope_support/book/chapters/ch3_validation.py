"""Glue declarations of notebooks/ch3_validation.ipynb (see :mod:`microscope_support.book.glue`)."""
from microscope_support.book.glue import Declared

GLUED: tuple[Declared, ...] = ()
