"""Trajectory: the result of :func:`walkerlab.integrate`, with its event log."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["EventRecord", "EventLog", "Trajectory"]


@dataclass(frozen=True)
class EventRecord:
    """One event of a trajectory.

    Attributes
    ----------
    t : float
        Time of the event.
    index : int
        Event index in the model.
    name : str
    x_before, x_after : ndarray
        Continuous state just before and just after the reset.
    s_before, s_after : ndarray
        Discrete state before and after.
    transversality : float
        ``h_x·f⁻ / (|h_x| |f⁻|)``: 0 for a tangential (grazing) crossing, ±1 for a normal one.
    """

    t: float
    index: int
    name: str
    x_before: np.ndarray
    x_after: np.ndarray
    s_before: np.ndarray
    s_after: np.ndarray
    transversality: float


@dataclass(frozen=True)
class EventLog:
    """The events of a trajectory as arrays (``t``, ``index``, ``x_before``, ...).

    Iterating yields :class:`EventRecord` objects; ``len`` is the number of events.
    """

    names: tuple
    t: np.ndarray
    index: np.ndarray
    x_before: np.ndarray
    x_after: np.ndarray
    s_before: np.ndarray
    s_after: np.ndarray
    transversality: np.ndarray

    @classmethod
    def from_arrays(cls, names, t, index, x_before, x_after, s_before, s_after,
                    transversality) -> "EventLog":
        """The integrator's constructor (the fields in order, set at once: the generated
        ``__init__`` of a frozen dataclass sets them one by one, three times slower)."""
        log = object.__new__(cls)
        log.__dict__.update(names=names, t=t, index=index, x_before=x_before, x_after=x_after,
                            s_before=s_before, s_after=s_after, transversality=transversality)
        return log

    def __len__(self) -> int:
        return self.t.size

    def __getitem__(self, k) -> EventRecord:
        i = int(self.index[k])
        return EventRecord(float(self.t[k]), i, self.names[i], self.x_before[k],
                           self.x_after[k], self.s_before[k], self.s_after[k],
                           float(self.transversality[k]))

    def __iter__(self):
        return (self[k] for k in range(len(self)))

    def of(self, name: str) -> np.ndarray:
        """Positions in the log of every occurrence of the event called ``name``."""
        return np.flatnonzero(self.index == self.names.index(name))

    def sequence(self) -> list[str]:
        """Event names in order of occurrence."""
        return [self.names[i] for i in self.index]

    def table(self) -> str:
        """A Markdown table: time, event, discrete state before and after."""
        rows = ["| # | t (s) | event | s before | s after |", "|---|---|---|---|---|"]
        for k, r in enumerate(self):
            rows.append(f"| {k} | {r.t:.6f} | {r.name} | {list(r.s_before)} | "
                        f"{list(r.s_after)} |")
        return "\n".join(rows)


@dataclass(frozen=True)
class Trajectory:
    """Result of integrating a hybrid system.

    Attributes
    ----------
    system : HybridSystem
    status : str
        ``"end"`` (reached the final time) or ``"terminal"`` (a terminal event occurred), or
        the failure kind when attached to an :class:`~walkerlab.errors.IntegrationError`.
    t0, t : float
        Initial and final time.
    x0, x, s0, s : ndarray
        Initial and final continuous and discrete states.
    p : ndarray
        The parameter vector used.
    events : EventLog
    steps_t, steps_x, steps_s : ndarray
        Accepted step points (with both sides of every event at the same time), when
        ``save_steps`` was on.
    t_eval, x_eval, s_eval : ndarray
        The states at the requested output times.
    stm : ndarray or None
        ∂x(t)/∂(initial condition) applied to the initial tangent matrix (the
        state-transition matrix when that was the identity), with saltation at every event.
    param_sensitivity : ndarray or None
        ∂x(t)/∂p for the requested parameters (columns in ``sensitivity_params`` order).
    stm_before_last_event, param_sensitivity_before_last_event : ndarray or None
        The same just before the last event's reset (used by Poincaré maps).
    sensitivity_params : tuple of str
    occurrences : dict
        Number of occurrences of each event.
    closest_approach : dict
        Per event: the smallest clearance seen, as ``(clearance, time, state)``, or
        ``(inf, nan, None)``. The clearance of an interior extremum of the event function on
        the side it crosses from is its distance from zero; an extremum beyond the guard
        (possible when the event's reset leaves the motion unchanged, i.e. a monitor)
        counts negative with its depth; an event that fired without such an extremum has
        clearance ``-1e-300``. Through a grazing bifurcation the clearance changes sign.
    armed : ndarray of int
        Arming of each event at the end: 1 armed, 0 disarmed, 2 pending (it arms as soon as
        it is on the side it crosses from by any amount: a guard with a direction that
        another event's reset made defined or moved, such as a contact's liftoff; one held
        within ``event_tol`` of zero right after that reset is 2 too, see
        :mod:`walkerlab.hybrid.engine`), 3 pending and made so by the event instant the run
        ended at (a terminal event; the at-zero rule applies to it in a continued run).
        Pass it as ``armed`` to continue the run exactly; ``armed == 1`` is the mask of
        armed events (not ``armed`` itself: 2 and 3 are true).
    stats : dict
        ``steps``, ``accepted``, ``rejected``, ``rhs_evaluations``, ``events``.
    """

    system: object
    status: str
    t0: float
    t: float
    x0: np.ndarray
    x: np.ndarray
    s0: np.ndarray
    s: np.ndarray
    p: np.ndarray
    events: EventLog
    steps_t: np.ndarray
    steps_x: np.ndarray
    steps_s: np.ndarray
    t_eval: np.ndarray
    x_eval: np.ndarray
    s_eval: np.ndarray
    stm: np.ndarray | None
    param_sensitivity: np.ndarray | None
    stm_before_last_event: np.ndarray | None
    param_sensitivity_before_last_event: np.ndarray | None
    sensitivity_params: tuple
    occurrences: dict
    closest_approach: dict
    armed: np.ndarray
    stats: dict = field(default_factory=dict)

    @classmethod
    def from_fields(cls, **fields) -> "Trajectory":
        """The integrator's constructor: every field by name, set in one step.

        The generated ``__init__`` of a frozen dataclass sets its 25 fields one by one through
        ``object.__setattr__``, about 10 µs, a tenth of a short run's fixed cost; this sets
        the instance dictionary at once. All fields must be given.
        """
        missing = cls._FIELDS.difference(fields)
        if missing or len(fields) != len(cls._FIELDS):
            raise TypeError(f"Trajectory.from_fields needs exactly the fields "
                            f"{sorted(cls._FIELDS)}; missing {sorted(missing)}")
        traj = object.__new__(cls)
        traj.__dict__.update(fields)
        return traj

    def component(self, name: str) -> np.ndarray:
        """The step-point time series of one state component, by name."""
        return self.steps_x[:, self.system.state_index(name)]

    def __repr__(self) -> str:
        return (f"Trajectory({self.system.name}, status={self.status!r}, t={self.t0:g}->"
                f"{self.t:g}, events={len(self.events)}, steps={self.stats.get('accepted')})")


Trajectory._FIELDS = frozenset(f.name for f in fields(Trajectory))
