"""Lyapunov spectra of hybrid flows and of maps (QR method; saltation at events).

For a hybrid flow, ``k`` tangent vectors are integrated with the variational equations; at
every event they are multiplied by the saltation matrix (the tangent dynamics of a
nonsmooth flow, Müller 1995). Every ``interval`` time units the tangent matrix is
re-orthonormalised by a QR factorisation and the logarithms of ``|diag R|`` are accumulated;
the exponents are their sums divided by the elapsed time. For a map, the Jacobian of each
iterate plays the role of the tangent flow, and the exponents are per iterate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..hybrid.integrate import integrate
from ..hybrid.system import HybridSystem
from .maps import Map

__all__ = ["LyapunovSpectrum", "lyapunov_spectrum", "lyapunov_spectrum_map"]


@dataclass(frozen=True)
class LyapunovSpectrum:
    """Lyapunov exponents with their convergence history.

    Attributes
    ----------
    exponents : ndarray
        Sorted in decreasing order; per unit time (flows) or per iterate (maps).
    history : ndarray, shape (samples, k)
        Running estimates after each renormalisation.
    times : ndarray
        Elapsed time (flows) or iterates (maps) of each history row.
    state : ndarray
        Final state (to continue a computation).
    s : ndarray or None
        Final discrete state (flows).
    per : str
        ``"time"`` or ``"iterate"``.
    """

    exponents: np.ndarray
    history: np.ndarray
    times: np.ndarray
    state: np.ndarray
    s: np.ndarray | None
    per: str

    def spread(self, last_fraction: float = 0.5) -> np.ndarray:
        """Range (max − min) of each running estimate over the last part of the run: a
        rough error bar, in the order of :attr:`exponents` (decreasing)."""
        tail = self.history[int(len(self.history) * (1 - last_fraction)):]
        order = np.argsort(self.history[-1], kind="stable")[::-1]
        return (tail.max(axis=0) - tail.min(axis=0))[order]


def lyapunov_spectrum(system: HybridSystem, x0, *, s0=None, p=None, k: int | None = None,
                      interval: float = 1.0, duration: float = 100.0, transient: float = 0.0,
                      integrator: dict | None = None) -> LyapunovSpectrum:
    """Lyapunov spectrum of a hybrid flow.

    Parameters
    ----------
    system : HybridSystem
    x0 : array-like or mapping
        Initial state (on or near the attractor; see ``transient``).
    s0, p : optional
        Initial discrete state and parameters.
    k : int, optional
        Number of exponents (default: all ``n``).
    interval : float
        Time between re-orthonormalisations.
    duration : float
        Averaging time after the transient.
    transient : float
        Time integrated first, without averaging.
    integrator : dict, optional
        Options for :func:`walkerlab.integrate`.

    Returns
    -------
    LyapunovSpectrum
        Exponents per unit time; for an autonomous flow one of them is ≈ 0 (the flow
        direction), which is a check of the computation.
    """
    opts = dict(save_steps=False, **(integrator or {}))
    n = system.n
    k = n if k is None else int(k)
    if not 1 <= k <= n:
        raise ModelError(f"k must be between 1 and {n}, got {k}")
    if interval <= 0 or duration <= 0:
        raise ModelError("interval and duration must be positive")
    x = system.state_vector(x0)
    s = system.discrete_vector(s0)
    t = 0.0
    armed = None
    if transient > 0:
        tr = integrate(system, x, (0.0, transient), s0=s, p=p, **opts)
        x, s, t, armed = tr.x, tr.s, tr.t, tr.armed
    Q = np.eye(n)[:, :k]
    sums = np.zeros(k)
    n_int = int(np.ceil(duration / interval))
    history = np.empty((n_int, k))
    times = np.empty(n_int)
    for j in range(n_int):
        tr = integrate(system, x, (t, t + interval), s0=s, p=p, tangent=Q, armed=armed, **opts)
        x, s, t, armed = tr.x, tr.s, tr.t, tr.armed
        Q, R = np.linalg.qr(tr.stm)
        d = np.diag(R)
        sums += np.log(np.abs(d))
        Q = Q * np.sign(d)
        history[j] = sums / ((j + 1) * interval)
        times[j] = (j + 1) * interval
    return LyapunovSpectrum(np.sort(history[-1])[::-1], history, times, x, s, "time")


def lyapunov_spectrum_map(fmap: Map, z0, *, p=None, k: int | None = None, iterations: int = 1000,
                          transient: int = 0) -> LyapunovSpectrum:
    """Lyapunov spectrum of a map (per iterate).

    Parameters
    ----------
    fmap : Map
        A DiscreteMap, a PoincareMap (whose Jacobian comes with saltation matrices), ...
    z0 : array-like
    p : optional
        Parameters.
    k : int, optional
        Number of exponents (default: all).
    iterations : int
        Iterates averaged after the transient.
    transient : int
        Iterates discarded first.

    Returns
    -------
    LyapunovSpectrum
    """
    pv = fmap.parameter_vector(p)
    z = np.array(z0, dtype=np.float64)
    for _ in range(transient):
        z = fmap.evaluate(z, pv).image
    k = fmap.dim if k is None else int(k)
    Q = np.eye(fmap.dim)[:, :k]
    sums = np.zeros(k)
    history = np.empty((iterations, k))
    for j in range(iterations):
        ev = fmap.evaluate(z, pv, jacobian=True)
        Q, R = np.linalg.qr(ev.jacobian @ Q)
        d = np.diag(R)
        sums += np.log(np.abs(d))
        Q = Q * np.sign(d)
        z = ev.image
        history[j] = sums / (j + 1)
    return LyapunovSpectrum(np.sort(history[-1])[::-1], history,
                            np.arange(1, iterations + 1, dtype=float), z, None, "iterate")
