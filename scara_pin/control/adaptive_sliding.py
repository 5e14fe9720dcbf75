"""Adaptive terminal sliding control: the TSM law on an estimate θ̂ that Slotine–Li adaptation updates.

The sliding variable s, q̇r and q̈r are exactly those of
:class:`~scara_pin.control.terminal_sliding.TerminalSlidingController` (this class is one, and
calls its law), with Y θ = M q̈r + C q̇r + G on the base parameters θ and s = q̇ − q̇r:

    τ    = Y(q, q̇, q̇r, q̈r) θ̂ − K s^r − K_l s  (+ w, the robust term, if ρ > 0)
    θ̂̇   = −Γ Yᵀ s,   θ̂ kept in the box [θ_min, θ_max]

Why this sign. On the plant M q̈ + C q̇ + G = τ, M ṡ = τ − C s − Y θ, so with θ̃ = θ̂ − θ,
Ṁ − 2C skew-symmetric and V = ½ sᵀ M s + ½ θ̃ᵀ Γ⁻¹ θ̃,

    V̇ = sᵀ(Y θ̃ − K s^r − K_l s + w) + θ̃ᵀ Γ⁻¹ θ̂̇ = −sᵀ K s^r − sᵀ K_l s − ρ‖Yᵀs‖ + θ̃ᵀ (Yᵀ s + Γ⁻¹ θ̂̇),

and θ̂̇ = −Γ Yᵀ s cancels the last term: V̇ ≤ −sᵀ K s^r ≤ 0 (K diagonal positive, so
sᵀ K s^r = Σ k_i |s_i|^(1+r)). s → 0, and then q̃ → 0 in finite time on the surface (Eq. 8).
θ̂ → θ needs persistent excitation of Y along the path; without it θ̂ only stays bounded.

Projection. Γ must be diagonal (positive semi-definite: Γ_ii = 0 freezes θ̂_i at θ0_i). Each
θ̂_i is clipped to [θ_min,i, θ_max,i]; if the plant's θ lies in the box, the clip is the
projection onto the box in the Γ⁻¹-weighted norm (separable for a diagonal Γ), so it never
increases ½ θ̃ᵀ Γ⁻¹ θ̃, and in continuous time it only stops the motion of a θ̂_i at a bound
moving outward, where θ̃_i (Yᵀs)_i ≤ 0: V̇ stays ≤ −sᵀ K s^r. A full Γ has no such property.
Default box: θ0 ∓ ``bound``·|θ0| (``bound`` = 0.5, wider than the ±35 % experiments); a
parameter with θ0_i = 0 (the SCARA's Ia2, Ia3) then has the box {0} and is not adapted.

Discretisation. The controller runs every T = ``dt`` (zero-order hold). At tick k it applies
τ_k with θ̂_k, then steps by explicit Euler and clips:

    θ̂_{k+1} = clip(θ̂_k − T Γ Yₖᵀ s_k, θ_min, θ_max)

(Y_k, s_k from the tick's measurement). ``compute`` therefore advances θ̂ once a call and
assumes it is called once every ``dt``, as the simulator does.

Default r = 1. The paper's r = 9/11 at T = 1 ms settles into a period-2 limit cycle (issue 11):
s and q̃̇ alternate in sign every tick on joints 2–4 (about 0.02 rad/s in s). q̈r contains
−Λ φ'(q̃) q̃̇, so the ZZ, Ia columns of Y alternate in step with s and the product Yᵀs has a
non-zero mean: the estimate drifts to its bounds (measured on the +35 % circle: ZZ2R, ZZ3R,
Ia4, M4 at their upper bounds within 3 s, stationary error 5.1e-6 m against 3.6e-7 m without
adaptation). With r = 1 the reaching term is linear near s = 0, the sampled loop is stable
(T·eig(M⁻¹K) ≈ 1.2 < 2 on the paper's left elbow) and does not chatter; the surface keeps its
terminal exponent p = 9/11. Pass ``r=PAPER_R`` for the paper's reaching law.

Default Γ. Γ = γ diag(θ0_i²), so ½ θ̃ᵀ Γ⁻¹ θ̃ = Σ (θ̃_i/θ0_i)² / (2γ) weighs relative errors alike
and the relative estimate θ̂_i/θ0_i moves at −γ θ0_i (Yᵀs)_i. γ = :data:`DEFAULT_ADAPTATION_RATE`
was tuned on the paper's circle alone (docs/controllers.md, "Adaptive terminal sliding";
``benchmarks/compare_adaptive.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .._validation import real_array, real_scalar
from ..exceptions import GainError, InvalidInputError
from ..model.robot import Robot, as_robot
from . import terminal_sliding
from .controller import Controller, ReferencePoint, diagonal_gain, nonnegative
from .laws.atsm import adapt_exact
from .registry import Law, register
from .terminal_sliding import (
    DEFAULT_EPSILON,
    PAPER_K,
    PAPER_LAMBDA,
    PAPER_P,
    RegressorFn,
    TerminalSlidingController,
    with_closed_form,
)

#: Default γ of Γ = γ diag(θ0²) [1/J]: tuned on the paper's circle (module docstring).
DEFAULT_ADAPTATION_RATE = 1e4
#: Default reaching exponent r: 1, a linear reaching term on the terminal surface (module docstring).
DEFAULT_R = 1.0
#: Default half-width of the parameter box, relative to |θ0| [dimensionless].
DEFAULT_BOUND = 0.5


def scaled_gamma(theta0: ArrayLike, rate: float = DEFAULT_ADAPTATION_RATE) -> np.ndarray:
    """The diagonal of the default adaptation gain, Γ_ii = γ θ0_i².

    Args:
        theta0: nominal base parameters θ0, shape (m,) [units of θ].
        rate: γ ≥ 0 [1/J].

    Returns:
        diag(Γ), shape (m,) [(units of θ)²/J].

    Raises:
        ~scara_pin.exceptions.GainError: ``theta0`` not finite reals, or ``rate`` not a finite
            number ≥ 0, or γ θ0_i² beyond float64 (θ0 near 1e154).
    """
    theta = real_array("theta0", theta0, "finite base parameters θ0, shape (m,)", error=GainError)
    if theta.ndim != 1 or not np.all(np.isfinite(theta)):
        raise GainError("theta0", theta0, "finite base parameters θ0, shape (m,)")
    rate = nonnegative("rate", rate)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is named below, not warned
        gamma = rate * theta * theta
    if not np.all(np.isfinite(gamma)):
        raise GainError("theta0", theta0, f"base parameters whose squares times γ = {rate:g} are finite in float64")
    return gamma


def _box_side(name: str, value: object, default: np.ndarray) -> np.ndarray:
    """One side of the parameter box, (m,) finite, or ``default`` when ``value`` is None."""
    if value is None:
        return default
    m = default.shape[0]
    expected = f"finite parameter bounds, shape ({m},) in the regressor's column order"
    arr = real_array(name, value, expected, error=GainError)
    if arr.shape != (m,):
        raise GainError(name, value, expected, f"shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise GainError(name, value, expected, "non-finite entries")
    return arr


class AdaptiveTerminalSlidingController(TerminalSlidingController):
    """Terminal sliding control with Slotine–Li adaptation of the base parameters (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        k: K, diagonal positive definite [N·m/(rad/s)^r].
        lam: Λ, diagonal positive definite [1/s · rad^(1−p)].
        p: exponent of the sliding surface, 1/2 < p ≤ 1.
        r: exponent of the reaching term, 0 < r ≤ 1; default 1 (module docstring).
        regressor: Y(q, q̇, q̇r, q̈r) → (nv, m), the base-parameter Slotine–Li regressor
            (e.g. :func:`scara_pin.model.scara_regressor.regressor`); required.
        theta0: nominal base parameters θ0, shape (m,), the initial estimate; required.
        gamma: Γ, diagonal positive semi-definite, a scalar (γ I), (m,) or (m, m) [(units of
            θ)²/J]; default ``scaled_gamma(theta0)``.
        dt: the controller's period T, the Euler step of the adaptation [s].
        theta_min: lower bounds of θ̂, (m,); default θ0 − bound·|θ0| [units of θ].
        theta_max: upper bounds of θ̂, (m,); default θ0 + bound·|θ0| [units of θ].
        bound: half-width of the default box relative to |θ0|, ≥ 0.
        rho: ρ ≥ 0 of the robust term around θ̂ (default 0: the adaptation replaces it).
        epsilon: the singularity band of q̈r [rad | m].
        boundary_layer: smoothing of the robust term, ≥ 0.
        alpha: α of the global fast surface, diagonal ≥ 0 [1/s].
        k_linear: K_l, the linear reaching term, positive semi-definite [N·m·s/rad].
        robust_columns: the columns of Y the robust term carries (as for
            :class:`~scara_pin.control.terminal_sliding.TerminalSlidingController`); default
            None, all of them.
        record: keep θ̂_k of every tick in ``theta_history``.

    Attributes:
        gamma: Γ, (m, m); ``theta_min``, ``theta_max``: the box; ``theta_history``: θ̂_k of
        every tick since :meth:`reset` when ``record`` is true, else empty. The current
        estimate θ̂ is the property :attr:`theta_hat`.

    Raises:
        ~scara_pin.exceptions.GainError: a bad gain (named), a non-diagonal or negative Γ, a box
            not containing θ0 (θ_min ≤ θ0 ≤ θ_max), a missing regressor or θ0.
    """

    def __init__(
        self,
        robot: Robot,
        k: ArrayLike = PAPER_K,
        lam: ArrayLike = PAPER_LAMBDA,
        p: float = PAPER_P,
        r: float = DEFAULT_R,
        *,
        regressor: RegressorFn,
        theta0: ArrayLike,
        gamma: ArrayLike | None = None,
        dt: float = 1e-3,
        theta_min: ArrayLike | None = None,
        theta_max: ArrayLike | None = None,
        bound: float = DEFAULT_BOUND,
        rho: float = 0.0,
        epsilon: float = DEFAULT_EPSILON,
        boundary_layer: float = 0.0,
        alpha: ArrayLike = 0.0,
        k_linear: ArrayLike = 0.0,
        robust_columns: object = None,
        record: bool = False,
    ) -> None:
        as_robot("robot", robot)
        if regressor is None or theta0 is None:
            raise GainError(
                "regressor" if regressor is None else "theta0", None, "given: the adaptation needs Y and θ0"
            )
        super().__init__(
            robot,
            k,
            lam,
            rho,
            p,
            r,
            regressor=regressor,
            theta0=theta0,
            epsilon=epsilon,
            boundary_layer=boundary_layer,
            alpha=alpha,
            k_linear=k_linear,
            robust_columns=robust_columns,
        )
        self.name = "ATSM"
        if self._k_diag is None:
            raise GainError("k", self.k, "a diagonal K (sᵀ K s^r ≥ 0 needs it; module docstring)")
        theta = self.theta0
        m = theta.shape[0]
        self.dt = real_scalar("dt", dt, "a sampling period > 0 [s]")
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise InvalidInputError("dt", dt, "a finite sampling period > 0 [s]")
        self.gamma = diagonal_gain("gamma", scaled_gamma(theta) if gamma is None else gamma, m, allow_zero=True)
        if not np.array_equal(self.gamma, np.diag(np.diag(self.gamma))):
            raise GainError("gamma", self.gamma, "a diagonal Γ (the box projection keeps V non-increasing only then)")
        bound = nonnegative("bound", bound)
        self.theta_min = _box_side("theta_min", theta_min, theta - bound * np.abs(theta))
        self.theta_max = _box_side("theta_max", theta_max, theta + bound * np.abs(theta))
        # θ_min ≤ θ0 ≤ θ_max, so θ_min ≤ θ_max too
        for name, bad in (("theta_min", self.theta_min > theta), ("theta_max", self.theta_max < theta)):
            if np.any(bad):
                raise GainError(name, getattr(self, name), f"a box containing theta0 {theta.tolist()}")
        if not isinstance(record, bool):
            raise GainError("record", record, "True or False")
        self.record = record
        self._step = self.dt * np.diag(self.gamma)  # T diag(Γ)
        self._theta_hat = theta.copy()
        self.theta_history: list[np.ndarray] = []

    @property
    def theta_hat(self) -> np.ndarray:
        """The current estimate θ̂, shape (m,) [units of θ] (a copy)."""
        return self._theta_hat.copy()

    def reset(self) -> None:
        """Forget the last sliding variable and the recorded history; θ̂ = θ0."""
        super().reset()
        self._theta_hat = self.theta0.copy()
        self.theta_history = []

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """τ = Y θ̂_k − K s^r − K_l s (+ w), then θ̂_{k+1} = clip(θ̂_k − T Γ Yᵀ s_k) (module docstring).

        The hot path, unchecked (the :class:`~scara_pin.control.controller.Controller`
        contract); one call advances θ̂ by one period ``dt``.

        Args:
            t: time [s] (unused).
            q: measured configuration, shape (nq,) [rad | m].
            v: measured velocity q̇, shape (nv,) [rad/s | m/s].
            reference: the desired q_d, q̇_d, q̈_d at ``t``.
        """
        theta = self._theta_hat
        if self.record:
            self.theta_history.append(theta)
        tau, y = self._torque(q, v, reference, theta)
        self._theta_hat = theta.copy()  # a new array: the history keeps the old ones
        adapt_exact(self.sliding_variable, y, self._step, self.theta_min, self.theta_max, self._theta_hat)
        return tau


def _atsm(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:
    return AdaptiveTerminalSlidingController(nominal, dt=dt, **with_closed_form(nominal, options))


#: The adaptive TSM in the registry: the batch engines' form "atsm"; linearised as its sliding
#: part, with θ̂ in the loop's state (``adapts``).
LAW = Law(
    family="ATSM",
    controller_type=AdaptiveTerminalSlidingController,
    batch="atsm",
    linearise=terminal_sliding.linearisation,
    adapts=True,
)
register(
    "ATSM", _atsm, law=LAW, summary="adaptive TSM (Slotine-Li estimate, projected on a box)", aliases=("adaptive",)
)
