"""A Braille printer: a driven print hammer (embosser) striking a movable platen stop.

Reconstruction for paper 5 (Dankowicz & Piiroinen 2002), whose equations are not available:
the thesis only says the printer is an impacting system with reversing velocities (sec.
2.1.2). The hammer is a mass on a spring with a viscous loss, pushed by a periodic solenoid
force towards the platen (the paper and its backing); it strikes the platen and rebounds
with a coefficient of restitution. The gap to the platen is the control: an embosser can
move its platen (a screw or a cam) between strokes, while the hammer is away from it, which
moves the impact surface and so the timing of the next impact — control that acts only
through the discontinuity.

Dimensionless form (time in units of ``1/ω_n = √(m/k)``, displacement in units of the static
deflection ``F/k`` under the force amplitude ``F``):

    x'' + 2 ζ x' + x = cos θ,     θ' = ω,            x < σ,
    x = σ, x' > 0  ->  x'⁺ = −r x'⁻                  (impact on the platen),

with state ``(x, v, θ)``. A second event, ``strobe``, fires each time the forcing phase
passes ``θ_s`` (mod 2π) and wraps θ back by 2π: it is the stroboscopic Poincaré section,
which does not depend on the gap σ, so a gap set on the section and held until the next
section acts on the next impact only (the set-up in which the controlled Jacobian of
:mod:`walkerlab.control` needs no hidden state).

For ``σ > 0`` (the platen beyond the hammer's rest position) a one-impact-per-period motion
exists for gaps up to a saddle-node (fold) value (σ ≈ 0.597 at the defaults), on two branches: a stable one (larger
amplitude) and an unstable one, close to each other near the fold — the two periodic motions
the chapter stabilises, destabilises and switches between.
"""

from __future__ import annotations

import math

from ..hybrid import kernels as K
from ..hybrid.system import Event, HybridSystem, Parameter

__all__ = ["braille_printer"]

_ZETA, _OMEGA, _SIGMA, _R, _THETA_S = range(5)
_TWO_PI = 2.0 * math.pi


@K.rhs_kernel
def _rhs(x, s, p, out):
    out[0] = x[1]
    out[1] = math.cos(x[2]) - 2.0 * p[_ZETA] * x[1] - x[0]
    out[2] = p[_OMEGA]


@K.jac_kernel
def _jac(x, s, p, J):
    J[:, :] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -1.0
    J[1, 1] = -2.0 * p[_ZETA]
    J[1, 2] = -math.sin(x[2])


@K.jac_kernel
def _rhs_p(x, s, p, Jp):
    Jp[:, :] = 0.0
    Jp[1, _ZETA] = -2.0 * x[1]
    Jp[2, _OMEGA] = 1.0


@K.events_kernel
def _events(x, s, p, out):
    out[0] = p[_SIGMA] - x[0]                 # impact: gap to the platen closes
    out[1] = math.sin(x[2] - p[_THETA_S])     # strobe: phase passes theta_s (mod 2 pi)


@K.event_grad_kernel
def _event_grad(i, x, s, p, out):
    out[:] = 0.0
    if i == 0:
        out[0] = -1.0
    else:
        out[2] = math.cos(x[2] - p[_THETA_S])


@K.event_grad_kernel
def _event_grad_p(i, x, s, p, out):
    out[:] = 0.0
    if i == 0:
        out[_SIGMA] = 1.0
    else:
        out[_THETA_S] = -math.cos(x[2] - p[_THETA_S])


@K.reset_kernel
def _reset(i, x, s, p, xo, so):
    xo[0] = x[0]
    xo[1] = -p[_R] * x[1] if i == 0 else x[1]
    xo[2] = x[2] if i == 0 else x[2] - _TWO_PI
    so[:] = s[:]


@K.reset_jac_kernel
def _reset_jac(i, x, s, p, G):
    G[:, :] = 0.0
    G[0, 0] = 1.0
    G[1, 1] = -p[_R] if i == 0 else 1.0
    G[2, 2] = 1.0


@K.reset_jac_kernel
def _reset_jac_p(i, x, s, p, Gp):
    Gp[:, :] = 0.0
    if i == 0:
        Gp[1, _R] = -x[1]


def braille_printer(zeta: float = 0.05, omega: float = 1.8, sigma: float = 0.57,
                    r: float = 0.6, theta_s: float = 0.0) -> HybridSystem:
    """The driven print hammer of a Braille embosser with a movable platen (dimensionless).

    Parameters
    ----------
    zeta : float
        Damping ratio of the hammer suspension (−).
    omega : float
        Solenoid drive frequency in units of the hammer's natural frequency (−).
    sigma : float
        Gap from the hammer's rest position to the platen, in units of the static deflection
        ``F/k`` (−). This is the control parameter; it only enters the impact surface.
    r : float
        Coefficient of restitution of hammer and platen (0 < r < 1).
    theta_s : float
        Forcing phase of the stroboscopic section (rad); choose it where the hammer is away
        from the platen, so that a gap changed on the section cannot cut through the hammer.

    Returns
    -------
    HybridSystem
        States ``x, v, theta``; events ``impact`` (direction −1 of ``σ − x``) and ``strobe``
        (direction +1 of ``sin(θ − θ_s)``, which wraps θ by −2π). Analytic derivative kernels.

    Notes
    -----
    A sticking (chattering) sequence of impacts is not modelled: a motion whose impacts
    accumulate raises :class:`~walkerlab.errors.ZenoError`. The period-1 motions used in the
    chapter have one impact per forcing period with impact speeds of order 1.
    """
    src = ("chosen here because the thesis gives no values: a lightly damped hammer driven "
           "above resonance has coexisting stable and unstable one-impact motions")
    return HybridSystem(
        name="braille_printer",
        states=("x", "v", "theta"),
        parameters=[
            Parameter("zeta", zeta, "", src, "damping ratio of the hammer suspension",
                      minimum=0.0),
            Parameter("omega", omega, "", src, "drive frequency / natural frequency",
                      positive=True),
            Parameter("sigma", sigma, "", "the control (paper 5: a parameter of the "
                      "discontinuity); value chosen here", "gap to the platen / (F/k)"),
            Parameter("r", r, "", "chosen here: a hard hammer on paper over a steel platen",
                      "coefficient of restitution", minimum=0.0, maximum=1.0),
            Parameter("theta_s", theta_s, "rad", "chosen here: a phase at which the hammer "
                      "is away from the platen", "forcing phase of the stroboscopic section")],
        events=[Event("impact", -1, "the hammer reaches the platen: sigma - x = 0"),
                Event("strobe", +1, "stroboscopic section: the forcing phase passes theta_s")],
        rhs=_rhs, events_kernel=_events, reset=_reset, jac=_jac, rhs_p=_rhs_p,
        event_grad=_event_grad, event_grad_p=_event_grad_p, reset_jac=_reset_jac,
        reset_jac_p=_reset_jac_p,
        description="driven print hammer of a Braille embosser against a movable platen "
                    "(dimensionless)",
        state_units={"x": "F/k", "v": "F/(k ω_n)", "theta": "rad"})
