"""Maps with known centre manifolds, for the normal-form chapter and its tests.

- :func:`thesis_example2`: Example 2 of the thesis (after Guckenheimer & Holmes), eqs
  2.50–2.51, with centre manifold ``y = x²/(μ − 1) + O(x⁴)`` and reduced map
  ``x' = x + x³/(μ − 1) + O(x⁴)`` (eqs 2.58–2.59);
- :func:`conjugated_example2`: the same map seen through a nonlinear change of coordinates
  tangent to the identity, which keeps the reduced map's ``g₂ = 0`` and ``g₃ = 1/(μ − 1)``
  but makes the map non-polynomial (so finite differences have a truncation error).
"""

from __future__ import annotations

import numpy as np

from ..analysis.maps import DiscreteMap

__all__ = ["thesis_example2", "conjugated_example2"]


def thesis_example2(mu: float = 0.5) -> DiscreteMap:
    """``x' = x + x y``, ``y' = μ y − x²`` (thesis eqs 2.50–2.51), parameter ``mu`` (0 < μ < 1
    for the thesis' case); fixed point at the origin with multipliers 1 and μ."""
    return DiscreteMap(lambda z, p: np.array([z[0] + z[0] * z[1], p[0] * z[1] - z[0] ** 2]),
                       2, {"mu": mu}, name="thesis example 2")


def conjugated_example2(mu: float = 0.5, a: float = 0.5, b: float = 0.3) -> DiscreteMap:
    """Example 2 conjugated by ``Ψ = S₂ ∘ S₁`` with ``S₁(x, y) = (x, y + b(1 − cos x))`` and
    ``S₂(x, y) = (x + a sin²y, y)``: ``Ψ ∘ F ∘ Ψ⁻¹`` (both shears have explicit inverses,
    and ``DΨ(0) = I``)."""
    def psi(z):
        x, y = z[0], z[1] + b * (1 - np.cos(z[0]))
        return np.array([x + a * np.sin(y) ** 2, y])

    def psi_inv(z):
        x, y = z[0] - a * np.sin(z[1]) ** 2, z[1]
        return np.array([x, y - b * (1 - np.cos(x))])

    def step(z, p):
        x, y = psi_inv(z)
        return psi(np.array([x + x * y, p[0] * y - x ** 2]))
    return DiscreteMap(step, 2, {"mu": mu}, name="conjugated example 2")
