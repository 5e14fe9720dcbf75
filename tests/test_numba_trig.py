"""The compiled engine's sine and cosine (``_numba_kernels.sincos`` and its vectorised ``sincos_many``).

The batched simulator's kinematics and dynamics take sin and cos from one argument reduction
and two Taylor polynomials instead of libm (docs/batched.md); the fine samples' angles go
through ``sincos_many``, the same arithmetic in a loop without branches that LLVM vectorises.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("numba")
from scara_pin.batch import _numba_kernels as kernels  # noqa: E402  (after the skip: numba is an extra)

#: One ulp on [0.5, 1): the largest error allowed against libm (the polynomials' truncation is
#: below 3e-18, docs/batched.md; the rest is the rounding of the last operations).
ULP_HALF_TO_ONE = 2.0**-53


def angles(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    quarter = math.pi / 4
    edges = [0.0, -0.0, quarter, -quarter, 3 * quarter, -3 * quarter, 1e5 - 1e-9, -1e5 + 1e-9, 1e5, 1e6, -3e7]
    return np.concatenate([rng.uniform(-10.0, 10.0, 5000), rng.uniform(-1e5, 1e5, 1000), edges])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sin_and_cos_are_within_an_ulp_of_libm(seed) -> None:
    x = angles(seed)
    s, c = np.empty_like(x), np.empty_like(x)
    kernels.sincos_many(x, s, c, x.size)
    assert np.abs(s - np.sin(x)).max() <= ULP_HALF_TO_ONE
    assert np.abs(c - np.cos(x)).max() <= ULP_HALF_TO_ONE
    one = np.array([kernels.sincos(v) for v in x[::7]])
    assert np.abs(one[:, 0] - np.sin(x[::7])).max() <= ULP_HALF_TO_ONE
    assert np.abs(one[:, 1] - np.cos(x[::7])).max() <= ULP_HALF_TO_ONE


def test_the_vectorised_loop_gives_the_scalar_function_s_bits() -> None:
    x = angles(3)
    s, c = np.empty_like(x), np.empty_like(x)
    kernels.sincos_many(x, s, c, x.size)
    one = np.array([kernels.sincos(v) for v in x])
    np.testing.assert_array_equal(s, one[:, 0])
    np.testing.assert_array_equal(c, one[:, 1])


def test_only_the_first_n_are_written_and_non_finite_angles_give_nan() -> None:
    x = np.array([np.nan, np.inf, -np.inf, 0.5, 0.25])
    s, c = np.full(5, 7.0), np.full(5, 7.0)
    kernels.sincos_many(x, s, c, 4)
    assert np.isnan(s[:3]).all() and np.isnan(c[:3]).all()
    assert (s[3], c[3]) == kernels.sincos(0.5)
    assert s[4] == 7.0 and c[4] == 7.0
