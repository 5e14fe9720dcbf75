"""Implicit (backward-Euler) terminal sliding control: the paper's law without the sampled chattering.

The explicit law of :mod:`~scara_pin.control.terminal_sliding` evaluates −K sig(s)^r and the
robust term at the sampled s_k and holds them for the period T. With r < 1 the slope of
sig(s)^r is infinite at s = 0, so s = 0 is unstable under that sampling at every T and the
torque settles into a limit cycle (issue 11, "Between the ticks"). Here, after Acary &
Brogliato (Syst. Control Lett. 59, 2010), Brogliato & Polyakov (IJRNC 31, 2021), Xiong et al.
(arXiv:1905.00707) and Polyakov, Efimov & Brogliato (SIAM J. Control Optim., 2019), the law is
evaluated at the *predicted next* sliding variable σ ≈ s_{k+1} instead.

The prediction. On the nominal model, M̂ ṡ = τ − (M̂ q̈r + Ĉ q̇r + Ĝ) − Ĉ s (+ the model error).
Over one tick, with the torque held, s_{k+1} ≈ s_k + T M̂⁻¹ (τ − Y θ0), so the torque

    τ = Y θ0 + M̂ (σ − s_k) / T                                           (1)

makes the predicted s_{k+1} equal σ. Backward Euler of the reaching law
M̂ ṡ = −K sig(s)^r − K_l s − w(s) then asks for σ with

    M̂ (σ − s_k) + T K sig(σ)^r + T K_l σ + T ρ Y u = 0,   u ∈ ∂‖Yᵀσ‖      (2)

(u = Yᵀσ/‖Yᵀσ‖ if Yᵀσ ≠ 0, any ‖u‖ ≤ 1 otherwise: the set-valued robust term), Y = Y(q, q̇,
q̇r, q̈r) frozen at the tick. The Ĉ s term is left out of the prediction: the Lyapunov argument
does not need it (Ṁ − 2C is skew), and it vanishes with s.

Why σ is unique. (2) is 0 ∈ ∂F(σ) for

    F(σ) = ½ (σ − s_k)ᵀ M̂ (σ − s_k) + T Σ_i k_i |σ_i|^(r+1) / (r+1) + ½ T σᵀ K_l σ + T ρ ‖Yᵀσ‖,

whose first term is strictly convex (M̂ symmetric positive definite), the second convex for
a *diagonal* K > 0 (a sum of convex functions of one coordinate each), the last two convex.
F is strictly convex and coercive, so it has exactly one minimiser. A full K is refused
(:class:`~scara_pin.exceptions.GainError`): K sig(σ)^r is then no gradient and (2) can have
several solutions. Substituting (2) into (1) gives τ = Y θ0 − K sig(σ)^r − K_l σ − ρ Y u: the
paper's law evaluated at σ, bounded by construction.

What is and is not implicit. The reaching term, the linear reaching term and the robust term
are implicit. The surface's own power term (Λ q̃^p in q̇r, and q̈r) is **not**: s_k, q̇r, q̈r
are the explicit law's, with the same ε band (:class:`TerminalSlidingController.references`).

The solver: :mod:`~scara_pin.control.implicit_step` (Newton on F, to a relative optimality
residual of 1e-12 by default, or :class:`~scara_pin.exceptions.ImplicitSolverError`).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import real_scalar
from ..exceptions import GainError, ImplicitSolverError, InvalidInputError
from ..model.dynamics import reference_torque
from ..model.robot import Robot, as_robot
from .controller import CheckedCall, Controller, ReferencePoint, memoryless, nominal_robot, nonnegative
from .gains import ITSM_TUNED
from .implicit_step import DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE, ImplicitStep, diagonal_k, step_parameters
from .laws import implicit, tsm
from .registry import Law, StateLaw, register
from .terminal_sliding import (
    DEFAULT_EPSILON,
    PAPER_K,
    PAPER_LAMBDA,
    PAPER_P,
    PAPER_R,
    PAPER_RHO,
    RegressorFn,
    TerminalSlidingController,
    with_closed_form,
)


class ImplicitTerminalSlidingController(CheckedCall):
    """Terminal sliding control with the implicit (backward-Euler) reaching and robust terms.

    Same surface, gains and regressor conventions as
    :class:`~scara_pin.control.terminal_sliding.TerminalSlidingController`; the torque is
    Eq. (1) of the module docstring with σ from Eq. (2). ``name`` is ``"ITSM"``.

    Args:
        robot: the controller's nominal Robot (never the plant).
        k: K, positive and **diagonal** [N·m/(rad/s)^r]; a full K raises GainError.
        lam: Λ, diagonal positive definite [1/s · rad^(1−p)].
        rho: ρ ≥ 0, the bound on ‖θ0 − θ‖ [units of θ].
        p: exponent of the sliding surface, 1/2 < p ≤ 1 (explicit, as in TSM).
        r: exponent of the reaching term, 0 < r ≤ 1 (implicit).
        dt: the sampling period T > 0 the prediction uses [s]; the simulator's ``dt``.
        regressor: Y(q, q̇, q̇r, q̈r) → (nv, m), as for TSM; needed when ρ > 0.
        theta0: nominal base parameters θ0, shape (m,).
        epsilon: the singularity band of q̈r [rad | m].
        alpha: α ≥ 0 of the global fast surface (explicit) [1/s].
        k_linear: K_l ≥ 0, the linear reaching term (implicit) [N·m·s/rad].
        tolerance: relative tolerance of the step's optimality residual (module docstring).
        max_iterations: Newton budget per tick.
        robust_columns: the columns of Y the robust term carries (indices or names of
            :data:`scara_pin.model.scara_regressor.COLUMNS`); default None, all of them. The
            step then uses Y_c in place of Y in Eq. (2) (docs/controllers.md, "The robust
            term's columns").

    Attributes:
        robot: the nominal robot; ``sliding_variable``: the last s_k, (nv,);
        ``predicted``: the last σ, (nv,); ``last_step``: the last :class:`ImplicitStep`.
    """

    name = "ITSM"

    def __init__(
        self,
        robot: Robot,
        k: ArrayLike = PAPER_K,
        lam: ArrayLike = PAPER_LAMBDA,
        rho: float = PAPER_RHO,
        p: float = PAPER_P,
        r: float = PAPER_R,
        *,
        dt: float = 1e-3,
        regressor: RegressorFn | None = None,
        theta0: ArrayLike | None = None,
        epsilon: float = DEFAULT_EPSILON,
        alpha: ArrayLike = 0.0,
        k_linear: ArrayLike = 0.0,
        tolerance: float = DEFAULT_TOLERANCE,
        max_iterations: int = DEFAULT_MAX_ITERATIONS,
        robust_columns: object = None,
    ) -> None:
        n = nominal_robot(robot).nv
        self.robot = robot
        self.k_diag = diagonal_k(k, n)
        # the surface (explicit) and every other gain check: TSM's, with ρ there 0
        self._surface = TerminalSlidingController(
            robot, k=self.k_diag, lam=lam, rho=0.0, p=p, r=r, epsilon=epsilon, alpha=alpha, k_linear=k_linear
        )
        self.p, self.r = self._surface.p, self._surface.r
        self.k, self.lam, self.alpha = self._surface.k, self._surface.lam, self._surface.alpha
        self.k_linear = self._surface.k_linear
        self.epsilon = self._surface.epsilon
        self.rho = nonnegative("rho", rho)
        self.dt = real_scalar("dt", dt, "a sampling period > 0 [s]", error=GainError)
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise GainError("dt", dt, "a sampling period > 0 [s]")
        self.tolerance = real_scalar("tolerance", tolerance, "a relative tolerance in (0, 1)", error=GainError)
        if not 0 < self.tolerance < 1:
            raise GainError("tolerance", tolerance, "a relative tolerance in (0, 1)")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) or max_iterations < 1:
            raise GainError("max_iterations", max_iterations, "an integer ≥ 1")
        self.max_iterations = max_iterations
        if (regressor is None) != (theta0 is None):
            raise GainError("theta0", theta0, "given together with regressor (both or neither)")
        if self.rho > 0 and regressor is None:
            raise GainError("rho", rho, "0 when no regressor is given (the robust term needs Y)")
        if regressor is not None:
            # TSM's checks of the regressor, θ0 (shape, columns, finiteness) and the robust columns
            checked = TerminalSlidingController(
                robot,
                k=self.k_diag,
                lam=lam,
                rho=0.0,
                regressor=regressor,
                theta0=theta0,
                robust_columns=robust_columns,
            )
            self.theta0 = np.array(theta0, dtype=float)
            self.robust_columns = checked.robust_columns
        elif robust_columns is not None:
            raise GainError("robust_columns", robust_columns, "None when no regressor is given")
        else:
            self.theta0 = self.robust_columns = None
        self.regressor = regressor
        self._y_lists = getattr(regressor, "unchecked", None)
        # the compiled step's parameters (laws.implicit): the robust columns as a mask on Y
        self._m = 1 if self.theta0 is None else self.theta0.shape[0]
        mask = np.ones(self._m)
        if self.robust_columns is not None:
            mask[:] = 0.0
            mask[list(self.robust_columns)] = 1.0
        kl = self.k_linear if np.any(self.k_linear) else None
        rho_used = self.rho if regressor is not None else 0.0
        self._params = step_parameters(
            n, self.dt, self.k_diag, self.r, kl, mask, rho_used, self.tolerance, self.max_iterations
        )
        self._no_y = np.zeros((n, 1))
        self._yts = np.empty(self._m)
        self.reset()

    def reset(self) -> None:
        """Forget the last sliding variable and step (the step's warm start included)."""
        n = self.robot.nv
        self.sliding_variable = np.zeros(n)
        self.predicted = np.zeros(n)
        self.last_step: ImplicitStep | None = None
        self._work = implicit.workspace(n, self._m)

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """τ = Y θ0 + M̂ (σ − s_k)/T, shape (nv,) [N·m | N] (module docstring, Eqs. 1–2).

        The hot path; the :class:`~scara_pin.control.controller.Controller` contract (finite
        float64 arrays, not re-checked).

        Args:
            t: time [s] (unused).
            q: measured configuration, shape (nq,) [rad | m].
            v: measured velocity q̇, shape (nv,) [rad/s | m/s].
            reference: the desired q_d, q̇_d, q̈_d at ``t``.

        Raises:
            ~scara_pin.exceptions.ImplicitSolverError: the step did not converge.
        """
        s, v_r, a_r = self._surface.references(q, v, reference)
        model, data = self.robot.model, self.robot.data
        m = np.ascontiguousarray(pin.crba(model, data, q))
        n = s.shape[0]
        if self.regressor is None:
            y = self._no_y
            tau = np.array(reference_torque(model, data, q, v, v_r, a_r))
        else:
            if self._y_lists is not None:
                y = self._y_lists(q.tolist(), v.tolist(), v_r.tolist(), a_r.tolist())
            else:
                y = np.ascontiguousarray(self.regressor(q, v, v_r, a_r), dtype=float)
            tau = np.empty(n)
            tsm.robust_model_exact(y, self.theta0, s, self._params[2], 0.0, 0.0, self._yts, tau)  # Y θ0
        ok, iterations, residual, tol = implicit.implicit_torque(m, s, y, self._params, tau, self._work, n, y.shape[1])
        if not ok:
            raise ImplicitSolverError(iterations, residual, tol)
        sigma = self._work[0][20].copy()
        self.sliding_variable = s
        self.predicted = sigma
        self.last_step = ImplicitStep(sigma=sigma, iterations=iterations, residual=residual, tolerance=tol)
        return tau


def linearisation(controller: ImplicitTerminalSlidingController, nominal: Robot) -> tuple[StateLaw, str]:
    """The implicit TSM's linearisation at s = 0 (:mod:`scara_pin.control.registry`).

    For r < 1, dσ/ds = 0 at s = 0: the law is deadbeat, τ = Y θ0 − M̂ s / T, on the surface
    of the explicit TSM with ρ = 0; for r = 1 and ρ = 0 the step is linear and the law is its own.

    Args:
        controller: the ITSM.
        nominal: its nominal robot (M̂ of the deadbeat law).

    Raises:
        InvalidInputError: r = 1 with ρ > 0 (σ(s) has no derivative at 0).
    """
    as_robot("nominal", nominal)
    ctrl = controller
    if ctrl.r == 1.0:
        if ctrl.rho > 0:
            raise InvalidInputError(
                "controller", ctrl, "an ITSM with r < 1 or ρ = 0 (with r = 1 and ρ > 0, σ(s) has no derivative at 0)"
            )
        return memoryless(ctrl), "the ITSM's own law (linear step for r = 1, ρ = 0)"
    surface = TerminalSlidingController(
        nominal, k=ctrl.k, lam=ctrl.lam, rho=0.0, p=ctrl.p, r=ctrl.r, epsilon=ctrl.epsilon, alpha=ctrl.alpha
    )
    model, data = nominal.model, nominal.data

    def deadbeat(q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        s, v_r, a_r = surface.references(q, v, reference)
        if ctrl.regressor is None:
            tau0 = reference_torque(model, data, q, v, v_r, a_r)
        else:
            tau0 = np.asarray(ctrl.regressor(q, v, v_r, a_r)).dot(ctrl.theta0)
        return tau0 - pin.crba(model, data, q).dot(s) / ctrl.dt

    return deadbeat, "deadbeat: dσ/ds = 0 at s = 0 for r < 1, τ = Y θ0 − M̂ s/T"


def _itsm(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:
    return ImplicitTerminalSlidingController(nominal, dt=dt, **with_closed_form(nominal, options))


def _itsm_tuned(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:
    return ImplicitTerminalSlidingController(nominal, dt=dt, **with_closed_form(nominal, {**ITSM_TUNED, **options}))


#: The implicit terminal sliding law in the registry: the batch engines' form "itsm".
LAW = Law(family="ITSM", controller_type=ImplicitTerminalSlidingController, batch="itsm", linearise=linearisation)
register("ITSM", _itsm, law=LAW, summary="implicit (backward-Euler) TSM, the paper's gains", aliases=("implicit",))
register("ITSM-tuned", _itsm_tuned, law=LAW, summary="implicit TSM with the gains retuned on the circle (gains.py)")
