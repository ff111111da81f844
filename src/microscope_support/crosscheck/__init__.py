"""An independent check of the model: the stand built in Exudyn, a general multibody code.

Optional extra (``pip install microscope_support[crosscheck]``, i.e. ``exudyn``): importing
this package needs nothing beyond the package itself; Exudyn is imported when a stand is
built. A module of the package rather than of the tests, so that a user who changes the
stand's design (or a reading) can check the new model the same way::

    from microscope_support import load_design
    from microscope_support.crosscheck import compare

    check = compare.cross_check(load_design("updated"), configuration=1)
    check.differences          # {"mass": 7e-16, "eigenvalues": 1e-14, "static": ...}

- :mod:`.exudyn_stand`: the stand in Exudyn (bodies, spherical joints, torsional
  spring-dampers in the package's spring frames, the load of eq. 2.1.1), its linearised
  system mapped to the package's coordinates, its complex eigenvalues, statics and the
  release response by Exudyn's own time integration.
- :mod:`.compare`: the comparison per design, the study over the thesis design and random
  designs in both readings, the agreement table and the cost of each route.

Library layer: nothing here reads the thesis's data or imports the book.
"""

__all__: list[str] = []
