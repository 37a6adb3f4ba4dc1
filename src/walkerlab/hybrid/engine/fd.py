"""Finite-difference fallbacks: the derivatives of a model's vector field, event functions
and resets that the model does not provide as kernels (central differences)."""

import numba as nb

#: the relative step of the central differences: cbrt(machine epsilon), the engine's own
#: copy of walkerlab.numerics.FD_REL (kept here so that the compiled engine depends on the
#: engine's sources only; tests/test_engine_cache.py checks that the two are equal)
FD_REL = 6.0554544523933395e-06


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
