"""walkerlab: hybrid (piecewise-smooth) dynamical systems and passive bipedal walkers.

The public API is re-exported here; the book's API page documents every entry point.

Typical use::

    import walkerlab as wl
    walker = wl.models.simplest_walker()
    pmap = wl.PoincareMap(walker, "heelstrike")
    orbit = wl.find_periodic_orbit(pmap, z0)
    branch = wl.continuation(pmap, orbit, "gamma", wl.PseudoArclength(ds=2e-3),
                             wl.ContinuationSettings(bounds=(0.0, 0.0175)))
"""

from . import control, errors, models, paths, sweep, walkers
from .analysis import (Bifurcation, Branch, BranchPoint, BranchRecord, CentreManifold,
                       ContinuationSettings, CorrectedMap, CorrectionOrder, DiscreteMap,
                       GrazingCircleMap, ImpactDiscontinuityMapping, LineFit, LyapunovSpectrum,
                       Map, MapEvaluation, Natural, NaturalBranch, PeriodicOrbit, PoincareMap,
                       PowerLawFit, PseudoArclength, RationalApproximation, StepAcross,
                       centre_manifold, closest_rational, continuation, contraction_rate,
                       correction_order, find_periodic_orbit, fit_invariant_curve,
                       fit_rotation_curve, is_genuine_neimark_sacker, iterated_map, linear_fit,
                       locate_grazing, lyapunov_spectrum, lyapunov_spectrum_map,
                       neimark_sacker_angle, observed_order, power_law_fit, rotation_number,
                       settling_rate, square_root_map, square_root_map_scan, step_across,
                       stroboscopic_samples, switch_branch, taylor_coefficients)
from .errors import (ContinuationError, ConvergenceError, EventError, SweepError,
                     IntegrationError, MaxStepsError, ModelError, NonFiniteStateError,
                     SectionError, SlidingError, StepSizeError, WalkerlabError, ZenoError,
                     MotionEndedError)
from .hybrid import (Event, EventLog, EventRecord, HybridSystem, Integrator, IntegratorOptions,
                     Parameter, Trajectory, integrate)
from .hybrid import kernels

__version__ = "0.1.0"

__all__ = [
    "Bifurcation", "Branch", "BranchPoint", "BranchRecord", "CentreManifold",
    "ContinuationError", "ContinuationSettings", "ConvergenceError", "CorrectedMap",
    "CorrectionOrder", "DiscreteMap", "Event", "EventError", "EventLog", "EventRecord",
    "GrazingCircleMap", "HybridSystem", "ImpactDiscontinuityMapping", "IntegrationError",
    "Integrator", "IntegratorOptions", "LineFit", "LyapunovSpectrum", "Map", "MapEvaluation",
    "MaxStepsError", "ModelError", "Natural", "NaturalBranch", "NonFiniteStateError",
    "Parameter", "PeriodicOrbit", "PoincareMap", "PowerLawFit", "PseudoArclength",
    "RationalApproximation", "MotionEndedError", "SectionError", "SlidingError", "StepAcross",
    "StepSizeError", "SweepError",
    "Trajectory", "WalkerlabError", "ZenoError", "centre_manifold", "closest_rational",
    "continuation", "contraction_rate", "control", "correction_order", "errors",
    "find_periodic_orbit", "fit_invariant_curve", "fit_rotation_curve", "integrate",
    "is_genuine_neimark_sacker", "iterated_map", "kernels", "linear_fit", "locate_grazing",
    "lyapunov_spectrum", "lyapunov_spectrum_map", "models", "neimark_sacker_angle",
    "observed_order", "paths", "power_law_fit", "rotation_number", "settling_rate",
    "square_root_map", "square_root_map_scan", "step_across", "stroboscopic_samples", "sweep",
    "switch_branch", "taylor_coefficients", "walkers", "__version__",
]
