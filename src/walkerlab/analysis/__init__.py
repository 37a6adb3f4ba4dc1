"""Analysis of maps and hybrid flows: Poincaré maps, periodic orbits, continuation, ..."""

from .continuation import (Bifurcation, Branch, BranchPoint, BranchRecord, continuation,
                           is_genuine_neimark_sacker, iterated_map, neimark_sacker_angle,
                           switch_branch)
from .fits import PowerLaw, power_law_fit
from .grazing import (CorrectedMap, GrazingCircleMap, GrazingPoint, ImpactDiscontinuityMapping,
                      SquareRootScan, locate_grazing, square_root_map, square_root_map_scan)
from .invariant_curves import (InvariantCurve, RotationCurve, angular_gaps, fit_invariant_curve,
                               fit_rotation_curve, rotation_number, stroboscopic_samples)
from .lyapunov import LyapunovSpectrum, lyapunov_spectrum, lyapunov_spectrum_map
from .maps import DiscreteMap, Map, MapEvaluation
from .normal_forms import (CentreManifold, TaylorCoefficients, centre_manifold,
                           observed_order, taylor_coefficients)
from .orbits import PeriodicOrbit, find_periodic_orbit, multipliers_of
from .poincare import PoincareMap

__all__ = ["Bifurcation", "Branch", "BranchPoint", "BranchRecord", "CentreManifold",
           "CorrectedMap", "DiscreteMap", "GrazingCircleMap", "GrazingPoint",
           "ImpactDiscontinuityMapping", "InvariantCurve", "LyapunovSpectrum", "Map",
           "MapEvaluation", "PeriodicOrbit", "PoincareMap", "PowerLaw", "RotationCurve", "SquareRootScan",
           "TaylorCoefficients", "angular_gaps", "centre_manifold", "continuation",
           "find_periodic_orbit", "fit_invariant_curve", "fit_rotation_curve", "iterated_map",
           "locate_grazing", "lyapunov_spectrum", "lyapunov_spectrum_map", "multipliers_of",
           "neimark_sacker_angle", "is_genuine_neimark_sacker", "observed_order", "power_law_fit",
           "rotation_number", "square_root_map", "square_root_map_scan",
           "stroboscopic_samples", "switch_branch", "taylor_coefficients"]
