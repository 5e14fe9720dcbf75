"""The compiled kernels of :mod:`scara_pin.batch.numba_engine` (imports numba: load it through that module).

Module-level functions, so that numba caches their machine code on disk (``cache=True``,
beside this file in ``__pycache__``): the first run after an install or a change of this file
compiles (tens of seconds, docs/batched.md), later processes load it.
"""

# ruff: noqa: ANN001, ANN202  (numba kernels: numba types the arguments at the call)
from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction

import numba as nb
import numpy as np

from ..control.laws import atsm, ctc, tsm
from ..control.laws.implicit import workspace as implicit_workspace
from ..model.friction import VELOCITY_SCALE
from ..model.parameters import D2, D3, GRAVITY
from ._numba_ccall import call_c
from ._numba_options import JIT

d2, d3, g, inv_vs = D2, D3, GRAVITY, 1.0 / VELOCITY_SCALE

# π/2 to 60 digits, split as C1 + C2 + C3 with C1, C2 of 33 significant bits: k·C1 and k·C2 are
# exact for |k| < 2^20, so the reduced argument r = x − k π/2 is accurate to an ulp of r.
_HALF_PI = Fraction(Decimal("1.57079632679489661923132169163975144209858469968755291048747"))
_C1 = round(_HALF_PI * 2**32) / 2**32
_C2 = round((_HALF_PI - Fraction(_C1)) * 2**65) / 2**65
_C3 = float(_HALF_PI - Fraction(_C1) - Fraction(_C2))
_TWO_OVER_PI = float(1 / _HALF_PI)
#: Beyond this |x| [rad] (and for a non-finite x) :func:`sincos` calls libm.
_REDUCTION_LIMIT = 1e5
# Taylor coefficients (−1)^n / (2n + 1)! and (−1)^n / (2n)!: on |r| ≤ π/4 the first omitted
# terms, r^19/19! and r^18/18!, are below 1e-19 and 3e-18 (under half an ulp of the result).
_SIN = tuple((-1.0) ** n / math.factorial(2 * n + 1) for n in range(9))
_COS = tuple((-1.0) ** n / math.factorial(2 * n) for n in range(9))
S1, S2, S3, S4, S5, S6, S7, S8 = _SIN[1:]
K1, K2, K3, K4, K5, K6, K7, K8 = _COS[1:]


@nb.njit(inline="always", **JIT)
def _reduced(x):
    """(sin r, cos r, k mod 4) for x = r + k π/2, |r| ≤ π/4, by the two polynomials (|x| < 1e5)."""
    k = np.rint(x * _TWO_OVER_PI)
    r = ((x - k * _C1) - k * _C2) - k * _C3
    z = r * r
    s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * (S6 + z * (S7 + z * S8)))))))
    c = 1.0 + z * (K1 + z * (K2 + z * (K3 + z * (K4 + z * (K5 + z * (K6 + z * (K7 + z * K8)))))))
    return s, c, int(k) & 3


@nb.njit(inline="always", **JIT)
def sincos(x):
    """(sin x, cos x) from one reduction to [−π/4, π/4] and two Taylor polynomials (≈ 1 ulp)."""
    if not abs(x) < _REDUCTION_LIMIT:
        return math.sin(x), math.cos(x)
    s, c, quadrant = _reduced(x)
    if quadrant == 0:
        return s, c
    if quadrant == 1:
        return c, -s
    if quadrant == 2:
        return -s, -c
    return -c, s


@nb.njit(inline="always", **JIT)
def sincos_many(x, s, c, n):
    """s[i], c[i] = :func:`sincos` (x[i]) for i < n, the same arithmetic in a loop LLVM vectorizes.

    The loop body has no branch (the quadrant's signs and swap are selects, an argument beyond
    the reduction's range is reduced as 0); a second pass gives those arguments libm's values.
    """
    for i in range(n):
        xi = x[i]
        xr = xi if abs(xi) < _REDUCTION_LIMIT else 0.0
        sp, cp, quadrant = _reduced(xr)
        odd = (quadrant & 1) == 1
        a = cp if odd else sp
        b = sp if odd else cp
        s[i] = -a if (quadrant & 2) == 2 else a
        c[i] = -b if ((quadrant + 1) & 2) == 2 else b
    for i in range(n):
        if not abs(x[i]) < _REDUCTION_LIMIT:
            s[i], c[i] = math.sin(x[i]), math.cos(x[i])


@nb.njit(inline="always", **JIT)
def inverse(q, v, th, out):  # out = C q̇ + G; returns M's entries (batch.dynamics)
    s2, c2 = sincos(q[1])
    s3, c3 = sincos(q[2])
    c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
    mx2, mx3, my2, my3 = th[3], th[4], th[5], th[6]
    a2 = d2 * (c2 * mx2 - s2 * my2)
    a23 = d2 * (c23 * mx3 - s23 * my3)
    a3 = d3 * (c3 * mx3 - s3 * my3)
    b2 = d2 * (s2 * mx2 + c2 * my2)
    b23 = d2 * (s23 * mx3 + c23 * my3)
    b3 = d3 * (s3 * mx3 + c3 * my3)
    zz23 = th[1] + th[2]
    m13 = th[2] + a23 + a3
    m12 = zz23 + a2 + a23 + 2.0 * a3
    m11 = th[0] + zz23 + 2.0 * (a2 + a23 + a3)
    m22 = zz23 + 2.0 * a3 + th[7]
    m23 = th[2] + a3
    m33 = th[2] + th[8]
    m44 = th[9] + th[10]
    w1 = v[0]
    w12 = w1 + v[1]
    p1, p2 = w1 * w1, w12 * w12
    w123 = w12 + v[2]
    p3 = w123 * w123
    w = p3 - p2
    out[0] = -(p2 - p1) * b2 - (p3 - p1) * b23 - w * b3
    out[1] = p1 * (b2 + b23) - w * b3
    out[2] = p1 * b23 + p2 * b3
    out[3] = g * th[10]
    return m11, m12, m13, m22, m23, m33, m44


@nb.njit(inline="always", **JIT)
def deriv(x, tau, th, fv, fc, frictionless, h, out):  # ẋ = (q̇, M⁻¹(τ − h − τ_f))
    m11, m12, m13, m22, m23, m33, m44 = inverse(x[:4], x[4:], th, h)
    for j in range(4):
        vj = x[4 + j]
        f = 0.0 if frictionless else fv[j] * vj + fc[j] * math.tanh(vj * inv_vs)
        applied = tau[j] if frictionless else tau[j] - f
        h[j] = applied - h[j]
        out[j] = vj
    r1, r2, r3 = h[0], h[1], h[2]
    c11 = m22 * m33 - m23 * m23
    c12 = m13 * m23 - m12 * m33
    c13 = m12 * m23 - m13 * m22
    c22 = m11 * m33 - m13 * m13
    c23 = m12 * m13 - m11 * m23
    c33 = m11 * m22 - m12 * m12
    inv_det = 1.0 / (m11 * c11 + m12 * c12 + m13 * c13)
    out[4] = (c11 * r1 + c12 * r2 + c13 * r3) * inv_det
    out[5] = (c12 * r1 + c22 * r2 + c23 * r3) * inv_det
    out[6] = (c13 * r1 + c23 * r2 + c33 * r3) * inv_det
    out[7] = h[3] / m44


@nb.njit(inline="always", **JIT)
def regressor_into(q, v, vr, ar, y):
    """Y(q, q̇, q̇r, q̈r) into y (4, 11), its non-zero entries (batch.dynamics.batch_regressor)."""
    s2, c2 = sincos(q[1])
    s3, c3 = sincos(q[2])
    c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
    w1, w2, w3, r1, r2, r3 = v[0], v[1], v[2], vr[0], vr[1], vr[2]
    a1, a2, a3, a4 = ar[0], ar[1], ar[2], ar[3]
    w12, r12, a12 = w1 + w2, r1 + r2, a1 + a2
    a123 = a12 + a3
    p1, p2, p3 = w1 * r1, w12 * r12, (w12 + w3) * (r12 + r3)
    e1, e2 = a1 + a123, a12 + a123
    u, w = p3 - p1, p3 - p2
    x2, y2 = d2 * (c23 * a1 + s23 * p1), d2 * (c23 * p1 - s23 * a1)
    x3, y3 = d3 * (c3 * e2 - s3 * w), d3 * (s3 * e2 + c3 * w)
    y[0, 0], y[0, 1], y[0, 2] = a1, a12, a123
    y[0, 3] = d2 * (c2 * (a1 + a12) - s2 * (p2 - p1))
    y[0, 4] = d2 * (c23 * e1 - s23 * u) + x3
    y[0, 5] = -d2 * (s2 * (a1 + a12) + c2 * (p2 - p1))
    y[0, 6] = -d2 * (s23 * e1 + c23 * u) - y3
    y[1, 1], y[1, 2] = a12, a123
    y[1, 3] = d2 * (c2 * a1 + s2 * p1)
    y[1, 4] = x2 + x3
    y[1, 5] = d2 * (c2 * p1 - s2 * a1)
    y[1, 6] = y2 - y3
    y[1, 7] = a2
    y[2, 2] = a123
    y[2, 4] = x2 + d3 * (c3 * a12 + s3 * p2)
    y[2, 6] = y2 + d3 * (c3 * p2 - s3 * a12)
    y[2, 8] = a3
    y[3, 9] = a4
    y[3, 10] = a4 + g


@nb.njit(inline="always", **JIT)
def tsm_torque(x, qd, vd, ad, arrays, scalars, y, s, v_r, a_r, yts, err, tau):
    """The explicit TSM into tau (4,): the law's own arithmetic (control.laws.tsm) on the closed form's Y."""
    lam, alpha, kd, kl, mask, th0 = arrays
    p, r, eps, band_a, band_b, rho, layer, linear = scalars
    for j in range(4):
        err[j] = x[j] - qd[j]  # q̃ = q − q_d
    tsm.surface(err, x[4:], vd, ad, alpha, lam, p, eps, band_a, band_b, s, v_r, a_r)
    regressor_into(x[:4], x[4:], v_r, a_r, y)
    tsm.torque(y, th0, s, mask, rho, layer, r, kd, kl, linear, yts, tau)


@nb.njit(parallel=True, **JIT)
def run(
    plants,
    x0,
    refs,
    fine,
    gains,
    geometry,
    spans,
    hermite,
    ints,
    dt,
    tsm,
    adaptation,
    options,
    cont_out,
    tick_out,
    joint_out,
    final_out,
    when_out,
    codes,
    theta_out,
    tau_out,
    last_out,
    implicit_address,
    accel,
    law_address,
):
    theta, fv_all, fc_all = plants
    qr, vr, ar = refs
    qf, xf = fine
    kp, kv, ki, th0, bound, lower, upper = gains
    bx, by, ta, tb, z0, kd2, kd3 = geometry
    fine_lo, fine_hi, tick_lo, tick_hi = spans
    idx, w00, w01, hw10, hw11 = hermite
    substeps, m, check_limits, frictionless, law, integrates, diagonal = ints
    tsm_arrays, tsm_scalars, implicit = tsm
    noise, limit, settle_tol, first, noisy = options
    lam, alpha, kd, kl, mask, _ = tsm_arrays
    law_params, law_state0 = accel  # an acceleration-form law's (k, 4) parameters and (ns, 4) initial state
    kp_rows, ns_rows = law_params.shape[0], law_state0.shape[0]
    _, itk, itkl, imask, idt, ir, itrho, itol, iterations, has_kl = implicit
    n, nw = qr.shape[0], fine_lo.shape[0]
    h = dt / substeps
    half_h, sixth_h = 0.5 * h, h / 6.0
    for b in nb.prange(theta.shape[1]):
        th, fv, fc = theta[:, b].copy(), fv_all[:, b].copy(), fc_all[:, b].copy()
        x = x0[:, b].copy()
        xs, kk, scratch, ks = np.empty(8), np.empty(8), np.empty(8), np.empty((3, 8))
        tau, acmd, xm, qe, integral = np.empty(4), np.empty(4), np.empty(8), np.empty(4), np.zeros(4)
        qj, angle, sn, cs = np.empty((m, 4)), np.empty(3 * m), np.empty(3 * m), np.empty(3 * m)
        last_above = -1
        y, yts = np.zeros((4, 11)), np.empty(11)
        sv, v_r, a_r = np.empty(4), np.empty(4), np.empty(4)
        th_hat = tsm_arrays[5].copy()  # θ0, and the ATSM's θ̂ from it
        nx, nf = np.empty((substeps + 1, 8)), np.empty((substeps + 1, 8))
        cont, tick, jmax = np.full(nw, -np.inf), np.full(nw, -np.inf), np.zeros(4)
        code, when, joint = 0, math.nan, -1
        w0, w1, w2, w3, w4 = implicit_workspace(4, 11)  # the plant's own (its last σ in w0[20])
        law_state, vm = law_state0.copy(), np.empty(4)
        for k in range(n):
            t = dt * k
            for j in range(4):
                if not abs(x[j] - qr[k, j]) <= bound[j]:
                    code, when, joint = 1, t, j
                    break
            if code:
                break
            for c in range(8):  # what the law measures
                xm[c] = x[c] + noise[b, k, c] if noisy else x[c]
            if (
                law != 0 and law != 4
            ):  # TSM on θ0, ATSM on θ̂ (then its update, control.laws.atsm), ITSM: one inlined copy
                arrays = (lam, alpha, kd, kl, mask, th_hat)
                tsm_torque(xm, qr[k], vr[k], ar[k], arrays, tsm_scalars, y, sv, v_r, a_r, yts, qe, tau)
                if law == 3:
                    atsm.adapt(sv, y, adaptation[0], adaptation[1], adaptation[2], th_hat)
                elif law == 2:  # ITSM: K = K_l = 0, ρ = 0 above left Y θ0 and s_k; then σ (_numba_implicit_c)
                    m11, m12, m13, m22, m23, m33, m44 = inverse(xm[:4], xm[4:], implicit[0], acmd)
                    step = (m11, m12, m13, m22, m23, m33, m44, sv, y, itk, itkl, imask, idt, ir, itrho, itol)
                    if call_c(implicit_address, step + (iterations, has_kl, tau, w0, w1, w2, w3, w4)) == 0:
                        code, when, joint = 5, t, -1
                        break
            else:  # CTC (inlined) or an acceleration-form law (its C step): a, then τ = M̂ a + Ĉ q̇ + Ĝ
                if law == 4:
                    for j in range(4):
                        qe[j] = xm[j] - qr[k, j]  # e = q − q_d
                        vm[j] = xm[4 + j]
                    step = (qe, vm, vr[k], ar[k], law_params, law_state, dt, 4, kp_rows, ns_rows, acmd)
                    call_c(law_address, step)
                else:
                    for j in range(4):
                        qe[j] = qr[k, j] - xm[j]  # e = q_d − q
                    ctc.command(qe, xm[4:], vr[k], ar[k], kp, kv, ki, integral, dt, integrates, diagonal, acmd)
                mm = inverse(xm[:4], xm[4:], th0, tau)
                tau[0] += mm[0] * acmd[0] + mm[1] * acmd[1] + mm[2] * acmd[2]
                tau[1] += mm[1] * acmd[0] + mm[3] * acmd[1] + mm[4] * acmd[2]
                tau[2] += mm[2] * acmd[0] + mm[4] * acmd[1] + mm[5] * acmd[2]
                tau[3] += mm[6] * acmd[3]
            for j in range(4):
                if tau[j] > limit[j]:  # comparisons, not min/max: NaN stays NaN
                    tau[j] = limit[j]
                elif tau[j] < -limit[j]:
                    tau[j] = -limit[j]
                if not math.isfinite(tau[j]):
                    code, when, joint = 2, t, j
                    break
            if code:
                break
            if k >= first:
                for j in range(4):
                    tau_out[b, k - first, j] = tau[j]
            last = k == n - 1
            count = 1 if last else m
            if not last:
                # Each substep's 4 RK4 stages, then ẋ at the tick's end (the Hermite node), as one loop:
                # deriv is inlined once, not five times (the cold compile 174 s -> 70 s, docs/batched.md)
                for e in range(4 * substeps + 1):
                    i, st = e // 4, e % 4
                    if st == 0:
                        for c in range(8):
                            xs[c] = x[c]
                    deriv(xs, tau, th, fv, fc, frictionless, scratch, kk)
                    if st < 3:
                        a = h if st == 2 else half_h
                        for c in range(8):
                            ks[st, c] = kk[c]
                            xs[c] = x[c] + a * kk[c]
                        if st == 0:
                            for c in range(8):
                                nx[i, c], nf[i, c] = x[c], kk[c]
                        continue
                    finite = True
                    for c in range(8):
                        x[c] = x[c] + sixth_h * (ks[0, c] + kk[c] + 2.0 * (ks[1, c] + ks[2, c]))
                        finite = finite and math.isfinite(x[c])
                    if check_limits and finite and code == 0:
                        for j in range(4):
                            if x[j] < lower[j] or x[j] > upper[j]:
                                code, when, joint = 3, t + (i + 1) * h, j
                                break
                if code:
                    break
                for j in range(4):
                    if not (math.isfinite(x[j]) and math.isfinite(x[4 + j])):
                        code, when, joint = 4, t + dt, j
                        break
                if code:
                    break
            for jj in range(count):  # the fine samples of this tick (the last tick: itself), their joints
                if last:
                    for c in range(4):
                        qj[jj, c] = x[c]
                else:
                    i0 = idx[jj]
                    for c in range(4):
                        qj[jj, c] = w00[jj] * nx[i0, c] + w01[jj] * nx[i0 + 1, c]
                        qj[jj, c] += hw10[jj] * nf[i0, c] - hw11[jj] * nf[i0 + 1, c]
                t1 = qj[jj, 0]
                t12 = t1 + qj[jj, 1]
                angle[3 * jj], angle[3 * jj + 1], angle[3 * jj + 2] = t1, t12, t12 + qj[jj, 2]
            sincos_many(angle, sn, cs, 3 * count)  # the link angles' sin and cos at once (vectorised)
            for jj in range(count):
                f = k * m + jj
                s1, s12, ss = sn[3 * jj], sn[3 * jj + 1], sn[3 * jj + 2]
                c1, c12, cc = cs[3 * jj], cs[3 * jj + 1], cs[3 * jj + 2]
                dx = bx + kd2 * c1 + kd3 * c12 + (cc * ta - ss * tb) - xf[f, 0]
                dy = by + kd2 * s1 + kd3 * s12 + (ss * ta + cc * tb) - xf[f, 1]
                dz = z0 + qj[jj, 3] - xf[f, 2]
                err = math.sqrt(dx * dx + dy * dy + dz * dz)
                if err > settle_tol:
                    last_above = f
                for w in range(nw):
                    if fine_lo[w] <= f < fine_hi[w] and err > cont[w]:
                        cont[w] = err
                    if jj == 0 and tick_lo[w] <= k < tick_hi[w] and err > tick[w]:
                        tick[w] = err
                for c in range(4):
                    e = abs(qj[jj, c] - qf[f, c])
                    if e > jmax[c]:
                        jmax[c] = e
        for w in range(nw):
            cont_out[w, b] = math.nan if code else cont[w]
            tick_out[w, b] = math.nan if code else tick[w]
        for c in range(4):
            joint_out[c, b] = math.nan if code else jmax[c]
        for c in range(8):
            final_out[c, b] = math.nan if code else x[c]
        when_out[b] = when
        if law == 3:
            for c in range(11):
                theta_out[c, b] = math.nan if code else th_hat[c]
        codes[0, b], codes[1, b] = code, joint
        last_out[b] = last_above
        if code and first < n:
            for kk in range(n - first):
                for j in range(4):
                    tau_out[b, kk, j] = math.nan
