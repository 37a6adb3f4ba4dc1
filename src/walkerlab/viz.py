"""Figures: bifurcation diagrams, multipliers, trajectories.

Every function draws on a matplotlib ``Axes`` it is given (or a new one) and returns it, so
figures compose. Stable parts of a branch are solid, unstable parts dashed; located
bifurcations are marked and labelled.
"""

from __future__ import annotations


import numpy as np

__all__ = ["plot_branch", "plot_multipliers", "plot_unit_circle", "BIFURCATION_STYLE",
           "draw_walker", "animate_walker", "animation_html", "plot_ground_reactions"]

#: marker and short label of each bifurcation kind
BIFURCATION_STYLE = {
    "fold": ("s", "LP"), "branch_point": ("D", "BP"), "flip": ("o", "PD"),
    "neimark_sacker": ("^", "NS"), "grazing": ("*", "GR"),
}


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots()
    return ax


def _runs(mask):
    """Index ranges [i, j] (inclusive, overlapping by one) of constant mask."""
    runs, start = [], 0
    for k in range(1, len(mask) + 1):
        if k == len(mask) or mask[k] != mask[start]:
            runs.append((start, min(k, len(mask) - 1), bool(mask[start])))
            start = k
    return runs


def _branch_data(branch):
    """(parameter values, z rows, times, stable, multipliers, bifurcations as dicts)."""
    if hasattr(branch, "to_record"):
        branch = branch.to_record()
    return branch


def _value(y, z, time):
    if isinstance(y, (int, np.integer)):
        return z[y]
    if y == "time":
        return time
    return y(np.asarray(z), time)


def plot_branch(branch, y=0, ax=None, *, color=None, label=None, annotate: bool = True,
                labels: dict | None = None):
    """Draw a branch against its parameter: solid where stable, dashed where unstable.

    Parameters
    ----------
    branch : walkerlab.Branch or walkerlab.BranchRecord
    y : int, "time" or callable
        Coordinate index of ``z``, the return time, or ``y(z, time) -> float``.
    ax : matplotlib Axes, optional
    color, label : optional
        Line colour and legend label.
    annotate : bool
        Mark and label the located bifurcations.
    labels : dict, optional
        Custom text per bifurcation index in ``branch.bifurcations`` (e.g. Roman numerals).

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    rec = _branch_data(branch)
    lam = rec.parameter_values
    vals = np.array([_value(y, z, t) for z, t in zip(rec.z, rec.times)])
    line = None
    for i, j, st in _runs(rec.stable):
        kw = dict(color=color if line is None else line.get_color(), lw=1.8 if st else 1.2,
                  ls="-" if st else "--")
        (ln,) = ax.plot(lam[i:j + 1], vals[i:j + 1],
                        label=label if line is None else None, **kw)
        line = line or ln
    if annotate:
        for k, b in enumerate(rec.bifurcations):
            marker, short = BIFURCATION_STYLE.get(b["kind"], ("x", b["kind"]))
            text = (labels or {}).get(k, short)
            yb = _value(y, b["z"], b["time"])
            ax.plot(b["parameter"], yb, marker, color="k", ms=6, mfc="w", zorder=5)
            ax.annotate(text, (b["parameter"], yb), textcoords="offset points",
                        xytext=(5, 5), fontsize=9)
    ax.set_xlabel(rec.parameter)
    return ax


def plot_multipliers(branch, ax=None, *, color=None, count: int | None = None,
                     log: bool = False):
    """Moduli of the Floquet multipliers along a branch, with the unit level marked.

    Parameters
    ----------
    branch : walkerlab.Branch or walkerlab.BranchRecord
    ax : Axes, optional
    color : optional
    count : int, optional
        Plot only the ``count`` largest multipliers.
    log : bool
        Logarithmic modulus axis.
    """
    ax = _axes(ax)
    rec = _branch_data(branch)
    mods = np.abs(rec.multipliers)
    k = mods.shape[1] if count is None else count
    for c in range(k):
        ax.plot(rec.parameter_values, mods[:, c], ".-", ms=3, lw=0.8, color=color)
    ax.axhline(1.0, color="k", lw=0.8)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel(rec.parameter)
    ax.set_ylabel("|multiplier|")
    return ax


def plot_unit_circle(multipliers, ax=None, **style):
    """Multipliers in the complex plane with the unit circle."""
    ax = _axes(ax)
    th = np.linspace(0, 2 * np.pi, 200)
    ax.plot(np.cos(th), np.sin(th), "k", lw=0.8)
    mu = np.asarray(multipliers)
    ax.plot(mu.real, mu.imag, style.pop("marker", "o"), **style)
    ax.set_aspect("equal")
    ax.set_xlabel("Re μ")
    ax.set_ylabel("Im μ")
    return ax


# ---- walkers ---------------------------------------------------------------------------------

_LEG_COLOURS = {"L": "C0", "R": "C3"}


def _view(point, view):
    """Project an N-frame point: 'side' -> (n1, n3), 'front' -> (n2, n3), 'top' -> (n1, n2)."""
    i, j = {"side": (0, 2), "front": (1, 2), "top": (0, 1)}[view]
    return point[i], point[j]


def draw_walker(walker, x, ax=None, *, p=None, view: str = "side", alpha: float = 1.0,
                ground: bool = True):
    """Stick figure of a walker (thighs, shanks, feet, torso) in a projection.

    Parameters
    ----------
    walker : walkerlab.walkers.model.WalkerSystem
    x : array-like
        A state of the walker.
    ax : Axes, optional
    p : optional
        Parameters (for the geometry).
    view : {"side", "front", "top"}
        Projection onto (n1, n3), (n2, n3) or (n1, n2): the ground is n3 = 0 and the
        slope runs down along n1.
    alpha : float
        Opacity (for overlays of several instants).
    ground : bool
        Draw the ground line (side and front views).

    Returns
    -------
    list of matplotlib artists
    """
    ax = _axes(ax)
    sk = walker.skeleton(x, p)
    artists = []
    hc = sk["hip_centre"]
    for side in "LR":
        col = _LEG_COLOURS[side]
        chain = [sk["hip_" + side], sk["knee_" + side]]
        feet = sk["feet_" + side]
        knee = _view(sk["knee_" + side], view)
        hip = _view(chain[0], view)
        artists += ax.plot([hip[0], knee[0]], [hip[1], knee[1]], "-", color=col, lw=3,
                           alpha=alpha, solid_capstyle="round")
        base = knee
        if "ankle_" + side in sk:                 # articulated feet: shank to the ankle
            base = _view(sk["ankle_" + side], view)
            artists += ax.plot([knee[0], base[0]], [knee[1], base[1]], "-", color=col, lw=2,
                               alpha=alpha)
        for f in feet:
            fp = _view(f, view)
            artists += ax.plot([base[0], fp[0]], [base[1], fp[1]], "-", color=col, lw=2,
                               alpha=alpha)
            artists += ax.plot([fp[0]], [fp[1]], "o", color=col, ms=3, alpha=alpha)
    hl, hr = _view(sk["hip_L"], view), _view(sk["hip_R"], view)
    artists += ax.plot([hl[0], hr[0]], [hl[1], hr[1]], "k-", lw=3, alpha=alpha)
    c = _view(hc, view)
    artists += ax.plot([c[0]], [c[1]], "ko", ms=7, alpha=alpha)
    if "torso" in sk:                             # a torso centre of mass off the hip line
        t = _view(sk["torso"], view)
        artists += ax.plot([c[0], t[0]], [c[1], t[1]], "k-", lw=2, alpha=alpha)
        artists += ax.plot([t[0]], [t[1]], "s", color="0.3", ms=5, alpha=alpha)
    if ground and view != "top":
        ax.axhline(0.0, color="0.4", lw=1)
    ax.set_aspect("equal")
    return artists


def animate_walker(walker, trajectory, *, p=None, fps: int = 25, view: str = "side",
                   follow: bool = True, window: float = 1.2, max_frames: int = 200):
    """Animation of a trajectory as a stick figure (embed with ``anim.to_jshtml()``).

    Parameters
    ----------
    walker : WalkerSystem
    trajectory : walkerlab.Trajectory
        Saved with ``save_steps=True`` (the frames are interpolated between step points).
    p : optional
        Parameters.
    fps : int
        Frames per second of simulated time.
    view : {"side", "front"}
    follow : bool
        Keep the hip centre in the middle of the frame.
    window : float
        Width of the frame (m).
    max_frames : int
        Upper bound on the number of frames (keeps the embedded file small).

    Returns
    -------
    matplotlib.animation.FuncAnimation
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    t = trajectory.steps_t
    n_frames = int(min(max_frames, max(2, (t[-1] - t[0]) * fps)))
    times = np.linspace(t[0], t[-1], n_frames)
    idx = np.clip(np.searchsorted(t, times), 0, len(t) - 1)
    fig, ax = plt.subplots(figsize=(5, 4))
    plt.close(fig)
    i_h = 0 if view == "side" else 1

    def frame(k):
        ax.cla()
        x = trajectory.steps_x[idx[k]]
        draw_walker(walker, x, ax, p=p, view=view)
        centre = walker.skeleton(x, p)["hip_centre"][i_h] if follow else 0.0
        ax.set_xlim(centre - window / 2, centre + window / 2)
        ax.set_ylim(-0.05, 1.0)
        ax.set_title(f"t = {times[k]:.2f} s")
        return []

    return FuncAnimation(fig, frame, frames=n_frames, interval=1000 / fps)


_ICONS = {"fa fa-minus": "&minus;", "fa fa-fast-backward": "&#9198;",
          "fa fa-step-backward": "&#9664;&#10073;", "fa fa-play fa-flip-horizontal": "&#9664;",
          "fa fa-pause": "&#10073;&#10073;", "fa fa-play": "&#9654;",
          "fa fa-step-forward": "&#10073;&#9654;", "fa fa-fast-forward": "&#9197;",
          "fa fa-plus": "+"}


def animation_html(anim) -> str:
    """HTML of an animation that works offline: matplotlib's ``to_jshtml`` with its
    Font Awesome stylesheet (fetched from a CDN) removed and the button icons replaced by
    Unicode symbols."""
    import re

    html = anim.to_jshtml()
    html = re.sub(r'<link rel="stylesheet"\s+href="https?://[^"]*"\s*/?>', "", html)
    for cls, symbol in _ICONS.items():
        html = html.replace(f'<i class="{cls}"></i>', symbol)
    return html


def plot_ground_reactions(walker, trajectory, ax=None, *, p=None, component: int = 2,
                          body_weight: bool = True):
    """Ground reaction force of each foot over a trajectory (sum over its points).

    Parameters
    ----------
    component : int
        0 fore-aft (n1), 1 lateral (n2), 2 normal (n3).
    body_weight : bool
        Divide by the walker's weight m g.
    """
    ax = _axes(ax)
    pv = walker.parameter_vector(p)
    m = walker.points_per_foot
    F = np.array([walker.ground_reactions(x, s, pv) for x, s in
                  zip(trajectory.steps_x, trajectory.steps_s)])
    mass = sum(pv[walker.parameter_index(k)] * c for k, c in
               (("m_torso", 1), ("m_thigh", 2), ("m_shank", 2)))
    scale = mass * pv[walker.parameter_index("g")] if body_weight else 1.0
    for si, side in enumerate("LR"):
        ax.plot(trajectory.steps_t, F[:, si * m:(si + 1) * m, component].sum(axis=1) / scale,
                color=_LEG_COLOURS[side], label=f"{side} foot")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(("fore-aft", "lateral", "normal")[component] + " force"
                  + (" / body weight" if body_weight else " (N)"))
    ax.legend()
    return ax
