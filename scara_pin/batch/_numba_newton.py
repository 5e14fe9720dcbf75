"""Damped Newton on the implicit TSM's F, compiled, and its small linear algebra (load through numba_engine).

The pieces of :mod:`scara_pin.batch._numba_implicit` (which says what the port keeps and what
differs from :mod:`scara_pin.control.implicit_step`): :func:`newton` is
``implicit_step._newton`` in y = sig(σ)^r on the leading n ≤ 4 coordinates of preallocated
scratch; :func:`eigh` the Gram matrix's eigenvalues by cyclic Jacobi; :func:`solve` Gaussian
elimination with partial pivoting; :func:`row_rank` (with :func:`cholesky_bound`) the cheap rank test of the usual tick.

Three savings over the single-run loop, the same iterates up to rounding: σ = sig(y)^(1/r) and
F(σ) are carried from the accepted line-search point instead of recomputed, and dσ/dy =
|y|^(1/r − 1)/r is formed as |σ|/(r |y|) (no second power). Powers (libm's ``pow``) are most of
an iteration's cost.
"""

# ruff: noqa: ANN001, ANN202  (numba kernels: numba types the arguments at the call)
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._numba_options import JIT

EPS = float(np.finfo(float).eps)


@nb.njit(inline="always", **JIT)
def sig(x, power):
    """sign(x)|x|^power (implicit_step._sig)."""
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
def eigh(a, v):
    """Eigenvalues (descending, returned in a's diagonal order by v's columns) of the symmetric 4 × 4 ``a``.

    Cyclic Jacobi: ``a`` is overwritten (its diagonal the eigenvalues), ``v`` gets the
    eigenvectors as columns; then both are sorted by eigenvalue, largest first.
    """
    n = 4
    for i in range(n):
        for j in range(n):
            v[i, j] = 1.0 if i == j else 0.0
    for _sweep in range(50):
        off = 0.0
        for p in range(n):
            for q in range(p + 1, n):
                off += a[p, q] * a[p, q]
        if off == 0.0:
            break
        for p in range(n):
            for q in range(p + 1, n):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                if abs(a[p, p]) + 1e20 * abs(apq) == abs(a[p, p]) and abs(a[q, q]) + 1e20 * abs(apq) == abs(a[q, q]):
                    a[p, q] = a[q, p] = 0.0  # below rounding of both diagonal entries
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):  # columns p, q of a J
                    akp, akq = a[k, p], a[k, q]
                    a[k, p], a[k, q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):  # rows p, q of Jᵀ (a J)
                    apk, aqk = a[p, k], a[q, k]
                    a[p, k], a[q, k] = c * apk - s * aqk, s * apk + c * aqk
                a[p, q] = a[q, p] = 0.0
                for k in range(n):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p], v[k, q] = c * vkp - s * vkq, s * vkp + c * vkq
    for i in range(n):  # selection sort, largest first
        best = i
        for j in range(i + 1, n):
            if a[j, j] > a[best, best]:
                best = j
        if best != i:
            a[i, i], a[best, best] = a[best, best], a[i, i]
            for k in range(n):
                v[k, i], v[k, best] = v[k, best], v[k, i]


@nb.njit(inline="always", **JIT)
def yt_times(sigma, yreg, n, yts):
    """Yᵀσ into yts (11,), the columns in order; returns ‖Yᵀσ‖ (the objective's and Newton's robust term)."""
    norm2 = 0.0
    for c in range(11):
        acc = 0.0
        for i in range(n):
            acc += sigma[i] * yreg[i, c]
        yts[c] = acc
        norm2 += acc * acc
    return math.sqrt(norm2)


@nb.njit(**JIT)
def objective(m, s, sigma, y, tk, r, tkl, has_kl, yreg, trho, n, yts):
    """F(σ) (implicit_step._objective), y = sig(σ)^r."""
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
        value += trho * yt_times(sigma, yreg, n, yts)
    return value


@nb.njit(**JIT)
def newton(m, s, tk, r, tkl, has_kl, yreg, gram, trho, tol, start, limit, y, n, wv, wm, yts):
    """implicit_step._newton: damped Newton in y; σ into wv[1]. Returns (converged, iterations, residual).

    ``y`` (n,) is the start (sig(s_k)^r in the single-run solver) and is overwritten. Numba
    compiles one specialisation per literal argument: ``start`` and ``has_kl`` come from runtime
    values, ``n`` is the literal 4 on the full problem (unrolled loops, the speed) and a runtime
    d on the null set's reduced one: two specialisations.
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
            nb_ = yt_times(sigma, yreg, n, yts)
            if nb_ > 0:
                for i in range(n):
                    acc = 0.0
                    for c in range(11):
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
            f0 = objective(m, s, sigma, y, tk, r, tkl, has_kl, yreg, trho, n, yts)
        slope = 0.0
        for i in range(n):
            slope += dsig[i] * grad[i] * step[i]
        alpha = 1.0
        while True:
            for i in range(n):
                trial[i] = y[i] + alpha * step[i]
                tsig[i] = sig(trial[i], inv_r)
            f1 = objective(m, s, tsig, trial, tk, r, tkl, has_kl, yreg, trho, n, yts)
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
def quad(sigma, gram):
    """√max(σᵀ Y Yᵀ σ, 0) = ‖Yᵀσ‖ through the Gram matrix (the λ path's)."""
    acc = 0.0
    for i in range(4):
        row = 0.0
        for j in range(4):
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
def row_rank(gram, yreg, cls, keep, low, inv):
    """The rank of Y_c (4, 11) from its rows, when they decide it as the SVD would: (decided, k, rank).

    Rows are classed in ``cls``: 1, zero, or orthogonal to every other row (a zero off-diagonal
    Gram entry: joint 4's row on the SCARA) with a norm (its singular value, its left singular
    vector a coordinate vector) below 1e-12 of the largest singular value; 2, orthogonal and
    clearly above that; 0, the k others (indices in ``keep``), counted when
    :func:`cholesky_bound` holds for them. Undecided (False) when a norm is within a factor 2
    (and the bounds' √k) of the threshold or the Cholesky test fails: the caller then takes
    the Gram's eigenvalues.
    """
    k, trace, alone_max = 0, 0.0, 0.0
    for i in range(4):
        zero, alone = True, True
        for c in range(11):
            zero = zero and yreg[i, c] == 0.0
        for j in range(4):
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
    for i in range(4):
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
    """‖L⁻¹ g[keep[:k]]‖², the rows of :func:`cholesky_bound`'s part of ‖Y⁺ g‖²; z: scratch (4,)."""
    out = 0.0
    for a in range(k):
        acc = g[keep[a]]
        for b in range(a):
            acc -= low[a, b] * z[b]
        z[a] = acc / low[a, a]
        out += z[a] * z[a]
    return out
