"""Design studies of the stand (thesis chapter 4 and beyond), on the batch engine
:mod:`microscope_support.dynamics.engine`:

- :mod:`~microscope_support.studies.sweeps`: one-at-a-time sweeps, redistributions of
  lengths and masses, the trends they show, time responses of a few cases;
- :mod:`~microscope_support.studies.optimisation`: the mean settling time minimised within
  the practical ranges, under the constraints of section 2.1.6;
- :mod:`~microscope_support.studies.sensitivity`: Sobol indices over the study ranges.

The thesis's own tables and statements beside these studies are in
:mod:`microscope_support.thesis.ch4`.
"""
