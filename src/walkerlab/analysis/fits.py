"""Small fits of measured sequences: power laws, straight lines, rates of settling, and how
close a number is to a rational.

Generic helpers for the numbers a study or a chapter reads off its results (an exponent of a
scaling law, the order of convergence of a finite-difference estimate, how fast iterates
settle onto a fixed point, whether a rotation number is locked). Every function checks its
input and raises :class:`walkerlab.errors.ModelError` with what to change (too few points,
values that a logarithm cannot take, mismatched lengths) instead of returning NaN or a numpy
warning.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..errors import ModelError

__all__ = ["PowerLawFit", "power_law_fit", "RationalApproximation", "closest_rational",
           "LineFit", "contraction_rate", "linear_fit", "settling_rate"]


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


# --- rates of settling from successive distances, straight lines (chapters 4-6) -------------

def _positive_sequence(values, what: str) -> np.ndarray:
    d = np.asarray(values, dtype=float)
    if d.ndim != 1:
        raise ModelError(f"{what} must be a one-dimensional sequence, got shape {d.shape}")
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        bad = int(np.flatnonzero(~np.isfinite(d) | (d <= 0))[0])
        raise ModelError(f"{what} must be finite and positive (a rate is fitted to their "
                         f"logarithm); entry {bad} is {d[bad]!r}")
    return d


def contraction_rate(distances, first: int, last: int) -> float:
    """Mean factor per step by which a sequence of distances changes between two entries.

    ``(d[last] / d[first]) ** (1 / (last - first))``: the geometric mean of the step-to-step
    ratios over the window. For the distances ``d_k = |z_k - z*|`` of an iteration
    converging to (or leaving) a fixed point along its dominant mode, this is the modulus of
    the dominant multiplier.

    Parameters
    ----------
    distances : array_like, shape (n,)
        Distances (any one unit) at steps ``0 .. n-1``; only the two entries used must be
        positive.
    first, last : int
        The window, ``0 <= first < last < n`` (negative indices are refused: the window's
        length is the number of steps).

    Returns
    -------
    float
        Factor per step (dimensionless): below 1 for a contraction, above 1 for growth.

    Raises
    ------
    ModelError
        If the window is empty or outside the sequence, or an end of it is not a finite
        positive number.

    Notes
    -----
    Two points only: the window should start after the transient of the faster modes and end
    before the distances reach the noise floor of the computation (or, for growth, leave the
    linear regime).
    """
    d = np.asarray(distances, dtype=float)
    if d.ndim != 1:
        raise ModelError(f"distances must be a one-dimensional sequence, got shape {d.shape}")
    if not (0 <= first < last < d.size):
        raise ModelError(f"the window must satisfy 0 <= first < last < {d.size} (the number "
                         f"of distances), got first={first}, last={last}")
    _positive_sequence(d[[first, last]], f"distances {first} and {last}")
    return float((d[last] / d[first]) ** (1 / (last - first)))


def settling_rate(distances, start: int = 0) -> float:
    """Factor per step of an exponentially settling sequence, by a least-squares line through
    its logarithm.

    Fits ``log d_k = log c + k log r`` for ``k >= start`` (``k`` the position in
    ``distances``) and returns ``r``. Applied to the stride-to-stride changes
    ``d_k = |x_{k+1} - x_k|`` of a settling gait, ``r`` is the modulus of its slowest mode.

    Parameters
    ----------
    distances : array_like, shape (n,)
        Positive distances (any one unit) at steps ``0 .. n-1``.
    start : int, optional
        First step fitted (skip the transient of the faster modes); default 0.

    Returns
    -------
    float
        Factor per step (dimensionless): below 1 when the sequence shrinks.

    Raises
    ------
    ModelError
        If fewer than two points are fitted, or a fitted distance is not finite and positive.

    Notes
    -----
    The fit weighs every step alike on the logarithmic scale; distances at the noise floor
    of the computation (where they stop shrinking) bias ``r`` towards 1, so end the sequence
    before it, or start late enough that one mode dominates.
    """
    d = np.asarray(distances, dtype=float)
    if d.ndim != 1:
        raise ModelError(f"distances must be a one-dimensional sequence, got shape {d.shape}")
    if start < 0:
        raise ModelError(f"start must be a step index >= 0, got {start}")
    k = np.arange(d.size)
    fitted = k >= start
    if fitted.sum() < 2:
        raise ModelError(f"a settling rate needs at least two distances from step {start} on; "
                         f"the sequence has {d.size}")
    logs = np.log(_positive_sequence(d[fitted], "distances"))
    return float(np.exp(np.polyfit(k[fitted], logs, 1)[0]))


class LineFit(NamedTuple):
    """A least-squares line ``y = slope * x + intercept`` (units: those of y per x, and y)."""

    slope: float
    intercept: float


def linear_fit(x, y) -> LineFit:
    """Least-squares straight line through points ``(x_i, y_i)``.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        The points, ``n >= 2``, with at least two distinct ``x``.

    Returns
    -------
    LineFit
        ``slope`` (units of y per unit of x) and ``intercept`` (units of y).

    Raises
    ------
    ModelError
        If the lengths differ, fewer than two points are given, a value is not finite, or
        every ``x`` is the same (the slope is then undefined).
    """
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if xs.ndim != 1 or xs.shape != ys.shape:
        raise ModelError(f"x and y must be one-dimensional and of one length, got shapes "
                         f"{xs.shape} and {ys.shape}")
    if xs.size < 2:
        raise ModelError(f"a line needs at least two points, got {xs.size}")
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
        raise ModelError("x and y must be finite")
    if np.all(xs == xs[0]):
        raise ModelError(f"every x is {xs[0]!r}: the slope of a line through them is undefined")
    slope, intercept = np.polyfit(xs, ys, 1)
    return LineFit(float(slope), float(intercept))
