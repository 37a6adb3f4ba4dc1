"""A block on a spring, dragged by a moving belt: the stick–slip oscillator.

The validation model of the dry-friction law (:mod:`walkerlab.mechanics.friction`). A block
of mass ``m`` is held by a spring ``k`` and a damper ``c`` to a wall and rests with the
normal force ``F_n`` on a belt that moves at the speed ``v_b``. The contact between block and
belt sticks or slips:

- **stick** (``mode = 0``): the belt holds the block through a stiff anchor spring–damper
  (``k_t``, ``c_t``), the compliant stick of the walkers' ground law. ``d`` is the anchor's
  stretch (block minus anchor) and ``d' = v − v_b``; the tangential force is
  ``F_t = −k_t d − c_t (v − v_b)``;
- **slip** (``mode = 1``): ``F_t = sense·μ F_n`` on the friction cone, opposite the slip
  velocity ``v − v_b``; ``d`` is held (it is reset when the block sticks again).

Between the switches ``m v' = −k x − c v + F_t``; the motion is piecewise linear, so the
stick–slip cycle has an answer that does not use the integrator
(:func:`stick_slip_cycle`: matrix exponentials and root finding), against which the
integrator, the saltation monodromy and the energy balance are checked.

Events (in this order):

``breakaway``
    In stick: ``μ_s F_n − |F_t|`` crossing zero downwards (the stick force reaches the cone);
    reset: slip, with the sense of the stick force.
``stick``
    In slip: ``sense·(v − v_b)`` crossing zero upwards (the slip velocity vanishes); reset:
    stick, with the anchor where its force equals the slip force (``d = −sense·μ F_n/k_t``),
    so the force is continuous.
``turn``
    ``v`` crossing zero downwards: the block's farthest point from the wall (a monitor, and a
    section for return maps).

States ``(x, v, d)``: position of the block from the spring's rest position (m), its velocity
(m/s) and the anchor stretch (m). :func:`belt_force` gives ``F_t`` along a trajectory. Between
switches the block's energy ``½ m v² + ½ k x²`` changes by ``∫ (F_t v − c v²) dt``; over a
cycle the contact's work relative to the belt, ``∮ F_t (v − v_b) dt``, is negative: the
contact takes energy from the belt, it never gives it (the tests check both).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConvergenceError, ModelError
from ..hybrid import kernels as K
from ..hybrid.system import Event, HybridSystem, Parameter
from ..mechanics.friction import (anchor_force, check_coefficients, cone_margin, force_sense,
                                  restick_stretch, slip_force, slip_stop)

__all__ = ["stick_slip_oscillator", "belt_force", "StickSlipCycle", "stick_slip_cycle"]

_M, _K, _C, _VB, _N, _MUS, _MU, _KT, _CT = range(9)
BREAKAWAY, STICK, TURN = range(3)
_STICK_MODE, _SLIP_MODE = 0, 1


@K.rhs_kernel
def _rhs(x, s, p, out):
    v = x[1]
    rel = v - p[_VB]
    if s[0] == _STICK_MODE:
        F = anchor_force(p[_KT], p[_CT], x[2], rel)
        out[2] = rel
    else:
        F = slip_force(p[_MU], p[_N], s[1])
        out[2] = 0.0
    out[0] = v
    out[1] = (-p[_K] * x[0] - p[_C] * v + F) / p[_M]


@K.jac_kernel
def _jac(x, s, p, J):
    J[:, :] = 0.0
    if s[0] == _STICK_MODE:                           # ∂F_t/∂v = -c_t, ∂F_t/∂d = -k_t
        Fv, Fd = -p[_CT], -p[_KT]
        J[2, 1] = 1.0
    else:
        Fv, Fd = 0.0, 0.0
    J[0, 1] = 1.0
    J[1, 0] = -p[_K] / p[_M]
    J[1, 1] = (-p[_C] + Fv) / p[_M]
    J[1, 2] = Fd / p[_M]


@K.jac_kernel
def _rhs_p(x, s, p, Jp):
    v = x[1]
    rel = v - p[_VB]
    Jp[:, :] = 0.0
    Fp = np.zeros(9)                                  # ∂F_t/∂p
    if s[0] == _STICK_MODE:
        F = anchor_force(p[_KT], p[_CT], x[2], rel)
        Fp[_VB] = p[_CT]
        Fp[_KT] = -x[2]
        Fp[_CT] = -rel
        Jp[2, _VB] = -1.0
    else:
        F = slip_force(p[_MU], p[_N], s[1])
        Fp[_N] = s[1] * p[_MU]
        Fp[_MU] = s[1] * p[_N]
    a = (-p[_K] * x[0] - p[_C] * v + F) / p[_M]
    for j in range(9):
        Jp[1, j] = Fp[j] / p[_M]
    Jp[1, _M] = -a / p[_M]
    Jp[1, _K] = -x[0] / p[_M]
    Jp[1, _C] = -v / p[_M]


@K.events_kernel
def _events(x, s, p, out):
    rel = x[1] - p[_VB]
    if s[0] == _STICK_MODE:
        out[BREAKAWAY] = cone_margin(p[_MUS], p[_N], anchor_force(p[_KT], p[_CT], x[2], rel))
        out[STICK] = np.nan
    else:
        out[BREAKAWAY] = np.nan
        out[STICK] = slip_stop(s[1], rel)
    out[TURN] = x[1]


@K.event_grad_kernel
def _event_grad(i, x, s, p, out):
    out[:] = 0.0
    if i == BREAKAWAY:
        sign = force_sense(anchor_force(p[_KT], p[_CT], x[2], x[1] - p[_VB]))
        out[1] = sign * p[_CT]
        out[2] = sign * p[_KT]
    elif i == STICK:
        out[1] = s[1]
    else:
        out[1] = 1.0


@K.event_grad_kernel
def _event_grad_p(i, x, s, p, out):
    out[:] = 0.0
    if i == BREAKAWAY:
        rel = x[1] - p[_VB]
        sign = force_sense(anchor_force(p[_KT], p[_CT], x[2], rel))
        out[_MUS] = p[_N]
        out[_N] = p[_MUS]
        out[_VB] = -sign * p[_CT]
        out[_KT] = sign * x[2]
        out[_CT] = sign * rel
    elif i == STICK:
        out[_VB] = -s[1]


@K.reset_kernel
def _reset(i, x, s, p, xo, so):
    xo[:] = x
    so[:] = s
    if i == BREAKAWAY:
        so[0] = _SLIP_MODE
        so[1] = force_sense(anchor_force(p[_KT], p[_CT], x[2], x[1] - p[_VB]))
    elif i == STICK:
        so[0] = _STICK_MODE
        xo[2] = restick_stretch(p[_MU], p[_N], p[_KT], s[1])


@K.reset_jac_kernel
def _reset_jac(i, x, s, p, G):
    G[:, :] = 0.0
    for j in range(x.size):
        G[j, j] = 1.0
    if i == STICK:
        G[2, 2] = 0.0


@K.reset_jac_kernel
def _reset_jac_p(i, x, s, p, Gp):
    Gp[:, :] = 0.0
    if i == STICK:
        Gp[2, _MU] = -s[1] * p[_N] / p[_KT]
        Gp[2, _N] = -s[1] * p[_MU] / p[_KT]
        Gp[2, _KT] = s[1] * p[_MU] * p[_N] / (p[_KT] * p[_KT])


def stick_slip_oscillator(m: float = 1.0, k: float = 100.0, c: float = 0.5,
                          v_belt: float = 0.2, normal: float = 9.81, mu_static: float = 0.5,
                          mu: float = 0.3, k_contact: float = 1e5,
                          c_contact: float = 100.0) -> HybridSystem:
    """The block-on-belt stick–slip oscillator (module docstring).

    Parameters
    ----------
    m : float
        Mass of the block (kg).
    k, c : float
        Stiffness (N/m) and damping (N·s/m) of the block's support to the wall.
    v_belt : float
        Belt speed (m/s), > 0.
    normal : float
        Normal force between block and belt (N), ≥ 0 (the default is the weight of 1 kg).
    mu_static, mu : float
        Static (breakaway) and kinetic (slip) friction coefficients, ``mu_static > mu ≥ 0``
        (:func:`walkerlab.mechanics.friction.check_coefficients`).
    k_contact, c_contact : float
        Stiffness (N/m) and damping (N·s/m) of the anchor spring–damper that holds the
        block while it sticks: the walkers' ground values (1e5 N/m), with the damping chosen
        for a contact damping ratio of about 0.16.

    Returns
    -------
    HybridSystem
        States ``x, v, d``; discrete states ``mode`` (0 stick,
        1 slip) and ``sense`` (±1, the slip force's direction); events ``breakaway``,
        ``stick``, ``turn``.

    Raises
    ------
    ModelError
        If ``mu_static <= mu``, or a parameter is outside its range.

    Notes
    -----
    With the defaults the block sticks for about 0.09 s while the belt stretches the spring,
    breaks away at ``k x ≈ μ_s F_n``, slips back for about 0.55 s and sticks again: a stable
    stick–slip cycle whose nontrivial multiplier is small (the stick phase forgets most of a
    disturbance). Without the ``μ_s − μ`` gap and with ``c > 0`` there is no cycle: the slip
    phase spirals into the equilibrium ``k x = μ F_n``.
    """
    check_coefficients(mu_static, mu)
    chosen = "chosen here: a textbook stick-slip cycle (module docstring)"
    return HybridSystem(
        name="stick_slip_oscillator",
        states=("x", "v", "d"),
        parameters=[Parameter("m", m, "kg", chosen, "mass of the block", positive=True),
                    Parameter("k", k, "N/m", chosen, "stiffness of the support", positive=True),
                    Parameter("c", c, "N*s/m", chosen, "damping of the support", minimum=0.0),
                    Parameter("v_belt", v_belt, "m/s", chosen, "belt speed", positive=True),
                    Parameter("normal", normal, "N", chosen + "; the weight of 1 kg",
                              "normal force", minimum=0.0),
                    Parameter("mu_static", mu_static, "", chosen,
                              "static friction coefficient (breakaway)", minimum=0.0),
                    Parameter("mu", mu, "", chosen, "kinetic friction coefficient (slip)",
                              minimum=0.0),
                    Parameter("k_contact", k_contact, "N/m", "the walkers' k_ground_t",
                              "stiffness of the stick anchor", positive=True),
                    Parameter("c_contact", c_contact, "N*s/m",
                              "chosen here: contact damping ratio about 0.16",
                              "damping of the stick anchor", minimum=0.0)],
        events=[Event("breakaway", -1, "stick force reaches the cone: mu_static*F_n - |F_t| = 0"),
                Event("stick", +1, "slip velocity vanishes: sense*(v - v_belt) = 0"),
                Event("turn", -1, "farthest point from the wall: v = 0 (monitor)")],
        discrete={"mode": _STICK_MODE, "sense": 1},
        rhs=_rhs, events_kernel=_events, reset=_reset, jac=_jac, rhs_p=_rhs_p,
        event_grad=_event_grad, event_grad_p=_event_grad_p, reset_jac=_reset_jac,
        reset_jac_p=_reset_jac_p,
        description="block on a spring dragged by a belt, with stick-slip friction",
        state_units={"x": "m", "v": "m/s", "d": "m"},
        integrator_defaults={"rtol": 1e-10, "atol": 1e-12})


def belt_force(system: HybridSystem, x, s, p=None) -> np.ndarray:
    """The belt's tangential force on the block, ``F_t`` (N), at states ``x`` (shape
    ``(..., 3)``) with discrete states ``s`` (shape ``(..., 2)``), e.g. a trajectory's
    ``x_eval`` and ``s_eval``."""
    m, k, c, vb, N, mus, mu, kt, ct = system.parameter_vector(p)
    x = np.asarray(x, dtype=float)
    s = np.asarray(s)
    stick = -kt * x[..., 2] - ct * (x[..., 1] - vb)
    return np.where(s[..., 0] == _STICK_MODE, stick, s[..., 1] * mu * N)


# ---- the cycle without the integrator ---------------------------------------------------------

@dataclass(frozen=True)
class StickSlipCycle:
    """The one-stick, one-slip periodic motion of :func:`stick_slip_oscillator`.

    Attributes
    ----------
    x_stick : float
        Position where the block sticks (m); there ``v = v_b`` and ``d = −μ F_n/k_t``.
    x_breakaway, v_breakaway, d_breakaway : float
        State at breakaway (m, m/s, m).
    stick_time, slip_time, period : float
        Durations (s).
    multiplier : float
        Derivative of the return map from one sticking position to the next (its nontrivial
        Floquet multiplier), by central differences of the exact map (Richardson
        extrapolated; error about 1e-10).
    """

    x_stick: float
    x_breakaway: float
    v_breakaway: float
    d_breakaway: float
    stick_time: float
    slip_time: float
    period: float
    multiplier: float


def _affine_flow(A, b):
    """``t -> (Φ, ψ)`` with ``y(t) = Φ y0 + ψ`` for ``y' = A y + b``."""
    from scipy.linalg import expm

    n = A.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = A
    aug[:n, n] = b

    def flow(t):
        E = expm(aug * t)
        return E[:n, :n], E[:n, n]
    return flow


def _first_root(flow, y0, event, t_max, dt):
    """The first time in (0, t_max] where ``event(y(t))`` changes sign from its sign just
    after 0, for ``y(t) = Φ(t) y0 + ψ(t)``: stepped on a grid of ``dt`` with the exact one-step
    map, then refined by Brent's method on the exact flow from 0 (``None``: no change)."""
    from scipy.optimize import brentq

    Phi, psi = flow(dt)
    y = Phi @ y0 + psi
    first = np.sign(event(y))
    t = dt
    while t < t_max:
        y_next = Phi @ y + psi
        if np.sign(event(y_next)) != first:
            def fun(tau):
                P, q = flow(tau)
                return event(P @ y0 + q)
            return brentq(fun, t, t + dt, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        y, t = y_next, t + dt
    return None


def stick_slip_cycle(system: HybridSystem | None = None, x_guess: float | None = None, *,
                     t_max: float = 10.0, dt: float = 2e-4) -> StickSlipCycle:
    """The stick–slip cycle of the oscillator, from the exact piecewise-linear solution.

    Each phase is linear, ``y' = A y + b`` in ``y = (x, v, d)``, so its flow is a matrix
    exponential; the breakaway and sticking instants are the first sign changes of the event
    functions on a grid of step ``dt``, refined by Brent's method; the sticking position is the
    fixed point of the map from one sticking position to the next, found by Brent's method.
    No part of this uses walkerlab's integrator, so it is an independent answer for it.

    Parameters
    ----------
    system : HybridSystem, optional
        A :func:`stick_slip_oscillator` (default: the default one); its default parameters
        are used.
    x_guess : float, optional
        A sticking position within 20 % of the cycle's (default: search between the slip
        phase's equilibrium ``μ F_n/k`` and ``2 (μ_s − μ) F_n/k`` below it, which brackets the
        cycle's unless the slip phase is far from undamped).
    t_max, dt : float
        Longest phase (s) and the grid step of the root search (s): ``dt`` must be shorter
        than the contact's oscillation period ``2π√(m/k_t)``.

    Returns
    -------
    StickSlipCycle

    Raises
    ------
    ConvergenceError
        If a phase does not end within ``t_max``, the block breaks away against the belt
        (the cycle then has another shape), or no fixed point is bracketed.
    """
    from scipy.optimize import brentq

    system = stick_slip_oscillator() if system is None else system
    if system.name != "stick_slip_oscillator":
        raise ModelError(f"stick_slip_cycle needs a stick_slip_oscillator, got {system.name!r}")
    m, k, c, vb, N, mus, mu, kt, ct = system.default_parameters()
    stick_flow = _affine_flow(np.array([[0.0, 1.0, 0.0],
                                        [-k / m, -(c + ct) / m, -kt / m],
                                        [0.0, 1.0, 0.0]]), np.array([0.0, ct * vb / m, -vb]))
    slip_flow = _affine_flow(np.array([[0.0, 1.0, 0.0], [-k / m, -c / m, 0.0],
                                       [0.0, 0.0, 0.0]]), np.array([0.0, mu * N / m, 0.0]))

    def state(flow, y0, t):
        Phi, psi = flow(t)
        return Phi @ y0 + psi

    def phases(x0):
        y0 = np.array([x0, vb, -mu * N / kt])
        t1 = _first_root(stick_flow, y0,
                         lambda y: mus * N - abs(-kt * y[2] - ct * (y[1] - vb)), t_max, dt)
        if t1 is None:
            raise ConvergenceError(f"the block sticking at x = {x0:g} m does not break away "
                                   f"within {t_max} s")
        yb = state(stick_flow, y0, t1)
        if -kt * yb[2] - ct * (yb[1] - vb) < 0:
            raise ConvergenceError("the block breaks away ahead of the belt: not the "
                                   "one-stick, one-slip cycle this function computes")
        t2 = _first_root(slip_flow, yb, lambda y: y[1] - vb, t_max, dt)
        if t2 is None:
            raise ConvergenceError(f"the block does not stick again within {t_max} s of "
                                   "breaking away (the slip spirals into equilibrium)")
        return yb, t1, t2, state(slip_flow, yb, t2)[0]

    def excess(x0):
        return phases(x0)[3] - x0

    balance = mu * N / k                              # the slip phase's equilibrium
    if x_guess is None:
        a, b = balance - 2.0 * (mus - mu) * N / k, balance
    else:
        a, b = x_guess - 0.2 * abs(x_guess) - 1e-6, x_guess + 0.2 * abs(x_guess) + 1e-6
    if np.sign(excess(a)) == np.sign(excess(b)):
        raise ConvergenceError(f"no sticking position of a cycle between {a:g} and {b:g} m; "
                               "give x_guess")
    x_star = brentq(excess, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    yb, t1, t2, _ = phases(x_star)
    def central(step):
        return (phases(x_star + step)[3] - phases(x_star - step)[3]) / (2 * step)
    step = 1e-4 * max(abs(x_star), 1e-3)              # Richardson: error O(step⁴) ~ 1e-13
    slope = (4.0 * central(step / 2) - central(step)) / 3.0
    return StickSlipCycle(x_stick=float(x_star), x_breakaway=float(yb[0]),
                          v_breakaway=float(yb[1]), d_breakaway=float(yb[2]),
                          stick_time=float(t1), slip_time=float(t2), period=float(t1 + t2),
                          multiplier=float(slope))
