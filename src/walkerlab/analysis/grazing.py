"""Grazing of attractors with an impact surface: location, discontinuity mapping, normal forms.

An attractor *grazes* an impact surface ``h(x) = 0`` (free motion where ``h > 0``) when it
first touches it, at a point ``x*`` with ``h = 0``, normal velocity ``w = h_x f = 0`` and
normal acceleration ``a = ẇ > 0``. Near ``x*`` an orbit of the flow without the surface
reaches its smallest clearance

    h_min(x) ≈ h(x) − w(x)² / (2a)

and, when ``h_min < 0``, really impacts with normal speed ``√(2a·(−h_min))``. Nordmark's
zero-time discontinuity mapping (ZDM) takes the state of the impact-free flow to the state
of the true flow at the same instant; to leading order

    D(x) = x                           if h_min(x) ≥ 0,
    D(x) = x + E · √(2a·(−h_min(x)))   otherwise (+ O(h_min)),

with ``E`` the jump of the state per unit normal impact speed (for a Newtonian impact
``v ↦ −r v`` of a velocity ``v = −w``: ``E = −(1 + r) e_v``). Composed with the smooth return
map of the impact-free flow, this predicts the dynamics after grazing
(:class:`CorrectedMap`). :class:`ImpactDiscontinuityMapping` also has the term linear in
``h_min`` of the local constant-acceleration model: the square-root term alone moves the
state along ``E`` only, and misses the ``O(h_min)`` change of the surface coordinate.

This module also has the two reduced maps of the theory:

- :func:`square_root_map`: Nordmark's one-dimensional normal form of a grazing periodic
  orbit with eigenvalue λ, ``x ↦ μ + λx`` (``x ≤ 0``, no impact), ``x ↦ μ − √x``
  (``x > 0``, impact), with ``μ`` the distance past grazing; :func:`square_root_map_scan`
  computes its orbit diagram and Lyapunov exponent for many ``μ`` at once;
- :class:`GrazingCircleMap`: a circle map ``ψ ↦ ψ + ρ + κ √(−h_min(ψ))₊`` for an
  initially quasiperiodic attractor (paper 4), whose coefficients follow from the flow
  (:meth:`GrazingCircleMap.from_flow`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..hybrid.integrate import integrate
from ..hybrid.system import HybridSystem
from ..numerics import central_difference
from .fits import power_law_fit
from .maps import DiscreteMap, Map, MapEvaluation

__all__ = ["GrazingPoint", "locate_grazing", "ImpactDiscontinuityMapping", "CorrectedMap",
           "square_root_map", "square_root_map_scan", "SquareRootScan", "GrazingCircleMap",
           "CorrectionOrder", "correction_order"]


# ------------------------------------------------------------------------------------------
# the order of a correction past grazing
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CorrectionOrder:
    """How a correction grows with the offset past grazing (:func:`correction_order`).

    Attributes
    ----------
    exponent : float
        ``q`` of ``|correction| ≈ c·d^q`` fitted over every offset (1/2 for Nordmark's
        square-root correction of an impact).
    vanishing : list of float
        The offsets whose correction is below ``vanishing`` times the largest: the motion
        touches the surface but the map's image is the smooth one's (to rounding).
    exponent_with_correction : float
        The exponent fitted over the other offsets (NaN if fewer than two).
    """

    exponent: float
    vanishing: list
    exponent_with_correction: float


def correction_order(offsets, corrections, *, vanishing: float = 1e-6) -> CorrectionOrder:
    """The order of a map's correction past grazing: the exponent of ``|correction|``
    against the offset ``d`` past grazing, on log-log axes.

    Parameters
    ----------
    offsets : array-like of positive float
        Distances past grazing (e.g. of a parameter, in its units).
    corrections : array-like of positive float
        Size of the correction at each offset (e.g. the norm of the map's image minus the
        smooth map's extrapolation).
    vanishing : float
        Relative size below which a correction counts as vanishing (see
        :class:`CorrectionOrder`).

    Returns
    -------
    CorrectionOrder

    Raises
    ------
    ModelError
        As :func:`~walkerlab.analysis.fits.power_law_fit`, for the fit over every offset.
    """
    offsets, corrections = list(offsets), list(corrections)
    top = max(corrections)
    kept = [(d, c) for d, c in zip(offsets, corrections) if c >= vanishing * top]
    return CorrectionOrder(
        exponent=power_law_fit(offsets, corrections).exponent,
        vanishing=[d for d, c in zip(offsets, corrections) if c < vanishing * top],
        exponent_with_correction=(power_law_fit(*zip(*kept)).exponent if len(kept) >= 2
                                  else float("nan")))


# ------------------------------------------------------------------------------------------
# locating grazing of an attractor
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class GrazingPoint:
    """The point where an attractor first touches a surface ``coordinate = value``.

    Attributes
    ----------
    value : float
        The largest value of the coordinate over the attractor (the grazing position of
        the surface).
    phase : float
        The phase (rad, in [0, 2π)) at which it is reached.
    state : ndarray
        The full state there (each component fitted against the phase).
    curvature : float
        Second derivative of the extremal value with respect to the phase at the maximum
        (negative).
    sampled_max : float
        The largest sampled extremum (a lower bound of ``value``).
    fit_rms : float
        Root-mean-square residual of the polynomial fit (accuracy of ``value``).
    points : int
        Number of extrema used in the fit.
    """

    value: float
    phase: float
    state: np.ndarray
    curvature: float
    sampled_max: float
    fit_rms: float
    points: int


def locate_grazing(extrema, *, coordinate: int, phase: int, window: float = 0.1,
                   degree: int = 4) -> GrazingPoint:
    """Locate the maximum of a coordinate over an attractor from its local maxima.

    The local maxima of a coordinate along the orbits of a quasiperiodic attractor (e.g.
    the states at an ``apex`` monitor event, where the velocity vanishes) lie on a closed
    curve that is a smooth function of the forcing phase. The highest point of this curve
    is where the attractor first touches a surface ``coordinate = const``. It is found by
    fitting every component of the extremal states as a polynomial of the phase near the
    largest sample and maximising the fitted coordinate.

    Parameters
    ----------
    extrema : array-like, shape (N, n)
        States at local maxima of ``coordinate`` along a long orbit on the attractor.
    coordinate : int
        Index of the coordinate that is maximised (the one the surface limits).
    phase : int
        Index of the phase variable (rad; taken modulo 2π).
    window : float
        Half-width (rad) of the phase window around the largest sample used in the fit.
    degree : int
        Degree of the fitted polynomials (≥ 2).

    Returns
    -------
    GrazingPoint

    Raises
    ------
    ModelError
        Fewer than ``3 · (degree + 1)`` extrema in the window, or a fit without an interior
        maximum (the extrema do not form a smooth curve of the phase).
    """
    ext = np.asarray(extrema, dtype=float)
    if ext.ndim != 2 or degree < 2:
        raise ModelError("extrema must have shape (N, n) and degree must be >= 2")
    k_best = int(np.argmax(ext[:, coordinate]))
    th0 = float(np.mod(ext[k_best, phase], 2 * np.pi))
    dth = np.mod(ext[:, phase] - th0 + np.pi, 2 * np.pi) - np.pi
    sel = np.abs(dth) <= window
    if sel.sum() < 3 * (degree + 1):
        raise ModelError(f"only {int(sel.sum())} extrema lie within {window} rad of the "
                         "highest one; integrate longer or widen the window")
    u = dth[sel]
    poly = np.polynomial.Polynomial.fit(u, ext[sel, coordinate], degree)
    crit = [c.real for c in poly.deriv().roots() if abs(c.imag) < 1e-12
            and abs(c.real) < window]
    crit = [c for c in crit if poly.deriv(2)(c) < 0]
    if not crit:
        raise ModelError("the fitted extrema have no maximum inside the window: they do not "
                         "form a smooth curve of the phase (is the motion quasiperiodic?)")
    u_star = max(crit, key=poly)
    state = np.array([np.polynomial.Polynomial.fit(u, ext[sel, j], degree)(u_star)
                      for j in range(ext.shape[1])])
    state[phase] = np.mod(th0 + u_star, 2 * np.pi)
    state[coordinate] = float(poly(u_star))
    res = ext[sel, coordinate] - poly(u)
    return GrazingPoint(float(poly(u_star)), float(state[phase]), state,
                        float(poly.deriv(2)(u_star)), float(ext[k_best, coordinate]),
                        float(np.sqrt(np.mean(res ** 2))), int(sel.sum()))


# ------------------------------------------------------------------------------------------
# the discontinuity mapping
# ------------------------------------------------------------------------------------------

class ImpactDiscontinuityMapping:
    """Nordmark's zero-time discontinuity mapping (ZDM) of an impact.

    ``D(x) = x`` when the impact-free orbit through ``x`` stays clear of the surface
    (``h_min ≥ 0``), and otherwise, with the impact speed ``u = √(2a·(−h_min))``,

    - ``order="sqrt"`` (the leading term): ``D(x) = x + E u``;
    - ``order="linear"`` (default): ``D(x) = x + E u + e_h (w_x·E) u (w + u) / a``, which
      adds the term linear in ``h_min`` of the local model with constant normal
      acceleration: the shift of the surface coordinate by the time the post-impact
      motion gains on the impact-free one. ``e_h`` is the smallest direction with
      ``h_x e_h = 1`` and ``w_x e_h = 0`` (for ``h = σ − x``: ``−e_x``).

    For a one-degree-of-freedom impact with a constant jump direction the linear order is
    exact up to ``O(|h_min|^{3/2})``, the leading order up to ``O(h_min)``; when ``E`` or
    ``a`` vary with the state, terms of order ``h_min`` remain in both.

    Parameters
    ----------
    system : HybridSystem
    event : str
        The impact event: its function ``h`` is positive in the free region and its reset
        is the impact law.
    x_graze : array-like
        A grazing point: ``h ≈ 0``, ``w = h_x f ≈ 0``, ``a = ẇ > 0``. The normal
        acceleration ``a``, the jump ``E`` and ``e_h`` are evaluated there.
    s, p : optional
        Discrete state and parameters (the surface in place); ``h_min`` can be evaluated
        for other parameters with ``p`` in each call.
    order : {"linear", "sqrt"}
        The order of the expansion (above).
    eta : float
        Normal speed of the two probe impacts from which ``E`` is extrapolated.

    Attributes
    ----------
    acceleration : float
        ``a``, the normal acceleration at the grazing point.
    jump : ndarray
        ``E``, the state jump per unit normal impact speed.
    surface_direction : ndarray
        ``e_h``.

    Raises
    ------
    ModelError
        If ``a ≤ 0`` (the flow does not turn away from the surface: not a grazing point
        from the free side), or an unknown ``order``.
    """

    def __init__(self, system: HybridSystem, event: str, x_graze, *, s=None, p=None,
                 order: str = "linear", eta: float = 1e-5):
        if order not in ("linear", "sqrt"):
            raise ModelError(f"order must be 'linear' or 'sqrt', got {order!r}")
        self.order = order
        self.system = system
        self.event = system.event_index(event)
        self.s = system.discrete_vector(s) if s is None or isinstance(s, dict) else \
            np.asarray(s, dtype=np.int64)
        self.p = system.parameter_vector(p)
        self.x_graze = system.state_vector(x_graze)
        xg = self.x_graze
        grad_w = self._grad_w(xg, self.p)
        self.acceleration = float(grad_w @ system.f(xg, self.s, self.p))
        if not self.acceleration > 0:
            raise ModelError(f"normal acceleration a = {self.acceleration:.3g} <= 0 at "
                             f"x_graze: the flow does not turn away from event "
                             f"{system.events[self.event].name!r} there; give a point "
                             "where the orbit touches the surface from the free side")
        hx = system.event_gradient(self.event, xg, self.s, self.p)
        # a direction along the surface (h_x·u = 0) that changes the normal velocity
        u = grad_w - (grad_w @ hx) / (hx @ hx) * hx
        u = u / (grad_w @ u)
        jumps = []
        for e in (eta, 2 * eta):
            y = xg - e * u                       # on the surface, normal velocity -e
            y = y - self._h(y, self.p) / (hx @ hx) * hx
            speed = -self._w(y, self.p)
            jumps.append((system.g(self.event, y, self.s, self.p)[0] - y) / speed)
        self.jump = 2.0 * jumps[0] - jumps[1]
        self.surface_direction = np.linalg.pinv(np.vstack([hx, grad_w])) @ np.array([1.0, 0.0])
        self._gain = float(grad_w @ self.jump) / self.acceleration

    def _h(self, x, p):
        return float(self.system.h(x, self.s, p)[self.event])

    def _w(self, x, p):
        return float(self.system.event_gradient(self.event, x, self.s, p)
                     @ self.system.f(x, self.s, p))

    def _grad_w(self, x, p):
        return central_difference(lambda v: np.array([self._w(v, p)]), x)[0]

    def _p(self, p):
        return self.p if p is None else self.system.parameter_vector(p)

    def h_min(self, x, p=None) -> float:
        """Smallest clearance ``h − w²/(2a)`` of the impact-free orbit through ``x``."""
        pv = self._p(p)
        return self._h(x, pv) - self._w(x, pv) ** 2 / (2.0 * self.acceleration)

    def impact_speed(self, x, p=None) -> float:
        """Predicted normal impact speed ``√(2a·(−h_min))`` (0 when there is no impact)."""
        return float(np.sqrt(2.0 * self.acceleration * max(0.0, -self.h_min(x, p))))

    def __call__(self, x, p=None) -> np.ndarray:
        """``D(x)``: the state of the flow with impacts at the instant of ``x``."""
        x = np.asarray(x, dtype=float)
        pv = self._p(p)
        u = self.impact_speed(x, pv)
        out = x + self.jump * u
        if self.order == "linear" and u > 0.0:
            out = out + self.surface_direction * (self._gain * u * (self._w(x, pv) + u))
        return out

    def jacobian(self, x, p=None) -> np.ndarray:
        """``∂D/∂x`` (unbounded as ``h_min → 0⁻``: the square-root singularity).

        Raises
        ------
        ModelError
            Exactly at ``h_min = 0``, where the derivative is infinite on the impacting
            side.
        """
        pv = self._p(p)
        x = np.asarray(x, dtype=float)
        J = np.eye(x.size)
        hm = self.h_min(x, pv)
        if hm > 0.0:
            return J
        if hm == 0.0:
            raise ModelError("the discontinuity mapping is not differentiable at h_min = 0")
        u = self.impact_speed(x, pv)
        grad_h = central_difference(lambda v: np.array([self.h_min(v, pv)]), x)[0]
        grad_u = -self.acceleration * grad_h / u
        J = J + np.outer(self.jump, grad_u)
        if self.order == "linear":
            w = self._w(x, pv)
            J = J + self._gain * np.outer(self.surface_direction,
                                          (w + 2.0 * u) * grad_u + u * self._grad_w(x, pv))
        return J


class CorrectedMap(Map):
    """A stroboscopic map of the impact-free flow with a discontinuity mapping inserted.

    ``F(z) = Φ₀(D(Φ₀(x(z), τ)), T − τ)``: the impact-free flow ``Φ₀`` for the time ``τ``
    (``lead``) that brings the section to the grazing phase, the zero-time discontinuity
    mapping ``D`` there, and the impact-free flow for the rest of the period ``T``. This is
    the leading-order prediction of the stroboscopic map with impacts near a grazing point
    (paper 3): every impact is replaced by its square-root correction at the grazing phase.
    Place the section away from the grazing phase (e.g. half a period before it), so that
    the impacts of the true flow happen inside an iterate.

    Parameters
    ----------
    system : HybridSystem
        The model; it is integrated with the parameters ``p``, which must move the impact
        surface out of the way (the impact-free flow).
    dmap : ImpactDiscontinuityMapping
        The discontinuity mapping, with its own parameters (the surface in place).
    period : float
        The forcing period ``T``.
    lead : float
        Time ``τ`` from the section to the grazing phase, ``0 ≤ τ ≤ T``.
    free : sequence of str
        The map's coordinates; the others are taken from ``reference``.
    reference : mapping or array-like
        Full state supplying the other components (the forcing phase of the section).
    p : mapping, optional
        Parameters of the impact-free flow.
    integrator : mapping, optional
        Options for :func:`walkerlab.integrate` (default dop853, rtol 1e-10, atol 1e-12).
    """

    def __init__(self, system: HybridSystem, dmap: ImpactDiscontinuityMapping, *,
                 period: float, lead: float, free, reference, p=None,
                 integrator: dict | None = None):
        if not 0.0 <= lead <= period:
            raise ModelError(f"lead must lie in [0, period], got lead={lead}, period={period}")
        self.system = system
        self.dmap = dmap
        self.period = float(period)
        self.lead = float(lead)
        self.free = np.array([system.state_index(f) for f in free], dtype=np.int64)
        self.dim = self.free.size
        self.reference = system.state_vector(reference)
        self.parameter_names = system.parameter_names
        self._defaults = system.parameter_vector(p)
        self.shift = np.zeros(self.dim)
        self.coordinate_names = tuple(system.states[i] for i in self.free)
        self.integrator = dict(method="dop853", rtol=1e-10, atol=1e-12)
        self.integrator.update(integrator or {})
        self.integrator["save_steps"] = False

    def default_parameters(self) -> np.ndarray:
        return self._defaults.copy()

    def full_state(self, z) -> np.ndarray:
        """The full state on the section for map coordinates ``z``."""
        x = self.reference.copy()
        x[self.free] = z
        return x

    def _flow(self, x, duration, p, stm):
        if duration <= 0.0:
            return x, np.eye(x.size)
        tr = integrate(self.system, x, duration, p=p, stm=stm, **self.integrator)
        if len(tr.events.of(self.system.events[self.dmap.event].name)):
            raise ModelError("the impact-free flow of CorrectedMap impacts: its parameters "
                             "p must move the impact surface away")
        return tr.x, tr.stm

    def _evaluate(self, z, p, jacobian, params):
        if params:
            raise ModelError("CorrectedMap gives no parameter derivatives")
        x0 = self.full_state(z)
        xa, Ma = self._flow(x0, self.lead, p, jacobian)
        xd = self.dmap(xa)
        xb, Mb = self._flow(xd, self.period - self.lead, p, jacobian)
        A = None
        if jacobian:
            M = Mb @ self.dmap.jacobian(xa) @ Ma
            A = M[np.ix_(self.free, self.free)]
        extra = dict(x=xb, at_grazing_phase=xa, corrected=xd,
                     impact_speed=self.dmap.impact_speed(xa))
        return MapEvaluation(np.asarray(z, dtype=float), xb[self.free], A, None, p, extra)


# ------------------------------------------------------------------------------------------
# Nordmark's square-root normal form
# ------------------------------------------------------------------------------------------

def _sqrt_step(x, lam, mu):
    return np.where(x <= 0.0, mu + lam * x, mu - np.sqrt(np.maximum(x, 0.0)))


def _sqrt_slope(x, lam):
    with np.errstate(divide="ignore"):
        return np.where(x <= 0.0, lam, -0.5 / np.sqrt(np.maximum(x, 1e-300)))


def square_root_map(lam: float = 0.8, mu: float = 0.0) -> DiscreteMap:
    """Nordmark's square-root normal form of a grazing bifurcation, as a DiscreteMap.

    ``x ↦ μ + λx`` for ``x ≤ 0`` (no impact) and ``x ↦ μ − √x`` for ``x > 0`` (impact);
    ``x`` is minus the (scaled) clearance of the next pass, ``λ`` the eigenvalue of the
    grazing periodic orbit, ``μ`` the (scaled) distance past grazing. For ``μ < 0`` the
    non-impacting fixed point ``μ/(1 − λ)`` is stable; at ``μ = 0`` it grazes. Nordmark
    (1991) showed that for ``2/3 < λ < 1`` the attractor right after grazing is chaotic.

    Parameters
    ----------
    lam : float
        Default eigenvalue λ, ``0 < λ < 1``.
    mu : float
        Default distance past grazing μ.

    Returns
    -------
    DiscreteMap
        Parameters ``lam``, ``mu``; with its analytic Jacobian (unbounded as ``x → 0⁺``).
    """
    if not 0.0 < lam < 1.0:
        raise ModelError(f"the eigenvalue must satisfy 0 < lam < 1, got {lam}")
    return DiscreteMap(lambda z, p: _sqrt_step(z, p[0], p[1]), 1, {"lam": lam, "mu": mu},
                       jacobian=lambda z, p: np.atleast_2d(_sqrt_slope(z, p[0])),
                       name="square-root normal form")


@dataclass(frozen=True)
class SquareRootScan:
    """Orbit diagram and Lyapunov exponent of the square-root map over many ``μ``.

    Attributes
    ----------
    lam : float
    mu : ndarray, shape (M,)
    points : ndarray, shape (M, keep)
        The last ``keep`` iterates for each ``μ``.
    lyapunov : ndarray, shape (M,)
        Lyapunov exponent per iterate (mean of ``log|slope|`` after the transient).
    impact_fraction : ndarray, shape (M,)
        Fraction of iterates with an impact (``x > 0``).
    """

    lam: float
    mu: np.ndarray
    points: np.ndarray
    lyapunov: np.ndarray
    impact_fraction: np.ndarray

    def chaotic(self, threshold: float = 1e-3) -> np.ndarray:
        """Where the exponent exceeds ``threshold`` (boolean per ``μ``)."""
        return self.lyapunov > threshold


def square_root_map_scan(lam: float, mu, *, iterations: int = 20000, transient: int = 2000,
                         keep: int = 200, x0: float = -1e-3) -> SquareRootScan:
    """Iterate the square-root map for every ``μ`` at once (vectorised over ``μ``).

    Parameters
    ----------
    lam : float
        Eigenvalue, ``0 < λ < 1``.
    mu : array-like
        Distances past grazing.
    iterations : int
        Iterates averaged for the Lyapunov exponent (after the transient).
    transient : int
        Iterates discarded first.
    keep : int
        Number of final iterates stored for the orbit diagram (≤ ``iterations``).
    x0 : float or array-like
        Initial point(s). The result is deterministic for given inputs.

    Returns
    -------
    SquareRootScan

    Notes
    -----
    The exponent of a periodic orbit that passes close to ``x = 0⁺`` (where the slope
    is infinite) converges slowly; an exponent within about ``1/iterations`` of zero is
    undecided.
    """
    if not 0.0 < lam < 1.0:
        raise ModelError(f"the eigenvalue must satisfy 0 < lam < 1, got {lam}")
    if not 0 < keep <= iterations:
        raise ModelError(f"need 0 < keep <= iterations, got keep={keep}")
    mu = np.atleast_1d(np.asarray(mu, dtype=float))
    x = np.broadcast_to(np.asarray(x0, dtype=float), mu.shape).copy()
    for _ in range(transient):
        x = _sqrt_step(x, lam, mu)
    logs = np.zeros_like(mu)
    hits = np.zeros_like(mu)
    kept = np.empty((mu.size, keep))
    for k in range(iterations):
        logs += np.log(np.abs(_sqrt_slope(x, lam)))
        hits += x > 0.0
        x = _sqrt_step(x, lam, mu)
        if k >= iterations - keep:
            kept[:, k - (iterations - keep)] = x
    return SquareRootScan(float(lam), mu, kept, logs / iterations, hits / iterations)


# ------------------------------------------------------------------------------------------
# paper 4: a circle map with a square-root kick
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class GrazingCircleMap:
    """Circle map of an initially quasiperiodic attractor past grazing (paper 4).

    On the invariant curve of the impact-free map, in the coordinate ``ψ ∈ [0, 1)`` in which
    that map is the rigid rotation ``ψ ↦ ψ + ρ``, an impact near the grazing phase ``ψ_g``
    moves the point *along* the curve by the square-root term of the discontinuity
    mapping; the clearance of the pass from the point ``ψ`` of the curve is, to leading
    order, ``h_min(ψ) = −δ + c (ψ − ψ_g)²`` with ``δ`` the distance past grazing. So

        ψ ↦ ψ + ρ + κ √(δ − c (ψ − ψ_g)²)₊        (mod 1).

    The kick is a semi-ellipse of height ``κ√δ`` on an arc of half-width ``√(δ/c)``; its
    slope is ``−∞`` at the trailing edge, so the map is not invertible for any ``δ > 0``
    and its invariant circle (the quasiperiodic motion) is destroyed at once.

    Attributes
    ----------
    rho : float
        Rotation number of the impact-free motion (turns per iterate).
    psi_g : float
        Grazing phase, in [0, 1).
    c : float
        Curvature of the clearance along the curve (length units per turn²).
    kappa : float
        Phase jump per square root of clearance (turns per √length).
    """

    rho: float
    psi_g: float
    c: float
    kappa: float

    @classmethod
    def from_flow(cls, curve, dmap: ImpactDiscontinuityMapping, *, p=None,
                  step: float = 1e-4) -> "GrazingCircleMap":
        """Coefficients from the flow: the conjugated invariant curve and the ZDM.

        ``ψ_g`` minimises the clearance ``h_min`` along the curve, ``c`` is half its second
        derivative there, and ``κ`` is the component of the jump ``E √(2a)`` along the
        curve's tangent, in turns: ``κ = (E·z') √(2a) / |z'|²`` with ``z' = dz/dψ``.

        Parameters
        ----------
        curve : RotationCurve
            The impact-free invariant curve as a function of the rotation coordinate, as
            full states on a section through the grazing point
            (:func:`~walkerlab.analysis.invariant_curves.fit_rotation_curve`); its
            ``rho`` is the circle map's rotation number.
        dmap : ImpactDiscontinuityMapping
            The discontinuity mapping at the grazing point.
        p : optional
            Parameters at which ``h_min`` is evaluated (any wall position: only the shape
            of ``h_min`` along the curve is used).
        step : float
            Step (turns) of the central second difference that gives ``c``.

        Returns
        -------
        GrazingCircleMap

        Raises
        ------
        ModelError
            If the clearance has no minimum along the curve (the section does not pass
            through the grazing point).
        """
        from scipy.optimize import minimize_scalar

        def hmin(psi):
            return dmap.h_min(curve.state(psi)[0], p)

        grid = np.linspace(0.0, 1.0, 2000, endpoint=False)
        values = np.array([dmap.h_min(x, p) for x in curve.state(grid)])
        psi0 = grid[int(np.argmin(values))]
        best = minimize_scalar(hmin, bounds=(psi0 - 1e-3, psi0 + 1e-3), method="bounded",
                               options=dict(xatol=1e-12))
        psi_g = float(best.x)
        c = float((hmin(psi_g + step) - 2.0 * hmin(psi_g) + hmin(psi_g - step))
                  / (2.0 * step ** 2))
        if not c > 0 or abs(psi_g - psi0) >= 1e-3 * (1 - 1e-9):
            raise ModelError("the clearance along the curve has no minimum near its "
                             "smallest sampled value: is the section through the grazing "
                             "point?")
        tangent = curve.tangent(psi_g)[0]
        kappa = float((dmap.jump @ tangent) / (tangent @ tangent)
                      * np.sqrt(2.0 * dmap.acceleration))
        return cls(curve.rho, float(np.mod(psi_g, 1.0)), c, kappa)

    def kick(self, psi, delta) -> np.ndarray:
        """The phase jump ``κ √(δ − c (ψ − ψ_g)²)₊`` (turns), ``ψ`` taken modulo 1."""
        u = np.mod(np.asarray(psi, dtype=float) - self.psi_g + 0.5, 1.0) - 0.5
        return self.kappa * np.sqrt(np.maximum(delta - self.c * u ** 2, 0.0))

    def step(self, psi, delta):
        """One iterate of the lift (no reduction modulo 1)."""
        return psi + self.rho + self.kick(psi, delta)

    def scan(self, delta, *, iterations: int = 20000, transient: int = 2000,
             keep: int = 300, psi0: float = 0.0) -> dict:
        """Rotation number, Lyapunov exponent and orbit diagram for many ``δ`` at once.

        Parameters
        ----------
        delta : array-like
            Distances past grazing (≥ 0).
        iterations, transient, keep : int
            As in :func:`square_root_map_scan`.
        psi0 : float
            Initial phase.

        Returns
        -------
        dict
            ``delta``; ``rotation`` (mean advance per iterate, turns); ``lyapunov`` (mean
            ``log|dψ'/dψ|``; the map is neutral, exponent 0, away from the kick);
            ``points`` (the last ``keep`` phases modulo 1, shape (M, keep)).
        """
        delta = np.atleast_1d(np.asarray(delta, dtype=float))
        if np.any(delta < 0):
            raise ModelError("the circle map is defined for delta >= 0 (past grazing)")
        psi = np.full(delta.shape, float(psi0))
        for _ in range(transient):
            psi = self.step(psi, delta)
        start = psi.copy()
        logs = np.zeros_like(delta)
        kept = np.empty((delta.size, keep))
        for k in range(iterations):
            u = np.mod(psi - self.psi_g + 0.5, 1.0) - 0.5
            rad = delta - self.c * u ** 2
            with np.errstate(divide="ignore", invalid="ignore"):
                slope = np.where(rad > 0, 1.0 - self.kappa * self.c * u
                                 / np.sqrt(np.where(rad > 0, rad, 1.0)), 1.0)
            logs += np.log(np.maximum(np.abs(slope), 1e-300))
            psi = self.step(psi, delta)
            if k >= iterations - keep:
                kept[:, k - (iterations - keep)] = np.mod(psi, 1.0)
        return dict(delta=delta, rotation=(psi - start) / iterations,
                    lyapunov=logs / iterations, points=kept)

    def as_map(self, delta: float = 0.0) -> DiscreteMap:
        """The map on [0, 1) (reduced modulo 1) as a :class:`~walkerlab.DiscreteMap` with
        parameter ``delta``, for the generic tools (iteration, Lyapunov exponents with
        finite-difference Jacobians, which are wrong within a difference step of the
        cut at 0 ≡ 1: keep ``psi_g`` away from it)."""
        return DiscreteMap(lambda z, p: np.mod(self.step(z, p[0]), 1.0), 1, {"delta": delta},
                           name="grazing circle map")

    def rotation_shift(self, delta) -> np.ndarray:
        """Predicted increase of the rotation number for an equidistributed orbit:
        the mean kick ``κ π δ / (2√c)`` (linear in δ)."""
        return self.kappa * np.pi * np.asarray(delta, dtype=float) / (2.0 * np.sqrt(self.c))

