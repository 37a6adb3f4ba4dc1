"""Maps: the common interface of the analysis layer, and maps given by formulas.

Everything the analysis layer does — fixed points, continuation, bifurcations, Lyapunov
exponents — works on a *map* ``z ↦ F(z, p)``. A :class:`~walkerlab.PoincareMap` of a
hybrid flow is one; a :class:`DiscreteMap` (a circle map, a square-root normal-form map) is
another. A map implements :meth:`Map.evaluate`.
"""

from __future__ import annotations

import abc

from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from ..errors import ModelError
from ..numerics import FD_REL, central_difference

__all__ = ["MapEvaluation", "Map", "DiscreteMap"]



@dataclass(frozen=True)
class MapEvaluation:
    """One evaluation of a map.

    Attributes
    ----------
    z : ndarray
        The point the map was evaluated at.
    image : ndarray
        F(z, p).
    jacobian : ndarray or None
        ∂F/∂z, when requested.
    param_jacobian : ndarray or None
        ∂F/∂p for the requested parameters (columns in their order), when requested.
    p : ndarray
        The full parameter vector used.
    extra : dict
        Map-specific data (for a Poincaré map: the return time, the full state, the
        discrete state, the trajectory, the full monodromy matrix).
    """

    z: np.ndarray
    image: np.ndarray
    jacobian: np.ndarray | None
    param_jacobian: np.ndarray | None
    p: np.ndarray
    extra: dict = field(default_factory=dict)


class Map(abc.ABC):
    """Base class of maps ``z ↦ F(z, p)`` analysed by walkerlab.

    Subclasses set ``dim``, ``parameter_names`` and ``shift`` and implement
    :meth:`default_parameters` and :meth:`_evaluate`. ``shift`` is subtracted when comparing
    an image with its preimage: a fixed point solves F(z) − z − shift = 0 (e.g. 2π for an
    unwrapped phase).
    """

    dim: int
    parameter_names: tuple
    shift: np.ndarray

    @abc.abstractmethod
    def default_parameters(self) -> np.ndarray:
        """The default parameter vector (a new array)."""

    @abc.abstractmethod
    def _evaluate(self, z, p, jacobian: bool, params: tuple) -> MapEvaluation:
        """Evaluate at ``z`` with the full parameter vector ``p``; derivatives on request."""

    def parameter_vector(self, p=None, **overrides) -> np.ndarray:
        """Full parameter vector: defaults, a mapping of changes, or a full array."""
        vec = self.default_parameters()
        if isinstance(p, Mapping):
            overrides = {**p, **overrides}
        elif p is not None:
            vec = np.array(p, dtype=np.float64).ravel()
            if vec.size != len(self.parameter_names):
                raise ModelError(f"expected {len(self.parameter_names)} parameters "
                                 f"({', '.join(self.parameter_names)}), got {vec.size}")
        for key, value in overrides.items():
            vec[self.parameter_index(key)] = float(value)
        return vec

    def parameter_index(self, name: str) -> int:
        """Index of a parameter by name."""
        try:
            return self.parameter_names.index(name)
        except ValueError:
            raise ModelError(f"no parameter {name!r}; parameters are "
                             f"{', '.join(self.parameter_names)}") from None

    def evaluate(self, z, p=None, *, jacobian: bool = False, params: Sequence[str] = (),
                 method: str = "analytic", fd_step: float = FD_REL) -> MapEvaluation:
        """Evaluate the map, optionally with ∂F/∂z and ∂F/∂p.

        Parameters
        ----------
        z : array-like, shape (dim,)
        p : mapping or array-like, optional
        jacobian : bool
            Also return ∂F/∂z.
        params : sequence of str
            Also return ∂F/∂p for these parameters (columns in this order).
        method : {"analytic", "fd"}
            ``"analytic"``: the map's own derivatives (for a Poincaré map: variational
            equations with saltation matrices); ``"fd"``: central differences of the map.
        fd_step : float
            Relative step of the central differences (``method="fd"``; see
            :func:`~walkerlab.numerics.central_difference`): smaller for a strongly curved
            map evaluated to a tight tolerance.
        """
        z = np.array(z, dtype=np.float64).ravel()
        if z.size != self.dim:
            raise ModelError(f"the map acts on {self.dim} coordinates, got {z.size}")
        pv = self.parameter_vector(p)
        params = tuple(params)
        if method == "analytic":
            return self._evaluate(z, pv, jacobian, params)
        if method != "fd":
            raise ModelError(f"method must be 'analytic' or 'fd', got {method!r}")
        base = self._evaluate(z, pv, False, ())
        return MapEvaluation(z, base.image,
                             self._fd_jacobian(z, pv, fd_step) if jacobian else None,
                             self._fd_param_jacobian(z, pv, params, fd_step) if params else None,
                             pv, base.extra)

    def _fd_jacobian(self, z, p, rel: float = FD_REL) -> np.ndarray:
        return central_difference(lambda v: self._evaluate(v, p, False, ()).image, z, rel=rel)

    def _fd_param_jacobian(self, z, p, params, rel: float = FD_REL) -> np.ndarray:
        idx = [self.parameter_index(q) for q in params]

        def image_at(values):
            pw = p.copy()
            pw[idx] = values
            return self._evaluate(z, pw, False, ()).image
        return central_difference(image_at, p[idx], rel=rel)

    def __call__(self, z, p=None) -> np.ndarray:
        """F(z, p)."""
        return self.evaluate(z, p).image

    def iterate(self, z0, n: int, p=None) -> np.ndarray:
        """Orbit z0, F(z0), ..., F^n(z0) as an array of shape (n + 1, dim)."""
        out = np.empty((n + 1, self.dim))
        out[0] = z0
        pv = self.parameter_vector(p)
        for k in range(n):
            out[k + 1] = self._evaluate(out[k], pv, False, ()).image
        return out


class DiscreteMap(Map):
    """A map given by a formula.

    Parameters
    ----------
    step : callable
        ``step(z, p) -> image`` with ``z`` an array of shape (dim,) and ``p`` the full
        parameter vector.
    dim : int
    parameters : mapping of name to default value
    jacobian : callable, optional
        ``jacobian(z, p) -> ∂F/∂z``; central differences when missing.
    param_jacobian : callable, optional
        ``param_jacobian(z, p) -> ∂F/∂p`` (all parameters); central differences when missing.
    shift : array-like, optional
        See :class:`Map`.
    name : str, optional
    """

    def __init__(self, step: Callable, dim: int, parameters: Mapping[str, float], *,
                 jacobian: Callable | None = None, param_jacobian: Callable | None = None,
                 shift=None, name: str = "map"):
        self.step = step
        self.dim = int(dim)
        self.parameter_names = tuple(parameters)
        self._defaults = np.array(list(parameters.values()), dtype=np.float64)
        self._jac = jacobian
        self._pjac = param_jacobian
        self.shift = np.zeros(self.dim) if shift is None else np.asarray(shift, dtype=float)
        self.name = name

    def default_parameters(self) -> np.ndarray:
        return self._defaults.copy()

    def _evaluate(self, z, p, jacobian, params):
        image = np.atleast_1d(np.asarray(self.step(z, p), dtype=np.float64))
        A = B = None
        if jacobian:
            A = (np.atleast_2d(self._jac(z, p)) if self._jac is not None
                 else self._fd_jacobian(z, p))
        if params:
            B = (np.atleast_2d(self._pjac(z, p))[:, [self.parameter_index(q) for q in params]]
                 if self._pjac is not None else self._fd_param_jacobian(z, p, params))
        return MapEvaluation(z, image, A, B, p, {})

    def __repr__(self) -> str:
        return f"DiscreteMap({self.name!r}, dim={self.dim}, parameters={self.parameter_names})"
