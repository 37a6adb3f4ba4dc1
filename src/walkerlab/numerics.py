"""Small numerical helpers shared by the library (finite differences)."""

from __future__ import annotations

from typing import Callable

import numpy as np

from .errors import ModelError

__all__ = ["FD_REL", "broyden_update", "central_difference"]

#: Relative step of central differences: the cube root of machine epsilon, which balances
#: truncation (O(h²)) against rounding (O(ε/h)) errors; about 1e-10 relative accuracy. The
#: engine's compiled finite differences use the same number (``engine/fd.py`` holds a copy).
FD_REL = float(np.cbrt(np.finfo(float).eps))


def broyden_update(J: np.ndarray, dx: np.ndarray, df: np.ndarray) -> np.ndarray:
    """Broyden's ("good") rank-one update of a Jacobian estimate: the ``J'`` nearest to ``J``
    (Frobenius norm) with ``J' dx = df``, for a step ``dx`` that changed the function by
    ``df``. Returns a new array."""
    return J + np.outer(df - J @ dx, dx) / (dx @ dx)


def central_difference(fun: Callable[[np.ndarray], np.ndarray], v, *,
                       rel: float = FD_REL) -> np.ndarray:
    """Jacobian of ``fun`` at ``v`` by central differences.

    Parameters
    ----------
    fun : callable
        Maps an array of shape (k,) to an array of shape (m,) (a scalar counts as (1,)).
    v : array-like, shape (k,)
    rel : float
        Relative step (default :data:`FD_REL`, right when ``fun`` is accurate to rounding).
        A function computed to a tolerance ``δ`` with curvature ``c`` wants about
        ``(δ/c)^(1/3)``: smaller for a strongly curved map integrated tightly.

    Returns
    -------
    ndarray, shape (m, k)
        Step ``rel · max(|v_j|, 1)`` per column, rounded to a representable difference.
    """
    if not rel > 0.0:
        raise ModelError(f"the relative step must be positive, got {rel}")
    v = np.asarray(v, dtype=np.float64)
    w = v.copy()
    cols = []
    for j in range(v.size):
        step = rel * max(abs(v[j]), 1.0)
        step = (v[j] + step) - v[j]
        w[j] = v[j] + step
        fp = np.atleast_1d(np.asarray(fun(w), dtype=np.float64)).copy()
        w[j] = v[j] - step
        fm = np.atleast_1d(np.asarray(fun(w), dtype=np.float64))
        w[j] = v[j]
        cols.append((fp - fm) / (2.0 * step))
    if not cols:
        return np.zeros((np.atleast_1d(fun(v)).size, 0))
    return np.stack(cols, axis=1)
