"""Design studies of the stand (thesis chapter 4 and beyond), on the batch engine
:mod:`microscope_support.dynamics.engine`.

Modules:

- :mod:`~microscope_support.studies.sweeps`: one-at-a-time sweeps, redistributions of
  lengths and masses, the trends they show, time responses of a few cases;
- :mod:`~microscope_support.studies.optimisation`: the mean settling time minimised within
  the practical ranges, under the constraints of section 2.1.6;
- :mod:`~microscope_support.studies.sensitivity`: Sobol indices over the study ranges;
- :mod:`~microscope_support.studies.identification`: design changes fitted to target modal
  data (bounded least squares, discrete search, identifiability);
- :mod:`~microscope_support.studies.doe`: a design of experiments streamed to Parquet
  (needs the ``cluster`` extra: pyarrow).

The entry points are exported here (and at the top level, ``microscope_support.one_at_a_time``
etc.). Examples (each a fraction of a second; the thesis's studies use more levels,
configurations and samples):

A one-at-a-time sweep of the stiffness of joint A about the vertical axis, three levels of its
study range, in configuration 4, without S:

>>> from microscope_support.studies import one_at_a_time
>>> table = one_at_a_time(["TAy"], levels=3, configurations=(4,), objective=False, progress=False)
>>> table[["value", "settling_time_s", "static_deflection_mm"]].round(3)
     value  settling_time_s  static_deflection_mm
0  44400.0            8.996                 1.234
1  55500.0            8.376                 1.152
2  66600.0            7.819                 1.098

The mean settling time minimised within the practical ranges (here one start of three SLSQP
iterations in configuration 4 only, so a partial optimum):

>>> from microscope_support.studies import minimise_settling_time
>>> optimum = minimise_settling_time(configurations=[4], n_starts=1, max_iterations=3)
>>> round(optimum.initial_mean_settling_time_s, 2), optimum.mean_settling_time_s < 8.38
(8.38, True)

Sobol indices of the settling time over the 44 study variables (N = 8 only, so N x 46 = 368
designs; the indices of so small a sample are not meaningful, the thesis-scale run uses 2^11):

>>> from microscope_support.studies import model_sensitivity
>>> indices = model_sensitivity(8, configurations=[4], objective_configuration=None,
...                             num_resamples=20, progress=False)
>>> indices["n_designs"], len(indices["mean_settling_time_s"])
(368, 44)

The thesis's own tables and statements beside these studies are in
:mod:`microscope_support.thesis.ch4`.
"""

from microscope_support.studies.identification import least_squares_fit, screen_changes
from microscope_support.studies.optimisation import OptimisationResult, minimise_settling_time
from microscope_support.studies.sensitivity import model_sensitivity, rank_indices, sobol_indices
from microscope_support.studies.sweeps import one_at_a_time, redistribution_study, study_variables

__all__ = [
    "one_at_a_time",
    "redistribution_study",
    "study_variables",
    "minimise_settling_time",
    "OptimisationResult",
    "model_sensitivity",
    "sobol_indices",
    "rank_indices",
    "least_squares_fit",
    "screen_changes",
]
