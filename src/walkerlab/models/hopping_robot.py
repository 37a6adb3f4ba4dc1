"""A hopping robot: a body and a foot coupled by a driven leg spring, leaving and striking
the ground.

Reconstruction for paper 5 (Dankowicz & Piiroinen 2002), whose equations are not available:
the thesis only says the hopping mechanism is an impacting system with jumps in the state
(sec. 2.1.2). Here a body of mass ``M`` (height ``y``) and a foot of mass ``m`` (height
``y_f`` of its centre) are joined by a leg: a linear spring of stiffness ``k`` and rest
length ``L``, a viscous damper ``c``, and a leg actuator that pushes body and foot apart with
the periodic force ``F_a sin θ``, ``θ' = ω`` (a motor driving the leg at a fixed rhythm).

- **Flight** (discrete state ``contact = 0``): both masses move,
  ``M y'' = F − M g`` and ``m y_f'' = −F − m g`` with the leg force
  ``F = k (L − (y − y_f)) − c (y' − y_f') + F_a sin θ``.
- **Touchdown** (event ``touchdown``): the foot's pad reaches the ground,
  ``y_f = ℓ`` (the pad extends ``ℓ`` below the foot's centre). The foot stops dead
  (a plastic impact: ``y_f'⁺ = 0``), a jump in the state.
- **Stance** (``contact = 1``): the foot rests, ``y_f' = 0``, and ``M y'' = F − M g``; the
  ground pushes with ``N = F + m g``.
- **Liftoff** (event ``liftoff``): ``N`` reaches zero and the foot leaves the ground (a switch
  of the vector field without a jump).
- **Section** (event ``strobe``): the forcing phase passes ``θ_s`` (mod 2π); θ wraps by −2π.

The pad length ``ℓ`` is the control: the robot extends or retracts its foot pad between hops,
while the foot is in the air, which moves the touchdown surface and nothing else — the pad is
massless and touches nothing in flight, so ``ℓ`` enters neither the vector field nor any jump.

State ``(y, v, y_f, v_f, θ)`` in m, m/s, rad; SI parameters.
"""

from __future__ import annotations

import math

from ..hybrid import kernels as K
from ..hybrid.system import Event, HybridSystem, Parameter

__all__ = ["hopping_robot", "hopping_contact"]

(_M, _MF, _K, _C, _L, _FA, _OMEGA, _G, _ELL, _THETA_S) = range(10)
_TWO_PI = 2.0 * math.pi


@K.rhs_kernel
def _rhs(x, s, p, out):
    F = (p[_K] * (p[_L] - (x[0] - x[2])) - p[_C] * (x[1] - x[3])
         + p[_FA] * math.sin(x[4]))
    out[0] = x[1]
    out[1] = F / p[_M] - p[_G]
    if s[0] == 0:
        out[2] = x[3]
        out[3] = -F / p[_MF] - p[_G]
    else:
        out[2] = 0.0
        out[3] = 0.0
    out[4] = p[_OMEGA]


@K.jac_kernel
def _jac(x, s, p, J):
    # gradient of F with respect to (y, v, y_f, v_f, theta)
    dF = (-p[_K], -p[_C], p[_K], p[_C], p[_FA] * math.cos(x[4]))
    J[:, :] = 0.0
    J[0, 1] = 1.0
    for j in range(5):
        J[1, j] = dF[j] / p[_M]
    if s[0] == 0:
        J[2, 3] = 1.0
        for j in range(5):
            J[3, j] = -dF[j] / p[_MF]


@K.jac_kernel
def _rhs_p(x, s, p, Jp):
    F = (p[_K] * (p[_L] - (x[0] - x[2])) - p[_C] * (x[1] - x[3])
         + p[_FA] * math.sin(x[4]))
    Jp[:, :] = 0.0
    # dF/dk, dF/dc, dF/dL, dF/dFa
    dFk = p[_L] - (x[0] - x[2])
    dFc = -(x[1] - x[3])
    dFL = p[_K]
    dFa = math.sin(x[4])
    Jp[1, _M] = -F / (p[_M] * p[_M])
    Jp[1, _K] = dFk / p[_M]
    Jp[1, _C] = dFc / p[_M]
    Jp[1, _L] = dFL / p[_M]
    Jp[1, _FA] = dFa / p[_M]
    Jp[1, _G] = -1.0
    if s[0] == 0:
        Jp[3, _MF] = F / (p[_MF] * p[_MF])
        Jp[3, _K] = -dFk / p[_MF]
        Jp[3, _C] = -dFc / p[_MF]
        Jp[3, _L] = -dFL / p[_MF]
        Jp[3, _FA] = -dFa / p[_MF]
        Jp[3, _G] = -1.0
    Jp[4, _OMEGA] = 1.0


@K.events_kernel
def _events(x, s, p, out):
    if s[0] == 0:
        out[0] = x[2] - p[_ELL]                                   # touchdown
        out[1] = math.nan
    else:
        out[0] = math.nan
        out[1] = (p[_K] * (p[_L] - (x[0] - x[2])) - p[_C] * (x[1] - x[3])
                  + p[_FA] * math.sin(x[4]) + p[_MF] * p[_G])     # ground reaction N
    out[2] = math.sin(x[4] - p[_THETA_S])                          # strobe


@K.event_grad_kernel
def _event_grad(i, x, s, p, out):
    out[:] = 0.0
    if i == 0:
        out[2] = 1.0
    elif i == 1:
        out[0] = -p[_K]
        out[1] = -p[_C]
        out[2] = p[_K]
        out[3] = p[_C]
        out[4] = p[_FA] * math.cos(x[4])
    else:
        out[4] = math.cos(x[4] - p[_THETA_S])


@K.event_grad_kernel
def _event_grad_p(i, x, s, p, out):
    out[:] = 0.0
    if i == 0:
        out[_ELL] = -1.0
    elif i == 1:
        out[_K] = p[_L] - (x[0] - x[2])
        out[_C] = -(x[1] - x[3])
        out[_L] = p[_K]
        out[_FA] = math.sin(x[4])
        out[_MF] = p[_G]
        out[_G] = p[_MF]
    else:
        out[_THETA_S] = -math.cos(x[4] - p[_THETA_S])


@K.reset_kernel
def _reset(i, x, s, p, xo, so):
    xo[:] = x[:]
    so[:] = s[:]
    if i == 0:
        xo[3] = 0.0
        so[0] = 1
    elif i == 1:
        so[0] = 0
    else:
        xo[4] = x[4] - _TWO_PI


@K.reset_jac_kernel
def _reset_jac(i, x, s, p, G):
    G[:, :] = 0.0
    for j in range(5):
        G[j, j] = 1.0
    if i == 0:
        G[3, 3] = 0.0


@K.reset_jac_kernel
def _reset_jac_p(i, x, s, p, Gp):
    Gp[:, :] = 0.0


def hopping_robot(M: float = 1.0, m: float = 0.2, k: float = 1000.0, c: float = 4.0,
                  L: float = 0.2, Fa: float = 20.0, omega: float = 26.5, g: float = 9.81,
                  ell: float = 0.02, theta_s: float = 4.5) -> HybridSystem:
    """A one-legged hopping robot on rigid ground (body, foot, driven leg spring).

    Parameters
    ----------
    M, m : float
        Body and foot masses (kg).
    k : float
        Leg spring stiffness (N/m).
    c : float
        Leg damping (N·s/m).
    L : float
        Rest length of the leg spring (m).
    Fa : float
        Amplitude of the leg actuator force (N); above ``(M + m) g`` the robot can lift off.
    omega : float
        Actuator frequency (rad/s).
    g : float
        Gravity (m/s²).
    ell : float
        Foot-pad length (m): touchdown when the foot's centre is this high. The control
        parameter; it only enters the touchdown surface.
    theta_s : float
        Forcing phase of the stroboscopic section (rad); choose it in the flight phase.

    Returns
    -------
    HybridSystem
        States ``y, v, yf, vf, theta``; discrete state ``contact`` (0 flight, 1 stance);
        events ``touchdown``, ``liftoff`` and ``strobe``. Analytic derivative kernels.

    Notes
    -----
    The foot impact is plastic, so a landing cannot bounce; but if the ground reaction is
    negative at touchdown the foot leaves at once, and a sequence of such contacts raises
    :class:`~walkerlab.errors.ZenoError`. A stroboscopic section placed in stance needs the
    discrete state ``contact = 1`` on it (``PoincareMap(..., s0={"contact": 1})``).
    """
    src = ("chosen here because the thesis gives no values: a 1 kg laboratory hopper with "
           "a light foot and a stiff leg")
    drive = ("chosen here: a drive that lifts the robot off (its weight (M + m) g is 11.8 N) "
             "with one hop per actuator cycle; the period-1 hop doubles at 24.7 rad/s")
    return HybridSystem(
        name="hopping_robot",
        states=("y", "v", "yf", "vf", "theta"),
        parameters=[
            Parameter("M", M, "kg", src, "body mass", positive=True),
            Parameter("m", m, "kg", src, "foot mass", positive=True),
            Parameter("k", k, "N/m", src, "leg spring stiffness", positive=True),
            Parameter("c", c, "N s/m", src, "leg damping", minimum=0.0),
            Parameter("L", L, "m", src, "leg spring rest length", positive=True),
            Parameter("Fa", Fa, "N", drive, "leg actuator force amplitude"),
            Parameter("omega", omega, "rad/s", drive, "leg actuator frequency",
                      positive=True),
            Parameter("g", g, "m/s^2", "standard gravity", "gravity", positive=True),
            Parameter("ell", ell, "m", "the control (paper 5: a parameter of the "
                      "discontinuity); value chosen here", "foot-pad length"),
            Parameter("theta_s", theta_s, "rad", "chosen here: a phase in the flight phase",
                      "forcing phase of the stroboscopic section")],
        events=[Event("touchdown", -1, "the foot pad reaches the ground: yf - ell = 0"),
                Event("liftoff", -1, "the ground reaction vanishes: N = F + m g = 0"),
                Event("strobe", +1, "stroboscopic section: the actuator phase passes theta_s")],
        rhs=_rhs, events_kernel=_events, reset=_reset, discrete={"contact": 0},
        jac=_jac, rhs_p=_rhs_p, event_grad=_event_grad, event_grad_p=_event_grad_p,
        reset_jac=_reset_jac, reset_jac_p=_reset_jac_p,
        description="one-legged hopping robot: body and foot joined by a driven leg spring",
        state_units={"y": "m", "v": "m/s", "yf": "m", "vf": "m/s", "theta": "rad"})


def hopping_contact(x, p) -> dict:
    """The discrete state consistent with a continuous state of :func:`hopping_robot`.

    The foot is on the ground (``contact = 1``) when it is at rest at the touchdown height,
    ``v_f = 0`` and ``|y_f − ℓ| ≤ 1e-9 m`` (after a touchdown ``y_f`` equals ``ℓ`` to the
    event-location accuracy); otherwise it is in flight. Pass it as ``s0`` to a
    :class:`~walkerlab.PoincareMap` whose section may fall in either phase.

    Parameters
    ----------
    x : array-like
        State ``(y, v, yf, vf, theta)``.
    p : array-like
        Full parameter vector of the model (``ell`` is its 9th entry).
    """
    on_ground = x[3] == 0.0 and abs(x[2] - p[_ELL]) <= 1e-9
    return {"contact": int(on_ground)}
