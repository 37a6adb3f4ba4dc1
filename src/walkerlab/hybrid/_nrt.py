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


def _borrowed_view(context, builder, aryty, value):
    """The view of array ``value`` (numba type ``aryty``) with a null ``meminfo``."""
    src = context.make_array(aryty)(context, builder, value)
    view = context.make_array(aryty)(context, builder)
    view.meminfo = cgutils.get_null_value(view.meminfo.type)
    view.parent = cgutils.get_null_value(view.parent.type)
    view.nitems = src.nitems
    view.itemsize = src.itemsize
    view.data = src.data
    view.shape = src.shape
    view.strides = src.strides
    return view._getvalue()


@intrinsic
def borrowed(typingctx, arr):
    """A view of ``arr`` without a reference-count record (see the module docstring); of a
    tuple of arrays (e.g. a namedtuple), the tuple of such views."""
    if isinstance(arr, types.Array):
        def codegen(context, builder, signature, args):
            return _borrowed_view(context, builder, signature.args[0], args[0])
    elif isinstance(arr, types.BaseTuple) and all(isinstance(t, types.Array) for t in arr):
        def codegen(context, builder, signature, args):
            views = args[0]
            for k, aryty in enumerate(signature.args[0]):
                item = builder.extract_value(args[0], k)
                views = builder.insert_value(
                    views, _borrowed_view(context, builder, aryty, item), k)
            return views
    else:
        return None
    return arr(arr), codegen


@njit(cache=True)
def keep_alive(*arrays):
    """Does nothing; calling it keeps its arguments alive up to this point."""
    return len(arrays)
