"""Terminal sliding mode control (the paper's Eqs. 5–12, after Tang 1998, its ref. [6]).

With the tracking error q̃ = q − q_d and the odd-ratio power x^p := sign(x)|x|^p:

    s    = q̃̇ + Λ φ(q̃)                          sliding variable (Eq. 5, φ(x) = x^p)
    q̇r  = q̇_d − Λ φ(q̃)                        so that s = q̇ − q̇r
    q̈r  = q̈_d − Λ φ'(q̃) q̃̇                    (φ'(x) = p |x|^(p−1))
    τ    = Y(q, q̇, q̇r, q̈r) θ0 + w − K s^r       (Eq. 11)
    w    = −ρ Y Yᵀs / ‖Yᵀs‖  if ‖Yᵀs‖ > 0, else 0  (Eq. 12, Spong's robust term)

with Y θ0 = M̂(q) q̈r + Ĉ(q, q̇) q̇r + Ĝ(q) on the controller's nominal model. p = r = 1 is the
linear sliding mode. ρ ≥ ‖θ0 − θ‖ makes V = ½ sᵀ M s decrease: V̇ ≤ −sᵀ K s^r.

Beyond the paper, its named future work: the global fast terminal sliding mode of Yu & Man
(2002, its ref. [12]) adds a linear term to the surface and to the reaching law,

    s = q̃̇ + α q̃ + Λ q̃^p,     τ = Y θ0 + w − K s^r − K_l s,

so that far from the surface (and from q̃ = 0) the linear terms dominate and convergence is
exponential, near it the power terms, and on the surface each error reaches zero at
t_s = ln((α |q̃(0)|^(1−p) + λ)/λ) / (α (1 − p)), faster than Eq. (8)'s |q̃(0)|^(1−p)/(λ(1 − p)).
``alpha = k_linear = 0`` is the paper's law.

The singularity of q̈r
---------------------
For 1/2 < p < 1, φ'(x) = p|x|^(p−1) is unbounded as x → 0: q̈r blows up when an error
crosses zero with non-zero velocity. Rule used here (documented in docs/controllers.md): inside
|q̃_i| < ε the power is replaced by the odd polynomial that meets it with equal value and
slope at ε,

    φ(x) = (2 − p) ε^(p−1) x + (p − 1) ε^(p−2) x|x|,     |x| < ε,

so φ is C¹, φ' is bounded by (2 − p) ε^(p−1) and q̈r stays the exact time derivative of q̇r
(the sliding manifold s = 0 is still invariant, with linear convergence inside the ε band).
ε = 0 gives the pure law: at q̃_i = 0 with q̃̇_i = 0 the term is taken as 0 (the limit on the
manifold q̃_i ≡ 0); at q̃_i = 0 with q̃̇_i ≠ 0 it is infinite, the torque is non-finite and the
simulator stops with an error saying when and which joint.

The robust term is discontinuous at Yᵀs = 0; ``boundary_layer`` > 0 replaces Yᵀs/‖Yᵀs‖ by
Yᵀs / max(‖Yᵀs‖, boundary_layer) (default 0: the paper's law).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from .._validation import as_vector
from ..exceptions import GainError
from ..model.robot import Robot
from .controller import ReferencePoint, diagonal_gain, exponent, nonnegative

#: The paper's gains (Section 4).
PAPER_K = (100.0, 50.0, 20.0, 100.0)
PAPER_LAMBDA = (120.0, 30.0, 15.0, 100.0)
PAPER_RHO = 0.045
PAPER_P = 9.0 / 11.0
PAPER_R = 9.0 / 11.0

#: Default half-width of the band around q̃_i = 0 where the power law is replaced [rad | m].
DEFAULT_EPSILON = 1e-4

RegressorFn = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def terminal_power(x: np.ndarray, p: float, epsilon: float) -> tuple[np.ndarray, np.ndarray]:
    """(φ(x), φ'(x)) element-wise: sign(x)|x|^p outside |x| < ε, the C¹ polynomial inside.

    Args:
        x: errors, any shape [rad | m].
        p: exponent in (1/2, 1].
        epsilon: half-width of the band ≥ 0 [rad | m]; 0 gives the pure power.
    """
    ax = np.abs(x)
    if p == 1.0:
        return np.asarray(x, dtype=float).copy(), np.ones_like(ax)
    with np.errstate(divide="ignore"):
        phi = np.sign(x) * ax**p
        dphi = p * ax ** (p - 1.0)
    if epsilon > 0:
        inside = ax < epsilon
        if np.any(inside):
            a = (2.0 - p) * epsilon ** (p - 1.0)
            b = (p - 1.0) * epsilon ** (p - 2.0)
            xi = x[inside]
            phi[inside] = a * xi + b * xi * np.abs(xi)
            dphi[inside] = a + 2.0 * b * np.abs(xi)
    return phi, dphi


class TerminalSlidingController:
    """Terminal sliding control on a nominal model.

    Args:
        model: the controller's nominal Robot (never the plant).
        k: K, positive definite (scalar, (nv,) or (nv, nv)) [N·m/(rad/s)^r].
        lam: Λ, positive definite [1/s · rad^(1−p)].
        rho: ρ ≥ 0, the bound on ‖θ0 − θ‖ [units of θ].
        p: exponent of the sliding surface, 1/2 < p ≤ 1.
        r: exponent of the reaching term, 0 < r ≤ 1.
        regressor: Y(q, q̇, q̇r, q̈r) → (nv, m), the base-parameter Slotine–Li regressor; needed
            when ρ > 0. With ``theta0`` it also gives the nominal term Y θ0; without it the
            nominal term comes from Pinocchio (M̂ q̈r + Ĉ q̇r + Ĝ).
        theta0: nominal base parameters θ0, shape (m,), in the regressor's column order.
        epsilon: the singularity band of q̈r (module docstring) [rad | m].
        boundary_layer: smoothing of the robust term, ≥ 0 [units of Yᵀs].
        alpha: α, diagonal positive semi-definite [1/s]: the linear term of the *global fast*
            terminal surface s = q̃̇ + α q̃ + Λ q̃^p (Yu & Man 2002, the paper's ref. [12] and
            its future work); default 0, the paper's surface.
        k_linear: K_l, positive semi-definite [N·m·s/rad]: the linear reaching term
            −K_l s − K s^r of the fast terminal reaching law; default 0.
    """

    def __init__(
        self,
        model: Robot,
        k=PAPER_K,
        lam=PAPER_LAMBDA,
        rho: float = PAPER_RHO,
        p: float = PAPER_P,
        r: float = PAPER_R,
        *,
        regressor: RegressorFn | None = None,
        theta0=None,
        epsilon: float = DEFAULT_EPSILON,
        boundary_layer: float = 0.0,
        alpha=0.0,
        k_linear=0.0,
    ) -> None:
        n = model.nv
        self.alpha = diagonal_gain("alpha", alpha, n, allow_zero=True)
        self.k_linear = diagonal_gain("k_linear", k_linear, n, allow_zero=True)
        if not np.allclose(self.alpha, np.diag(np.diag(self.alpha))):
            raise GainError("alpha", self.alpha, "a diagonal α (the surface acts joint by joint)")
        self.alpha_diag = np.diag(self.alpha).copy()
        fast = bool(np.any(self.alpha_diag > 0) or np.any(self.k_linear != 0))
        self.name = ("GFTSM" if fast else "TSM") if p < 1 or r < 1 else "SMC"
        self.model = model
        self.k = diagonal_gain("k", k, n)
        self.lam = diagonal_gain("lam", lam, n)
        if not np.allclose(self.lam, np.diag(np.diag(self.lam))):
            raise GainError("lam", self.lam, "a diagonal Λ (the power acts joint by joint)")
        self.lam_diag = np.diag(self.lam).copy()
        self.rho = nonnegative("rho", rho)
        self.p = exponent("p", p, 0.5, 1.0)
        self.r = exponent("r", r, 0.0, 1.0)
        self.epsilon = nonnegative("epsilon", epsilon)
        self.boundary_layer = nonnegative("boundary_layer", boundary_layer)
        if (regressor is None) != (theta0 is None):
            raise GainError("theta0", theta0, "given together with regressor (both or neither)")
        if self.rho > 0 and regressor is None:
            raise GainError("rho", rho, "0 when no regressor is given (the robust term needs Y)")
        self.regressor = regressor
        self.theta0 = None if theta0 is None else np.asarray(theta0, dtype=float).copy()
        self.sliding_variable = np.zeros(n)

    def reset(self) -> None:
        """Forget the last sliding variable."""
        self.sliding_variable = np.zeros(self.model.nv)

    def references(self, q, v, reference: ReferencePoint) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, q̇r, q̈r) for the measured state and the reference (module docstring)."""
        m = self.model.model
        e = pin.difference(m, reference.q, q)  # q̃ = q − q_d
        ed = v - reference.v
        phi, dphi = terminal_power(e, self.p, self.epsilon)
        v_r = reference.v - self.alpha_diag * e - self.lam_diag * phi
        with np.errstate(invalid="ignore"):
            term = dphi * ed  # ε = 0 at q̃_i = 0: inf·0 on the manifold q̃_i ≡ 0 means 0, inf·ẽ ≠ 0 stays inf
        term[(e == 0) & (ed == 0)] = 0.0
        a_r = reference.a - self.alpha_diag * ed - self.lam_diag * term
        return v - v_r, v_r, a_r

    def compute(self, t: float, q, v, reference: ReferencePoint) -> np.ndarray:
        """τ [N·m | N] for measured q [rad | m], q̇ [rad/s | m/s] and the reference."""
        m = self.model.model
        q = as_vector("q", q, m.nq)
        v = as_vector("v", v, m.nv)
        s, v_r, a_r = self.references(q, v, reference)
        self.sliding_variable = s
        if self.regressor is not None:
            y = self.regressor(q, v, v_r, a_r)
            nominal = y @ self.theta0
        else:
            y = None
            data = self.model.data
            mass = pin.crba(m, data, q)
            mass = np.triu(mass) + np.triu(mass, 1).T
            nominal = (
                mass @ a_r + pin.computeCoriolisMatrix(m, data, q, v) @ v_r + pin.computeGeneralizedGravity(m, data, q)
            )
        tau = nominal - self.k @ (np.sign(s) * np.abs(s) ** self.r) - self.k_linear @ s
        if y is not None and self.rho > 0:
            yts = y.T @ s
            norm = float(np.linalg.norm(yts))
            denom = max(norm, self.boundary_layer)
            if denom > 0:
                tau = tau - self.rho * (y @ yts) / denom
        return tau
