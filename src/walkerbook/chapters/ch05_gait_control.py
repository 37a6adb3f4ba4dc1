"""Chapter 05 (paper 6, low-cost control of gait): the stored gain studies and basin slice as
typed views, and the verdicts of its claims ``P6.stabilize2d``, ``P6.stabilize3d``,
``P6.switch`` and ``P6.no_work``.

The verdicts take the stored studies and what the notebook computed live (designs, walks,
the switching run, switch audits); they judge, they simulate nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, NamedTuple

import numpy as np

from walkerlab.analysis.fits import linear_fit
from walkerlab.io import stored_complex

from ..claims import Criterion, Verdict

__all__ = ["AGREE", "CLOSE", "UNSTABLE", "Band", "GainStudy", "GaitSwitch", "LiveDesign",
           "RecoverySlice", "first_within", "no_work", "radius", "stabilize_2d", "stabilize_3d",
           "switch"]

#: A gait is "highly unstable" when its largest multiplier's modulus exceeds this.
UNSTABLE = 1.5
#: Largest distance of measured to predicted multipliers (4 largest) that counts as agreement.
AGREE = 1e-3
#: "On a gait": every section coordinate within this of it (the switching gaits are 0.06 apart).
CLOSE = 1e-4


def radius(mu) -> float:
    """Spectral radius: the largest modulus of the multipliers ``mu``."""
    return float(np.max(np.abs(mu)))


# --- the stored gain studies (paper6-gain-<gait>) --------------------------------------------

@dataclass(frozen=True)
class GainStudy:
    """A stored ``paper6-gain-<gait>`` study: multipliers predicted and measured along the ray
    of gains ``s k`` (``k`` the design), and the walks from a kick with and without the law.

    Attributes
    ----------
    scales : ndarray
        Gain scales ``s`` (1: the design).
    predicted, measured : ndarray of complex, shape (len(scales), n)
        Multipliers at each scale, predicted from the linearisation and measured by central
        differences of simulated strides.
    distance : ndarray
        Distance predicted to measured at each scale (four largest multipliers).
    step_check : dict
        Relative difference step (as text) -> the distance at the design measured with it.
    kick : float
        The kick of the walks' start coordinate (rad/s).
    controlled_distance, free_distance : ndarray
        Distances to the gait per stride, with and without the law.
    free_error : str or None
        Why the uncontrolled walk ended early (a fall), if it did.
    condition : ndarray
        Condition numbers of the five largest placed multipliers at the design.
    tolerance_gap : float
        Prediction at the default tolerances against the measurement's.
    kicks_survived : dict
        Kick tried (text) -> whether the controlled walk converged.
    """

    scales: np.ndarray
    predicted: np.ndarray
    measured: np.ndarray
    distance: np.ndarray
    step_check: dict
    kick: float
    controlled_distance: np.ndarray
    free_distance: np.ndarray
    free_error: str | None
    condition: np.ndarray
    tolerance_gap: float
    kicks_survived: dict

    @classmethod
    def from_stored(cls, d: Mapping) -> "GainStudy":
        return cls(np.asarray(d["scales"], dtype=float), stored_complex(d["predicted"]),
                   stored_complex(d["measured"]), np.asarray(d["distance"], dtype=float),
                   dict(d["step_check"]), float(d["kick"]),
                   np.asarray(d["controlled"]["distance"], dtype=float),
                   np.asarray(d["free"]["distance"], dtype=float), d["free"]["error"],
                   np.asarray(d["condition"], dtype=float), float(d["tolerance_gap"]),
                   dict(d["kicks_survived"]))

    @property
    def design(self) -> int:
        """Index of the designed gain (scale 1)."""
        return list(self.scales).index(1.0)

    @property
    def worst(self) -> float:
        """Worst distance predicted to measured over every gain."""
        return float(np.max(self.distance))

    @property
    def measured_at_design(self) -> np.ndarray:
        return self.measured[self.design]

    @property
    def step_distances(self) -> list[float]:
        """Distance at the design with the chosen step, then with each step of
        :attr:`step_check` (the last: the library's default step)."""
        return [float(self.distance[self.design])] + [float(v) for v in self.step_check.values()]

    @property
    def free_leaves(self) -> bool:
        """The uncontrolled walk falls, or ends farther from the gait than the kick."""
        return bool(self.free_error) or bool(self.free_distance[-1] > self.kick)

    def _step_criterion(self) -> Criterion:
        s = self.step_distances
        return Criterion("measurement at least 10x closer to the prediction at the chosen step "
                         "than at the default", s[0] < 0.1 * s[-1],
                         f"{s[0]:.1e} at the chosen step, {s[-1]:.1e} at the default")


@dataclass(frozen=True)
class LiveDesign:
    """What the notebook computes live for one gait.

    Attributes
    ----------
    open_loop : ndarray
        Uncontrolled multipliers.
    controlled : ndarray
        Multipliers predicted at the designed gain.
    walk : ndarray
        Distances to the gait per stride of the controlled walk from the study's kick.
    matches_stored : bool
        The live predicted multipliers equal the stored ones (rtol 1e-9) (the live walk is
        asserted equal to the stored one in the notebook).
    """

    open_loop: np.ndarray
    controlled: np.ndarray
    walk: np.ndarray
    matches_stored: bool


def _final(study: GainStudy, live: LiveDesign) -> float:
    return float(live.walk[-1] / study.kick)


# --- P6.stabilize2d, P6.stabilize3d -----------------------------------------------------------

def stabilize_2d(stored: Mapping[str, GainStudy], live: Mapping[str, LiveDesign]) -> Verdict:
    """``P6.stabilize2d``: the highly unstable 2D gaits A and C are stabilised by one foot turn
    per stride, and the predicted multipliers agree with simulation.

    Parameters
    ----------
    stored, live : mapping
        Gait name (``"A"``, ``"C"``) -> its stored study and its live design.
    """
    A, C = stored["A"], stored["C"]
    open_r = {n: radius(live[n].open_loop) for n in ("A", "C")}
    ctrl = {n: radius(live[n].controlled) for n in ("A", "C")}
    final = {n: _final(stored[n], live[n]) for n in ("A", "C")}
    worst = max(A.worst, C.worst)
    criteria = (
        Criterion(f"both gaits highly unstable (|mu| > {UNSTABLE})",
                  open_r["A"] > UNSTABLE and open_r["C"] > UNSTABLE,
                  f"|mu| A {open_r['A']:.3f}, C {open_r['C']:.3f}"),
        Criterion(f"measured multipliers agree with predicted (< {AGREE:g}, 4 largest, every gain)",
                  worst < AGREE, f"worst distance A {A.worst:.1e}, C {C.worst:.1e}"),
        A._step_criterion(),
        Criterion("controlled walks converge (< 0.1 x kick)", max(final.values()) < 0.1,
                  f"final distance A x{final['A']:.1e}, C x{final['C']:.1e} of the kick"),
        Criterion("without control the same starts leave the gait", A.free_leaves and C.free_leaves,
                  "; ".join(f"{n}: " + ("falls" if s.free_error else f"ends {s.free_distance[-1]:.3f} "
                                        f"away (kick {s.kick:g})") for n, s in (("A", A), ("C", C)))),
        Criterion("live designs and walks equal the stored ones (rtol 1e-9)",
                  all(live[n].matches_stored for n in ("A", "C")),
                  ", ".join(f"{n}: {'equal' if live[n].matches_stored else 'DIFFERENT'}" for n in ("A", "C"))),
    )
    return Verdict(
        "P6.stabilize2d",
        ours=f"gaits A (|mu| {open_r['A']:.3f}) and C ({open_r['C']:.3f}) controlled to {ctrl['A']:.3f} "
             f"and {ctrl['C']:.3f} by one foot turn per stride; worst predicted-measured distance "
             f"{worst:.1e} over {len(A.scales)} gains; walks from kicks of {A.kick} and {C.kick} rad/s: "
             f"distance x{final['A']:.1e} (A) and x{final['C']:.1e} (C) of the kick",
        criteria=criteria,
        evidence="root loci with measured multipliers, unit-circle plots, walk figures, tables")


def stabilize_3d(stored: GainStudy, live: LiveDesign) -> Verdict:
    """``P6.stabilize3d``: the same for the 3D toe-line walker's gait (yaw turn of the foot)."""
    open_r, ctrl = radius(live.open_loop), radius(live.controlled)
    measured = radius(stored.measured_at_design)
    final = _final(stored, live)
    criteria = (
        Criterion(f"gait highly unstable (|mu| > {UNSTABLE})", open_r > UNSTABLE, f"|mu| {open_r:.3f}"),
        Criterion("measured radius < 1 at the design", measured < 1, f"|mu| {measured:.4f}"),
        Criterion(f"measured multipliers agree with predicted (< {AGREE:g}, 4 largest, every gain)",
                  stored.worst < AGREE, f"worst distance {stored.worst:.1e}"),
        stored._step_criterion(),
        Criterion("controlled walk converges (< 0.1 x kick)", final < 0.1,
                  f"final distance x{final:.1e} of the kick"),
        Criterion("without control the same start leaves the gait", stored.free_leaves,
                  "falls" if stored.free_error else
                  f"ends {stored.free_distance[-1]:.3f} away (kick {stored.kick:g})"),
        Criterion("live design and walk equal the stored ones (rtol 1e-9)", live.matches_stored,
                  "equal" if live.matches_stored else "DIFFERENT"),
    )
    return Verdict(
        "P6.stabilize3d",
        ours=f"3D toe-line gait, 3 unstable multipliers (|mu| {open_r:.3f}), controlled to {ctrl:.3f} by "
             f"a yaw turn of the foot; worst predicted-measured distance {stored.worst:.1e}; walk from a "
             f"kick of {stored.kick} rad/s: x{final:.1e} of it in {len(live.walk) - 1} strides",
        criteria=criteria,
        evidence="3D root locus with measured multipliers, unit-circle plot, condition numbers, walk "
                 "figure, table")


# --- P6.switch ------------------------------------------------------------------------------

def first_within(distances, close: float = CLOSE) -> int | None:
    """Index of the first distance below ``close``, or ``None`` if none is."""
    below = np.asarray(distances) < close
    return int(np.argmax(below)) if np.any(below) else None


@dataclass(frozen=True)
class GaitSwitch:
    """The switching run: limping gait, then the symmetric gait's law from stride ``on``, the
    limping gait's law from stride ``back`` to stride ``end``; and the same return with the
    control switched off at ``back`` instead.

    Attributes
    ----------
    to_symmetric, to_limping : ndarray
        Distances to the two gaits per stride, ``0 .. end``.
    released : ndarray
        Distances to the limping gait per stride from ``back``, control off.
    turns : ndarray
        Foot turns of the run (rad).
    completed : bool
        The run walked all its strides.
    on, back, end : int
    close : float
        "On a gait" threshold (:data:`CLOSE`).
    """

    to_symmetric: np.ndarray
    to_limping: np.ndarray
    released: np.ndarray
    turns: np.ndarray
    completed: bool
    on: int
    back: int
    end: int
    close: float = CLOSE

    @property
    def reach_symmetric(self) -> int | None:
        """Controlled strides to come within :attr:`close` of the symmetric gait."""
        return first_within(self.to_symmetric[self.on:self.back + 1], self.close)

    @property
    def reach_limping(self) -> int | None:
        """Strides from ``back`` to come within :attr:`close` of the limping gait."""
        return first_within(self.to_limping[self.back:], self.close)

    @property
    def reach_released(self) -> int | None:
        """The same with the control switched off at ``back``."""
        return first_within(self.released, self.close)

    @property
    def stays_symmetric(self) -> bool:
        """Once on the symmetric gait, the run stays within :attr:`close` of it until ``back``."""
        k = self.reach_symmetric
        return k is not None and bool(np.all(self.to_symmetric[self.on + k:self.back + 1] < self.close))


def switch(run: GaitSwitch, limit: float) -> Verdict:
    """``P6.switch``: switching between the limping and the symmetric gait under control.

    Parameters
    ----------
    run : GaitSwitch
    limit : float
        The laws' actuator range (rad).
    """
    largest = float(np.max(np.abs(run.turns)))
    criteria = (
        Criterion("the run completes", run.completed, f"{run.end} strides" if run.completed else "fell"),
        Criterion("reaches the symmetric gait under its law and stays on it", run.stays_symmetric,
                  f"within {run.close:g} after {run.reach_symmetric} controlled strides"),
        Criterion("returns to the limping gait under its law", run.reach_limping is not None,
                  f"within {run.close:g} after {run.reach_limping} strides"),
        Criterion("the limping law brings it back faster than switching the control off",
                  bool(run.to_limping[run.end] < run.released[-1]),
                  f"distance at stride {run.end}: {run.to_limping[run.end]:.1e} under the law, "
                  f"{run.released[-1]:.1e} with the control off"),
        Criterion("the laws never saturate (the linear regime of the design)", largest < limit,
                  f"largest turn {largest:.4f} rad, limit {limit:g} rad"),
    )
    return Verdict(
        "P6.switch",
        ours=f"limping -> symmetric within {run.close:g} in {run.reach_symmetric} strides, back to limping "
             f"in {run.reach_limping} strides (control off instead: {run.reach_released}), by changing "
             f"reference and gain; largest foot turn {largest:.4f} rad",
        criteria=criteria,
        evidence="switching figure (distances, step durations, section)")


# --- P6.no_work -----------------------------------------------------------------------------

_WORDS = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}


def no_work(audits: Mapping) -> Verdict:
    """``P6.no_work``: every foot turn is made with the whole turned foot in the air and makes
    or breaks no contact (so, with massless foot points, it does no work).

    Parameters
    ----------
    audits : mapping
        Run name -> :func:`walkerlab.walkers.foot_control.switch_audit` of the run.
    """
    lowest = min(min(np.min(a.clearance_before), np.min(a.clearance_after)) for a in audits.values())
    in_air = all(np.all(a.clearance_before > 0) and np.all(a.clearance_after > 0) for a in audits.values())
    changes = sum(int(np.sum(a.contact_change)) for a in audits.values())
    switches = sum(a.angle_change.size for a in audits.values())
    criteria = (
        Criterion("every turned foot point is in the air just before and just after each turn",
                  bool(in_air), f"lowest clearance {1e3 * lowest:.1f} mm over {switches} turns"),
        Criterion("no turn makes or breaks a contact",
                  not any(np.any(a.contact_change) for a in audits.values()),
                  f"{changes} contact changes"),
    )
    return Verdict(
        "P6.no_work",
        ours=f"{switches} switches in {_WORDS.get(len(audits), len(audits))} runs, each made with the whole "
             f"turned foot in the air (clearance >= {1e3 * lowest:.1f} mm before and after) and no contact "
             "change; with massless foot points the work is then zero by construction",
        criteria=criteria,
        evidence="switch audit table; the zero work itself follows from the massless feet, not from a "
                 "measurement")


# --- the stored basin slice (paper6-basin-A) -------------------------------------------------

class Band(NamedTuple):
    """Shape of the region of recovery on a basin slice (units of the two offsets)."""

    slope: float           # least-squares du9 per du1 over the recovered starts (rad/s per m/s)
    reach_u9: float        # largest |du9| recovered (rad/s)
    reach_u1: float        # largest |du1| recovered (m/s)
    width: float           # widest row of recovered starts along u1 (m/s)
    cell: float            # grid spacing along u1 (m/s)


@dataclass(frozen=True)
class RecoverySlice:
    """The stored ``paper6-basin-A`` slice: starts with ``u1`` and ``u9`` perturbed.

    Attributes
    ----------
    du1, du9 : ndarray
        Offsets of the forward speed (m/s, columns) and the stance hip rate (rad/s, rows).
    converged, failed : ndarray of bool, shape (len(du9), len(du1))
        Recovered; fell or collapsed.
    returns : ndarray of int
        Strides to recover.
    seconds : float
        Compute time of the study.
    """

    du1: np.ndarray
    du9: np.ndarray
    converged: np.ndarray
    returns: np.ndarray
    failed: np.ndarray
    seconds: float

    @classmethod
    def from_stored(cls, d: Mapping) -> "RecoverySlice":
        da, db = (np.asarray(v) for v in d["offsets"])
        return cls(da, db, np.asarray(d["converged"]), np.asarray(d["returns"]),
                   np.asarray(d["failed"]), float(d["seconds"]))

    def probe_cells(self) -> list[tuple[int, int]]:
        """Three cells ``(r, c)`` worth recomputing: the slowest recovery, the recovered start
        farthest along ``u9``, and the lost start nearest the centre."""
        conv = self.converged
        centre = (len(self.du9) // 2, len(self.du1) // 2)
        rec = np.argwhere(conv)
        far = rec[np.argmax(np.abs(self.du9[rec[:, 0]]))] if conv.any() else centre
        lost = np.argwhere(~conv)
        near_lost = (lost[np.argmin(np.hypot(lost[:, 0] - centre[0], lost[:, 1] - centre[1]))]
                     if lost.size else centre)
        slowest = tuple(np.argwhere(self.returns == self.returns.max())[0])
        return [slowest, tuple(far), tuple(near_lost)]

    def band(self) -> Band:
        """The recovered starts' band: its slope, reach and width."""
        rec = np.argwhere(self.converged)
        cell = float(self.du1[1] - self.du1[0])
        widths = [np.sum(self.converged[r]) * cell for r in range(len(self.du9)) if self.converged[r].any()]
        return Band(linear_fit(self.du1[rec[:, 1]], self.du9[rec[:, 0]]).slope,
                    float(np.abs(self.du9[rec[:, 0]]).max()), float(np.abs(self.du1[rec[:, 1]]).max()),
                    float(max(widths)), cell)
