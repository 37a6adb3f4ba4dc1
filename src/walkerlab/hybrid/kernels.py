"""Kernel signatures of a hybrid system, and decorators that compile user functions to them.

A hybrid model is a set of small numba functions with fixed signatures. Because the
signatures are fixed, the integrator receives them as first-class function values and is
compiled **once** for every model (and cached on disk), instead of once per model.

All arrays are C-contiguous ``float64`` (states, parameters, outputs) or ``int64`` (the
discrete state). Kernels write into their last argument(s) and return nothing.

========================  =====================================================  =========
kernel                    signature (writes into the last argument(s))           required
========================  =====================================================  =========
``rhs``                   ``rhs(x, s, p, dxdt)``: the vector field f              yes
``jac``                   ``jac(x, s, p, J)``: ∂f/∂x, shape (n, n)                no
``rhs_p``                 ``rhs_p(x, s, p, Jp)``: ∂f/∂p, shape (n, n_p)           no
``events``                ``events(x, s, p, h)``: every event function, (m,)      yes
``event_grad``            ``event_grad(i, x, s, p, g)``: ∂h_i/∂x, (n,)            no
``event_grad_p``          ``event_grad_p(i, x, s, p, g)``: ∂h_i/∂p, (n_p,)        no
``reset``                 ``reset(i, x, s, p, x_out, s_out)``: jump of event i    yes
``reset_jac``             ``reset_jac(i, x, s, p, G)``: ∂g_i/∂x, (n, n)           no
``reset_jac_p``           ``reset_jac_p(i, x, s, p, Gp)``: ∂g_i/∂p, (n, n_p)      no
========================  =====================================================  =========

Missing derivative kernels are replaced by central finite differences inside the
integrator. An event function that cannot occur in the current discrete state ``s`` should be
written as ``nan``: it is then ignored (and it is not armed when it becomes defined again
until its value lies on the side it crosses from).

``reset`` must copy every component of ``x`` it does not change into ``x_out`` and every
component of ``s`` into ``s_out``.
"""

from __future__ import annotations

import numba as nb
from numba import types as T

__all__ = [
    "RHS_SIGNATURE", "JAC_SIGNATURE", "EVENTS_SIGNATURE", "EVENT_GRAD_SIGNATURE",
    "RESET_SIGNATURE", "RESET_JAC_SIGNATURE",
    "rhs_kernel", "jac_kernel", "events_kernel", "event_grad_kernel", "reset_kernel",
    "reset_jac_kernel", "compile_kernel", "MISSING_JAC", "MISSING_EVENT_GRAD", "MISSING_RESET_JAC",
]

_F1 = T.float64[::1]
_I1 = T.int64[::1]
_F2 = T.float64[:, ::1]

#: ``rhs(x, s, p, out)`` and ``events(x, s, p, out)``
RHS_SIGNATURE = T.void(_F1, _I1, _F1, _F1)
EVENTS_SIGNATURE = RHS_SIGNATURE
#: ``jac(x, s, p, out2d)`` and ``rhs_p(x, s, p, out2d)``
JAC_SIGNATURE = T.void(_F1, _I1, _F1, _F2)
#: ``event_grad(i, x, s, p, out)`` and ``event_grad_p``
EVENT_GRAD_SIGNATURE = T.void(T.int64, _F1, _I1, _F1, _F1)
#: ``reset(i, x, s, p, x_out, s_out)``
RESET_SIGNATURE = T.void(T.int64, _F1, _I1, _F1, _F1, _I1)
#: ``reset_jac(i, x, s, p, out2d)`` and ``reset_jac_p``
RESET_JAC_SIGNATURE = T.void(T.int64, _F1, _I1, _F1, _F2)

RHS_TYPE = T.FunctionType(RHS_SIGNATURE)
JAC_TYPE = T.FunctionType(JAC_SIGNATURE)
EVENT_GRAD_TYPE = T.FunctionType(EVENT_GRAD_SIGNATURE)
RESET_TYPE = T.FunctionType(RESET_SIGNATURE)
RESET_JAC_TYPE = T.FunctionType(RESET_JAC_SIGNATURE)


#: the attribute a decorated kernel carries until it is compiled: its fixed signature
_PENDING = "_walkerlab_signature"


def _compiler(signature, doc):
    def decorate(func=None, *, cache=True):
        def wrap(f):
            try:
                kernel = nb.njit(cache=cache)(f)
            except RuntimeError as exc:
                if "no locator available" not in str(exc):
                    raise
                # code with no source file numba can key a cache on (piped to ``python -``,
                # run by exec): compiled afresh by each process instead
                kernel = nb.njit(cache=False)(f)
            setattr(kernel, _PENDING, signature)
            return kernel
        return wrap if func is None else wrap(func)
    decorate.__doc__ = doc + _LAZY
    return decorate


_LAZY = """

    The kernel is compiled to its signature (or loaded from numba's cache) when a model is
    built from it (:func:`compile_kernel`), not at decoration: importing a module of many
    models compiles only the kernels of the models it builds. A kernel whose source numba
    cannot locate on disk (code piped to ``python -`` or run by ``exec``) is not cached: each
    process compiles it again."""


def compile_kernel(kernel):
    """Compile a kernel made by one of this module's decorators to its fixed signature, if
    that is not done yet (then it accepts only that signature, as ``numba.njit(signature)``
    would have made it); any other object is returned unchanged.

    Returns
    -------
    the kernel
    """
    signature = getattr(kernel, _PENDING, None)
    if signature is not None:
        kernel.compile(signature)
        kernel.disable_compile()
        delattr(kernel, _PENDING)
    return kernel


rhs_kernel = _compiler(RHS_SIGNATURE, "Compile ``f(x, s, p, out)`` as a vector-field kernel.")
events_kernel = _compiler(EVENTS_SIGNATURE, "Compile ``f(x, s, p, out)`` as the event kernel.")
jac_kernel = _compiler(JAC_SIGNATURE,
                       "Compile ``f(x, s, p, out2d)`` as a Jacobian kernel (∂f/∂x or ∂f/∂p).")
event_grad_kernel = _compiler(EVENT_GRAD_SIGNATURE,
                              "Compile ``f(i, x, s, p, out)`` as an event-gradient kernel.")
reset_kernel = _compiler(RESET_SIGNATURE,
                         "Compile ``f(i, x, s, p, x_out, s_out)`` as the reset (jump) kernel.")
reset_jac_kernel = _compiler(RESET_JAC_SIGNATURE,
                             "Compile ``f(i, x, s, p, out2d)`` as a reset-Jacobian kernel.")


@jac_kernel
def MISSING_JAC(x, s, p, out):  # pragma: no cover - placeholder, never called
    """Stands in for an absent Jacobian kernel; the integrator differentiates numerically."""
    out[:, :] = 0.0


@event_grad_kernel
def MISSING_EVENT_GRAD(i, x, s, p, out):  # pragma: no cover - placeholder, never called
    """Stands in for an absent event-gradient kernel (finite differences are used)."""
    out[:] = 0.0


@reset_jac_kernel
def MISSING_RESET_JAC(i, x, s, p, out):  # pragma: no cover - placeholder, never called
    """Stands in for an absent reset-Jacobian kernel (finite differences are used)."""
    out[:, :] = 0.0


for _placeholder in (MISSING_JAC, MISSING_EVENT_GRAD, MISSING_RESET_JAC):
    compile_kernel(_placeholder)        # every model without derivatives passes them
