"""Low-cost control of walkers by turning a foot once per stride (paper 6; thesis 3.6).

The control of paper 5 applied to the walkers: once per stride, on the section
``left_swing`` (mid-swing of the left leg, its foot well clear of the ground), the left foot
is turned about a rigid ankle by an angle ``θ`` — equivalently, its contact points move
relative to the shank — and held there until the next crossing. The change acts only
through the next touchdown (its timing and the state there), so the linearisation of
:mod:`walkerlab.control` predicts the controlled multipliers from the uncontrolled gait.

Because the foot points are massless and the turned foot carries no ground force when it
is turned, the controller does no work on the walker: :func:`switch_audit` checks this at
every switch of a controlled run (the force on the turned foot, its clearance after the
turn, and the walker's energy before and after).

The section ``left_swing`` starts a *stride* of the full map, so the left foot keeps the
angle set at crossing ``k`` through its next stance and lift-off, and is turned again on
crossing ``k + 1`` while it swings: the previous setting is never part of the state on Σ
(the trap of a half map that turns the stance foot's angle on the other leg's section, where
it would be; see ``control_probe.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .control.discontinuity import ControlledMap
from .control.inputs import RotationInput
from .control.simulation import ControlRun
from .errors import ModelError
from .gaits import stride_map
from .models.walker import WalkerSystem

__all__ = ["ANKLE", "FOOT_AXES", "foot_rotation", "foot_control_map", "SwitchAudit",
           "switch_audit"]

#: Ankle position in the shank frame (m): fore-aft as the shank's centre of mass, 6 cm above
#: the App. A toe point. Chosen here: the thesis' walkers have locked ankles and give no
#: ankle position; this puts a human-like 6 cm ankle height above the sole and the 10.5 cm
#: fore-aft toe offset of App. A in front of it.
ANKLE = np.array([0.0432, 0.0, -0.4195])

#: Foot rotation axes in the shank frame: pitch about the knee hinge axis (positive turns the
#: toe down, plantarflexion), roll about the fore-aft axis (positive lifts the inner edge of
#: the left foot), yaw about the shank's long axis (positive turns the toe to the left).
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


def _left_foot_clearance(walker: WalkerSystem, x, p) -> float:
    return float(min(pt[2] for pt in walker.skeleton(x, p)["feet_L"]))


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
    """
    reference = np.asarray(reference, dtype=float)
    fmap = stride_map(walker, reference=reference, p=p, integrator=integrator)
    clearance = _left_foot_clearance(walker, reference, fmap.default_parameters())
    if not clearance > 0.0:
        raise ModelError(f"the left foot is {clearance:.3g} m above the ground at the "
                         "reference state: it must swing clear on the section to be turned")
    return ControlledMap(fmap, foot_rotation(walker, "L", axis, ankle))


@dataclass(frozen=True)
class SwitchAudit:
    """What each control switch of a run does to the walker (one entry per return).

    Attributes
    ----------
    angle_change : ndarray
        ``θ_k − θ_{k−1}`` (rad): how far the foot was turned.
    foot_force : ndarray
        Largest ground force on any point of the turned foot just after the turn (N).
    clearance_before, clearance_after : ndarray
        Lowest height of the turned foot's points above the ground before and after the
        turn (m).
    energy_before, energy_after : ndarray
        Kinetic plus gravitational energy of the walker just before and after the turn (J).
    """

    angle_change: np.ndarray
    foot_force: np.ndarray
    clearance_before: np.ndarray
    clearance_after: np.ndarray
    energy_before: np.ndarray
    energy_after: np.ndarray

    @property
    def work(self) -> np.ndarray:
        """Energy the walker gains at each switch (J): the controller's work on it."""
        return self.energy_after - self.energy_before

    @property
    def no_work(self) -> bool:
        """Every switch leaves the walker's energy unchanged, the turned foot carries no
        ground force, and no foot point is pushed into the ground."""
        return bool(np.all(self.work == 0.0) and np.all(self.foot_force == 0.0)
                    and np.all(self.clearance_after > 0.0))


def switch_audit(cmap: ControlledMap, run: ControlRun) -> SwitchAudit:
    """Check every control switch of a controlled walker run (see :class:`SwitchAudit`).

    Parameters
    ----------
    cmap : ControlledMap
        From :func:`foot_control_map` (the left foot turned on ``left_swing``).
    run : ControlRun
        A run of :func:`walkerlab.control.simulate_control` on ``cmap``.
    """
    walker = cmap.system
    if not isinstance(walker, WalkerSystem):
        raise ModelError("switch_audit needs a walker's controlled map (foot_control_map)")
    n = run.u.size
    out = {k: np.zeros(n) for k in ("angle_change", "foot_force", "clearance_before",
                                    "clearance_after", "energy_before", "energy_after")}
    m = walker.points_per_foot
    u_prev = cmap.u_nominal
    for k in range(n):
        x = cmap.pmap.full_state(cmap.lift(run.z[k], u_prev))
        p_before, p_after = cmap.parameters(u_prev), cmap.parameters(run.u[k])
        s = cmap.pmap.discrete_state(x, p_after)
        forces = walker.ground_reactions(x, s, p_after)[:m]
        out["angle_change"][k] = run.u[k] - u_prev
        out["foot_force"][k] = float(np.max(np.abs(forces)))
        out["clearance_before"][k] = _left_foot_clearance(walker, x, p_before)
        out["clearance_after"][k] = _left_foot_clearance(walker, x, p_after)
        out["energy_before"][k] = sum(walker.energies(x, p_before))
        out["energy_after"][k] = sum(walker.energies(x, p_after))
        u_prev = run.u[k]
    return SwitchAudit(**out)
