"""HybridSystem: the names, parameters, events and kernels of a piecewise-smooth model.

A hybrid system has a continuous state ``x`` (n floats), a discrete state ``s`` (integers:
contact flags, a knee lock, ...), named parameters ``p``, a vector field ``f(x, s, p)``, event
functions ``h_i(x, s, p)`` with crossing directions, and per-event resets
``(x, s) -> (g_i(x, s, p), s')``. See :mod:`walkerlab.hybrid.kernels` for the kernel
signatures and :func:`walkerlab.integrate` for integration.

Time does not appear in the kernels: a forced system carries its forcing phase as a state
(``θ' = ω``), which keeps every formula of the saltation calculus autonomous.
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

import numpy as np

from ..errors import ModelError
from ..numerics import central_difference
from . import kernels as K

__all__ = ["Parameter", "Event", "HybridSystem"]



@dataclass(frozen=True)
class Parameter:
    """A named model parameter with its default value and documentation.

    Attributes
    ----------
    name : str
    value : float
        Default value.
    unit : str
        SI unit (``""`` for dimensionless).
    source : str
        Where the value comes from: ``"thesis App. A"``, a paper, or
        ``"chosen here because ..."``.
    description : str
    minimum, maximum : float
        The values the model is defined for (inclusive; default: any finite value), e.g.
        ``minimum=0`` for a damping coefficient, ``0`` and ``1`` for a restitution.
    positive : bool
        The value must be strictly positive (a mass, a length, a frequency).

    Every parameter vector a model is given (its defaults, a mapping of changes, a full
    array) is checked against these: a value outside raises
    :class:`~walkerlab.errors.ModelError` naming the parameter and its range.
    """

    name: str
    value: float
    unit: str = ""
    source: str = ""
    description: str = ""
    minimum: float = -math.inf
    maximum: float = math.inf
    positive: bool = False

    def range_text(self) -> str:
        """The allowed values in words, e.g. ``"> 0"`` or ``"in [0, 1]"``."""
        low = "> 0" if self.positive and self.minimum <= 0 else (
            f">= {self.minimum:g}" if self.minimum > -math.inf else "")
        high = f"<= {self.maximum:g}" if self.maximum < math.inf else ""
        if low and high and not self.positive:
            return f"in [{self.minimum:g}, {self.maximum:g}]"
        return " and ".join(t for t in (low, high) if t) or "finite"


@dataclass(frozen=True)
class Event:
    """An event (switching) surface ``h_i(x, s, p) = 0`` with its crossing direction.

    Attributes
    ----------
    name : str
    direction : int
        ``+1``: fires when h crosses from negative to non-negative; ``-1``: from positive to
        non-positive; ``0``: either way.
    description : str
    ends_motion : bool
        The motion the model describes ends here (a walker's fall): a
        :class:`~walkerlab.PoincareMap` evaluation stops at this event and raises
        :class:`~walkerlab.errors.MotionEndedError` rather than integrating on to ``t_max``.
        Plain integrations go on through it (give ``terminal`` to stop them).
    """

    name: str
    direction: int = 0
    description: str = ""
    ends_motion: bool = False

    def __post_init__(self):
        if self.direction not in (-1, 0, 1):
            raise ModelError(f"event {self.name!r}: direction must be -1, 0 or +1, "
                             f"got {self.direction!r}")


def _number(value, what: str) -> float:
    """``float(value)``, or a ModelError naming ``what``."""
    try:
        return float(value)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{what} must be a number, got {value!r}") from exc


def _check_kernel(name, kernel, signature, required):
    if kernel is None:
        if required:
            raise ModelError(f"the {name!r} kernel is required")
        return None
    sigs = getattr(K.compile_kernel(kernel), "signatures", None)
    if sigs is None or not any(K.T.void(*sig) == signature for sig in sigs):
        raise ModelError(f"kernel {name!r} must be compiled with its fixed signature; decorate "
                         f"it with walkerlab.hybrid.kernels.{_DECORATOR[name]}")
    return kernel


_DECORATOR = {"rhs": "rhs_kernel", "jac": "jac_kernel", "rhs_p": "jac_kernel",
              "events": "events_kernel", "event_grad": "event_grad_kernel",
              "event_grad_p": "event_grad_kernel", "reset": "reset_kernel",
              "reset_jac": "reset_jac_kernel", "reset_jac_p": "reset_jac_kernel"}


@dataclass(eq=False)
class HybridSystem:
    """A hybrid (piecewise-smooth) dynamical system.

    Parameters
    ----------
    name : str
        Short model name (used in messages and cache keys).
    states : sequence of str
        Names of the continuous state components, in order.
    parameters : sequence of Parameter, or mapping of name to default value
    events : sequence of Event
    rhs, events_kernel, reset : numba kernels
        The vector field, the event functions and the resets (required).
    discrete : mapping of name to default int, optional
        The discrete state variables and their default values.
    jac, rhs_p, event_grad, event_grad_p, reset_jac, reset_jac_p : numba kernels, optional
        Derivatives; each missing one is replaced by central finite differences.
    description : str, optional
    state_units : mapping, optional
        Unit of each state component, for tables and plots.
    integrator_defaults : mapping, optional
        The model's own integrator options (names of
        :class:`~walkerlab.hybrid.options.IntegratorOptions`), used by every
        :func:`~walkerlab.integrate` run and map of the model unless the caller gives others:
        e.g. tolerances that suit its stiffness, or a Zeno stop for a contact that can chatter.

    Raises
    ------
    ModelError
        Duplicate names, or a kernel not compiled with its signature.
    """

    name: str
    states: Sequence[str]
    parameters: Sequence[Parameter] | Mapping[str, float]
    events: Sequence[Event]
    rhs: object
    events_kernel: object
    reset: object
    discrete: Mapping[str, int] = field(default_factory=dict)
    jac: object = None
    rhs_p: object = None
    event_grad: object = None
    event_grad_p: object = None
    reset_jac: object = None
    reset_jac_p: object = None
    description: str = ""
    state_units: Mapping[str, str] = field(default_factory=dict)
    integrator_defaults: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self):
        self.states = tuple(self.states)
        if isinstance(self.parameters, Mapping):
            self.parameters = tuple(Parameter(k, float(v)) for k, v in self.parameters.items())
        else:
            self.parameters = tuple(self.parameters)
        self.events = tuple(self.events)
        self.discrete = dict(self.discrete)
        for what, names in (("state", self.states),
                            ("parameter", [q.name for q in self.parameters]),
                            ("event", [e.name for e in self.events]),
                            ("discrete state", list(self.discrete))):
            dup = {x for x in names if list(names).count(x) > 1}
            if dup:
                raise ModelError(f"model {self.name!r}: duplicate {what} names {sorted(dup)}")
        if not self.states:
            raise ModelError(f"model {self.name!r} has no states")
        for kname, sig, req in (("rhs", K.RHS_SIGNATURE, True), ("jac", K.JAC_SIGNATURE, False),
                                ("rhs_p", K.JAC_SIGNATURE, False),
                                ("event_grad", K.EVENT_GRAD_SIGNATURE, False),
                                ("event_grad_p", K.EVENT_GRAD_SIGNATURE, False),
                                ("reset", K.RESET_SIGNATURE, True),
                                ("reset_jac", K.RESET_JAC_SIGNATURE, False),
                                ("reset_jac_p", K.RESET_JAC_SIGNATURE, False)):
            _check_kernel(kname, getattr(self, kname), sig, req)
        _check_kernel("events", self.events_kernel, K.EVENTS_SIGNATURE, True)
        self._param_low = np.array([q.minimum for q in self.parameters], dtype=np.float64)
        self._param_high = np.array([q.maximum for q in self.parameters], dtype=np.float64)
        self._param_positive = np.array([q.positive for q in self.parameters], dtype=bool)
        self._check_parameter_values(self.default_parameters(), "default ")
        self._param_index = {q.name: i for i, q in enumerate(self.parameters)}
        self._state_index = {x: i for i, x in enumerate(self.states)}
        self._event_index = {e.name: i for i, e in enumerate(self.events)}

    # ---- sizes and names ----------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of continuous states."""
        return len(self.states)

    @property
    def m(self) -> int:
        """Number of events."""
        return len(self.events)

    @property
    def n_params(self) -> int:
        """Number of parameters."""
        return len(self.parameters)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(q.name for q in self.parameters)

    @property
    def event_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.events)

    @property
    def directions(self) -> np.ndarray:
        """Crossing direction of each event (int64 array)."""
        return np.array([e.direction for e in self.events], dtype=np.int64)

    def state_index(self, name: str) -> int:
        """Index of a state by name (raises ModelError listing the names)."""
        return self._lookup(self._state_index, name, "state")

    def parameter_index(self, name: str) -> int:
        """Index of a parameter by name."""
        return self._lookup(self._param_index, name, "parameter")

    def event_index(self, name: str | int) -> int:
        """Index of an event by name (an int is checked and returned)."""
        if isinstance(name, (int, np.integer)):
            if not 0 <= int(name) < self.m:
                raise ModelError(f"model {self.name!r} has events 0..{self.m - 1}, not {name}")
            return int(name)
        return self._lookup(self._event_index, name, "event")

    def _lookup(self, table, name, what):
        try:
            return table[name]
        except KeyError:
            raise ModelError(f"model {self.name!r} has no {what} {name!r}; its {what}s are "
                             f"{', '.join(table)}") from None

    # ---- values ---------------------------------------------------------------------------
    def default_parameters(self) -> np.ndarray:
        """The default parameter vector (a new array)."""
        return np.array([q.value for q in self.parameters], dtype=np.float64)

    def parameter_vector(self, p: None | Mapping[str, float] | Iterable[float] = None,
                         **overrides: float) -> np.ndarray:
        """Return a full parameter vector.

        Parameters
        ----------
        p : None, mapping or array-like
            ``None``: the defaults; a mapping: defaults with these values replaced; an array:
            the full vector (checked for length and finiteness).
        **overrides : float
            Further values by name.
        """
        if p is None:
            vec = self.default_parameters()
        elif isinstance(p, Mapping):
            vec = self.default_parameters()
            overrides = {**p, **overrides}
        else:
            try:
                vec = np.array(p, dtype=np.float64).ravel()
            except (TypeError, ValueError) as exc:
                raise ModelError(f"the parameters of model {self.name!r} must be numbers (an "
                                 f"array of {self.n_params}, or a mapping of names); got "
                                 f"{p!r}") from exc
            if vec.size != self.n_params:
                raise ModelError(f"model {self.name!r} has {self.n_params} parameters "
                                 f"({', '.join(self.parameter_names)}), got {vec.size} values")
        for key, value in overrides.items():
            vec[self.parameter_index(key)] = _number(value, f"parameter {key!r}")
        self._check_parameter_values(vec)
        return np.ascontiguousarray(vec)

    def _check_parameter_values(self, vec: np.ndarray, which: str = "") -> None:
        """Raise ModelError unless every entry is finite and in its parameter's range."""
        if not np.isfinite(vec).all():
            bad = [self.parameter_names[i] for i in np.flatnonzero(~np.isfinite(vec))]
            raise ModelError(f"{which}parameters {bad} of model {self.name!r} are not finite")
        ok = (vec >= self._param_low) & (vec <= self._param_high) & (
            (vec > 0) | ~self._param_positive)
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            q, value = self.parameters[i], vec[i]
            what = f" ({q.description})" if q.description else ""
            raise ModelError(f"{which}parameter {q.name!r}{what} of model {self.name!r} is "
                             f"{value:g} {q.unit}".rstrip() + f"; it must be {q.range_text()}")

    def discrete_vector(self, s: None | Mapping[str, int] | Iterable[int] = None) -> np.ndarray:
        """Return a full discrete-state vector (defaults, a mapping of changes, or an array)."""
        base = np.array(list(self.discrete.values()), dtype=np.int64)
        if s is None:
            return base
        if isinstance(s, Mapping):
            names = list(self.discrete)
            for key, value in s.items():
                if key not in self.discrete:
                    raise ModelError(f"model {self.name!r} has no discrete state {key!r}; "
                                     f"its discrete states are {', '.join(names)}")
                base[names.index(key)] = int(value)
            return base
        vec = np.array(s, dtype=np.int64).ravel()
        if vec.size != len(self.discrete):
            raise ModelError(f"model {self.name!r} has {len(self.discrete)} discrete states, "
                             f"got {vec.size} values")
        return np.ascontiguousarray(vec)

    def state_vector(self, x: Mapping[str, float] | Iterable[float]) -> np.ndarray:
        """Return a state vector from a full array or a mapping of names (others zero)."""
        if not isinstance(x, (np.ndarray, list, tuple)) and isinstance(x, Mapping):
            vec = np.zeros(self.n)
            for key, value in x.items():
                vec[self.state_index(key)] = _number(value, f"state {key!r}")
        else:
            try:
                vec = np.array(x, dtype=np.float64).ravel()
            except (TypeError, ValueError) as exc:
                raise ModelError(f"the state of model {self.name!r} must be numbers (an array "
                                 f"of {self.n}, or a mapping of state names); got {x!r}") from exc
        if vec.size != self.n:
            raise ModelError(f"model {self.name!r} has {self.n} states "
                             f"({', '.join(self.states)}), got {vec.size} values")
        if not np.isfinite(vec).all():
            bad = ", ".join(f"{self.states[i]} = {vec[i]}" for i in np.flatnonzero(~np.isfinite(vec)))
            raise ModelError(f"initial state of model {self.name!r} is not finite: {bad}")
        return np.ascontiguousarray(vec)

    # ---- evaluations from Python (tests, saltation, Poincaré projections) -----------------
    def _args(self, x, s, p):
        return (np.ascontiguousarray(x, dtype=np.float64),
                self.discrete_vector(s) if s is None or isinstance(s, Mapping)
                else np.ascontiguousarray(s, dtype=np.int64),
                self.parameter_vector(p) if p is None or isinstance(p, Mapping)
                else np.ascontiguousarray(p, dtype=np.float64))

    def f(self, x, s=None, p=None) -> np.ndarray:
        """The vector field f(x, s, p)."""
        x, s, p = self._args(x, s, p)
        out = np.empty(self.n)
        self.rhs(x, s, p, out)
        return out

    def h(self, x, s=None, p=None) -> np.ndarray:
        """All event functions h(x, s, p) (nan where an event cannot occur)."""
        x, s, p = self._args(x, s, p)
        out = np.empty(self.m)
        self.events_kernel(x, s, p, out)
        return out

    def g(self, event, x, s=None, p=None) -> tuple[np.ndarray, np.ndarray]:
        """The reset of ``event``: returns (x⁺, s⁺)."""
        i = self.event_index(event)
        x, s, p = self._args(x, s, p)
        xo = np.empty(self.n)
        so = np.empty(s.size, dtype=np.int64)
        self.reset(i, x, s, p, xo, so)
        return xo, so

    def jacobian(self, x, s=None, p=None) -> np.ndarray:
        """∂f/∂x (kernel, or central differences)."""
        x, s, p = self._args(x, s, p)
        if self.jac is not None:
            out = np.empty((self.n, self.n))
            self.jac(x, s, p, out)
            return out
        return central_difference(lambda v: self.f(v, s, p), x)

    def jacobian_p(self, x, s=None, p=None) -> np.ndarray:
        """∂f/∂p (kernel, or central differences), shape (n, n_params)."""
        x, s, p = self._args(x, s, p)
        if self.rhs_p is not None:
            out = np.empty((self.n, self.n_params))
            self.rhs_p(x, s, p, out)
            return out
        return central_difference(lambda q: self.f(x, s, q), p)

    def event_gradient(self, event, x, s=None, p=None) -> np.ndarray:
        """∂h_i/∂x (kernel, or central differences)."""
        i = self.event_index(event)
        x, s, p = self._args(x, s, p)
        if self.event_grad is not None:
            out = np.empty(self.n)
            self.event_grad(i, x, s, p, out)
            return out
        return central_difference(lambda v: self.h(v, s, p)[i:i + 1], x)[0]

    def event_gradient_p(self, event, x, s=None, p=None) -> np.ndarray:
        """∂h_i/∂p (kernel, or central differences)."""
        i = self.event_index(event)
        x, s, p = self._args(x, s, p)
        if self.event_grad_p is not None:
            out = np.empty(self.n_params)
            self.event_grad_p(i, x, s, p, out)
            return out
        return central_difference(lambda q: self.h(x, s, q)[i:i + 1], p)[0]

    def reset_jacobian(self, event, x, s=None, p=None) -> np.ndarray:
        """∂g_i/∂x with the discrete state held (kernel, or central differences)."""
        i = self.event_index(event)
        x, s, p = self._args(x, s, p)
        if self.reset_jac is not None:
            out = np.empty((self.n, self.n))
            self.reset_jac(i, x, s, p, out)
            return out
        return central_difference(lambda v: self.g(i, v, s, p)[0], x)

    def reset_jacobian_p(self, event, x, s=None, p=None) -> np.ndarray:
        """∂g_i/∂p (kernel, or central differences), shape (n, n_params)."""
        i = self.event_index(event)
        x, s, p = self._args(x, s, p)
        if self.reset_jac_p is not None:
            out = np.empty((self.n, self.n_params))
            self.reset_jac_p(i, x, s, p, out)
            return out
        return central_difference(lambda q: self.g(i, x, s, q)[0], p)

    def saltation(self, event, x, s=None, p=None) -> np.ndarray:
        """The saltation matrix C = g_x + (f⁺ − g_x f⁻) h_x / (h_x f⁻) of ``event`` at x.

        Raises
        ------
        ModelError
            If the crossing is tangential (h_x f⁻ = 0): the saltation matrix is unbounded.
        """
        i = self.event_index(event)
        x, s, p = self._args(x, s, p)
        fm = self.f(x, s, p)
        xp, sp = self.g(i, x, s, p)
        fp = self.f(xp, sp, p)
        hx = self.event_gradient(i, x, s, p)
        G = self.reset_jacobian(i, x, s, p)
        denom = hx @ fm
        if denom == 0.0:
            raise ModelError(f"event {self.events[i].name!r} is crossed tangentially "
                             "(h_x f = 0): the saltation matrix is unbounded (grazing)")
        return G + np.outer(fp - G @ fm, hx) / denom

    def parameter_table(self) -> list[dict]:
        """The parameters as rows ``{name, value, unit, source, description}``."""
        return [dict(name=q.name, value=q.value, unit=q.unit, source=q.source,
                     description=q.description) for q in self.parameters]

    def __repr__(self) -> str:
        return (f"HybridSystem({self.name!r}, n={self.n}, events={list(self.event_names)}, "
                f"parameters={list(self.parameter_names)})")
