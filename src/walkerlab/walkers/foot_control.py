"""Low-cost control of walkers by turning a foot once per stride (paper 6; thesis 3.6).

The control of paper 5 applied to the walkers: once per stride, on the section
``left_swing`` (mid-swing of the left leg, its foot well clear of the ground), the left foot
is turned about a rigid ankle by an angle ``θ`` — equivalently, its contact points move
relative to the shank — and held there until the next crossing. The change acts only
through the next touchdown (its timing and the state there), so the linearisation of
:mod:`walkerlab.control` predicts the controlled multipliers from the uncontrolled gait.

The foot points are massless, so a turn does no work on the walker *provided* the turned
foot carries no ground force while it turns: in this model that is the whole argument, and
the walker's energy does not even depend on the foot points. What can fail is the
precondition, and :func:`switch_audit` checks it at every switch of a controlled run: every
point of the turned foot is in the air just before and just after the turn (so no contact
is made or broken by it), with its clearance.

The section ``left_swing`` starts a *stride* of the full map, so the left foot keeps the
angle set at crossing ``k`` through its next stance and lift-off, and is turned again on
crossing ``k + 1`` while it swings: the previous setting is never part of the state on Σ
(the trap of a half map that turns the stance foot's angle on the other leg's section, where
it would be; chapter 04 shows that trap on a bouncing ball).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.orbits import PeriodicOrbit, find_periodic_orbit
from ..control.discontinuity import ControlledMap
from ..control.inputs import RotationInput
from ..control.simulation import ControlRun
from ..errors import ModelError
from .gaits import stride_map
from .model import WalkerSystem

__all__ = ["ANKLE", "FOOT_AXES", "foot_rotation", "foot_control_map", "refined_control_map",
           "SwitchAudit", "switch_audit"]

#: Ankle position in the shank frame (m): fore-aft as the shank's centre of mass, 6 cm above
#: the App. A toe point. Chosen here: the thesis' walkers have locked ankles and give no
#: ankle position; this puts a human-like 6 cm ankle height above the sole and the 10.5 cm
#: fore-aft toe offset of App. A in front of it.
ANKLE = np.array([0.0432, 0.0, -0.4195])

#: Foot rotation axes in the shank frame: pitch about the knee hinge axis (positive turns the
#: toe down, plantarflexion), roll about the fore-aft axis (positive lifts the outer edge of
#: the left foot and the inner edge of the right one), yaw about the shank's long axis
#: (positive turns the toe to the left).
FOOT_AXES = {"pitch": (0.0, 1.0, 0.0), "roll": (1.0, 0.0, 0.0), "yaw": (0.0, 0.0, 1.0)}


def foot_rotation(walker: WalkerSystem, side: str = "L", axis: str = "pitch",
                  ankle=None) -> RotationInput:
    """The control input that turns one foot (all its contact points) about its ankle.

    Parameters
    ----------
    walker : WalkerSystem
    side : {"L", "R"}
        Which foot.
    axis : {"pitch", "roll", "yaw"}
        Rotation axis in the shank frame (:data:`FOOT_AXES`).
    ankle : array-like (3,), optional
        Ankle position in the shank frame (m); default :data:`ANKLE`.

    Returns
    -------
    RotationInput
        Named ``theta_<side>_<axis>`` (rad); ``θ = 0`` is the foot as built.

    Raises
    ------
    ModelError
        An unknown side or axis.
    """
    if side not in ("L", "R"):
        raise ModelError(f"side must be 'L' or 'R', got {side!r}")
    if axis not in FOOT_AXES:
        raise ModelError(f"axis must be one of {sorted(FOOT_AXES)}, got {axis!r}")
    points = [tuple(f"foot_{side}{j}_{c}" for c in "xyz")
              for j in range(walker.points_per_foot)]
    return RotationInput(points, ANKLE if ankle is None else ankle, FOOT_AXES[axis],
                         f"theta_{side}_{axis}")


def _foot_clearance(walker: WalkerSystem, x, p, side: str = "L") -> float:
    return float(min(pt[2] for pt in walker.skeleton(x, p)["feet_" + side]))


def _controlled_side(cmap: ControlledMap) -> str:
    """The foot whose points the map's control sets (ModelError if not one foot's)."""
    sides = {name[5] for name in cmap.control.parameters if name.startswith("foot_")}
    if len(sides) != 1 or not all(n.startswith("foot_") for n in cmap.control.parameters):
        raise ModelError(f"the control {cmap.parameter!r} does not turn the points of one "
                         "foot; switch_audit needs a foot_rotation control")
    return sides.pop()


def foot_control_map(walker: WalkerSystem, reference, *, axis: str = "pitch",
                     ankle=None, p=None, integrator=None) -> ControlledMap:
    """The walker's stride map (from ``left_swing``) with the left foot turned on Σ.

    Parameters
    ----------
    walker : WalkerSystem
    reference : array-like
        A full state on ``left_swing`` (e.g. the gait's): gives the values of the states
        that are not map coordinates.
    axis, ankle
        As :func:`foot_rotation`.
    p : dict, optional
        Parameter overrides of the map.
    integrator : dict, optional
        Integrator options of the map.

    Raises
    ------
    ModelError
        The left foot is not clear of the ground at ``reference`` (it could not be turned
        without a ground force there).

    Notes
    -----
    Only the left foot: the stride map starts on ``left_swing``, where the left leg swings.
    Turning the right foot there would turn a stance foot.
    """
    reference = np.asarray(reference, dtype=float)
    fmap = stride_map(walker, reference=reference, p=p, integrator=integrator)
    clearance = _foot_clearance(walker, reference, fmap.default_parameters())
    if not clearance > 0.0:
        raise ModelError(f"the left foot is {clearance:.3g} m above the ground at the "
                         "reference state: it must swing clear on the section to be turned")
    return ControlledMap(fmap, foot_rotation(walker, "L", axis, ankle))


def refined_control_map(walker: WalkerSystem, x, *, axis: str = "pitch",
                        ankle=None) -> tuple[np.ndarray, PeriodicOrbit, ControlledMap]:
    """A gait refined on the walker's stride map, with its :func:`foot_control_map`.

    Parameters
    ----------
    walker : WalkerSystem
    x : array-like
        A full state on ``left_swing`` near a period-1 gait (e.g. a stored gait's).
    axis, ankle
        As :func:`foot_rotation`.

    Returns
    -------
    x : ndarray
        The full state on the gait (``x`` with the map coordinates from Newton).
    orbit : PeriodicOrbit
        The gait on the stride map.
    cmap : ControlledMap
        The control map, built at the refined state.

    Raises
    ------
    walkerlab.errors.ConvergenceError
        Newton does not converge from ``x``.
    """
    x = np.array(x, dtype=float)
    fmap = stride_map(walker, reference=x)
    orbit = find_periodic_orbit(fmap, x[fmap.free])
    x[fmap.free] = orbit.z
    return x, orbit, foot_control_map(walker, x, axis=axis, ankle=ankle)


@dataclass(frozen=True)
class SwitchAudit:
    """The precondition of work-free switching, at each control switch of a run.

    Attributes
    ----------
    angle_change : ndarray
        ``θ_k − θ_{k−1}`` (rad): how far the foot was turned.
    clearance_before, clearance_after : ndarray
        Lowest height of the turned foot's points above the ground just before and just
        after the turn (m).
    contact_change : ndarray of bool
        The walker's contact state differs under the two foot settings (the turn made or
        broke a contact).
    """

    angle_change: np.ndarray
    clearance_before: np.ndarray
    clearance_after: np.ndarray
    contact_change: np.ndarray

    @property
    def no_work(self) -> bool:
        """Every turn happened with the whole foot in the air and changed no contact, so it
        did no work on the walker (its foot points are massless)."""
        return bool(np.all(self.clearance_before > 0.0) and np.all(self.clearance_after > 0.0)
                    and not np.any(self.contact_change))


def switch_audit(cmap: ControlledMap, run: ControlRun, *,
                 u_prev: float | None = None) -> SwitchAudit:
    """Check the precondition of work-free switching at every switch of a controlled walker
    run (see :class:`SwitchAudit`).

    Parameters
    ----------
    cmap : ControlledMap
        With a :func:`foot_rotation` control (e.g. from :func:`foot_control_map`).
    run : ControlRun
        A run of :func:`walkerlab.control.simulate_control` on ``cmap``.
    u_prev : float, optional
        The foot angle before the run's first switch, as given to ``simulate_control``
        (default: nominal).

    Raises
    ------
    ModelError
        Not a walker's map, or a control that does not turn one foot.
    """
    walker = cmap.system
    if not isinstance(walker, WalkerSystem):
        raise ModelError("switch_audit needs a walker's controlled map (foot_control_map)")
    side = _controlled_side(cmap)
    n = run.u.size
    out = {k: np.zeros(n) for k in ("angle_change", "clearance_before", "clearance_after")}
    out["contact_change"] = np.zeros(n, dtype=bool)
    u_prev = cmap.u_nominal if u_prev is None else float(u_prev)
    for k in range(n):
        x = cmap.pmap.full_state(cmap.lift(run.z[k], u_prev))
        p_before, p_after = cmap.parameters(u_prev), cmap.parameters(run.u[k])
        out["angle_change"][k] = run.u[k] - u_prev
        out["clearance_before"][k] = _foot_clearance(walker, x, p_before, side)
        out["clearance_after"][k] = _foot_clearance(walker, x, p_after, side)
        out["contact_change"][k] = not np.array_equal(walker.consistent_discrete(x, p_before),
                                                      walker.consistent_discrete(x, p_after))
        u_prev = run.u[k]
    return SwitchAudit(**out)
