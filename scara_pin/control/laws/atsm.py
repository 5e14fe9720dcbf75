"""The adaptive TSM's parameter update (the class in :mod:`scara_pin.control.adaptive_sliding`).

    θ̂_{k+1} = clip(θ̂_k − T Γ Y_kᵀ s_k, θ_min, θ_max)        (Γ diagonal)

after the TSM's torque on θ̂_k (:mod:`.tsm`), from that tick's Y (n, m) and s (n,).
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

from ._jit import exact, inline


def _adapt(s, y, step, lower, upper, theta_hat):
    """θ̂ ← clip(θ̂ − step ∘ (Yᵀ s), lower, upper) in place; step = T diag Γ, each (m,)."""
    n, m = y.shape
    for c in range(m):
        acc = 0.0
        for i in range(n):
            acc += s[i] * y[i, c]
        theta_hat[c] = min(max(theta_hat[c] - step[c] * acc, lower[c]), upper[c])


adapt, adapt_exact = inline(_adapt), exact(_adapt)
