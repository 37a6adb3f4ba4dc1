"""One Runge–Kutta step's pieces: the stages of the augmented vector field (state and
sensitivities), the error norm and step-size factors, the dense output, and the growing
buffers of the step record."""

import numpy as np
import numba as nb

from .fd import fd_rhs
from .layout import C_JAC, C_RHS_P, F_ATOL, F_H0, F_HMAX, F_RTOL, F_T0, F_TEND, N_RHS
from .workspace import StepRecord

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0


@nb.njit(cache=True)
def stage(rhs, Y, s, p, n, K, row, xb, fb):
    """K[row, :n] = f(Y[:n]) (through copies: views would cost reference counting)."""
    for c in range(n):
        xb[c] = Y[c]
    rhs(xb, s, p, fb)
    for c in range(n):
        K[row, c] = fb[c]


#: stage inputs of at most this many components are summed component by component (a short
#: state: the stage loop's overhead dominates); longer ones (a state with its sensitivities)
#: stage by stage, so that the innermost loop runs along contiguous components
PER_COMPONENT_MAX = 16


@nb.njit(cache=True, inline='always')
def stage_input(tabA, K, Y, h, j, nc, Ytmp):
    """Ytmp[:nc] = Y + h Σ_{r<j} A[j, r] K[r], the stage input of stage j.

    Either loop order adds each component's terms in the order of r into a sum that starts
    at zero, so both give the numbers of a dot product per component, bit for bit."""
    if nc <= PER_COMPONENT_MAX:
        for c in range(nc):
            acc = 0.0
            for r in range(j):
                acc += tabA[j, r] * K[r, c]
            Ytmp[c] = Y[c] + h * acc
        return
    for c in range(nc):
        Ytmp[c] = 0.0
    for r in range(j):
        a = tabA[j, r]
        for c in range(nc):
            Ytmp[c] += a * K[r, c]
    for c in range(nc):
        Ytmp[c] = Y[c] + h * Ytmp[c]


@nb.njit(cache=True)
def sens_rhs(rhs, jac, rhs_p, caps, Y, s, p, n, kt, nsp, sp_idx, K, row, xb, J, Jp_full,
              Jp_fd, w1, w2, wx, wp):
    """K[row, n:] = J S + [0 | f_p] for Y = [x, S] (S is n × kt, row-major); xb holds x."""
    if caps[C_JAC]:
        jac(xb, s, p, J)
    else:
        fd_rhs(rhs, xb, s, p, False, np.arange(n), J, w1, w2, wx, wp)
    # J S row by row, skipping J's zero entries (a mechanical model's J is mostly zeros:
    # the kinematic rows hold single ones); the sum over l keeps its order, so the result
    # is the dense product's
    for i in range(n):
        base = n + i * kt
        for c in range(kt):
            K[row, base + c] = 0.0
        for l in range(n):
            a = J[i, l]
            if a == 0.0:
                continue
            src = n + l * kt
            for c in range(kt):
                K[row, base + c] += a * Y[src + c]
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
def dense_coefficients(kind, tab_dense, K, n_stages, Y0, Y1, h, c0, c1, Dc):
    """Dense-output coefficients of the step from Y0 to Y1 into Dc, of the components
    ``c0 <= c < c1`` (each component's coefficients depend on that component alone)."""
    if kind == 0:
        # Q = h * K^T P   (P: (n_stages+1) x 4)
        for j in range(4):
            for c in range(c0, c1):
                acc = 0.0
                for r in range(n_stages + 1):
                    acc += K[r, c] * tab_dense[r, j]
                Dc[j, c] = h * acc
    else:
        for c in range(c0, c1):
            dy = Y1[c] - Y0[c]
            Dc[0, c] = dy
            Dc[1, c] = h * K[0, c] - dy
            Dc[2, c] = 2.0 * dy - h * (K[n_stages, c] + K[0, c])
        for j in range(tab_dense.shape[0]):
            for c in range(c0, c1):
                acc = 0.0
                for r in range(tab_dense.shape[1]):
                    acc += tab_dense[j, r] * K[r, c]
                Dc[3 + j, c] = h * acc


@nb.njit(cache=True, inline='always')
def dense_eval(kind, Dc, Y0, theta, ncomp, out):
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
def err_norm(kind, E, E3, K, n_stages, h, Y0, Y1, n, rtol, atol):
    """The RMS norm of the step's error estimate on the state, scaled by the tolerances
    (DOP853: its combined 5th- and 3rd-order estimate)."""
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


@nb.njit(cache=True)
def grow(a, need):
    """``a`` with room for ``need`` rows (doubling), contents kept."""
    if need <= a.shape[0]:
        return a
    b = np.empty((max(need, 2 * a.shape[0]),) + a.shape[1:], dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


@nb.njit(cache=True)
def save_step(steps, nst, t, Y, s, n):
    """Append the point (t, x, s) to the step record ``steps`` (a :class:`~.workspace.
    StepRecord` holding ``nst`` points); returns the (possibly grown) record and its count."""
    nst += 1
    steps = StepRecord(grow(steps.t, nst), grow(steps.x, nst), grow(steps.s, nst))
    steps.t[nst - 1] = t
    steps.x[nst - 1] = Y[:n]
    steps.s[nst - 1] = s
    return steps, nst


@nb.njit(cache=True)
def initial_step(model, p, sp_idx, fopts, order, ws):
    """The first step size (Hairer, Nørsett & Wanner II.4, on the state components) from
    ``ws.Y`` with its rate in ``ws.K[0]``, at most the largest step (``F_HMAX``), unless a
    positive one is given (``F_H0``); uses ``ws.K[1]``, counts its evaluation in ``ws.info``."""
    h = fopts[F_H0]
    if not h > 0.0:
        Y, K, Ytmp = ws.Y, ws.K, ws.Ytmp
        n = ws.xb.size
        kt = ws.S_pre.shape[1]
        rtol = fopts[F_RTOL]
        atol = fopts[F_ATOL]
        d0 = 0.0
        d1 = 0.0
        for c in range(n):
            sc = atol + abs(Y[c]) * rtol
            d0 += (Y[c] / sc) ** 2
            d1 += (K[0, c] / sc) ** 2
        d0 = np.sqrt(d0 / n)
        d1 = np.sqrt(d1 / n)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, fopts[F_TEND] - fopts[F_T0])
        if not h0 > 0.0:
            return 0.0                  # derivatives so large that no step fits: the caller
                                        # reports a step below the time resolution
        for c in range(Y.size):
            Ytmp[c] = Y[c] + h0 * K[0, c]
        stage(model.rhs, Ytmp, ws.s, p, n, K, 1, ws.xb, ws.fb)
        if kt > 0:
            sens_rhs(model.rhs, model.jac, model.rhs_p, model.caps, Ytmp, ws.s, p, n, kt,
                     sp_idx.size, sp_idx, K, 1, ws.xb, ws.J, ws.Jp_full, ws.Jp_fd, ws.w1,
                     ws.w2, ws.wx, ws.wp)
        ws.info[N_RHS] += 1
        d2 = 0.0
        for c in range(n):
            sc = atol + abs(Y[c]) * rtol
            d2 += ((K[1, c] - K[0, c]) / sc) ** 2
        d2 = np.sqrt(d2 / n) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1.0))
        h = min(100.0 * h0, h1)
    return min(h, fopts[F_HMAX])
