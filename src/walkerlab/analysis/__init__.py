"""Analysis of maps and hybrid flows: Poincaré maps, periodic orbits, continuation, ..."""

from .continuation import (Bifurcation, Branch, BranchPoint, continuation, iterated_map,
                           switch_branch)
from .lyapunov import LyapunovSpectrum, lyapunov_spectrum, lyapunov_spectrum_map
from .maps import DiscreteMap, Map, MapEvaluation
from .orbits import PeriodicOrbit, find_periodic_orbit, multipliers_of
from .poincare import PoincareMap

__all__ = ["LyapunovSpectrum", "lyapunov_spectrum", "lyapunov_spectrum_map", "Bifurcation", "Branch", "BranchPoint", "continuation", "iterated_map",
           "switch_branch", "DiscreteMap", "Map", "MapEvaluation", "PeriodicOrbit", "PoincareMap",
           "find_periodic_orbit", "multipliers_of"]
