"""Small fits of measured sequences: power laws, rates, exponents.

Each function checks its input and raises :class:`walkerlab.errors.ModelError` for data it
cannot fit (too few points, values a logarithm cannot take), so that a caller never gets a
silent NaN from a fit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walkerlab.errors import ModelError

__all__ = ["PowerLaw", "power_law_fit"]


# ---------------------------------------------------------------------------------------------
# Power laws (chapter 1: the fold's distance from the pitchfork against the asymmetry)
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PowerLaw:
    """A fitted power law ``y = prefactor · x ** exponent``.

    Attributes
    ----------
    exponent : float
        The slope of ``log y`` against ``log x`` (dimensionless).
    prefactor : float
        ``y`` at ``x = 1``, in the units of ``y`` divided by those of ``x`` to the power
        ``exponent``.
    rms_log_residual : float
        Root mean square of ``log y - log(prefactor · x ** exponent)`` over the points
        (natural logarithm; 0 for two points, which the line always passes through).
    points : int
        The number of points fitted.
    """

    exponent: float
    prefactor: float
    rms_log_residual: float
    points: int

    def __call__(self, x):
        """The law at ``x`` (scalar or array, in the units of the fitted ``x``)."""
        return self.prefactor * np.asarray(x, dtype=float) ** self.exponent


def power_law_fit(x, y) -> PowerLaw:
    """Fit ``y = c · x ** p`` by least squares on ``log y`` against ``log x``.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        The measured pairs, every value finite and positive (any units: the exponent does
        not depend on them, the prefactor does).

    Returns
    -------
    PowerLaw
        Exponent ``p``, prefactor ``c``, the rms residual in ``log y`` and the number of
        points.

    Raises
    ------
    ModelError
        If ``x`` and ``y`` differ in length, there are fewer than two points, a value is not
        finite or not positive (the fit is in logarithms), or all ``x`` are equal (no slope).

    Notes
    -----
    With two points this is the exponent through them, ``log(y1/y0) / log(x1/x0)``. The
    fit weighs every point's *relative* error equally; it says nothing about whether a power
    law holds beyond the measured range. Look at ``rms_log_residual`` (with three points or
    more) before trusting the exponent.

    Examples
    --------
    >>> fit = power_law_fit([1e-7, 1e-6], [2e-6, 2e-6 * 10 ** (2 / 3)])
    >>> round(fit.exponent, 6)
    0.666667
    """
    xs = np.asarray(x, dtype=float).ravel()
    ys = np.asarray(y, dtype=float).ravel()
    if xs.size != ys.size:
        raise ModelError(f"power_law_fit needs as many x as y values, got {xs.size} and "
                         f"{ys.size}")
    if xs.size < 2:
        raise ModelError(f"power_law_fit needs at least two points, got {xs.size}")
    for name, v in (("x", xs), ("y", ys)):
        bad = ~np.isfinite(v) | (v <= 0)
        if bad.any():
            raise ModelError(f"power_law_fit fits logarithms: every {name} must be finite and "
                             f"positive, got {v[bad][:3].tolist()}")
    lx, ly = np.log(xs), np.log(ys)
    if np.ptp(lx) == 0:
        raise ModelError("power_law_fit needs at least two different x values")
    exponent, intercept = np.polyfit(lx, ly, 1)
    residual = ly - (intercept + exponent * lx)
    return PowerLaw(float(exponent), float(np.exp(intercept)),
                    float(np.sqrt(np.mean(residual ** 2))), int(xs.size))
