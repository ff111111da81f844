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

The thesis's own dampers and Tables 5.1-5.4 are :mod:`microscope_support.thesis.ch5`.
"""
