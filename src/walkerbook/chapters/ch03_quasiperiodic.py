"""Chapters 3 and 4 (grazing of a quasiperiodic attractor): typed views of the stored sweeps
of :mod:`walkerbook.studies.ch03_quasiperiodic` and of the chapter's live measurements, the
independent probe's reference numbers, and the verdicts of the claims ``P3.torus``,
``P3.grazing``, ``P3.dmap_prediction``, ``P3.lyapunov``, ``P4.circle_map`` and
``G.nordmark``.

Exponents are per forcing period, distances past grazing ``δ = σ_g − σ`` in the units of
``x``, rotation numbers in turns per forcing period.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walkerlab.analysis.fits import PowerLawFit, closest_rational, power_law_fit
from walkerbook.claims import Criterion, Verdict

__all__ = ["PROBE_RHO", "PROBE_SIGMA_G", "PROBE_STATES", "PROBE_LYAPUNOV", "PROBE_RHO_SHIFT",
           "classify", "kick_window_coordinate", "Torus", "Jumps", "AttractorSweep",
           "torus_verdict", "grazing_verdict", "dmap_verdict", "lyapunov_verdict",
           "circle_map_verdict", "nordmark_verdict"]

#: the independent probe's numbers (reference/vdp_probe.md): rotation number, grazing wall
PROBE_RHO = 0.6165832
PROBE_SIGMA_G = 2.161
#: the probe's classification of the post-grazing attractor per δ
PROBE_STATES = {1e-6: "locked", 3e-6: "chaotic", 1e-5: "chaotic", 3e-5: "locked",
                1e-4: "chaotic", 3e-4: "locked", 1e-3: "locked", 3e-3: "locked",
                1e-2: "locked"}
#: the probe's largest exponent per δ (per period)
PROBE_LYAPUNOV = {1e-6: -6.55e-5, 3e-6: 2.49e-4, 1e-5: 3.04e-4, 3e-5: -8.80e-4, 1e-4: 2.35e-3,
                  3e-4: -8.7e-3, 1e-3: -8.99e-4, 3e-3: -1.0e-4, 1e-2: -4.6e-2}
#: the probe's rotation-number shift ρ − ρ0 per δ
PROBE_RHO_SHIFT = {3e-6: 3.4e-7, 1e-5: 1.3e-6, 3e-5: 5.2e-6, 1e-4: 2.4e-5}

#: exponents within this of zero are undecided, where no spread is known (the circle map)
UNDECIDED = 1e-4


def classify(exponent, tolerance=UNDECIDED) -> np.ndarray:
    """``"chaotic"`` where the largest exponent exceeds ``tolerance``, ``"locked"`` where it
    is below ``−tolerance``, ``"undecided"`` in between (elementwise)."""
    le = np.asarray(exponent, dtype=float)
    return np.where(le > tolerance, "chaotic", np.where(le < -tolerance, "locked", "undecided"))


def kick_window_coordinate(circle, psi, delta: float, within: float = 1.2) -> np.ndarray:
    """Where in the circle map's kick window the phases ``psi`` (turns) fall:
    ``u = (ψ − ψ_g) / sqrt(δ/c)`` (``|u| < 1`` kicks), only those with ``|u| ≤ within``."""
    u = (np.mod(np.asarray(psi) - circle.psi_g + 0.5, 1.0) - 0.5) / np.sqrt(delta / circle.c)
    return u[np.abs(u) <= within]


@dataclass(frozen=True)
class Torus:
    """The measures of the wall-free attractor that ``P3.torus`` judges.

    Attributes
    ----------
    rho : float
        Rotation number from the whole section orbit (weighted Birkhoff average).
    rho_short : float
        The same from its first part (the convergence test).
    radial_rms, conjugacy_rms : float
        RMS residuals of the radial and conjugacy Fourier fits (units of the state).
    exponents : ndarray
        Lyapunov exponents of the flow per period, decreasing (the first is the phase's 0).
    """

    rho: float
    rho_short: float
    radial_rms: float
    conjugacy_rms: float
    exponents: np.ndarray

    @classmethod
    def from_setup(cls, setup, rho_short: float, exponents) -> "Torus":
        """From a :class:`~walkerbook.studies.ch03_quasiperiodic.GrazingSetup`."""
        return cls(setup.rho, rho_short, setup.curve.rms_residual,
                   setup.rotation_curve.rms_residual, np.sort(np.asarray(exponents))[::-1])


@dataclass(frozen=True)
class Jumps:
    """One period from the impacting points of the wall-free curve, per δ
    (:func:`~walkerbook.studies.ch03_quasiperiodic.one_iterate_jumps` rows)."""

    rows: tuple

    @property
    def deltas(self) -> np.ndarray:
        return self.column("delta")

    def column(self, name: str) -> np.ndarray:
        """One quantity over δ, e.g. ``"jump_sim"``."""
        return np.array([r[name] for r in self.rows])

    def fit(self, name: str) -> PowerLawFit:
        """Power law of ``name`` against δ."""
        return power_law_fit(self.deltas, self.column(name))

    def ratio(self, quantity: str) -> np.ndarray:
        """Predicted / simulated, for ``"speed"``, ``"jump"``, ``"phase"`` or ``"normal"``."""
        return self.column(f"{quantity}_pred") / self.column(f"{quantity}_sim")

    def largest_error(self, quantity: str, upto: float) -> float:
        """Largest ``|predicted / simulated − 1|`` for ``δ ≤ upto``."""
        sel = self.deltas <= upto
        return float(np.max(np.abs(self.ratio(quantity)[sel] - 1), initial=0.0))


@dataclass(frozen=True)
class AttractorSweep:
    """A stored sweep past grazing: the direct simulation (``paper3-post-grazing``) or the
    predicted map ``P0 ∘ D`` (``paper3-predicted``).

    Attributes
    ----------
    deltas, rho, d_max : ndarray
        δ, the rotation number and the largest distance from the wall-free curve.
    lyapunov : ndarray, shape (len(deltas), 2)
        Largest and transverse exponents (per period, or per iterate for the map).
    spread : ndarray or None
        The flow's running-estimate spread of the exponents (None for the map).
    rows : tuple of dict
        The stored rows (last section points ``points`` and their phases ``psi``).
    sigma_g, seconds : float
        The grazing wall position of the sweep and its compute time (s).
    from_cache : bool
    """

    deltas: np.ndarray
    rho: np.ndarray
    d_max: np.ndarray
    lyapunov: np.ndarray
    spread: np.ndarray | None
    rows: tuple
    sigma_g: float
    seconds: float
    from_cache: bool

    @classmethod
    def from_stored(cls, stored: dict) -> "AttractorSweep":
        rows = stored["rows"]
        spread = rows[0].get("lyapunov_spread") is not None
        return cls(np.array([r["delta"] for r in rows]), np.array([r["rho"] for r in rows]),
                   np.array([r["d_max"] for r in rows]),
                   np.array([r["lyapunov"] for r in rows]),
                   np.array([r["lyapunov_spread"] for r in rows]) if spread else None,
                   tuple(rows), stored["sigma_g"], stored["_seconds"], stored["_from_cache"])

    def d_max_law(self, upto: float = 1e-3) -> PowerLawFit:
        """Power law of ``d_max`` against δ for ``δ ≤ upto``."""
        sel = self.deltas <= upto
        return power_law_fit(self.deltas[sel], self.d_max[sel])

    @property
    def states(self) -> np.ndarray:
        """:func:`classify` of the largest exponent, undecided within its spread (at least
        :data:`UNDECIDED`)."""
        spread = self.spread if self.spread is not None else np.zeros(len(self.deltas))
        return classify(self.lyapunov[:, 0], np.maximum(spread, UNDECIDED))

    def points(self, delta: float) -> tuple:
        """The last section points (shape (k, 2)) and their phases (turns) at ``delta``."""
        row = self.rows[list(self.deltas).index(delta)]
        return np.array(row["points"]), np.array(row["psi"])


def _between(deltas, low, high):
    return (deltas >= low) & (deltas <= high)


# ---- verdicts ---------------------------------------------------------------------------------

def torus_verdict(torus: Torus) -> Verdict:
    """``P3.torus``: the wall-free attractor is a quasiperiodic torus."""
    t, le = torus, torus.exponents
    near = closest_rational(t.rho, 1000)
    criteria = (
        Criterion("points on one smooth closed curve (radial fit rms < 1e-6)",
                  t.radial_rms < 1e-6, f"rms {t.radial_rms:.1e}"),
        Criterion("motion on it conjugate to rotation by rho (conjugacy rms < 1e-6)",
                  t.conjugacy_rms < 1e-6, f"rms {t.conjugacy_rms:.1e}"),
        Criterion("rotation number converged (5000 vs 20000 iterates < 1e-10)",
                  abs(t.rho_short - t.rho) < 1e-10,
                  f"difference {abs(t.rho_short - t.rho):.1e} turns per period"),
        Criterion("not locked to a rational p/q with q <= 1000 (|rho - p/q| > 1e-9)",
                  near.gap > 1e-9, f"closest {near.p}/{near.q}, {near.gap:.1e} away"),
        Criterion("one zero exponent on the section (|LE| < 1e-3 per period)",
                  abs(le[1]) < 1e-3, f"LE {le[1]:+.1e} per period"),
        Criterion("attracting (second exponent < -0.1 per period)", le[2] < -0.1,
                  f"LE {le[2]:.4f} per period"),
        Criterion("agrees with the probe's rho within 1e-6", abs(t.rho - PROBE_RHO) < 1e-6,
                  f"rho {t.rho:.10f} vs {PROBE_RHO}"),
    )
    return Verdict("P3.torus",
                   f"rho = {t.rho:.10f}; section exponents {le[1]:.1e}, {le[2]:.4f} per period",
                   criteria, "stroboscopic section, radial and conjugacy Fourier fits, "
                   "Lyapunov spectrum of the flow")


def grazing_verdict(grazing, *, h_min: float, impacts_above: int,
                    impacts_below: int) -> Verdict:
    """``P3.grazing``: the grazing wall position located and confirmed.

    Parameters
    ----------
    grazing : walkerlab.analysis.grazing.GrazingPoint
    h_min : float
        Smallest clearance along the section curve through the grazing point, wall at σ_g.
    impacts_above, impacts_below : int
        Impacts of direct simulations with the wall 1e-6 above and below σ_g.
    """
    g = grazing
    criteria = (
        Criterion("apex fit at or above every sampled apex", g.value >= g.sampled_max,
                  f"fit {g.value:.10f}, largest sample {g.sampled_max:.10f}"),
        Criterion("clearance of the section curve vanishes at sigma_g (|h_min| < 1e-8)",
                  abs(h_min) < 1e-8, f"h_min {h_min:.1e}"),
        Criterion("no impact with the wall 1e-6 above sigma_g", impacts_above == 0,
                  f"{impacts_above} impacts in 20000 periods"),
        Criterion("impacts with the wall 1e-6 below sigma_g", impacts_below > 0,
                  f"{impacts_below} impacts in 20000 periods"),
        Criterion("agrees with the probe's 2.161 (within 1e-3)",
                  abs(g.value - PROBE_SIGMA_G) < 1e-3, f"sigma_g {g.value:.6f}"),
    )
    return Verdict("P3.grazing", f"sigma_g = {g.value:.9f} at theta_g = {g.phase:.5f} rad",
                   criteria, "apex-curve fit; clearance along the section curve; simulations "
                   "1e-6 either side")


def dmap_verdict(jumps: Jumps, simulated: AttractorSweep, predicted: AttractorSweep,
                 rho0: float) -> Verdict:
    """``P3.dmap_prediction``: the discontinuity mapping against direct simulation, over one
    period and on the attractor past grazing (``rho0``: the wall-free rotation number)."""
    sim_law, pred_law = simulated.d_max_law(), predicted.d_max_law()
    phase, normal = jumps.fit("phase_sim"), jumps.fit("normal_sim")
    jump, jump_pred = jumps.fit("jump_sim"), jumps.fit("jump_pred")
    deltas = simulated.deltas
    d_err = np.abs(predicted.d_max / simulated.d_max - 1)[deltas <= 1e-4]
    mid = _between(deltas, 1e-5, 1e-3)
    rho_err = np.abs((predicted.rho - rho0) / (simulated.rho - rho0) - 1)[mid]
    criteria = (
        Criterion("impact speed predicted within 2 % (delta <= 1e-4)",
                  jumps.largest_error("speed", 1e-4) < 0.02,
                  f"largest error {jumps.largest_error('speed', 1e-4):.2%}"),
        Criterion("one-period jump predicted within 2 % (delta <= 1e-4)",
                  jumps.largest_error("jump", 1e-4) < 0.02,
                  f"largest error {jumps.largest_error('jump', 1e-4):.2%}"),
        Criterion("phase jump ~ sqrt(delta) (exponent 0.5 +- 0.05)",
                  abs(phase.exponent - 0.5) < 0.05, f"exponent {phase.exponent:.3f}"),
        Criterion("normal part ~ delta (exponent 1 +- 0.05)", abs(normal.exponent - 1.0) < 0.05,
                  f"exponent {normal.exponent:.3f}"),
        Criterion("normal part predicted within 15 % (delta <= 1e-5)",
                  jumps.largest_error("normal", 1e-5) < 0.15,
                  f"largest error {jumps.largest_error('normal', 1e-5):.1%}"),
        Criterion("D_max linear in delta, simulated and predicted (exponents 1 +- 0.1)",
                  abs(sim_law.exponent - 1) < 0.1 and abs(pred_law.exponent - 1) < 0.1,
                  f"exponents {sim_law.exponent:.3f} and {pred_law.exponent:.3f} "
                  "(delta <= 1e-3)"),
        Criterion("D_max predicted within 25 % (delta <= 1e-4)", bool(np.all(d_err < 0.25)),
                  f"largest error {np.max(d_err, initial=0.0):.1%}"),
        Criterion("rotation shift predicted within 25 % (1e-5 <= delta <= 1e-3)",
                  bool(np.all(rho_err < 0.25)),
                  f"largest error {np.max(rho_err, initial=0.0):.1%}"),
    )
    return Verdict("P3.dmap_prediction",
                   f"jump {jump.prefactor:.2f} delta^{jump.exponent:.3f} (ZDM "
                   f"{jump_pred.prefactor:.2f} delta^{jump_pred.exponent:.3f}); D_max "
                   f"{sim_law.prefactor:.2f} delta^{sim_law.exponent:.3f} simulated, "
                   f"{pred_law.prefactor:.2f} delta^{pred_law.exponent:.3f} predicted",
                   criteria, "one-period jumps from the wall-free curve; stored post-grazing "
                   "sweeps of the flow and of P0 o D")


def lyapunov_verdict(exponents_before, simulated: AttractorSweep) -> Verdict:
    """``P3.lyapunov``: exponents before grazing (``exponents_before``, decreasing, per
    period, the phase's zero first) and across the sweep."""
    le0 = np.asarray(exponents_before)
    states, le = simulated.states, simulated.lyapunov
    shift = np.abs(le[:, 1] - le0[2])
    probe = np.mean([PROBE_STATES[d] == s for d, s in zip(simulated.deltas, states)])
    count = {s: int(np.sum(states == s)) for s in ("locked", "chaotic")}
    criteria = (
        Criterion("zero exponent before grazing (|LE1| < 1e-3)", abs(le0[1]) < 1e-3,
                  f"LE1 {le0[1]:+.1e} per period"),
        Criterion("locked windows past grazing (LE1 < 0)", count["locked"] > 0,
                  f"{count['locked']} of {len(states)} deltas locked"),
        Criterion("chaotic windows past grazing (LE1 > 0)", count["chaotic"] > 0,
                  f"{count['chaotic']} of {len(states)} deltas chaotic"),
        Criterion("transverse exponent barely changed (within 0.03)",
                  bool(np.all(shift < 0.03)), f"largest change {shift.max():.4f} per period"),
    )
    return Verdict("P3.lyapunov",
                   "LE1 per period " + ", ".join(f"{d:g}: {e:+.1e}"
                                                 for d, e in zip(simulated.deltas, le[:, 0]))
                   + f"; LE2 {le[:, 1].min():.3f}..{le[:, 1].max():.3f}",
                   criteria, "QR method with saltation matrices, 20000 periods per delta; "
                   f"classification agrees with the probe at {probe:.0%} of the deltas")


def circle_map_verdict(circle, scan: dict, simulated: AttractorSweep, rho0: float,
                       fine_error: float) -> Verdict:
    """``P4.circle_map``: the circle map against the flow at the sweep's δ.

    Parameters
    ----------
    circle : walkerlab.GrazingCircleMap
        Its coefficients are reported.
    scan : dict
        ``circle.scan(simulated.deltas, ...)``: ``"rotation"`` and ``"lyapunov"`` per δ.
    simulated : AttractorSweep
    rho0 : float
        The wall-free rotation number.
    fine_error : float
        Median relative difference of ρ − ρ0, circle map against flow, on a fine δ grid
        (reported only).
    """
    ratio = (np.asarray(scan["rotation"]) - rho0) / (simulated.rho - rho0)
    rho_err = np.abs(ratio - 1)[_between(simulated.deltas, 1e-5, 1e-3)]
    states = classify(scan["lyapunov"])
    agree = float(np.mean(states == simulated.states))
    criteria = (
        Criterion("rotation shift within 20 % of the flow's (1e-5 <= delta <= 1e-3)",
                  bool(np.all(rho_err < 0.2)), f"largest difference {np.max(rho_err):.1%}"),
        Criterion("shows locked and chaotic windows, like the flow",
                  bool(np.any(states == "locked") and np.any(states == "chaotic")),
                  f"{np.sum(states == 'locked')} locked, {np.sum(states == 'chaotic')} "
                  f"chaotic of {len(states)} deltas"),
        Criterion("locked/chaotic classification agrees with the flow at >= 2/3 of the deltas",
                  agree >= 2 / 3, f"agrees at {agree:.0%}"),
    )
    return Verdict("P4.circle_map",
                   f"rho={circle.rho:.7f}, psi_g={circle.psi_g:.4f}, c={circle.c:.3f}, "
                   f"kappa={circle.kappa:.4f}; rho shift within {np.max(rho_err):.0%} of the "
                   f"flow's (median {fine_error:.1%} on a 40-point grid); classification "
                   f"agrees at {agree:.0%}",
                   criteria, "circle map with coefficients from the flow; orbit diagrams side "
                   "by side; rotation numbers and exponents at the sweep's deltas")


def nordmark_verdict(scans: dict) -> Verdict:
    """``G.nordmark``: robust chaos of the square-root map for ``2/3 < λ < 1``, periodic
    windows below. ``scans``: λ -> :class:`walkerlab.analysis.grazing.SquareRootScan` over
    ``μ`` in [1e-6, 0.1], for λ = 0.2, 0.5, 0.8 and 0.9."""
    chaos = {lam: float(np.mean(s.chaotic(1e-3))) for lam, s in scans.items()}
    chaos_small = {lam: float(np.mean(s.chaotic(1e-3)[s.mu <= 1e-2]))
                   for lam, s in scans.items()}
    periodic = {lam: float(np.mean(s.lyapunov < -1e-3)) for lam, s in scans.items()}
    criteria = (
        Criterion("robust chaos for lambda = 0.8 and 0.9 (exponent > 0 at every mu <= 1e-2)",
                  chaos_small[0.8] == 1.0 and chaos_small[0.9] == 1.0,
                  f"chaotic at {chaos_small[0.8]:.1%} and {chaos_small[0.9]:.1%} of mu"),
        Criterion("periodic windows for lambda = 0.5", periodic[0.5] > 0.05,
                  f"exponent < -1e-3 at {periodic[0.5]:.1%} of mu"),
        Criterion("periodic for small lambda = 0.2 (exponent < 0 at >= 95 % of mu)",
                  periodic[0.2] >= 0.95, f"exponent < -1e-3 at {periodic[0.2]:.1%} of mu"),
    )
    return Verdict("G.nordmark",
                   "chaotic fraction of mu in [1e-6, 1e-2]: "
                   + ", ".join(f"lambda {lam}: {v:.0%}" for lam, v in chaos_small.items())
                   + "; in [1e-6, 0.1]: " + ", ".join(f"{v:.1%}" for v in chaos.values()),
                   criteria, "square_root_map_scan over 500 mu in [1e-6, 0.1], 6000 iterates each")
