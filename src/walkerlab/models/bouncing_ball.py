"""A ball bouncing on a sinusoidally vibrating table: an impacting system with analytic
periodic orbits and multipliers (validation model; also the paper-5 control example).

State ``x = (y, v, θ)``: ball height (m), velocity (m/s) and forcing phase θ (rad),
``θ' = ω``. The table is at ``s(θ) = a sin θ + offset``. In free flight ``y' = v, v' = −g``.
Impact when ``h = y − s(θ)`` crosses zero downwards; the relative velocity reverses with
restitution ``r``: ``v⁺ = (1 + r) ṡ − r v⁻`` with ``ṡ = a ω cos θ``.

Period-1 motion (one impact per forcing period T = 2π/ω): the ball leaves with ``v⁺ = gT/2``
at phases ``θ*`` with ``cos θ* = (1 − r) g T / (2 (1 + r) a ω)`` (:func:`period_one_orbits`);
the Jacobian of the impact map is known in closed form (:func:`impact_map_jacobian`).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ModelError
from ..hybrid import kernels as K
from ..hybrid.system import Event, HybridSystem, Parameter

__all__ = ["bouncing_ball", "period_one_orbits", "impact_map_jacobian"]

_A, _OMEGA, _R, _G, _OFFSET = range(5)


@K.rhs_kernel
def _rhs(x, s, p, out):
    out[0] = x[1]
    out[1] = -p[_G]
    out[2] = p[_OMEGA]


@K.jac_kernel
def _jac(x, s, p, J):
    J[:, :] = 0.0
    J[0, 1] = 1.0


@K.jac_kernel
def _rhs_p(x, s, p, Jp):
    Jp[:, :] = 0.0
    Jp[1, _G] = -1.0
    Jp[2, _OMEGA] = 1.0


@K.events_kernel
def _events(x, s, p, out):
    out[0] = x[0] - p[_A] * math.sin(x[2]) - p[_OFFSET]


@K.event_grad_kernel
def _event_grad(i, x, s, p, out):
    out[0] = 1.0
    out[1] = 0.0
    out[2] = -p[_A] * math.cos(x[2])


@K.event_grad_kernel
def _event_grad_p(i, x, s, p, out):
    out[:] = 0.0
    out[_A] = -math.sin(x[2])
    out[_OFFSET] = -1.0


@K.reset_kernel
def _reset(i, x, s, p, xo, so):
    sdot = p[_A] * p[_OMEGA] * math.cos(x[2])
    xo[0] = x[0]
    xo[1] = (1.0 + p[_R]) * sdot - p[_R] * x[1]
    xo[2] = x[2]


@K.reset_jac_kernel
def _reset_jac(i, x, s, p, G):
    G[:, :] = 0.0
    G[0, 0] = 1.0
    G[1, 1] = -p[_R]
    G[1, 2] = -(1.0 + p[_R]) * p[_A] * p[_OMEGA] * math.sin(x[2])
    G[2, 2] = 1.0


@K.reset_jac_kernel
def _reset_jac_p(i, x, s, p, Gp):
    c = math.cos(x[2])
    Gp[:, :] = 0.0
    Gp[1, _A] = (1.0 + p[_R]) * p[_OMEGA] * c
    Gp[1, _OMEGA] = (1.0 + p[_R]) * p[_A] * c
    Gp[1, _R] = p[_A] * p[_OMEGA] * c - x[1]


def bouncing_ball(a: float = 0.12, omega: float = 3.0 * math.pi, r: float = 0.5,
                  g: float = 9.81, offset: float = 0.0) -> HybridSystem:
    """The bouncing ball on a vibrating table.

    Parameters
    ----------
    a : float
        Table amplitude (m).
    omega : float
        Forcing frequency (rad/s).
    r : float
        Coefficient of restitution (0 <= r <= 1).
    g : float
        Gravity (m/s²).
    offset : float
        Mean table height (m); the control chapter moves it.

    Returns
    -------
    HybridSystem
        States ``y, v, theta``; event ``impact``.
    """
    src = "chosen here (as in the control probe): a validation model with analytic orbits"
    return HybridSystem(
        name="bouncing_ball",
        states=("y", "v", "theta"),
        parameters=[Parameter("a", a, "m", src, "table amplitude", minimum=0.0),
                    Parameter("omega", omega, "rad/s", src, "forcing frequency", positive=True),
                    Parameter("r", r, "", src, "coefficient of restitution", minimum=0.0,
                              maximum=1.0),
                    Parameter("g", g, "m/s^2", "standard gravity", "gravity", positive=True),
                    Parameter("offset", offset, "m", src, "mean table height")],
        events=[Event("impact", -1, "ball reaches the table: y - s(theta) = 0")],
        rhs=_rhs, events_kernel=_events, reset=_reset, jac=_jac, rhs_p=_rhs_p,
        event_grad=_event_grad, event_grad_p=_event_grad_p, reset_jac=_reset_jac,
        reset_jac_p=_reset_jac_p,
        description="ball on a sinusoidally vibrating table with a restitution law",
        state_units={"y": "m", "v": "m/s", "theta": "rad"})


def period_one_orbits(a: float, omega: float, r: float, g: float = 9.81,
                      offset: float = 0.0) -> list[np.ndarray]:
    """The two period-1 orbits as post-impact states ``(y, v, θ)`` with θ in (−π, π].

    Raises
    ------
    ModelError
        If the table is too weak for period-1 motion (``|cos θ*| > 1``), or for an
        amplitude, frequency or gravity that is not positive, or a restitution outside
        [0, 1].
    """
    for name, value in (("amplitude a", a), ("frequency omega", omega), ("gravity g", g)):
        if not (math.isfinite(value) and value > 0):
            raise ModelError(f"period_one_orbits: the {name} must be positive, got {value}")
    if not 0.0 <= r <= 1.0:
        raise ModelError(f"period_one_orbits: the restitution r must lie in [0, 1], got {r}")
    T = 2.0 * math.pi / omega
    denominator = 2.0 * (1.0 + r) * a * omega
    c = (1.0 - r) * g * T / denominator if denominator > 0.0 else math.inf
    if not math.isfinite(c):
        raise ModelError(f"period_one_orbits: a={a:g}, omega={omega:g}, g={g:g} are beyond "
                         "double precision (cos(theta*) overflows); rescale the units")
    if abs(c) > 1.0:
        raise ModelError(f"no period-1 orbit: cos(theta*) = {c:.4g} exceeds 1; raise a or omega")
    out = []
    for th in (math.acos(c), -math.acos(c)):
        out.append(np.array([a * math.sin(th) + offset, g * T / 2.0, th]))
    if not all(np.isfinite(o).all() for o in out):
        raise ModelError(f"period_one_orbits: the orbit's height or speed overflows for a={a:g}, "
                         f"omega={omega:g}, g={g:g}, offset={offset:g}; rescale the units")
    return out


def impact_map_jacobian(theta: float, a: float, omega: float, r: float,
                        g: float = 9.81) -> np.ndarray:
    """Closed-form Jacobian of the impact map (θ_k, v_k) -> (θ_k+1, v_k+1) on a period-1 orbit.

    Derived by implicit differentiation of the flight condition
    ``s(θ_k) + v_k τ − g τ²/2 = s(θ_k+1)``, ``τ = (θ_k+1 − θ_k)/ω``, and the impact law.
    Its eigenvalues are the orbit's nontrivial Floquet multipliers.
    """
    T = 2.0 * math.pi / omega
    v = g * T / 2.0
    vm = v - g * T                       # velocity just before the next impact (= -v)
    sp0 = a * math.cos(theta)            # ds/dθ at both impacts (same phase mod 2π)
    F_th0 = sp0 - vm / omega
    F_v0 = T
    F_th1 = vm / omega - sp0
    dth1_dth0 = -F_th0 / F_th1
    dth1_dv0 = -F_v0 / F_th1
    V1 = -(1.0 + r) * a * omega * math.sin(theta) + r * g / omega
    return np.array([[dth1_dth0, dth1_dv0],
                     [-r * g / omega + V1 * dth1_dth0, -r + V1 * dth1_dv0]])
