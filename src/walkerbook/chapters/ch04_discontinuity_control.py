"""Chapter 04 (paper 5, control through a discontinuity): the stored basin slices as typed
views, the transients and switches the chapter simulates, and the verdicts of its claims
``P5.predicted_multipliers``, ``P5.stabilize``, ``P5.basin`` and ``P5.switching``.

The verdicts take what the notebook computed (distances of predicted to measured
multipliers, simulated distances to the motions) and the stored basin grids; they judge, they
simulate nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from walkerlab.analysis.fits import contraction_rate

from ..claims import Criterion, Verdict

__all__ = ["AGREE", "BasinSlice", "Transient", "basin", "basin_slices", "is_period_two",
           "predicted_multipliers", "stabilize", "switching", "trap_gaps"]

#: Largest distance of predicted to measured multipliers that counts as agreement.
AGREE = 1e-6


# --- P5.predicted_multipliers ------------------------------------------------------------

def trap_gaps(trap: Mapping) -> tuple[float, float]:
    """The trap table's two numbers: the worst distance of the corrected prediction (with
    ``b0``) to the measured multipliers, and the largest error of the naive prediction
    (``A + b k^T`` alone) in the spectral radius.

    Parameters
    ----------
    trap : mapping
        ``(model, law name) -> {"err", "naive", "meas", ...}``: ``err`` the distance of the
        corrected prediction to the measurement, ``naive`` and ``meas`` multipliers; the naive
        laws' names start with ``"naive"``.

    Returns
    -------
    corrected, naive_gap : float
        Dimensionless (multipliers).
    """
    corrected = max(v["err"] for v in trap.values())
    naive_gap = max(abs(np.max(np.abs(v["naive"])) - np.max(np.abs(v["meas"])))
                    for k, v in trap.items() if k[1].startswith("naive"))
    return float(corrected), float(naive_gap)


def predicted_multipliers(worst: Mapping[str, float], naive_gap: float, b_error: float,
                          gains: int) -> Verdict:
    """``P5.predicted_multipliers``: controlled multipliers predicted from the uncontrolled orbit
    agree with those measured from simulations.

    Parameters
    ----------
    worst : mapping
        Worst distance predicted to measured for each comparison: ``"printer, unstable
        motion"``, ``"printer, stable motion"``, ``"hopper, unstable hop"``, ``"hopper,
        stable hop"`` (root loci) and ``"trap (corrected prediction)"``.
    naive_gap : float
        Largest error of the naive prediction in the spectral radius (:func:`trap_gaps`).
    b_error : float
        Relative difference of ``b`` from the variational equations to ``b`` from central
        differences of simulated returns.
    gains : int
        Gains measured along each root locus.
    """
    printer = max(worst["printer, unstable motion"], worst["printer, stable motion"])
    hopper = max(worst["hopper, unstable hop"], worst["hopper, stable hop"])
    trap = worst["trap (corrected prediction)"]
    criteria = (
        Criterion("printer loci agree (< 1e-6)", printer < AGREE, f"worst distance {printer:.1e}"),
        Criterion("hopper loci agree (< 1e-6)", hopper < AGREE, f"worst distance {hopper:.1e}"),
        Criterion("with a hidden state, the corrected prediction agrees (< 1e-6)", trap < AGREE,
                  f"worst distance {trap:.1e}"),
        Criterion("the naive prediction is measurably wrong there (> 0.1)", naive_gap > 0.1,
                  f"spectral radius off by up to {naive_gap:.2f}"),
        Criterion("b equals the response of simulated returns (< 1e-6)", b_error < AGREE,
                  f"relative difference {b_error:.1e}"),
    )
    return Verdict(
        "P5.predicted_multipliers",
        ours=f"worst distance predicted to measured {max(worst.values()):.1e} over {len(worst) - 1} "
             f"root loci of {gains} gains each and the trap table; b against simulated returns "
             f"{b_error:.1e}",
        criteria=criteria,
        evidence="eigenvalues of the closed-loop linearisation from the uncontrolled orbit, against "
                 "central differences of the simulated closed-loop return map; root-locus figures "
                 "and the trap table")


# --- P5.stabilize ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Transient:
    """Distances ``max|z_k - z*|`` to a motion over the returns ``k`` from one perturbed start,
    with and without a control law.

    Attributes
    ----------
    controlled, uncontrolled : ndarray
        Distances (section coordinates' units) at returns ``0 .. n``.
    window : (int, int)
        Returns between which the controlled rate is measured (after the transient of the
        faster placed multipliers, before the distances reach rounding).
    """

    controlled: np.ndarray
    uncontrolled: np.ndarray
    window: tuple[int, int]

    @property
    def rate(self) -> float:
        """Controlled factor per return over :attr:`window` (the dominant closed-loop
        multiplier's modulus)."""
        return contraction_rate(self.controlled, *self.window)

    def _span(self, d) -> str:
        return f"{d[0]:.1e} -> {d[-1]:.1e}"

    def stabilised(self, name: str) -> Criterion:
        """The controlled distance falls by 1e8 while the uncontrolled one grows."""
        c, u = self.controlled, self.uncontrolled
        return Criterion(f"{name} stabilised", bool(c[-1] < 1e-8 * c[0] and u[-1] > u[0]),
                         f"controlled {self._span(c)}, uncontrolled {self._span(u)}")

    def destabilised(self, name: str, placed: float = 1.3) -> Criterion:
        """The controlled distance grows at the placed multiplier (within 0.01) while the
        uncontrolled one decays."""
        u = self.uncontrolled
        return Criterion(f"{name} destabilised", bool(abs(self.rate - placed) < 0.01 and u[-1] < u[0]),
                         f"controlled growth x{self.rate:.4f} per return (placed {placed:g}), "
                         f"uncontrolled {self._span(u)}")


def stabilize(printer_unstable: Transient, printer_stable: Transient,
              hopper_unstable: Transient, hopper_stable: Transient) -> Verdict:
    """``P5.stabilize``: the unstable motions are stabilised and the stable ones destabilised,
    in simulations of the controlled printer and hopper."""
    return Verdict(
        "P5.stabilize",
        ours=f"printer: unstable motion contracts x{printer_unstable.rate:.3f}/period under control, "
             f"stable one grows x{printer_stable.rate:.3f}; hopper: x{hopper_unstable.rate:.3f} and "
             f"x{hopper_stable.rate:.3f}",
        criteria=(printer_unstable.stabilised("printer unstable motion"),
                  printer_stable.destabilised("printer stable motion"),
                  hopper_unstable.stabilised("hopper unstable hop"),
                  hopper_stable.destabilised("hopper stable hop")),
        evidence="controlled simulations from perturbed motions, with and without the laws")


# --- P5.basin -------------------------------------------------------------------------------

@dataclass(frozen=True)
class BasinSlice:
    """One stored basin slice: which starts on a 2D slice of the section reach the motion.

    Attributes
    ----------
    title : str
    model : str
        ``"printer"`` or ``"hopper"``.
    coordinates : (str, str)
        The section coordinates of the slice's axes.
    axes : (ndarray, ndarray)
        Grid values along the two coordinates.
    grid : ndarray of bool, shape (len(axes[1]), len(axes[0]))
        ``grid[r, c]``: the start ``(axes[0][c], axes[1][r])`` is attracted.
    z : ndarray
        The motion on the section.
    limit : float or None
        Actuator range of the law (``None``: no control).
    """

    title: str
    model: str
    coordinates: tuple[str, str]
    axes: tuple[np.ndarray, np.ndarray]
    grid: np.ndarray
    z: np.ndarray
    limit: float | None

    @property
    def fraction(self) -> float:
        """Fraction of the slice attracted."""
        return float(self.grid.mean())

    @property
    def extent(self) -> list[float]:
        """``[left, right, bottom, top]`` for ``imshow``."""
        a, b = self.axes
        return [a[0], a[-1], b[0], b[-1]]

    def around(self) -> np.ndarray:
        """The 3x3 block of verdicts around the grid cell nearest to the motion."""
        c = int(np.argmin(np.abs(self.axes[0] - self.z[0])))
        r = int(np.argmin(np.abs(self.axes[1] - self.z[1])))
        return self.grid[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2]

    def sample(self, count: int = 8) -> list[tuple[int, int]]:
        """``count`` grid cells ``(r, c)``, half attracted and half not, evenly spread over
        each kind (for a live recomputation)."""
        picks = []
        for flag in (True, False):
            idx = np.argwhere(self.grid == flag)
            picks += [tuple(idx[j]) for j in
                      np.linspace(0, len(idx) - 1, min(count // 2, len(idx))).astype(int)]
        return picks


def _limit(name: str) -> float:
    return float(name.split()[-1])          # stored names are "limit <range>"


def basin_slices(printer: Mapping, hopper: Mapping) -> list[BasinSlice]:
    """The chapter's five slices from the stored studies ``paper5-printer-basins`` and
    ``paper5-hopper-basins``: the printer's stable motion without control, its unstable
    motion under the law with each actuator range, the hopper's unstable hop likewise."""
    pa = (np.asarray(printer["x"]), np.asarray(printer["v"]))
    ha = (np.asarray(hopper["y"]), np.asarray(hopper["v"]))
    slices = [BasinSlice("printer, stable motion, no control", "printer", ("x", "v"), pa,
                         np.array(printer["uncontrolled"], dtype=bool),
                         np.asarray(printer["stable"]), None)]
    slices += [BasinSlice(f"printer, unstable motion stabilised, gap {name}", "printer", ("x", "v"),
                          pa, np.array(grid, dtype=bool), np.asarray(printer["unstable"]), _limit(name))
               for name, grid in printer["controlled"].items()]
    slices += [BasinSlice(f"hopper, unstable hop stabilised, pad {name} m", "hopper", ("y", "v"),
                          ha, np.array(grid, dtype=bool), np.asarray(hopper["orbit"]), _limit(name))
               for name, grid in hopper["controlled"].items()]
    return slices


def basin(slices: Sequence[BasinSlice], live: Mapping[str, tuple[int, int]]) -> Verdict:
    """``P5.basin``: the controlled motions have basins, which a limited actuator shrinks.

    Parameters
    ----------
    slices : sequence of BasinSlice
        :func:`basin_slices`.
    live : mapping
        Slice name -> ``(agreeing, recomputed)``: live recomputations of stored grid points.
    """
    controlled = [s for s in slices if s.limit is not None]
    models = list(dict.fromkeys(s.model for s in controlled))
    by_range = {m: sorted((s for s in controlled if s.model == m), key=lambda s: s.limit)
                for m in models}
    centres = {s.title: bool(s.around()[1, 1]) for s in controlled}
    widest = {m: bool(v[-1].around().all()) for m, v in by_range.items()}
    shrinks = {m: all(a.fraction < b.fraction for a, b in zip(v, v[1:])) for m, v in by_range.items()}
    agree = sum(a for a, _ in live.values())
    total = sum(n for _, n in live.values())
    sizes = {m: "x".join(str(len(a)) for a in v[0].axes) for m, v in by_range.items()}
    criteria = (
        Criterion("the grid cell of every controlled motion is attracted", all(centres.values()),
                  f"{sum(centres.values())} of {len(centres)} slices"),
        Criterion("with the wider actuator range its 3x3 grid neighbourhood is attracted",
                  all(widest.values()),
                  "; ".join(f"{m} (range {v[-1].limit:g}): {int(v[-1].around().sum())} of "
                            f"{v[-1].around().size} cells" for m, v in by_range.items())),
        Criterion("a limited actuator shrinks the basin (both models)", all(shrinks.values()),
                  "; ".join(f"{m}: " + " < ".join(f"{s.fraction:.3f} (range {s.limit:g})" for s in v)
                            for m, v in by_range.items())),
        Criterion("live points agree with the stored grids", all(a == n for a, n in live.values()),
                  f"{agree} of {total} points"),
    )
    return Verdict(
        "P5.basin",
        ours="; ".join(f"{s.title}: {s.fraction:.2f}" for s in slices),
        criteria=criteria,
        evidence=f"walkerbook.studies.ch04_discontinuity_control basin grids ({sizes.get('printer')} "
                 f"printer, {sizes.get('hopper')} hopper), {total} points recomputed live")


# --- P5.switching ---------------------------------------------------------------------------

def is_period_two(z, k: int, tol: float = 1e-6) -> bool:
    """Whether the section states ``z`` repeat every second return at return ``k`` and not at
    every return: ``max|z_k - z_{k-2}| < tol < max|z_k - z_{k-1}|`` (section units)."""
    z = np.asarray(z)
    return bool(np.max(np.abs(z[k] - z[k - 2])) < tol < np.max(np.abs(z[k] - z[k - 1])))


def switching(to_unstable, to_stable, printer_back: int, hop_z, hop_distance,
              hop_on: int, hop_off: int) -> Verdict:
    """``P5.switching``: the control switches between periodic motions.

    Parameters
    ----------
    to_unstable, to_stable : array_like
        The printer's distances to its unstable and stable motions per period, under a law
        for the unstable motion up to period ``printer_back`` and one for the stable motion
        after it.
    printer_back : int
        Period at which the law for the stable motion takes over.
    hop_z : array_like, shape (n + 1, 4)
        The hopper's section states per hop, from its period-2 hop, the law on from hop
        ``hop_on`` to hop ``hop_off``.
    hop_distance : array_like
        Distances of ``hop_z`` to the period-1 hop.
    """
    to_unstable, to_stable = np.asarray(to_unstable), np.asarray(to_stable)
    hop_distance = np.asarray(hop_distance)
    before = is_period_two(hop_z, hop_on - 2)
    held = bool(hop_distance[hop_off - 1] < 1e-8)
    after = is_period_two(hop_z, len(hop_z) - 1)
    criteria = (
        Criterion("printer: to the unstable motion", bool(to_unstable[printer_back] < 1e-6),
                  f"distance {to_unstable[printer_back]:.1e} at period {printer_back}"),
        Criterion("printer: back to the stable motion", bool(to_stable[-1] < 1e-6),
                  f"distance {to_stable[-1]:.1e} at period {len(to_stable) - 1}"),
        Criterion("hopper: period-2 hop to the period-1 hop", before and held,
                  f"period 2 before hop {hop_on}: {before}; distance to the period-1 hop at hop "
                  f"{hop_off - 1}: {hop_distance[hop_off - 1]:.1e}"),
        Criterion("hopper: back to period 2 when released", after,
                  f"period 2 at hop {len(hop_z) - 1}: {after}"),
    )
    return Verdict(
        "P5.switching",
        ours=f"printer stable -> unstable -> stable ({to_unstable[printer_back]:.0e}, "
             f"{to_stable[-1]:.0e}); hopper period 2 -> 1 -> 2",
        criteria=criteria,
        evidence="controlled simulations with a schedule of laws")
