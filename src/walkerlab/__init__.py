"""walkerlab: hybrid (piecewise-smooth) dynamical systems and passive bipedal walkers.

The public API is re-exported here; the book's API page documents every entry point.

Typical use::

    import walkerlab as wl
    walker = wl.models.simplest_walker()
    pmap = wl.PoincareMap(walker, "heelstrike")
    orbit = wl.find_periodic_orbit(pmap, z0)
    branch = wl.continuation(pmap, orbit, "gamma", ...)
"""

from . import control, errors, models, paths, sweep, walkers
from .analysis import (Bifurcation, Branch, BranchPoint, BranchRecord, CentreManifold,
                       CorrectedMap, DiscreteMap, GrazingCircleMap, ImpactDiscontinuityMapping,
                       LyapunovSpectrum, Map, MapEvaluation, PeriodicOrbit, PoincareMap,
                       centre_manifold, continuation, find_periodic_orbit, fit_invariant_curve,
                       fit_rotation_curve, iterated_map, locate_grazing, lyapunov_spectrum,
                       is_genuine_neimark_sacker, lyapunov_spectrum_map, neimark_sacker_angle,
                       observed_order, PowerLaw, power_law_fit,
                       rotation_number, square_root_map,
                       square_root_map_scan, stroboscopic_samples, switch_branch,
                       taylor_coefficients)
from .errors import (ContinuationError, ConvergenceError, EventError, SweepError,
                     IntegrationError, MaxStepsError, ModelError, NonFiniteStateError,
                     SectionError, StepSizeError, WalkerlabError, ZenoError)
from .hybrid import (Event, EventLog, EventRecord, HybridSystem, Integrator, IntegratorOptions, Parameter,
                     Trajectory, integrate)
from .hybrid import kernels

__version__ = "0.1.0"

__all__ = [
    "Bifurcation", "Branch", "BranchPoint", "BranchRecord", "CentreManifold",
    "centre_manifold", "is_genuine_neimark_sacker", "neimark_sacker_angle",
    "observed_order", "PowerLaw", "power_law_fit",
    "taylor_coefficients",
    "ContinuationError", "ConvergenceError", "CorrectedMap", "DiscreteMap",
    "GrazingCircleMap", "ImpactDiscontinuityMapping", "fit_invariant_curve",
    "fit_rotation_curve", "locate_grazing", "rotation_number", "square_root_map",
    "square_root_map_scan", "stroboscopic_samples", "Event", "EventError", "EventLog",
    "EventRecord", "HybridSystem", "IntegrationError", "Integrator", "IntegratorOptions", "LyapunovSpectrum", "Map",
    "MapEvaluation", "MaxStepsError", "ModelError", "NonFiniteStateError", "Parameter",
    "PeriodicOrbit", "PoincareMap", "SectionError", "StepSizeError", "Trajectory",
    "WalkerlabError", "ZenoError", "continuation", "control", "errors",
    "find_periodic_orbit", "integrate", "iterated_map", "kernels", "lyapunov_spectrum",
    "lyapunov_spectrum_map", "models", "paths", "sweep", "switch_branch", "SweepError", "walkers",
    "__version__",
]
