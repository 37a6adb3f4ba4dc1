"""Gaits of the walkers: section maps, settling by simulation, and stored reference gaits.

A gait is a periodic orbit of a walker's stride map. Two maps are used (both start just
after ``left_swing``, the instant the left thigh has swung past the right one by
``section_offset``, in mid-swing):

* the *stride map* returns to ``left_swing``: its fixed points are all period-1 gaits;
* the *half map* ends at ``right_swing`` and mirrors left and right: its fixed points are
  the *symmetric* gaits, and its multipliers are the square roots of the stride map's. A
  half-map multiplier −1 is a symmetry-breaking pitchfork of the stride map (the birth of
  limping gaits).

How the reference gaits were found (the procedure the tests repeat): a stable gait is
reached by simulating from a designed initial condition (the touchdown state of an
independent probe of the planar model, or a neighbouring gait) until it settles, then
refined by Newton shooting on the section map; other gaits follow by continuation from a
simpler or more constrained walker, as Adolfsson et al. did.
"""

from __future__ import annotations

import json
import os
from importlib import resources
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.orbits import PeriodicOrbit, find_periodic_orbit
from ..analysis.poincare import PoincareMap
from ..errors import ModelError, SectionError
from ..hybrid.integrate import integrate
from . import model as walker_models
from .model import CHATTER_STOP, WALKER_TOLERANCES  # re-exported: the walker's defaults
from ..io import stored_complex, to_jsonable, write_json_atomic

__all__ = ["stride_map", "settle", "GaitRecord", "save_gait", "load_gait", "DATA_DIR",
           "FACTORIES", "gait_symmetry_error", "designed_touchdown_state", "embed_2d_state",
           "heel_contacts"]

#: model factories that stored gaits may name
FACTORIES = {
    "walker_2d": walker_models.walker_2d,
    "planar_walker": walker_models.planar_walker,
    "extended_2d_walker": walker_models.extended_2d_walker,
    "walker_3d": walker_models.walker_3d,
}

#: the stored reference gaits: package data of :mod:`walkerlab.walkers` (``data/*.json``),
#: written by the book's ``python -m walkerbook.reference_gaits``
DATA_DIR = Path(str(resources.files(__package__).joinpath("data")))


def stride_map(walker, *, symmetric: bool = False, reference=None, p=None,
               t_max: float = 4.0, integrator: dict | None = None) -> PoincareMap:
    """The walker's stride map (``symmetric=False``) or symmetry-reduced half map.

    Parameters
    ----------
    walker : WalkerSystem
    symmetric : bool
        The half map with the left-right mirror (fixed points: symmetric gaits).
    reference : array-like, optional
        Full state supplying the cyclic coordinates (default zeros).
    p : mapping, optional
        Parameters of the map.
    t_max : float
        Longest allowed stride (s).
    integrator : mapping or IntegratorOptions, optional
        Integrator options, on top of the walker's own defaults
        (:attr:`WalkerSystem.integrator_defaults`: tolerances and the :data:`CHATTER_STOP`,
        so a stride in which the walker collapses and a foot chatters on the ground raises
        :class:`~walkerlab.errors.ZenoError`; give ``zeno_dt`` and ``zeno_count`` to change
        it).
    """
    kw = dict(s0=walker.consistent_discrete, free=walker.section_coordinates(),
              reference=reference, p=p, t_max=t_max, integrator=integrator)
    if symmetric:
        return PoincareMap(walker, "left_swing", arrival="right_swing",
                           transform=(walker.mirror_matrix(), walker.mirror_discrete),
                           t_max=t_max / 2, **{k: v for k, v in kw.items() if k != "t_max"})
    return PoincareMap(walker, "left_swing", **kw)


def settle(walker, x0, *, s0=None, p=None, strides: int = 20, t_max_stride: float = 4.0,
           integrator: dict | None = None):
    """Simulate ``strides`` strides from ``x0`` and return the state just after the last
    ``left_swing`` (for a stable gait: a point near it).

    Returns
    -------
    (ndarray, ndarray, Trajectory)
        Continuous state, discrete state, and the trajectory.

    Raises
    ------
    SectionError
        If the walker falls (the ``fall`` event) or stops walking.
    """
    s0 = walker.consistent_discrete(x0, p) if s0 is None else s0
    tr = integrate(walker, x0, strides * t_max_stride, s0=s0, p=p,
                   terminal={"left_swing": strides, "fall": 1}, raise_on_failure=False,
                   **{"save_steps": False, **(integrator or {})})
    if tr.occurrences["fall"] or tr.occurrences["left_swing"] < strides:
        raise SectionError(f"the walker did not complete {strides} strides (it fell or "
                           f"collapsed after {tr.occurrences['left_swing']}); start nearer a "
                           "gait", tr)
    return tr.x, tr.s, tr


def gait_symmetry_error(walker, start, trajectory) -> float:
    """How far a stride is from being mirror-symmetric with a half-period shift: the distance
    (in the section coordinates) between the start state on ``left_swing`` and the mirror
    image of the state just after the next ``right_swing`` (0 for a symmetric gait).

    Parameters
    ----------
    walker : WalkerSystem
    start : array-like
        Full state at the start of the stride.
    trajectory : Trajectory
        The stride from ``start`` (e.g. ``orbit.trajectory`` of a stride-map orbit).
    """
    idx = trajectory.events.of("right_swing")
    if not idx.size:
        raise ModelError("the stride has no right_swing event")
    mirrored = walker.mirror_matrix() @ trajectory.events.x_after[idx[0]]
    free = walker.section_coordinates()
    return float(np.max(np.abs(mirrored[free] - np.asarray(start)[free])))


@dataclass
class GaitRecord:
    """A stored gait: enough to rebuild its walker and re-find it.

    Attributes
    ----------
    name, factory : str
        Record name; model factory (a key of :data:`FACTORIES`).
    factory_args : dict
        Keyword arguments of the factory (e.g. foot width).
    parameters : dict
        Parameter values that differ from the model's defaults.
    symmetric : bool
        Whether the record is a fixed point of the half map (else of the stride map).
    x : list
        Full state just after ``left_swing``.
    period : float
        Stride period (s) (for a half-map record: the half period).
    multipliers : list of [re, im]
        Multipliers of the record's map, by decreasing modulus.
    notes : str
        How it was found.
    """

    name: str
    factory: str
    factory_args: dict
    parameters: dict
    symmetric: bool
    x: list
    period: float
    multipliers: list
    notes: str = ""
    extra: dict = field(default_factory=dict)

    def walker(self):
        """Build the record's walker."""
        return FACTORIES[self.factory](**self.factory_args, **self.parameters)

    def map(self, walker=None, **options) -> PoincareMap:
        """The record's section map (half map when ``symmetric``)."""
        walker = walker or self.walker()
        return stride_map(walker, symmetric=self.symmetric, reference=np.array(self.x),
                          **options)

    def refind(self, walker=None, **newton) -> PeriodicOrbit:
        """Re-find the gait by Newton shooting from the stored state."""
        fmap = self.map(walker)
        return find_periodic_orbit(fmap, np.array(self.x)[fmap.free], **newton)

    @property
    def multipliers_complex(self) -> np.ndarray:
        """The stored multipliers as complex numbers."""
        return stored_complex(self.multipliers)

    @classmethod
    def from_orbit(cls, name, factory, factory_args, parameters, orbit: PeriodicOrbit,
                   notes="", **extra) -> "GaitRecord":
        return cls(name, factory, dict(factory_args), dict(parameters),
                   orbit.map.transform is not None, orbit.map.full_state(orbit.z).tolist(),
                   float(orbit.time), to_jsonable(orbit.multipliers),
                   notes, extra)


def save_gait(record: GaitRecord, folder: str | os.PathLike | None = None) -> Path:
    """Write ``<folder>/<name>.json`` atomically (default :data:`DATA_DIR`, the package's stored
    gaits)."""
    folder = Path(folder) if folder is not None else DATA_DIR
    target = folder / f"{record.name}.json"
    write_json_atomic(target, asdict(record), indent=1)
    return target


def load_gait(name: str, folder: str | os.PathLike | None = None) -> GaitRecord:
    """Read a stored gait by name (``<name>.json`` of :data:`DATA_DIR`, the package data, or of
    ``folder``)."""
    folder = Path(folder) if folder is not None else DATA_DIR
    path = folder / f"{name}.json"
    if not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.json"))
        raise ModelError(f"no stored gait {name!r} in {folder}; stored: {', '.join(known)}")
    return GaitRecord(**json.loads(path.read_text("utf-8")))


# the probe's left-touchdown state of its symmetric gait at slope 0.06 (gait_probe.md), in its
# own convention: angles positive forward, knee flexion positive, x down-slope, z normal
_PROBE_Q = {1: 0.0, 3: 0.81733316, 6: 0.0, 7: 0.068855645, 8: -2.7077442e-05, 9: -0.41971079,
            10: -6.2939716e-04}
_PROBE_U = {1: 1.0657236, 3: -0.26246046, 6: -6.4278217e-03, 7: -1.1806250, 8: 6.2200955e-05,
            9: -1.3032143, 10: 7.8815172e-04}
_PROBE_ANCHOR_R = -0.2022414


def designed_touchdown_state(walker):
    """A designed initial condition of the 2D walker: left-foot touchdown of a symmetric
    gait at slope 0.06 (from an independent probe), converted to walkerlab's conventions
    (hip and torso angles change sign: here positive angles swing the foot backwards), with
    the hip raised 0.1 µm so that the touchdown is an event of the run."""
    flip = {6, 7, 9}
    q = {k: (-v if k in flip else v) for k, v in _PROBE_Q.items()}
    u = {k: (-v if k in flip else v) for k, v in _PROBE_U.items()}
    q[3] += 1e-7
    return walker.make_state(q, u, anchors={("R", 0): (_PROBE_ANCHOR_R, 0.0)})


def embed_2d_state(walker2d, x2, walker3d):
    """A 2D walker state as a state of a 3D walker (lateral coordinates zero; each foot
    point's lateral anchor at its own lateral position)."""
    q = {k: x2[walker2d.q_index(k)] for k in walker2d.free}
    u = {k: x2[walker2d.nq + walker2d.q_index(k)] for k in walker2d.free}
    sk = walker3d.skeleton(walker3d.make_state(q, u))
    anchors = {(side, j): (x2[walker2d.anchor_index(side, 0)], sk["feet_" + side][j][1])
               for side in "LR" for j in range(walker3d.points_per_foot)}
    return walker3d.make_state(q, u, anchors=anchors)


def heel_contacts(trajectory) -> list:
    """Touchdowns and liftoffs of the heel points (foot points 2 and 3 of
    :func:`~walkerlab.walkers.model.walker_3d` with ``heels=True``) along a trajectory.

    Parameters
    ----------
    trajectory : Trajectory
        E.g. ``orbit.trajectory`` of a gait.

    Returns
    -------
    list of [str, float]
        Event name and time (s) of each heel contact change.
    """
    return [[e.name, float(e.t)] for e in trajectory.events
            if e.name.startswith(("touchdown_", "liftoff_")) and e.name[-1] in "23"]
