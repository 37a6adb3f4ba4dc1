"""Chapter 06 (paper 7, the musculoskeletal walker): the stored gaits, start slices and slope
scan as typed views, and the verdicts of its claims ``P7.model``, ``P7.simulate`` and
``P7.global``.

The verdicts take the stored studies and what the notebook computed live (the model checks,
the 150-stride settle, one stride's muscle outputs); they judge, they simulate nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, NamedTuple

import numpy as np

from walkerlab.analysis.fits import settling_rate
from walkerlab.io import stored_complex
from walkerlab.walkers.muscles import JOINTS

from ..claims import Criterion, Verdict

__all__ = ["SETTLE_FROM", "TITLES", "UNSTABLE_TITLES", "FootTurnLaw", "Gait3D", "HillChecks",
           "SagittalGait", "SlopeScan", "StartSlice", "global_stability", "model", "simulate"]

#: First stride of the settling-rate fits (the faster modes have died out by then).
SETTLE_FROM = 60

#: Names of the configurations of the stable gait's start slice (``paper7-basin``), for
#: figures and claims; the foot-turn laws are named by :class:`FootTurnLaw`.
TITLES = {"passive": "passive walker", "muscles": "musculoskeletal walker",
          "no_muscles": "ligament only"}
#: The same for the unstable gait C (``paper7-unstable``).
UNSTABLE_TITLES = {"passive": "passive walker", "controlled": "passive + foot-turn control (paper 6)",
                   "muscles": "musculoskeletal walker"}


# --- P7.model ---------------------------------------------------------------------------------

class HillChecks(NamedTuple):
    """Live checks of the Hill-type muscle model (dimensionless, normalised by ``F_max``,
    ``l_opt``, ``v_max``)."""

    fl_peak: float            # l_ce/l_opt at the peak of the active force-length curve
    fv_zero: float            # f_V(-v_max)
    isometric_error: float    # |F/F_max - 1| isometric at a = 1, l_ce = l_opt
    balance_residual: float   # worst force-balance residual of the closed-form v_ce


def model(sagittal, full, table: Mapping[str, Mapping], mass_matrix_error: float,
          energy_drift: float, hill: HillChecks) -> Verdict:
    """``P7.model``: the extended 3D model with articulated feet and muscles, and a complete
    parameter table with sources.

    Parameters
    ----------
    sagittal, full : musculoskeletal walkers
        The sagittal restriction with the chapter's muscles, and the full 3D model.
    table : mapping
        Parameter name -> ``{"value", "unit", "description", "source"}`` (the sagittal
        model's :meth:`parameter_table`).
    mass_matrix_error : float
        Worst difference of the locked-ankle mass matrix and forcing from the passive
        walker's (SI units).
    energy_drift : float
        Relative energy drift of the conservative 3D model along a tumble.
    hill : HillChecks
    """
    families = {(c.joint, c.sign) for m in sagittal.muscles for c in m.crossings}
    missing = [f"{j} {'ext' if s > 0 else 'flex'}" for j in JOINTS for s in (1, -1)
               if (j, s) not in families]
    unsourced = [n for n, q in table.items() if not (np.isfinite(q["value"]) and q["source"])]
    torso = table["torso_cm_z"]["value"]
    criteria = (
        Criterion("articulated feet (an ankle hinge per leg) in the sagittal and 3D models",
                  sagittal.nq == 9 and full.nq == 12, f"{sagittal.nq} and {full.nq} DOF"),
        Criterion("four contact points per foot",
                  sagittal.points_per_foot == 4 and full.points_per_foot == 4,
                  f"{sagittal.points_per_foot} and {full.points_per_foot} points"),
        Criterion("torso centre of mass off the hip line", torso != 0, f"{100 * torso:g} cm above it"),
        Criterion("flexor and extensor muscles at hip, knee and ankle of each leg", not missing,
                  "missing: " + ", ".join(missing) if missing else f"{len(families)} joint actions"),
        Criterion("every parameter has a value and a source", not unsourced,
                  f"{len(table) - len(unsourced)} of {len(table)} parameters"),
        Criterion("same derivation: locked-ankle mass matrix and forcing equal the passive walker's "
                  "(< 1e-12)", mass_matrix_error < 1e-12, f"worst difference {mass_matrix_error:.1e}"),
        Criterion("the conservative 3D model conserves energy (< 1e-8 relative)", energy_drift < 1e-8,
                  f"relative drift {energy_drift:.1e}"),
        Criterion("Hill model: f_L peak at l_opt, f_V(-v_max) = 0, isometric F_max, force balance "
                  "(< 1e-12)",
                  abs(hill.fl_peak - 1) < 1e-9 and hill.fv_zero == 0 and hill.isometric_error < 1e-9
                  and hill.balance_residual < 1e-12,
                  f"peak at {hill.fl_peak:.3f} l_opt, f_V(-v_max) = {hill.fv_zero:g}, isometric error "
                  f"{hill.isometric_error:.1e}, balance residual {hill.balance_residual:.1e}"),
    )
    return Verdict(
        "P7.model",
        ours=f"sagittal model {sagittal.nq} DOF + {4 * sagittal.n_muscles} muscle states, 3D model "
             f"{full.nq} DOF; {sagittal.points_per_foot} points per foot; torso centre {100 * torso:.0f} cm "
             f"above the hip line; {sagittal.n_muscles} Hill-type muscles per leg; {len(table)} parameters "
             f"with sources; locked-ankle equations = passive walker's to {mass_matrix_error:.0e}; energy "
             f"drift {energy_drift:.0e}",
        criteria=criteria,
        evidence="parameter, foot-point and muscle tables of the chapter (paper 7's own values are not "
                 "available: the muscles are Geyer & Herr 2010's, scaled; the reference angles "
                 "calibrated to the passive gait); live checks of the equations")


# --- P7.simulate ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Gait3D:
    """The stored ``paper7-gait-3d`` study: the full 3D model from a stable passive 3D gait.

    Attributes
    ----------
    hip_half_width : float
        Of the passive gait (m).
    multipliers : ndarray of complex
        The passive gait's half-map multipliers.
    strides : dict
        Model name -> strides walked of 20 (``passive``, ``muscles``, ``ligament``,
        ``locked``, ``torso_on_hip_line``).
    settle : int
        Strides the 3D muscle walker walked of 150.
    change : ndarray
        Its stride-to-stride change on the section (max norm, state units).
    x_settled : ndarray
        Its state after them.
    """

    hip_half_width: float
    multipliers: np.ndarray
    strides: dict
    settle: int
    change: np.ndarray
    x_settled: np.ndarray

    @classmethod
    def from_stored(cls, d: Mapping) -> "Gait3D":
        return cls(float(d["hip_half_width"]), stored_complex(d["multipliers"]), dict(d["strides"]),
                   int(d["settle"]), np.asarray(d["change"], dtype=float),
                   np.asarray(d["x_settled"], dtype=float))

    @property
    def leading(self) -> float:
        """Largest modulus of the passive gait's multipliers."""
        return float(np.max(np.abs(self.multipliers)))

    @property
    def rate(self) -> float:
        """Factor per stride of the settling, fitted from stride :data:`SETTLE_FROM` on."""
        return settling_rate(self.change, start=SETTLE_FROM)


@dataclass(frozen=True)
class SagittalGait:
    """The live 150-stride settle of the sagittal muscle walker, and one stride of its gait.

    Attributes
    ----------
    change : ndarray
        Stride-to-stride change on the section over the 150 strides (max norm).
    stride_change : float
        Change of the section state over one more stride after them.
    period : float
        Duration of that stride (s).
    passive_multiplier : float
        The passive gait's stride-map multiplier (modulus) it is compared with.
    peak_force : dict
        Muscle name -> peak tendon force over the stride (N).
    ankle_range : float
        Range of the left ankle over the stride (deg).
    outputs_finite : bool
        The stride's muscle forces and joint torques are all finite.
    """

    change: np.ndarray
    stride_change: float
    period: float
    passive_multiplier: float
    peak_force: dict
    ankle_range: float
    outputs_finite: bool

    @property
    def rate(self) -> float:
        """Factor per stride of the settling, fitted from stride :data:`SETTLE_FROM` on."""
        return settling_rate(self.change, start=SETTLE_FROM)


def simulate(nominal: Mapping[str, int], gait: SagittalGait, gait3d: Gait3D,
             walk3d: Mapping[str, int], sway3: float) -> Verdict:
    """``P7.simulate``: a simulated gait of the extended model with muscle forces and torques.

    Parameters
    ----------
    nominal : mapping
        The stored ``paper7-nominal`` strides walked of 30 (``muscles``, ``no_muscles``).
    gait : SagittalGait
    gait3d : Gait3D
    walk3d : mapping
        Strides walked of 20 from the stored, unstable 3D gait (``muscles``, ``locked``,
        ``passive``).
    sway3 : float
        Sideways sway of the hip centre over one stride of the settled 3D gait (mm).
    """
    rate, rate3 = gait.rate, gait3d.rate
    change3 = gait3d.change[-1]
    s3 = gait3d.strides
    criteria = (
        Criterion("the muscle walker keeps walking from the passive gait (30 strides)",
                  nominal["muscles"] >= 30, f"{nominal['muscles']} strides"),
        Criterion("without its muscles the articulated walker falls in the first stride",
                  nominal["no_muscles"] == 0, f"{nominal['no_muscles']} strides"),
        Criterion("the gait settles (stride-to-stride change < 1e-3 after 150 strides, shrinking)",
                  gait.stride_change < 1e-3 and rate < 1,
                  f"change {gait.stride_change:.1e}, x{rate:.3f} per stride"),
        Criterion("muscle forces, activations and joint torques over a stride are computed",
                  bool(gait.outputs_finite), "finite" if gait.outputs_finite else "not finite"),
        Criterion("the full 3D model walks too (20 strides from a stable passive 3D gait)",
                  s3["muscles"] >= 20, f"{s3['muscles']} strides"),
        Criterion("without its muscles (the ankle ligament alone) the 3D model falls from that gait",
                  s3["ligament"] < 20, f"{s3['ligament']} strides"),
        Criterion("the 3D gait settles (150 strides, stride-to-stride change < 1e-3, shrinking)",
                  gait3d.settle == 150 and change3 < 1e-3 and rate3 < 1,
                  f"{gait3d.settle} strides, change {change3:.1e}, x{rate3:.3f} per stride"),
    )
    hip = 100 * gait3d.hip_half_width
    return Verdict(
        "P7.simulate",
        ours=f"muscle walker (sagittal): {nominal['muscles']} of 30 strides from the passive gait, stride "
             f"change {gait.stride_change:.0e} after 150 strides, shrinking x{rate:.3f} per stride (passive "
             f"gait's multiplier {gait.passive_multiplier:.3f}), period {gait.period:.3f} s; ligament only: "
             f"{nominal['no_muscles']} strides; peak SOL force {gait.peak_force['SOL']:.0f} N, ankle range "
             f"{gait.ankle_range:.0f} deg; full 3D model from the stable passive 3D gait (hip half-width "
             f"{hip:.0f} cm, |mu| {gait3d.leading:.4f}): {s3['muscles']} of 20 strides, {gait3d.settle} of "
             f"150, stride change {change3:.0e}, shrinking x{rate3:.3f} per stride",
        criteria=criteria,
        evidence="walkerbook.studies.ch06_musculoskeletal nominal runs and a live 150-stride settle "
                 "(sagittal restriction); paper7-gait-3d: the full 3D model from the passive toe-line "
                 f"walker's stable gait at hip half-width {hip:.0f} cm, a nearly planar gait (hip-centre "
                 f"sway {sway3:.1f} mm); from the stored, unstable 3D gait (hip 5 cm) the 3D model walks "
                 f"{walk3d['muscles']} strides with its muscles ({walk3d['locked']} with locked ankles, the "
                 f"passive 3D walker {walk3d['passive']})")


# --- P7.global --------------------------------------------------------------------------------

@dataclass(frozen=True)
class StartSlice:
    """A stored slice of perturbed starts (``paper7-basin``, ``paper7-unstable``): strides
    walked from the gait's state with the thigh rates perturbed by ``du7`` (rows) and ``du9``
    (columns), per configuration.

    Attributes
    ----------
    du7, du9 : ndarray
        Perturbations (rad/s).
    strides : dict
        Configuration -> ndarray of strides walked, shape (len(du7), len(du9)).
    max_strides : int
        Strides a start must complete to count as walking.
    multipliers, controlled_multipliers : ndarray of complex or None
        The gait's stride multipliers without and with the foot-turn law (unstable slice).
    gamma : float or None
        The gait's slope (rad) (unstable slice).
    """

    du7: np.ndarray
    du9: np.ndarray
    strides: dict
    max_strides: int
    multipliers: np.ndarray | None = None
    controlled_multipliers: np.ndarray | None = None
    gamma: float | None = None

    @classmethod
    def from_stored(cls, d: Mapping) -> "StartSlice":
        mu = d.get("multipliers")
        mc = d.get("controlled_multipliers")
        return cls(np.array(d["du7"]), np.array(d["du9"]),
                   {k: np.array(v) for k, v in d["strides"].items()}, int(d["max_strides"]),
                   None if mu is None else stored_complex(mu), None if mc is None else stored_complex(mc),
                   d.get("gamma"))

    @property
    def walks(self) -> dict:
        """Configuration -> boolean grid: the start completes :attr:`max_strides`."""
        return {k: g >= self.max_strides for k, g in self.strides.items()}

    @property
    def fractions(self) -> dict:
        """Configuration -> fraction of the starts that walk."""
        return {k: float(v.mean()) for k, v in self.walks.items()}

    @property
    def size(self) -> int:
        return next(iter(self.strides.values())).size

    @property
    def leading(self) -> float:
        """Largest modulus of the gait's multipliers without control."""
        return float(np.abs(self.multipliers).max())

    @property
    def leading_controlled(self) -> float:
        """The same with the foot-turn law (predicted)."""
        return float(np.abs(self.controlled_multipliers).max())


@dataclass(frozen=True)
class SlopeScan:
    """The stored ``paper7-slope-range``: strides walked from the chapter's start by slope."""

    slopes: np.ndarray
    strides: dict
    max_strides: int

    @classmethod
    def from_stored(cls, d: Mapping) -> "SlopeScan":
        return cls(np.asarray(d["slopes"]), {k: list(v) for k, v in d["strides"].items()},
                   int(d["max_strides"]))

    @property
    def walking(self) -> dict:
        """Model -> the slopes on which it completes :attr:`max_strides`."""
        return {k: [g for g, n in zip(self.slopes, s) if n >= self.max_strides]
                for k, s in self.strides.items()}


class FootTurnLaw(NamedTuple):
    """A paper-6 foot-turn law tried on the stable gait: its scale of the designed gain, the
    gain's norm and the predicted leading multiplier."""

    scale: float
    gain: float
    leading: float

    @property
    def title(self) -> str:
        return f"passive + foot turn, gain x{self.scale:g}"


def global_stability(stable: StartSlice, laws: Mapping[str, FootTurnLaw], unstable: StartSlice,
                     variants: Mapping[str, int], slopes: SlopeScan, live_agree: bool) -> Verdict:
    """``P7.global``: do muscles enlarge the set of starts that keep walking beyond the local
    control of papers 5-6 (or a documented negative result)?

    Parameters
    ----------
    stable : StartSlice
        ``paper7-basin``: the stable gait's slice (configurations of :data:`TITLES` and the
        keys of ``laws``).
    laws : mapping
        Configuration -> the foot-turn law it ran.
    unstable : StartSlice
        ``paper7-unstable``: gait C's slice (configurations of :data:`UNSTABLE_TITLES`).
    variants : mapping
        Muscle setting tried from gait C's own state -> strides walked.
    slopes : SlopeScan
    live_agree : bool
        Live recomputations of stored points of both slices agree with them.
    """
    frac, ufrac, uwalk = stable.fractions, unstable.fractions, unstable.walks
    mu_open = unstable.leading
    rescued = uwalk["controlled"] & ~uwalk["passive"]
    muscles_win = ufrac["muscles"] > ufrac["controlled"]
    walking = slopes.walking
    fair = [k for k, law in laws.items() if law.gain < 100]
    same_starts = len({g.shape for g in unstable.strides.values()}) == 1
    pct = lambda f: f"{100 * f:.1f} %"                                  # noqa: E731
    criteria = (
        Criterion("stable gait: muscles keep more perturbed starts walking than the passive walker",
                  frac["muscles"] > frac["passive"],
                  f"muscles {pct(frac['muscles'])}, passive {pct(frac['passive'])}"),
        Criterion("stable gait: muscles keep more starts walking than the ligament alone",
                  frac["muscles"] > frac["no_muscles"],
                  f"muscles {pct(frac['muscles'])}, ligament {pct(frac['no_muscles'])}"),
        Criterion("stable gait: muscles keep more starts walking than every foot-turn law tried (paper 6)",
                  all(frac["muscles"] > frac[k] for k in laws),
                  ", ".join(f"x{law.scale:g} {pct(frac[k])}" for k, law in laws.items())),
        Criterion("stable gait: the laws tried include a moderate-gain one (|k| < 100)", bool(fair),
                  ", ".join(f"x{law.scale:g} |k| {law.gain:.3g}" for law in laws.values())),
        Criterion("compared also on an unstable gait (the foot-turn control's use case), on the same "
                  "starts for all three", bool(mu_open > 1) and same_starts,
                  f"|mu| {mu_open:.4f}, {unstable.size} starts each" if same_starts else
                  f"|mu| {mu_open:.4f}, different slices"),
        Criterion("there the control rescues starts that the passive walker falls from (the local "
                  "control works)", bool(rescued.any()), f"{int(rescued.sum())} starts rescued"),
        Criterion("either muscles win there, or the negative result holds for every muscle setting tried",
                  muscles_win or all(n == 0 for n in variants.values()),
                  f"muscles {pct(ufrac['muscles'])}, control {pct(ufrac['controlled'])}; strides of the "
                  f"{len(variants)} muscle settings: {', '.join(str(n) for n in variants.values())}"),
        Criterion("live points agree with the stored slices", bool(live_agree),
                  "agree" if live_agree else "DIFFER"),
    )
    titles = {**TITLES, **{k: law.title for k, law in laws.items()}}
    ours = ("stable gait: " + "; ".join(f"{titles[k]} {100 * frac[k]:.0f} %" for k in ("passive", "muscles", "no_muscles"))
            + "; foot-turn laws " + ", ".join(f"x{law.scale:g}: {100 * frac[k]:.0f} %" for k, law in laws.items())
            + f" of {stable.size} perturbed starts walk 10 strides. Unstable gait C (|mu| {mu_open:.2f}): "
            + ", ".join(f"{UNSTABLE_TITLES[k]} {100 * ufrac[k]:.0f} %" for k in UNSTABLE_TITLES)
            + f" of {unstable.size} starts walk 30 strides (the passive walker on a coexisting stable gait); "
            + ("muscles enlarge the set beyond the local control" if muscles_win else
               "negative result there: the muscle walker falls in its first stride from every start and "
               f"with every muscle setting tried ({len(variants)}), where the control keeps "
               f"{100 * ufrac['controlled']:.0f} % walking; from the chapter's start the muscle walker keeps "
               f"walking on slopes {min(walking['muscles']):.4f}-{max(walking['muscles']):.4f}, the passive "
               f"walker on {min(walking['passive']):.4f}-{max(walking['passive']):.4f}"))
    return Verdict(
        "P7.global", ours=ours, criteria=criteria,
        evidence=f"walkerbook.studies.ch06_musculoskeletal basin slices: the stable gait ({len(stable.du7)}x"
                 f"{len(stable.du9)} thigh-rate perturbations, 10 strides; muscle walker, passive walker, "
                 f"paper-6 foot-turn laws of three gains) and paper 6's unstable gait C ({len(unstable.du7)}x"
                 f"{len(unstable.du9)}, 30 strides; passive, controlled, muscles), muscle settings tried on "
                 "gait C, slope scan")
