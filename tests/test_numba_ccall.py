"""The compiled engine's call of a C function by address (``_numba_ccall``) and the implicit step's C function."""

from __future__ import annotations

import numpy as np
import pytest

nb = pytest.importorskip("numba")

from numba import types  # noqa: E402
from numba.core.errors import TypingError  # noqa: E402

from scara_pin.batch import _numba_implicit_c  # noqa: E402
from scara_pin.batch._numba_ccall import call_c  # noqa: E402
from scara_pin.control.laws.implicit import workspace, workspace_shapes  # noqa: E402

_P = types.CPointer(types.float64)


@nb.cfunc(types.int64(_P, types.float64, types.int64, types.int64, _P))
def _axpy(px, a, n, flag, py):
    x, y = nb.carray(px, n), nb.carray(py, n)
    for i in range(n):
        y[i] += a * x[i]
    return flag * 10 + n


@nb.njit
def _through(address, x, a, flag, y):
    return call_c(address, (x, a, x.shape[0], flag, y))


def test_call_c_passes_arrays_by_pointer_and_scalars_by_value() -> None:
    rng = np.random.default_rng(3)
    x, y = rng.normal(size=7), rng.normal(size=7)
    expected = y + 2.5 * x
    assert _through(_axpy.address, x, 2.5, True, y) == 17  # the bool as int64 1, the int as int64
    np.testing.assert_array_equal(y, expected)  # written in place, through the data pointer
    assert _through(_axpy.address, x, 0.0, False, y) == 7


def test_call_c_refuses_a_strided_array_and_other_types() -> None:
    x = np.zeros(8)
    with pytest.raises(TypingError, match="C-contiguous"):
        _through(_axpy.address, x[::2], 1.0, True, np.zeros(4))

    @nb.njit
    def with_a_tuple(address):
        return call_c(address, ((1.0, 2.0),))

    with pytest.raises(TypingError, match="cannot pass"):
        with_a_tuple(_axpy.address)


def test_the_c_functions_workspace_has_the_kernels_shapes() -> None:
    work = workspace(4, 11)  # what the kernel allocates a plant
    assert tuple(w.shape for w in work) == workspace_shapes(4, 11)
    c_side = (_numba_implicit_c._S0, _numba_implicit_c._S1, _numba_implicit_c._S2, _numba_implicit_c._S3)
    assert c_side + (_numba_implicit_c._S4,) == workspace_shapes(4, 11)  # what the C function rebuilds
    assert tuple(w.shape for w in workspace(6, 20)) == ((24, 6), (14, 6, 6), (20,), (2, 6, 20), (12,))
    assert [w.dtype for w in work] == [np.float64] * 4 + [np.int64]
