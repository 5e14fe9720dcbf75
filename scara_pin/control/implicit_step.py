"""The implicit terminal sliding step's checked entry point and result (the step itself: :mod:`.laws.implicit`).

σ solves M̂ (σ − s_k) + T K sig(σ)^r + T K_l σ + T ρ Y ∂‖Yᵀσ‖ ∋ 0, the equation (2) of
:mod:`~scara_pin.control.implicit_sliding`: the unique minimiser of a strictly convex F. The
method, and its one implementation, compiled and shared with the batch kernel, are in
:mod:`scara_pin.control.laws.implicit`; here are the checks of the public call
(:func:`implicit_sliding_step`), the unchecked call the controllers make
(:func:`solve_unchecked`) and the result (:class:`ImplicitStep`).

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
from .laws import implicit

#: Default relative tolerance on the optimality residual of the implicit step.
DEFAULT_TOLERANCE = 1e-12
#: Default budget of Newton iterations per tick (per smooth solve on the λ path).
DEFAULT_MAX_ITERATIONS = 50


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


def step_parameters(
    n: int, dt: float, k: np.ndarray, r: float, kl: np.ndarray | None, mask: np.ndarray, rho: float,
    tolerance: float, max_iterations: int,
) -> tuple:  # fmt: skip
    """The compiled step's ``params`` (:func:`scara_pin.control.laws.implicit.implicit_torque`).

    (T K (n,), T K_l (n, n), the robust columns' mask (m,), T [s], r, T ρ, tolerance, budget,
    K_l ≠ 0), T K, T K_l and T ρ formed as the batch kernel forms them.
    """
    tkl = np.zeros((n, n)) if kl is None else np.ascontiguousarray(dt * kl)
    args = (np.ascontiguousarray(dt * k), tkl, np.ascontiguousarray(mask, dtype=float), float(dt), float(r))
    return (*args, dt * rho, float(tolerance), int(max_iterations), kl is not None)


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
    work: tuple | None = None,
) -> ImplicitStep:
    """The unchecked core of :func:`implicit_sliding_step`: the compiled step on (n,) and (n, m) arrays.

    ``work``: the compiled step's scratch (:func:`scara_pin.control.laws.implicit.workspace`),
    whose σ row is the warm start and is updated; default a new one (a start at s_k).

    Raises:
        ~scara_pin.exceptions.ImplicitSolverError: the tolerance not reached.
    """
    n = s.shape[0]
    if yreg is None:  # no robust term: Y unused, of the workspace's width
        y, rho = np.zeros((n, 1 if work is None else work[2].shape[0])), 0.0
    else:
        y = np.ascontiguousarray(yreg, dtype=float)
    mp = y.shape[1]
    work = implicit.workspace(n, mp) if work is None else work
    params = step_parameters(n, dt, k, r, kl, np.ones(mp), rho, tolerance, max_iterations)
    tau = np.zeros(n)
    mc = np.ascontiguousarray(m, dtype=float)
    ok, iterations, residual, tol = implicit.implicit_torque(
        mc, np.ascontiguousarray(s, float), y, params, tau, work, n, mp
    )
    if not ok:
        raise ImplicitSolverError(iterations, residual, tol)
    return ImplicitStep(sigma=work[0][20].copy(), iterations=iterations, residual=residual, tolerance=tol)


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
