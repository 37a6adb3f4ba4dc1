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
  lies on the unit circle (otherwise it is a neutral saddle);
- *grazing* (any multipliers): the clearance of a named event along the orbit.

At a flip or branch point, :func:`switch_branch` starts the period-doubled branch or the
other branch of the pitchfork.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from ..errors import ContinuationError, ConvergenceError, IntegrationError, ModelError
from ..progress import Progress
from .maps import Map, MapEvaluation
from .orbits import PeriodicOrbit, find_periodic_orbit, orbit_from_evaluation

__all__ = ["BranchPoint", "Bifurcation", "Branch", "BranchRecord", "continuation",
           "switch_branch", "iterated_map", "neimark_sacker_angle", "is_genuine_neimark_sacker"]

TESTS = ("fold", "branch_point", "flip", "neimark_sacker")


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


@dataclass
class Branch:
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
    """

    map: Map
    parameter: str
    points: list = field(default_factory=list)
    bifurcations: list = field(default_factory=list)
    stop_reason: str = ""
    wall_time: float = 0.0
    scale: float = 1.0

    def __len__(self) -> int:
        return len(self.points)

    @property
    def parameter_values(self) -> np.ndarray:
        return np.array([pt.parameter for pt in self.points])

    @property
    def z(self) -> np.ndarray:
        return np.array([pt.z for pt in self.points])

    @property
    def spectral_radius(self) -> np.ndarray:
        return np.array([pt.orbit.spectral_radius for pt in self.points])

    @property
    def stable(self) -> np.ndarray:
        return np.array([pt.orbit.stable for pt in self.points])

    @property
    def multipliers(self) -> np.ndarray:
        """Multipliers of every point, shape (points, dim), by decreasing modulus."""
        return np.array([pt.orbit.multipliers for pt in self.points])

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
            wall_time=self.wall_time, period=getattr(self.map, "period", 1))

    def summary(self) -> str:
        lam = self.parameter_values
        lines = [f"branch in {self.parameter}: {len(self)} points, {self.parameter} from "
                 f"{lam.min():.6g} to {lam.max():.6g}; stopped: {self.stop_reason}"]
        lines += [f"  {b!r}" for b in self.bifurcations]
        return "\n".join(lines)


class _Problem:
    """G(u) = F(z, λ) − z − shift and its Jacobian, for one map and parameter."""

    def __init__(self, fmap: Map, parameter: str, p, method: str, grazing: Sequence[str],
                 scale: float = 1.0):
        self.map = fmap
        self.scale = float(scale)
        self.parameter = parameter
        self.k = fmap.parameter_index(parameter)
        self.p = fmap.parameter_vector(p)
        self.method = method
        self.grazing = tuple(grazing)
        self.dim = fmap.dim

    def evaluate(self, u) -> tuple[MapEvaluation, np.ndarray, np.ndarray]:
        p = self.p.copy()
        p[self.k] = u[-1] * self.scale
        ev = self.map.evaluate(u[:-1], p, jacobian=True, params=(self.parameter,),
                               method=self.method)
        G = ev.image - u[:-1] - self.map.shift
        J = np.hstack([ev.jacobian - np.eye(self.dim), ev.param_jacobian * self.scale])
        return ev, G, J

    def residual(self, u) -> np.ndarray:
        """G(u) without derivatives (one plain map evaluation)."""
        p = self.p.copy()
        p[self.k] = u[-1] * self.scale
        ev = self.map.evaluate(u[:-1], p)
        return ev.image - u[:-1] - self.map.shift

    def correct(self, u_pred, t, tol, max_iter, J_chord=None):
        """Solve [G(u); t·(u − u_pred)] = 0 from ``u_pred``; returns (u, ev, J, iterations).

        With ``J_chord`` (the Jacobian at a nearby point, e.g. the previous branch point) the
        iterations first reuse it (the chord method: each costs one plain map evaluation,
        not a sensitivity integration), and the full Jacobian is computed once at the
        solution; if the chord iteration stalls, full Newton takes over.
        """
        u = u_pred.copy()
        if J_chord is not None:
            A = np.vstack([J_chord, t])
            prev = np.inf
            for _ in range(3 * max_iter):
                G = self.residual(u)
                gnorm = float(np.max(np.abs(G)))
                arc = float(t @ (u - u_pred))
                if gnorm < tol and abs(arc) < tol:
                    ev, G, J = self.evaluate(u)
                    if np.max(np.abs(G)) < 10 * tol:
                        return u, ev, J, 1
                    break
                if not gnorm < 0.7 * prev:
                    break                                 # too slow: switch to Newton
                prev = gnorm
                u = u + np.linalg.solve(A, -np.append(G, arc))
                if not np.all(np.isfinite(u)):
                    u = u_pred.copy()
                    break
        for it in range(1, max_iter + 1):
            ev, G, J = self.evaluate(u)
            gnorm = float(np.max(np.abs(G)))
            arc = float(t @ (u - u_pred))
            if gnorm < tol and abs(arc) < tol:
                return u, ev, J, it - 1
            du = np.linalg.solve(np.vstack([J, t]), -np.append(G, arc))
            u = u + du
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


def _ns_test(mu):
    prod = 1.0 + 0j
    for i in range(mu.size):
        for j in range(i + 1, mu.size):
            prod *= mu[i] * mu[j] - 1.0
    return float(np.real(prod))


def continuation(fmap: Map, start, parameter: str, *, p=None, direction: int = 1,
                 ds: float = 1e-3, ds_min: float = 1e-8, ds_max: float = 1e-2,
                 max_points: int = 200, bounds: tuple[float, float] = (-np.inf, np.inf),
                 tol: float = 1e-10, corrector_max_iter: int = 8,
                 detect: Sequence[str] = TESTS, grazing: Sequence[str] = (),
                 locate: bool = True, method: str = "analytic", max_turn: float = 0.5,
                 max_correction: float = 0.3, chord: bool = True, scale: float = 1.0,
                 tangent=None, progress: bool | str | Callable = True) -> Branch:
    """Continue a branch of fixed points of ``fmap`` in one parameter.

    Parameters
    ----------
    fmap : Map
        A PoincareMap (periodic orbits) or any map.
    start : PeriodicOrbit or array-like
        A converged orbit, or an initial guess of ``z`` (solved first at the start value).
    parameter : str
        Name of the continuation parameter.
    p : mapping or array-like, optional
        Parameters (when ``start`` is a guess); the start value of ``parameter`` is taken
        from here (or from ``start.p``). Given with a ``PeriodicOrbit`` start, a mapping
        changes those entries of the orbit's parameters (the start is corrected there); a
        full array replaces them.
    direction : {+1, -1}
        Initial direction of the parameter.
    ds, ds_min, ds_max : float
        Initial, smallest and largest arclength step in ``(z, λ)``.
    max_points : int
    bounds : (float, float)
        Stop when the parameter leaves this interval.
    tol : float
        Newton tolerance of the corrector.
    corrector_max_iter : int
    detect : sequence of str
        Which of ``"fold"``, ``"branch_point"``, ``"flip"``, ``"neimark_sacker"`` to detect.
    grazing : sequence of str
        Event names whose clearance (see :class:`~walkerlab.Trajectory`) is monitored; a
        zero crossing is a grazing bifurcation.
    locate : bool
        Locate detected bifurcations precisely (extra corrector solves).
    method : {"analytic", "fd"}
        Map Jacobians from the variational equations or by central differences.
    max_turn : float
        Largest angle (rad) between successive tangents before the step is halved.
    max_correction : float
        Largest corrector displacement, as a fraction of the step, before the step is halved
        (a larger one usually means the corrector landed on a nearby branch).
    tangent : array-like, optional
        Initial tangent (branch switching); default the null vector of the Jacobian.
    chord : bool
        Correct with the previous point's Jacobian first (plain map evaluations), computing
        sensitivities once per point (default); ``False``: full Newton at every iteration.
    scale : float
        Typical size of a parameter change: the arclength is measured in ``(z, λ/scale)``,
        so a small ``scale`` makes parameter changes count more (steps ``ds`` then advance
        the parameter by about ``ds·scale`` where the branch is flat in ``z``).
    progress : bool, "all" or callable
        Print a line at most every 5 s (``True``), every point (``"all"``), or pass lines
        to a callable.

    Returns
    -------
    Branch

    Raises
    ------
    ContinuationError
        If the first point cannot be computed (the partial branch is attached).
    """
    t_start = time.perf_counter()
    report = Progress("continuation", progress)
    for kind in detect:
        if kind not in TESTS:
            raise ModelError(f"unknown bifurcation test {kind!r}; choose from {TESTS}")
    if isinstance(start, PeriodicOrbit):
        if p is None or isinstance(p, Mapping):        # the orbit's own, some changed
            p0 = fmap.parameter_vector(start.p, **(p or {}))
        else:
            p0 = fmap.parameter_vector(p)
        z0 = start.z
    else:
        p0 = fmap.parameter_vector(p)
        z0 = find_periodic_orbit(fmap, start, p0, tol=tol).z
    prob = _Problem(fmap, parameter, p0, method, grazing, scale)
    branch = Branch(fmap, parameter, scale=prob.scale)
    u = np.append(z0, p0[prob.k] / prob.scale)
    try:
        ev, G, J = prob.evaluate(u)
        if np.max(np.abs(G)) > 10 * tol:
            u, ev, J, _ = prob.correct(u, np.eye(u.size)[-1], tol, corrector_max_iter)
    except (ConvergenceError, IntegrationError) as exc:
        raise ContinuationError(f"the start point is not a fixed point: {exc}", branch) from exc
    t0 = np.asarray(tangent, dtype=float) if tangent is not None else _tangent(J)
    t0 = t0 / np.linalg.norm(t0)
    if tangent is None and t0[-1] * direction < 0:
        t0 = -t0
    branch.points.append(prob.point(u, ev, J, t0))
    step = ds
    while len(branch.points) < max_points:
        cur = branch.points[-1]
        try:
            u_pred = cur.u + step * cur.tangent
            u_new, ev, J, iters = prob.correct(u_pred, cur.tangent, tol, corrector_max_iter,
                                               cur.jacobian if chord else None)
            if np.linalg.norm(u_new - u_pred) > max_correction * step:
                raise ConvergenceError("the corrector moved far from the predictor (another "
                                       "branch nearby?)")
            new = prob.point(u_new, ev, J, cur.tangent)
            if new.tangent @ cur.tangent < np.cos(max_turn):
                raise ConvergenceError("tangent turned too far")
        except (ConvergenceError, IntegrationError, np.linalg.LinAlgError) as exc:
            step *= 0.5
            if step < ds_min:
                branch.stop_reason = f"step size below ds_min at {parameter}={cur.parameter:.10g} ({exc})"
                break
            continue
        branch.points.append(new)
        k = len(branch.points) - 2
        _detect(prob, branch, k, step, detect, locate, tol, corrector_max_iter)
        report(f"point {len(branch.points)}: {parameter} = {new.parameter:.8g}, ds = {step:.2e},"
               f" |mu|max = {new.orbit.spectral_radius:.5g}")
        if iters <= 2:
            step = min(step * 1.5, ds_max)
        elif iters >= 5:
            step = max(step * 0.5, ds_min)
        if not bounds[0] <= new.parameter <= bounds[1]:
            branch.stop_reason = f"{parameter} left the bounds {bounds}"
            break
    else:
        branch.stop_reason = f"max_points={max_points} reached"
    branch.wall_time = time.perf_counter() - t_start
    return branch


def _detect(prob, branch, k, step, detect, locate, tol, max_iter):
    a, b = branch.points[k], branch.points[k + 1]
    names = list(detect) + ["grazing:" + g for g in prob.grazing]
    for name in names:
        fa, fb = a.tests[name], b.tests[name]
        if not (np.sign(fa) != np.sign(fb) and fa != 0.0):
            continue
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
    ``rel_tol`` of the step."""
    lo, hi, flo, fhi = 0.0, step, fa, fb
    best = None
    side = 0
    for _ in range(iterations):
        sigma = (lo * fhi - hi * flo) / (fhi - flo)
        if not lo < sigma < hi:
            sigma = 0.5 * (lo + hi)
        try:
            u, ev, J, _ = prob.correct(a.u + sigma * a.tangent, a.tangent, tol, max_iter,
                                       a.jacobian)
        except (ConvergenceError, IntegrationError, np.linalg.LinAlgError):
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


def switch_branch(branch: Branch, bifurcation: Bifurcation, *, ds: float | None = None,
                  direction: int = 1, **options) -> Branch:
    """Start the branch that bifurcates at a flip (the period-doubled orbit) or a branch point.

    Parameters
    ----------
    branch : Branch
        The branch on which ``bifurcation`` was located.
    bifurcation : Bifurcation
        Of kind ``"flip"`` or ``"branch_point"``.
    ds : float, optional
        First step along the new branch (default: a tenth of the last step's ``ds_max``
        scale, 1e-3).
    direction : {+1, -1}
        Which way along the new branch to go first.
    **options
        Passed to :func:`continuation`.

    Returns
    -------
    Branch
        For a flip: a branch of the twice-iterated map (period-2n orbits).
    """
    if bifurcation.kind not in ("flip", "branch_point"):
        raise ModelError(f"branch switching needs a flip or a branch point, not "
                         f"{bifurcation.kind!r}")
    pt = bifurcation.point
    ds = 1e-3 if ds is None else ds
    options.pop("scale", None)                  # the new branch keeps the old one's scaling
    if bifurcation.kind == "flip":
        fmap = iterated_map(branch.map, 2)
        mu = pt.orbit.multipliers
        v = np.real(pt.orbit.eigenvectors[:, int(np.argmin(np.abs(mu + 1.0)))])
        t_new = np.append(v / np.linalg.norm(v), 0.0)
    else:
        fmap = branch.map
        prob = _Problem(fmap, branch.parameter, pt.orbit.p, options.get("method", "analytic"), (),
                        branch.scale)
        _, _, J = prob.evaluate(pt.u)
        _, _, vt = np.linalg.svd(J)
        null = vt[-2:].T                          # two smallest singular directions
        t_old = pt.tangent
        c = null.T @ t_old
        w = null @ np.array([-c[1], c[0]])        # in the null plane, orthogonal to t_old
        t_new = w / np.linalg.norm(w)
    t_new = direction * t_new
    prob = _Problem(fmap, branch.parameter, pt.orbit.p, options.get("method", "analytic"),
                    options.get("grazing", ()), branch.scale)
    tol = options.get("tol", 1e-10)
    u, ev, J, _ = prob.correct(pt.u + ds * t_new, t_new, tol, options.get("corrector_max_iter", 12))
    if np.linalg.norm(u[:-1] - pt.z) < 0.1 * ds:
        raise ContinuationError("branch switching fell back onto the original branch; try a "
                                "larger ds or the other direction", branch)
    start = orbit_from_evaluation(fmap, ev, 0.0, 0, [])
    t_start = _tangent(J, t_new)
    return continuation(fmap, start, branch.parameter, tangent=t_start, ds=ds,
                        scale=branch.scale, **options)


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
                    stop_reason=self.stop_reason, wall_time=self.wall_time, period=self.period)
