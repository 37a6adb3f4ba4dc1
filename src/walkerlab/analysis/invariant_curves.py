"""Invariant curves of planar maps: quasiperiodic motion on a section, rotation numbers.

A two-frequency quasiperiodic motion of a flow crosses a Poincaré section along a closed
invariant curve (thesis 2.1.1). Three tools work on the orbit points of such a map:

- :func:`stroboscopic_samples`: the orbit of the stroboscopic map of a forced hybrid
  system, from one long integration (the state every forcing period);
- :func:`rotation_number`: the mean advance per iterate of the angle about a centre;
- :class:`InvariantCurve` (:func:`fit_invariant_curve`): the curve as a Fourier series of
  its radius against the angle about a centre, with signed normal distances of points
  from it (how far a perturbed attractor has moved away from the curve) and the residual
  of the fit (how closely the orbit lies on one smooth closed curve);
- :class:`RotationCurve` (:func:`fit_rotation_curve`): the curve as a Fourier series in the
  coordinate ``ψ`` in which the map is the rigid rotation ``ψ ↦ ψ + ρ`` (the iterate ``k``
  sits at ``ψ = kρ mod 1``). A small residual shows that the motion on the curve *is*
  conjugate to an irrational rotation: a direct test of quasiperiodicity.

The curve must be star-shaped about the centre (each ray from the centre crosses it once),
which holds for the attractors near a forced limit cycle studied here; the functions do not
apply to curves that fold back around the centre.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..hybrid.integrate import integrate
from ..hybrid.system import HybridSystem

__all__ = ["stroboscopic_samples", "rotation_number", "angular_gaps", "InvariantCurve",
           "fit_invariant_curve", "RotationCurve", "fit_rotation_curve"]


def stroboscopic_samples(system: HybridSystem, x0, period: float, count: int, *, p=None,
                         s0=None, transient: int = 0, phase: str | None = None,
                         integrator: dict | None = None) -> tuple[np.ndarray, "Trajectory"]:
    """The state of a forced system once every forcing period, from one integration.

    Parameters
    ----------
    system : HybridSystem
    x0 : array-like or mapping
        Initial state (its forcing phase fixes the section's phase).
    period : float
        Forcing period (time units of the model), e.g. ``2π/ω``.
    count : int
        Number of section points returned (after the transient).
    p, s0 : optional
        Parameters and initial discrete state.
    transient : int
        Periods integrated first and discarded.
    phase : str, optional
        Name of a phase state (rad) to reduce modulo 2π in the samples.
    integrator : dict, optional
        Options for :func:`walkerlab.integrate` (default ``method="dop853"``,
        ``rtol=1e-10``, ``atol=1e-12``; ``save_steps`` is always off).

    Returns
    -------
    samples : ndarray, shape (count, n)
        The states at ``(transient + k) · period``, ``k = 1 … count``, just before any event
        that happens at that instant.
    trajectory : Trajectory
        The integration (its event log holds every impact).

    Raises
    ------
    ModelError
        If ``count`` < 1, ``transient`` < 0 or ``period`` ≤ 0.
    """
    if count < 1 or transient < 0 or not period > 0:
        raise ModelError(f"need count >= 1, transient >= 0 and period > 0; got count={count}, "
                         f"transient={transient}, period={period}")
    opts = dict(method="dop853", rtol=1e-10, atol=1e-12)
    opts.update(integrator or {})
    opts["save_steps"] = False
    x, s, armed = system.state_vector(x0), s0, None
    if transient:
        tr = integrate(system, x, transient * period, s0=s, p=p, **opts)
        x, s, armed = tr.x, tr.s, tr.armed
    times = period * np.arange(1, count + 1, dtype=float)
    tr = integrate(system, x, (0.0, times[-1]), s0=s, p=p, t_eval=times, armed=armed,
                   max_events=max(1_000_000, 20 * count), **opts)
    samples = tr.x_eval.copy()
    if phase is not None:
        j = system.state_index(phase)
        samples[:, j] = np.mod(samples[:, j], 2.0 * np.pi)
    return samples, tr


def _angles(points, center) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ModelError(f"points must have shape (N, 2), got {pts.shape}")
    c = np.asarray(center, dtype=float)
    return np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0])


def rotation_number(orbit, center, *, clockwise: bool = False, weighted: bool = True) -> float:
    """Rotation number of a planar map about ``center``: turns per iterate, in [0, 1).

    Parameters
    ----------
    orbit : array-like, shape (N, 2)
        Successive iterates of a planar map (N ≥ 3).
    center : array-like, shape (2,)
        A point inside the invariant curve.
    clockwise : bool
        Measure angles clockwise (the natural sense of an oscillator in the (x, ẋ) plane).
    weighted : bool
        Use the weighted Birkhoff average of Das, Sander & Yorke (Nonlinearity 30, 2017),
        with the weight ``exp(−1/(t(1 − t)))`` on ``t = k/N``: for a quasiperiodic orbit
        with a Diophantine rotation number its error falls faster than any power of N
        (about 1e-13 from 2e4 iterates here), against about ``1/N`` for the plain mean
        (``weighted=False``). On a periodic or chaotic orbit both converge like the mean.

    Returns
    -------
    float
        The average of the per-iterate advances, each taken modulo one turn in [0, 1).
        This is the rotation number of the map on its invariant curve when every iterate
        advances by less than a full turn in the chosen sense (true near a rigid rotation).

    Notes
    -----
    Only the rotation number modulo 1 can be read from section points; the number of turns
    of the flow between sections (e.g. oscillator cycles per forcing period) must be known
    otherwise. For an orbit that is not on a star-shaped curve about ``center`` the result
    has no meaning.
    """
    ang = _angles(orbit, center)
    if ang.size < 3:
        raise ModelError("rotation_number needs at least three iterates")
    d = np.diff(ang) / (2.0 * np.pi)
    if clockwise:
        d = -d
    d = np.mod(d, 1.0)
    if not weighted:
        return float(np.mean(d))
    t = (np.arange(d.size) + 0.5) / d.size
    w = np.exp(-1.0 / (t * (1.0 - t)))
    return float(np.sum(w * d) / np.sum(w))


def angular_gaps(points, center) -> float:
    """Largest angular gap between points about ``center``, relative to the mean gap.

    A quasiperiodic orbit fills its invariant curve: the ratio stays bounded as the number
    of points grows (below about 2.6 for a rigid rotation by the golden mean seen from the
    curve's centre, by the three-gap theorem; larger when the invariant measure covers the
    angle unevenly, about 10 for the forced van der Pol torus). A periodic orbit of period q leaves gaps of 1/q of a turn,
    so the ratio grows in proportion to the number of points.
    """
    ang = np.sort(np.mod(_angles(points, center), 2.0 * np.pi))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2.0 * np.pi]]))
    return float(gaps.max() / gaps.mean())


def _design(angle, harmonics):
    k = np.arange(1, harmonics + 1)
    a = np.asarray(angle, dtype=float)[:, None] * k
    return np.hstack([np.ones((a.shape[0], 1)), np.cos(a), np.sin(a)])


@dataclass(frozen=True)
class InvariantCurve:
    """A closed curve ``ρ(φ) = a₀ + Σ aₖ cos kφ + bₖ sin kφ`` in polar coordinates.

    Attributes
    ----------
    center : ndarray, shape (2,)
    coefficients : ndarray
        ``[a₀, a₁ … a_K, b₁ … b_K]``.
    harmonics : int
        K.
    rms_residual : float
        Root-mean-square radial residual of the fitted points (same units as the points):
        small when the points lie on one smooth closed curve.
    max_residual : float
        Largest radial residual of the fitted points.
    """

    center: np.ndarray
    coefficients: np.ndarray
    harmonics: int
    rms_residual: float
    max_residual: float

    def angle(self, points) -> np.ndarray:
        """Polar angle of points about the centre (rad, in (−π, π])."""
        return _angles(points, self.center)

    def radius(self, angle) -> np.ndarray:
        """ρ(φ)."""
        return _design(np.atleast_1d(angle), self.harmonics) @ self.coefficients

    def radius_derivative(self, angle) -> np.ndarray:
        """dρ/dφ."""
        k = np.arange(1, self.harmonics + 1)
        a = np.atleast_1d(np.asarray(angle, dtype=float))[:, None] * k
        K = self.harmonics
        return (-np.sin(a) * k) @ self.coefficients[1:K + 1] + (np.cos(a) * k) @ \
            self.coefficients[K + 1:]

    def point(self, angle) -> np.ndarray:
        """Points of the curve at the given angles, shape (N, 2)."""
        ang = np.atleast_1d(np.asarray(angle, dtype=float))
        rho = self.radius(ang)
        return self.center + np.stack([rho * np.cos(ang), rho * np.sin(ang)], axis=1)

    def normal_distance(self, points) -> np.ndarray:
        """Signed distance of points from the curve, positive outside (to first order).

        The radial offset ``Δρ`` is projected on the curve's normal:
        ``d = Δρ · ρ / sqrt(ρ² + ρ'²)``, exact to first order in ``Δρ``; use it for points
        close to the curve (``|Δρ|`` small against the curve's radius of curvature).
        """
        pts = np.asarray(points, dtype=float)
        ang = self.angle(pts)
        rho = self.radius(ang)
        drho = self.radius_derivative(ang)
        dist = np.hypot(pts[:, 0] - self.center[0], pts[:, 1] - self.center[1])
        return (dist - rho) * rho / np.sqrt(rho ** 2 + drho ** 2)


def fit_invariant_curve(points, *, harmonics: int = 40, center=None) -> InvariantCurve:
    """Fit a closed curve through the points of a quasiperiodic orbit on a section.

    Parameters
    ----------
    points : array-like, shape (N, 2)
        Orbit points (N well above ``2 · harmonics + 1``), covering the whole curve.
    harmonics : int
        Number of Fourier harmonics K of the radius. The fit of a smooth (analytic) curve
        converges exponentially in K; raise K until ``rms_residual`` stops falling.
    center : array-like, optional
        Centre of the polar coordinates (default: the mean of the points), inside the
        curve so that every ray from it crosses the curve once.

    Returns
    -------
    InvariantCurve

    Raises
    ------
    ModelError
        Too few points for the number of harmonics, or an angular gap of more than a
        quarter turn (the points do not go around the centre).
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ModelError(f"points must have shape (N, 2), got {pts.shape}")
    if pts.shape[0] < 4 * harmonics + 2:
        raise ModelError(f"{pts.shape[0]} points are too few for {harmonics} harmonics; "
                         "give at least 4 per coefficient or lower harmonics")
    c = pts.mean(axis=0) if center is None else np.asarray(center, dtype=float)
    ang = _angles(pts, c)
    sorted_ang = np.sort(ang)
    widest = np.max(np.diff(np.concatenate([sorted_ang, [sorted_ang[0] + 2 * np.pi]])))
    if widest > np.pi / 2:
        raise ModelError(f"the points leave an angular gap of {widest:.2f} rad about the "
                         "centre: they do not go around it; give another centre or more "
                         "of the orbit")
    rho = np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1])
    X = _design(ang, harmonics)
    coef, *_ = np.linalg.lstsq(X, rho, rcond=None)
    res = rho - X @ coef
    return InvariantCurve(c, coef, int(harmonics), float(np.sqrt(np.mean(res ** 2))),
                          float(np.max(np.abs(res))))


def _fourier_design(psi, harmonics):
    return _design(2.0 * np.pi * np.asarray(psi, dtype=float), harmonics)


@dataclass(frozen=True)
class RotationCurve:
    """An invariant curve as a function of the rotation coordinate ``ψ`` (turns).

    Attributes
    ----------
    rho : float
        The rotation number the curve is conjugated with (turns per iterate).
    coefficients : ndarray, shape (2K + 1, n)
        Fourier coefficients of each state component, ``[a₀, a₁ … a_K, b₁ … b_K]``.
    harmonics : int
        K.
    rms_residual, max_residual : float
        Residual of the fit over all components (units of the state): how closely the
        orbit ``z_k`` equals ``z(kρ)``.
    """

    rho: float
    coefficients: np.ndarray
    harmonics: int
    rms_residual: float
    max_residual: float

    def state(self, psi) -> np.ndarray:
        """States of the curve at the phases ``psi`` (turns), shape (N, n)."""
        return _fourier_design(np.atleast_1d(psi), self.harmonics) @ self.coefficients

    def tangent(self, psi) -> np.ndarray:
        """d state / dψ (per turn) at the phases ``psi``, shape (N, n)."""
        K = self.harmonics
        k = np.arange(1, K + 1)
        a = 2.0 * np.pi * np.atleast_1d(np.asarray(psi, dtype=float))[:, None] * k
        w = 2.0 * np.pi * k
        return (-np.sin(a) * w) @ self.coefficients[1:K + 1] + (np.cos(a) * w) @ \
            self.coefficients[K + 1:]

    def phase_of(self, points, coordinates=(0, 1), *, samples: int = 20000) -> np.ndarray:
        """Rotation coordinate (turns, in [0, 1)) of points near the curve.

        Each point gets the phase of the curve point at the same polar angle about the
        curve's centroid in the plane of ``coordinates`` (linear interpolation between
        ``samples`` curve points): exact for points on the curve up to the interpolation
        error, and the phase of the radial projection for points near it.

        Raises
        ------
        ModelError
            If the curve is not star-shaped about its centroid in that plane (the polar
            angle is not monotone along it).
        """
        psi = np.arange(samples) / samples
        curve = self.state(psi)[:, list(coordinates)]
        c = curve.mean(axis=0)
        ang = np.unwrap(_angles(curve, c))
        turn = ang[-1] - ang[0]
        d = np.diff(ang) * np.sign(turn)
        if np.any(d <= 0):
            raise ModelError("the curve is not star-shaped about its centroid in this "
                             "plane: its polar angle is not monotone")
        q = _angles(np.asarray(points, dtype=float)[:, list(coordinates)], c)
        if turn < 0:
            ang, psi, q = -ang, psi, -q
        base = ang[0]
        q = base + np.mod(q - base, 2.0 * np.pi)
        ext_ang = np.concatenate([ang, [base + 2.0 * np.pi]])
        ext_psi = np.concatenate([psi, [1.0]])
        return np.mod(np.interp(q, ext_ang, ext_psi), 1.0)


def fit_rotation_curve(orbit, rho: float, *, harmonics: int = 40) -> RotationCurve:
    """Fit ``z_k = z(kρ mod 1)`` with a Fourier series ``z(ψ)``: the conjugacy to rotation.

    Parameters
    ----------
    orbit : array-like, shape (N, n)
        Successive iterates of the map on its invariant curve (full states allowed).
    rho : float
        Rotation number (turns per iterate), e.g. from :func:`rotation_number` in the sense
        in which the curve is traversed.
    harmonics : int
        Number of harmonics K (the conjugacy of an analytic map with a Diophantine
        rotation number is analytic: the fit converges exponentially in K).

    Returns
    -------
    RotationCurve

    Raises
    ------
    ModelError
        Too few iterates for the number of harmonics.

    Notes
    -----
    The residual is sensitive to the rotation number: an error ``Δρ`` shifts iterate ``k``
    by ``k Δρ``, so the residual grows like ``N |Δρ| |z'|``. Estimate ``ρ`` from at least
    as many iterates as are fitted.
    """
    z = np.asarray(orbit, dtype=float)
    if z.ndim != 2 or z.shape[0] < 4 * harmonics + 2:
        raise ModelError(f"need an orbit of shape (N, n) with N >= {4 * harmonics + 2}, "
                         f"got {z.shape}")
    psi = np.mod(np.arange(z.shape[0]) * float(rho), 1.0)
    X = _fourier_design(psi, harmonics)
    coef, *_ = np.linalg.lstsq(X, z, rcond=None)
    res = z - X @ coef
    return RotationCurve(float(rho), coef, int(harmonics),
                         float(np.sqrt(np.mean(res ** 2))), float(np.max(np.abs(res))))
