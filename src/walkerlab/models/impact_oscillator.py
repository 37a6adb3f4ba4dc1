"""A forced van der Pol oscillator with an impact wall (papers 3 and 4).

State ``x = (x, v, θ)``: displacement, velocity and forcing phase, ``θ' = ω``. Between
impacts

    x' = v,    v' = ε (1 − x²) v − x + A cos θ,    θ' = ω,

a three-dimensional autonomous flow. The wall is the plane ``x = σ`` (a two-dimensional
surface in the three-dimensional state space); the motion lives in ``x ≤ σ``. At an impact
the velocity is reversed with a coefficient of restitution ``r``: ``v⁺ = −r v⁻``.

Events (in this order):

``impact``
    ``h = σ − x`` crossing zero downwards (the oscillator reaches the wall); reset
    ``v ↦ −r v``.
``apex``
    ``h = v`` crossing zero downwards: a local maximum of ``x`` (a monitor: the reset
    leaves the state unchanged). The apexes of a quasiperiodic attractor trace a closed
    curve whose highest point is where the attractor first touches the wall
    (:func:`walkerlab.analysis.grazing.locate_grazing`).
``strobe``
    ``h = sin(θ − θ₀)`` crossing zero upwards: once per forcing period, at the phase
    ``θ₀ = phase0`` (a monitor). ``PoincareMap(system, "strobe", free=["x", "v"],
    reference={"theta": phase0})`` is the stroboscopic map.

Dimensionless units (time in units of the inverse linear natural frequency). The model is a
reconstruction: the parameters of paper 3 are not known (see the chapter's parameter
table); the defaults are those of the independent probe, for which the wall-free motion is
a two-frequency quasiperiodic attractor.
"""

from __future__ import annotations

import math

from ..errors import ModelError
from ..hybrid import kernels as K
from ..hybrid.system import Event, HybridSystem, Parameter

__all__ = ["van_der_pol_impact"]

_EPS, _A, _OMEGA, _R, _SIGMA, _PHASE0 = range(6)
IMPACT, APEX, STROBE = range(3)


@K.rhs_kernel
def _rhs(x, s, p, out):
    out[0] = x[1]
    out[1] = p[_EPS] * (1.0 - x[0] * x[0]) * x[1] - x[0] + p[_A] * math.cos(x[2])
    out[2] = p[_OMEGA]


@K.jac_kernel
def _jac(x, s, p, J):
    J[:, :] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -2.0 * p[_EPS] * x[0] * x[1] - 1.0
    J[1, 1] = p[_EPS] * (1.0 - x[0] * x[0])
    J[1, 2] = -p[_A] * math.sin(x[2])


@K.jac_kernel
def _rhs_p(x, s, p, Jp):
    Jp[:, :] = 0.0
    Jp[1, _EPS] = (1.0 - x[0] * x[0]) * x[1]
    Jp[1, _A] = math.cos(x[2])
    Jp[2, _OMEGA] = 1.0


@K.events_kernel
def _events(x, s, p, out):
    out[IMPACT] = p[_SIGMA] - x[0]
    out[APEX] = x[1]
    out[STROBE] = math.sin(x[2] - p[_PHASE0])


@K.event_grad_kernel
def _event_grad(i, x, s, p, out):
    out[:] = 0.0
    if i == IMPACT:
        out[0] = -1.0
    elif i == APEX:
        out[1] = 1.0
    else:
        out[2] = math.cos(x[2] - p[_PHASE0])


@K.event_grad_kernel
def _event_grad_p(i, x, s, p, out):
    out[:] = 0.0
    if i == IMPACT:
        out[_SIGMA] = 1.0
    elif i == STROBE:
        out[_PHASE0] = -math.cos(x[2] - p[_PHASE0])


@K.reset_kernel
def _reset(i, x, s, p, xo, so):
    xo[0] = x[0]
    xo[1] = -p[_R] * x[1] if i == IMPACT else x[1]
    xo[2] = x[2]
    so[:] = s


@K.reset_jac_kernel
def _reset_jac(i, x, s, p, G):
    G[:, :] = 0.0
    G[0, 0] = 1.0
    G[1, 1] = -p[_R] if i == IMPACT else 1.0
    G[2, 2] = 1.0


@K.reset_jac_kernel
def _reset_jac_p(i, x, s, p, Gp):
    Gp[:, :] = 0.0
    if i == IMPACT:
        Gp[1, _R] = -x[1]


def van_der_pol_impact(eps: float = 0.2, A: float = 0.3, omega: float = 1.618,
                       r: float = 0.8, sigma: float = 2.161, phase0: float = 0.0
                       ) -> HybridSystem:
    """The forced van der Pol oscillator with an impact wall at ``x = σ``.

    Parameters
    ----------
    eps : float
        Van der Pol damping parameter ε (> 0: a self-excited limit cycle of amplitude ≈ 2).
    A : float
        Forcing amplitude.
    omega : float
        Forcing frequency (the free oscillation has frequency ≈ 1 − ε²/16). The default,
        close to the golden mean, keeps the response far from low-order resonances.
    r : float
        Coefficient of restitution at the wall, ``0 ≤ r ≤ 1``.
    sigma : float
        Position of the wall. A value above the attractor's largest ``x`` (e.g. 10) gives
        the wall-free oscillator.
    phase0 : float
        Forcing phase (rad) of the ``strobe`` section.

    Returns
    -------
    HybridSystem
        States ``x, v, theta``; events ``impact``, ``apex``, ``strobe`` (module docstring).

    Raises
    ------
    ModelError
        If ``r`` is outside [0, 1] or ``omega`` is not positive (the strobe section would
        never be crossed upwards).
    """
    if not 0.0 <= r <= 1.0:
        raise ModelError(f"the coefficient of restitution must lie in [0, 1], got r={r}")
    if not omega > 0.0:
        raise ModelError(f"the forcing frequency must be positive, got omega={omega}")
    probe = "vdp probe (reference/vdp_probe.md): gives a quasiperiodic torus"
    return HybridSystem(
        name="van_der_pol_impact",
        states=("x", "v", "theta"),
        parameters=[Parameter("eps", eps, "", probe, "van der Pol damping ε"),
                    Parameter("A", A, "", probe, "forcing amplitude"),
                    Parameter("omega", omega, "", probe + "; near the golden mean",
                              "forcing frequency", positive=True),
                    Parameter("r", r, "", probe, "coefficient of restitution", minimum=0.0,
                              maximum=1.0),
                    Parameter("sigma", sigma, "", "varied: the grazing parameter",
                              "wall position"),
                    Parameter("phase0", phase0, "rad", "chosen per section",
                              "forcing phase of the strobe section")],
        events=[Event("impact", -1, "the oscillator reaches the wall: sigma - x = 0"),
                Event("apex", -1, "local maximum of x: v = 0 (monitor)"),
                Event("strobe", +1, "forcing phase theta = phase0 mod 2 pi (monitor)")],
        rhs=_rhs, events_kernel=_events, reset=_reset, jac=_jac, rhs_p=_rhs_p,
        event_grad=_event_grad, event_grad_p=_event_grad_p, reset_jac=_reset_jac,
        reset_jac_p=_reset_jac_p,
        description="forced van der Pol oscillator with an impact wall x = sigma",
        state_units={"x": "", "v": "", "theta": "rad"})
