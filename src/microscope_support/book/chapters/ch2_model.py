"""Glue declarations of notebooks/ch2_model.ipynb (see :mod:`microscope_support.book.glue`)."""
from microscope_support.book.glue import Declared

GLUED: tuple[Declared, ...] = ()
