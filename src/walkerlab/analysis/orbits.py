"""Periodic orbits: Newton shooting on a map, Floquet multipliers, stability.

A periodic orbit of a hybrid flow is a fixed point of its Poincaré map (period-n: of the
n-th iterate). :func:`find_periodic_orbit` solves ``F(z) − z − shift = 0`` by Newton's
method with the Jacobian ``∂F − I`` (thesis eq. 2.36 prints ``∂F⁻¹ F``, a slip: the
fixed-point residual is ``F(z) − z``) and a backtracking line search.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConvergenceError, ModelError, SectionError, ZenoError
from ..numerics import broyden_update
from ..validation import is_count
from .maps import Map, MapEvaluation

__all__ = ["PeriodicOrbit", "find_periodic_orbit", "multipliers_of"]


def multipliers_of(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A`` sorted by decreasing modulus (ties: by angle), and eigenvectors.

    The eigenvalues are always of complex dtype, also when all are real (``numpy.linalg.eig``
    returns real ones then), so that stored multipliers have one form (``[re, im]`` pairs,
    :func:`walkerlab.io.stored_complex`). The eigenvectors are as ``eig`` returns them."""
    vals, vecs = np.linalg.eig(A)
    order = np.lexsort((np.angle(vals), -np.round(np.abs(vals), 12)))
    return vals[order].astype(complex), vecs[:, order]


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit as a fixed point of a map.

    Attributes
    ----------
    map : Map
        The map (its ``period`` is the number of section crossings per iterate).
    z : ndarray
        The fixed point, in map coordinates.
    p : ndarray
        Full parameter vector.
    jacobian : ndarray
        ∂F/∂z at the fixed point (the Poincaré-map Jacobian).
    multipliers : ndarray
        Nontrivial Floquet multipliers, eigenvalues of ``jacobian``, by decreasing modulus.
        For a Poincaré map one of them is the (numerically) zero multiplier that the
        projection onto the section gives the flow direction.
    eigenvectors : ndarray
        Columns matching ``multipliers``.
    residual : float
        ``max|F(z) − z − shift|`` at the solution.
    iterations : int
    history : list of dict
        Newton iterations: residual and step norms.
    evaluation : MapEvaluation
        The map evaluated at the solution (for a Poincaré map its ``extra`` holds the orbit's
        trajectory, return time, full state, discrete state and monodromy).
    trivial_multiplier : complex or None
        For a Poincaré map: the multiplier of the full monodromy matrix along the flow
        (exactly 1 in theory; its distance from 1 measures the accuracy of the sensitivities).
    """

    map: Map
    z: np.ndarray
    p: np.ndarray
    jacobian: np.ndarray
    multipliers: np.ndarray
    eigenvectors: np.ndarray
    residual: float
    iterations: int
    history: list = field(repr=False)
    evaluation: MapEvaluation = field(repr=False)
    trivial_multiplier: complex | None = None

    @property
    def spectral_radius(self) -> float:
        """Largest modulus of the multipliers."""
        return float(np.max(np.abs(self.multipliers))) if self.multipliers.size else 0.0

    @property
    def stable(self) -> bool:
        """All multipliers strictly inside the unit circle."""
        return self.spectral_radius < 1.0

    @property
    def n_unstable(self) -> int:
        """Number of multipliers outside the unit circle."""
        return int(np.sum(np.abs(self.multipliers) > 1.0))

    @property
    def time(self) -> float | None:
        """Return time of the orbit (Poincaré maps), i.e. its period in time."""
        return self.evaluation.extra.get("time")

    @property
    def trajectory(self):
        """The orbit's trajectory over one map iterate (Poincaré maps)."""
        return self.evaluation.extra.get("trajectory")

    @property
    def x(self) -> np.ndarray | None:
        """Full state on the section (Poincaré maps)."""
        return getattr(self.map, "full_state", lambda z: None)(self.z)

    def parameter(self, name: str) -> float:
        """Value of a parameter at this orbit."""
        return float(self.p[self.map.parameter_index(name)])

    def summary(self) -> str:
        """One line: time, spectral radius and stability."""
        t = f"T = {self.time:.6g}, " if self.time is not None else ""
        return (f"{t}|mu|max = {self.spectral_radius:.6g} "
                f"({'stable' if self.stable else f'{self.n_unstable} unstable'}), "
                f"residual {self.residual:.1e} after {self.iterations} Newton steps")


def _trivial(ev: MapEvaluation):
    M = ev.extra.get("reduced_monodromy")
    fdir = ev.extra.get("flow_direction")
    if M is None or fdir is None or not np.any(fdir):
        return None
    vals, vecs = np.linalg.eig(M)
    u = fdir / np.linalg.norm(fdir)
    align = np.abs(vecs.conj().T @ u) / np.linalg.norm(vecs, axis=0)
    return complex(vals[int(np.argmax(align))])


def orbit_from_evaluation(fmap: Map, ev: MapEvaluation, residual: float, iterations: int,
                          history: list) -> PeriodicOrbit:
    """Build a :class:`PeriodicOrbit` from an evaluation (with Jacobian) at a fixed point."""
    mult, vecs = multipliers_of(ev.jacobian)
    return PeriodicOrbit(fmap, ev.z.copy(), ev.p.copy(), ev.jacobian, mult, vecs, residual,
                         iterations, history, ev, _trivial(ev))


def find_periodic_orbit(fmap: Map, z0, p=None, *, tol: float = 1e-10, max_iter: int = 40,
                        method: str = "analytic", min_damping: float = 1.0 / 64,
                        quasi_newton: bool = True, verbose: bool = False) -> PeriodicOrbit:
    """Find a fixed point of ``fmap`` (a periodic orbit) by damped Newton iteration.

    Parameters
    ----------
    fmap : Map
        A PoincareMap (use ``period`` for period-n orbits) or any other map.
    z0 : array-like
        Initial guess, in map coordinates.
    p : mapping or array-like, optional
        Parameters.
    tol : float
        Converged when ``max|F(z) − z − shift| < tol``.
    max_iter : int
        Newton iterations (each is one step, however many damped trials it takes).
    method : {"analytic", "fd"}
        Jacobians from the variational equations with saltation, or by central differences.
    min_damping : float
        Smallest line-search step fraction before giving up.
    quasi_newton : bool
        Compute the Jacobian in full (a sensitivity integration) only at the start, where a
        step with the updated Jacobian fails to reduce the residual, and at the solution
        (for the multipliers); in between, refine it by Broyden's rank-one updates, so that most
        iterations cost one plain map evaluation. ``False``: a full Jacobian at every trial
        point (classic damped Newton). Both converge to the same orbit within ``tol``.
    verbose : bool
        Print each iteration.

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    ConvergenceError
        No convergence in ``max_iter`` steps, a singular Jacobian (∂F − I: a multiplier at
        +1, i.e. a fold or branch point), or every damped step failing (the orbit leaves
        the section's domain, or its motion ends in a Zeno sequence such as a walker's
        collapse). The iteration history is attached as ``error.history``.
    ModelError
        For a ``tol`` that is not positive, a ``max_iter`` below 1, or a guess or parameters
        the map refuses (wrong size, not finite).
    """
    if not (np.isfinite(tol) and tol > 0):
        raise ModelError(f"tol must be a positive number (map coordinates' units), got {tol!r}")
    if not is_count(max_iter):
        raise ModelError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    z = np.array(z0, dtype=np.float64).ravel()
    pv = fmap.parameter_vector(p)
    eye = np.eye(fmap.dim)
    history: list[dict] = []
    # a point from which the map does not return: its motion leaves the section's domain, or
    # it ends in a Zeno sequence (for a walker map, the chatter stop of a collapse)
    no_return = (SectionError, ZenoError)

    def full_at(v):
        ev = fmap.evaluate(v, pv, jacobian=True, method=method)
        return ev, ev.image - v - fmap.shift

    def residual_at(v):
        if not quasi_newton:
            return full_at(v)
        return None, fmap.evaluate(v, pv).image - v - fmap.shift

    try:
        ev, r = full_at(z)
    except no_return as exc:
        raise ConvergenceError(f"the initial guess does not return to the section: {exc}",
                               history) from exc
    J = ev.jacobian - eye
    fresh = True                                  # J was computed in full at z
    k = 0
    while True:
        rnorm = float(np.max(np.abs(r)))
        if not history or history[-1]["iteration"] != k:
            history.append(dict(iteration=k, residual=rnorm))
        if verbose:
            print(f"newton {k}: |F(z) - z| = {rnorm:.3e}")
        if rnorm < tol:
            if ev is None:
                ev, r = full_at(z)                # the multipliers need the full Jacobian
            return orbit_from_evaluation(fmap, ev, float(np.max(np.abs(r))), k, history)
        if k == max_iter:
            break
        try:
            dz = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError as exc:
            raise ConvergenceError("Newton matrix ∂F − I is singular (a multiplier at +1: a "
                                   "fold or branch point); continue in a parameter instead",
                                   history) from exc
        lam = 1.0
        while True:
            try:
                ev_new, r_new = residual_at(z + lam * dz)
                accepted = bool(np.max(np.abs(r_new)) < (1.0 - 0.25 * lam) * rnorm)
            except no_return:
                if lam <= min_damping and fresh:
                    raise ConvergenceError(f"every damped Newton step from iteration {k} left "
                                           "the section's domain", history) from None
                accepted = False
            if accepted or not fresh or lam <= min_damping:
                break
            lam *= 0.5
        if not accepted and not fresh:
            ev, r = full_at(z)                    # the updated Jacobian failed: refresh it
            J, fresh = ev.jacobian - eye, True
            continue
        history[-1].update(step=float(np.max(np.abs(lam * dz))), damping=lam)
        step = lam * dz
        if ev_new is None:                        # Broyden's ("good") rank-one update
            J = broyden_update(J, step, r_new - r)
            fresh = False
        else:
            J, fresh = ev_new.jacobian - eye, True
        z = z + step
        ev, r = ev_new, r_new
        k += 1
    raise ConvergenceError(f"Newton did not converge in {max_iter} iterations (last residual "
                           f"{history[-1]['residual']:.3e}); improve the initial guess",
                           history)
