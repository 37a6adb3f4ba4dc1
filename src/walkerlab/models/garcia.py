"""The simplest walking model of Garcia, Chatterjee, Ruina and Coleman (1998).

A point-mass hip on two massless legs of unit length with point feet, in the limit of
vanishing foot mass (β → 0). Time is in units of √(l/g). The state is
``x = (θ, θ', φ, φ')``: stance-leg angle from the slope normal and the angle between the
legs. Between heel strikes

    θ'' = sin(θ − γ),
    φ'' = sin(θ − γ) + sin φ (θ'^2 − cos(θ − γ)),

and heel strike happens when ``φ − 2θ`` crosses zero upwards. After a strike ``φ − 2θ`` starts
at zero, grows, and crosses zero downwards near mid-stance (at γ = 0.009: t ≈ 1.80 of the
3.88 period, θ ≈ 0.015), the swing foot scuffing through the ground, which this idealised
model ignores as Garcia et al. do. The legs swap roles at heel strike:

    θ⁺ = −θ⁻,  θ'⁺ = cos(2θ⁻) θ'⁻,  φ⁺ = −2θ⁻,  φ'⁺ = cos(2θ⁻)(1 − cos(2θ⁻)) θ'⁻.

Reference values (Garcia et al. 1998; their code): at γ = 0.009 the stable long-period gait
has (θ, θ') = (0.20031090049483, −0.19983247291764) just after heel strike, and an unstable
short-period gait coexists; the stable gait period-doubles near γ = 0.0151.

The walker falls when its hip reaches the slope, ``cos θ`` crossing zero downwards (event
``fall``, declared ``ends_motion``: a stride map stops there with
:class:`~walkerlab.errors.MotionEndedError`; its reset leaves the state unchanged).
"""

from __future__ import annotations

import math

from ..hybrid import kernels as K
from ..hybrid.system import Event, HybridSystem, Parameter

__all__ = ["simplest_walker", "GARCIA_FIXED_POINT_0009"]

#: (θ, θ') just after heel strike of the stable gait at γ = 0.009 (Garcia et al. 1998)
GARCIA_FIXED_POINT_0009 = (0.20031090049483, -0.19983247291764)


@K.rhs_kernel
def _rhs(x, s, p, out):
    th, dth, ph = x[0], x[1], x[2]
    a = math.sin(th - p[0])
    out[0] = dth
    out[1] = a
    out[2] = x[3]
    out[3] = a + math.sin(ph) * (dth * dth - math.cos(th - p[0]))


@K.jac_kernel
def _jac(x, s, p, J):
    th, dth, ph = x[0], x[1], x[2]
    c = math.cos(th - p[0])
    sn = math.sin(th - p[0])
    J[:, :] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = c
    J[2, 3] = 1.0
    J[3, 0] = c + math.sin(ph) * sn
    J[3, 1] = 2.0 * dth * math.sin(ph)
    J[3, 2] = math.cos(ph) * (dth * dth - c)


@K.jac_kernel
def _rhs_p(x, s, p, Jp):
    th, ph = x[0], x[2]
    c = math.cos(th - p[0])
    sn = math.sin(th - p[0])
    Jp[:, :] = 0.0
    Jp[1, 0] = -c
    Jp[3, 0] = -c - math.sin(ph) * sn


@K.events_kernel
def _events(x, s, p, out):
    out[0] = x[2] - 2.0 * x[0]          # heel strike
    out[1] = math.cos(x[0])             # hip height above the slope (leg lengths): the fall


@K.event_grad_kernel
def _event_grad(i, x, s, p, out):
    out[:] = 0.0
    if i == 0:
        out[0] = -2.0
        out[2] = 1.0
    else:
        out[0] = -math.sin(x[0])


@K.reset_kernel
def _reset(i, x, s, p, xo, so):
    if i == 1:                          # the fall: the state is kept
        for k in range(4):
            xo[k] = x[k]
        return
    th, dth = x[0], x[1]
    c = math.cos(2.0 * th)
    xo[0] = -th
    xo[1] = c * dth
    xo[2] = -2.0 * th
    xo[3] = c * (1.0 - c) * dth


@K.reset_jac_kernel
def _reset_jac(i, x, s, p, G):
    G[:, :] = 0.0
    if i == 1:
        for k in range(4):
            G[k, k] = 1.0
        return
    th, dth = x[0], x[1]
    c = math.cos(2.0 * th)
    s2 = math.sin(2.0 * th)
    G[0, 0] = -1.0
    G[1, 0] = -2.0 * s2 * dth
    G[1, 1] = c
    G[2, 0] = -2.0
    G[3, 0] = -2.0 * s2 * (1.0 - 2.0 * c) * dth
    G[3, 1] = c * (1.0 - c)


def simplest_walker(gamma: float = 0.009, *, analytic_derivatives: bool = True) -> HybridSystem:
    """The simplest walking model as a :class:`~walkerlab.HybridSystem`.

    Parameters
    ----------
    gamma : float
        Default slope (rad).
    analytic_derivatives : bool
        Provide the hand-derived Jacobian kernels (default). With ``False`` the integrator
        differentiates numerically (the finite-difference path, used to cross-check).

    Returns
    -------
    HybridSystem
        States ``theta, dtheta, phi, dphi``; parameter ``gamma``; events ``heelstrike``
        and ``fall``.
    """
    ad = analytic_derivatives
    return HybridSystem(
        name="simplest_walker",
        states=("theta", "dtheta", "phi", "dphi"),
        parameters=[Parameter("gamma", gamma, "rad", "Garcia et al. (1998)", "slope angle")],
        events=[Event("heelstrike", +1, "swing foot reaches the ground: phi - 2 theta = 0"),
                Event("fall", -1, "the hip reaches the slope: cos theta = 0", ends_motion=True)],
        rhs=_rhs, events_kernel=_events, reset=_reset,
        jac=_jac if ad else None, rhs_p=_rhs_p if ad else None,
        event_grad=_event_grad if ad else None, reset_jac=_reset_jac if ad else None,
        description="Garcia et al. (1998) simplest walking model, time in units of sqrt(l/g)",
        state_units={"theta": "rad", "dtheta": "rad", "phi": "rad", "dphi": "rad"},
    )
