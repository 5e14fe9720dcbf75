"""Damped Newton on the implicit step's F, compiled, and its small linear algebra.

The pieces of :mod:`scara_pin.control.laws.implicit` (whose docstring is the method):
:func:`newton`, damped Newton in y = sig(σ)^r on the leading n coordinates of preallocated
scratch; :func:`svd_rows` Y_c's singular values by one-sided Jacobi; :func:`solve` Gaussian
elimination with partial pivoting; :func:`row_rank` (with :func:`cholesky_bound`) the cheap rank
test of the usual tick. Generic in the number of joints n and of parameters mp, which the
caller passes: the batch kernel's C function passes the literals 4 and 11, so numba compiles
a specialisation with those loops unrolled; a single run passes its robot's (a runtime value).

Three savings over the single-run loop, the same iterates up to rounding: σ = sig(y)^(1/r) and
F(σ) are carried from the accepted line-search point instead of recomputed, and dσ/dy =
|y|^(1/r − 1)/r is formed as |σ|/(r |y|) (no second power). Powers (libm's ``pow``) are most of
an iteration's cost.
"""

# ruff: noqa: ANN001, ANN201, ANN202  (compiled: numba types the arguments and results at the call)
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._jit import STEP as JIT

EPS = float(np.finfo(float).eps)


@nb.njit(inline="always", **JIT)
def sig(x, power):
    """sign(x)|x|^power."""
    return x if power == 1.0 else math.copysign(abs(x) ** power, x)


@nb.njit(**JIT)
def solve(a, b, n, x):
    """Solve a x = b for the leading n × n block (x into ``x``); a and b are overwritten."""
    for c in range(n):
        p, big = c, abs(a[c, c])
        for i in range(c + 1, n):
            if abs(a[i, c]) > big:
                p, big = i, abs(a[i, c])
        if p != c:
            for j in range(n):
                a[c, j], a[p, j] = a[p, j], a[c, j]
            b[c], b[p] = b[p], b[c]
        for i in range(c + 1, n):
            f = a[i, c] / a[c, c]
            for j in range(c + 1, n):
                a[i, j] -= f * a[c, j]
            b[i] -= f * b[c]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * x[j]
        x[i] = acc / a[i, i]


@nb.njit(**JIT)
def svd_rows(yreg, a, v, sv, n, mp):
    """Singular values (descending, into ``sv``) and left singular vectors (``v``'s columns) of Y_c (n, mp).

    One-sided (Hestenes) Jacobi on the rows of a copy ``a`` of Y_c: plane rotations of pairs of
    rows until every pair is orthogonal to rounding, accumulated in V, so that Y_c = V A with
    A's rows orthogonal; their norms are the singular values. Unlike the eigenvalues of the
    Gram matrix Y_c Y_cᵀ (whose rounding, ε λ_max, hides singular values below √ε σ_max ≈ 1.5e-8
    σ_max), these are accurate to about ε σ_max, so the rank threshold 1e-12 σ_max is resolved
    for any Y (found by the random problems of tests/test_implicit_sliding.py, whose Y has fewer
    columns than rows).
    """
    for i in range(n):
        for c in range(mp):
            a[i, c] = yreg[i, c]
        for j in range(n):
            v[i, j] = 1.0 if i == j else 0.0
    for _sweep in range(60):
        rotated = False
        for p in range(n):
            for q in range(p + 1, n):
                alpha, beta, gamma = 0.0, 0.0, 0.0
                for c in range(mp):
                    alpha += a[p, c] * a[p, c]
                    beta += a[q, c] * a[q, c]
                    gamma += a[p, c] * a[q, c]
                if gamma == 0.0 or abs(gamma) <= EPS * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                for c in range(mp):
                    apc, aqc = a[p, c], a[q, c]
                    a[p, c], a[q, c] = cs * apc - sn * aqc, sn * apc + cs * aqc
                for k in range(n):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p], v[k, q] = cs * vkp - sn * vkq, sn * vkp + cs * vkq
        if not rotated:
            break
    for i in range(n):
        acc = 0.0
        for c in range(mp):
            acc += a[i, c] * a[i, c]
        sv[i] = math.sqrt(acc)
    for i in range(n):  # selection sort, largest first
        best = i
        for j in range(i + 1, n):
            if sv[j] > sv[best]:
                best = j
        if best != i:
            sv[i], sv[best] = sv[best], sv[i]
            for k in range(n):
                v[k, i], v[k, best] = v[k, best], v[k, i]


@nb.njit(inline="always", **JIT)
def yt_times(sigma, yreg, n, mp, yts):
    """Yᵀσ into yts (mp,), the columns in order; returns ‖Yᵀσ‖ (the objective's and Newton's robust term)."""
    norm2 = 0.0
    for c in range(mp):
        acc = 0.0
        for i in range(n):
            acc += sigma[i] * yreg[i, c]
        yts[c] = acc
        norm2 += acc * acc
    return math.sqrt(norm2)


@nb.njit(**JIT)
def objective(m, s, sigma, y, tk, r, tkl, has_kl, yreg, trho, n, mp, yts):
    """F(σ) (:mod:`.implicit`), y = sig(σ)^r."""
    quad, reach = 0.0, 0.0
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += m[i, j] * (sigma[j] - s[j])
        quad += (sigma[i] - s[i]) * acc
        reach += tk[i] * (abs(y[i]) * abs(sigma[i]))
    value = 0.5 * quad + reach / (1.0 + r)
    if has_kl:
        acc = 0.0
        for i in range(n):
            for j in range(n):
                acc += sigma[i] * tkl[i, j] * sigma[j]
        value += 0.5 * acc
    if trho > 0:
        value += trho * yt_times(sigma, yreg, n, mp, yts)
    return value


@nb.njit(**JIT)
def newton(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, start, limit, y, n, mp, wv, wm, yts):
    """Damped Newton in y (:mod:`.implicit`, step 2); σ into wv[1]. Returns (converged, iterations, residual).

    ``y`` (n,) is the start and is overwritten. Numba compiles one specialisation per literal
    argument: ``start`` and ``has_kl`` come from runtime values; in the kernel ``n`` is the
    literal 4 on the full problem (unrolled loops, the speed) and a runtime d on the null set's
    reduced one, ``mp`` the literal 11.
    """
    sigma, grad, step, trial, dsig, ps, tsig, rhs = wv[1], wv[2], wv[3], wv[4], wv[5], wv[6], wv[7], wv[0]
    hess, jac = wm[0], wm[1]
    inv_r = 1.0 / r
    residual, f0 = math.inf, 0.0
    for i in range(n):
        sigma[i] = sig(y[i], inv_r)
    for it in range(start, limit):
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += m[i, j] * (sigma[j] - s[j])
                hess[i, j] = m[i, j] + tkl[i, j] if has_kl else m[i, j]
            grad[i] = acc + tk[i] * y[i]
        if has_kl:
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += tkl[i, j] * sigma[j]
                grad[i] += acc
        if trho > 0:
            nb_ = yt_times(sigma, yreg, n, mp, yts)
            if nb_ > 0:
                for i in range(n):
                    acc = 0.0
                    for c in range(mp):
                        acc += yreg[i, c] * yts[c]
                    ps[i] = acc
                w = trho / nb_
                for i in range(n):
                    grad[i] += ps[i] * w
                for i in range(n):
                    for j in range(n):
                        hess[i, j] += w * (gram[i, j] - ps[i] * ps[j] / (nb_ * nb_))
        residual = 0.0
        for i in range(n):
            g = abs(grad[i])
            residual = g if (g > residual or g != g) else residual
        if residual <= tol:
            return True, it, residual
        for i in range(n):  # dσ/dy = |y|^(1/r − 1)/r = |σ|/(r |y|), 0 at y = 0 (1/r > 1)
            dsig[i] = (inv_r * (abs(sigma[i]) / abs(y[i])) if y[i] != 0.0 else 0.0) if r < 1 else 1.0
        for i in range(n):
            for j in range(n):
                jac[i, j] = hess[i, j] * dsig[j] + (tk[i] if i == j else 0.0)
            rhs[i] = -grad[i]
        solve(jac, rhs, n, step)
        if it == start:  # later: F at the accepted point of the last line search
            f0 = objective(m, s, sigma, y, tk, r, tkl, has_kl, yreg, trho, n, mp, yts)
        slope = 0.0
        for i in range(n):
            slope += dsig[i] * grad[i] * step[i]
        alpha = 1.0
        while True:
            for i in range(n):
                trial[i] = y[i] + alpha * step[i]
                tsig[i] = sig(trial[i], inv_r)
            f1 = objective(m, s, tsig, trial, tk, r, tkl, has_kl, yreg, trho, n, mp, yts)
            if f1 <= f0 + 1e-4 * alpha * slope + 8 * EPS * abs(f0) or alpha < 1e-12:
                break
            alpha *= 0.5
        for i in range(n):
            y[i], sigma[i] = trial[i], tsig[i]
        f0 = f1
    return False, limit, residual


@nb.njit(**JIT)
def gradient(m, s, sigma, tk, r, tkl, has_kl, n, out):
    """∇f(σ) of the smooth part: M̂ (σ − s_k) + T K sig(σ)^r + T K_l σ, into out."""
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += m[i, j] * (sigma[j] - s[j])
        out[i] = acc + tk[i] * sig(sigma[i], r)
        if has_kl:
            acc = 0.0
            for j in range(n):
                acc += tkl[i, j] * sigma[j]
            out[i] += acc


@nb.njit(inline="always", **JIT)
def quad(sigma, gram, n):
    """√max(σᵀ Y Yᵀ σ, 0) = ‖Yᵀσ‖ through the Gram matrix (the λ path's)."""
    acc = 0.0
    for i in range(n):
        row = 0.0
        for j in range(n):
            row += gram[i, j] * sigma[j]
        acc += sigma[i] * row
    return math.sqrt(max(acc, 0.0))


@nb.njit(**JIT)
def cholesky_bound(gram, keep, k, low, inv, ref):
    """Whether Y_c's rows ``keep[:k]`` are clearly independent; L (L Lᵀ = their Gram) into ``low``.

    True when the Cholesky factor exists and λ_min ≥ 1/‖L⁻¹‖_F² ≥ 1e-14 ``ref`` (``ref`` ≥ the
    Gram's largest eigenvalue; ``inv`` gets L⁻¹): the singular values' ratio is then above 1e-7,
    far from the solver's rank threshold 1e-12 even with the Gram's rounding (about 1e-16 of
    its trace), so these rows count fully in the rank, as in the SVD.
    """
    for a in range(k):
        for b in range(a + 1):
            acc = gram[keep[a], keep[b]]
            for c in range(b):
                acc -= low[a, c] * low[b, c]
            if a == b:
                if not acc > 0.0:
                    return False
                low[a, a] = math.sqrt(acc)
            else:
                low[a, b] = acc / low[b, b]
    frob = 0.0
    for c in range(k):
        for a in range(c, k):
            acc = 1.0 if a == c else 0.0
            for b in range(c, a):
                acc -= low[a, b] * inv[b, c]
            inv[a, c] = acc / low[a, a]
            frob += inv[a, c] * inv[a, c]
    return frob * ref <= 1e14


@nb.njit(**JIT)
def row_rank(gram, yreg, cls, keep, low, inv, n, mp):
    """The rank of Y_c (n, mp) from its rows, when they decide it as the SVD would: (decided, k, rank).

    Rows are classed in ``cls``: 1, zero, or orthogonal to every other row (a zero off-diagonal
    Gram entry: joint 4's row on the SCARA) with a norm (its singular value, its left singular
    vector a coordinate vector) below 1e-12 of the largest singular value; 2, orthogonal and
    clearly above that; 0, the k others (indices in ``keep``), counted when
    :func:`cholesky_bound` holds for them. Undecided (False) when a norm is within a factor 2
    (and the bounds' √k) of the threshold or the Cholesky test fails: the caller then takes
    the Gram's eigenvalues.
    """
    k, trace, alone_max = 0, 0.0, 0.0
    for i in range(n):
        zero, alone = True, True
        for c in range(mp):
            zero = zero and yreg[i, c] == 0.0
        for j in range(n):
            alone = alone and (j == i or gram[i, j] == 0.0)
        if zero:
            cls[i] = 1
        elif alone:
            cls[i] = 2
            alone_max = max(alone_max, gram[i, i])
        else:
            cls[i] = 0
            keep[k] = i
            k += 1
            trace += gram[i, i]
    lower = max(trace / k if k else 0.0, alone_max)  # bounds on the Gram's largest eigenvalue
    upper = max(trace, alone_max)
    rank = 0
    for i in range(n):
        if cls[i] == 2:
            if gram[i, i] <= 0.25e-24 * lower:
                cls[i] = 1
            elif gram[i, i] > 4e-24 * upper:
                rank += 1
            else:
                return False, k, 0
    if k and not cholesky_bound(gram, keep, k, low, inv, upper):
        return False, k, 0
    return True, k, rank + k


@nb.njit(**JIT)
def dual_norm(low, keep, k, g, z):
    """‖L⁻¹ g[keep[:k]]‖², the rows of :func:`cholesky_bound`'s part of ‖Y⁺ g‖²; z: scratch (n,)."""
    out = 0.0
    for a in range(k):
        acc = g[keep[a]]
        for b in range(a):
            acc -= low[a, b] * z[b]
        z[a] = acc / low[a, a]
        out += z[a] * z[a]
    return out
