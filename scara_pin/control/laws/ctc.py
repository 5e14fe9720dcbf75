"""Computed torque control's arithmetic (the paper's ref. [4]; the class: :mod:`scara_pin.control.computed_torque`).

    a = q̈_d + K_v (q̇_d − q̇) + K_p e + K_i ∫ e dt,     τ = M̂(q) a + Ĉ(q, q̇) q̇ + Ĝ(q)

with e = q_d − q; :func:`command` gives a and advances the integral (the law's state); the
executor turns a into τ through its model (one RNEA call for a single run, the closed form in
the batch kernel). Gains as (n, n) matrices; ``diagonal`` (every gain diagonal) takes only
their diagonals, so that a diagonal law's a is, bit for bit, q̈_d + k_v (q̇_d − q̇) + k_p e.
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

from ._jit import exact, inline


def _command(e, v, vd, ad, kp, kv, ki, integral, dt, integrates, diagonal, out):
    """A (n,) into ``out`` from e = q_d − q, q̇ and the reference; ∫ e dt advanced by ``dt`` when ``integrates``."""
    n = e.shape[0]
    if integrates:
        for j in range(n):
            integral[j] = integral[j] + e[j] * dt
    for i in range(n):
        if diagonal:
            a = ad[i] + kv[i, i] * (vd[i] - v[i]) + kp[i, i] * e[i]
            if integrates:
                a = a + ki[i, i] * integral[i]
        else:
            damp = 0.0
            spring = 0.0
            for j in range(n):
                damp += kv[i, j] * (vd[j] - v[j])
                spring += kp[i, j] * e[j]
            a = ad[i] + damp + spring
            if integrates:
                acc = 0.0
                for j in range(n):
                    acc += ki[i, j] * integral[j]
                a = a + acc
        out[i] = a


command, command_exact = inline(_command), exact(_command)
