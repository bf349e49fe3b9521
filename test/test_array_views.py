"""The stepping loops' borrowed array views (``model.array_views``) against numpy's own views:
the same elements in the same places, writes seen by the owner, and no other layout taken."""
import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from rotor_bearing_sim.model.array_views import borrowed, borrowed_flat


@njit
def _copy_through_views(a, out_flat, out_same):
    """Every element of ``a`` read through each view, then one written through each."""
    flat = borrowed_flat(a)
    same = borrowed(a)
    for i in range(flat.shape[0]):
        out_flat[i] = flat[i]
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            for k in range(a.shape[2]):
                out_same[i, j, k] = same[i, j, k]
    flat[flat.shape[0] - 1] = -1.0
    same[0, 0, 0] = -2.0
    return flat.shape[0], flat.strides[0], same.shape, same.strides


def test_views_hold_the_arrays_elements_where_numpy_does():
    a = np.random.default_rng(5).normal(size=(2, 7, 13))
    expected = a.copy()
    out_flat = np.empty(a.size)
    out_same = np.empty_like(a)
    size, stride, shape, strides = _copy_through_views(a, out_flat, out_same)
    np.testing.assert_array_equal(out_flat, expected.reshape(expected.size))
    np.testing.assert_array_equal(out_same, expected)
    assert (size, stride) == (a.size, a.itemsize)
    assert (shape, strides) == (a.shape, a.strides)
    assert a[-1, -1, -1] == -1.0 and a[0, 0, 0] == -2.0  # the owner sees the views' writes


def test_a_flat_view_of_a_strided_array_is_refused_at_compile_time():
    strided = np.zeros((3, 4, 2))[:, :, 0]
    with pytest.raises(TypingError):
        _copy_through_views(strided[None], np.empty(12), np.empty((1, 3, 4)))
