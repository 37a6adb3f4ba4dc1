"""The numba integrator of hybrid systems: adaptive Runge–Kutta, events, resets, saltation.

This module is the compiled engine behind :func:`walkerlab.integrate`; it is not meant to
be called directly. It is compiled once for every model (the model's kernels arrive as
first-class function values of fixed signature, see :mod:`walkerlab.hybrid.kernels`) and
cached on disk.

Algorithm
---------
* Steps: an explicit embedded RK pair (Dormand–Prince 5(4) or 8(5,3)) with the standard
  step-size controller; the error is controlled on the state only, not on the sensitivities.
* Sensitivities (optional): the augmented state ``[x, S]`` with ``S' = J S`` for the state
  columns and ``S' = J S + ∂f/∂p`` for the selected parameter columns; at every event
  ``S ← C S (+ c_p)`` with the saltation matrix
  ``C = g_x + (f⁺ − g_x f⁻) h_x / (h_x f⁻)`` and ``c_p = g_p + (f⁺ − g_x f⁻) h_p / (h_x f⁻)``.
* Events: on every accepted step each event function is sampled on the dense output at
  ``n_samples`` sub-intervals, together with its time derivative (central difference on the
  interpolant). A sign change in the event's direction, or an interior extremum that
  reaches zero (two roots inside one sub-interval: grazing-like contact), brackets a root,
  which is refined by the Illinois method to ``time_tol`` and reported on the post-event
  side. The earliest root wins; every event whose root lies within ``simul_tol`` of it is
  applied in the same instant, in ascending event index (each only if its guard still
  holds after the previous resets) — a deterministic order.
* Arming: an event fires only after its function has been on the side it crosses from by
  more than ``event_tol``. At the start, for the event a reset just applied, and for an
  event without a direction whose value a reset changed by more than ``event_tol``, the
  event is disarmed until then — so a guard that starts at zero right after its own reset
  does not re-trigger. An event with a direction that *another* event's reset made defined
  or moved by more than ``event_tol`` (a contact's liftoff guard at its touchdown) is
  *pending*: it arms as soon as it is on the side it crosses from by any amount, so that a
  contact shallower than ``event_tol`` still ends. Except at the reset that makes it
  pending: if it lies within ``event_tol`` of zero there and its guard moves deeper into
  that side (its rate from two event evaluations 1e-7 s ahead of and behind the state
  along the flow), it is *held*: it arms when the scan sees it on that side at the end of
  a sample sub-interval, or at a later event instant where it is deeper than
  ``event_tol`` or no longer moving deeper. A held event that ends a sub-interval past its
  guard is searched for its excursion's extremum (to ``event_tol`` deep), and the
  crossing is refined from there. Such a reset leaves the guard about one rounding error
  from zero, and a crossing refined from there can converge to a root of the rounding
  error beside the bracket's end (a liftoff 1e-14 s after its touchdown). A pending event
  keeps its flag while its function is undefined (NaN). Caveats: a held event whose
  search finds no point past zero (or with ``detect_extrema`` off, where no search is
  made) has its crossing refined from the sub-interval's start, as before; a guard at
  rest at its zero (rate below the rounding level of the 2e-7 s difference) is armed at
  any depth; a held event is not searched in a sub-interval that starts in its blanking.
* Continuing a run: the arming state can be passed in (``armed0``: 1 armed, 0 disarmed,
  2 pending, −1 by the rule above) and is returned, so that a run split into pieces
  detects exactly the events of the unsplit run. A pending event given on its
  pre-crossing side is armed at the start by the same rule, as it would be after a reset.
* Blanking: an event can be ignored until a given time (``blank_until``), e.g. a Poincaré
  section right after the start on it; after that it arms by the rule above.
* Zeno: ``zeno_count`` consecutive event instants, each less than ``zeno_dt`` after the
  previous one (events applied in the same instant count once), stop the run with a Zeno
  status (the caller raises a typed error); so does
  an event whose reset sent the motion back towards the side it crosses from (a bounce)
  but which crosses its guard again before it could arm (bounces below ``event_tol``).
"""

from __future__ import annotations

import numpy as np
import numba as nb
from numba import types as T

from ._nrt import borrowed, keep_alive
from .kernels import EVENT_GRAD_TYPE, JAC_TYPE, RESET_JAC_TYPE, RESET_TYPE, RHS_TYPE

# status codes returned by the integrator
STATUS_END = 0
STATUS_TERMINAL = 1
STATUS_MAX_STEPS = -1
STATUS_STEP_TOO_SMALL = -2
STATUS_ZENO = -3
STATUS_MAX_EVENTS = -4
STATUS_NONFINITE = -5

# arming states of an event (``armed0`` and the returned arming)
ARM_DISARMED = 0
ARM_ARMED = 1
ARM_PENDING = 2

# layout of the float options
F_RTOL, F_ATOL, F_H0, F_HMAX, F_EVENT_TOL, F_TIME_TOL, F_SIMUL_TOL, F_ZENO_DT, F_T0, F_TEND = range(10)
N_FOPTS = 10
# layout of the integer options
(I_MAX_STEPS, I_MAX_EVENTS, I_ZENO_COUNT, I_SAMPLES, I_KSTATE, I_SAVE_STEPS,
 I_EXTREMA) = range(7)
N_IOPTS = 7
# capabilities: which derivative kernels the model provides
C_JAC, C_RHS_P, C_EGRAD, C_EGRAD_P, C_RJAC, C_RJAC_P = range(6)
N_CAPS = 6
# counters returned in `info`
(N_STEPS, N_ACCEPTED, N_REJECTED, N_RHS, N_EVENTS, N_ERR_EVENT) = range(6)

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
FD_REL = 6.0554544523933395e-06  # cbrt(machine epsilon), = walkerlab.numerics.FD_REL


# ----------------------------------------------------------------------------------------
# finite-difference fallbacks
# ----------------------------------------------------------------------------------------

@nb.njit(cache=True)
def _fd_step(v):
    h = FD_REL * max(abs(v), 1.0)
    return (v + h) - v


@nb.njit(cache=True)
def _set(xw, pw, wrt_p, j, value):
    if wrt_p:
        pw[j] = value
    else:
        xw[j] = value


@nb.njit(cache=True)
def fd_rhs(rhs, x, s, p, wrt_p, cols, out, f1, f2, xw, pw):
    """Central differences of f with respect to x[cols] (or p[cols]) into out[:, c]."""
    xw[:] = x
    pw[:] = p
    for c in range(cols.size):
        j = cols[c]
        v = p[j] if wrt_p else x[j]
        h = _fd_step(v)
        _set(xw, pw, wrt_p, j, v + h)
        rhs(xw, s, pw, f1)
        _set(xw, pw, wrt_p, j, v - h)
        rhs(xw, s, pw, f2)
        _set(xw, pw, wrt_p, j, v)
        for r in range(out.shape[0]):
            out[r, c] = (f1[r] - f2[r]) / (2.0 * h)


@nb.njit(cache=True)
def fd_event(events, i, x, s, p, wrt_p, cols, out, h1, h2, xw, pw):
    """Central differences of h_i with respect to x[cols] (or p[cols]) into out[c]."""
    xw[:] = x
    pw[:] = p
    for c in range(cols.size):
        j = cols[c]
        v = p[j] if wrt_p else x[j]
        h = _fd_step(v)
        _set(xw, pw, wrt_p, j, v + h)
        events(xw, s, pw, h1)
        _set(xw, pw, wrt_p, j, v - h)
        events(xw, s, pw, h2)
        _set(xw, pw, wrt_p, j, v)
        out[c] = (h1[i] - h2[i]) / (2.0 * h)


@nb.njit(cache=True)
def fd_reset(reset, i, x, s, p, wrt_p, cols, out, x1, x2, xw, pw, sw):
    """Central differences of g_i (discrete state held) w.r.t. x[cols] (or p[cols])."""
    xw[:] = x
    pw[:] = p
    for c in range(cols.size):
        j = cols[c]
        v = p[j] if wrt_p else x[j]
        h = _fd_step(v)
        _set(xw, pw, wrt_p, j, v + h)
        reset(i, xw, s, pw, x1, sw)
        _set(xw, pw, wrt_p, j, v - h)
        reset(i, xw, s, pw, x2, sw)
        _set(xw, pw, wrt_p, j, v)
        for r in range(out.shape[0]):
            out[r, c] = (x1[r] - x2[r]) / (2.0 * h)


# ----------------------------------------------------------------------------------------
# the augmented vector field and the RK step
# ----------------------------------------------------------------------------------------

@nb.njit(cache=True)
def _stage(rhs, Y, s, p, n, K, row, xb, fb):
    """K[row, :n] = f(Y[:n]) (through copies: views would cost reference counting)."""
    for c in range(n):
        xb[c] = Y[c]
    rhs(xb, s, p, fb)
    for c in range(n):
        K[row, c] = fb[c]


@nb.njit(cache=True)
def _sens_rhs(rhs, jac, rhs_p, caps, Y, s, p, n, kt, nsp, sp_idx, K, row, xb, J, Jp_full,
              Jp_fd, w1, w2, wx, wp):
    """K[row, n:] = J S + [0 | f_p] for Y = [x, S] (S is n × kt, row-major); xb holds x."""
    if caps[C_JAC]:
        jac(xb, s, p, J)
    else:
        fd_rhs(rhs, xb, s, p, False, np.arange(n), J, w1, w2, wx, wp)
    for i in range(n):
        for c in range(kt):
            acc = 0.0
            for l in range(n):
                acc += J[i, l] * Y[n + l * kt + c]
            K[row, n + i * kt + c] = acc
    if nsp > 0:
        if caps[C_RHS_P]:
            rhs_p(xb, s, p, Jp_full)
            for i in range(n):
                for c in range(nsp):
                    K[row, n + i * kt + (kt - nsp) + c] += Jp_full[i, sp_idx[c]]
        else:
            fd_rhs(rhs, xb, s, p, True, sp_idx, Jp_fd, w1, w2, wx, wp)
            for i in range(n):
                for c in range(nsp):
                    K[row, n + i * kt + (kt - nsp) + c] += Jp_fd[i, c]


@nb.njit(cache=True, inline='always')
def _dense_coefficients(kind, tab_dense, K, n_stages, Y0, Y1, h, N, Dc):
    """Dense-output coefficients of the step from Y0 to Y1 into Dc."""
    if kind == 0:
        # Q = h * K^T P   (P: (n_stages+1) x 4)
        for j in range(4):
            for c in range(N):
                acc = 0.0
                for r in range(n_stages + 1):
                    acc += K[r, c] * tab_dense[r, j]
                Dc[j, c] = h * acc
    else:
        for c in range(N):
            dy = Y1[c] - Y0[c]
            Dc[0, c] = dy
            Dc[1, c] = h * K[0, c] - dy
            Dc[2, c] = 2.0 * dy - h * (K[n_stages, c] + K[0, c])
        for j in range(tab_dense.shape[0]):
            for c in range(N):
                acc = 0.0
                for r in range(tab_dense.shape[1]):
                    acc += tab_dense[j, r] * K[r, c]
                Dc[3 + j, c] = h * acc


@nb.njit(cache=True, inline='always')
def _dense_eval(kind, Dc, Y0, theta, ncomp, out):
    """State at fraction ``theta`` of the step, first ``ncomp`` components, into out."""
    if kind == 0:
        for c in range(ncomp):
            acc = 0.0
            pw = theta
            for j in range(4):
                acc += Dc[j, c] * pw
                pw *= theta
            out[c] = Y0[c] + acc
    else:
        nF = Dc.shape[0]
        for c in range(ncomp):
            y = 0.0
            for i in range(nF):
                y += Dc[nF - 1 - i, c]
                if i % 2 == 0:
                    y *= theta
                else:
                    y *= 1.0 - theta
            out[c] = Y0[c] + y


@nb.njit(cache=True, inline='always')
def _err_norm(kind, E, E3, K, n_stages, h, Y0, Y1, n, rtol, atol):
    if kind == 0:
        acc = 0.0
        for c in range(n):
            e = 0.0
            for r in range(n_stages + 1):
                e += K[r, c] * E[r]
            sc = atol + max(abs(Y0[c]), abs(Y1[c])) * rtol
            acc += (h * e / sc) ** 2
        return np.sqrt(acc / n)
    e5 = 0.0
    e3 = 0.0
    for c in range(n):
        a5 = 0.0
        a3 = 0.0
        for r in range(n_stages + 1):
            a5 += K[r, c] * E[r]
            a3 += K[r, c] * E3[r]
        sc = atol + max(abs(Y0[c]), abs(Y1[c])) * rtol
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * n)


# ----------------------------------------------------------------------------------------
# buffers
# ----------------------------------------------------------------------------------------

@nb.njit(cache=True)
def _grow(a, need):
    """``a`` with room for ``need`` rows (doubling), contents kept."""
    if need <= a.shape[0]:
        return a
    b = np.empty((max(need, 2 * a.shape[0]),) + a.shape[1:], dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


@nb.njit(cache=True)
def _save_step(st_t, st_x, st_s, nst, t, Y, s, n):
    """Append the point (t, x, s) to the step record; returns the (possibly grown) arrays."""
    nst += 1
    st_t = _grow(st_t, nst)
    st_x = _grow(st_x, nst)
    st_s = _grow(st_s, nst)
    st_t[nst - 1] = t
    st_x[nst - 1] = Y[:n]
    st_s[nst - 1] = s
    return st_t, st_x, st_s, nst


# ----------------------------------------------------------------------------------------
# events on the dense output
# ----------------------------------------------------------------------------------------

@nb.njit(cache=True)
def _guard_motion(events, x, f, s, p, n, xs, h_ahead, h_behind):
    """The event functions 1e-7 s ahead of and behind ``x`` along the vector field ``f``
    (into ``h_ahead``, ``h_behind``): the sign of ``h_ahead - h_behind`` is the way each guard
    is moving at ``x``."""
    dtv = 1e-7
    for c in range(n):
        xs[c] = x[c] + dtv * f[c]
    events(xs, s, p, h_ahead)
    for c in range(n):
        xs[c] = x[c] - dtv * f[c]
    events(xs, s, p, h_behind)


@nb.njit(cache=True)
def _pending_arms(d, v, motion, etol):
    """Whether a pending event of direction ``d`` whose guard is ``v`` and moves by
    ``motion`` (any positive multiple of its rate) arms now: on its pre-crossing side by any
    amount, except within ``etol`` of zero while moving deeper into that side. There it may
    lie at the rounding level (a contact reset onto its guard), and a crossing refined from
    there can converge to a rounding-level root next to the bracket's end; the scan arms it
    once it is seen on that side at the end of a sub-interval or at its excursion's
    extremum."""
    if not d * v < 0.0:
        return False
    return d * v < -etol or d * motion >= 0.0


@nb.njit(cache=True)
def _event_at(events, kind, Dc, Y0, theta, n, s, p, xw, hw, i):
    _dense_eval(kind, Dc, Y0, theta, n, xw)
    events(xw, s, p, hw)
    return hw[i]


@nb.njit(cache=True)
def _refine_root(events, kind, Dc, Y0, n, s, p, xw, hw, i, d, ta, ha, tb, hb, tol):
    """Illinois iteration on θ in [ta, tb] with d*ha < 0 <= d*hb; returns the post-side θ."""
    side = 0
    for _ in range(200):
        if tb - ta <= tol:
            break
        tm = (ta * hb - tb * ha) / (hb - ha)
        if not (tm > ta and tm < tb):
            tm = 0.5 * (ta + tb)
        hm = _event_at(events, kind, Dc, Y0, tm, n, s, p, xw, hw, i)
        if d * hm >= 0.0 if d != 0 else hm * ha <= 0.0:
            tb = tm
            hb = hm
            if side == -1:
                ha *= 0.5
            side = -1
        else:
            ta = tm
            ha = hm
            if side == 1:
                hb *= 0.5
            side = 1
    return tb


@nb.njit(cache=True)
def _extremum(events, kind, Dc, Y0, n, s, p, xw, hw, i, sgn, ta, tb, tol, target):
    """Golden-section search for the extremum of sgn*h_i on [ta, tb] (sgn=+1: maximum).

    Returns (θ, h) at the best point; stops early once sgn*h >= target (for a crossing
    search target = 0, for an arming search the next float above ``event_tol``, so that
    the early stop means sgn*h > event_tol and a crossing refined from there starts well
    away from zero).
    """
    gr = 0.6180339887498949
    a = ta
    b = tb
    c = b - gr * (b - a)
    e = a + gr * (b - a)
    hc = _event_at(events, kind, Dc, Y0, c, n, s, p, xw, hw, i)
    he = _event_at(events, kind, Dc, Y0, e, n, s, p, xw, hw, i)
    for _ in range(100):
        if sgn * hc >= target:
            return c, hc
        if sgn * he >= target:
            return e, he
        if b - a <= tol:
            break
        if sgn * hc > sgn * he:
            b = e
            e = c
            he = hc
            c = b - gr * (b - a)
            hc = _event_at(events, kind, Dc, Y0, c, n, s, p, xw, hw, i)
        else:
            a = c
            c = e
            hc = he
            e = a + gr * (b - a)
            he = _event_at(events, kind, Dc, Y0, e, n, s, p, xw, hw, i)
    if sgn * hc > sgn * he:
        return c, hc
    return e, he


@nb.njit(cache=True)
def _hp(events, egrad_p, caps, i, x, s, p, sp_idx, hp, hw1, hw2, wp):
    """∂h_i/∂p for the selected parameters, from the kernel or by central differences."""
    if caps[C_EGRAD_P]:
        full = np.empty(p.size)
        egrad_p(i, x, s, p, full)
        for c in range(sp_idx.size):
            hp[c] = full[sp_idx[c]]
    else:
        fd_event(events, i, x, s, p, True, sp_idx, hp, hw1, hw2, np.empty(x.size), wp)


@nb.njit(cache=True)
def _gp(reset, rjac_p, caps, i, x, s, p, sp_idx, Gp, w1, w2, wp, sw):
    """∂g_i/∂p for the selected parameters, from the kernel or by central differences."""
    if caps[C_RJAC_P]:
        full = np.empty((x.size, p.size))
        rjac_p(i, x, s, p, full)
        for r in range(x.size):
            for c in range(sp_idx.size):
                Gp[r, c] = full[r, sp_idx[c]]
    else:
        fd_reset(reset, i, x, s, p, True, sp_idx, Gp, w1, w2, np.empty(x.size), wp, sw)


@nb.njit(cache=True)
def _apply_event(rhs, events, egrad, egrad_p, reset, rjac, rjac_p, caps,
                 i, Y, s, p, n, m, kt, nsp, sp_idx, sens):
    """Apply reset ``i`` to ``Y = [x, S]`` and ``s`` in place, with the saltation on ``S``.

    Returns the normalised transversality ``h_x·f⁻ / (|h_x| |f⁻|)`` of the crossing.
    """
    x = Y[:n].copy()
    xplus = np.empty(n)
    fm = np.empty(n)
    fpl = np.empty(n)
    hx = np.empty(n)
    w1 = np.empty(n)
    w2 = np.empty(n)
    wx = np.empty(n)
    hw1 = np.empty(m)
    hw2 = np.empty(m)
    wp = np.empty(p.size)
    splus = np.empty(s.size, dtype=np.int64)
    sw = np.empty(s.size, dtype=np.int64)
    rhs(x, s, p, fm)
    reset(i, x, s, p, xplus, splus)
    rhs(xplus, splus, p, fpl)
    if caps[C_EGRAD]:
        egrad(i, x, s, p, hx)
    else:
        fd_event(events, i, x, s, p, False, np.arange(n), hx, hw1, hw2, wx, wp)
    denom = 0.0
    nh = 0.0
    nf = 0.0
    for j in range(n):
        denom += hx[j] * fm[j]
        nh += hx[j] * hx[j]
        nf += fm[j] * fm[j]
    trans = denom / np.sqrt(nh * nf) if nh > 0.0 and nf > 0.0 else 0.0
    if sens:
        G = np.empty((n, n))
        if caps[C_RJAC]:
            rjac(i, x, s, p, G)
        else:
            fd_reset(reset, i, x, s, p, False, np.arange(n), G, w1, w2, wx, wp, sw)
        v = fpl - G @ fm                            # f+ - g_x f-
        Cm = G + np.outer(v, hx) / denom            # saltation matrix
        S = Y[n:].reshape((n, kt))
        S[:, :] = Cm @ S
        if nsp > 0:                                 # parameter columns += g_p + v h_p / denom
            hp = np.empty(nsp)
            _hp(events, egrad_p, caps, i, x, s, p, sp_idx, hp, hw1, hw2, wp)
            Gp = np.empty((n, nsp))
            _gp(reset, rjac_p, caps, i, x, s, p, sp_idx, Gp, w1, w2, wp, sw)
            S[:, kt - nsp:] += Gp + np.outer(v, hp) / denom
    Y[:n] = xplus
    s[:] = splus
    return trans


# ----------------------------------------------------------------------------------------
# the integrator
# ----------------------------------------------------------------------------------------

_F1 = T.float64[::1]
_I1 = T.int64[::1]
_F2 = T.float64[:, ::1]


@nb.njit((RHS_TYPE, JAC_TYPE, JAC_TYPE, RHS_TYPE, EVENT_GRAD_TYPE, EVENT_GRAD_TYPE, RESET_TYPE,
          RESET_JAC_TYPE, RESET_JAC_TYPE, _I1,
          _F2, _F1, _F1, _F1, _F1, _F2, _I1,
          _F1, _I1, _F1, _F2, _F1, _I1, _I1, _I1, _I1, _F1, _F1, _I1), cache=True)
def integrate_core(rhs, jac, rhs_p, events, egrad, egrad_p, reset, rjac, rjac_p, caps,
                   tabA, tabB, tabC, tabE, tabE3, tabD, tabI,
                   x0, s0, p, S0, fopts, iopts, directions, terminal, sp_idx, t_eval,
                   blank_until, armed0):
    """Integrate a hybrid system from (x0, s0) over [t0, t_end] (see the module docstring).

    Returns a tuple (status, info, t, Y, s, S, S_pre, occurrences, event log..., steps...,
    t_eval states, clearances, arming codes); :func:`walkerlab.hybrid.integrate.integrate`
    unpacks it.
    """
    n = x0.size
    m = directions.size
    nsd = s0.size
    kt = S0.shape[1]
    nsp = sp_idx.size
    sens = kt > 0
    N = n + n * kt
    n_stages = tabI[0]
    n_extra = tabI[1]
    kind = tabI[2]
    err_exp = -1.0 / (tabI[3] + 1.0)
    ntot = n_stages + 1 + n_extra
    rtol = fopts[F_RTOL]
    atol = fopts[F_ATOL]
    hmax = fopts[F_HMAX]
    etol = fopts[F_EVENT_TOL]
    ttol = fopts[F_TIME_TOL]
    simul = fopts[F_SIMUL_TOL]
    zeno_dt = fopts[F_ZENO_DT]
    t0 = fopts[F_T0]
    t_end = fopts[F_TEND]
    max_steps = iopts[I_MAX_STEPS]
    max_events = iopts[I_MAX_EVENTS]
    zeno_count = iopts[I_ZENO_COUNT]
    ns = iopts[I_SAMPLES]
    save_steps = iopts[I_SAVE_STEPS] != 0
    extrema = iopts[I_EXTREMA] != 0

    # state and work arrays
    Y_mem = np.empty(N)
    Y = borrowed(Y_mem)
    Y[:n] = x0
    if sens:
        Y[n:] = S0.ravel()
    s_mem = s0.copy()
    s = borrowed(s_mem)
    p = borrowed(p)
    tabA = borrowed(tabA)
    tabB = borrowed(tabB)
    tabE = borrowed(tabE)
    tabE3 = borrowed(tabE3)
    tabD = borrowed(tabD)
    directions = borrowed(directions)
    K_mem = np.zeros((ntot, N))
    K = borrowed(K_mem)
    Ynew_mem = np.empty(N)
    Ynew = borrowed(Ynew_mem)
    Ytmp_mem = np.empty(N)
    Ytmp = borrowed(Ytmp_mem)
    ncoef = 4 if kind == 0 else 3 + tabD.shape[0]
    Dc_mem = np.zeros((ncoef, N))
    Dc = borrowed(Dc_mem)
    J = np.empty((n, n))
    Jp_full = np.empty((n, p.size))
    Jp_fd = np.empty((n, nsp))
    w1 = np.empty(n)
    w2 = np.empty(n)
    wx = np.empty(n)
    wp = np.empty(p.size)
    xs_mem = np.empty(n)
    xs = borrowed(xs_mem)
    xb_mem = np.empty(n)
    xb = borrowed(xb_mem)
    fb_mem = np.empty(n)
    fb = borrowed(fb_mem)
    hw_mem = np.empty(m)
    hw = borrowed(hw_mem)
    hs_mem = np.empty((ns + 1, m))
    hs = borrowed(hs_mem)
    hd_mem = np.zeros((ns + 1, m))
    hd = borrowed(hd_mem)
    hcur_mem = np.empty(m)
    hcur = borrowed(hcur_mem)
    hbefore = np.empty(m)
    h_ahead_mem = np.empty(m)
    h_ahead = borrowed(h_ahead_mem)
    h_behind_mem = np.empty(m)
    h_behind = borrowed(h_behind_mem)
    armed_mem = np.zeros(m, dtype=np.bool_)
    armed = borrowed(armed_mem)
    armed_scan_mem = np.zeros(m, dtype=np.bool_)
    armed_scan = borrowed(armed_scan_mem)
    pending_mem = np.zeros(m, dtype=np.bool_)      # arms on its pre-crossing side by any amount
    pending = borrowed(pending_mem)
    held_mem = np.zeros(m, dtype=np.bool_)         # pending, held near zero (_pending_arms)
    held = borrowed(held_mem)
    cand_theta_mem = np.empty(m)
    cand_theta = borrowed(cand_theta_mem)
    cand_flag_mem = np.zeros(m, dtype=np.bool_)
    cand_flag = borrowed(cand_flag_mem)
    applied = np.zeros(m, dtype=np.bool_)
    leaving = np.zeros(m, dtype=np.bool_)
    zeno_event = -1
    occ = np.zeros(m, dtype=np.int64)
    S_pre = np.zeros((n, kt))
    clear_v = np.full(m, np.inf)
    clear_t = np.full(m, np.nan)
    clear_x = np.full((m, n), np.nan)
    info = np.zeros(6, dtype=np.int64)
    info[N_ERR_EVENT] = -1

    # logs
    cap_e = 16
    ev_t = np.empty(cap_e)
    ev_i = np.empty(cap_e, dtype=np.int64)
    ev_xb = np.empty((cap_e, n))
    ev_xa = np.empty((cap_e, n))
    ev_sb = np.empty((cap_e, nsd), dtype=np.int64)
    ev_sa = np.empty((cap_e, nsd), dtype=np.int64)
    ev_tr = np.empty(cap_e)
    ne = 0
    cap_s = 64 if save_steps else 1
    st_t = np.empty(cap_s)
    st_x = np.empty((cap_s, n))
    st_s = np.empty((cap_s, nsd), dtype=np.int64)
    nst = 0
    n_eval = t_eval.size
    out_x = np.full((n_eval, n), np.nan)
    out_s = np.zeros((n_eval, nsd), dtype=np.int64)
    k_eval = 0
    while k_eval < n_eval and t_eval[k_eval] < t0:
        k_eval += 1

    t = t0
    if save_steps:
        st_t[0] = t
        st_x[0] = Y[:n]
        st_s[0] = s
        nst = 1
    _stage(rhs, Y, s, p, n, K, 0, xb, fb)
    if kt > 0:
        _sens_rhs(rhs, jac, rhs_p, caps, Y, s, p, n, kt, nsp, sp_idx, K, 0, xb, J,
                  Jp_full, Jp_fd, w1, w2, wx, wp)
    info[N_RHS] += 1
    if m > 0:
        events(Y[:n], s, p, hcur)
        _guard_motion(events, Y[:n], K[0, :n], s, p, n, xs, h_ahead, h_behind)
        for i in range(m):
            v = hcur[i]
            if armed0[i] >= 0:
                armed[i] = armed0[i] == ARM_ARMED and not np.isnan(v)
                pending[i] = armed0[i] == ARM_PENDING and directions[i] != 0
                if pending[i] and _pending_arms(directions[i], v, h_ahead[i] - h_behind[i],
                                                etol):
                    armed[i] = True             # on its pre-crossing side: armed, as after
                    pending[i] = False          # a reset
                held[i] = pending[i] and directions[i] * v < 0.0
            elif directions[i] == 0:
                armed[i] = abs(v) > etol
            else:
                armed[i] = directions[i] * v < -etol

    # initial step (Hairer, Norsett & Wanner II.4), on the state components
    h = fopts[F_H0]
    if not h > 0.0:
        d0 = 0.0
        d1 = 0.0
        for c in range(n):
            sc = atol + abs(Y[c]) * rtol
            d0 += (Y[c] / sc) ** 2
            d1 += (K[0, c] / sc) ** 2
        d0 = np.sqrt(d0 / n)
        d1 = np.sqrt(d1 / n)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, t_end - t0)
        for c in range(N):
            Ytmp[c] = Y[c] + h0 * K[0, c]
        _stage(rhs, Ytmp, s, p, n, K, 1, xb, fb)
        if kt > 0:
            _sens_rhs(rhs, jac, rhs_p, caps, Ytmp, s, p, n, kt, nsp, sp_idx, K, 1, xb, J,
                      Jp_full, Jp_fd, w1, w2, wx, wp)
        info[N_RHS] += 1
        d2 = 0.0
        for c in range(n):
            sc = atol + abs(Y[c]) * rtol
            d2 += ((K[1, c] - K[0, c]) / sc) ** 2
        d2 = np.sqrt(d2 / n) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / (tabI[3] + 1.0))
        h = min(100.0 * h0, h1)
    h = min(h, hmax)

    status = STATUS_END
    need_f0 = False
    last_event_t = -np.inf
    consec = 0
    while True:
        if t >= t_end:
            status = STATUS_END
            break
        if info[N_STEPS] >= max_steps:
            status = STATUS_MAX_STEPS
            break
        hmin = 10.0 * (np.nextafter(t, np.inf) - t)
        if t_end - t <= hmin:
            t = t_end
            status = STATUS_END
            break
        h = min(h, hmax)
        reaches_end = False
        rejected = False
        # ---- one accepted step ------------------------------------------------------
        while True:
            if h < hmin:
                status = STATUS_STEP_TOO_SMALL
                break
            if t + h >= t_end:
                h = t_end - t
                reaches_end = True
            else:
                reaches_end = False
            # all stages, including the first-same-as-last one (whose input is y_new: row
            # n_stages of A holds B) and DOP853's dense-output stages; one code site keeps the
            # kernel call free of helper-call overhead
            j0 = 0 if need_f0 else 1
            for j in range(j0, ntot):
                for c in range(N):
                    acc = 0.0
                    for r in range(j):
                        acc += tabA[j, r] * K[r, c]
                    Ytmp[c] = Y[c] + h * acc
                rhs(Ytmp[:n], s, p, K[j][:n])        # views of borrowed arrays: no refcounts
                if kt > 0:
                    _sens_rhs(rhs, jac, rhs_p, caps, Ytmp, s, p, n, kt, nsp, sp_idx, K, j,
                              Ytmp[:n], J, Jp_full, Jp_fd, w1, w2, wx, wp)
                if j == n_stages:
                    for c in range(N):
                        Ynew[c] = Ytmp[c]
            info[N_RHS] += ntot - j0
            need_f0 = False
            info[N_STEPS] += 1
            err = _err_norm(kind, tabE, tabE3, K, n_stages, h, Y, Ynew, n, rtol, atol)
            if err < 1.0:
                if err == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * err ** err_exp)
                if rejected:
                    factor = min(1.0, factor)
                h_next = h * factor
                break
            if not np.isfinite(err):
                h *= MIN_FACTOR
            else:
                h *= max(MIN_FACTOR, SAFETY * err ** err_exp)
            rejected = True
            info[N_REJECTED] += 1
        if status == STATUS_STEP_TOO_SMALL:
            break
        finite = True
        for c in range(N):
            if not np.isfinite(Ynew[c]):
                finite = False
        if not finite:
            status = STATUS_NONFINITE
            break
        info[N_ACCEPTED] += 1
        _dense_coefficients(kind, tabD, K, n_stages, Y, Ynew, h, N, Dc)

        # ---- events in this step --------------------------------------------------------
        found = False
        theta_g = 1.0
        if m > 0:
            for i in range(m):
                hs[0, i] = hcur[i]
                armed_scan[i] = armed[i]
                cand_flag[i] = False
            for j in range(1, ns + 1):
                _dense_eval(kind, Dc, Y, j / ns, n, xs)
                events(xs, s, p, hs[j])
            # time derivatives of the event functions at the samples reveal interior extrema
            # (two roots inside a sub-interval, grazing); they are needed only for an event
            # that comes near zero compared with how much it varies over the step
            need_hd = False
            if extrema:
                for i in range(m):
                    lo = np.inf
                    var = 0.0
                    for j in range(ns + 1):
                        v = hs[j, i]
                        if np.isnan(v):
                            lo = 0.0
                            break
                        lo = min(lo, abs(v))
                        if j > 0:
                            var = max(var, abs(v - hs[j - 1, i]))
                        if j > 1:
                            var = max(var, abs(v - 2.0 * hs[j - 1, i] + hs[j - 2, i]))
                    if lo <= 4.0 * var + etol or not armed[i]:
                        need_hd = True
                        break
            if not need_hd:
                for j in range(ns + 1):
                    for i in range(m):
                        hd[j, i] = 0.0
            else:
                dth = 1e-5
                for j in range(ns + 1):
                    th = j / ns
                    _dense_eval(kind, Dc, Y, th + dth, n, xs)
                    events(xs, s, p, hw)
                    for i in range(m):
                        hd[j, i] = hw[i]
                    _dense_eval(kind, Dc, Y, th - dth, n, xs)
                    events(xs, s, p, hw)
                    for i in range(m):
                        hd[j, i] = (hd[j, i] - hw[i]) / (2.0 * dth)
            tol_theta = ttol / h
            # an armed event already on its post-crossing side at the start of the step (a run
            # resumed exactly at a root) fires at the start
            for i in range(m):
                d = directions[i]
                a = hs[0, i]
                if armed_scan[i] and not np.isnan(a) and (d * a >= 0.0 if d != 0 else a == 0.0):
                    cand_theta[i] = 0.0
                    cand_flag[i] = True
                    found = True
            for j in range(ns):
                if found:
                    break
                ta = j / ns
                tb = (j + 1) / ns
                for i in range(m):
                    a = hs[j, i]
                    b = hs[j + 1, i]
                    d = directions[i]
                    if (need_hd and d != 0 and d * a > 0.0 and d * b > 0.0
                            and d * hd[j, i] > 0.0 and d * hd[j + 1, i] < 0.0):
                        # an extremum on the far side of the guard (a monitored event whose
                        # reset leaves the motion unchanged): its depth is a negative clearance,
                        # so that the clearance passes through zero at grazing
                        tm, hm = _extremum(events, kind, Dc, Y, n, s, p, xs, hw, i, d, ta, tb,
                                           tol_theta, np.inf)
                        if -d * hm < clear_v[i]:
                            clear_v[i] = -d * hm
                            clear_t[i] = t + tm * h
                            _dense_eval(kind, Dc, Y, tm, n, xs)
                            clear_x[i] = xs
                    if np.isnan(a) or np.isnan(b) or t + tb * h <= blank_until[i]:
                        if np.isnan(b) or t + tb * h <= blank_until[i]:
                            armed_scan[i] = False
                        elif pending[i] and d * b < 0.0:
                            armed_scan[i] = True    # defined again on its pre-crossing side
                        continue
                    if not armed_scan[i]:
                        # a disarmed event (e.g. just reset onto its guard) may leave to the
                        # side it crosses from and come back within this sub-interval: look
                        # for that excursion's extremum; beyond event_tol (a pending event:
                        # beyond zero) it arms the event
                        arm_tol = 0.0 if pending[i] else etol
                        # a pending event held near zero (see _pending_arms) that ends this
                        # sub-interval past its guard has had an excursion to the side it
                        # crosses from, whether or not the sampled rates show it
                        held_across = (held[i] and d * a < 0.0 and d * b >= 0.0
                                       and t + ta * h >= blank_until[i])
                        if extrema:
                            for sgn in (1, -1):
                                if d != 0 and sgn != -d:
                                    continue
                                if not (held_across or (sgn * hd[j, i] > 0.0
                                                        and sgn * hd[j + 1, i] < 0.0)):
                                    continue
                                # the search may stop once sgn*h exceeds event_tol (strictly):
                                # a crossing is refined from there or from the extremum,
                                # away from a rounding-level start
                                tm, hm = _extremum(events, kind, Dc, Y, n, s, p, xs, hw, i, sgn,
                                                   ta, tb, tol_theta,
                                                   np.nextafter(etol, np.inf))
                                if sgn * hm > arm_tol:
                                    armed_scan[i] = True
                                    if -sgn * b >= 0.0:
                                        cand_theta[i] = _refine_root(events, kind, Dc, Y, n, s,
                                                                     p, xs, hw, i, -sgn, tm, hm,
                                                                     tb, b, tol_theta)
                                        cand_flag[i] = True
                                    break
                            if cand_flag[i] or armed_scan[i]:
                                continue
                        if held_across:
                            # no excursion found (extrema off, or one at the rounding level):
                            # the crossing, refined from the sub-interval's start
                            armed_scan[i] = True
                            cand_theta[i] = _refine_root(events, kind, Dc, Y, n, s, p, xs, hw, i,
                                                         d, ta, a, tb, b, tol_theta)
                            cand_flag[i] = True
                            continue
                        if leaving[i] and d * b > etol:
                            zeno_event = i          # came back through the guard unarmed
                        if d == 0:
                            armed_scan[i] = abs(b) > etol
                        else:
                            armed_scan[i] = d * b < -arm_tol
                        continue
                    if d > 0:
                        cross = a < 0.0 and b >= 0.0
                    elif d < 0:
                        cross = a > 0.0 and b <= 0.0
                    else:
                        cross = a != 0.0 and a * b <= 0.0
                    if cross:
                        cand_theta[i] = _refine_root(events, kind, Dc, Y, n, s, p, xs, hw, i, d,
                                                     ta, a, tb, b, tol_theta)
                        cand_flag[i] = True
                        continue
                    if not extrema:
                        continue
                    # interior extremum on the pre-crossing side: a maximum (sgn=+1) when the
                    # event crosses upwards, a minimum (sgn=-1) when it crosses downwards
                    for sgn in (1, -1):
                        if (d != 0 and sgn != d) or not (sgn * a < 0.0 and sgn * b < 0.0):
                            continue
                        if not (sgn * hd[j, i] > 0.0 and sgn * hd[j + 1, i] < 0.0):
                            continue
                        tm, hm = _extremum(events, kind, Dc, Y, n, s, p, xs, hw, i, sgn, ta, tb,
                                           tol_theta, 0.0)
                        clearance = -sgn * hm
                        if clearance < clear_v[i]:
                            clear_v[i] = clearance
                            clear_t[i] = t + tm * h
                            _dense_eval(kind, Dc, Y, tm, n, xs)
                            clear_x[i] = xs
                        if sgn * hm >= 0.0:
                            cand_theta[i] = _refine_root(events, kind, Dc, Y, n, s, p, xs, hw,
                                                         i, sgn, ta, a, tm, hm, tol_theta)
                            cand_flag[i] = True
                for i in range(m):
                    if cand_flag[i]:
                        found = True
                if found:
                    break
            if found:
                th_min = 2.0
                for i in range(m):
                    if cand_flag[i] and cand_theta[i] < th_min:
                        th_min = cand_theta[i]
                theta_g = th_min
                for i in range(m):
                    if cand_flag[i]:
                        if cand_theta[i] <= th_min + simul / h:
                            if cand_theta[i] > theta_g:
                                theta_g = cand_theta[i]
                        else:
                            cand_flag[i] = False
        if zeno_event >= 0:
            status = STATUS_ZENO
            info[N_ERR_EVENT] = zeno_event
            break
        if found:
            t_stop = t + theta_g * h
        elif reaches_end:
            t_stop = t_end
        else:
            t_stop = t + h
        # ---- dense outputs up to t_stop -----------------------------------------------
        while k_eval < n_eval and t_eval[k_eval] <= t_stop:
            th = (t_eval[k_eval] - t) / h
            _dense_eval(kind, Dc, Y, th, n, xs)
            out_x[k_eval] = xs
            out_s[k_eval] = s
            k_eval += 1
        if not found:
            for c in range(N):
                Y[c] = Ynew[c]
            t = t_stop
            for c in range(N):
                K[0, c] = K[n_stages, c]
            for i in range(m):
                hcur[i] = hs[ns, i]
                armed[i] = armed_scan[i]
                held[i] = False
                if armed[i]:
                    leaving[i] = False
                    pending[i] = False
            if save_steps:
                st_t, st_x, st_s, nst = _save_step(st_t, st_x, st_s, nst, t, Y, s, n)
            h = h_next
            continue

        # ---- apply the events of this instant ------------------------------------------
        _dense_eval(kind, Dc, Y, theta_g, N, Ytmp)
        for c in range(N):
            Y[c] = Ytmp[c]
        t = t + theta_g * h
        events(Y[:n], s, p, hbefore)
        if save_steps:
            st_t, st_x, st_s, nst = _save_step(st_t, st_x, st_s, nst, t, Y, s, n)
        stop = False
        for i in range(m):
            applied[i] = False
        for i in range(m):
            if not cand_flag[i]:
                continue
            events(Y[:n], s, p, hw)
            d = directions[i]
            if d != 0 and d * hw[i] < -etol:
                continue              # an earlier reset of this instant undid the crossing
            ne += 1
            ev_t = _grow(ev_t, ne)
            ev_i = _grow(ev_i, ne)
            ev_xb = _grow(ev_xb, ne)
            ev_xa = _grow(ev_xa, ne)
            ev_sb = _grow(ev_sb, ne)
            ev_sa = _grow(ev_sa, ne)
            ev_tr = _grow(ev_tr, ne)
            ev_t[ne - 1] = t
            ev_i[ne - 1] = i
            ev_xb[ne - 1] = Y[:n]
            ev_sb[ne - 1] = s
            if sens:
                S_pre[:, :] = Y[n:].reshape((n, kt))
            ev_tr[ne - 1] = _apply_event(rhs, events, egrad, egrad_p, reset, rjac, rjac_p, caps,
                                         i, Y, s, p, n, m, kt, nsp, sp_idx, sens)
            ev_xa[ne - 1] = Y[:n]
            ev_sa[ne - 1] = s
            applied[i] = True
            if clear_v[i] > 0.0:              # it crossed: the clearance is not positive
                clear_v[i] = -1e-300
                clear_t[i] = t
                clear_x[i] = ev_xb[ne - 1]
            occ[i] += 1
            if terminal[i] > 0 and occ[i] >= terminal[i]:
                stop = True
        info[N_EVENTS] = ne
        events(Y[:n], s, p, hcur)
        for c in range(n):
            xb[c] = Y[c]
        rhs(xb, s, p, fb)
        _guard_motion(events, xb, fb, s, p, n, xs, h_ahead, h_behind)
        for i in range(m):
            v = hcur[i]
            d = directions[i]
            if np.isnan(v):
                armed[i] = False                # undefined: keeps its pending flag, as in
                if applied[i]:                  # the scan, unless it has just fired
                    pending[i] = False
            elif applied[i] or d == 0:
                if applied[i] or np.isnan(hbefore[i]) or abs(v - hbefore[i]) > etol:
                    armed[i] = abs(v) > etol if d == 0 else d * v < -etol
                    pending[i] = False
                else:
                    armed[i] = armed[i] or abs(v) > etol
            else:
                # another event's reset made it defined or moved it: pending (held near
                # zero while moving deeper, and still held at a later instant); untouched by
                # the resets: armed if it was at the start of the step or is on its
                # pre-crossing side now (the scan's arming refers to the end of a
                # sub-interval, which may lie beyond this instant)
                if np.isnan(hbefore[i]) or abs(v - hbefore[i]) > etol or held[i]:
                    pending[i] = True
                    armed[i] = _pending_arms(d, v, h_ahead[i] - h_behind[i], etol)
                elif pending[i]:
                    armed[i] = d * v < 0.0
                else:
                    armed[i] = armed[i] or d * v < -etol
                if armed[i]:
                    pending[i] = False
            held[i] = pending[i] and d * v < 0.0
        # guard velocity just after the reset: an event whose motion now heads back to the
        # side it crosses from (a bounce) must arm again before it can be crossed; crossing
        # back without arming means the bounces fell below event_tol (chattering)
        for i in range(m):
            if applied[i] and directions[i] != 0 and not armed[i]:
                leaving[i] = directions[i] * (h_ahead[i] - h_behind[i]) < 0.0
        if save_steps:
            st_t, st_x, st_s, nst = _save_step(st_t, st_x, st_s, nst, t, Y, s, n)
        need_f0 = True
        if t - last_event_t < zeno_dt:
            consec += 1
        else:
            consec = 0
        last_event_t = t
        if consec >= zeno_count:
            status = STATUS_ZENO
            info[N_ERR_EVENT] = ev_i[ne - 1]
            break
        if stop:
            status = STATUS_TERMINAL
            break
        if ne >= max_events:
            status = STATUS_MAX_EVENTS
            break
        h = h_next

    S = Y[n:].reshape((n, kt)).copy() if sens else np.zeros((n, 0))
    arming = np.full(m, ARM_DISARMED, dtype=np.int64)
    for i in range(m):
        if armed[i]:
            arming[i] = ARM_ARMED
        elif pending[i]:
            arming[i] = ARM_PENDING
    keep_alive(Y_mem, s_mem, K_mem, Ynew_mem, Ytmp_mem, Dc_mem, xs_mem, xb_mem, fb_mem, hw_mem,
               hs_mem, hd_mem, hcur_mem, armed_mem, armed_scan_mem, pending_mem,
               cand_theta_mem, cand_flag_mem, h_ahead_mem, h_behind_mem, held_mem)
    return (status, info, t, Y[:n].copy(), s.copy(), S, S_pre, occ,
            ev_t[:ne].copy(), ev_i[:ne].copy(), ev_xb[:ne].copy(), ev_xa[:ne].copy(),
            ev_sb[:ne].copy(), ev_sa[:ne].copy(), ev_tr[:ne].copy(),
            st_t[:nst].copy(), st_x[:nst].copy(), st_s[:nst].copy(),
            out_x[:k_eval].copy(), out_s[:k_eval].copy(), clear_v, clear_t, clear_x,
            arming)
