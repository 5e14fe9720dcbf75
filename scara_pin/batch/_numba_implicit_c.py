"""The implicit TSM's step as a C function (a numba ``cfunc``) that the compiled kernel calls by address.

Importing this module compiles :func:`implicit_c` (with :func:`~scara_pin.control.laws.implicit.implicit_torque`
and every function it calls), or loads it from numba's disk cache: load it through
:func:`scara_pin.batch.numba_engine.implicit_address`. Why a C function: the kernel
(``_numba_kernels.run``) then holds only its address, a run-time integer, and compiles without
the implicit step; a cold study compiles the two at once on two workers (docs/batched.md,
"Compile time").
"""

# ruff: noqa: ANN001, ANN202, PLR0913  (numba kernels: numba types the arguments at the call)
from __future__ import annotations

import numba as nb
from numba import types

from ..control.laws.implicit import implicit_torque, workspace_shapes
from ._numba_options import JIT

_F, _P, _I = types.float64, types.CPointer(types.float64), types.int64
#: (M̂'s 7 entries, s_k, Y, T K, T K_l, the robust columns' mask, T, r, T ρ, tolerance,
#: iteration budget, K_l ≠ 0, τ, the workspace's 5 arrays) → 1 (converged) or 0. Arrays by their
#: data pointers, C order, the shapes of :func:`implicit_torque`'s arguments.
SIGNATURE = types.int64(*(_F,) * 7, *(_P,) * 5, *(_F,) * 4, _I, _I, *(_P,) * 5, types.CPointer(types.int64))
_S0, _S1, _S2, _S3, _S4 = workspace_shapes(4, 11)


@nb.cfunc(SIGNATURE, **JIT)
def implicit_c(
    m11,
    m12,
    m13,
    m22,
    m23,
    m33,
    m44,
    ps,
    py,
    ptk,
    ptkl,
    pmask,
    dt,
    r,
    trho,
    tol,
    iters,
    has_kl,
    ptau,
    w0,
    w1,
    w2,
    w3,
    w4,
):
    """:func:`implicit_torque` on arrays given by pointer: τ += M̂ (σ − s_k)/T; 1 if the step converged.

    The SCARA's 4 joints and 11 parameters as literals: numba specialises the step for them.
    """
    params = (nb.carray(ptk, 4), nb.carray(ptkl, (4, 4)), nb.carray(pmask, 11), dt, r, trho, tol, iters, has_kl != 0)
    work = (nb.carray(w0, _S0), nb.carray(w1, _S1), nb.carray(w2, _S2), nb.carray(w3, _S3), nb.carray(w4, _S4))
    m = work[1][10]  # M̂ from its entries (block diagonal: joints 1-3 and joint 4)
    m[0, 0], m[0, 1], m[0, 2], m[0, 3] = m11, m12, m13, 0.0
    m[1, 0], m[1, 1], m[1, 2], m[1, 3] = m12, m22, m23, 0.0
    m[2, 0], m[2, 1], m[2, 2], m[2, 3] = m13, m23, m33, 0.0
    m[3, 0], m[3, 1], m[3, 2], m[3, 3] = 0.0, 0.0, 0.0, m44
    ok, _, _, _ = implicit_torque(m, nb.carray(ps, 4), nb.carray(py, (4, 11)), params, nb.carray(ptau, 4), work, 4, 11)
    return 1 if ok else 0
