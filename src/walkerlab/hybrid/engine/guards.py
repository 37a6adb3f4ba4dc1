"""Events on the dense output: the arming rules, and the scan of an accepted step for
the earliest roots of the event functions (sign changes, interior extrema, root refinement,
closest approaches). The rules are those of :mod:`walkerlab.hybrid.engine`."""

import numpy as np
import numba as nb

from .layout import (ARM_ARMED, ARM_PENDING, ARM_PENDING_FRESH, F_EVENT_TOL, F_SIMUL_TOL,
                     F_TIME_TOL, I_EXTREMA, I_SAMPLES, ZENO_AT_ZERO, ZENO_UNARMED_RETURN)
from .stepper import dense_eval


@nb.njit(cache=True)
def guard_motion(events, x, f, s, p, n, xs, h_ahead, h_behind):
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
def pending_arms(d, v, motion, event_tol):
    """Whether a pending event of direction ``d`` whose guard is ``v`` and moves by
    ``motion`` (any positive multiple of its rate) arms now: on its pre-crossing side by any
    amount, except within ``event_tol`` of zero while moving deeper into that side. There it may
    lie at the rounding level (a contact reset onto its guard), and a crossing refined from
    there can converge to a rounding-level root next to the bracket's end; the scan arms it
    once it is seen on that side at the end of a sub-interval or at its excursion's
    extremum."""
    if not d * v < 0.0:
        return False
    return d * v < -event_tol or d * motion >= 0.0


@nb.njit(cache=True)
def _event_at(events, kind, Dc, Y0, theta, n, s, p, xw, hw, i):
    dense_eval(kind, Dc, Y0, theta, n, xw)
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
def _level_theta(events, kind, Dc, Y0, n, s, p, xw, hw, i, d, ta, tb, level, tol):
    """Bisection for where ``d*h_i`` first exceeds ``level`` in [ta, tb], given
    ``d*h_i(ta) <= level < d*h_i(tb)`` (returns the θ past it)."""
    for _ in range(200):
        if tb - ta <= tol:
            break
        tm = 0.5 * (ta + tb)
        if d * _event_at(events, kind, Dc, Y0, tm, n, s, p, xw, hw, i) > level:
            tb = tm
        else:
            ta = tm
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
def arm_at_start(events, p, directions, armed0, event_tol, ws):
    """The arming of the events at the start from ``ws.Y`` (with its rate in ``ws.K[0]``):
    ``armed0`` where it is given (``>= 0``), else by the ``event_tol`` rule; into
    ``ws.armed``, ``ws.pending``, ``ws.held``, ``ws.fresh_pending``, with the event values in
    ``ws.hcur``."""
    n = ws.xs.size
    armed, pending, held, hcur = ws.armed, ws.pending, ws.held, ws.hcur
    fresh_pending = ws.fresh_pending
    h_ahead, h_behind = ws.h_ahead, ws.h_behind
    events(ws.Y[:n], ws.s, p, hcur)
    guard_motion(events, ws.Y[:n], ws.K[0, :n], ws.s, p, n, ws.xs, h_ahead, h_behind)
    for i in range(directions.size):
        v = hcur[i]
        if armed0[i] >= 0:
            armed[i] = armed0[i] == ARM_ARMED and not np.isnan(v)
            pending[i] = ((armed0[i] == ARM_PENDING or armed0[i] == ARM_PENDING_FRESH)
                          and directions[i] != 0)
            if pending[i] and pending_arms(directions[i], v, h_ahead[i] - h_behind[i],
                                           event_tol):
                armed[i] = True             # on its pre-crossing side: armed, as after
                pending[i] = False          # a reset
            held[i] = pending[i] and directions[i] * v < 0.0
            fresh_pending[i] = pending[i] and armed0[i] == ARM_PENDING_FRESH
        elif directions[i] == 0:
            armed[i] = abs(v) > event_tol
        else:
            armed[i] = directions[i] * v < -event_tol



@nb.njit(cache=True, inline='always')
def arm_after_instant(rhs, events, p, directions, event_tol, ws):
    """The arming of the events after the resets of an event instant (applied ones in
    ``ws.applied``, the event values before the resets in ``ws.hbefore``): into
    ``ws.armed``, ``ws.pending``, ``ws.held``, ``ws.fresh_pending``, ``ws.leaving``, with the
    event values after the resets in ``ws.hcur``."""
    n = ws.xs.size
    m = directions.size
    Y, s, xb, fb, xs = ws.Y, ws.s, ws.xb, ws.fb, ws.xs
    hcur, hbefore, h_ahead, h_behind = ws.hcur, ws.hbefore, ws.h_ahead, ws.h_behind
    armed, pending, held, leaving, applied = (ws.armed, ws.pending, ws.held, ws.leaving,
                                              ws.applied)
    events(Y[:n], s, p, hcur)
    for c in range(n):
        xb[c] = Y[c]
    rhs(xb, s, p, fb)
    guard_motion(events, xb, fb, s, p, n, xs, h_ahead, h_behind)
    fresh_pending = ws.fresh_pending
    for i in range(m):
        v = hcur[i]
        d = directions[i]
        fresh_pending[i] = False
        if np.isnan(v):
            armed[i] = False                # undefined: keeps its pending flag, as in
            if applied[i]:                  # the scan, unless it has just fired
                pending[i] = False
        elif applied[i] or d == 0:
            if applied[i] or np.isnan(hbefore[i]) or abs(v - hbefore[i]) > event_tol:
                armed[i] = abs(v) > event_tol if d == 0 else d * v < -event_tol
                pending[i] = False
            else:
                armed[i] = armed[i] or abs(v) > event_tol
        else:
            # another event's reset made it defined or moved it: pending (held near
            # zero while moving deeper, and still held at a later instant); untouched by
            # the resets: armed if it was at the start of the step or is on its
            # pre-crossing side now (the scan's arming refers to the end of a
            # sub-interval, which may lie beyond this instant)
            if np.isnan(hbefore[i]) or abs(v - hbefore[i]) > event_tol or held[i]:
                pending[i] = True
                armed[i] = pending_arms(d, v, h_ahead[i] - h_behind[i], event_tol)
                # made pending by this instant (not a hold carried from an earlier one)
                fresh_pending[i] = np.isnan(hbefore[i]) or abs(v - hbefore[i]) > event_tol
            elif pending[i]:
                armed[i] = d * v < 0.0
            else:
                armed[i] = armed[i] or d * v < -event_tol
            if armed[i]:
                pending[i] = False
        held[i] = pending[i] and d * v < 0.0
        fresh_pending[i] = fresh_pending[i] and pending[i]
    # guard velocity just after the reset: an event whose motion now heads back to the
    # side it crosses from (a bounce) must arm again before it can be crossed; crossing
    # back without arming means the bounces fell below event_tol (chattering)
    for i in range(m):
        if applied[i] and directions[i] != 0 and not armed[i]:
            leaving[i] = directions[i] * (h_ahead[i] - h_behind[i]) < 0.0


@nb.njit(cache=True, inline='always')
def _sample_events(events, kind, p, m, ns, extrema, event_tol, ws):
    """The event functions at the ends of the step's ``ns`` sub-intervals into ``ws.hs``
    (row 0, the step's start, already there), and their time derivatives into ``ws.hd``
    where an interior extremum may matter (else zeros); returns whether it computed them."""
    n = ws.xs.size
    Dc, Y, s, xs, hw, hs, hd, armed = ws.Dc, ws.Y, ws.s, ws.xs, ws.hw, ws.hs, ws.hd, ws.armed
    for j in range(1, ns + 1):
        dense_eval(kind, Dc, Y, j / ns, n, xs)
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
            if lo <= 4.0 * var + event_tol or not armed[i]:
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
            dense_eval(kind, Dc, Y, th + dth, n, xs)
            events(xs, s, p, hw)
            for i in range(m):
                hd[j, i] = hw[i]
            dense_eval(kind, Dc, Y, th - dth, n, xs)
            events(xs, s, p, hw)
            for i in range(m):
                hd[j, i] = (hd[j, i] - hw[i]) / (2.0 * dth)
    return need_hd


@nb.njit(cache=True, inline='always')
def _simultaneous(cand_flag, cand_theta, window):
    """The events that fire together: those found within ``window`` (a step fraction) of
    the earliest root keep their flag in ``cand_flag``; returns the latest of their step
    fractions ``cand_theta``."""
    m = cand_flag.size
    th_min = 2.0
    for i in range(m):
        if cand_flag[i] and cand_theta[i] < th_min:
            th_min = cand_theta[i]
    theta_g = th_min
    for i in range(m):
        if cand_flag[i]:
            if cand_theta[i] <= th_min + window:
                if cand_theta[i] > theta_g:
                    theta_g = cand_theta[i]
            else:
                cand_flag[i] = False
    return theta_g


@nb.njit(cache=True, inline='always')
def scan_step(events, kind, p, directions, blank_until, fopts, iopts, t, h, ws):
    """Scan the accepted step from ``t`` to ``t + h`` (dense-output coefficients in
    ``ws.Dc``, from ``ws.Y``) for event roots.

    Samples the event functions at ``iopts[I_SAMPLES]`` sub-intervals (into ``ws.hs``, with
    their time derivatives in ``ws.hd`` where an interior extremum may matter), arms events
    as the samples allow (``ws.armed_scan``), refines the roots and records the events
    within ``F_SIMUL_TOL`` of the earliest (``ws.cand_flag``, ``ws.cand_theta``); updates
    the closest approaches (``ws.clear_v``, ``ws.clear_t``, ``ws.clear_x``).

    Returns
    -------
    found : bool
        Whether an event fires in this step.
    theta_g : float
        The step fraction of the latest of the instant's roots (1.0 if none).
    zeno_event : int
        An event that crossed its guard unseen, or -1: one that came back through it unarmed
        after a bounce, or one that another reset left at its guard and that was carried
        more than ``event_tol`` past it without a point on the side it crosses from. A real
        event of the same sub-interval before the guard went ``event_tol`` past its zero
        fires instead (and ``zeno_event`` is -1).
    zeno_kind : int
        ``ZENO_UNARMED_RETURN`` or ``ZENO_AT_ZERO`` (:mod:`.layout`), or 0.
    """
    n = ws.xs.size
    m = directions.size
    event_tol = fopts[F_EVENT_TOL]
    time_tol = fopts[F_TIME_TOL]
    simul_tol = fopts[F_SIMUL_TOL]
    ns = iopts[I_SAMPLES]
    extrema = iopts[I_EXTREMA] != 0
    Dc, Y, s, xs, hw, hs, hd, hcur = ws.Dc, ws.Y, ws.s, ws.xs, ws.hw, ws.hs, ws.hd, ws.hcur
    armed, armed_scan, pending, held, leaving = (ws.armed, ws.armed_scan, ws.pending, ws.held,
                                                 ws.leaving)
    cand_theta, cand_flag = ws.cand_theta, ws.cand_flag
    clear_v, clear_t, clear_x = ws.clear_v, ws.clear_t, ws.clear_x
    found = False
    theta_g = 1.0
    zeno_event = -1
    zeno_kind = 0
    theta_z = 1.0
    for i in range(m):
        hs[0, i] = hcur[i]
        armed_scan[i] = armed[i]
        cand_flag[i] = False
    need_hd = _sample_events(events, kind, p, m, ns, extrema, event_tol, ws)
    tol_theta = time_tol / h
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
                    dense_eval(kind, Dc, Y, tm, n, xs)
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
                arm_tol = 0.0 if pending[i] else event_tol
                # a pending event held near zero (see _pending_arms) that ends this
                # sub-interval past its guard has had an excursion to the side it
                # crosses from, whether or not the sampled rates show it
                held_across = (held[i] and d * a < 0.0 and d * b >= 0.0
                               and t + ta * h >= blank_until[i])
                # a pending event that the instant this step starts at made pending (another
                # event's reset, or a resumed run's start) and left at its guard, or past it
                # by at most event_tol (rounding, not a crossing), and that the step's first
                # sub-interval carries more than event_tol past it: unless the sub-interval
                # has an excursion to the side it crosses from (then it crosses after it),
                # the flow carried it across at that instant, and it fires there (with
                # extrema off no excursion is searched for: a Zeno stop, rather than a guess)
                at_zero_across = (j == 0 and ws.fresh_pending[i] and pending[i] and not held[i]
                                  and d != 0 and 0.0 <= d * a <= event_tol
                                  and d * b > event_tol and t >= blank_until[i])
                if extrema:
                    for sgn in (1, -1):
                        if d != 0 and sgn != -d:
                            continue
                        if not (held_across or at_zero_across
                                or (sgn * hd[j, i] > 0.0 and sgn * hd[j + 1, i] < 0.0)):
                            continue
                        # the search may stop once sgn*h exceeds event_tol (strictly):
                        # a crossing is refined from there or from the extremum,
                        # away from a rounding-level start
                        tm, hm = _extremum(events, kind, Dc, Y, n, s, p, xs, hw, i, sgn,
                                           ta, tb, tol_theta,
                                           np.nextafter(event_tol, np.inf))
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
                if at_zero_across and extrema:
                    armed_scan[i] = True
                    cand_theta[i] = ta
                    cand_flag[i] = True
                    continue
                if at_zero_across or (leaving[i] and d * b > event_tol):
                    # crossed unseen: at its zero with extrema off, or back through the
                    # guard unarmed after a bounce; θ where it went event_tol past its zero
                    if d * a > event_tol:       # already past it at the sub-interval's start
                        th_z = ta
                    else:
                        th_z = _level_theta(events, kind, Dc, Y, n, s, p, xs, hw, i, d, ta, tb,
                                            event_tol, tol_theta)
                    if zeno_event < 0 or th_z < theta_z:
                        zeno_event = i
                        zeno_kind = ZENO_AT_ZERO if at_zero_across else ZENO_UNARMED_RETURN
                        theta_z = th_z
                if d == 0:
                    armed_scan[i] = abs(b) > event_tol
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
                    dense_eval(kind, Dc, Y, tm, n, xs)
                    clear_x[i] = xs
                if sgn * hm >= 0.0:
                    cand_theta[i] = _refine_root(events, kind, Dc, Y, n, s, p, xs, hw,
                                                 i, sgn, ta, a, tm, hm, tol_theta)
                    cand_flag[i] = True
        if zeno_event >= 0:
            # the scan stops here: a real event of this sub-interval before the guard went
            # event_tol past its zero fires instead of the Zeno stop
            for i in range(m):
                if cand_flag[i] and not cand_theta[i] < theta_z:
                    cand_flag[i] = False
        for i in range(m):
            if cand_flag[i]:
                found = True
        if found:
            zeno_event = -1
            zeno_kind = 0
            break
        if zeno_event >= 0:
            break
    if found:
        theta_g = _simultaneous(cand_flag, cand_theta, simul_tol / h)
    return found, theta_g, zeno_event, zeno_kind
