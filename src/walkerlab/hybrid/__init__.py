"""Hybrid systems: model definition, kernels, and the integrator."""

from .integrate import Integrator, integrate
from .options import IntegratorOptions
from .system import Event, HybridSystem, Parameter
from .trajectory import EventLog, EventRecord, Trajectory

__all__ = ["Event", "EventLog", "EventRecord", "HybridSystem", "Integrator", "IntegratorOptions", "Parameter",
           "Trajectory", "integrate"]
