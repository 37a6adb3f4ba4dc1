"""Chapter 2 (normal forms near infinite foot width): typed views of the stored studies of
:mod:`walkerbook.studies.ch02_normal_forms`, and the verdicts of the claims ``P2.example``,
``P2.singular_limit`` and ``P2.accuracy``.

The views read the stored results (complex multipliers decoded, rows turned into arrays)
and evaluate the stored normal forms where the chapter compares them with simulations; the
verdicts judge the numbers with the chapter's criteria, each returned with the value it
judged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walkerlab.analysis.normal_forms import CentreManifold, observed_order
from walkerlab.io import stored_complex
from walkerbook.claims import Criterion, Verdict

__all__ = ["WidthScan", "SlowMultiplierGrid", "ReducedTerm", "reduced_terms", "HeadingSteps",
           "AsymmetricDrift", "AsymmetricGait", "Accuracy", "normal_form_multiplier",
           "example_verdict", "singular_limit_verdict", "accuracy_verdict"]

#: the walker's height (m): "still valid for widths of the order of the walker's height"
WALKER_HEIGHT = 0.84


@dataclass(frozen=True)
class WidthScan:
    """The half map's multipliers at each foot half-width (study ``paper2-widths``).

    Attributes
    ----------
    widths : ndarray
        Foot half-widths ``w`` (m).
    slow : ndarray
        The heading multiplier (the lateral one nearest −1).
    fast : tuple of ndarray
        Moduli of the other lateral multipliers, per width.
    planar : tuple of ndarray
        The planar block's multipliers (complex), per width.
    residual : ndarray
        Largest ``|F(z0) − z0|`` of the 2D gait at each width.
    """

    widths: np.ndarray
    slow: np.ndarray
    fast: tuple
    planar: tuple
    residual: np.ndarray

    @classmethod
    def from_stored(cls, stored: dict) -> "WidthScan":
        rows = stored["rows"]
        return cls(np.array([r["foot_half_width"] for r in rows]),
                   np.array([r["slow"] for r in rows]),
                   tuple(np.abs(stored_complex(r["fast"])) for r in rows),
                   tuple(stored_complex(r["planar"]) for r in rows),
                   np.array([r["residual"] for r in rows]))

    @property
    def fast_max(self) -> dict:
        """Width (m) -> largest fast lateral multiplier."""
        return {float(w): float(np.max(f)) for w, f in zip(self.widths, self.fast)}

    def planar_deviation(self, reference) -> float:
        """Largest difference of the six planar multipliers, at any width, from ``reference``
        (the 2D walker's multipliers)."""
        ref = np.sort_complex(np.asarray(reference)[:6])
        return float(max(np.max(np.abs(np.sort_complex(p[:6]) - ref)) for p in self.planar))


@dataclass(frozen=True)
class SlowMultiplierGrid:
    """The heading multiplier on the fine grid of ``ε = 1/w`` (study ``paper2-slow-multiplier``).

    Attributes
    ----------
    eps : ndarray
        Inverse foot half-widths (1/m).
    slow : ndarray
        Heading multiplier of the half map.
    """

    eps: np.ndarray
    slow: np.ndarray

    @classmethod
    def from_stored(cls, stored: dict) -> "SlowMultiplierGrid":
        rows = stored["rows"]
        return cls(np.array([r["eps"] for r in rows]), np.array([r["slow"] for r in rows]))

    @property
    def widths(self) -> np.ndarray:
        """Foot half-widths ``1/ε`` (m)."""
        return 1.0 / self.eps


def heading_envelope(scan: WidthScan, grid: SlowMultiplierGrid) -> list:
    """Largest ``|λ + 1|`` of the heading multiplier over both scans for ``w < 0.5`` m,
    ``0.5 ≤ w < 2`` m and ``w ≥ 2`` m."""
    w = np.concatenate([grid.widths, scan.widths])
    dev = np.abs(np.concatenate([grid.slow, scan.slow]) + 1)
    return [float(np.max(dev[sel])) for sel in (w < 0.5, (w >= 0.5) & (w < 2.0), w >= 2.0)]


@dataclass(frozen=True)
class ReducedTerm:
    """One coefficient of a reduced map with its Richardson error estimate and the
    convergence of its plain finite-difference estimates.

    Attributes
    ----------
    exponents : tuple of int
        Powers of ``(u, parameters...)``.
    label : str
    value, error : float
        The coefficient and its error estimate.
    order : float
        Observed order of the plain estimates (:func:`walkerlab.observed_order`; 2 when
        the map is smooth).
    table : ndarray, shape (levels, levels)
        The Richardson tableau (first column: plain estimates at ``h, h/2, ...``).
    steps : ndarray, shape (levels, number of variables)
        The finite-difference steps of each level.
    """

    exponents: tuple
    label: str
    value: float
    error: float
    order: float
    table: np.ndarray
    steps: np.ndarray

    @property
    def plain(self) -> np.ndarray:
        """The plain estimates at each level."""
        return self.table[:, 0]


def reduced_terms(cm: CentreManifold, convergence: dict, labels: dict) -> dict:
    """The terms ``labels`` (exponents -> label) of a stored normal form: ``cm`` its
    manifold, ``convergence`` its stored tableaux (key: the exponents joined with commas)."""
    out = {}
    for e, label in labels.items():
        value, error = cm.coefficient(e, error=True)
        conv = convergence[",".join(map(str, e))]
        table = np.array(conv["table"])
        out[e] = ReducedTerm(e, label, float(value[0]), float(error[0]),
                             float(observed_order(table)[0]), table, np.array(conv["steps"]))
    return out


def normal_form_multiplier(cm: CentreManifold, eps0: float, eps) -> np.ndarray:
    """The slow multiplier ``λ(ε)`` of the reduced map ``u ↦ λ(ε) u`` at each ``ε`` (1/m)."""
    return np.array([cm.reduced_jacobian([0.0], [e - eps0])[0, 0] for e in np.atleast_1d(eps)])


@dataclass(frozen=True)
class HeadingSteps:
    """One half step from the gait displaced by ``u`` along the heading eigenvector, simulated
    (study ``paper2-heading-steps``) and by the normal form ``−(λ(ε) + 1) u``.

    Attributes
    ----------
    widths, u : ndarray
        Foot half-width (m) and displacement (rad) of each successful step.
    heading, heading_after : ndarray
        ``q5`` before and after the step (rad, mirror undone).
    predicted : ndarray
        The normal form's drift per step (rad).
    failed : tuple of dict
        The stored rows whose step failed.
    """

    widths: np.ndarray
    u: np.ndarray
    heading: np.ndarray
    heading_after: np.ndarray
    predicted: np.ndarray
    failed: tuple

    @classmethod
    def from_stored(cls, stored: dict, cm: CentreManifold, eps0: float) -> "HeadingSteps":
        rows = [r for r in stored["rows"] if "failed" not in r]
        w = np.array([r["foot_half_width"] for r in rows])
        heading = np.array([r["heading"] for r in rows])
        lam = normal_form_multiplier(cm, eps0, 1 / w)
        return cls(w, np.array([r["u"] for r in rows]), heading,
                   np.array([r["heading_after"] for r in rows]), -(lam + 1) * heading,
                   tuple(r for r in stored["rows"] if "failed" in r))

    @property
    def simulated(self) -> np.ndarray:
        """Simulated drift per step (rad)."""
        return self.heading_after - self.heading

    @property
    def relative_error(self) -> np.ndarray:
        return np.abs(self.predicted - self.simulated) / np.abs(self.simulated)

    def heading_after_at(self, width: float, u: float) -> float:
        """The stored heading after the step from displacement ``u`` at ``width``."""
        k = np.flatnonzero((self.widths == width) & (self.u == u))[0]
        return float(self.heading_after[k])


@dataclass(frozen=True)
class AsymmetricDrift:
    """One stride of the asymmetric walker from the symmetric gait: the heading drift
    (centre coordinate of the image, rad) simulated (study ``paper2-asymmetric-drift``) and
    by the stride map's normal form in ``(δ, μ)``.

    Attributes
    ----------
    widths, asymmetry : ndarray
        Foot half-width (m) and asymmetry ``μ`` (m).
    simulated, predicted : ndarray
        Drift per stride (rad).
    """

    widths: np.ndarray
    asymmetry: np.ndarray
    simulated: np.ndarray
    predicted: np.ndarray

    @classmethod
    def from_stored(cls, stored: dict, acm: CentreManifold, eps0: float) -> "AsymmetricDrift":
        rows = stored["rows"]
        w = np.array([r["foot_half_width"] for r in rows])
        mu = np.array([r["asymmetry"] for r in rows])
        pred = [acm.reduced_map([0.0], [1 / wi - eps0, m])[0] for wi, m in zip(w, mu)]
        return cls(w, mu, np.array([r["u_after"] for r in rows]), np.array(pred))

    @property
    def relative_error(self) -> np.ndarray:
        return np.abs(self.predicted - self.simulated) / np.abs(self.simulated)


@dataclass(frozen=True)
class AsymmetricGait:
    """The straight gait of the asymmetric walker at the expansion width (study
    ``paper2-asymmetric-gait``): predicted heading ``u*`` and Newton's.

    Attributes
    ----------
    asymmetry : float
        ``μ`` (m).
    predicted : float
        ``u*`` of the reduced stride map (rad).
    found_u, found_q5 : float or None
        Newton's fixed point: its centre coordinate and heading (rad); None if it failed.
    residual : float or None
    iterations : int or None
    multipliers : ndarray or None
        Stride multipliers of the found gait (complex).
    failed : str or None
        Newton's error message.
    """

    asymmetry: float
    predicted: float
    found_u: float | None = None
    found_q5: float | None = None
    residual: float | None = None
    iterations: int | None = None
    multipliers: np.ndarray | None = None
    failed: str | None = None

    @classmethod
    def from_stored(cls, stored: dict) -> "AsymmetricGait":
        if "failed" in stored:
            return cls(stored["asymmetry"], stored["predicted"], failed=stored["failed"])
        return cls(stored["asymmetry"], stored["predicted"], stored["found_u"],
                   stored["found_q5"], stored["residual"], stored["iterations"],
                   stored_complex(stored["multipliers"]))

    @property
    def relative_error(self) -> float:
        """``|found − predicted| / |found|``; infinite when Newton failed."""
        if self.failed is not None:
            return float(np.inf)
        return abs(self.found_u - self.predicted) / abs(self.found_u)


@dataclass(frozen=True)
class Accuracy:
    """Normal-form predictions against simulations, wide feet and at the walker's height.

    Attributes
    ----------
    slow_wide, slow_height : float
        Largest error of the slow multiplier for 1.5 m ≤ w ≤ 4 m, and at w = 0.84 m.
    effect_height : float
        ``|λ + 1|`` simulated at 0.84 m (the size of what is predicted).
    step_wide, step_height : float
        Relative error of the drift per step (u = 0.05 rad), largest for w ≥ 1.5 m, and at
        0.84 m.
    stride_wide, stride_height : float
        Relative error of the asymmetric drift per stride (μ = 1e-3 m), largest for
        1.5 m ≤ w ≤ 4 m, and at 0.84 m.
    gait : float
        Relative error of the asymmetric walker's straight gait heading (μ = 1e-4 m).
    """

    slow_wide: float
    slow_height: float
    effect_height: float
    step_wide: float
    step_height: float
    stride_wide: float
    stride_height: float
    gait: float

    @classmethod
    def measure(cls, scan: WidthScan, slow_predicted, steps: HeadingSteps,
                drift: AsymmetricDrift, gait: AsymmetricGait) -> "Accuracy":
        """From the scans and the normal form's slow multiplier at ``scan.widths``."""
        err = np.abs(np.asarray(slow_predicted) - scan.slow)
        near = (scan.widths >= 1.5) & (scan.widths <= 4.0)
        at_h = int(np.argmin(np.abs(scan.widths - WALKER_HEIGHT)))
        rel, m05 = steps.relative_error, steps.u == 0.05
        arel, m1 = drift.relative_error, drift.asymmetry == 1e-3
        return cls(float(np.max(err[near])), float(err[at_h]), float(abs(scan.slow[at_h] + 1)),
                   float(np.max(rel[m05 & (steps.widths >= 1.5)])),
                   float(rel[m05 & (steps.widths == WALKER_HEIGHT)][0]),
                   float(np.max(arel[m1 & (drift.widths >= 1.5)])),
                   float(arel[m1 & (drift.widths == WALKER_HEIGHT)][0]),
                   float(gait.relative_error))

    def rows(self) -> list:
        """(measure, value) pairs, in the chapter's words."""
        return [
            ("slow multiplier, 1.5 m <= w <= 4 m (max abs error)", self.slow_wide),
            ("slow multiplier, w = 0.84 m (abs error)", self.slow_height),
            ("size of the effect |lambda + 1| at 0.84 m", self.effect_height),
            ("drift per step (u = 0.05), 1.5 m <= w <= 4 m (max rel error)", self.step_wide),
            ("drift per step (u = 0.05), w = 0.84 m (rel error)", self.step_height),
            ("asymmetric drift per stride (mu = 1e-3), 1.5 m <= w <= 4 m (max rel error)",
             self.stride_wide),
            ("asymmetric drift per stride (mu = 1e-3), w = 0.84 m (rel error)", self.stride_height),
            ("straight gait of the asymmetric walker (mu = 1e-4), heading (rel error)", self.gait),
        ]


# ---- verdicts ---------------------------------------------------------------------------------

def example_verdict(*, max_deviation: float, g3: float, g3_error: float, g2: float,
                    order: float, exact: float) -> Verdict:
    """``P2.example``: Example 2's coefficients, and the conjugated map's invariant ``g3``.

    Parameters
    ----------
    max_deviation : float
        Largest deviation of Example 2's computed ``g2, g3, h2, h3`` from the analytic ones.
    g3, g3_error, g2 : float
        The conjugated map's Richardson-extrapolated coefficients and the error estimate of
        ``g3``.
    order : float
        Observed order of the plain stencils (exponent of the error against the step).
    exact : float
        The analytic ``g3 = 1/(μ − 1)``.
    """
    err = abs(g3 - exact)
    criteria = (
        Criterion("Example 2 coefficients equal the analytic ones (1e-8)",
                  max_deviation < 1e-8, f"largest deviation {max_deviation:.1e}"),
        Criterion("invariant g3 of the conjugated map to 1e-7 after Richardson",
                  err < 1e-7 and abs(g2) < 1e-8,
                  f"|g3 - 1/(mu-1)| = {err:.1e}, |g2| = {abs(g2):.1e}"),
        Criterion("plain stencils converge at order 2", 1.7 < order < 2.3,
                  f"observed order {order:.2f}"),
        Criterion("error estimate bounds the actual error (factor 10)",
                  err <= 10 * g3_error + 1e-12, f"error {err:.1e}, estimate {g3_error:.1e}"),
    )
    return Verdict("P2.example",
                   f"g3 = 1/(mu-1) and h2 = 1/(mu-1), h3 = 0 to {max_deviation:.0e} (mu = 0.2, "
                   "0.5, 0.8); through a nonlinear change of coordinates "
                   f"g3 = {g3:.10f} vs {exact:.10f}",
                   criteria,
                   "walkerlab.centre_manifold with the appendix-B stencils and Richardson "
                   "extrapolation; tests/test_normal_forms.py also checks maps with known "
                   "manifolds, two unfolding parameters, a skew splitting and a 2D centre")


#: terms of the half map's normal form that must vanish (even in u, or pure in δ)
VANISHING = ((2, 0), (0, 1), (0, 2), (2, 1), (0, 3))


def singular_limit_verdict(scan: WidthScan, grid: SlowMultiplierGrid, planar_reference,
                           terms: dict, asymmetric_parameters) -> Verdict:
    """``P2.singular_limit``: the neutral heading, the fast lateral modes, the planar block,
    and the normal forms in ``ε`` and in the asymmetry.

    Parameters
    ----------
    scan, grid : WidthScan, SlowMultiplierGrid
    planar_reference : array-like
        The 2D walker's multipliers (complex).
    terms : dict
        :func:`reduced_terms` of the half map's normal form, with at least ``(1, 0)``,
        ``(1, 1)``, ``(1, 2)`` and :data:`VANISHING`.
    asymmetric_parameters : sequence of str
        The unfolding parameters of the stride map's normal form.
    """
    envelope = heading_envelope(scan, grid)
    fast_max = scan.fast_max
    wide_fast = {w: v for w, v in fast_max.items() if w >= 2.0}
    planar_dev = scan.planar_deviation(planar_reference)
    odd = {e: (terms[e].value, terms[e].error) for e in VANISHING}
    odd_ok = all(abs(v) <= 10 * er + 1e-9 for v, er in odd.values())
    eps_orders = [terms[e].order for e in ((1, 1), (1, 2))]
    eps_smooth = all(1.5 < o < 2.5 for o in eps_orders)
    dev_wide = float(np.max(np.abs(grid.slow[grid.widths >= 0.5] + 1)))
    lam0, lam1, lam2 = (terms[e].value for e in ((1, 0), (1, 1), (1, 2)))
    criteria = (
        Criterion("heading multiplier tends to the neutral -1: max |lambda + 1| shrinks from "
                  "w < 0.5 m to 0.5-2 m to w >= 2 m",
                  envelope[0] > envelope[1] > envelope[2],
                  "max |lambda + 1| " + ", ".join(f"{v:.1e}" for v in envelope)),
        Criterion("fast lateral multipliers vanish as the feet widen (< 1e-3 for w >= 2 m)",
                  all(v < 1e-3 for v in wide_fast.values()),
                  f"largest for w >= 2 m: {max(wide_fast.values()):.1e}"),
        Criterion("planar block equals the 2D walker's multipliers (1e-6)", planar_dev < 1e-6,
                  f"largest difference {planar_dev:.1e}"),
        Criterion("normal form in eps: odd in the heading, eps-coefficients converge at order 2",
                  odd_ok and eps_smooth,
                  "largest even or pure-delta |coefficient| / (10 x estimate + 1e-9): "
                  f"{max(abs(v) / (10 * er + 1e-9) for v, er in odd.values()):.2f}; observed "
                  f"orders u delta {eps_orders[0]:.2f}, u delta^2 {eps_orders[1]:.2f}"),
        Criterion("normal form in an asymmetry parameter mu (stride map)",
                  "asymmetry" in asymmetric_parameters,
                  "unfolding parameters " + ", ".join(asymmetric_parameters)),
    )
    return Verdict("P2.singular_limit",
                   f"heading multiplier within {dev_wide:.0e} of -1 for w >= 0.5 m; fast lateral "
                   f"multipliers {fast_max[0.2]:.2f} at 0.2 m, {fast_max[2.0]:.0e} at 2 m; normal "
                   f"form at 2 m: lambda = {lam0:.7f} {lam1:+.2e} d {lam2:+.2e} d^2 (d = 1/w - 0.5 "
                   "per m); heading terms beyond first order non-smooth",
                   criteria,
                   "centre-manifold reduction of the half map (FootWidthMap, regular coordinates) "
                   "by walkerlab.centre_manifold at w0 = 2 m; lateral-block Jacobians on a fine "
                   "eps grid. The asymmetry (a lateral shift of the left foot's points) on the "
                   "stride map at 2 m.")


def accuracy_verdict(accuracy: Accuracy, *, max_residual: float,
                     live_difference: float) -> Verdict:
    """``P2.accuracy``: the normal forms against full simulations as the feet get narrower.

    Parameters
    ----------
    accuracy : Accuracy
    max_residual : float
        Largest fixed-point residual of the straight gait over the widths (rad, m, ...).
    live_difference : float
        ``|heading after one half step recomputed now − stored|`` (rad).
    """
    a = accuracy
    criteria = (
        Criterion("accurate for wide feet: slow multiplier within 1e-6 for 1.5 m <= w <= 4 m",
                  a.slow_wide < 1e-6, f"{a.slow_wide:.1e}"),
        Criterion("accurate for wide feet: drift per step within 10 % for 1.5 m <= w <= 4 m",
                  a.step_wide < 0.1, f"{a.step_wide:.1%}"),
        Criterion("still valid at w = 0.84 m: slow multiplier within 1e-5", a.slow_height < 1e-5,
                  f"{a.slow_height:.1e} (effect {a.effect_height:.1e})"),
        Criterion("still valid at w = 0.84 m: drift per step within 25 %", a.step_height < 0.25,
                  f"{a.step_height:.1%}"),
        Criterion("fixed point u = 0 of the reduced map is a gait at every width",
                  max_residual < 1e-8, f"largest residual {max_residual:.1e}"),
        Criterion("asymmetric walker: drift per stride within 10 % for 1.5 m <= w <= 4 m "
                  "(mu = 1e-3)", a.stride_wide < 0.1, f"{a.stride_wide:.1%}"),
        Criterion("asymmetric walker: drift per stride within 25 % at w = 0.84 m (mu = 1e-3)",
                  a.stride_height < 0.25, f"{a.stride_height:.1%}"),
        Criterion("asymmetric walker: straight gait at an angle predicted within 20 %",
                  a.gait < 0.2, f"{a.gait:.1%}"),
        Criterion("stored results agree with a live recomputation (1e-9)",
                  live_difference < 1e-9, f"{live_difference:.1e} rad"),
    )
    return Verdict("P2.accuracy", "; ".join(f"{k}: {v:.1e}" for k, v in a.rows()), criteria,
                   "paper2-widths, paper2-slow-multiplier, paper2-heading-steps, "
                   "paper2-asymmetric-drift and paper2-asymmetric-gait (data/cache) against the "
                   "normal forms of paper2-normal-form and paper2-asymmetric-normal-form")
