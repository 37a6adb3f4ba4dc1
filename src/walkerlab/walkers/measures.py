"""Measures of a walker's motion: swing-foot clearance (the distance to scuffing) and the
scuffs themselves.

Grazing in the thesis' sense (section 3.4.1) is the swing foot touching the ground before
its knee locks. :func:`swing_clearance` measures how far a motion is from it: the lowest
height above the ground that each foot reaches while it swings, from its lift-off to the
lock of its knee. It reaches zero at grazing. Past grazing, :func:`scuffs` lists the
premature touchdowns of a simulated motion and how hard each one is.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError, ZenoError
from ..hybrid.integrate import integrate

__all__ = ["scuffs", "swing_clearance"]


def swing_clearance(walker, x0, duration: float, *, p=None, samples_per_second: int = 2000,
                    min_swing: float = 0.2) -> dict:
    """Lowest foot height of every complete swing in a simulation, up to its knee lock.

    A swing is a flight of the whole foot (last lift-off to next touchdown) longer than
    ``min_swing``; shorter flights are the landing foot's bounces. The height is taken from
    the end of the foot's first rise after lift-off to the swing's last knee lock, so the
    clearance is the mid-swing dip, or the height at knee lock if the foot only descends
    from its first maximum on. A swing whose foot lands before its knee locks has scuffed:
    clearance 0 and ``scuffed=True``.

    Parameters
    ----------
    walker : WalkerSystem
    x0 : array-like
        Full initial state (``map.full_state(z)`` for a point of a section map).
    duration : float
        Simulated time (s); only swings that start and end inside it are measured, so give
        at least one stride and a half to see a swing of each leg.
    p : dict or array, optional
        Parameter values (default: the walker's).
    samples_per_second : int
        Sampling of the foot heights (the minimum is refined by a parabola through the
        lowest sample and its neighbours).
    min_swing : float
        Shortest flight (s) counted as a swing.

    Returns
    -------
    dict
        ``{"L": [...], "R": [...]}``: per leg, one entry per complete swing with keys
        ``t_liftoff``, ``t_touchdown``, ``t_knee_lock``, ``t_min`` (s), ``clearance`` (m,
        height of the foot's lowest point) and ``scuffed``; ``"min"``: the smallest clearance of all (NaN if no swing
        was complete).

    Notes
    -----
    A motion that ends in a Zeno sequence (:class:`~walkerlab.errors.ZenoError`: for a
    walker, typically a collapse in which a foot chatters on the ground, stopped by
    :data:`walkerlab.walkers.model.CHATTER_STOP`, one of the walker's integrator defaults) is measured up to its end.

    Raises
    ------
    ModelError
        If the walker has no knee-lock events (a kneeless model has no scuffing window).
    """
    _require_knee_locks(walker, "swing clearance is measured from lift-off to knee lock")
    n = max(int(duration * samples_per_second), 10)
    x0 = np.asarray(x0, dtype=float)
    try:
        tr = integrate(walker, x0, duration, s0=walker.consistent_discrete(x0, p), p=p,
                       t_eval=np.linspace(0.0, duration, n), save_steps=False)
    except ZenoError as exc:                  # a collapse (the chatter stop): measured up to it
        tr = exc.trajectory
    heights = {side: np.array([walker.skeleton(x, p)["feet_" + side][:, 2].min()
                               for x in tr.x_eval]) for side in "LR"}
    out = {"L": [], "R": []}
    log = tr.events

    def times(name):
        return log.t[log.of(name)]
    for side in "LR":
        pts = range(walker.points_per_foot)
        lifts = np.concatenate([times(f"liftoff_{side}{j}") for j in pts])
        downs = np.concatenate([times(f"touchdown_{side}{j}") for j in pts])
        locks = np.sort(times(f"knee_lock_{side}"))
        for t_lift in np.unique(lifts):
            later = downs[downs > t_lift]
            if later.size == 0 or np.any((lifts > t_lift) & (lifts < later.min())):
                continue                      # not a complete flight of the whole foot
            t_down = float(later.min())
            if t_down - t_lift < min_swing:
                continue                      # a bounce of the landing foot, not a swing
            lock = locks[(locks > t_lift) & (locks < t_down)]
            entry = dict(t_liftoff=float(t_lift), t_touchdown=t_down,
                         t_knee_lock=float(lock[-1]) if lock.size else float("nan"))
            if lock.size == 0:                # the foot came down before its knee locked
                entry.update(t_min=t_down, clearance=0.0, scuffed=True)
                out[side].append(entry)
                continue
            m = (tr.t_eval > t_lift) & (tr.t_eval <= lock[-1])
            idx = np.flatnonzero(m)
            h = heights[side][idx]
            # after lift-off the foot first rises: the clearance is the lowest height after
            # that first rise, up to the (last) knee lock of the swing
            falling = np.flatnonzero(np.diff(h) < 0)
            if falling.size == 0:
                continue                      # still rising at knee lock: nothing to scuff
            idx, h = idx[falling[0]:], h[falling[0]:]
            k = int(np.argmin(h))
            hmin, tmin = float(h[k]), float(tr.t_eval[idx[k]])
            if 0 < k < h.size - 1:            # parabola through the lowest three samples
                a, b, c = h[k - 1], h[k], h[k + 1]
                den = a - 2 * b + c
                if den > 0:
                    sh = 0.5 * (a - c) / den
                    hmin = float(b - 0.25 * (a - c) * sh)
                    tmin += sh * (tr.t_eval[1] - tr.t_eval[0])
            entry.update(t_min=float(tmin), clearance=hmin, scuffed=False)
            out[side].append(entry)
    allc = [s["clearance"] for side in "LR" for s in out[side]]
    out["min"] = float(min(allc)) if allc else float("nan")
    return out


def scuffs(walker, trajectory, *, p=None) -> list[dict]:
    """The scuffs of a simulated walker motion: the first touchdown of each swing of a foot
    point that comes before the swing's knee lock (thesis section 3.4.1).

    A touchdown of foot point ``j`` of side ``X`` is a scuff if the other foot has landed
    since the point's previous touchdown (so ``X`` is swinging: this excludes the landing
    foot's bounces, and every later touchdown of the same swing), the knee of ``X`` has not
    locked since the point last lifted off, and that knee is free at the touchdown. Heel
    strikes are therefore not scuffs even when the knee has bounced off its stop before them
    (it did lock). A trajectory that starts with ``X`` in the air and the other foot down
    starts in a swing of ``X``. Once a walker has collapsed and both feet chatter on the
    ground with bent knees, the feet land alternately and every landing is listed; stop
    reading at the first scuff that holds the foot down (a long ``t_liftoff - t_touchdown``)
    or at the fall.

    Parameters
    ----------
    walker : WalkerSystem
        The model that produced ``trajectory`` (it needs ``knee_lock`` events).
    trajectory : Trajectory
        From :func:`walkerlab.integrate` of ``walker`` (its event log is read).
    p : dict or array, optional
        The parameters of the simulation (default: the walker's); they place the foot points.

    Returns
    -------
    list of dict
        In time order, per scuff: ``side`` ("L"/"R"), ``point`` (index on that foot),
        ``t_touchdown`` and ``t_liftoff`` (s; NaN if the foot is still down at the end of the
        trajectory), ``into_swing`` (s since the point lifted off; infinite if it was in the
        air from the start), ``knee_angle`` (rad, flexion at touchdown, > 0), ``speed`` (m/s, the
        foot point's downward speed normal to the ground at touchdown: for a light scuff it
        grows like the square root of the depth the foot would reach without the ground).

    Raises
    ------
    ModelError
        If the walker has no knee-lock events.
    """
    _require_knee_locks(walker, "a scuff is a touchdown before the knee locks")
    pv = walker.parameter_vector(p)
    log = trajectory.events
    m = walker.points_per_foot
    if len(log) == 0:
        return []
    start = log.s_before[0]

    def times(name):
        return log.t[log.of(name)]
    out = []
    for si, side in enumerate("LR"):
        locks = times(f"knee_lock_{side}")
        oside = "LR"[1 - si]
        other_downs = np.concatenate([times(f"touchdown_{oside}{j}") for j in range(m)])
        other_down_at_start = bool(np.any(start[(1 - si) * m:(2 - si) * m] != 0))
        for j in range(m):
            k = si * m + j
            lifts, downs = times(f"liftoff_{side}{j}"), times(f"touchdown_{side}{j}")
            for i in log.of(f"touchdown_{side}{j}"):
                t = float(log.t[i])
                own, other = downs[downs < t], other_downs[other_downs < t]
                if own.size:                      # the other foot landed since then
                    swinging = other.size > 0 and other.max() > own.max()
                elif start[k] != 0:               # down at the start: the same, from there
                    swinging = other.size > 0
                else:                             # in the air at the start
                    swinging = other.size > 0 or other_down_at_start
                before = lifts[lifts < t]
                since = before.max() if before.size else -np.inf
                if (not swinging or np.any((locks > since) & (locks < t))
                        or log.s_before[i][2 * m + si] != 0):
                    continue
                x = log.x_before[i]
                _, vel = walker.foot_points(x, pv)
                after = lifts[lifts > t]
                out.append(dict(side=side, point=j, t_touchdown=t,
                                into_swing=t - float(since),
                                t_liftoff=float(after.min()) if after.size else float("nan"),
                                knee_angle=float(x[walker.q_index(8 if side == "L" else 10)]),
                                speed=float(-vel[k, 2])))
    return sorted(out, key=lambda e: e["t_touchdown"])


def _require_knee_locks(walker, why: str) -> None:
    """Raise :class:`ModelError` (saying ``why``) unless ``walker`` has knee-lock events."""
    if "knee_lock_L" not in walker.event_names:
        raise ModelError(f"model {walker.name!r} has no knee_lock events; {why}")
