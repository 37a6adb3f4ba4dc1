"""PoincareMap: the return map of a hybrid flow to a section given as one of its events.

The section is an event of the system, e.g. heel strike, a hip-angle crossing, or a
forcing phase. The map takes the state just after that event's reset to the state just
after its ``period``-th next occurrence. Its Jacobian comes from the variational equations
with a saltation matrix at every event (thesis eqs 2.28–2.31); at the section itself the
flow direction is projected out:

    ∂P = M − f⁺ (h_x S⁻) / (h_x f⁻),    ∂P/∂p = M_p − f⁺ (h_x S_p⁻ + h_p) / (h_x f⁻),

where ``M`` is the full monodromy matrix (with the section's own saltation matrix, so it has
the trivial multiplier 1 along the flow), ``S⁻`` the state-transition matrix just before the
last section crossing and ``f∓`` the vector field before and after its reset. Both formulas
act column by column, so only the columns of the map's coordinates are integrated (see
``full_monodromy``).

Coordinates that are cyclic (a walker's position down the slope) or fixed by the section
(a forcing phase on a stroboscopic section) can be left out of the map with ``free``: they
are then held at their ``reference`` values at the start of every return.
"""

from __future__ import annotations

import copy
from typing import Mapping, Sequence

import numpy as np

from ..errors import ModelError, MotionEndedError, SectionError
from ..hybrid.integrate import integrate
from ..hybrid.options import IntegratorOptions
from ..hybrid.system import HybridSystem
from ..validation import is_count
from .maps import Map, MapEvaluation

__all__ = ["PoincareMap"]


#: a motion whose section event function came this close to zero (its units) without
#: crossing it is reported as touching the section tangentially
TANGENTIAL_CLEARANCE = 1e-6


class PoincareMap(Map):
    """Return map of a hybrid system to one of its events.

    Parameters
    ----------
    system : HybridSystem
    section : str
        Name of the event that defines the section.
    period : int
        Number of section crossings per map iterate (period-n maps).
    s0 : mapping, array-like or callable, optional
        Discrete state just after the section event (default: the model's defaults), or
        ``s0(x, p) -> s`` deriving it from the continuous state (e.g. a walker's
        ``consistent_discrete``), which keeps the map valid when a contact mode at the
        section changes along a branch.
    arrival : str, optional
        End the map at this event instead of the section (default: the section itself).
    transform : (ndarray, callable), optional
        ``(R, s_map)`` applied after arrival: the state becomes ``R x`` and the discrete
        state ``s_map(s)``. With a symmetry (e.g. a walker's mirror, arrival at the other
        leg's crossing) this gives the symmetry-reduced half map, whose fixed points are
        the symmetric orbits.
    free : sequence of str or int, optional
        State components that are the map's coordinates (default: all).
    reference : mapping or array-like, optional
        Full state supplying the components that are not free (default zeros).
    shift : mapping of state name to value, optional
        Advance of a free component per iterate that does not count as a change (e.g.
        ``{"theta": 2*np.pi}`` for an unwrapped phase); see :class:`~walkerlab.Map`.
    p : mapping, optional
        Parameter values that replace the model's defaults for this map.
    t_max : float
        Longest time allowed for ``period`` returns; a longer one raises SectionError.
    min_return_time : float
        Crossings of the section earlier than this after the start are ignored, so that a
        start slightly off the section (Newton iterates, finite differences) does not count
        as an immediate return; it must be shorter than any genuine return.
    integrator : mapping or IntegratorOptions, optional
        Integrator options (``rtol``, ``atol``, ``method``, ...: see
        :class:`~walkerlab.hybrid.options.IntegratorOptions`); a mapping applies on top of the model's own
        ``integrator_defaults``. The map sets ``terminal``, ``stm``, ``tangent`` and
        ``param_sensitivity`` itself.
    full_monodromy : bool
        Integrate all ``n`` columns of the state-transition matrix, so that an evaluation
        with ``jacobian=True`` has the full ``n`` × ``n`` monodromy in ``extra["monodromy"]``
        (the conformance checks use it). By default only the columns of the free
        coordinates are integrated, which is all the Jacobian needs, and
        ``extra["monodromy"]`` is there only when every coordinate is free;
        ``extra["reduced_monodromy"]`` (its free rows and columns) always is. See
        :meth:`with_full_monodromy`.
    """

    def __init__(self, system: HybridSystem, section: str, *, period: int = 1, s0=None,
                 arrival: str | None = None, transform=None,
                 free: Sequence[str | int] | None = None, reference=None,
                 shift: Mapping[str, float] | None = None, p: Mapping | None = None,
                 t_max: float = 100.0, min_return_time: float = 1e-3,
                 integrator: Mapping | IntegratorOptions | None = None,
                 full_monodromy: bool = False):
        if not is_count(period):
            raise ModelError(f"period must be an integer >= 1, got {period!r}")
        if not (np.isfinite(t_max) and t_max > 0):
            raise ModelError(f"t_max must be a positive time (s), got {t_max!r}")
        self.system = system
        self.section = section
        self.section_index = system.event_index(section)
        self.period = int(period)
        self.s0 = s0 if callable(s0) else system.discrete_vector(s0)
        self.arrival = section if arrival is None else arrival
        self.arrival_index = system.event_index(self.arrival)
        if transform is not None:
            R, s_map = transform
            R = np.asarray(R, dtype=float)
            if R.shape != (system.n, system.n):
                raise ModelError(f"transform matrix must be {system.n} x {system.n}")
            transform = (R, s_map)
        self.transform = transform
        if free is None:
            self.free = np.arange(system.n)
        else:
            self.free = np.array([system.state_index(f) if isinstance(f, str) else int(f)
                                  for f in free], dtype=np.int64)
            bad = [int(i) for i in self.free if not 0 <= i < system.n]
            if bad:
                raise ModelError(f"free: state indices {bad} are out of range; model "
                                 f"{system.name!r} has states 0..{system.n - 1} "
                                 f"({', '.join(system.states)})")
            if np.unique(self.free).size != self.free.size:
                raise ModelError(f"free names a coordinate twice: {list(free)}")
            if not self.free.size:
                raise ModelError("free is empty: a map needs at least one free coordinate")
        self.dim = self.free.size
        self.reference = (np.zeros(system.n) if reference is None
                          else system.state_vector(reference))
        self.shift = np.zeros(self.dim)
        for name, value in (shift or {}).items():
            where = np.flatnonzero(self.free == system.state_index(name))
            if not where.size:
                raise ModelError(f"shift given for {name!r}, which is not a free coordinate")
            self.shift[where[0]] = float(value)
        self.parameter_names = system.parameter_names
        self._defaults = system.parameter_vector(p)
        self.t_max = float(t_max)
        self.min_return_time = float(min_return_time)
        self.integrator = (integrator if isinstance(integrator, IntegratorOptions)
                           else dict(integrator or {}))
        self.coordinate_names = tuple(system.states[i] for i in self.free)
        self.full_monodromy = bool(full_monodromy)
        # the arrival's count, and every event that ends the motion (its first occurrence)
        self._terminal = {self.arrival: self.period,
                          **{e.name: 1 for e in system.events
                             if e.ends_motion and e.name != self.arrival}}

    def default_parameters(self) -> np.ndarray:
        return self._defaults.copy()

    @property
    def composable(self) -> bool:
        """Whether ``with_period`` applies (the map returns to its own section untransformed)."""
        return self.arrival == self.section and self.transform is None

    def discrete_state(self, x, p) -> np.ndarray:
        """The discrete state the map starts from at ``x``."""
        return (self.system.discrete_vector(self.s0(x, p)) if callable(self.s0)
                else self.s0)

    def with_period(self, period: int) -> "PoincareMap":
        """The same map iterated ``period`` times per evaluation (a map that returns to its
        own section untransformed; use :func:`walkerlab.iterated_map` for any map)."""
        if not self.composable:
            raise ModelError("with_period needs a map that returns to its own section "
                             "untransformed; use walkerlab.iterated_map")
        return PoincareMap(self.system, self.section, period=period, s0=self.s0,
                           free=self.free, reference=self.reference,
                           shift={self.system.states[i]: v * period / self.period
                                  for i, v in zip(self.free, self.shift) if v},
                           p=dict(zip(self.parameter_names, self._defaults)),
                           t_max=self.t_max * period / self.period,
                           min_return_time=self.min_return_time, integrator=self.integrator,
                           full_monodromy=self.full_monodromy)

    def with_full_monodromy(self) -> "PoincareMap":
        """The same map integrating all columns of the monodromy (``full_monodromy=True``)."""
        twin = copy.copy(self)
        twin.full_monodromy = True
        return twin

    def _missed_section(self, traj) -> str:
        """What happened when ``traj`` did not reach the section ``period`` times: a
        tangential touch, the run ending for another reason, or no return at all."""
        head = (f"model {self.system.name!r}: the section {self.arrival!r} was crossed "
                f"{traj.occurrences[self.arrival]} of {self.period} times within "
                f"t_max={self.t_max:g} s")
        clearance, t_close, _ = traj.closest_approach[self.arrival]
        if traj.status == "terminal" and len(traj.events):
            last = traj.events[len(traj.events) - 1]
            what = self.system.events[last.index].description
            return (f"{head}: the motion ended at t = {last.t:.6g} s at event {last.name!r}"
                    + (f" ({what})" if what else ""))
        if traj.status != "end":
            return f"{head}: the run ended early ({traj.status})"
        if 0.0 <= clearance <= TANGENTIAL_CLEARANCE:
            return (f"{head}: at t = {t_close:.6g} s the motion touched the section "
                    f"tangentially, its event function reaching {clearance:.3g} from zero "
                    "without crossing (the section is not transversal to this motion); start "
                    "nearer an orbit that crosses it, or choose another section")
        near = (f"; its closest approach to the section was {clearance:.3g} at t = "
                f"{t_close:.6g} s" if np.isfinite(clearance) and clearance > 0 else "")
        return (f"{head}: the motion did not return to it (it fell, or left the section's "
                f"domain){near}; raise t_max or start nearer an orbit")

    def full_state(self, z) -> np.ndarray:
        """The full state on the section for map coordinates ``z``."""
        x = self.reference.copy()
        x[self.free] = z
        return x

    def _evaluate(self, z, p, jacobian, params):
        sys = self.system
        x0 = self.full_state(z)
        # the monodromy's columns integrated, and where the free ones are among them
        all_columns = self.full_monodromy or np.unique(self.free).size == sys.n
        columns, free_columns = ((np.arange(sys.n), self.free) if all_columns
                                 else (self.free, np.arange(self.dim)))
        tangent = np.eye(sys.n)[:, columns] if jacobian else None
        traj = integrate(sys, x0, (0.0, self.t_max), s0=self.discrete_state(x0, p), p=p,
                         terminal=self._terminal, stm=False, tangent=tangent,
                         param_sensitivity=params,
                         blank={self.section: self.min_return_time,
                                self.arrival: self.min_return_time}, options=self.integrator)
        if traj.status != "terminal" or traj.occurrences[self.arrival] < self.period:
            ended = any(traj.occurrences[name] for name in self._terminal if name != self.arrival)
            raise (MotionEndedError if ended else SectionError)(self._missed_section(traj), traj)
        R = None if self.transform is None else self.transform[0]
        x_img = traj.x if R is None else R @ traj.x
        s_img = traj.s if self.transform is None else np.asarray(self.transform[1](traj.s))
        extra = dict(time=traj.t, x=x_img, s=s_img, trajectory=traj,
                     events=traj.events.sequence(), clearance=traj.closest_approach)
        A = B = None
        if jacobian or params:
            last = traj.events[len(traj.events) - 1]
            if last.index != self.arrival_index:
                raise SectionError(f"the section event {self.arrival!r} coincided with event "
                                   f"{last.name!r} at t={last.t:g}; choose another section", traj)
            fm = sys.f(last.x_before, last.s_before, p)
            fp = sys.f(traj.x, traj.s, p)
            hx = sys.event_gradient(self.arrival_index, last.x_before, last.s_before, p)
            denom = float(hx @ fm)
            if denom == 0.0:
                raise SectionError(f"the orbit touches the section {self.section!r} "
                                   "tangentially: the return map is not differentiable", traj)
            if jacobian:
                M = traj.stm
                DP = M - np.outer(fp, hx @ traj.stm_before_last_event) / denom
                if R is not None:
                    M, DP, fp = R @ M, R @ DP, R @ fp
                A = DP[np.ix_(self.free, free_columns)]
                if all_columns:
                    extra["monodromy"] = M
                extra["reduced_monodromy"] = M[np.ix_(self.free, free_columns)]
                extra["flow_direction"] = fp[self.free]
                extra["flow_direction_full"] = fp
            if params:
                fpp = sys.f(traj.x, traj.s, p)
                hp = sys.event_gradient_p(self.arrival_index, last.x_before, last.s_before, p)
                idx = [sys.parameter_index(q) for q in params]
                Pp = (traj.param_sensitivity
                      - np.outer(fpp, hx @ traj.param_sensitivity_before_last_event + hp[idx])
                      / denom)
                B = (Pp if R is None else R @ Pp)[self.free]
        return MapEvaluation(np.asarray(z, dtype=float), x_img[self.free], A, B, p, extra)

    def __repr__(self) -> str:
        arr = "" if self.arrival == self.section else f", arrival={self.arrival!r}"
        tr = "" if self.transform is None else ", transformed"
        return (f"PoincareMap({self.system.name!r}, section={self.section!r}{arr}{tr}, "
                f"period={self.period}, coordinates={list(self.coordinate_names)})")
