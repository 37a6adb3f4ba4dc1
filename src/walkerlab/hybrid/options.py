"""The integrator's options as one value: :class:`IntegratorOptions`.

Every option has one name on the whole way down, from :func:`walkerlab.integrate` to the
engine. A model can carry defaults of its own (:attr:`HybridSystem.integrator_defaults`, e.g.
a walker's tolerances and chatter stop); :meth:`IntegratorOptions.resolve` merges, in this
order, the defaults below, the model's, the options given as a value or a mapping, and
keyword overrides.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..errors import ModelError
from ..validation import is_count, is_real
from .tableaus import TABLEAUS

#: the Runge–Kutta pairs
METHODS = tuple(sorted(TABLEAUS))

#: the smallest relative tolerance: 100 ε of double precision (as scipy's solve_ivp)
MIN_RTOL = 100 * np.finfo(np.float64).eps

__all__ = ["IntegratorOptions", "METHODS", "MIN_RTOL"]


@dataclass(frozen=True)
class IntegratorOptions:
    """Options of :func:`walkerlab.integrate` and :class:`walkerlab.Integrator` (everything
    but the per-run ``s0``, ``p``, ``t_eval``, ``blank`` and ``armed``).

    Attributes
    ----------
    method : {"dp5", "dop853"}
        Dormand–Prince 5(4) or 8(5,3), the same pairs as scipy's RK45 and DOP853.
    rtol, atol : float
        Error tolerances on the state (not on the sensitivities); positive.
    terminal : str, sequence of str, or mapping of str to int, optional
        Stop after the given number of occurrences of these events (the state returned is
        the one just after the last reset).
    stm : bool
        Also integrate the state-transition matrix (identity at t0), with saltation matrices
        at events.
    tangent : array-like (n, k), optional
        Integrate these tangent vectors instead of the identity (Lyapunov spectra).
    param_sensitivity : sequence of str
        Also integrate ∂x/∂p for these parameters (with the event corrections).
    max_step : float
        Step-size bound (s).
    first_step : float, optional
        Initial step (s); default Hairer's automatic choice.
    event_tol : float
        An event fires only after its function has been more than this far on the side it
        crosses from; also the change that re-arms an event after a reset (units of the
        event function). An event with a direction that another event's reset made defined
        or moved by more than this (a contact's liftoff guard at its touchdown) is exempt: it
        arms on that side by any amount, so that a contact shallower than ``event_tol`` still
        ends (except within ``event_tol`` of zero right after that reset while it moves
        deeper: see :mod:`walkerlab.hybrid.engine`).
    time_tol : float, optional
        Accuracy of event times (s); default ``4 ε max(1, |t|)``.
    simultaneous_tol : float
        Events whose roots lie within this time (s) of the earliest are applied together, in
        ascending event index.
    samples : int
        Sub-intervals per step on which event functions are sampled (with their time
        derivatives, which reveal two roots inside one sub-interval); at least 1.
    detect_extrema : bool
        Look for interior extrema of event functions (grazing contact, double roots). Turn
        off only for speed when no event can be touched tangentially.
    max_steps, max_events : int
        Limits; exceeding one raises :class:`~walkerlab.errors.MaxStepsError` or
        :class:`~walkerlab.errors.EventError`.
    zeno_dt, zeno_count : float, int
        ``zeno_count`` consecutive event instants each at most ``zeno_dt`` (s) after the
        previous one raise :class:`~walkerlab.errors.ZenoError` (with ``zeno_dt = 0``, only
        instants at one time count: a motion switching back and forth on a sliding surface). Caveat: the defaults catch
        only a sequence already at nanosecond spacing. Event instants that accumulate in
        finite time (a true Zeno point, such as a compliant walker's toe chattering towards
        a sliding motion) can defeat the event location before that: a liftoff or touchdown
        is lost, and the run goes on wrongly. Such a model should stop earlier through its
        :attr:`~walkerlab.HybridSystem.integrator_defaults`, as the walkers do
        (:data:`walkerlab.walkers.gaits.CHATTER_STOP`: ``zeno_dt=1e-5``, ``zeno_count=200``).
    save_steps : bool
        Keep every accepted step point (for plots); turn off for long runs.
    raise_on_failure : bool
        Raise a typed error on failure (default); otherwise return the partial trajectory
        with its failure ``status``.

    Raises
    ------
    ModelError
        A value out of range: an unknown method, tolerances that are not positive or an
        ``rtol`` below :data:`MIN_RTOL`, counts (``samples``, ``max_steps``, ``max_events``,
        ``zeno_count``) that are not integers >= 1, a negative or non-finite ``event_tol``,
        ``simultaneous_tol`` or ``zeno_dt``, a ``first_step`` or ``time_tol`` that is neither
        None nor positive, a ``max_step`` that is not positive.
    """

    method: str = "dp5"
    rtol: float = 1e-10
    atol: float = 1e-12
    terminal: object = None
    stm: bool = False
    tangent: object = None
    param_sensitivity: tuple = ()
    max_step: float = np.inf
    first_step: float | None = None
    event_tol: float = 1e-10
    time_tol: float | None = None
    simultaneous_tol: float = 1e-11
    samples: int = 4
    detect_extrema: bool = True
    max_steps: int = 1_000_000
    max_events: int = 1_000_000
    zeno_dt: float = 1e-9
    zeno_count: int = 1000
    save_steps: bool = True
    raise_on_failure: bool = True

    def __post_init__(self):
        object.__setattr__(self, "param_sensitivity", tuple(self.param_sensitivity))
        if self.method not in METHODS:
            raise ModelError(f"method must be {' or '.join(map(repr, METHODS))}, got "
                             f"{self.method!r}")
        if not (is_real(self.rtol) and is_real(self.atol)
                and self.rtol > 0 and self.atol > 0):
            raise ModelError(f"rtol and atol must be positive, got {self.rtol}, {self.atol}")
        if not (math.isfinite(self.rtol) and self.rtol >= MIN_RTOL):
            raise ModelError(f"rtol={self.rtol} is below {MIN_RTOL:.1e} (100 times the double "
                             "precision's resolution): the error control cannot reach it; "
                             "raise rtol")
        for name in ("samples", "max_steps", "max_events", "zeno_count"):
            value = getattr(self, name)
            if not is_count(value):
                raise ModelError(f"{name} must be an integer >= 1, got {value!r}")
        for name in ("event_tol", "simultaneous_tol", "zeno_dt"):
            value = getattr(self, name)
            if not (is_real(value) and math.isfinite(value) and value >= 0):
                raise ModelError(f"{name} must be finite and >= 0, got {value}")
        for name in ("first_step", "time_tol"):
            value = getattr(self, name)
            if value is not None and not (is_real(value) and math.isfinite(value)
                                          and value > 0):
                raise ModelError(f"{name} must be None (automatic) or a positive finite "
                                 f"number of seconds, got {value!r}")
        if not (is_real(self.max_step) and self.max_step > 0):
            raise ModelError(f"max_step must be positive, got {self.max_step}")

    @classmethod
    def names(cls) -> tuple:
        """The option names, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def replace(self, **changes) -> "IntegratorOptions":
        """A copy with ``changes`` applied.

        Raises
        ------
        TypeError
            An option that does not exist (the message lists the options).
        """
        _check_names(changes)
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """The options as a plain dict (name -> value)."""
        return {name: getattr(self, name) for name in self.names()}

    @classmethod
    def resolve(cls, system=None, options=None, **overrides) -> "IntegratorOptions":
        """The options a run of ``system`` uses.

        Parameters
        ----------
        system : HybridSystem, optional
            Its :attr:`~walkerlab.HybridSystem.integrator_defaults` apply on top of the
            class defaults.
        options : IntegratorOptions or mapping, optional
            An :class:`IntegratorOptions` value is used whole (the model's defaults do not
            apply: build it with ``IntegratorOptions.resolve(system, ...)`` to keep them); a
            mapping changes only the options it names.
        **overrides
            Single options, applied last.

        Raises
        ------
        TypeError
            An option that does not exist.
        ModelError
            A value out of range.
        """
        if isinstance(options, IntegratorOptions):
            return options.replace(**overrides) if overrides else options
        model = dict(getattr(system, "integrator_defaults", None) or {})
        given = dict(options or {})
        for source in (model, given, overrides):
            _check_names(source)
        return cls(**{**model, **given, **overrides})


def _check_names(options: Mapping) -> None:
    unknown = set(options) - set(IntegratorOptions.names())
    if unknown:
        raise TypeError(f"unknown integrator options {sorted(unknown)}; the options are "
                        f"{', '.join(IntegratorOptions.names())}")
