"""The implicit terminal sliding step compiled (numba): the kernel's ``law == 2`` (load it through numba_engine).

A port of :func:`scara_pin.control.implicit_step.solve_unchecked` (that module's docstring is
the method: σ = 0 on the sliding set, the reduced problem on the null set of Yᵀ, damped Newton
in y = sig(σ)^r with Armijo backtracking, the λ-root fallback by Illinois regula falsi in
log λ), step for step and with the same constants, on one plant's 4 joints, in preallocated
scratch (:func:`workspace_nb`, once a plant: no allocation per tick). What differs:

* the singular values and left singular vectors of Y_c (4 × 11, the robust columns kept, the
  others zeroed) come from the eigenvalues and eigenvectors of the Gram matrix Y_c Y_cᵀ by
  cyclic Jacobi (:func:`_eigh`) instead of LAPACK's SVD. They are accurate relative to the
  largest singular value to about 1e-8, so for a ratio of singular values between 1e-12 (the
  solver's rank threshold) and ~1e-8 the rank could be decided differently; rows of Y_c that
  are exactly zero (joint 4 at rest in ITSM-tuned, whose Y_c drops gravity's column) give
  exact zeros, as the SVD does;
* linear systems by Gaussian elimination with partial pivoting (:func:`_solve`), sums in loop
  order, FMA contraction: the step agrees with the single-run one to rounding, not bit for bit.

A step that does not converge returns False (the kernel records "implicit step did not
converge" for that plant and goes on with the others); nothing raises inside the kernel.

The kernel calls :func:`implicit_torque` through the C function of ``_numba_implicit_c`` by
its address. Numba's disk cache keys each function on its own file's time stamp only;
:func:`scara_pin.batch.numba_engine.refresh_cache` empties every ``_numba_*`` function's cache
when any of their sources changes.
"""

# ruff: noqa: ANN001, ANN202, PLR0913  (numba kernels: numba types the arguments at the call)
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..control.implicit_step import DIRECT_ITERATIONS, LAMBDA_EVALUATIONS
from ._numba_newton import EPS, dual_norm, eigh, gradient, newton, objective, quad, row_rank, sig, solve
from ._numba_options import JIT

#: The shapes of :func:`workspace_nb`'s arrays (the C function of ``_numba_implicit_c`` rebuilds them).
WORKSPACE_SHAPES = ((24, 4), (14, 4, 4), (11,), (4, 11), (8,))
_W0, _W1, _W2, _W3, _W4 = WORKSPACE_SHAPES


@nb.njit(**JIT)
def workspace_nb():
    """Scratch of one plant: vectors (24, 4), matrices (14, 4, 4), (11,), (4, 11) and 8 row flags."""
    return np.zeros(_W0), np.zeros(_W1), np.zeros(_W2), np.zeros(_W3), np.zeros(_W4, np.int64)


@nb.njit(**JIT)
def _on_null_set(m, s, tk, r, tkl, has_kl, cls, v, rank, tol, limit, wv, wm, yts):
    """implicit_step._on_null_set on N = span(v[:, rank:]): σ_N into wv[14]; (converged, iterations).

    ``cls[i] == 1`` marks the rows of Y_c whose coordinates span N when there are d of them (rows
    that are zero, or orthogonal to the others and below the rank threshold: :func:`row_rank`).
    """
    n = s.shape[0]  # 4, not a literal (newton's docstring)
    d = n - rank
    out, z = wv[14], wm[2]
    zero_rows = 0
    for i in range(n):
        zero_rows += 1 if cls[i] == 1 else 0
    if zero_rows == d:  # N spanned by the coordinates of those rows
        col = 0
        for i in range(n):
            if cls[i] == 1:
                for k in range(n):
                    z[k, col] = 1.0 if k == i else 0.0
                col += 1
    else:
        for k in range(n):
            for j in range(d):
                z[k, j] = v[k, rank + j]
    if zero_rows == d or d == 1:
        mr, mc, klr = wm[3], wm[4], wm[5]
        b, tkr, yr, sr = wv[15], wv[16], wv[17], wv[18]
        for a in range(d):
            acc_b = 0.0
            for i in range(n):
                ms = 0.0
                for j in range(n):
                    ms += m[i, j] * s[j]
                acc_b += z[i, a] * ms
            b[a] = acc_b
            acc_k = 0.0
            for i in range(n):
                acc_k += abs(z[i, a]) ** (1.0 + r) * tk[i]
            tkr[a] = acc_k
            for c in range(d):
                acc_m, acc_l = 0.0, 0.0
                for i in range(n):
                    for j in range(n):
                        acc_m += z[i, a] * m[i, j] * z[j, c]
                        if has_kl:
                            acc_l += z[i, a] * tkl[i, j] * z[j, c]
                mr[a, c], mc[a, c], klr[a, c] = acc_m, acc_m, acc_l
        solve(mc, b, d, sr)
        for a in range(d):
            yr[a] = sig(sr[a], r)
        ok, it, _ = newton(
            mr, sr, tkr, r, klr, has_kl, v, mr, 0.0, tol / math.sqrt(d), d - d, limit, yr, d, wv, wm, yts
        )
        for i in range(n):
            acc = 0.0
            for a in range(d):
                acc += z[i, a] * wv[1, a]
            out[i] = acc
        return ok, it
    # the general null set (not met on the SCARA in the tests): capped-curvature Newton on N
    grad, gz, curv, step, trial, ysig, ytr, tmp = wv[21], wv[15], wv[16], wv[17], wv[18], wv[22], wv[23], wv[13]
    amat = wm[3]
    smax = 0.0
    for i in range(n):
        smax = max(smax, abs(s[i]))
        acc = 0.0
        for j in range(n):
            zz = 0.0
            for a in range(d):
                zz += z[i, a] * z[j, a]
            acc += zz * s[j]
        out[i] = acc
    cap = 1e-12 * smax
    for it in range(limit):
        gradient(m, s, out, tk, r, tkl, has_kl, n, grad)
        for a in range(d):
            acc = 0.0
            for i in range(n):
                acc += z[i, a] * grad[i]
            gz[a] = acc
        proj = 0.0
        for i in range(n):
            acc = 0.0
            for a in range(d):
                acc += z[i, a] * gz[a]
            proj = max(proj, abs(acc))
        if proj <= tol:
            return True, it
        for i in range(n):
            curv[i] = tk[i] * r * max(abs(out[i]), cap) ** (r - 1.0) if r < 1 else tk[i]
        for a in range(d):
            for c in range(d):
                acc = 0.0
                for i in range(n):
                    for j in range(n):
                        h = m[i, j] + (tkl[i, j] if has_kl else 0.0) + (curv[i] if i == j else 0.0)
                        acc += z[i, a] * h * z[j, c]
                amat[a, c] = acc
            tmp[a] = gz[a]
        solve(amat, tmp, d, ytr)
        for i in range(n):
            acc = 0.0
            for a in range(d):
                acc += z[i, a] * ytr[a]
            step[i] = -acc
            ysig[i] = sig(out[i], r)
        f0 = objective(m, s, out, ysig, tk, r, tkl, has_kl, v, 0.0, n, yts)
        slope = 0.0
        for i in range(n):
            slope += grad[i] * step[i]
        alpha = 1.0
        while alpha > 1e-12:
            for i in range(n):
                trial[i] = out[i] + alpha * step[i]
                ytr[i] = sig(trial[i], r)
            f1 = objective(m, s, trial, ytr, tk, r, tkl, has_kl, v, 0.0, n, yts)
            if f1 <= f0 + 1e-4 * alpha * slope + 8 * EPS * abs(f0):
                break
            alpha *= 0.5
        same = True
        for i in range(n):
            same = same and trial[i] == out[i]
        if same:
            return True, it + 1
        for i in range(n):
            out[i] = trial[i]
    return True, limit  # as the single-run solver: the caller checks the residual


@nb.njit(**JIT)
def _at_lambda(lam, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, start, wv, wm, yts):
    """σ(λ), the smooth minimiser of f + ½ λ σᵀ Y Yᵀ σ from y = sig(start)^r, into wv[1]; (converged, its, h(λ))."""
    lm, y = wm[6], wv[11]
    n = 4  # as in implicit_step
    for i in range(n):
        for j in range(n):
            lm[i, j] = (tkl[i, j] if has_kl else 0.0) + lam * gram[i, j]
        y[i] = sig(start[i], r)
    ok, it, _ = newton(m, s, tk, r, lm, n > 0, yreg, gram, 0.0, tol, n - n, limit, y, n, wv, wm, yts)
    return ok, it, lam * quad(wv[1], gram) - trho


@nb.njit(**JIT)
def _on_lambda(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, wv, wm, yts):
    """implicit_step._on_lambda: σ* through the root of h(λ) = λ ‖Yᵀσ(λ)‖ − T ρ into wv[20]; (converged, its)."""
    sigma, s0, s_lo, s_hi, grad, out = wv[1], wv[8], wv[9], wv[10], wv[12], wv[20]
    ok, iterations, _ = _at_lambda(0.0, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s, wv, wm, yts)
    evaluations = 1
    if not ok:
        return False, iterations
    s0[:] = sigma
    phi0 = quad(s0, gram)
    if phi0 == 0:
        out[:] = s0
        return True, iterations
    lo = trho / phi0
    ok, it, h_lo = _at_lambda(lo, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s0, wv, wm, yts)
    iterations, evaluations = iterations + it, evaluations + 1
    if not ok:
        return False, iterations
    s_lo[:] = sigma
    hi = 4.0 * lo
    ok, it, h_hi = _at_lambda(hi, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s_lo, wv, wm, yts)
    iterations, evaluations = iterations + it, evaluations + 1
    if not ok:
        return False, iterations
    s_hi[:] = sigma
    while h_hi < 0:
        lo, h_lo = hi, h_hi
        s_lo[:] = s_hi
        hi *= 4.0
        if evaluations >= LAMBDA_EVALUATIONS:
            return False, iterations
        ok, it, h_hi = _at_lambda(hi, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s_lo, wv, wm, yts)
        iterations, evaluations = iterations + it, evaluations + 1
        if not ok:
            return False, iterations
        s_hi[:] = sigma
    side = 0
    while True:
        a, b = math.log(lo), math.log(hi)
        c = b - h_hi * (b - a) / (h_hi - h_lo) if h_hi != h_lo else 0.5 * (a + b)
        if not a < c < b:
            c = 0.5 * (a + b)
        lam = math.exp(c)
        if evaluations >= LAMBDA_EVALUATIONS:
            return False, iterations
        start = s_lo if abs(h_lo) < abs(h_hi) else s_hi
        ok, it, h = _at_lambda(lam, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, start, wv, wm, yts)
        iterations, evaluations = iterations + it, evaluations + 1
        if not ok:
            return False, iterations
        nb_ = quad(sigma, gram)
        gradient(m, s, sigma, tk, r, tkl, has_kl, 4, grad)
        residual = 0.0
        for i in range(4):
            if nb_ > 0:
                acc = 0.0
                for j in range(4):
                    acc += gram[i, j] * sigma[j]
                grad[i] += (trho / nb_) * acc
            g = abs(grad[i])
            residual = g if (g > residual or g != g) else residual
        if residual <= tol:
            out[:] = sigma
            return True, iterations
        if lam == lo or lam == hi:  # the bracket cannot shrink further in float64
            return False, iterations
        if h < 0:  # Illinois: halve the stale end's value when the same end moves twice
            lo, h_lo = lam, h
            s_lo[:] = sigma
            h_hi = 0.5 * h_hi if side == -1 else h_hi
            side = -1
        else:
            hi, h_hi = lam, h
            s_hi[:] = sigma
            h_lo = 0.5 * h_lo if side == 1 else h_lo
            side = 1


@nb.njit(**JIT)
def implicit_step(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tolerance, max_iterations, wv, wm, yts, flags):
    """implicit_step.solve_unchecked for one plant: σ into wv[20]; (converged, iterations).

    Newton starts from the last tick's σ (σ_i = 0 coordinates from s_k,i) instead of s_k: the
    same unique minimiser to the tolerance in about half the iterations (4.1 against 9.7 a tick
    on ±35 % plants under the paper's ITSM; a start at σ = 0 takes 30), so wv[20] must hold the
    plant's last σ on entry (:func:`workspace_nb` starts it at 0).

    The rank of Y_c from its rows (:func:`~._numba_newton.row_rank`: zero rows, rows orthogonal
    to the others, a Cholesky factor of the rest); only when that cannot decide, from the
    Jacobi eigenvalues of the Gram matrix. ``flags`` (8,) int: scratch.
    """
    n = 4  # a literal: newton and objective specialised (unrolled) for the 4 joints
    sigma, sv, grad, vmat, work = wv[20], wv[19], wv[21], wm[7], wm[8]
    scale_m, scale_k, nonzero = 0.0, 0.0, False
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += m[i, j] * s[j]
        scale_m = max(scale_m, abs(acc))
        scale_k = max(scale_k, abs(tk[i] * abs(s[i]) ** r))
        nonzero = nonzero or s[i] != 0.0
    scale = scale_m + scale_k
    if trho > 0:
        scale += trho * math.sqrt(gram[0, 0] + gram[1, 1] + gram[2, 2] + gram[3, 3])
    tol = tolerance * max(scale, 1e-300)
    if not nonzero:
        sigma[:] = 0.0
        return True, 0
    iterations = 0
    if trho > 0:
        cls, keep, low = flags[4:], flags[:4], wm[12]
        by_rows, k, rank = row_rank(gram, yreg, cls, keep, low, wm[13])
        if not by_rows:
            work[:, :] = gram
            eigh(work, vmat)
            for i in range(n):
                sv[i] = math.sqrt(max(work[i, i], 0.0))
                empty = True
                for c in range(11):
                    empty = empty and yreg[i, c] == 0.0
                cls[i] = 1 if empty else 0
            rank = 0
            if sv[0] > 0:
                for i in range(n):
                    rank += 1 if sv[i] > 1e-12 * sv[0] else 0
        if rank == 0:
            trho = 0.0  # Y = 0: no robust term this tick
        else:
            sigma_n = wv[14]
            if rank == n:
                sigma_n[:] = 0.0
            else:
                ok, iterations = _on_null_set(
                    m, s, tk, r, tkl, has_kl, cls, vmat, rank, tol, max_iterations, wv, wm, yts
                )
                if not ok:
                    return False, iterations
            gradient(m, s, sigma_n, tk, r, tkl, has_kl, n, grad)
            if by_rows:
                dual = dual_norm(low, keep, k, grad, wv[22])
                for i in range(n):
                    dual += grad[i] * grad[i] / gram[i, i] if cls[i] == 2 else 0.0
                dual = math.sqrt(dual)
            else:
                dual = 0.0
                for a in range(rank):
                    acc = 0.0
                    for i in range(n):
                        acc += vmat[i, a] * grad[i]
                    dual += (acc / sv[a]) ** 2
                dual = math.sqrt(dual)
            if dual <= trho:
                residual = 0.0
                for i in range(n):
                    if by_rows:  # N: the coordinates of the rows of class 1
                        residual = max(residual, abs(grad[i])) if cls[i] == 1 else residual
                        continue
                    acc = 0.0
                    for a in range(rank, n):
                        zg = 0.0
                        for j in range(n):
                            zg += vmat[j, a] * grad[j]
                        acc += vmat[i, a] * zg
                    residual = max(residual, abs(acc))
                if residual > tol:
                    return False, iterations
                sigma[:] = sigma_n
                return True, iterations
    for i in range(n):  # warm start: the last tick's σ_i (still in wv[20]) where it is not 0, else s_k,i
        wv[11, i] = sig(sigma[i] if sigma[i] != 0.0 else s[i], r)
    if trho == 0:
        ok, it, _ = newton(
            m, s, tk, r, tkl, has_kl, yreg, gram, 0.0, tol, iterations, max_iterations, wv[11], n, wv, wm, yts
        )
        sigma[:] = wv[1]
        return ok, it
    direct = min(max_iterations, iterations + DIRECT_ITERATIONS)
    ok, it, _ = newton(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, iterations, direct, wv[11], n, wv, wm, yts)
    if ok:
        sigma[:] = wv[1]
        return True, it
    ok, it = _on_lambda(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, max_iterations, wv, wm, yts)
    return ok, it + direct


@nb.njit(**JIT)
def implicit_torque(mm, s, y, params, tau, work):
    """τ += M̂ (σ − s_k)/T (tau holds Y θ0 on entry); False when the step did not converge.

    Args:
        mm: M̂'s entries (M11, M12, M13, M22, M23, M33, M44) of the nominal model.
        s: s_k (4,).
        y: Y (4, 11) at the tick.
        params: :func:`scara_pin.batch.numba_engine.implicit_parameters`.
        tau: (4,), in and out.
        work: :func:`workspace_nb`'s, the plant's own (its last σ in row 20 of the vectors).
    """
    _, tk, tkl, mask, dt, r, trho, tolerance, max_iterations, has_kl = params
    wv, wm, yts, yc, flags = work
    m, gram = wm[10], wm[9]
    m11, m12, m13, m22, m23, m33, m44 = mm
    m[0, 0], m[0, 1], m[0, 2], m[0, 3] = m11, m12, m13, 0.0
    m[1, 0], m[1, 1], m[1, 2], m[1, 3] = m12, m22, m23, 0.0
    m[2, 0], m[2, 1], m[2, 2], m[2, 3] = m13, m23, m33, 0.0
    m[3, 0], m[3, 1], m[3, 2], m[3, 3] = 0.0, 0.0, 0.0, m44
    for i in range(4):
        for c in range(11):
            yc[i, c] = y[i, c] * mask[c]
    for i in range(4):
        for j in range(4):
            acc = 0.0
            for c in range(11):
                acc += yc[i, c] * yc[j, c]
            gram[i, j] = acc
    ok, _ = implicit_step(m, s, tk, r, tkl, has_kl, yc, gram, trho, tolerance, max_iterations, wv, wm, yts, flags)
    sigma = wv[20]
    for i in range(4):
        acc = 0.0
        for j in range(4):
            acc += m[i, j] * (sigma[j] - s[j])
        tau[i] += acc / dt
    return ok
