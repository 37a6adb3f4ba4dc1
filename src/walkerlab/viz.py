"""Figures: bifurcation diagrams, multipliers, trajectories.

Every function draws on a matplotlib ``Axes`` it is given (or a new one) and returns it, so
figures compose. Stable parts of a branch are solid, unstable parts dashed; located
bifurcations are marked and labelled.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["plot_branch", "plot_multipliers", "plot_unit_circle", "BIFURCATION_STYLE"]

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


def plot_branch(branch, y: int | Callable = 0, ax=None, *, color=None, label=None,
                annotate: bool = True, labels: dict | None = None):
    """Draw a branch against its parameter: solid where stable, dashed where unstable.

    Parameters
    ----------
    branch : walkerlab.Branch
    y : int or callable
        Coordinate index of ``z`` to plot, or ``y(point) -> float`` for a BranchPoint.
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
    value = (lambda pt: pt.z[y]) if isinstance(y, (int, np.integer)) else y
    lam = branch.parameter_values
    vals = np.array([value(pt) for pt in branch.points])
    stable = branch.stable
    line = None
    for i, j, st in _runs(stable):
        kw = dict(color=color if line is None else line.get_color(), lw=1.8 if st else 1.2,
                  ls="-" if st else "--")
        (ln,) = ax.plot(lam[i:j + 1], vals[i:j + 1],
                        label=label if line is None else None, **kw)
        line = line or ln
    if annotate:
        for k, b in enumerate(branch.bifurcations):
            marker, short = BIFURCATION_STYLE.get(b.kind, ("x", b.kind))
            text = (labels or {}).get(k, short)
            ax.plot(b.parameter, value(b.point), marker, color="k", ms=6, mfc="w", zorder=5)
            ax.annotate(text, (b.parameter, value(b.point)), textcoords="offset points",
                        xytext=(5, 5), fontsize=9)
    ax.set_xlabel(branch.parameter)
    return ax


def plot_multipliers(branch, ax=None, *, color=None, count: int | None = None,
                     log: bool = False):
    """Moduli of the Floquet multipliers along a branch, with the unit level marked.

    Parameters
    ----------
    branch : walkerlab.Branch
    ax : Axes, optional
    color : optional
    count : int, optional
        Plot only the ``count`` largest multipliers.
    log : bool
        Logarithmic modulus axis.
    """
    ax = _axes(ax)
    lam = branch.parameter_values
    mods = np.abs(branch.multipliers)
    k = mods.shape[1] if count is None else count
    for c in range(k):
        ax.plot(lam, mods[:, c], ".-", ms=3, lw=0.8, color=color)
    ax.axhline(1.0, color="k", lw=0.8)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel(branch.parameter)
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
