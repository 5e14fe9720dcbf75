"""The implicit terminal sliding step: σ from M̂ (σ − s_k) + T K sig(σ)^r + T K_l σ + T ρ Y ∂‖Yᵀσ‖ ∋ 0.

The equation (2) of :mod:`~scara_pin.control.implicit_sliding` (which derives it and uses it
every tick), solved as the unique minimiser of the strictly convex

    F(σ) = ½ (σ − s_k)ᵀ M̂ (σ − s_k) + T Σ_i k_i |σ_i|^(r+1) / (r+1) + ½ T σᵀ K_l σ + T ρ ‖Yᵀσ‖

(M̂ symmetric positive definite, K diagonal positive, K_l positive semi-definite, ρ ≥ 0).

Scipy's minimisers have no set-valued term and cost far more than a tick allows, so the step
is its own, for a handful of joints:

1. s_k = 0 gives σ = 0. With ρ > 0 the nonsmooth set is N = {σ : Yᵀσ = 0} (an SVD of Y).
   The minimiser σ_N of the smooth part f on N (σ_N = 0 when Y has full row rank; otherwise
   the reduced problem of step 2 on N, see :func:`_on_null_set`) is the answer iff −∇f(σ_N)
   lies in T ρ Y·{‖u‖ ≤ 1}, i.e. ‖Y⁺ ∇f(σ_N)‖ ≤ T ρ.
2. Otherwise F is differentiable at its minimiser, and damped Newton runs in y = sig(σ)^r
   (σ = sig(y)^(1/r)): with H the Hessian of the smooth terms in σ and D = diag(dσ/dy) =
   diag(|y|^(1/r − 1)/r), the Jacobian H D + T K is non-singular even where σ_i = 0 (where
   the curvature in σ is infinite), and D (H D + T K)⁻¹ = (H + T K D⁻¹)⁻¹ is positive
   definite, so the step is a descent direction of F; Armijo backtracking on F (with an
   allowance of 8 ulp of F for rounding) keeps every step decreasing F.

It stops when the optimality residual ‖∇F(σ)‖∞ ≤ ``tolerance`` × (‖M̂ s_k‖∞ + T ‖K |s_k|^r‖∞ +
T ρ ‖Y‖_F) (default 1e-12, relative), and raises
:class:`~scara_pin.exceptions.ImplicitSolverError` after ``max_iterations`` (default 50).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, real_scalar
from ..exceptions import GainError, ImplicitSolverError, InvalidInputError
from .controller import diagonal_gain, exponent, nonnegative

#: Default relative tolerance on the optimality residual of the implicit step.
DEFAULT_TOLERANCE = 1e-12
#: Default budget of Newton iterations per tick.
DEFAULT_MAX_ITERATIONS = 50

_EPS = np.finfo(float).eps


@dataclass(frozen=True, kw_only=True, slots=True)
class ImplicitStep:
    """The solution of one implicit step (:mod:`~scara_pin.control.implicit_sliding`, Eq. 2).

    Attributes:
        sigma: σ, the predicted next sliding variable, shape (nv,) [rad/s | m/s].
        iterations: Newton iterations spent (0 when σ was found in closed form).
        residual: the optimality residual ‖∇F(σ)‖∞ reached [N·m | N] (on N: of ∇F's part in N).
        tolerance: the residual required [N·m | N].
    """

    sigma: np.ndarray
    iterations: int
    residual: float
    tolerance: float


def _sig(x: np.ndarray, power: float) -> np.ndarray:
    """sign(x)|x|^power element-wise (unchecked)."""
    return np.copysign(np.abs(x) ** power, x) if power != 1.0 else x.copy()


def _objective(
    m: np.ndarray, s: np.ndarray, sigma: np.ndarray, y: np.ndarray, tk: np.ndarray, r: float, extra: tuple
) -> float:
    """F(σ) (module docstring), y = sig(σ)^r; ``extra`` = (T K_l or None, Y or None, T ρ)."""
    kl, yreg, trho = extra
    d = sigma - s
    value = 0.5 * d.dot(m.dot(d)) + tk.dot(np.abs(y) * np.abs(sigma)) / (1.0 + r)
    if kl is not None:
        value += 0.5 * sigma.dot(kl.dot(sigma))
    if trho > 0:
        value += trho * math.sqrt(float(np.dot(sigma.dot(yreg), sigma.dot(yreg))))
    return float(value)


def _newton(
    m: np.ndarray,
    s: np.ndarray,
    tk: np.ndarray,
    r: float,
    tkl: np.ndarray | None,
    yreg: np.ndarray | None,
    trho: float,
    tol: float,
    start: int,
    limit: int,
) -> tuple[np.ndarray, int, float]:
    """Damped Newton in y = sig(σ)^r on F, F differentiable at its minimiser (module docstring, 2)."""
    n = s.shape[0]
    hk = m if tkl is None else m + tkl
    extra = (tkl, yreg, trho)
    y = _sig(s, r)  # start at σ = s_k
    inv_r = 1.0 / r
    residual = math.inf
    for it in range(start, limit):
        sigma = _sig(y, inv_r)
        grad = m.dot(sigma - s) + tk * y
        hess = hk
        if tkl is not None:
            grad = grad + tkl.dot(sigma)
        if trho > 0:
            yts = sigma.dot(yreg)
            nb = math.sqrt(float(yts.dot(yts)))
            if nb > 0:
                ps = yreg.dot(yts)  # P σ, P = Y Yᵀ
                grad = grad + ps * (trho / nb)
                hess = hk + (trho / nb) * (yreg.dot(yreg.T) - np.outer(ps, ps) / (nb * nb))
        residual = float(np.abs(grad).max())
        if residual <= tol:
            return sigma, it, residual
        dsig = inv_r * np.abs(y) ** (inv_r - 1.0) if r < 1 else np.ones(n)  # dσ/dy
        jac = hess * dsig + np.diag(tk)  # H D + T K
        step = -np.linalg.solve(jac, grad)
        f0 = _objective(m, s, sigma, y, tk, r, extra)
        slope = float((dsig * grad).dot(step))  # dF/dα along the step, < 0
        alpha = 1.0
        while True:
            trial = y + alpha * step
            f1 = _objective(m, s, _sig(trial, inv_r), trial, tk, r, extra)
            if f1 <= f0 + 1e-4 * alpha * slope + 8 * _EPS * abs(f0) or alpha < 1e-12:
                break
            alpha *= 0.5
        y = trial
    raise ImplicitSolverError(limit, residual, tol)


def _on_null_set(
    m: np.ndarray,
    s: np.ndarray,
    tk: np.ndarray,
    r: float,
    tkl: np.ndarray | None,
    yreg: np.ndarray,
    z: np.ndarray,
    tol: float,
    limit: int,
) -> tuple[np.ndarray, int]:
    """The minimiser of the smooth part f of F on N = span(z) (z orthonormal, (n, d)), and the iterations.

    When N has a basis of columns with disjoint supports (N of dimension 1, or N spanned by the
    coordinates of the rows of Y that are zero: regulation, where only gravity is left), f on N
    is the same smooth problem in d variables, with M' = ZᵀM̂Z, s' = M'⁻¹ZᵀM̂s_k and
    T k'_j = Σ_i T k_i |Z_ij|^(r+1), solved by :func:`_newton`. Otherwise (not met on the SCARA
    in the tests) damped Newton on N with the curvature capped at |σ_i| ≥ 1e-12 ‖s_k‖∞, which
    may stall and then raise ImplicitSolverError.
    """
    d = z.shape[1]
    zero_rows = np.flatnonzero(~np.any(yreg, axis=1))
    if zero_rows.size == d:
        z = np.eye(s.shape[0])[:, zero_rows]
    if zero_rows.size == d or d == 1:
        mr = z.T.dot(m).dot(z)
        sr = np.linalg.solve(mr, z.T.dot(m.dot(s)))
        tkr = (np.abs(z) ** (1.0 + r)).T.dot(tk)
        klr = None if tkl is None else z.T.dot(tkl).dot(z)
        zr, it, _ = _newton(mr, sr, tkr, r, klr, None, 0.0, tol / math.sqrt(d), 0, limit)
        return z.dot(zr), it
    sigma = z.dot(z.T.dot(s))
    cap = 1e-12 * float(np.abs(s).max())
    hk = m if tkl is None else m + tkl
    for it in range(limit):
        grad = m.dot(sigma - s) + tk * _sig(sigma, r) + (0.0 if tkl is None else tkl.dot(sigma))
        gz = z.T.dot(grad)
        if float(np.abs(z.dot(gz)).max()) <= tol:
            return sigma, it
        curv = tk * r * np.maximum(np.abs(sigma), cap) ** (r - 1.0) if r < 1 else tk
        step = -z.dot(np.linalg.solve(z.T.dot(hk + np.diag(curv)).dot(z), gz))
        f0 = _objective(m, s, sigma, _sig(sigma, r), tk, r, (tkl, None, 0.0))
        slope = float(grad.dot(step))
        alpha = 1.0
        while alpha > 1e-12:
            trial = sigma + alpha * step
            f1 = _objective(m, s, trial, _sig(trial, r), tk, r, (tkl, None, 0.0))
            if f1 <= f0 + 1e-4 * alpha * slope + 8 * _EPS * abs(f0):
                break
            alpha *= 0.5
        if np.array_equal(trial, sigma):
            return sigma, it + 1
        sigma = trial
    return sigma, limit


def solve_unchecked(
    m: np.ndarray,
    s: np.ndarray,
    dt: float,
    k: np.ndarray,
    r: float,
    kl: np.ndarray | None,
    yreg: np.ndarray | None,
    rho: float,
    tolerance: float,
    max_iterations: int,
) -> ImplicitStep:
    """The unchecked core of :func:`implicit_sliding_step` (module docstring)."""
    n = s.shape[0]
    tk = dt * k
    trho = dt * rho if yreg is not None else 0.0
    tkl = None if kl is None else dt * kl
    scale = float(np.abs(m.dot(s)).max() + np.abs(tk * np.abs(s) ** r).max())
    if trho > 0:
        scale += trho * float(np.linalg.norm(yreg))
    tol = tolerance * max(scale, 1e-300)
    if not np.any(s):
        return ImplicitStep(sigma=np.zeros(n), iterations=0, residual=0.0, tolerance=tol)
    iterations = 0
    if trho > 0:
        u, sv, _ = np.linalg.svd(yreg, full_matrices=True)
        rank = int(np.sum(sv > 1e-12 * sv[0])) if sv.size and sv[0] > 0 else 0
        if rank == 0:
            trho = 0.0  # Y = 0: no robust term this tick
        else:
            z = u[:, rank:]
            if z.shape[1] == 0:
                sigma_n = np.zeros(n)
            else:
                sigma_n, iterations = _on_null_set(m, s, tk, r, tkl, yreg, z, tol, max_iterations)
            grad = m.dot(sigma_n - s) + tk * _sig(sigma_n, r) + (0.0 if tkl is None else tkl.dot(sigma_n))
            dual = np.linalg.norm(u[:, :rank].T.dot(grad) / sv[:rank])  # ‖Y⁺ ∇f‖, the least ‖u‖
            if dual <= trho:
                residual = float(np.abs(z.dot(z.T.dot(grad))).max()) if z.shape[1] else 0.0
                if residual > tol:
                    raise ImplicitSolverError(iterations, residual, tol)
                return ImplicitStep(sigma=sigma_n, iterations=iterations, residual=residual, tolerance=tol)
    sigma, it, residual = _newton(m, s, tk, r, tkl, yreg, trho, tol, iterations, max_iterations)
    return ImplicitStep(sigma=sigma, iterations=it, residual=residual, tolerance=tol)


def diagonal_k(k: ArrayLike, n: int) -> np.ndarray:
    """The diagonal (n,) of a positive diagonal K, or GainError (a full K can give several solutions).

    Args:
        k: K, scalar, (n,) or a diagonal (n, n) [N·m/(rad/s)^r].
        n: number of joints.
    """
    mat = diagonal_gain("k", k, n)
    diag = np.diag(mat).copy()
    if not np.array_equal(mat, np.diag(diag)):
        raise GainError("k", mat, "a diagonal K (with a full K the implicit equation can have several solutions)")
    return diag


def implicit_sliding_step(
    mass: ArrayLike,
    s: ArrayLike,
    dt: float,
    k: ArrayLike,
    r: float,
    *,
    y: ArrayLike | None = None,
    rho: float = 0.0,
    k_linear: ArrayLike = 0.0,
    tolerance: float = DEFAULT_TOLERANCE,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
) -> ImplicitStep:
    """σ solving M̂ (σ − s) + T K sig(σ)^r + T K_l σ + T ρ Y ∂‖Yᵀσ‖ ∋ 0 (the module docstring).

    Args:
        mass: M̂, symmetric positive definite, shape (n, n) [kg·m² | kg].
        s: the sampled sliding variable s_k, shape (n,) [rad/s | m/s].
        dt: the sampling period T > 0 [s].
        k: K, positive and diagonal (scalar, (n,) or a diagonal (n, n)) [N·m/(rad/s)^r].
        r: exponent of the reaching term, 0 < r ≤ 1.
        y: the regressor Y frozen at the tick, shape (n, m); needed when ρ > 0.
        rho: ρ ≥ 0 [units of θ].
        k_linear: K_l, positive semi-definite [N·m·s/rad].
        tolerance: relative tolerance on the optimality residual, in (0, 1).
        max_iterations: Newton budget ≥ 1.

    Returns:
        The :class:`ImplicitStep` (σ, iterations, residual, absolute tolerance).

    Raises:
        ~scara_pin.exceptions.InvalidInputError: a wrong shape or value (GainError for gains,
            including a full K); ``mass`` not symmetric positive definite.
        ~scara_pin.exceptions.ImplicitSolverError: the tolerance not reached.
    """
    m = as_array("mass", mass, (None, None))
    if m.ndim != 2 or m.shape[0] != m.shape[1]:
        raise InvalidInputError("mass", mass, "a square (n, n) matrix", f"shape {m.shape}")
    n = m.shape[0]
    if not np.allclose(m, m.T, rtol=0, atol=1e-12 * max(1.0, float(np.abs(m).max()))):
        raise InvalidInputError("mass", mass, "a symmetric positive definite matrix", "not symmetric")
    try:
        np.linalg.cholesky(m)
    except np.linalg.LinAlgError:
        raise InvalidInputError("mass", mass, "a symmetric positive definite matrix", "not positive definite") from None
    sv = as_vector("s", s, n)
    dt = real_scalar("dt", dt, "a sampling period > 0 [s]")
    if not (math.isfinite(dt) and dt > 0):
        raise InvalidInputError("dt", dt, "a sampling period > 0 [s]")
    kd = diagonal_k(k, n)
    r = exponent("r", r, 0.0, 1.0)
    rho = nonnegative("rho", rho)
    kl = diagonal_gain("k_linear", k_linear, n, allow_zero=True)
    yreg = None if y is None else as_array("y", y, (None, None))
    if yreg is not None and (yreg.ndim != 2 or yreg.shape[0] != n):
        raise InvalidInputError("y", y, f"a regressor of shape ({n}, m)", f"shape {yreg.shape}")
    if rho > 0 and yreg is None:
        raise GainError("rho", rho, "0 when no regressor y is given")
    tolerance = real_scalar("tolerance", tolerance, "a relative tolerance in (0, 1)")
    if not 0 < tolerance < 1:
        raise InvalidInputError("tolerance", tolerance, "a relative tolerance in (0, 1)")
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) or max_iterations < 1:
        raise InvalidInputError("max_iterations", max_iterations, "an integer ≥ 1")
    return solve_unchecked(m, sv, dt, kd, r, kl if np.any(kl) else None, yreg, rho, tolerance, max_iterations)
