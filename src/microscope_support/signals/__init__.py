"""Measurement signals (library layer: knows nothing of the thesis's tables).

* :mod:`.laser`: processing of laser displacement records: stiffness from stepped loads,
  spectrum and peak, envelope, logarithmic decrement, damped-sine fit;
* :mod:`.sensor`: a simulated laser sensor and DAQ (noise, clipping, quantisation) and
  synthetic free-decay signals;
* :mod:`.synthetic_records`: SYNTHETIC records of the stand made by the model (a release
  from a held load, calibration masses hung in steps);
* :mod:`.fumu`: the one-link pivoted arm (thesis section 3.2: eqs. 3.2.1 and 3.2.2);
* :mod:`.checks`: the argument checks they share.
"""

__all__: list[str] = []
