"""Small fits of measured sequences: power laws, and how close a number is to a rational.

Generic helpers for the numbers a study or a chapter reads off its results (an exponent of
a scaling law, the order of convergence of a finite-difference estimate, whether a rotation
number is locked). Every function checks its input and raises
:class:`walkerlab.errors.ModelError` with what to change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

__all__ = ["PowerLawFit", "power_law_fit", "RationalApproximation", "closest_rational"]


# ---- power laws and rational approximations (chapters 2 and 3) ------------------------------

@dataclass(frozen=True)
class PowerLawFit:
    """A power law ``y ≈ prefactor · x**exponent`` fitted in log–log coordinates.

    Attributes
    ----------
    exponent : float
        The slope of ``log y`` against ``log x`` (dimensionless).
    prefactor : float
        ``y`` at ``x = 1``, in the units of ``y`` per unit of ``x**exponent``.
    points : int
        How many ``(x, y)`` pairs were fitted.
    """

    exponent: float
    prefactor: float
    points: int

    def __call__(self, x) -> np.ndarray:
        """The fitted law at ``x`` (same units as the data)."""
        return self.prefactor * np.asarray(x, dtype=float) ** self.exponent


def power_law_fit(x, y) -> PowerLawFit:
    """Fit ``y = C x**k`` by linear least squares of ``log y`` on ``log x``.

    Parameters
    ----------
    x, y : array-like, shape (n,)
        Positive, finite samples (any units; ``C`` carries the units of ``y`` per unit of
        ``x**k``). At least two distinct ``x``.

    Returns
    -------
    PowerLawFit
        The exponent ``k`` and prefactor ``C``.

    Raises
    ------
    ModelError
        If the arrays differ in length, have fewer than two points or fewer than two distinct
        ``x``, or hold a value that is not finite and positive (a log fit cannot take zero,
        a negative number or NaN: fit ``|y|`` or drop the point first).

    Notes
    -----
    The least squares weigh every point's *relative* deviation alike (they are taken in
    log y), and the fit is over the points given: restrict them to the range where the
    law is expected to hold (for example the asymptotic range of a scaling law, or the
    steps where truncation rather than rounding dominates a finite-difference error).
    Two points give the exact line through them; a sequence that is not a power law
    still returns a fit, so judge the exponent on a range chosen beforehand.
    """
    xa = np.asarray(x, dtype=float).ravel()
    ya = np.asarray(y, dtype=float).ravel()
    if xa.size != ya.size:
        raise ModelError(f"power_law_fit needs as many x as y values, got {xa.size} and "
                         f"{ya.size}")
    if xa.size < 2:
        raise ModelError(f"power_law_fit needs at least two points, got {xa.size}")
    for name, a in (("x", xa), ("y", ya)):
        bad = ~(np.isfinite(a) & (a > 0))
        if bad.any():
            raise ModelError(f"power_law_fit fits logarithms: every {name} must be finite and "
                             f"positive, got {a[bad][:3].tolist()} at positions "
                             f"{np.flatnonzero(bad)[:3].tolist()}")
    if np.unique(xa).size < 2:
        raise ModelError("power_law_fit needs at least two distinct x values")
    k, logc = np.polyfit(np.log(xa), np.log(ya), 1)
    return PowerLawFit(float(k), float(np.exp(logc)), int(xa.size))


@dataclass(frozen=True)
class RationalApproximation:
    """The rational ``p/q`` closest to a number among denominators up to a bound.

    Attributes
    ----------
    p, q : int
        Numerator and denominator (``q >= 1``; the first ``q`` reached on a tie).
    gap : float
        ``|x − p/q|``, in the units of ``x``.
    badness : float
        ``min over q' <= max_denominator of q'^2 |x − round(q' x)/q'|``: of order one or
        more for a badly approximable number (such as the golden mean, about 0.38), small
        when some denominator in range nearly fits.
    """

    p: int
    q: int
    gap: float
    badness: float


def closest_rational(x: float, max_denominator: int) -> RationalApproximation:
    """The closest rational to ``x`` with denominator at most ``max_denominator``.

    Every denominator ``q = 1, ..., max_denominator`` is tried with the nearest numerator
    ``round(q x)`` (exhaustive, so exact for any bound of a few thousand).

    Parameters
    ----------
    x : float
        The number, e.g. a rotation number in turns per period.
    max_denominator : int
        Largest denominator tried (at least 1).

    Returns
    -------
    RationalApproximation

    Raises
    ------
    ModelError
        If ``x`` is not finite or ``max_denominator`` is not an integer of at least 1.

    Notes
    -----
    A gap far above the accuracy of ``x`` says ``x`` is not locked to any ``p/q`` in
    range; it does not prove ``x`` irrational (every finite-precision number is rational).
    """
    if not np.isfinite(x):
        raise ModelError(f"closest_rational needs a finite number, got {x!r}")
    if isinstance(max_denominator, bool) or int(max_denominator) != max_denominator \
            or max_denominator < 1:
        raise ModelError(f"closest_rational needs an integer max_denominator >= 1, got "
                         f"{max_denominator!r}")
    q = np.arange(1, int(max_denominator) + 1)
    p = np.round(q * x)
    gaps = np.abs(x - p / q)
    k = int(np.argmin(gaps))
    return RationalApproximation(int(p[k]), int(q[k]), float(gaps[k]),
                                 float(np.min(q * q * gaps)))
