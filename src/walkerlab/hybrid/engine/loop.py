"""The integrator's loop, :func:`integrate_core`: step, scan the step for events, apply the
events of an instant, and the bookkeeping between them (counters, limits, outputs). The
algorithm is described in :mod:`walkerlab.hybrid.engine`.

The parts called once per step or event instant (:func:`~.guards.scan_step`,
:func:`~.jumps.apply_events` and theirs) are inlined by numba (``inline='always'``), so that
``integrate_core`` compiles to one function as it did in one file: called, with the work
arrays as arguments, they made an event-heavy run (a bouncing ball) about 30 % slower."""

import numpy as np
import numba as nb
from numba import types as T

from .._nrt import borrowed, keep_alive
from ..kernels import EVENT_GRAD_TYPE, JAC_TYPE, RESET_JAC_TYPE, RESET_TYPE, RHS_TYPE
from .guards import arm_at_start, scan_step
from .jumps import apply_events
from .layout import (ARM_ARMED, ARM_DISARMED, ARM_PENDING, ARM_PENDING_FRESH, F_ATOL,
                     F_EVENT_TOL, F_HMAX, F_RTOL, F_T0, F_TEND, F_ZENO_DT, I_MAX_EVENTS,
                     I_MAX_STEPS, I_SAMPLES, I_SAVE_STEPS, I_ZENO_COUNT, N_ACCEPTED,
                     N_ERR_EVENT, N_ERR_KIND, N_REJECTED, N_RHS, N_STEPS, STATUS_END,
                     STATUS_MAX_EVENTS, STATUS_MAX_STEPS, STATUS_NONFINITE,
                     STATUS_STEP_TOO_SMALL, STATUS_TERMINAL, STATUS_ZENO, ZENO_ACCUMULATION)
from .stepper import (MAX_FACTOR, MIN_FACTOR, SAFETY, dense_coefficients, dense_eval,
                      err_norm, initial_step, save_step, sens_rhs, stage, stage_input)
from .workspace import Model, allocate, new_records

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
    """Integrate a hybrid system from (x0, s0) over [t0, t_end] (see
    :mod:`walkerlab.hybrid.engine`).

    Parameters
    ----------
    rhs, jac, rhs_p, events, egrad, egrad_p, reset, rjac, rjac_p : numba functions
        The model's kernels (:mod:`walkerlab.hybrid.kernels`; absent derivative kernels
        replaced by placeholders), ``caps`` (int64, :data:`~.layout.N_CAPS`) saying which
        derivative kernels are present (indices ``C_*`` of :mod:`~.layout`).
    tabA, tabB, tabC, tabE, tabE3, tabD, tabI : ndarray
        The Runge–Kutta tableau (:func:`walkerlab.hybrid.tableaus.tableau`: ``A``, ``B``,
        ``C``, ``E``, ``E3``, ``dense``, ``int_params()``).
    x0, s0, p, S0 : ndarray
        Initial state, discrete state, parameters, initial sensitivities (n × k, k = 0 for
        none; its last ``sp_idx.size`` columns are the parameter sensitivities).
    fopts, iopts : ndarray
        Float and integer options, laid out as the ``F_*`` and ``I_*`` indices of
        :mod:`~.layout`.
    directions, terminal, sp_idx : ndarray of int64
        Crossing direction (−1, 0, +1) and terminal count (0: not terminal) of each event;
        the indices of the parameters with sensitivities.
    t_eval, blank_until : ndarray
        Output times; the time each event is blanked until.
    armed0 : ndarray of int64
        Initial arming code of each event (``ARM_*`` of :mod:`~.layout`, −1 by the rule).

    Returns
    -------
    tuple
        (status, info, t, x, s, S, S_pre, occurrences, event log (t, index, x before, x
        after, s before, s after, transversality), steps (t, x, s), t_eval states (x, s),
        closest approaches (value, time, state), arming codes);
        :meth:`walkerlab.hybrid.integrate.Integrator.run` unpacks it.
    """
    n = x0.size
    m = directions.size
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
    event_tol = fopts[F_EVENT_TOL]
    zeno_dt = fopts[F_ZENO_DT]
    t0 = fopts[F_T0]
    t_end = fopts[F_TEND]
    max_steps = iopts[I_MAX_STEPS]
    max_events = iopts[I_MAX_EVENTS]
    zeno_count = iopts[I_ZENO_COUNT]
    ns = iopts[I_SAMPLES]
    save_steps = iopts[I_SAVE_STEPS] != 0

    model = Model(rhs, jac, rhs_p, events, egrad, egrad_p, reset, rjac, rjac_p, caps)
    ncoef = 4 if kind == 0 else 3 + tabD.shape[0]
    owned = allocate(x0, s0, S0, p, m, ntot, ncoef, ns, nsp)
    ws = borrowed(owned)            # the work arrays, free of reference counting
    Y, s, K, Ynew, Ytmp, Dc, xs = ws.Y, ws.s, ws.K, ws.Ynew, ws.Ytmp, ws.Dc, ws.xs
    hs, hcur, armed, armed_scan, pending, held, leaving, info = (
        ws.hs, ws.hcur, ws.armed, ws.armed_scan, ws.pending, ws.held, ws.leaving, ws.info)
    p = borrowed(p)
    tabA = borrowed(tabA)
    tabE = borrowed(tabE)
    tabE3 = borrowed(tabE3)
    tabD = borrowed(tabD)
    directions = borrowed(directions)
    log, steps = new_records(n, s0.size, save_steps)
    ne = 0
    nst = 0
    n_eval = t_eval.size
    out_x = np.full((n_eval, n), np.nan)
    out_s = np.zeros((n_eval, s0.size), dtype=np.int64)
    k_eval = 0
    while k_eval < n_eval and t_eval[k_eval] < t0:
        k_eval += 1

    t = t0
    if save_steps:
        steps, nst = save_step(steps, nst, t, Y, s, n)
    stage(rhs, Y, s, p, n, K, 0, ws.xb, ws.fb)
    if kt > 0:
        sens_rhs(rhs, jac, rhs_p, caps, Y, s, p, n, kt, nsp, sp_idx, K, 0, ws.xb, ws.J,
                 ws.Jp_full, ws.Jp_fd, ws.w1, ws.w2, ws.wx, ws.wp)
    info[N_RHS] += 1
    if m > 0:
        arm_at_start(events, p, directions, armed0, event_tol, ws)
    status = STATUS_END
    for c in range(n):
        if not np.isfinite(K[0, c]):          # the vector field at the start state itself
            status = STATUS_NONFINITE
    h = initial_step(model, p, sp_idx, fopts, tabI[3], ws) if status == STATUS_END else 0.0

    need_f0 = False
    last_event_t = -np.inf
    consec = 0
    while status == STATUS_END:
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
        nonfinite_err = False
        # ---- one accepted step (every try counts against max_steps) ---------------------
        while True:
            if info[N_STEPS] >= max_steps:
                status = STATUS_MAX_STEPS
                break
            if not h >= hmin:
                # a step that shrank to nothing because the error estimate was NaN or
                # infinite (a vector field undefined or overflowing next to the state) is
                # reported as such, not as stiffness; a NaN step size too
                status = (STATUS_NONFINITE if nonfinite_err or h != h
                          else STATUS_STEP_TOO_SMALL)
                break
            if t + h >= t_end:
                h = t_end - t
                reaches_end = True
            else:
                reaches_end = False
            # all stages, including the first-same-as-last one (whose input is y_new: row
            # n_stages of A holds B) and DOP853's dense-output stages; one code site keeps the
            # kernel call free of helper-call overhead. The dense-output stages only for the
            # state: the sensitivities' dense output is needed at an event only (below)
            j0 = 0 if need_f0 else 1
            for j in range(j0, ntot):
                stage_input(tabA, K, Y, h, j, N if j <= n_stages else n, Ytmp)
                rhs(Ytmp[:n], s, p, K[j][:n])        # views of borrowed arrays: no refcounts
                if kt > 0 and j <= n_stages:
                    sens_rhs(rhs, jac, rhs_p, caps, Ytmp, s, p, n, kt, nsp, sp_idx, K, j,
                             Ytmp[:n], ws.J, ws.Jp_full, ws.Jp_fd, ws.w1, ws.w2, ws.wx, ws.wp)
                if j == n_stages:
                    for c in range(N):
                        Ynew[c] = Ytmp[c]
            info[N_RHS] += ntot - j0
            need_f0 = False
            info[N_STEPS] += 1
            err = err_norm(kind, tabE, tabE3, K, n_stages, h, Y, Ynew, n, rtol, atol)
            if err < 1.0:
                if err == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * err ** err_exp)
                if rejected:
                    factor = min(1.0, factor)
                h_next = h * factor
                break
            nonfinite_err = not np.isfinite(err)
            if nonfinite_err:
                h *= MIN_FACTOR
            else:
                h *= max(MIN_FACTOR, SAFETY * err ** err_exp)
            rejected = True
            info[N_REJECTED] += 1
        if status != STATUS_END:
            break
        finite = True
        for c in range(N):
            if not np.isfinite(Ynew[c]):
                finite = False
        if not finite:
            status = STATUS_NONFINITE
            break
        info[N_ACCEPTED] += 1
        # the state's dense output (for the event scan and t_eval); the sensitivities' one
        # only if the step ends at an event
        dense_coefficients(kind, tabD, K, n_stages, Y, Ynew, h, 0, n, Dc)

        # ---- events in this step --------------------------------------------------------
        found = False
        theta_g = 1.0
        if m > 0:
            found, theta_g, zeno_event, zeno_kind = scan_step(events, kind, p, directions,
                                                              blank_until, fopts, iopts, t, h,
                                                              ws)
            if zeno_event >= 0:
                status = STATUS_ZENO
                info[N_ERR_EVENT] = zeno_event
                info[N_ERR_KIND] = zeno_kind
                break
        if found:
            t_stop = t + theta_g * h
        elif reaches_end:
            t_stop = t_end
        else:
            t_stop = t + h
        # ---- dense outputs up to t_stop -----------------------------------------------
        # (and up to t_end when the event is at the run's end to rounding: those output
        # times coincide with the event, so they get the state before its reset, and the run
        # ends without another step)
        t_out = t_stop
        if found and t_end - t_stop <= 10.0 * (np.nextafter(t_stop, np.inf) - t_stop):
            t_out = t_end
        while k_eval < n_eval and t_eval[k_eval] <= t_out:
            th = min((t_eval[k_eval] - t) / h, theta_g)
            dense_eval(kind, Dc, Y, th, n, xs)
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
                ws.fresh_pending[i] = False
                if armed[i]:
                    leaving[i] = False
                    pending[i] = False
            if save_steps:
                steps, nst = save_step(steps, nst, t, Y, s, n)
            h = h_next
            continue

        # ---- the events of this instant -------------------------------------------------
        if sens:
            # the sensitivities' part of DOP853's dense-output stages (their inputs again,
            # the same numbers as in the step) and of the dense-output coefficients
            for j in range(n_stages + 1, ntot):
                stage_input(tabA, K, Y, h, j, N, Ytmp)
                sens_rhs(rhs, jac, rhs_p, caps, Ytmp, s, p, n, kt, nsp, sp_idx, K, j,
                         Ytmp[:n], ws.J, ws.Jp_full, ws.Jp_fd, ws.w1, ws.w2, ws.wx, ws.wp)
            dense_coefficients(kind, tabD, K, n_stages, Y, Ynew, h, n, N, Dc)
        dense_eval(kind, Dc, Y, theta_g, N, Ytmp)
        for c in range(N):
            Y[c] = Ytmp[c]
        t = t + theta_g * h
        log, ne, steps, nst, stop = apply_events(model, p, sp_idx, directions, terminal,
                                                 event_tol, save_steps, t, ws, log, ne,
                                                 steps, nst)
        need_f0 = True
        if t - last_event_t <= zeno_dt:
            consec += 1
        else:
            consec = 0
        last_event_t = t
        if consec >= zeno_count:
            status = STATUS_ZENO
            info[N_ERR_EVENT] = log.i[ne - 1]
            info[N_ERR_KIND] = ZENO_ACCUMULATION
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
            arming[i] = ARM_PENDING_FRESH if ws.fresh_pending[i] else ARM_PENDING
    result = (status, owned.info, t, Y[:n].copy(), s.copy(), S, owned.S_pre, owned.occ,
              log.t[:ne].copy(), log.i[:ne].copy(), log.xb[:ne].copy(), log.xa[:ne].copy(),
              log.sb[:ne].copy(), log.sa[:ne].copy(), log.tr[:ne].copy(),
              steps.t[:nst].copy(), steps.x[:nst].copy(), steps.s[:nst].copy(),
              out_x[:k_eval].copy(), out_s[:k_eval].copy(), owned.clear_v, owned.clear_t,
              owned.clear_x, arming)
    keep_alive(owned)               # the borrowed views are read up to here
    return result
