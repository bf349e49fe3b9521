"""Borrowed array views for the compiled stepping loops.

numba counts the references to an array with atomic increments and decrements (NRT). Where an
inlined kernel with branches receives an array, the counts it cannot prove redundant stay in
the loop: with ball inertia, about a hundred atomic operations per RK4 step, a quarter of the
stepping loop's time. A borrowed view is the same memory without a count (its meminfo is
NULL, which the runtime's increments and decrements skip).

A borrowed view is valid only while its owner lives: take it of a compiled function's argument
(its caller holds the array for the call) and never return or store it.
"""
from __future__ import annotations

from typing import Any, Callable, cast

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _view(context, builder, arr_type, view_type, value, shape, strides):
    """A view of type ``view_type`` of the array ``value`` (of ``arr_type``) without a count."""
    src = context.make_array(arr_type)(context, builder, value=value)
    view = context.make_array(view_type)(context, builder)
    view.meminfo = cgutils.get_null_value(view.meminfo.type)
    view.parent = cgutils.get_null_value(view.parent.type)
    view.nitems = src.nitems
    view.itemsize = src.itemsize
    view.data = src.data
    view.shape = src.shape if shape is None else shape(src)
    view.strides = src.strides if strides is None else strides(src)
    return view._getvalue()


@intrinsic
def _borrowed(typingctx, arr):
    """``arr``'s data, shape and strides in a view without a reference count (see the module
    docstring)."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        return _view(context, builder, arr, arr, args[0], None, None)

    return arr(arr), codegen


@intrinsic
def _borrowed_flat(typingctx, arr):
    """The C-contiguous ``arr`` as a borrowed one-dimensional view of all its elements:
    ``arr.reshape(arr.size)`` without the run-time reshape call and without a count."""
    if not isinstance(arr, types.Array) or arr.layout != "C":
        return None
    flat = arr.copy(ndim=1, layout="C")  # its dtype, read-only and aligned flags kept

    def codegen(context, builder, signature, args):
        def shape(src):
            return cgutils.pack_array(builder, [src.nitems])

        def strides(src):
            return cgutils.pack_array(builder, [src.itemsize])

        return _view(context, builder, arr, flat, args[0], shape, strides)

    return flat(arr), codegen


#: ``borrowed(arr)`` and ``borrowed_flat(arr)`` as compiled code calls them (an intrinsic's
#: Python signature holds numba's typing context first)
borrowed = cast(Callable[[Any], Any], _borrowed)
borrowed_flat = cast(Callable[[Any], Any], _borrowed_flat)
