"""The tuned mass damper of thesis chapter 5 (library layer: no thesis data, no book).

- :mod:`~microscope_support.damper.parameters`: the damper (``TunedMassDamper``: m2, f2,
  zeta2, directions) and ``DamperError``;
- :mod:`~microscope_support.damper.two_mass`: the two-mass theory of sections 5.1-5.2 and
  Appendix A (equivalent SDOF, Den Hartog, Abubakar and Farid, added damping, the line
  diagram);
- :mod:`~microscope_support.damper.derivation`: the sympy derivation of the stand with a
  damper at the Yoke's centre of mass (section 5.2.1);
- :mod:`~microscope_support.damper.stand_damper`: its numeric use: matrices, evaluation and
  settling times (:mod:`microscope_support.dynamics.settling`), the model's equivalent SDOF;
- :mod:`~microscope_support.damper.robust`: a damper tuned for the worst case over the
  configurations and microscope masses (beyond the thesis).

The entry points are exported here (and at the top level, ``microscope_support.evaluate_with_damper``
etc.). Examples (each a fraction of a second):

Den Hartog's tuning for a mass ratio of 5 % (eqs. 5.1.9 and 5.1.10):

>>> from microscope_support.damper import den_hartog_optimum
>>> optimum = den_hartog_optimum(0.05)
>>> round(optimum.frequency_ratio, 4), round(optimum.damping_ratio, 4)
(0.9524, 0.1336)

The stand with the damper of Table 5.3 (3.22 kg tuned to 2.80 Hz, zeta2 = 0.29) at the
Yoke's centre of mass, configuration 4:

>>> from microscope_support.damper import TunedMassDamper, stand_with_damper
>>> damper = TunedMassDamper(mass_kg=3.22, frequency_hz=2.80, damping_ratio=0.29)
>>> result = stand_with_damper(None, 4, damper)
>>> round(float(result.settling_time_s), 2), round(result.first_damping_ratio, 3)
(1.58, 0.145)

A damper of 5 % mass ratio tuned for its worst case (here one configuration and one
microscope mass on a 3 x 3 grid, so a small search; the book's runs 6 x 3 cases):

>>> from microscope_support.damper import robust_damper
>>> design = robust_damper(0.05, configurations=[4], microscope_masses_kg=[10.0],
...                        grid_size=(3, 3), max_evaluations=10)
>>> round(design.damper.frequency_hz, 2), round(design.worst_case_s, 2)
(2.9, 2.96)

The thesis's own dampers and Tables 5.1-5.4 are :mod:`microscope_support.thesis.ch5`.
"""

from microscope_support.damper.parameters import DamperError, TunedMassDamper
from microscope_support.damper.robust import RobustDesign, robust_damper
from microscope_support.damper.stand_damper import DamperResult, evaluate_with_damper, stand_with_damper
from microscope_support.damper.two_mass import abubakar_farid_optimum, den_hartog_optimum, equivalent_sdof

__all__ = [
    "TunedMassDamper",
    "DamperError",
    "DamperResult",
    "evaluate_with_damper",
    "stand_with_damper",
    "RobustDesign",
    "robust_damper",
    "den_hartog_optimum",
    "abubakar_farid_optimum",
    "equivalent_sdof",
]
