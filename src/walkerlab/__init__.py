"""walkerlab: hybrid (piecewise-smooth) dynamical systems and passive bipedal walkers.

The public API is re-exported here; the book's API page documents every entry point.

Typical use::

    import walkerlab as wl
    walker = wl.models.simplest_walker()
    pmap = wl.PoincareMap(walker, "heelstrike")
    orbit = wl.find_periodic_orbit(pmap, z0)
    branch = wl.continuation(pmap, orbit, "gamma", ...)
"""

from . import claims, errors, models, paths
from .analysis import (LyapunovSpectrum, lyapunov_spectrum, lyapunov_spectrum_map, Bifurcation, Branch, BranchPoint, continuation, iterated_map,
                       switch_branch, DiscreteMap, Map, MapEvaluation, PeriodicOrbit, PoincareMap,
                       find_periodic_orbit)
from .claims import ClaimRecorder
from .errors import (ClaimError, ContinuationError, ConvergenceError, EventError,
                     IntegrationError, MaxStepsError, ModelError, NonFiniteStateError,
                     SectionError, StepSizeError, WalkerlabError, ZenoError)
from .hybrid import (Event, EventLog, EventRecord, HybridSystem, Parameter, Trajectory,
                     integrate)
from .hybrid import kernels

__version__ = "0.1.0"

__all__ = [
    "LyapunovSpectrum", "lyapunov_spectrum", "lyapunov_spectrum_map", "Bifurcation", "Branch", "BranchPoint", "continuation", "iterated_map", "switch_branch",
    "ClaimError", "ClaimRecorder", "ContinuationError", "ConvergenceError", "DiscreteMap",
    "Event", "EventError", "EventLog", "EventRecord", "HybridSystem", "IntegrationError", "Map",
    "MapEvaluation", "MaxStepsError", "ModelError", "NonFiniteStateError", "Parameter",
    "PeriodicOrbit", "PoincareMap", "SectionError", "StepSizeError", "Trajectory",
    "WalkerlabError", "ZenoError", "claims", "errors", "find_periodic_orbit", "integrate",
    "kernels", "models", "paths", "__version__",
]
