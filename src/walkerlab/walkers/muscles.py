"""Hill-type muscle–tendon units in joint space (paper 7's muscles, reconstructed).

The text of paper 7 is not available; its muscles are rebuilt here from the standard
Hill-type model (Zajac 1989) in the form of Geyer & Herr's muscle-reflex walker (Geyer &
Herr 2010, IEEE TNSRE 18(3):263–273, after Geyer, Seyfarth & Blickhan 2003), with that paper's
seven muscles per leg and its parameter values. Every function is a numba kernel (used by
the walker's vector field) that can also be called from Python.

One muscle–tendon unit (MTU) is a contractile element (CE) in parallel with a parallel
elastic element (PEE), in series with a tendon (series elastic element, SEE). With the CE
length ``l_ce`` and the MTU length ``l_mtu`` (a function of the joint angles),

* tendon: ``F = F_max (ε/ε_ref)²`` for tendon strain ``ε = (l_mtu − l_ce − l_slack)/l_slack > 0``,
  else 0;
* PEE: ``F_max ((l_ce − l_opt)/(w l_opt))²`` for ``l_ce > l_opt``, else 0;
* CE: ``F_max a f_L(l_ce) f_V(v_ce)``, with ``f_L = exp(c |(l_ce − l_opt)/(w l_opt)|³)``
  (``c = ln 0.05``: 5 % of the peak force at ``l_opt (1 ± w)``) and the hyperbolic
  ``f_V = (1 + x)/(1 − K x)`` when shortening (``x = v_ce/v_max < 0``; zero at ``x = −1``) and
  ``f_V = N − (N − 1)(1 − x)/(1 + 7.56 K x)`` when lengthening (tends to about ``N``);
* a small parallel damping ``β F_max x`` (chosen here, after the damped-equilibrium model of
  Millard et al. 2013, J. Biomech. Eng. 135:021005): it makes the force balance
  ``tendon = CE + PEE + damping`` solvable for ``v_ce`` at every activation (Geyer & Herr
  instead keep a pre-activation floor) and keeps the CE dynamics non-stiff at low activation.

The force balance is solved for ``v_ce`` in closed form (a quadratic on each branch of
``f_V``, :func:`ce_velocity`), so the CE length is a state with ``l_ce' = v_ce``. Activation
follows the first-order excitation–contraction coupling ``τ a' = u − a`` (Geyer & Herr:
``τ = 0.01 s``).

MTU geometry (Geyer & Herr's joint-space form). Each MTU crosses one or two joints; at joint
``j`` (anatomical angle ``φ``, increasing with *extension* at hip, knee and ankle) it
contributes ``Δl = −σ ρ r₀ [sin(φ − φ_max) − sin(φ_ref − φ_max)]`` (knee and ankle: moment arm
``r₀ cos(φ − φ_max)``, largest at ``φ_max``) or ``Δl = −σ ρ r₀ (φ − φ_ref)`` (hip: constant arm),
with ``σ = +1`` for an extensor and −1 for a flexor, so ``l_mtu = l_opt + l_slack + ΣΔl``
(``= l_opt + l_slack`` at the reference angles). The generalised torque on ``φ`` is
``−F ∂l_mtu/∂φ``, so the MTU's work equals its force times its shortening (Geyer & Herr put
``ρ`` in the length only; here it enters both, which keeps the model energy-consistent).

Stretch reflex (the low-level control used here, a reduced form of Geyer & Herr's positive
length feedback without its neural delays and phase gating): the excitation of each muscle
is ``u = clip(u₀ + G max(0, l_ce/l_opt − l_off), a_min, 1)``, with ``u₀, G`` of stance while a
point of the leg's foot touches the ground and of swing otherwise (Geyer & Herr gate their
reflexes by stance and swing in the same way).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numba
import numpy as np

from ..errors import ModelError
from ..hybrid.system import Parameter

__all__ = ["Crossing", "MuscleSpec", "GEYER_HERR_2010", "SHARED_PARAMETERS", "JOINTS",
           "PARAMS_PER_MUSCLE", "MUSCLE_FIELDS", "scale_muscles", "muscle_parameters",
           "force_length", "force_velocity", "passive_force", "tendon_force", "ce_velocity",
           "mtu_geometry", "muscle_state_rates", "isometric_state", "calibrate_references"]

#: joints a muscle can cross, in the order of the joint code
JOINTS = ("hip", "knee", "ankle")

_GH = "Geyer & Herr 2010, IEEE TNSRE 18(3), Table I/II"
_GH_SHARED = "Geyer & Herr 2010 (shared MTU constants, after Geyer et al. 2003)"

#: constants shared by all muscles: name, value, unit, source, description
SHARED_PARAMETERS = (
    Parameter("mus_tau", 0.01, "s", _GH_SHARED, "excitation-contraction time constant"),
    Parameter("mus_w", 0.56, "1", _GH_SHARED, "width of the CE force-length relation (in l_opt)"),
    Parameter("mus_c", math.log(0.05), "1", _GH_SHARED,
              "force-length shape: f_L = 0.05 at l_opt (1 +/- w)"),
    Parameter("mus_N", 1.5, "1", _GH_SHARED,
              "eccentric force enhancement (f_V for fast lengthening)"),
    Parameter("mus_K", 5.0, "1", _GH_SHARED, "curvature of the force-velocity hyperbola"),
    Parameter("mus_eps_ref", 0.04, "1", _GH_SHARED,
              "tendon strain at which the tendon force is F_max"),
    Parameter("mus_beta", 0.01, "1",
              "chosen here (damped-equilibrium CE after Millard et al. 2013, who use 0.1; "
              "with 0.1 the vasti's damping alone ends the walker's passive swing)",
              "CE parallel damping, in F_max per v_max"),
    Parameter("mus_a_min", 0.001, "1",
              "chosen here (Geyer & Herr pre-activate at 0.01; at 1 % the tone of the knee "
              "and hip muscles alone ends the walker's passive gait)",
              "lowest excitation and activation"),
)


@dataclass(frozen=True)
class Crossing:
    """How an MTU crosses one joint.

    Attributes
    ----------
    joint : str
        ``"hip"``, ``"knee"`` or ``"ankle"``.
    sign : int
        +1 extensor (extension shortens it), −1 flexor.
    r0 : float
        Moment arm (m).
    phi_max : float or None
        Angle of the largest moment arm (rad); ``None`` for a constant arm.
    phi_ref : float
        Reference angle (rad) at which this joint adds nothing to ``l_opt + l_slack``.
    rho : float
        Pennation and geometry factor of the length change (1).
    """

    joint: str
    sign: int
    r0: float
    phi_max: float | None
    phi_ref: float
    rho: float


@dataclass(frozen=True)
class MuscleSpec:
    """One muscle–tendon unit: forces, lengths, the joints it crosses, and its reflex.

    Attributes
    ----------
    name : str
    description : str
    F_max : float
        Maximum isometric force (N).
    v_max : float
        Maximum shortening velocity (l_opt/s).
    l_opt : float
        Optimal CE length (m).
    l_slack : float
        Tendon slack length (m).
    crossings : tuple of Crossing
        One or two.
    u0, gain, l_off : float
        Stretch reflex in stance (a foot point of the leg on the ground): tonic excitation
        (1), length-feedback gain (1) and threshold (l_opt).
    u0_sw, gain_sw : float
        Tonic excitation and gain in swing.
    source : str
    """

    name: str
    description: str
    F_max: float
    v_max: float
    l_opt: float
    l_slack: float
    crossings: tuple
    u0: float = 0.001
    gain: float = 0.0
    l_off: float = 1.0
    u0_sw: float = 0.001
    gain_sw: float = 0.0
    source: str = _GH


_D = math.pi / 180.0

#: Geyer & Herr (2010)'s seven muscles of one leg, for their 80 kg, 1 m-leg human model
#: (angles: hip 180° upright, knee 180° straight, ankle 90° with the foot square to the shank,
#: each increasing with extension).
GEYER_HERR_2010 = (
    MuscleSpec("HFL", "hip flexors", 2000.0, 12.0, 0.11, 0.10,
               (Crossing("hip", -1, 0.10, None, 180 * _D, 0.5),)),
    MuscleSpec("GLU", "glutei (hip extensors)", 1500.0, 12.0, 0.11, 0.13,
               (Crossing("hip", +1, 0.10, None, 150 * _D, 0.5),)),
    MuscleSpec("HAM", "hamstrings (hip extensor, knee flexor)", 3000.0, 12.0, 0.10, 0.31,
               (Crossing("hip", +1, 0.08, None, 155 * _D, 0.7),
                Crossing("knee", -1, 0.05, 180 * _D, 180 * _D, 0.7))),
    MuscleSpec("VAS", "vasti (knee extensors)", 6000.0, 12.0, 0.08, 0.23,
               (Crossing("knee", +1, 0.06, 165 * _D, 125 * _D, 0.7),)),
    MuscleSpec("GAS", "gastrocnemius (knee flexor, plantarflexor)", 1500.0, 12.0, 0.05, 0.40,
               (Crossing("knee", -1, 0.05, 140 * _D, 165 * _D, 0.7),
                Crossing("ankle", +1, 0.05, 110 * _D, 80 * _D, 0.7))),
    MuscleSpec("SOL", "soleus (plantarflexor)", 4000.0, 6.0, 0.04, 0.26,
               (Crossing("ankle", +1, 0.05, 110 * _D, 80 * _D, 0.5),)),
    MuscleSpec("TA", "tibialis anterior (dorsiflexor)", 800.0, 12.0, 0.06, 0.24,
               (Crossing("ankle", -1, 0.04, 80 * _D, 110 * _D, 0.7),)),
)

#: per-muscle entries of the parameter vector, in order (joint codes: 0 hip, 1 knee,
#: 2 ankle, −1 none; arm kind 0 constant, 1 ``r0 cos(φ − φ_max)``)
MUSCLE_FIELDS = ("F_max", "v_max", "l_opt", "l_slack", "u0", "gain", "l_off", "u0_sw",
                 "gain_sw",
                 "j1", "s1", "r1", "kind1", "phimax1", "phiref1", "rho1",
                 "j2", "s2", "r2", "kind2", "phimax2", "phiref2", "rho2")
PARAMS_PER_MUSCLE = len(MUSCLE_FIELDS)

_UNITS = {"F_max": "N", "v_max": "l_opt/s", "l_opt": "m", "l_slack": "m", "u0": "1",
          "gain": "1", "l_off": "l_opt", "j": "code", "s": "1", "r": "m", "kind": "code",
          "phimax": "rad",
          "phiref": "rad", "rho": "1"}


def scale_muscles(muscles, force_scale: float, length_scale: float, source: str):
    """Muscles scaled by dynamic similarity: forces by ``force_scale``, lengths and moment
    arms by ``length_scale`` (``v_max`` in l_opt/s and the angles unchanged)."""
    if force_scale <= 0 or length_scale <= 0:
        raise ModelError("muscle scale factors must be positive")
    out = []
    for m in muscles:
        cr = tuple(replace(c, r0=c.r0 * length_scale) for c in m.crossings)
        out.append(replace(m, F_max=m.F_max * force_scale, l_opt=m.l_opt * length_scale,
                           l_slack=m.l_slack * length_scale, crossings=cr,
                           source=f"{m.source}; {source}"))
    return tuple(out)


def _crossing_length(c: Crossing, phi):
    if c.phi_max is None:
        return -c.sign * c.rho * c.r0 * (phi - c.phi_ref)
    return -c.sign * c.rho * c.r0 * (np.sin(phi - c.phi_max) - np.sin(c.phi_ref - c.phi_max))


def calibrate_references(muscles, ranges: dict, source: str):
    """Muscles whose reference angles are moved to where they are longest within given joint
    ranges, so that no muscle is stretched beyond ``l_opt + l_slack`` (its CE beyond
    ``l_opt`` with a slack tendon) anywhere in those ranges.

    A common calibration of musculoskeletal models (tendon slack lengths are fitted, e.g.
    Lloyd & Besier 2003 adjust them by ±20 %); here it adapts Geyer & Herr's human reference
    angles to a walker whose joints move through other ranges, so that the muscles are
    passive-neutral along the walker's own gait and the stretch reflex acts only beyond it.

    Parameters
    ----------
    muscles : sequence of MuscleSpec
    ranges : dict
        Joint name -> (lowest, highest) anatomical angle (rad).
    source : str
        Appended to each muscle's source.
    """
    out = []
    for m in muscles:
        cr = []
        for c in m.crossings:
            if c.joint not in ranges:
                raise ModelError(f"no range given for the {c.joint} (muscle {m.name})")
            lo, hi = ranges[c.joint]
            if not hi >= lo:
                raise ModelError(f"bad {c.joint} range ({lo}, {hi})")
            phis = np.linspace(lo, hi, 2001)
            cr.append(replace(c, phi_ref=float(phis[np.argmax(_crossing_length(c, phis))])))
        out.append(replace(m, crossings=tuple(cr), source=f"{m.source}; {source}"))
    return tuple(out)


def _muscle_values(m: MuscleSpec) -> list:
    if not 1 <= len(m.crossings) <= 2:
        raise ModelError(f"muscle {m.name} must cross one or two joints")
    vals = [m.F_max, m.v_max, m.l_opt, m.l_slack, m.u0, m.gain, m.l_off, m.u0_sw, m.gain_sw]
    for k in range(2):
        if k < len(m.crossings):
            c = m.crossings[k]
            if c.joint not in JOINTS:
                raise ModelError(f"muscle {m.name}: unknown joint {c.joint!r}; use one of {JOINTS}")
            vals += [float(JOINTS.index(c.joint)), float(c.sign), c.r0,
                     0.0 if c.phi_max is None else 1.0,
                     0.0 if c.phi_max is None else c.phi_max, c.phi_ref, c.rho]
        else:
            vals += [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    for name, v in zip(("F_max", "v_max", "l_opt", "l_slack"), vals[:4]):
        if not v > 0:
            raise ModelError(f"muscle {m.name}: {name} must be positive, got {v}")
    return vals


def muscle_parameters(muscles) -> list[Parameter]:
    """The parameters of a set of muscles, ``<name>_<field>`` for each of
    :data:`MUSCLE_FIELDS` (shared by both legs)."""
    params = []
    for m in muscles:
        for field, v in zip(MUSCLE_FIELDS, _muscle_values(m)):
            unit = _UNITS.get(field.rstrip("12"), "1")
            src = m.source if field not in ("u0", "gain", "l_off", "u0_sw", "gain_sw") else \
                "chosen here (stretch reflex tuned to keep the passive gait, see the chapter)"
            params.append(Parameter(f"{m.name}_{field}", float(v), unit, src,
                                    f"{m.description}: {field}"))
    return params


# ---- the Hill-type relations (numba; callable from Python) ----------------------------------

@numba.njit(cache=True)
def force_length(l_norm, w, c):
    """Active force-length relation ``f_L`` at CE length ``l_norm`` (in l_opt); 1 at 1."""
    return math.exp(c * abs((l_norm - 1.0) / w) ** 3)


@numba.njit(cache=True)
def force_velocity(x, K, N):
    """Force-velocity relation ``f_V`` at CE velocity ``x`` (in v_max, negative shortening);
    1 at 0, 0 at −1 (clamped at 0 beyond), towards about ``N`` when lengthening fast."""
    if x < 0.0:
        if x <= -1.0:
            return 0.0
        return (1.0 + x) / (1.0 - K * x)
    return N - (N - 1.0) * (1.0 - x) / (1.0 + 7.56 * K * x)


@numba.njit(cache=True)
def passive_force(l_norm, w):
    """Parallel elastic element, in F_max: ``((l − 1)/w)²`` beyond l_opt, else 0."""
    if l_norm <= 1.0:
        return 0.0
    d = (l_norm - 1.0) / w
    return d * d


@numba.njit(cache=True)
def tendon_force(eps, eps_ref):
    """Series elastic element (tendon), in F_max: ``(ε/ε_ref)²`` for strain ε > 0, else 0."""
    if eps <= 0.0:
        return 0.0
    r = eps / eps_ref
    return r * r


@numba.njit(cache=True)
def ce_velocity(act_fl, d, beta, K, N):
    """CE velocity ``x`` (in v_max) that balances the forces:
    ``act_fl f_V(x) + β x + d = 0`` with ``act_fl = a f_L ≥ 0`` and
    ``d = PEE − tendon`` (both in F_max), in closed form (``β > 0``).

    The left side increases with ``x``, so the root is unique: on the shortening branch
    ``(1 + x)/(1 − K x)`` it is the root of ``−βK x² + (A − dK + β) x + (A + d)``, on the
    lengthening branch of ``βE x² + (A(NE + N − 1) + dE + β) x + (A + d)`` (``E = 7.56 K``),
    and below ``x = −1`` (where ``f_V`` is clamped at 0) ``x = −d/β``."""
    A = act_fl
    c0 = A + d
    if c0 >= 0.0:                                   # shortening (or isometric)
        if d - beta >= 0.0:                         # beyond -v_max
            return -d / beta
        b = A - d * K + beta
        a = beta * K                                # -a x² + b x + c0 = 0
        root = math.sqrt(b * b + 4.0 * a * c0)
        if b >= 0.0:                                # each form free of cancellation
            return -2.0 * c0 / (b + root) if b + root > 0.0 else 0.0
        return (b - root) / (2.0 * a) if a > 0.0 else -c0 / b
    E = 7.56 * K
    a2 = beta * E                                   # a2 x² + b x + c0 = 0, c0 < 0
    b = A * (N * E + N - 1.0) + d * E + beta
    root = math.sqrt(b * b - 4.0 * a2 * c0)
    if b > 0.0:
        return -2.0 * c0 / (b + root)
    # b <= 0 (a tendon force far beyond F_max, e.g. at a rejected trial step): the form
    # above would cancel to 0/0; here a2 > 0, since b > 0 whenever K = 0
    return (root - b) / (2.0 * a2)


@numba.njit(cache=True)
def mtu_geometry(pm, phi, out):
    """MTU length and the moment arms ``−∂l/∂φ`` about hip, knee, ankle.

    Parameters
    ----------
    pm : ndarray
        The muscle's :data:`MUSCLE_FIELDS` block of the parameter vector.
    phi : ndarray (3,)
        Anatomical hip, knee, ankle angles (rad).
    out : ndarray (4,)
        Written: ``l_mtu`` (m) and the three moment arms (m).
    """
    length = pm[2] + pm[3]
    out[1] = 0.0
    out[2] = 0.0
    out[3] = 0.0
    for k in range(2):
        b = 9 + 7 * k
        j = int(pm[b])
        if j < 0:
            continue
        sgn = pm[b + 1]
        r0 = pm[b + 2]
        phimax = pm[b + 4]
        phiref = pm[b + 5]
        rho = pm[b + 6]
        if pm[b + 3] == 0.0:
            length -= sgn * rho * r0 * (phi[j] - phiref)
            out[1 + j] += sgn * rho * r0
        else:
            length -= sgn * rho * r0 * (math.sin(phi[j] - phimax) - math.sin(phiref - phimax))
            out[1 + j] += sgn * rho * r0 * math.cos(phi[j] - phimax)
    out[0] = length


@numba.njit(cache=True)
def muscle_state_rates(pm, shared, a, l_ce, l_mtu, stance, rates):
    """Rates of one muscle's states and its tendon force.

    Parameters
    ----------
    pm : ndarray
        The muscle's parameter block (:data:`MUSCLE_FIELDS`).
    shared : ndarray (8,)
        :data:`SHARED_PARAMETERS` values in order.
    a, l_ce, l_mtu : float
        Activation (1), CE length (m), MTU length (m).
    stance : bool
        Whether the leg is on the ground (selects the stance or swing reflex).
    rates : ndarray (4,)
        Written: ``a'`` (1/s), ``l_ce'`` (m/s), tendon force ``F`` (N), excitation ``u`` (1).
    """
    F_max, v_max_n, l_opt, l_slack = pm[0], pm[1], pm[2], pm[3]
    tau, w, c, N, K, eps_ref, beta, a_min = (shared[0], shared[1], shared[2], shared[3],
                                             shared[4], shared[5], shared[6], shared[7])
    ln = l_ce / l_opt
    stretch = ln - pm[6]
    u0, gain = (pm[4], pm[5]) if stance else (pm[7], pm[8])
    u = u0 + (gain * stretch if stretch > 0.0 else 0.0)
    u = min(max(u, a_min), 1.0)
    act = max(a, a_min)
    f_se = tendon_force((l_mtu - l_ce - l_slack) / l_slack, eps_ref)
    d = passive_force(ln, w) - f_se
    x = ce_velocity(act * force_length(ln, w, c), d, beta, K, N)
    rates[0] = (u - a) / tau
    rates[1] = x * v_max_n * l_opt
    rates[2] = F_max * f_se
    rates[3] = u


def isometric_state(pm, shared, a: float, l_mtu: float, tol: float = 1e-13) -> float:
    """The CE length at which a muscle of activation ``a`` is in isometric balance at MTU
    length ``l_mtu`` (``l_ce' = 0``), by bisection (m). A consistent start of the CE state."""
    pm = np.asarray(pm, dtype=float)
    shared = np.asarray(shared, dtype=float)
    rates = np.empty(4)
    lo, hi = 1e-3 * pm[2], l_mtu - 1e-12
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        muscle_state_rates(pm, shared, a, mid, l_mtu, True, rates)
        if rates[1] > 0.0:       # lengthening: the tendon pulls harder, balance is longer
            lo = mid
        else:
            hi = mid
        if hi - lo < tol:
            break
    return 0.5 * (lo + hi)
