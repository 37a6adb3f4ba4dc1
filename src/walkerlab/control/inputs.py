"""Control inputs: how one scalar control ``u`` sets the parameters of a hybrid system.

The control of papers 5 and 6 changes, once per cycle, something that enters an event
surface or a jump map. Often that is one model parameter (the table offset of a Braille
printer); for a walker it is a *geometric* change that moves several parameters at once —
turning a foot about its ankle moves every contact point of that foot
(:func:`walkerlab.walkers.foot_control.foot_rotation`). A :class:`ControlInput` states that map,
``u ↦ p_c(u)`` on the parameters it touches, and its derivative, which the linearisation of
:class:`~walkerlab.control.ControlledMap` chains with the parameter sensitivities of the
return map: ``b = ∂P/∂p_c · dp_c/du``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import ModelError

__all__ = ["ControlInput", "ParameterInput", "RotationInput"]


class ControlInput(ABC):
    """A scalar control acting on a fixed set of model parameters.

    Subclasses give :attr:`parameters` (names), :attr:`name`, and the three methods below;
    ``base`` is always the vector of the touched parameters' values in the model as built
    (the design point), in the order of :attr:`parameters`.
    """

    #: names of the model parameters the control sets
    parameters: tuple[str, ...]
    #: name of the control (labels, linearisations)
    name: str

    @abstractmethod
    def nominal(self, base: np.ndarray) -> float:
        """The control value ``u*`` at which the parameters take their ``base`` values."""

    @abstractmethod
    def values(self, u: float, base: np.ndarray) -> np.ndarray:
        """The touched parameters' values at control ``u``."""

    @abstractmethod
    def derivative(self, u: float, base: np.ndarray) -> np.ndarray:
        """``dp_c/du`` at ``u`` (one entry per touched parameter)."""


class ParameterInput(ControlInput):
    """The control is one model parameter itself (``u = p``)."""

    def __init__(self, parameter: str):
        if not isinstance(parameter, str) or not parameter:
            raise ModelError(f"a parameter control needs a parameter name, got {parameter!r}")
        self.parameters = (parameter,)
        self.name = parameter

    def nominal(self, base):
        return float(base[0])

    def values(self, u, base):
        return np.array([float(u)])

    def derivative(self, u, base):
        return np.ones(1)

    def __repr__(self):
        return f"ParameterInput({self.name!r})"


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about a unit ``axis`` by ``angle`` (right-hand rule; Rodrigues)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


class RotationInput(ControlInput):
    """Points (three parameters each: x, y, z in one body frame) turned rigidly about a
    fixed axis through a pivot of that body by the control angle ``u`` (rad, right-hand
    rule; ``u = 0`` leaves them at their ``base`` positions).

    Parameters
    ----------
    points : sequence of (str, str, str)
        Parameter names of each point's x, y, z coordinates (m).
    pivot : array-like (3,)
        A point of the axis, in the same frame (m).
    axis : array-like (3,)
        Axis direction in that frame (normalised here).
    name : str
        Name of the control.

    Raises
    ------
    ModelError
        No points, a point that is not three names, a parameter named twice, a zero or
        non-finite axis, or a non-finite pivot.
    """

    def __init__(self, points, pivot, axis, name: str):
        points = [tuple(pt) for pt in points]
        if not points or any(len(pt) != 3 for pt in points):
            raise ModelError(f"give each point as its three parameter names (x, y, z), got "
                             f"{points}")
        axis = np.asarray(axis, dtype=float).ravel()
        pivot = np.asarray(pivot, dtype=float).ravel()
        if axis.size != 3 or not np.all(np.isfinite(axis)) or not np.linalg.norm(axis) > 0:
            raise ModelError(f"the rotation axis must be a finite non-zero 3-vector, got {axis}")
        if pivot.size != 3 or not np.all(np.isfinite(pivot)):
            raise ModelError(f"the pivot must be a finite 3-vector, got {pivot}")
        names = tuple(n for pt in points for n in pt)
        if len(set(names)) != len(names):
            raise ModelError(f"a parameter appears twice among the points {points}: each "
                             "point needs its own three parameters")
        self.points = tuple(points)
        self.parameters = names
        self.pivot = pivot
        self.axis = axis / np.linalg.norm(axis)
        self.name = name

    def nominal(self, base):
        return 0.0

    def _arms(self, base):
        return np.asarray(base, dtype=float).reshape(-1, 3) - self.pivot

    def values(self, u, base):
        R = _rotation(self.axis, float(u))
        return (self.pivot + self._arms(base) @ R.T).ravel()

    def derivative(self, u, base):
        R = _rotation(self.axis, float(u))
        return np.cross(self.axis, self._arms(base) @ R.T).ravel()

    def __repr__(self):
        return (f"RotationInput({self.name!r}, {len(self.points)} points, pivot={self.pivot}, "
                f"axis={self.axis})")
