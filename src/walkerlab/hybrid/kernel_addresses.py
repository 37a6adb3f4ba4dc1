"""The integrator core called with a model's kernels passed as machine addresses.

A jitted function that takes first-class functions has numba convert each of them in Python
on every call: for each of a model's nine kernels it looks up the compiled code and asks for
its two entry addresses, about half the fixed cost of an ``integrate`` call. Those addresses
never change once a kernel is compiled, so they are worked out once per model
(:func:`addresses_of`), and :func:`integrate_core_by_address` (compiled once, cached) takes
them as one ``int64`` array, rebuilds the function values in machine code and calls
:func:`walkerlab.hybrid.engine.loop.integrate_core` with them — through its address as
well, so this module's compiled code is a small trampoline that does not contain a second
copy of the integrator: the same machine code on the same arguments, so the results are
bit-identical.

Caveat: an address is only valid while its kernel lives. :class:`KernelAddresses` therefore
holds the kernels it was made from, and :func:`addresses_of` keeps one per model, for as long
as the model lives.
"""

from __future__ import annotations

import weakref

import numba as nb
import numpy as np
from numba import types
from numba.core import cgutils
from numba.experimental.function_type import _get_jit_address, _get_wrapper_address
from numba.extending import intrinsic

from .engine import integrate_core

__all__ = ["KERNEL_TYPES", "KernelAddresses", "addresses_of", "integrate_core_by_address"]

#: the numba function types of ``integrate_core``'s nine kernel arguments, in order
KERNEL_TYPES = tuple(integrate_core.nopython_signatures[0].args[:9])
_K0, _K1, _K2, _K3, _K4, _K5, _K6, _K7, _K8 = KERNEL_TYPES


@intrinsic
def _function_value(typingctx, function_type, c_addr, py_addr, jit_addr):
    """A first-class function value of type ``function_type`` made from its three addresses
    (the C wrapper's, the Python object's and the numba entry's: numba's function model)."""
    fntype = function_type.instance_type
    sig = fntype(function_type, types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):
        value = cgutils.create_struct_proxy(fntype)(context, builder)
        voidptr = context.get_value_type(types.voidptr)
        value.c_addr = builder.inttoptr(args[1], voidptr)
        value.py_addr = builder.inttoptr(args[2], voidptr)
        value.jit_addr = builder.inttoptr(args[3], voidptr)
        return value._getvalue()

    return sig, codegen


_CORE_SIGNATURE = integrate_core.nopython_signatures[0]
#: ``integrate_core``'s own type as a first-class function: it is called through its address
#: too, so that this module's machine code does not include (and load) a second copy of it
_CORE_TYPE = types.FunctionType(_CORE_SIGNATURE)


@nb.njit(_CORE_SIGNATURE.return_type(types.int64[:, ::1], *_CORE_SIGNATURE.args[9:]),
         cache=True)
def integrate_core_by_address(ad, caps, A, B, C, E, E3, D, ip, x0, s0, p, S0, fopts, iopts,
                              directions, terminal, sp_idx, t_eval, blank_until, armed0):
    """``integrate_core`` with its nine kernels given by :class:`KernelAddresses` (``ad``,
    shape (10, 3): the kernels, then ``integrate_core`` itself); the other arguments are
    ``integrate_core``'s, in its order."""
    integrate_core = _function_value(_CORE_TYPE, ad[9, 0], ad[9, 1], ad[9, 2])
    return integrate_core(
        _function_value(_K0, ad[0, 0], ad[0, 1], ad[0, 2]),
        _function_value(_K1, ad[1, 0], ad[1, 1], ad[1, 2]),
        _function_value(_K2, ad[2, 0], ad[2, 1], ad[2, 2]),
        _function_value(_K3, ad[3, 0], ad[3, 1], ad[3, 2]),
        _function_value(_K4, ad[4, 0], ad[4, 1], ad[4, 2]),
        _function_value(_K5, ad[5, 0], ad[5, 1], ad[5, 2]),
        _function_value(_K6, ad[6, 0], ad[6, 1], ad[6, 2]),
        _function_value(_K7, ad[7, 0], ad[7, 1], ad[7, 2]),
        _function_value(_K8, ad[8, 0], ad[8, 1], ad[8, 2]),
        caps, A, B, C, E, E3, D, ip, x0, s0, p, S0, fopts, iopts, directions, terminal,
        sp_idx, t_eval, blank_until, armed0)


def _core_addresses() -> tuple:
    """``integrate_core``'s row of the address array: no C wrapper (it is only called
    through its numba entry), the dispatcher, the entry of its one compiled signature."""
    return (0, id(integrate_core), _get_jit_address(integrate_core, _CORE_SIGNATURE))


class KernelAddresses:
    """The addresses of nine kernels in ``integrate_core``'s order, and of ``integrate_core``
    itself (``array``, int64, shape (10, 3): C wrapper, Python object, numba entry), holding
    the kernels so that the addresses stay valid (``integrate_core`` lives with its module).
    Making it compiles any kernel not yet compiled for its signature.

    Raises
    ------
    ValueError
        Not nine kernels.
    TypeError
        A kernel that numba cannot compile to its signature.
    """

    __slots__ = ("kernels", "array")

    def __init__(self, kernels):
        kernels = tuple(kernels)
        if len(kernels) != len(KERNEL_TYPES):
            raise ValueError(f"integrate_core takes {len(KERNEL_TYPES)} kernels, "
                             f"got {len(kernels)}")
        array = np.zeros((len(kernels) + 1, 3), dtype=np.int64)
        for row, (kernel, ftype) in enumerate(zip(kernels, KERNEL_TYPES)):
            sig = ftype.signature
            array[row] = (_get_wrapper_address(kernel, sig), id(kernel),
                          _get_jit_address(kernel, sig))
        array[-1] = _core_addresses()
        self.kernels = kernels
        self.array = array

    def matches(self, kernels) -> bool:
        """Whether these addresses are those of ``kernels`` (the same objects)."""
        # tuple equality compares identity first, and numba dispatchers compare by identity
        return tuple(kernels) == self.kernels


_BY_OWNER = weakref.WeakKeyDictionary()


def addresses_of(owner, kernels) -> np.ndarray:
    """The address array of ``kernels``, remembered for ``owner`` (a model: the entry lives
    as long as it does) and worked out anew if its kernels were replaced."""
    entry = _BY_OWNER.get(owner)
    if entry is None or not entry.matches(kernels):
        entry = _BY_OWNER[owner] = KernelAddresses(kernels)
    return entry.array
