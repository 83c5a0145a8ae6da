"""Turbulent inflow: full-field wind boxes (TurbSim ``.bts``, HAWC2 Mann binaries) and IEC 61400-1 generators.

* :mod:`fowt.wind.box`: :class:`WindBox` (the full velocity on a y-z grid over time, convected with the mean
  wind by Taylor's frozen-turbulence hypothesis), read/written through NREL's ``openfast_io.turbsim_file``, and
  the check that a set of turbine points lies inside it.
* :mod:`fowt.wind.generate`: IEC 61400-1 Ed. 3 boxes, Kaimal spectra with the exponential coherence
  (``pyconturb``) or the Mann (1994) spectral tensor (``hipersim``).
"""

from fowt.wind.box import WindBox, check_points_inside, read_bts, read_mann, write_bts

__all__ = ["WindBox", "check_points_inside", "read_bts", "read_mann", "write_bts"]
