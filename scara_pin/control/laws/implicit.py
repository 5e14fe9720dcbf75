"""The implicit step, compiled once for both executors: σ from M̂ (σ − s_k) + T K sig(σ)^r + T K_l σ + T ρ Y ∂‖Yᵀσ‖ ∋ 0.

The equation (2) of :mod:`~scara_pin.control.implicit_sliding` (which derives it), solved as
the unique minimiser of the strictly convex

    F(σ) = ½ (σ − s_k)ᵀ M̂ (σ − s_k) + T Σ_i k_i |σ_i|^(r+1) / (r+1) + ½ T σᵀ K_l σ + T ρ ‖Yᵀσ‖

(M̂ symmetric positive definite, K diagonal positive, K_l positive semi-definite, ρ ≥ 0).
Scipy's minimisers have no set-valued term and cost far more than a tick allows, so the step
is its own, for a handful of joints:

1. s_k = 0 gives σ = 0. With ρ > 0 the nonsmooth set is N = {σ : Yᵀσ = 0}. The minimiser
   σ_N of the smooth part f on N (σ_N = 0 when Y has full row rank; otherwise the reduced
   problem of step 2 on N, :func:`_on_null_set`) is the answer iff −∇f(σ_N) lies in
   T ρ Y·{‖u‖ ≤ 1}, i.e. ‖Y⁺ ∇f(σ_N)‖ ≤ T ρ.
2. Otherwise F is differentiable at its minimiser, and damped Newton runs in y = sig(σ)^r
   (σ = sig(y)^(1/r)): with H the Hessian of the smooth terms in σ and D = diag(dσ/dy), the
   Jacobian H D + T K is non-singular even where σ_i = 0, and D (H D + T K)⁻¹ is positive
   definite, so the step is a descent direction of F; Armijo backtracking on F (with an
   allowance of 8 ulp of F for rounding) keeps every step decreasing F
   (:func:`~._newton.newton`).
3. Near the kink of ‖Yᵀσ‖ Newton can stall. It gets :data:`DIRECT_ITERATIONS`; then the step
   solves the same equation through one scalar, λ = T ρ / ‖Yᵀσ‖ (:func:`_on_lambda`): for
   fixed λ ≥ 0 the smooth strictly convex f(σ) + ½ λ σᵀ Y Yᵀ σ has one minimiser σ(λ), and
   h(λ) = λ ‖Yᵀσ(λ)‖ − T ρ has exactly one root λ*, where σ(λ*) is F's minimiser. The root is
   found by Illinois regula falsi in log λ, at most :data:`LAMBDA_EVALUATIONS` smooth solves.

It stops when the optimality residual ‖∇F(σ)‖∞ ≤ ``tolerance`` × (‖M̂ s_k‖∞ + T ‖K |s_k|^r‖∞ +
T ρ ‖Y‖_F), and reports non-convergence (the single-run controller raises
:class:`~scara_pin.exceptions.ImplicitSolverError`, the batch kernel records the plant as
diverged with reason 5 and goes on with the others); nothing raises in here.

How, in compiled code on preallocated scratch (:func:`workspace`, one a controller or plant,
no allocation a tick):

* the rank of Y_c and, when needed, its singular values and left singular vectors come from
  its rows (:func:`~._newton.row_rank`: zero rows, rows orthogonal to the others, a Cholesky
  test of the rest) or from a one-sided Jacobi SVD of Y_c (:func:`~._newton.svd_rows`),
  accurate to about ε σ_max as LAPACK's (rows of Y_c that are exactly zero give exact zeros);
* linear systems by Gaussian elimination with partial pivoting, sums in loop order, FMA
  contraction (the options of :data:`._jit.STEP`);
* Newton starts from the last tick's σ (σ_i = 0 coordinates from s_k,i) instead of s_k: the
  same unique minimiser to the tolerance in about half the iterations (4.1 against 9.7 a tick
  on ±35 % plants under the paper's ITSM).

One source, two callers: the single-run
:class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController` and
:func:`~scara_pin.control.implicit_step.implicit_sliding_step` call :func:`implicit_torque`
and :func:`implicit_step` with their robot's n and parameter count; the batch kernel through
the C function of ``scara_pin.batch._numba_implicit_c``, which passes the literals 4 and 11
(numba then compiles a specialisation with those loops unrolled, the kernel's speed).
"""

# ruff: noqa: ANN001, ANN201, ANN202, PLR0913  (compiled: numba types the arguments and results at the call)
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._jit import STEP as JIT
from ._newton import EPS, dual_norm, gradient, newton, objective, quad, row_rank, sig, solve, svd_rows

#: Newton iterations the direct solve with the robust term gets before the λ path (step 3).
DIRECT_ITERATIONS = 15
#: Most smooth solves on the λ path (step 3) before the step gives up.
LAMBDA_EVALUATIONS = 100


def workspace_shapes(n, mp):
    """The shapes of :func:`workspace`'s arrays for n joints and mp parameters (the C function rebuilds them)."""
    return (24, n), (14, n, n), (mp,), (2, n, mp), (2 * n,)


@nb.njit(**JIT)
def workspace(n, mp):
    """Scratch of one controller or plant: vectors (24, n), matrices (14, n, n), (mp,), (2, n, mp), 2n row flags.

    Row 20 of the vectors holds the last tick's σ (the warm start, :func:`implicit_step`): zero
    for a new one.
    """
    return np.zeros((24, n)), np.zeros((14, n, n)), np.zeros(mp), np.zeros((2, n, mp)), np.zeros(2 * n, np.int64)


@nb.njit(**JIT)
def _on_null_set(m, s, tk, r, tkl, has_kl, cls, v, rank, tol, limit, wv, wm, yts, n, mp):
    """implicit_step._on_null_set on N = span(v[:, rank:]): σ_N into wv[14]; (converged, iterations).

    ``cls[i] == 1`` marks the rows of Y_c whose coordinates span N when there are d of them (rows
    that are zero, or orthogonal to the others and below the rank threshold: :func:`row_rank`).
    """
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
            mr, sr, tkr, r, klr, has_kl, v, mr, 0.0, tol / math.sqrt(d), d - d, limit, yr, d, mp, wv, wm, yts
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
        f0 = objective(m, s, out, ysig, tk, r, tkl, has_kl, v, 0.0, n, mp, yts)
        slope = 0.0
        for i in range(n):
            slope += grad[i] * step[i]
        alpha = 1.0
        while alpha > 1e-12:
            for i in range(n):
                trial[i] = out[i] + alpha * step[i]
                ytr[i] = sig(trial[i], r)
            f1 = objective(m, s, trial, ytr, tk, r, tkl, has_kl, v, 0.0, n, mp, yts)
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
def _at_lambda(lam, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, start, wv, wm, yts, n, mp):
    """σ(λ), the smooth minimiser of f + ½ λ σᵀ Y Yᵀ σ from y = sig(start)^r, into wv[1]; (converged, its, h(λ))."""
    lm, y = wm[6], wv[11]
    for i in range(n):
        for j in range(n):
            lm[i, j] = (tkl[i, j] if has_kl else 0.0) + lam * gram[i, j]
        y[i] = sig(start[i], r)
    ok, it, _ = newton(m, s, tk, r, lm, n > 0, yreg, gram, 0.0, tol, n - n, limit, y, n, mp, wv, wm, yts)
    return ok, it, lam * quad(wv[1], gram, n) - trho


@nb.njit(**JIT)
def _on_lambda(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, wv, wm, yts, n, mp):
    """σ* through the root of h(λ) = λ ‖Yᵀσ(λ)‖ − T ρ (step 3) into wv[20]; (converged, iterations, residual)."""
    sigma, s0, s_lo, s_hi, grad, out = wv[1], wv[8], wv[9], wv[10], wv[12], wv[20]
    ok, iterations, _ = _at_lambda(0.0, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s, wv, wm, yts, n, mp)
    evaluations = 1
    if not ok:
        return False, iterations, math.inf
    s0[:] = sigma
    phi0 = quad(s0, gram, n)
    if phi0 == 0:
        out[:] = s0
        return True, iterations, 0.0
    lo = trho / phi0
    ok, it, h_lo = _at_lambda(lo, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s0, wv, wm, yts, n, mp)
    iterations, evaluations = iterations + it, evaluations + 1
    if not ok:
        return False, iterations, math.inf
    s_lo[:] = sigma
    hi = 4.0 * lo
    ok, it, h_hi = _at_lambda(hi, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s_lo, wv, wm, yts, n, mp)
    iterations, evaluations = iterations + it, evaluations + 1
    if not ok:
        return False, iterations, math.inf
    s_hi[:] = sigma
    while h_hi < 0:
        lo, h_lo = hi, h_hi
        s_lo[:] = s_hi
        hi *= 4.0
        if evaluations >= LAMBDA_EVALUATIONS:
            return False, iterations, math.inf
        ok, it, h_hi = _at_lambda(hi, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, s_lo, wv, wm, yts, n, mp)
        iterations, evaluations = iterations + it, evaluations + 1
        if not ok:
            return False, iterations, math.inf
        s_hi[:] = sigma
    side = 0
    while True:
        a, b = math.log(lo), math.log(hi)
        c = b - h_hi * (b - a) / (h_hi - h_lo) if h_hi != h_lo else 0.5 * (a + b)
        if not a < c < b:
            c = 0.5 * (a + b)
        lam = math.exp(c)
        if evaluations >= LAMBDA_EVALUATIONS:
            return False, iterations, math.inf
        start = s_lo if abs(h_lo) < abs(h_hi) else s_hi
        ok, it, h = _at_lambda(lam, m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, limit, start, wv, wm, yts, n, mp)
        iterations, evaluations = iterations + it, evaluations + 1
        if not ok:
            return False, iterations, math.inf
        nb_ = quad(sigma, gram, n)
        gradient(m, s, sigma, tk, r, tkl, has_kl, n, grad)
        residual = 0.0
        for i in range(n):
            if nb_ > 0:
                acc = 0.0
                for j in range(n):
                    acc += gram[i, j] * sigma[j]
                grad[i] += (trho / nb_) * acc
            g = abs(grad[i])
            residual = g if (g > residual or g != g) else residual
        if residual <= tol:
            out[:] = sigma
            return True, iterations, residual
        if lam == lo or lam == hi:  # the bracket cannot shrink further in float64
            return False, iterations, residual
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
def implicit_step(
    m, s, tk, r, tkl, has_kl, yreg, gram, trho, tolerance, max_iterations, wv, wm, yts, flags, ysc, n, mp
):
    """σ (module docstring) into wv[20]; (converged, iterations, residual, tolerance) [-, -, N·m | N, N·m | N].

    Newton starts from the last tick's σ (σ_i = 0 coordinates from s_k,i) instead of s_k: the
    same unique minimiser to the tolerance in about half the iterations (4.1 against 9.7 a tick
    on ±35 % plants under the paper's ITSM; a start at σ = 0 takes 30), so wv[20] must hold the
    plant's last σ on entry (:func:`workspace` starts it at 0).

    The rank of Y_c from its rows (:func:`~._newton.row_rank`: zero rows, rows orthogonal
    to the others, a Cholesky factor of the rest); only when that cannot decide, from its
    singular values (:func:`~._newton.svd_rows`, in the scratch ``ysc`` (n, mp)). ``flags``
    (2n,) int: scratch.
    """
    sigma, sv, grad, vmat = wv[20], wv[19], wv[21], wm[7]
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
        trace = 0.0
        for i in range(n):
            trace += gram[i, i]
        scale += trho * math.sqrt(trace)
    tol = tolerance * max(scale, 1e-300)
    if not nonzero:
        sigma[:] = 0.0
        return True, 0, 0.0, tol
    iterations = 0
    if trho > 0:
        cls, keep, low = flags[n:], flags[:n], wm[12]
        by_rows, k, rank = row_rank(gram, yreg, cls, keep, low, wm[13], n, mp)
        if not by_rows:
            svd_rows(yreg, ysc, vmat, sv, n, mp)
            for i in range(n):
                empty = True
                for c in range(mp):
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
                    m, s, tk, r, tkl, has_kl, cls, vmat, rank, tol, max_iterations, wv, wm, yts, n, mp
                )
                if not ok:
                    return False, iterations, math.inf, tol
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
                    return False, iterations, residual, tol
                sigma[:] = sigma_n
                return True, iterations, residual, tol
    for i in range(n):  # warm start: the last tick's σ_i (still in wv[20]) where it is not 0, else s_k,i
        wv[11, i] = sig(sigma[i] if sigma[i] != 0.0 else s[i], r)
    if trho == 0:
        ok, it, residual = newton(
            m, s, tk, r, tkl, has_kl, yreg, gram, 0.0, tol, iterations, max_iterations, wv[11], n, mp, wv, wm, yts
        )
        sigma[:] = wv[1]
        return ok, it, residual, tol
    direct = min(max_iterations, iterations + DIRECT_ITERATIONS)
    ok, it, residual = newton(
        m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, iterations, direct, wv[11], n, mp, wv, wm, yts
    )
    if ok:
        sigma[:] = wv[1]
        return True, it, residual, tol
    ok, it, residual = _on_lambda(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, max_iterations, wv, wm, yts, n, mp)
    return ok, it + direct, residual, tol


@nb.njit(**JIT)
def implicit_torque(m, s, y, params, tau, work, n, mp):
    """τ += M̂ (σ − s_k)/T (tau holds Y θ0 on entry); (converged, iterations, residual, tolerance).

    Y_c (Y's robust columns, the mask applied) and its Gram matrix Y_c Y_cᵀ, then σ by
    :func:`implicit_step` (its last σ in row 20 of the vectors: the warm start).

    Args:
        m: M̂ (n, n) of the nominal model at the tick [kg·m² | kg].
        s: s_k (n,) [rad/s | m/s].
        y: Y (n, mp) at the tick (unused entries when ρ = 0).
        params: (T K (n,), T K_l (n, n), the robust columns' mask (mp,), T [s], r, T ρ,
            tolerance, iteration budget, K_l ≠ 0).
        tau: (n,), in and out [N·m | N].
        work: :func:`workspace` (n, mp), the controller's or plant's own.
        n: the number of joints (the literal 4 in the batch kernel: its specialisation).
        mp: the number of parameters, Y's columns (the literal 11 in the batch kernel).
    """
    tk, tkl, mask, dt, r, trho, tolerance, max_iterations, has_kl = params
    wv, wm, yts, ys, flags = work
    yc, ysc = ys[0], ys[1]  # Y_c, and the SVD's scratch
    gram = wm[9]
    for i in range(n):
        for c in range(mp):
            yc[i, c] = y[i, c] * mask[c]
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for c in range(mp):
                acc += yc[i, c] * yc[j, c]
            gram[i, j] = acc
    out = implicit_step(
        m, s, tk, r, tkl, has_kl, yc, gram, trho, tolerance, max_iterations, wv, wm, yts, flags, ysc, n, mp
    )
    sigma = wv[20]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += m[i, j] * (sigma[j] - s[j])
        tau[i] += acc / dt
    return out
