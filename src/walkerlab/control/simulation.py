"""Simulations of a hybrid system under once-per-cycle control: controlled runs, measured
multipliers and basins of attraction.

Every return is a real integration of the hybrid system (:meth:`ControlledMap.step`) with
the control parameter held at the value the law chose on the section; nothing here uses the
linearisation, so these functions *measure* what :mod:`walkerlab.control.discontinuity`
predicts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..analysis.orbits import multipliers_of
from ..errors import ModelError, WalkerlabError
from ..numerics import FD_REL, central_difference
from .discontinuity import ControlledMap, FeedbackLaw

__all__ = ["ControlRun", "simulate_control", "measure_multipliers", "Basin",
           "basin_of_attraction", "returns_to_orbit"]

Schedule = FeedbackLaw | None | Callable[[int], FeedbackLaw | None]


def _law_at(schedule: Schedule, k: int) -> FeedbackLaw | None:
    return schedule(k) if callable(schedule) else schedule


@dataclass(frozen=True)
class ControlRun:
    """A simulated run under a control schedule.

    Attributes
    ----------
    z : ndarray (m + 1, dim)
        Map coordinates on Σ at the start and after each of the ``m`` completed returns.
    u : ndarray (m,)
        Control value held during each return.
    active : ndarray of bool (m,)
        Whether a feedback law chose the control (otherwise the nominal value was held).
    time : ndarray (m + 1,)
        Time at each section crossing, from 0.
    trajectories : list
        The trajectory of every return, when requested.
    error : WalkerlabError or None
        The failure that ended the run early (a Zeno sequence, a section not reached, ...).
    """

    z: np.ndarray
    u: np.ndarray
    active: np.ndarray
    time: np.ndarray
    trajectories: list = field(default_factory=list, repr=False)
    error: WalkerlabError | None = None

    @property
    def completed(self) -> bool:
        """Whether every requested return was simulated."""
        return self.error is None

    def distance(self, z_ref) -> np.ndarray:
        """Largest coordinate deviation ``max|z_k − z_ref|`` after each return."""
        return np.max(np.abs(self.z - np.asarray(z_ref, dtype=float)), axis=1)


def simulate_control(cmap: ControlledMap, z0, cycles: int, schedule: Schedule = None, *,
                     u_prev: float | None = None, keep_trajectories: bool = False,
                     raise_on_failure: bool = False) -> ControlRun:
    """Simulate ``cycles`` returns with the control chosen on Σ by a schedule of laws.

    Parameters
    ----------
    cmap : ControlledMap
    z0 : array-like
        Map coordinates on Σ at the start.
    cycles : int
    schedule : FeedbackLaw, None or callable
        The law of every return; ``None`` holds the nominal control (open loop); a callable
        ``schedule(k)`` gives the law (or ``None``) of return ``k`` (switching between laws
        or targets).
    u_prev : float, optional
        Control value of the return before the first (default: nominal).
    keep_trajectories : bool
        Keep each return's trajectory (for time-series plots).
    raise_on_failure : bool
        Re-raise an integration failure instead of returning the partial run.

    Returns
    -------
    ControlRun
    """
    if cycles < 0:
        raise ModelError(f"cycles must be >= 0, got {cycles}")
    z = np.asarray(z0, dtype=float).copy()
    if z.size != cmap.dim:
        raise ModelError(f"z0 has {z.size} entries; the map has {cmap.dim} coordinates "
                         f"({', '.join(cmap.coordinate_names)})")
    u_last = cmap.u_nominal if u_prev is None else float(u_prev)
    zs, us, active, times, trajs = [z.copy()], [], [], [0.0], []
    error = None
    for k in range(cycles):
        law = _law_at(schedule, k)
        u = cmap.u_nominal if law is None else law.control(z, u_last)
        try:
            z_next, ev = cmap.step(z, u, u_last, full=True)
        except WalkerlabError as exc:
            if raise_on_failure:
                raise
            error = exc
            break
        z = z_next
        u_last = u
        zs.append(z.copy())
        us.append(u)
        active.append(law is not None)
        times.append(times[-1] + float(ev.extra["time"]))
        if keep_trajectories:
            trajs.append(ev.extra["trajectory"])
    return ControlRun(np.array(zs), np.array(us), np.array(active, dtype=bool),
                      np.array(times), trajs, error)


def measure_multipliers(cmap: ControlledMap, law: FeedbackLaw, *,
                        rel: float = FD_REL) -> tuple[np.ndarray, np.ndarray]:
    """Multipliers of the controlled orbit measured from simulations of the controlled system.

    The closed-loop return map — the law chooses ``u_k`` on Σ, the hybrid system is
    integrated with it to the next crossing — is differentiated by central differences at
    the law's reference orbit. Its state is ``z`` or, when the previous control acts (Σ moves
    with the control, or ``κ ≠ 0``), ``(z, u_{k−1})``: the same coordinates as
    :meth:`ControlLinearisation.closed_loop`, so the two spectra compare one to one.

    Parameters
    ----------
    cmap : ControlledMap
    law : FeedbackLaw
    rel : float
        Relative step of the differences (:func:`walkerlab.numerics.central_difference`).
        A strongly curved map (a walker's stride map, where a hip-height change loads a
        stiff ground spring) needs a smaller step than the default, and then tight
        integration tolerances so that the differences are not noise: build the map (and so
        ``cmap``) with them, e.g. ``PoincareMap(..., integrator={"rtol": 1e-12, ...})``.

    Returns
    -------
    multipliers : ndarray
        By decreasing modulus.
    jacobian : ndarray
        The finite-difference closed-loop Jacobian.
    """
    augmented = cmap.dep is not None or law.kappa != 0.0

    def closed_loop(w):
        z = w[:cmap.dim]
        u_prev = w[cmap.dim] if augmented else law.u_ref
        u = law.control(z, u_prev)
        image = cmap.step(z, u, u_prev)
        return np.append(image, u) if augmented else image

    w0 = np.append(law.z_ref, law.u_ref) if augmented else law.z_ref.copy()
    J = central_difference(closed_loop, w0, rel=rel)
    return multipliers_of(J)[0], J


def returns_to_orbit(cmap: ControlledMap, law: FeedbackLaw | None, z0, z_ref, *,
                     cycles: int = 60, tol: float = 1e-6, escape: float = np.inf,
                     u_prev: float | None = None) -> tuple[bool, int, bool]:
    """Whether the (controlled) motion from ``z0`` reaches the orbit ``z_ref``: one point of
    a basin of attraction (:func:`basin_of_attraction`, or a parallel
    :func:`walkerlab.sweep.sweep` over starts).

    Parameters
    ----------
    cmap : ControlledMap
    law : FeedbackLaw or None
        Applied at every return (``None``: the nominal control held).
    z0, z_ref : array-like
        Start and orbit on Σ (map coordinates).
    cycles : int
        Returns allowed.
    tol : float
        Convergence threshold on ``max|z − z_ref|``.
    escape : float
        Stop early (not converged) when ``max|z − z_ref|`` exceeds this.
    u_prev : float, optional
        Control of the return before the first (default: the law's reference, or nominal).

    Returns
    -------
    converged : bool
    returns : int
        Returns needed (−1 when not converged).
    failed : bool
        The simulation stopped with an error (a fall, Zeno impacts, section not reached) or
        reached a non-finite state.
    """
    z = np.asarray(z0, dtype=float).copy()
    z_ref = np.asarray(z_ref, dtype=float)
    if u_prev is None:
        u_prev = cmap.u_nominal if law is None else law.u_ref
    for k in range(cycles + 1):
        d = float(np.max(np.abs(z - z_ref)))
        if not np.isfinite(d):
            return False, -1, True
        if d < tol:
            return True, k, False
        if d > escape or k == cycles:
            return False, -1, False
        u = cmap.u_nominal if law is None else law.control(z, u_prev)
        try:
            z = cmap.step(z, u, u_prev)
        except WalkerlabError:
            return False, -1, True
        u_prev = u
    return False, -1, False


@dataclass(frozen=True)
class Basin:
    """Which initial conditions of a 2D slice the controlled motion attracts.

    Attributes
    ----------
    axes : tuple of str
        The two map coordinates varied.
    values : tuple of ndarray
        Their grid values (``values[0]`` along columns, ``values[1]`` along rows).
    converged : ndarray of bool (len(values[1]), len(values[0]))
        Reached ``max|z − z*| < tol`` within the allowed returns.
    returns : ndarray of int
        Returns needed to converge (−1 where it did not).
    failed : ndarray of bool
        The simulation stopped with an error (Zeno impacts, section not reached, ...).
    z_ref : ndarray
        The controlled orbit.
    """

    axes: tuple
    values: tuple
    converged: np.ndarray
    returns: np.ndarray
    failed: np.ndarray
    z_ref: np.ndarray

    @property
    def fraction(self) -> float:
        """Fraction of the slice that converges."""
        return float(np.mean(self.converged))


def basin_of_attraction(cmap: ControlledMap, law: FeedbackLaw | None, axes, values, *,
                        base=None, cycles: int = 60, tol: float = 1e-6,
                        escape: float = np.inf, z_ref=None) -> Basin:
    """Basin of attraction of a (controlled) periodic orbit on a 2D slice of Σ.

    Parameters
    ----------
    cmap : ControlledMap
    law : FeedbackLaw or None
        The law applied at every return (``None``: the uncontrolled system, whose stable
        orbit is then given by ``z_ref``).
    axes : (str, str)
        Two map coordinates to vary.
    values : (array-like, array-like)
        Their grid values.
    base : array-like, optional
        The point the slice passes through (default: the orbit).
    cycles : int
        Returns allowed before a point counts as not converging.
    tol : float
        Convergence threshold on ``max|z − z*|``.
    escape : float
        Stop early (not converged) when ``max|z − z*|`` exceeds this.
    z_ref : array-like, optional
        The orbit (default ``law.z_ref``).

    Returns
    -------
    Basin
    """
    if z_ref is None:
        if law is None:
            raise ModelError("give z_ref (the orbit) when no law is applied")
        z_ref = law.z_ref
    z_ref = np.asarray(z_ref, dtype=float)
    names = list(cmap.coordinate_names)
    try:
        ia, ib = (names.index(a) for a in axes)
    except ValueError:
        raise ModelError(f"axes {axes} must be map coordinates: {', '.join(names)}") from None
    va, vb = (np.asarray(v, dtype=float) for v in values)
    start = z_ref.copy() if base is None else np.asarray(base, dtype=float).copy()
    converged = np.zeros((vb.size, va.size), dtype=bool)
    returns = np.full((vb.size, va.size), -1, dtype=np.int64)
    failed = np.zeros((vb.size, va.size), dtype=bool)
    u_ref = cmap.u_nominal if law is None else law.u_ref
    for r, b in enumerate(vb):
        for c, a in enumerate(va):
            z = start.copy()
            z[ia], z[ib] = a, b
            converged[r, c], returns[r, c], failed[r, c] = returns_to_orbit(
                cmap, law, z, z_ref, cycles=cycles, tol=tol, escape=escape, u_prev=u_ref)
    return Basin(tuple(axes), (va, vb), converged, returns, failed, z_ref)
