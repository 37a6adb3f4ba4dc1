"""The extended 2D walker's return map in coordinates that stay regular as the feet widen.

:class:`FootWidthMap` is the map of the paper-2 chapter (normal forms near infinite foot
width): the stride map or half map of :func:`walkerlab.walkers.gaits.stride_map` with the inverse
foot half-width and a foot asymmetry as its parameters.
"""

from __future__ import annotations

import numpy as np

from ..analysis.maps import Map, MapEvaluation
from ..errors import ModelError
from .gaits import stride_map

__all__ = ["FootWidthMap"]


class FootWidthMap(Map):
    """The stride map (or half map) of an extended 2D walker in coordinates that stay regular
    as its feet widen, with the inverse foot half-width and a foot asymmetry as parameters.

    The walker's own map state holds each foot point's ground anchor, which for a foot at
    half-width ``w`` sits ``±w`` from the leg: a heading change ``ψ`` moves it by ``≈ wψ``,
    so in those coordinates the map has no limit as ``w → ∞``. Here

    * the swing (left) foot's anchors, which the map does not depend on (they are reset at
      its touchdown), are left out (held at ``reference``);
    * the stance (right) foot's anchors are replaced by the tangential spring stretches
      ``s = a − (r_point − r_hip)`` (ground plane, m), of the order of force / stiffness;
    * the parameters are ``inverse_foot_half_width`` ``ε = 1/w`` (1/m) and ``asymmetry``
      ``μ`` (m), a lateral shift of both contact points of the left foot (in its shank
      frame), which breaks the left-right mirror symmetry and the sagittal reflection.

    All other coordinates are those of :func:`stride_map`. The Jacobian (when requested) is
    taken by central differences of this map.

    Parameters
    ----------
    walker : WalkerSystem
        An extended 2D walker (:func:`~walkerlab.walkers.model.extended_2d_walker`: zero hip
        width, two points per foot).
    reference : array-like
        Full walker state supplying the coordinates that are not map coordinates.
    symmetric : bool
        The half map with the mirror (only meaningful for ``asymmetry = 0``) or the stride map.
    inverse_foot_half_width : float, optional
        Default ``ε`` (default: the walker's own foot half-width).
    t_max : float
        Longest allowed stride (s).
    integrator : mapping, optional
        Integrator options, on top of the walker's own defaults (tolerances and the chatter
        stop, :data:`~walkerlab.walkers.model.WALKER_TOLERANCES`).
    """

    def __init__(self, walker, reference, *, symmetric: bool = True,
                 inverse_foot_half_width: float | None = None, t_max: float = 4.0,
                 integrator: dict | None = None):
        if walker.points_per_foot != 2 or walker.variant != "3d" or \
                walker.parameter_vector()[walker.parameter_index("hip_half_width")] != 0.0:
            raise ModelError("FootWidthMap needs an extended 2D walker (zero hip width, two "
                             "points per foot): use walkerlab.walkers.extended_2d_walker")
        self.walker = walker
        self.inner = stride_map(walker, symmetric=symmetric, reference=reference, t_max=t_max,
                                integrator=integrator)
        swing = {walker.anchor_index("L", j) + c for j in range(2) for c in range(2)}
        self.stance = [walker.anchor_index("R", j) for j in range(2)]
        self.full_index = np.array([i for i in self.inner.free if i not in swing])
        self.dim = self.full_index.size
        self._stretch = {i: k for k, i in enumerate(self.full_index)
                         if any(a <= i < a + 2 for a in self.stance)}
        self.coordinate_names = tuple(
            ("s" + walker.states[i][1:]) if i in self._stretch else walker.states[i]
            for i in self.full_index)
        self.parameter_names = ("inverse_foot_half_width", "asymmetry")
        w0 = walker.parameter_vector()[walker.parameter_index("foot_L0_y")]
        eps0 = 1.0 / w0 if inverse_foot_half_width is None else float(inverse_foot_half_width)
        self._defaults = np.array([eps0, 0.0])
        self.shift = np.zeros(self.dim)
        self.symmetric = symmetric

    def default_parameters(self) -> np.ndarray:
        return self._defaults.copy()

    def walker_parameters(self, p) -> np.ndarray:
        """The walker's parameter vector for ``p = (ε, μ)``.

        Raises
        ------
        ModelError
            If ``ε <= 0`` (infinitely wide or inside-out feet cannot be simulated).
        """
        eps, mu = float(p[0]), float(p[1])
        if not eps > 0:
            raise ModelError(f"inverse_foot_half_width must be > 0 (got {eps:g}); the limit of "
                             "infinitely wide feet is singular and cannot be simulated")
        w = 1.0 / eps
        pv = self.inner.default_parameters()
        wk = self.walker
        for name, y in (("foot_L0_y", w + mu), ("foot_L1_y", -w + mu), ("foot_R0_y", -w),
                        ("foot_R1_y", w)):
            pv[wk.parameter_index(name)] = y
        return pv

    def _hip_relative_points(self, x, pv) -> np.ndarray:
        feet = self.walker.skeleton(x, pv)["feet_R"]
        hip = np.array([x[self.walker.q_index(1)], x[self.walker.q_index(2)]])
        return feet[:, :2] - hip

    def full_state(self, z, p=None) -> np.ndarray:
        """The walker state for map coordinates ``z`` at parameters ``p = (ε, μ)``."""
        pv = self.walker_parameters(self.parameter_vector(p))
        x = self.inner.reference.copy()
        x[self.full_index] = z
        rel = self._hip_relative_points(x, pv)
        for j, a in enumerate(self.stance):
            x[a:a + 2] = rel[j] + x[a:a + 2]          # stretch -> anchor
        return x

    def coordinates_of(self, x, p=None) -> np.ndarray:
        """Map coordinates of a walker state just after ``left_swing`` (inverse of
        :meth:`full_state`)."""
        pv = self.walker_parameters(self.parameter_vector(p))
        x = np.asarray(x, dtype=float).copy()
        rel = self._hip_relative_points(x, pv)
        for j, a in enumerate(self.stance):
            x[a:a + 2] = x[a:a + 2] - rel[j]          # anchor -> stretch
        return x[self.full_index]

    def sagittal_reflection(self) -> np.ndarray:
        """The reflection ``y → −y`` of the walker without exchanging its legs, in map
        coordinates (the two points of the stance foot change places). It is a symmetry
        of the map when ``asymmetry = 0``; at a planar gait it splits the Jacobian into a
        planar block (+1 eigenspace of this matrix) and a lateral block (−1 eigenspace:
        roll, heading, lateral motion), whose multipliers are the lateral ones."""
        wk = self.walker
        n = wk.n
        R = np.zeros((n, n))
        flip = {2, 4, 5}
        for k in wk.free:
            sgn = -1.0 if k in flip else 1.0
            for off in (0, wk.nq):
                R[off + wk.q_index(k), off + wk.q_index(k)] = sgn
        for side in "LR":
            a, b = wk.anchor_index(side, 0), wk.anchor_index(side, 1)
            R[b, a], R[b + 1, a + 1], R[a, b], R[a + 1, b + 1] = 1.0, -1.0, 1.0, -1.0
        return R[np.ix_(self.full_index, self.full_index)]

    def _evaluate(self, z, p, jacobian, params):
        pv = self.walker_parameters(p)
        x0 = self.full_state(z, p)
        ev = self.inner.evaluate(x0[self.inner.free], pv)
        image = self.coordinates_of(ev.extra["x"], p)
        A = self._fd_jacobian(z, p) if jacobian else None
        B = self._fd_param_jacobian(z, p, params) if params else None
        return MapEvaluation(np.asarray(z, dtype=float), image, A, B, p, ev.extra)

    def __repr__(self) -> str:
        kind = "half map" if self.symmetric else "stride map"
        return f"FootWidthMap({self.walker.name!r}, {kind}, dim={self.dim})"
