"""Reference-count-free array views for the integrator's inner loop.

Every time compiled numba code binds an array to a new name or passes it to a function it
updates the array's reference count with an atomic instruction. In the integrator's step
loop those updates cost more than the arithmetic. :func:`borrowed` returns a view of an
array that carries no reference-count record (its ``meminfo`` is null), so binding and
passing it is free.

The caller must keep the original array alive for as long as the view is used (the
integrator passes the originals to :func:`keep_alive` at its end).
"""

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["borrowed", "keep_alive"]


@intrinsic
def borrowed(typingctx, arr):
    """A view of ``arr`` without a reference-count record (see the module docstring)."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        src = context.make_array(aryty)(context, builder, args[0])
        view = context.make_array(aryty)(context, builder)
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        view.nitems = src.nitems
        view.itemsize = src.itemsize
        view.data = src.data
        view.shape = src.shape
        view.strides = src.strides
        return view._getvalue()

    return arr(arr), codegen


@njit(cache=True)
def keep_alive(*arrays):
    """Does nothing; calling it keeps its arguments alive up to this point."""
    return len(arrays)
