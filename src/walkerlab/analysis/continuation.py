"""Pseudo-arclength continuation of fixed points of maps, with bifurcation detection.

The unknowns are ``u = (z, λ)``: the map coordinates and one parameter. A branch solves
``G(u) = F(z, λ) − z − shift = 0``. From a point ``u_k`` with unit tangent ``t_k`` (the null
vector of ``[∂F − I, ∂F/∂λ]``, oriented like the previous one), the predictor
``u_k + Δs t_k`` is corrected by Newton's method on ``G(u) = 0, t_k · (u − u_pred) = 0``.

Along the branch these test functions are monitored; a sign change between two points is
located by the Illinois method on the arclength step (each trial point is corrected onto the
branch):

- *fold* (a multiplier at +1): ``dλ/ds``, the parameter component of the tangent;
- *branch point* (pitchfork, transcritical; +1): ``det [[∂F − I, ∂F/∂λ], [tᵀ]]``;
- *flip* (period doubling; −1): ``det(∂F + I)``;
- *Neimark–Sacker* (``e^{±iϑ}``): ``Π_{i<j} (μ_i μ_j − 1)``, kept only if a complex pair
  lies on the unit circle (otherwise it is a neutral saddle); a sign change between two
  points neither of which has a complex pair is not located at all;
- *grazing* (any multipliers): the clearance of a named event along the orbit.

At a flip or branch point, :func:`switch_branch` starts the period-doubled branch or the
other branch of the pitchfork.

What is continued (the map, the start, the parameter) is given to :func:`continuation`;
how, by two values: the algorithm (:class:`PseudoArclength`, the predictor–corrector above,
or :class:`Natural`, Newton solves at given parameter values) and the
:class:`ContinuationSettings` shared by both (bounds, number of points, tolerance, which
bifurcations to detect, progress). :func:`step_across` tells a jump of a map from a corner
where a continuation stalls.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from ..errors import ContinuationError, ConvergenceError, IntegrationError, ModelError
from ..numerics import broyden_update
from ..progress import Progress
from ..validation import is_count
from .maps import Map, MapEvaluation
from .orbits import PeriodicOrbit, find_periodic_orbit, orbit_from_evaluation

__all__ = ["BranchPoint", "Bifurcation", "Branch", "BranchRecord", "NaturalBranch",
           "PseudoArclength", "Natural", "ContinuationSettings", "continuation",
           "switch_branch", "iterated_map", "neimark_sacker_angle", "is_genuine_neimark_sacker",
           "StepAcross", "step_across"]

TESTS = ("fold", "branch_point", "flip", "neimark_sacker")

#: the step grows by 1.5 after a quasi-Newton correction of at most this many iterations
#: (plain map evaluations) and halves after one of at least ``SHRINK_QUASI_NEWTON``
GROW_QUASI_NEWTON = 8
SHRINK_QUASI_NEWTON = 16


def _positive(owner: str, name: str, value, finite: bool = True) -> float:
    """``value`` as a float, or a ModelError naming the field if it is not > 0."""
    v = float(value)
    if not (v > 0 and (np.isfinite(v) or not finite)):
        raise ModelError(f"{owner}: {name} must be a positive{' finite' if finite else ''} "
                         f"number, got {value!r}")
    return v


@dataclass(frozen=True)
class PseudoArclength:
    """Pseudo-arclength continuation: an Euler predictor along the branch's tangent and a
    Newton corrector on the hyperplane through the prediction orthogonal to it (see the
    module docstring); the step adapts to the corrector's iterations.

    Parameters
    ----------
    ds : float
        First arclength step, in the scaled coordinates ``(z, λ/scale)`` (map coordinates'
        units; the parameter counts in units of ``scale``). It may exceed ``ds_max``: the
        first step is ``ds``, and every later step grows only up to ``ds_max`` (the step
        after a first easy one is ``min(1.5 ds, ds_max)``).
    ds_min, ds_max : float
        Smallest and largest step. A step is halved when the corrector fails, moves too far
        or the tangent turns too much; the branch stops when it falls below ``ds_min``.
    scale : float
        Typical size of a parameter change (the parameter's units): the arclength is
        measured in ``(z, λ/scale)``, so a small ``scale`` makes parameter changes count
        more (steps ``ds`` then advance the parameter by about ``ds·scale`` where the branch
        is flat in ``z``). :func:`switch_branch` keeps the old branch's.
    max_turn : float
        Largest angle (rad, in (0, π]) between successive tangents before the step is halved.
    max_correction : float
        Largest corrector displacement, as a fraction of the step, before the step is halved
        (a larger one usually means the corrector landed on a nearby branch).
    chord : bool
        Quasi-Newton corrector (default): start from the previous point's Jacobian and
        refine it by Broyden's rank-one updates, so that an iteration costs one plain map
        evaluation; the Jacobian is recomputed in full once if the residual stalls, and once
        at the new point (its tangent and multipliers). ``False``: full Newton, a Jacobian
        (a sensitivity integration) at every iteration.
    tangent : array-like, optional
        Initial tangent in the scaled coordinates (branch switching); default the null
        vector of the Jacobian, oriented by ``direction``. Stored as a tuple of floats.
    corrector_max_iter : int
        Newton iterations of the full-Newton corrector; the quasi-Newton one gets three
        times as many (they are cheaper). The step grows by 1.5 after a point whose
        correction took few iterations (full Newton: at most 2; quasi-Newton: at most
        ``GROW_QUASI_NEWTON`` = 8) and halves after one that took many (5;
        ``SHRINK_QUASI_NEWTON`` = 16). (Here and not in :class:`ContinuationSettings`:
        :class:`Natural` has its own Newton solver and limit.)

    Raises
    ------
    ModelError
        For a step that is not positive, ``ds_min > ds_max`` or ``ds < ds_min``, a turn
        outside (0, π], a non-positive correction, scale or iteration count, or a tangent
        that is not a finite non-zero vector.
    """

    ds: float = 1e-3
    ds_min: float = 1e-8
    ds_max: float = 1e-2
    scale: float = 1.0
    max_turn: float = 0.5
    max_correction: float = 0.3
    chord: bool = True
    tangent: tuple | None = None
    corrector_max_iter: int = 8

    def __post_init__(self):
        name = "PseudoArclength"
        for f in ("ds", "ds_min", "ds_max", "scale", "max_correction"):
            object.__setattr__(self, f, _positive(name, f, getattr(self, f)))
        if self.ds_min > self.ds_max:
            raise ModelError(f"{name}: ds_min={self.ds_min:g} exceeds ds_max={self.ds_max:g}; "
                             "lower ds_min or raise ds_max")
        if self.ds < self.ds_min:
            raise ModelError(f"{name}: ds={self.ds:g} is below ds_min={self.ds_min:g}; raise "
                             "ds or lower ds_min")
        if not 0 < float(self.max_turn) <= np.pi:
            raise ModelError(f"{name}: max_turn must be an angle in (0, pi] rad, got "
                             f"{self.max_turn!r}")
        object.__setattr__(self, "max_turn", float(self.max_turn))
        if int(self.corrector_max_iter) != self.corrector_max_iter or self.corrector_max_iter < 1:
            raise ModelError(f"{name}: corrector_max_iter must be a positive integer, got "
                             f"{self.corrector_max_iter!r}")
        object.__setattr__(self, "corrector_max_iter", int(self.corrector_max_iter))
        object.__setattr__(self, "chord", bool(self.chord))
        if self.tangent is not None:
            t = np.asarray(self.tangent, dtype=float).ravel()
            if t.size == 0 or not np.all(np.isfinite(t)) or not np.any(t):
                raise ModelError(f"{name}: tangent must be a finite non-zero vector, got "
                                 f"{self.tangent!r}")
            object.__setattr__(self, "tangent", tuple(t.tolist()))


@dataclass(frozen=True)
class Natural:
    """Natural-parameter continuation: fixed points at given values of the parameter(s),
    each found by damped Newton (:func:`~walkerlab.analysis.orbits.find_periodic_orbit`)
    from the secant through the last two (from the start for the first two steps).

    Parameters
    ----------
    values : sequence
        The parameter values, in the order they are visited (the parameter's units). With
        several parameters (``parameter`` a tuple of names, moved together along a path)
        each value is a sequence of their values; the secant is then scaled by the
        projection of the step on the last one.
    max_iter : int
        Newton iterations per solve.

    Raises
    ------
    ModelError
        If ``values`` is empty or ``max_iter`` is not a positive integer.

    Notes
    -----
    No step control and no bifurcation detection: a step across a fold fails (a
    :class:`~walkerlab.errors.ConvergenceError`), and the Newton solve may land on another
    branch when the values are far apart.
    """

    values: tuple
    max_iter: int = 40

    def __post_init__(self):
        values = tuple(tuple(float(x) for x in v) if np.ndim(v) else float(v)
                       for v in self.values)
        if not values:
            raise ModelError("Natural: values is empty; give at least one parameter value")
        object.__setattr__(self, "values", values)
        if int(self.max_iter) != self.max_iter or self.max_iter < 1:
            raise ModelError(f"Natural: max_iter must be a positive integer, got "
                             f"{self.max_iter!r}")
        object.__setattr__(self, "max_iter", int(self.max_iter))


@dataclass(frozen=True)
class ContinuationSettings:
    """What a continuation watches and when it stops, whatever the algorithm.

    Parameters
    ----------
    bounds : (float, float)
        Stop when the parameter leaves this interval (the parameter's units; increasing).
    max_points : int
        Most branch points (the start included).
    tol : float
        Newton tolerance: ``max|F(z) − z − shift|`` of every solve (map coordinates' units).
    detect : sequence of str
        Which of ``"fold"``, ``"branch_point"``, ``"flip"``, ``"neimark_sacker"`` to detect
        (pseudo-arclength only), in this order.
    grazing : sequence of str
        Event names whose clearance (see :class:`~walkerlab.Trajectory`) is monitored; a
        zero crossing is a grazing bifurcation (pseudo-arclength only).
    locate : bool
        Locate detected bifurcations precisely (extra corrector solves).
    method : {"analytic", "fd"}
        Map Jacobians from the variational equations or by central differences.
    progress : bool, "all" or callable
        Print a line at most every 5 s (``True``), every point (``"all"``), or pass lines
        to a callable.
    stop_at : sequence of str
        Stop the branch at the first bifurcation of one of these kinds (each one of
        ``detect``, or ``"grazing"`` with ``grazing`` given), once it is detected and
        located: for a branch that is only wanted up to, say, its first flip.

    Raises
    ------
    ModelError
        For bounds that are not increasing, a non-positive ``max_points`` or ``tol``, an
        unknown or repeated test in ``detect``, an unknown ``method``, or a ``stop_at`` kind
        that is not detected.

    Notes
    -----
    :class:`Natural` steps use only ``tol``, ``method`` and ``progress``: they visit the
    values they are given, detect nothing and have no bounds.
    """

    bounds: tuple = (-np.inf, np.inf)
    max_points: int = 200
    tol: float = 1e-10
    detect: tuple = TESTS
    grazing: tuple = ()
    locate: bool = True
    method: str = "analytic"
    progress: bool | str | Callable = True
    stop_at: tuple = ()

    def __post_init__(self):
        name = "ContinuationSettings"
        bounds = tuple(self.bounds)
        if len(bounds) != 2 or not float(bounds[0]) < float(bounds[1]):
            raise ModelError(f"{name}: bounds must be an increasing pair (low, high), got "
                             f"{self.bounds!r}")
        object.__setattr__(self, "bounds", bounds)
        if int(self.max_points) != self.max_points or self.max_points < 1:
            raise ModelError(f"{name}: max_points must be a positive integer, got "
                             f"{self.max_points!r}")
        object.__setattr__(self, "max_points", int(self.max_points))
        object.__setattr__(self, "tol", _positive(name, "tol", self.tol))
        detect = (self.detect,) if isinstance(self.detect, str) else tuple(self.detect)
        for kind in detect:
            if kind not in TESTS:
                hint = " (grazing is monitored with grazing=(event names,))" \
                    if kind == "grazing" else ""
                raise ModelError(f"{name}: unknown bifurcation test {kind!r} in detect; choose "
                                 f"from {TESTS}{hint}")
        if len(set(detect)) != len(detect):
            raise ModelError(f"{name}: detect names a test twice: {detect}")
        object.__setattr__(self, "detect", detect)
        grazing = (self.grazing,) if isinstance(self.grazing, str) else tuple(self.grazing)
        object.__setattr__(self, "grazing", grazing)
        if self.method not in ("analytic", "fd"):
            raise ModelError(f"{name}: method must be 'analytic' or 'fd', got {self.method!r}")
        if not (isinstance(self.progress, bool) or self.progress == "all"
                or callable(self.progress)):
            raise ModelError(f"{name}: progress must be True, False, 'all' or a callable, got "
                             f"{self.progress!r}")
        stop_at = (self.stop_at,) if isinstance(self.stop_at, str) else tuple(self.stop_at)
        watched = detect + (("grazing",) if grazing else ())
        for kind in stop_at:
            if kind not in watched:
                raise ModelError(f"{name}: stop_at names {kind!r}, which is not detected; "
                                 f"detect={detect}, grazing={grazing}")
        object.__setattr__(self, "stop_at", stop_at)


@dataclass(frozen=True)
class BranchPoint:
    """One point of a branch.

    Attributes
    ----------
    u : ndarray
        ``(z, λ / scale)``: the point in the continuation's scaled coordinates.
    tangent : ndarray
        Unit tangent of the branch at ``u`` (scaled coordinates).
    orbit : PeriodicOrbit
        The fixed point with its multipliers.
    tests : dict
        Values of the test functions at this point.
    """

    u: np.ndarray
    tangent: np.ndarray
    orbit: PeriodicOrbit
    tests: dict
    jacobian: np.ndarray | None = None
    scale: float = 1.0

    @property
    def z(self) -> np.ndarray:
        return self.u[:-1]

    @property
    def parameter(self) -> float:
        return float(self.u[-1] * self.scale)


@dataclass(frozen=True)
class Bifurcation:
    """A bifurcation located on a branch.

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"branch_point"``, ``"flip"``, ``"neimark_sacker"`` or ``"grazing"``.
    point : BranchPoint
        The located point (test function zero to the tolerance of the location).
    index : int
        The bifurcation lies between branch points ``index`` and ``index + 1``.
    detail : str
        e.g. the event name for grazing, the angle for Neimark–Sacker.
    """

    kind: str
    point: BranchPoint
    index: int
    detail: str = ""

    @property
    def parameter(self) -> float:
        return self.point.parameter

    @property
    def multipliers(self) -> np.ndarray:
        return self.point.orbit.multipliers

    def __repr__(self) -> str:
        d = f", {self.detail}" if self.detail else ""
        return f"Bifurcation({self.kind}, parameter={self.parameter:.10g}{d})"


class _OrbitArrays:
    """Arrays over the orbits of a branch (its ``orbits``, in order)."""

    orbits: list

    @property
    def spectral_radius(self) -> np.ndarray:
        return np.array([o.spectral_radius for o in self.orbits])

    @property
    def stable(self) -> np.ndarray:
        return np.array([o.stable for o in self.orbits])

    @property
    def multipliers(self) -> np.ndarray:
        """Multipliers of every point, shape (points, dim), by decreasing modulus."""
        return np.array([o.multipliers for o in self.orbits])


@dataclass
class Branch(_OrbitArrays):
    """A continued branch of fixed points.

    Attributes
    ----------
    map : Map
    parameter : str
    points : list of BranchPoint
    bifurcations : list of Bifurcation
    stop_reason : str
    wall_time : float
        Seconds spent computing the branch.
    scale : float
        The parameter's scale in the arclength (:class:`PseudoArclength`).
    evaluations : dict
        Map evaluations spent: ``plain`` (the image only) and ``full`` (with the Jacobians,
        each costing a sensitivity integration or finite differences).
    """

    map: Map
    parameter: str
    points: list = field(default_factory=list)
    bifurcations: list = field(default_factory=list)
    stop_reason: str = ""
    wall_time: float = 0.0
    scale: float = 1.0
    evaluations: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.points)

    @property
    def parameter_values(self) -> np.ndarray:
        return np.array([pt.parameter for pt in self.points])

    @property
    def z(self) -> np.ndarray:
        return np.array([pt.z for pt in self.points])

    @property
    def orbits(self) -> list:
        """The fixed point of every branch point."""
        return [pt.orbit for pt in self.points]

    def of_kind(self, kind: str) -> list:
        """The located bifurcations of one kind."""
        return [b for b in self.bifurcations if b.kind == kind]

    def to_record(self) -> "BranchRecord":
        """The branch as plain arrays (plain data, e.g. to store as JSON)."""
        bifs = [dict(kind=b.kind, parameter=b.parameter, index=b.index, detail=b.detail,
                     z=b.point.z.tolist(), time=b.point.orbit.time,
                     multipliers=[[m.real, m.imag] for m in b.point.orbit.multipliers])
                for b in self.bifurcations]
        return BranchRecord(
            parameter=self.parameter, parameter_values=self.parameter_values.tolist(),
            z=self.z.tolist(), times=[pt.orbit.time for pt in self.points],
            multipliers=[[[m.real, m.imag] for m in pt.orbit.multipliers]
                         for pt in self.points],
            stable=self.stable.tolist(), bifurcations=bifs, stop_reason=self.stop_reason,
            wall_time=self.wall_time, period=getattr(self.map, "period", 1),
            evaluations=dict(self.evaluations))

    def summary(self) -> str:
        lam = self.parameter_values
        lines = [f"branch in {self.parameter}: {len(self)} points, {self.parameter} from "
                 f"{lam.min():.6g} to {lam.max():.6g}; stopped: {self.stop_reason}"]
        lines += [f"  {b!r}" for b in self.bifurcations]
        return "\n".join(lines)


class _Problem:
    """G(u) = F(z, λ) − z − shift and its Jacobian, for one map and parameter; counts the
    map evaluations it makes (``plain``: the image only; ``full``: with the Jacobians)."""

    #: a quasi-Newton residual that does not fall below this fraction of the last one stalls
    STALL = 0.8

    def __init__(self, fmap: Map, parameter: str, p, method: str, grazing: Sequence[str],
                 scale: float = 1.0, quasi_newton: bool = True):
        self.map = fmap
        self.scale = float(scale)
        self.parameter = parameter
        self.k = fmap.parameter_index(parameter)
        self.p = fmap.parameter_vector(p)
        self.method = method
        self.grazing = tuple(grazing)
        self.dim = fmap.dim
        self.quasi_newton = bool(quasi_newton)
        self.plain = 0
        self.full = 0

    def evaluate(self, u) -> tuple[MapEvaluation, np.ndarray, np.ndarray]:
        p = self.p.copy()
        p[self.k] = u[-1] * self.scale
        self.full += 1
        ev = self.map.evaluate(u[:-1], p, jacobian=True, params=(self.parameter,),
                               method=self.method)
        G = ev.image - u[:-1] - self.map.shift
        J = np.hstack([ev.jacobian - np.eye(self.dim), ev.param_jacobian * self.scale])
        return ev, G, J

    def residual(self, u) -> np.ndarray:
        """G(u) without derivatives (one plain map evaluation)."""
        p = self.p.copy()
        p[self.k] = u[-1] * self.scale
        self.plain += 1
        ev = self.map.evaluate(u[:-1], p)
        return ev.image - u[:-1] - self.map.shift

    def correct(self, u_pred, t, tol, max_iter, J_start=None, max_move=np.inf):
        """Solve ``[G(u); t·(u − u_pred)] = 0`` from ``u_pred``; returns (u, ev, J,
        iterations).

        Quasi-Newton iterations: the augmented Jacobian starts as ``J_start`` (the Jacobian
        at a nearby point, e.g. the previous branch point) and is refined by Broyden's
        rank-one update after every step, so that each iteration costs one plain map
        evaluation (no sensitivity integration). When the residual stops falling, the
        Jacobian is computed in full at the current iterate, once; a second stall fails.
        Without ``J_start`` the iterations start from a full Jacobian at ``u_pred``. The
        full Jacobian is computed once more at the solution (the tangent and the multipliers
        need it); ``iterations`` counts the plain evaluations.

        Raises
        ------
        ConvergenceError
            If the residual stalls twice, the iterate leaves the ball of radius ``max_move``
            around ``u_pred`` (another branch nearby), or ``3 max_iter`` iterations pass.
        """
        if not self.quasi_newton:
            return self.newton(u_pred, t, tol, max_iter)
        u = u_pred.copy()
        if J_start is None:
            ev, G, J = self.evaluate(u)
            restarts = 1
        else:
            ev, G, J = None, self.residual(u), J_start
            restarts = 0
        A = np.vstack([J, t])
        prev = np.inf
        for it in range(3 * max_iter + 1):
            gnorm = float(np.max(np.abs(G)))
            arc = float(t @ (u - u_pred))
            if gnorm < tol and abs(arc) < tol:
                if ev is None:
                    ev, G, J = self.evaluate(u)
                if np.max(np.abs(G)) < 10 * tol:
                    return u, ev, J, it
                raise ConvergenceError(f"corrector: the full evaluation at the solution has "
                                       f"|G| = {np.max(np.abs(G)):.2e}")
            if not gnorm < self.STALL * prev:
                if restarts >= 1:
                    break
                ev, G, J = self.evaluate(u)           # refresh the Jacobian where we stand
                A = np.vstack([J, t])
                restarts, prev = 1, np.inf
                continue
            prev = gnorm
            du = np.linalg.solve(A, -np.append(G, arc))
            u = u + du
            if not np.all(np.isfinite(u)) or np.linalg.norm(u - u_pred) > max_move:
                break
            G_new = self.residual(u)
            ev = None
            A[:-1] = broyden_update(A[:-1], du, G_new - G)
            G = G_new
        raise ConvergenceError(f"corrector did not converge (|G| = {np.max(np.abs(G)):.2e} "
                               f"after {it} iterations)")

    def newton(self, u_pred, t, tol, max_iter):
        """Full Newton on ``[G(u); t·(u − u_pred)] = 0``: a full Jacobian every iteration."""
        u = u_pred.copy()
        for it in range(1, max_iter + 1):
            ev, G, J = self.evaluate(u)
            gnorm = float(np.max(np.abs(G)))
            arc = float(t @ (u - u_pred))
            if gnorm < tol and abs(arc) < tol:
                return u, ev, J, it - 1
            u = u + np.linalg.solve(np.vstack([J, t]), -np.append(G, arc))
            if not np.all(np.isfinite(u)):
                break
        ev, G, J = self.evaluate(u)
        if np.max(np.abs(G)) < tol:
            return u, ev, J, max_iter
        raise ConvergenceError(f"corrector did not converge (|G| = {np.max(np.abs(G)):.2e})")

    def point(self, u, ev, J, t_prev) -> BranchPoint:
        t = _tangent(J, t_prev)
        orbit = orbit_from_evaluation(self.map, ev, float(np.max(np.abs(
            ev.image - u[:-1] - self.map.shift))), 0, [])
        mu = orbit.multipliers
        tests = {"fold": float(t[-1]),
                 "branch_point": float(np.linalg.det(np.vstack([J, t]))),
                 "flip": float(np.real(np.prod(mu + 1.0))),
                 "neimark_sacker": _ns_test(mu)}
        for name in self.grazing:
            clearance = ev.extra.get("clearance", {})
            if name not in clearance:
                raise ModelError(f"grazing monitor {name!r}: the map reports no clearance of "
                                 f"that event (clearances: {sorted(clearance)})")
            tests["grazing:" + name] = float(clearance[name][0])
        return BranchPoint(u.copy(), t, orbit, tests, J, self.scale)


def _tangent(J, t_prev=None):
    _, _, vt = np.linalg.svd(J)
    t = vt[-1]
    t = t / np.linalg.norm(t)
    if t_prev is not None and t @ t_prev < 0:
        t = -t
    return t


def neimark_sacker_angle(multipliers, tol: float = 0.05) -> float:
    """Angle (rad, in [0, π]) of the complex pair of multipliers on the unit circle, or NaN.

    A zero of the Neimark–Sacker test function with no complex pair within ``tol`` of the
    unit circle is a neutral saddle (a real pair with product 1), not a bifurcation. A pair
    at an angle near 0 or π is a strong resonance (1:1, 1:2) next to a fold or a flip, where
    no invariant circle need be born; callers that need a torus should exclude those angles.
    """
    mu = np.asarray(multipliers, dtype=complex)
    pair = [m for m in mu if abs(m.imag) > 1e-6 and abs(abs(m) - 1.0) < tol]
    return float(abs(np.angle(pair[0]))) if pair else float("nan")


def is_genuine_neimark_sacker(multipliers, margin: float = 0.3, tol: float = 0.05) -> bool:
    """Whether the multipliers at a Neimark–Sacker test zero have their complex pair on the
    unit circle (within ``tol``) at an angle more than ``margin`` rad from 0 and from π.

    Near the strong 1:1 and 1:2 resonances (angles 0 and π, where a fold or a flip is close)
    no invariant circle need be born, so a bifurcation meant to create a quasiperiodic
    motion should pass this test. The margin is a choice, not a theorem: the normal-form
    coefficients that decide whether a torus is born are not computed here. (The 1:3 and
    1:4 resonances, at 2π/3 and π/2, are not excluded; report their distance if it matters.)

    Parameters
    ----------
    multipliers : array-like of complex
        Multipliers at the test zero (a branch point's, or a located bifurcation's).
    margin : float
        Smallest distance (rad) of the pair's angle from 0 and from π.
    tol : float
        As in :func:`neimark_sacker_angle`.
    """
    angle = neimark_sacker_angle(multipliers, tol)
    return bool(margin < angle < np.pi - margin)


def _complex_pair(multipliers) -> bool:
    """Whether some multipliers form a complex pair (imaginary part above 1e-6)."""
    return bool(np.any(np.abs(np.imag(multipliers)) > 1e-6))


def _ns_test(mu):
    prod = 1.0 + 0j
    for i in range(mu.size):
        for j in range(i + 1, mu.size):
            prod *= mu[i] * mu[j] - 1.0
    return float(np.real(prod))


@dataclass
class NaturalBranch(_OrbitArrays):
    """Fixed points at given parameter values (the result of :class:`Natural` steps).

    Indexing and iteration give the orbits (``branch[-1]`` is the last one).

    Attributes
    ----------
    map : Map
    parameters : tuple of str
        The parameters stepped (one, or several moved together).
    values : ndarray, shape (steps, len(parameters))
        Their values at each step.
    orbits : list of PeriodicOrbit
        The fixed point at each step, with its multipliers.
    wall_time : float
        Seconds spent.
    """

    map: Map
    parameters: tuple
    values: np.ndarray
    orbits: list = field(default_factory=list)
    wall_time: float = 0.0

    def __len__(self) -> int:
        return len(self.orbits)

    def __getitem__(self, k):
        return self.orbits[k]

    def __iter__(self):
        return iter(self.orbits)

    @property
    def parameter_values(self) -> np.ndarray:
        """The values of a single stepped parameter, shape (steps,)."""
        if len(self.parameters) != 1:
            raise ModelError(f"natural steps in {self.parameters}: several parameters; read "
                             "values (one column per parameter)")
        return self.values[:, 0]

    @property
    def z(self) -> np.ndarray:
        return np.array([o.z for o in self.orbits])


def continuation(fmap: Map, start, parameter, algorithm: PseudoArclength | Natural = PseudoArclength(),
                 settings: ContinuationSettings = ContinuationSettings(), *, p=None,
                 direction: int = 1) -> Branch | NaturalBranch:
    """Continue a branch of fixed points of ``fmap`` in one parameter.

    Parameters
    ----------
    fmap : Map
        A PoincareMap (periodic orbits) or any map.
    start : PeriodicOrbit or array-like
        A converged orbit, or an initial guess of ``z`` (solved first at the start value;
        :class:`Natural` steps start their first solve from it instead).
    parameter : str
        Name of the continuation parameter (:class:`Natural`: or a tuple of names, moved
        together).
    algorithm : PseudoArclength or Natural
        How to step (:class:`PseudoArclength`: step sizes, scaling, corrector).
    settings : ContinuationSettings
        Bounds, number of points, tolerance, what to detect, progress.
    p : mapping or array-like, optional
        Parameters (when ``start`` is a guess); the start value of ``parameter`` is taken
        from here (or from ``start.p``). Given with a ``PeriodicOrbit`` start, a mapping
        changes those entries of the orbit's parameters (the start is corrected there); a
        full array replaces them. For :class:`Natural` steps: the parameters held fixed.
    direction : {+1, -1}
        Initial direction of the parameter (pseudo-arclength; :class:`Natural` steps go
        in the order of their values and must keep the default).

    Returns
    -------
    Branch
        For :class:`PseudoArclength`.
    NaturalBranch
        For :class:`Natural`: one orbit per value.

    Raises
    ------
    ContinuationError
        If the first point cannot be computed (the partial branch is attached).
    ConvergenceError
        If a :class:`Natural` step's Newton solve fails.
    ModelError
        For an unknown algorithm, a direction other than ±1, or a start value of
        ``parameter`` outside the settings' bounds.
    """
    if direction not in (1, -1):
        raise ModelError(f"direction must be +1 or -1, got {direction!r}")
    if isinstance(algorithm, Natural):
        if direction != 1:
            raise ModelError("Natural steps go in the order of their values: reverse the "
                             "values instead of passing direction=-1")
        return _natural(fmap, start, parameter, algorithm, settings, p)
    if not isinstance(algorithm, PseudoArclength):
        raise ModelError(f"unknown continuation algorithm {algorithm!r}: pass PseudoArclength(...) "
                         "or Natural(...)")
    if not isinstance(settings, ContinuationSettings):
        raise ModelError(f"settings must be a ContinuationSettings, got {type(settings).__name__}")
    alg, st = algorithm, settings
    t_start = time.perf_counter()
    report = Progress("continuation", st.progress)
    tol, max_iter, bounds, max_points = st.tol, alg.corrector_max_iter, st.bounds, st.max_points
    if isinstance(start, PeriodicOrbit):
        if p is None or isinstance(p, Mapping):        # the orbit's own, some changed
            p0 = fmap.parameter_vector(start.p, **(p or {}))
        else:
            p0 = fmap.parameter_vector(p)
        z0 = start.z
    else:
        p0 = fmap.parameter_vector(p)
        z0 = find_periodic_orbit(fmap, start, p0, tol=tol).z
    prob = _Problem(fmap, parameter, p0, st.method, st.grazing, alg.scale, alg.chord)
    if not bounds[0] <= p0[prob.k] <= bounds[1]:
        raise ModelError(f"the start value {parameter}={p0[prob.k]:.10g} lies outside the "
                         f"bounds {bounds}: widen ContinuationSettings.bounds to include it")
    branch = Branch(fmap, parameter, scale=prob.scale)
    grow, shrink = (GROW_QUASI_NEWTON, SHRINK_QUASI_NEWTON) if alg.chord else (2, 5)
    u = np.append(z0, p0[prob.k] / prob.scale)
    try:
        ev, G, J = prob.evaluate(u)
        if np.max(np.abs(G)) > 10 * tol:
            u, ev, J, _ = prob.correct(u, np.eye(u.size)[-1], tol, max_iter, J)
    except (ConvergenceError, IntegrationError) as exc:
        raise ContinuationError(f"the start point is not a fixed point: {exc}", branch) from exc
    tangent = alg.tangent
    t0 = np.asarray(tangent, dtype=float) if tangent is not None else _tangent(J)
    if t0.size != u.size:
        raise ModelError(f"PseudoArclength.tangent has {t0.size} entries; the branch's "
                         f"unknowns (z, {parameter}) have {u.size}")
    t0 = t0 / np.linalg.norm(t0)
    if tangent is None and t0[-1] * direction < 0:
        t0 = -t0
    branch.points.append(prob.point(u, ev, J, t0))
    step = alg.ds
    while len(branch.points) < max_points:
        cur = branch.points[-1]
        try:
            u_pred = cur.u + step * cur.tangent
            u_new, ev, J, iters = prob.correct(u_pred, cur.tangent, tol, max_iter,
                                               cur.jacobian, alg.max_correction * step)
            new = prob.point(u_new, ev, J, cur.tangent)
            if new.tangent @ cur.tangent < np.cos(alg.max_turn):
                raise ConvergenceError("tangent turned too far")
        except (ConvergenceError, IntegrationError, np.linalg.LinAlgError) as exc:
            step *= 0.5
            if step < alg.ds_min:
                branch.stop_reason = f"step size below ds_min at {parameter}={cur.parameter:.10g} ({exc})"
                break
            continue
        branch.points.append(new)
        k = len(branch.points) - 2
        found = len(branch.bifurcations)
        _detect(prob, branch, k, step, st.detect, st.locate, tol, max_iter)
        report(f"point {len(branch.points)}: {parameter} = {new.parameter:.8g}, ds = {step:.2e},"
               f" |mu|max = {new.orbit.spectral_radius:.5g}")
        stops = [b for b in branch.bifurcations[found:] if b.kind in st.stop_at]
        if stops:
            branch.stop_reason = (f"stopped at the first {stops[0].kind} (stop_at), "
                                  f"{parameter}={stops[0].parameter:.10g}")
            break
        if iters <= grow:
            step = min(step * 1.5, alg.ds_max)
        elif iters >= shrink:
            step = max(step * 0.5, alg.ds_min)
        if not bounds[0] <= new.parameter <= bounds[1]:
            branch.stop_reason = f"{parameter} left the bounds {bounds}"
            break
    else:
        branch.stop_reason = f"max_points={max_points} reached"
    branch.wall_time = time.perf_counter() - t_start
    branch.evaluations = dict(plain=prob.plain, full=prob.full)
    return branch


def _natural(fmap: Map, start, parameter, algorithm: Natural, settings: ContinuationSettings,
             p) -> NaturalBranch:
    """:class:`Natural` steps (see :func:`continuation`)."""
    t_start = time.perf_counter()
    report = Progress("natural continuation", settings.progress)
    names = (parameter,) if isinstance(parameter, str) else tuple(parameter)
    if isinstance(start, PeriodicOrbit):
        fixed = dict(zip(fmap.parameter_names, fmap.parameter_vector(start.p, **(
            p if isinstance(p, Mapping) else {})).tolist()))
        z = start.z
    else:
        fixed = dict(p) if isinstance(p, Mapping) else (
            {} if p is None else dict(zip(fmap.parameter_names,
                                          fmap.parameter_vector(p).tolist())))
        z = start
    orbits, zs, vs = [], [np.asarray(z, dtype=float)], []
    for v in algorithm.values:
        v = np.asarray(v, dtype=float).reshape(-1)
        if v.size != len(names):
            raise ModelError(f"natural steps in {names}: got {v.size} values for a step")
        if len(zs) > 2:
            step, last = v - vs[-1], vs[-1] - vs[-2]
            guess = (zs[-1] + (zs[-1] - zs[-2]) * step[0] / last[0] if len(names) == 1
                     else zs[-1] + (zs[-1] - zs[-2]) * (step @ last / (last @ last)))
        else:
            guess = zs[-1]
        orbit = find_periodic_orbit(fmap, guess, p=dict(fixed, **dict(zip(names, v.tolist()))),
                                    tol=settings.tol, max_iter=algorithm.max_iter,
                                    method=settings.method)
        orbits.append(orbit)
        zs.append(orbit.z)
        vs.append(v)
        report(f"step {len(orbits)}: {', '.join(names)} = {v.tolist()}, "
               f"|mu|max = {orbit.spectral_radius:.5g}")
    return NaturalBranch(fmap, names, np.array(vs), orbits,
                         wall_time=time.perf_counter() - t_start)


def _detect(prob, branch, k, step, detect, locate, tol, max_iter):
    a, b = branch.points[k], branch.points[k + 1]
    names = list(detect) + ["grazing:" + g for g in prob.grazing]
    for name in names:
        fa, fb = a.tests[name], b.tests[name]
        if not (np.sign(fa) != np.sign(fb) and fa != 0.0):
            continue
        if name == "neimark_sacker" and not (_complex_pair(a.orbit.multipliers)
                                             or _complex_pair(b.orbit.multipliers)):
            continue                  # a real pair through product 1: a neutral saddle
        located = _locate(prob, a, step, name, fa, fb, tol, max_iter) if locate else None
        kind, detail = name, ""
        if located is None:
            located, detail = b, "not located: reported at the next branch point"
        if name.startswith("grazing:"):
            kind, detail = "grazing", name.split(":", 1)[1] + (f"; {detail}" if detail else "")
        elif name == "neimark_sacker":
            angle = neimark_sacker_angle(located.orbit.multipliers)
            if np.isnan(angle):
                continue              # a neutral saddle (real pair with product 1)
            detail = f"angle {angle:.6f} rad" + (f"; {detail}" if detail else "")
        elif name == "branch_point" and "fold" in detect and \
                np.sign(a.tests["fold"]) != np.sign(b.tests["fold"]):
            continue                  # the fold is reported once, as a fold
        branch.bifurcations.append(Bifurcation(kind, located, k, detail))


def _locate(prob, a, step, name, fa, fb, tol, max_iter, iterations: int = 20,
            rel_tol: float = 1e-7):
    """Illinois iteration on the arclength σ ∈ (0, step) for a zero of test ``name``, to
    ``rel_tol`` of the step.

    Each trial point lies on the bracket start's tangent; its quasi-Newton corrector is
    seeded with the Jacobian of the last point solved (the bracket start ``a`` for the first
    trial, then the previous trial: the iteration closes in on the zero, so that is usually
    the nearest). Where that fails, full Newton is tried once at the same point (a
    flip or fold inside the bracket can bend the map enough that Broyden stalls). If both
    fail, the best point so far (None at the first trial) is returned.
    """
    failures = (ConvergenceError, IntegrationError, np.linalg.LinAlgError)
    lo, hi, flo, fhi = 0.0, step, fa, fb
    best = None
    side = 0
    for _ in range(iterations):
        sigma = (lo * fhi - hi * flo) / (fhi - flo)
        if not lo < sigma < hi:
            sigma = 0.5 * (lo + hi)
        u_trial = a.u + sigma * a.tangent
        seed = a.jacobian if best is None else best.jacobian      # the last solved point's
        try:
            u, ev, J, _ = prob.correct(u_trial, a.tangent, tol, max_iter, seed)
        except failures:
            if not prob.quasi_newton:
                break
            try:
                u, ev, J, _ = prob.newton(u_trial, a.tangent, tol, max_iter)
            except failures:
                break
        best = prob.point(u, ev, J, a.tangent)
        f = best.tests[name]
        if f == 0.0 or hi - lo < rel_tol * step:
            break
        if np.sign(f) == np.sign(flo):
            lo, flo = sigma, f
            if side == 1:
                fhi *= 0.5
            side = 1
        else:
            hi, fhi = sigma, f
            if side == -1:
                flo *= 0.5
            side = -1
    return best


def iterated_map(fmap: Map, n: int) -> Map:
    """The map applied ``n`` times (a PoincareMap with ``period`` multiplied by n).

    Caveat: for a map that cannot be composed into one section map (``composable`` false,
    e.g. a walker's half map with its mirror symmetry) the evaluation's ``extra`` is that of
    the last application, so its ``"time"`` is the duration of the last iterate only, not
    of all ``n``; multiply by ``n`` for a periodic orbit."""
    if not is_count(n):
        raise ModelError(f"iterated_map: n (the number of applications) must be an integer "
                         f">= 1, got {n!r}")
    if getattr(fmap, "composable", False):
        return fmap.with_period(fmap.period * n)
    return _IteratedMap(fmap, n)


class _IteratedMap(Map):
    def __init__(self, base: Map, n: int):
        self.base = base
        self.n = n
        self.dim = base.dim
        self.parameter_names = base.parameter_names
        self.shift = base.shift * n

    def default_parameters(self):
        return self.base.default_parameters()

    def _evaluate(self, z, p, jacobian, params):
        need = jacobian or bool(params)
        A = np.eye(self.dim)
        B = np.zeros((self.dim, len(params)))
        v = z
        for _ in range(self.n):
            ev = self.base._evaluate(v, p, need, params)
            if params:
                B = ev.jacobian @ B + ev.param_jacobian
            if need:
                A = ev.jacobian @ A
            v = ev.image
        return MapEvaluation(z, v, A if jacobian else None, B if params else None, p, ev.extra)


def switch_branch(branch: Branch, bifurcation: Bifurcation,
                  algorithm: PseudoArclength = PseudoArclength(),
                  settings: ContinuationSettings = ContinuationSettings(), *,
                  direction: int = 1, max_iter: int = 12) -> Branch:
    """Start the branch that bifurcates at a flip (the period-doubled orbit) or a branch point.

    Parameters
    ----------
    branch : Branch
        The branch on which ``bifurcation`` was located.
    bifurcation : Bifurcation
        Of kind ``"flip"`` or ``"branch_point"``.
    algorithm : PseudoArclength
        As for :func:`continuation`; ``ds`` is also the distance of the first point off the
        bifurcation point. Its ``scale`` and ``tangent`` are replaced: the new branch keeps
        the old one's scaling, and starts along the bifurcating direction.
    settings : ContinuationSettings
        As for :func:`continuation`.
    direction : {+1, -1}
        Which way along the new branch to go first.
    max_iter : int
        Newton iterations of the first solve on the new branch (full Newton, from a
        predictor off the old one: it may need more than the corrector's
        ``corrector_max_iter``).

    Returns
    -------
    Branch
        For a flip: a branch of the twice-iterated map (period-2n orbits).
    """
    if bifurcation.kind not in ("flip", "branch_point"):
        raise ModelError(f"branch switching needs a flip or a branch point, not "
                         f"{bifurcation.kind!r}")
    if not isinstance(algorithm, PseudoArclength):
        raise ModelError(f"branch switching continues by pseudo-arclength; got {algorithm!r}")
    if direction not in (1, -1):
        raise ModelError(f"direction must be +1 or -1, got {direction!r}")
    pt = bifurcation.point
    ds = algorithm.ds
    if bifurcation.kind == "flip":
        fmap = iterated_map(branch.map, 2)
        mu = pt.orbit.multipliers
        v = np.real(pt.orbit.eigenvectors[:, int(np.argmin(np.abs(mu + 1.0)))])
        t_new = np.append(v / np.linalg.norm(v), 0.0)
    else:
        fmap = branch.map
        prob = _Problem(fmap, branch.parameter, pt.orbit.p, settings.method, (), branch.scale)
        _, _, J = prob.evaluate(pt.u)
        _, _, vt = np.linalg.svd(J)
        null = vt[-2:].T                          # two smallest singular directions
        t_old = pt.tangent
        c = null.T @ t_old
        w = null @ np.array([-c[1], c[0]])        # in the null plane, orthogonal to t_old
        t_new = w / np.linalg.norm(w)
    t_new = direction * t_new
    # full Newton for this one solve: its predictor leaves the old branch along the new one,
    # farther from the solution than a step along a branch, where Broyden updates stall
    prob = _Problem(fmap, branch.parameter, pt.orbit.p, settings.method, settings.grazing,
                    branch.scale, quasi_newton=False)
    u, ev, J, _ = prob.correct(pt.u + ds * t_new, t_new, settings.tol, max_iter)
    if np.linalg.norm(u[:-1] - pt.z) < 0.1 * ds:
        raise ContinuationError("branch switching fell back onto the original branch; try a "
                                "larger ds or the other direction", branch)
    start = orbit_from_evaluation(fmap, ev, 0.0, 0, [])
    t_start = _tangent(J, t_new)
    return continuation(fmap, start, branch.parameter,
                        dataclasses.replace(algorithm, tangent=t_start, scale=branch.scale),
                        settings)


@dataclass
class BranchRecord:
    """A branch as plain data: what plots and stored results need, without the map.

    Build one with :meth:`Branch.to_record`, or from stored JSON with ``BranchRecord(**d)``.
    Its array properties mirror :class:`Branch`'s.
    """

    parameter: str
    parameter_values: list
    z: list
    times: list
    multipliers: list
    stable: list
    bifurcations: list
    stop_reason: str = ""
    wall_time: float = 0.0
    period: int = 1
    evaluations: dict = field(default_factory=dict)

    def __post_init__(self):
        self.parameter_values = np.asarray(self.parameter_values, dtype=float)
        self.z = np.asarray(self.z, dtype=float)
        self.stable = np.asarray(self.stable, dtype=bool)
        mult = self.multipliers
        self.multipliers = (np.array([[complex(a, b) for a, b in row] for row in mult])
                            if len(mult) and not isinstance(mult, np.ndarray) else
                            np.asarray(mult))
        self.times = np.array([np.nan if t is None else t for t in self.times], dtype=float)

    def __len__(self) -> int:
        return self.parameter_values.size

    @property
    def spectral_radius(self) -> np.ndarray:
        return np.max(np.abs(self.multipliers), axis=1)

    def of_kind(self, kind: str) -> list:
        """The stored bifurcations (dicts) of one kind."""
        return [b for b in self.bifurcations if b["kind"] == kind]

    def as_dict(self) -> dict:
        """JSON-ready dict (complex multipliers as [re, im])."""
        return dict(parameter=self.parameter, parameter_values=self.parameter_values.tolist(),
                    z=self.z.tolist(), times=[None if np.isnan(t) else float(t)
                                              for t in self.times],
                    multipliers=[[[m.real, m.imag] for m in row] for row in self.multipliers],
                    stable=self.stable.tolist(), bifurcations=self.bifurcations,
                    stop_reason=self.stop_reason, wall_time=self.wall_time, period=self.period,
                    evaluations=self.evaluations)


@dataclass(frozen=True)
class StepAcross:
    """A map evaluated at four parameter values ``step`` apart around ``value``
    (:func:`step_across`): the steps of its image below, across and above ``value``.

    Attributes
    ----------
    parameter : str
    value, step : float
        The parameter value tested and the spacing (the parameter's units).
    below, across, above : ndarray
        The image's steps from ``value − 1.5 step`` to ``value − 0.5 step``, across
        ``value``, and from ``value + 0.5 step`` to ``value + 1.5 step`` (map coordinates).
    coordinate : int
        The coordinate whose step across departs most from the mean of the steps on either
        side: a jump of the map shows there, the step across much larger than those beside.
    rate_below, rate_above : float
        Largest change of the other coordinates per unit of the parameter on each side: a
        corner (a jump of the derivative) shows as the two differing (NaN for a map of one
        coordinate).
    """

    parameter: str
    value: float
    step: float
    below: np.ndarray
    across: np.ndarray
    above: np.ndarray
    coordinate: int
    rate_below: float
    rate_above: float

    @property
    def jump_ratio(self) -> float:
        """``|across|`` over the larger of ``|below|`` and ``|above|`` in :attr:`coordinate`:
        about 1 where the map is smooth, large at a jump."""
        a = self.coordinate
        return float(abs(self.across[a]) / max(abs(self.below[a]), abs(self.above[a])))


def step_across(fmap: Map, z, parameter: str, value: float, step: float = 1e-7, *,
                p=None) -> StepAcross:
    """Does ``fmap`` jump, or turn a corner, at ``parameter = value``? Evaluates the map at
    ``z`` at four values ``step`` apart, two below and two above ``value`` (four plain map
    evaluations), e.g. where a continuation stalled.

    Parameters
    ----------
    fmap : Map
    z : array-like
        The point (map coordinates), e.g. the branch's last fixed point.
    parameter : str
    value, step : float
        Where to test and the spacing (the parameter's units). The step must be small
        against the map's smooth variation and large against its rounding.
    p : mapping, optional
        Other parameters (default: the map's own).

    Returns
    -------
    StepAcross
    """
    z = np.asarray(z, dtype=float)
    base = dict(p or {})
    img = {k: fmap.evaluate(z, p=dict(base, **{parameter: value + k * step})).image
           for k in (-1.5, -0.5, 0.5, 1.5)}
    below, across, above = img[-0.5] - img[-1.5], img[0.5] - img[-0.5], img[1.5] - img[0.5]
    a = int(np.argmax(np.abs(across - 0.5 * (below + above))))
    others = np.arange(across.size) != a
    if not others.any():                    # a one-dimensional map: no other coordinates
        return StepAcross(parameter, value, step, below, across, above, a, np.nan, np.nan)
    return StepAcross(parameter, value, step, below, across, above, a,
                      rate_below=float(np.max(np.abs(below[others])) / step),
                      rate_above=float(np.max(np.abs(above[others])) / step))
