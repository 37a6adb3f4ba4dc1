"""Analysis of maps and hybrid flows: Poincaré maps, periodic orbits, continuation, ..."""

from .continuation import (Bifurcation, Branch, BranchPoint, BranchRecord, continuation,
                           iterated_map, switch_branch)
from .lyapunov import LyapunovSpectrum, lyapunov_spectrum, lyapunov_spectrum_map
from .maps import DiscreteMap, Map, MapEvaluation
from .normal_forms import (CentreManifold, TaylorCoefficients, centre_manifold,
                           observed_order, taylor_coefficients)
from .orbits import PeriodicOrbit, find_periodic_orbit, multipliers_of
from .poincare import PoincareMap

__all__ = ["Bifurcation", "Branch", "BranchPoint", "BranchRecord", "CentreManifold",
           "DiscreteMap", "LyapunovSpectrum", "Map", "MapEvaluation", "PeriodicOrbit",
           "PoincareMap", "TaylorCoefficients", "centre_manifold", "continuation",
           "find_periodic_orbit", "iterated_map", "lyapunov_spectrum", "lyapunov_spectrum_map",
           "multipliers_of", "observed_order", "switch_branch", "taylor_coefficients"]
