"""The terminal sliding law's arithmetic (Eqs. 5–12; the classes: :mod:`scara_pin.control.terminal_sliding`).

With the tracking error q̃ = q − q_d, the odd-ratio power φ(x) = sign(x)|x|^p (its C¹ band
a x + b x|x| inside |x| < ε) and s = q̇ − q̇r:

    q̇r = q̇_d − α q̃ − Λ φ(q̃),     q̈r = q̈_d − α q̃̇ − Λ φ'(q̃) q̃̇        (:func:`surface`, φ: :func:`power`)
    τ   = Y (θ − ρ Y_cᵀs / max(‖Y_cᵀs‖, δ)) − K sig(s)^r − K_l s          (:func:`robust_model`,
                                                                          :func:`reaching`, :func:`torque`)

with Y = Y(q, q̇, q̇r, q̈r) the executor's regressor (n, m), Y_c its robust columns (``mask``
1 on them, 0 elsewhere), θ the nominal parameters θ0 (or the adaptive law's estimate θ̂).
Each function is generic in n and m and exists compiled twice (:mod:`._jit`): the single-run
:class:`~scara_pin.control.terminal_sliding.TerminalSlidingController` calls ``*_exact``, the
batch kernel inlines the others.
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import math

from ._jit import exact, inline


def _power(x, p, eps, band_a, band_b):
    """(φ(x), φ'(x)) for one error x [rad | m]: sign(x)|x|^p, the band a x + b x|x| inside |x| < ε.

    p = 1 is the linear law (φ = x); outside the band φ'(0) = ∞ (ε = 0).
    """
    if p == 1.0:
        return x, 1.0
    ax = abs(x)
    if ax < eps:
        return band_a * x + band_b * x * ax, band_a + 2.0 * band_b * ax
    power = ax**p
    phi = power if x > 0 else (-power if x < 0 else 0.0)
    return phi, (p * ax ** (p - 1.0) if ax > 0 else math.inf)


def _powers(x, p, eps, band_a, band_b, phi, dphi):
    """φ, φ' of every entry of the 1-D ``x`` into ``phi``, ``dphi`` (:func:`_power`)."""
    for j in range(x.shape[0]):
        phi[j], dphi[j] = power(x[j], p, eps, band_a, band_b)


def _surface(e, v, vd, ad, alpha, lam, p, eps, band_a, band_b, s, v_r, a_r):
    """s, q̇r, q̈r (each (n,), written) from q̃ = q − q_d ``e`` and q̇, the reference's q̇_d, q̈_d.

    α, Λ diagonal as (n,) [1/s, 1/s · rad^(1−p)]; p the surface's exponent; the band of
    half-width ε [rad | m] with its coefficients (a, b); ε = 0 gives φ'(0) = ∞, and at
    q̃_i = 0 with q̃̇_i = 0 the term φ' q̃̇ is taken as 0 (the manifold q̃_i ≡ 0).
    """
    for j in range(e.shape[0]):
        ej = e[j]
        ed = v[j] - vd[j]
        phi, dphi = power(ej, p, eps, band_a, band_b)
        v_r[j] = vd[j] - alpha[j] * ej - lam[j] * phi
        term = 0.0 if (ej == 0 and ed == 0) else dphi * ed
        a_r[j] = ad[j] - alpha[j] * ed - lam[j] * term
        s[j] = v[j] - v_r[j]


def _robust_model(y, theta, s, mask, rho, layer, yts, out):
    """Out = Y (θ − ρ Y_cᵀs / max(‖Y_cᵀs‖, δ)), (n,); ``yts`` (m,) gets Y_cᵀs (the mask applied).

    ρ = 0, or a zero denominator, leaves Y θ. Sums in a fixed order (over the joints, then
    the parameters), so a plant's bits do not depend on the batch around it.
    """
    n, m = y.shape
    norm2 = 0.0
    for c in range(m):
        acc = 0.0
        for i in range(n):
            acc += s[i] * y[i, c]
        yts[c] = acc * mask[c]
        norm2 += yts[c] * yts[c]
    denom = max(math.sqrt(norm2), layer)
    scale = rho / denom if (rho > 0 and denom > 0) else 0.0
    for i in range(n):
        acc = 0.0
        for c in range(m):
            acc += y[i, c] * (theta[c] - yts[c] * scale)
        out[i] = acc


def _reaching(s, r, out):
    """Out = sig(s)^r = sign(s)|s|^r, (n,): the reaching term before its gain K."""
    for i in range(s.shape[0]):
        si = s[i]
        mag = abs(si) if r == 1.0 else abs(si) ** r
        out[i] = mag if si > 0 else (-mag if si < 0 else 0.0)


def _torque(y, theta, s, mask, rho, layer, r, kd, kl, linear, yts, tau):
    """τ = Y (θ − ρ …) − K sig(s)^r − K_l s for diagonal K, K_l given as (n,) (module docstring).

    Calls the inline compilation of :func:`_robust_model`, whose IR numba inlines here under
    this function's own options (either compilation's).
    """
    robust_model(y, theta, s, mask, rho, layer, yts, tau)
    for i in range(s.shape[0]):
        si = s[i]
        mag = abs(si) if r == 1.0 else abs(si) ** r
        tau[i] = tau[i] - kd[i] * (mag if si > 0 else (-mag if si < 0 else 0.0))
        if linear:
            tau[i] -= kl[i] * si


power = inline(_power)
powers_exact = exact(_powers)
surface, surface_exact = inline(_surface), exact(_surface)
robust_model, robust_model_exact = inline(_robust_model), exact(_robust_model)
reaching, reaching_exact = inline(_reaching), exact(_reaching)
torque, torque_exact = inline(_torque), exact(_torque)
