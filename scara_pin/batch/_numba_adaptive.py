"""The adaptive TSM's update in the compiled engine (imports numba: load through :mod:`scara_pin.batch.numba_engine`).

One plant's tick of :class:`~scara_pin.batch.adaptive.BatchedAdaptiveSliding` in
``_numba_kernels.run`` (``law == 3``): the kernel calls ``tsm_torque`` with the plant's θ̂ in
place of θ0 (the TSM's one compiled code path), then :func:`adapt` advances θ̂ in place,

    θ̂_{k+1} = clip(θ̂_k − T Γ Y_kᵀ s_k, θ_min, θ_max)        (Γ diagonal)

from that tick's Y (4, 11) and s (4,). This module imports nothing from ``_numba_kernels``, which
imports it. Numba's disk cache of ``run`` is keyed on the content (sha256) of
``_numba_kernels.py`` alone; :func:`scara_pin.batch.numba_engine.refresh_cache` flushes it when
this file (or any ``_numba_*.py``) has changed since it was compiled.
"""

# ruff: noqa: ANN001, ANN202  (numba kernels: numba types the arguments at the call)
from __future__ import annotations

import numba as nb

from ._numba_options import JIT


@nb.njit(inline="always", **JIT)
def adapt(s, y, adaptation, theta_hat):
    """θ̂ ← clip(θ̂ − step ∘ (Yᵀ s), lower, upper) in place; ``adaptation`` = (step, lower, upper), each (11,)."""
    step, lower, upper = adaptation
    for c in range(theta_hat.shape[0]):
        acc = 0.0
        for i in range(4):
            acc += s[i] * y[i, c]
        theta_hat[c] = min(max(theta_hat[c] - step[c] * acc, lower[c]), upper[c])
