"""Butcher tableaus of the explicit Runge–Kutta pairs, in one padded layout for the integrator.

The coefficients are read from scipy's published ``RK45`` (Dormand–Prince 5(4), with
Shampine's quartic dense output) and ``DOP853`` (Dormand–Prince 8(5,3), Hairer's 7th-degree
dense output with three extra stages) classes, so walkerlab and ``scipy.integrate.solve_ivp``
run exactly the same methods and the benchmarks compare like with like.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import DOP853, RK45

__all__ = ["Tableau", "TABLEAUS", "tableau"]

DENSE_QUARTIC = 0   # y(θ) = y0 + Σ_j Q_j θ^(j+1),  Q = h Kᵀ P
DENSE_DOP853 = 1    # Hairer's nested form with the F coefficients


@dataclass(frozen=True)
class Tableau:
    """An explicit RK pair in the integrator's layout.

    Attributes
    ----------
    name : str
        ``"dp5"`` or ``"dop853"``.
    A : ndarray, shape (n_total, n_total)
        Stage coefficients; row j combines stages 0..j-1. Stage ``n_stages`` is the
        first-same-as-last stage f(t+h, y_new); later rows are the dense-output stages.
    B : ndarray, shape (n_stages,)
    C : ndarray, shape (n_total,)
    E : ndarray, shape (n_stages + 1,)
        Error weights (DOP853: the 5th-order ones).
    E3 : ndarray, shape (n_stages + 1,)
        DOP853's 3rd-order error weights (zeros for dp5).
    dense : ndarray
        ``P`` (dp5) or ``D`` (dop853) of scipy.
    n_stages, n_extra, dense_kind, error_order : int
    """

    name: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    E: np.ndarray
    E3: np.ndarray
    dense: np.ndarray
    n_stages: int
    n_extra: int
    dense_kind: int
    error_order: int

    @property
    def n_total(self) -> int:
        return self.n_stages + 1 + self.n_extra

    def int_params(self) -> np.ndarray:
        """``[n_stages, n_extra, dense_kind, error_order]`` for the integrator."""
        return np.array([self.n_stages, self.n_extra, self.dense_kind, self.error_order],
                        dtype=np.int64)


def _dp5() -> Tableau:
    s = RK45.n_stages
    A = np.zeros((s + 1, s + 1))
    A[:s, : s - 1] = RK45.A
    A[s, :s] = RK45.B
    C = np.append(RK45.C, 1.0)
    return Tableau("dp5", A, RK45.B.copy(), C, RK45.E.copy(), np.zeros(s + 1),
                   np.ascontiguousarray(RK45.P), s, 0, DENSE_QUARTIC, RK45.error_estimator_order)


def _dop853() -> Tableau:
    s = DOP853.n_stages
    n_total = s + 1 + DOP853.A_EXTRA.shape[0]
    A = np.zeros((n_total, n_total))
    A[:s, :s] = DOP853.A
    A[s, :s] = DOP853.B
    A[s + 1:, :] = DOP853.A_EXTRA[:, :n_total]
    C = np.concatenate([DOP853.C, [1.0], DOP853.C_EXTRA])
    return Tableau("dop853", A, DOP853.B.copy(), C, DOP853.E5.copy(), DOP853.E3.copy(),
                   np.ascontiguousarray(DOP853.D), s, DOP853.A_EXTRA.shape[0], DENSE_DOP853,
                   DOP853.error_estimator_order)


TABLEAUS = {"dp5": _dp5(), "dop853": _dop853()}


def tableau(method: str) -> Tableau:
    """Return the tableau of ``method`` (``"dp5"`` or ``"dop853"``).

    Raises
    ------
    ValueError
        For an unknown method name.
    """
    try:
        return TABLEAUS[method]
    except KeyError:
        raise ValueError(f"unknown method {method!r}; choose one of {sorted(TABLEAUS)}") from None
