"""Jumps: apply the resets of one event instant, with the saltation of the sensitivities,
to the state, and log them."""

import numpy as np
import numba as nb

from .fd import fd_event, fd_reset
from .guards import arm_after_instant
from .layout import C_EGRAD, C_EGRAD_P, C_RJAC, C_RJAC_P, N_EVENTS
from .stepper import grow, save_step
from .workspace import EventRecord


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
def apply_event(model, i, Y, s, p, n, m, kt, nsp, sp_idx, sens):
    """Apply reset ``i`` to ``Y = [x, S]`` and ``s`` in place, with the saltation on ``S``.

    Returns the normalised transversality ``h_x·f⁻ / (|h_x| |f⁻|)`` of the crossing.
    """
    rhs, events, reset, caps = model.rhs, model.events, model.reset, model.caps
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
        model.egrad(i, x, s, p, hx)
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
            model.rjac(i, x, s, p, G)
        else:
            fd_reset(reset, i, x, s, p, False, np.arange(n), G, w1, w2, wx, wp, sw)
        v = fpl - G @ fm                            # f+ - g_x f-
        Cm = G + np.outer(v, hx) / denom            # saltation matrix
        S = Y[n:].reshape((n, kt))
        S[:, :] = Cm @ S
        if nsp > 0:                                 # parameter columns += g_p + v h_p / denom
            hp = np.empty(nsp)
            _hp(events, model.egrad_p, caps, i, x, s, p, sp_idx, hp, hw1, hw2, wp)
            Gp = np.empty((n, nsp))
            _gp(reset, model.rjac_p, caps, i, x, s, p, sp_idx, Gp, w1, w2, wp, sw)
            S[:, kt - nsp:] += Gp + np.outer(v, hp) / denom
    Y[:n] = xplus
    s[:] = splus
    return trans


@nb.njit(cache=True, inline='always')
def apply_events(model, p, sp_idx, directions, terminal, event_tol, save_steps, t, ws, log, ne,
                 steps, nst):
    """Apply the events found at the instant ``t`` (``ws.cand_flag``; the state ``ws.Y``,
    ``ws.s`` is the one at the instant) in ascending index, each only if its guard still
    holds after the previous resets; log them in ``log`` (an :class:`~.workspace.
    EventRecord` holding ``ne`` events), count them (``ws.occ``, ``ws.info``), mark their
    closest approaches crossed, keep ``S`` before the last reset (``ws.S_pre``) and re-arm
    the events (:func:`~.guards.arm_after_instant`). With ``save_steps`` the points before
    and after the resets go to the step record ``steps`` (holding ``nst`` points).

    Returns
    -------
    log, ne, steps, nst
        The (possibly grown) records and their counts.
    stop : bool
        Whether an event reached its terminal count.
    """
    n = ws.xs.size
    m = directions.size
    kt = ws.S_pre.shape[1]
    nsp = sp_idx.size
    sens = kt > 0
    events = model.events
    Y, s, hw, hbefore, applied = ws.Y, ws.s, ws.hw, ws.hbefore, ws.applied
    cand_flag, occ, S_pre, info = ws.cand_flag, ws.occ, ws.S_pre, ws.info
    clear_v, clear_t, clear_x = ws.clear_v, ws.clear_t, ws.clear_x
    events(Y[:n], s, p, hbefore)
    if save_steps:
        steps, nst = save_step(steps, nst, t, Y, s, n)
    stop = False
    for i in range(m):
        applied[i] = False
    for i in range(m):
        if not cand_flag[i]:
            continue
        events(Y[:n], s, p, hw)
        d = directions[i]
        if d != 0 and d * hw[i] < -event_tol:
            continue              # an earlier reset of this instant undid the crossing
        ne += 1
        log = EventRecord(grow(log.t, ne), grow(log.i, ne), grow(log.xb, ne), grow(log.xa, ne),
                          grow(log.sb, ne), grow(log.sa, ne), grow(log.tr, ne))
        log.t[ne - 1] = t
        log.i[ne - 1] = i
        log.xb[ne - 1] = Y[:n]
        log.sb[ne - 1] = s
        if sens:
            S_pre[:, :] = Y[n:].reshape((n, kt))
        log.tr[ne - 1] = apply_event(model, i, Y, s, p, n, m, kt, nsp, sp_idx, sens)
        log.xa[ne - 1] = Y[:n]
        log.sa[ne - 1] = s
        applied[i] = True
        if clear_v[i] > 0.0:              # it crossed: the clearance is not positive
            clear_v[i] = -1e-300
            clear_t[i] = t
            clear_x[i] = log.xb[ne - 1]
        occ[i] += 1
        if terminal[i] > 0 and occ[i] >= terminal[i]:
            stop = True
    info[N_EVENTS] = ne
    arm_after_instant(model.rhs, events, p, directions, event_tol, ws)
    if save_steps:
        steps, nst = save_step(steps, nst, t, Y, s, n)
    return log, ne, steps, nst, stop
