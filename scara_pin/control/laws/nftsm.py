"""Nonsingular fast terminal sliding mode control, explicit and implicit ("NFTSM", "NFTSM-implicit").

The nonsingular fast terminal sliding surface of L. Yang and J. Yang ("Nonsingular fast
terminal sliding-mode control for nonlinear dynamical systems", Int. J. Robust Nonlinear
Control 21(16), 2011, 1865–1879), which adds a fast term to the nonsingular TSM surface of
Y. Feng, X. Yu and Z. Man ("Non-singular terminal sliding mode control of rigid
manipulators", Automatica 38(12), 2002, 2159–2167), on the nominal model, joint by joint,
with e = q − q_d, ė = q̇ − q̇_d and sig(x)^γ = |x|^γ sign(x)::

    s = e + k₁ sig(e)^γ₁ + k₂ sig(ė)^γ₂,              1 < γ₂ < 2,  γ₁ > γ₂
    a = q̈_d − sig(ė)^(2−γ₂) (1 + k₁ γ₁ |e|^(γ₁−1)) / (k₂ γ₂) − K ζ

On the nominal loop (q̈ = a + δ) ṡ = k₂ γ₂ |ė|^(γ₂−1) (δ − K ζ): no negative power of e or ė
appears (the surface is nonsingular), and s reaches 0 when |δ| < K. The law's reaching term is
Yang and Yang's (l_g + ρ) sign(s), here K ζ.

Discretisations of ζ:

* ``"explicit"`` ("NFTSM"): ζ = sign(s_k);
* ``"implicit"`` ("NFTSM-implicit"): ζ_k ∈ Sgn(ŝ_{k+1}(ζ_k)), with ŝ_{k+1} the nominal loop's
  backward-Euler prediction ė' = ė + T (a − q̈_d), e' = e + T ė', ŝ = s(e', ė'). ŝ decreases
  strictly in ζ, so the inclusion has one solution: ±1 when ŝ(±1) keeps its sign, else the
  root of ŝ(ζ) = 0 in (−1, 1), found by Newton's method kept inside its bracket. This is the
  Acary–Brogliato selection of :mod:`.setvalued` with the surface's own curvature: the frozen
  slope T K k₂ γ₂ |ė|^(γ₂−1) vanishes at ė = 0, where a linear selection would fall back to the
  sign and chatter.

Parameters (rows of ``params``): k₁ [rad^(1−γ₁) | m^(1−γ₁)], k₂ [s^γ₂ rad^(1−γ₂)], γ₁, γ₂, K
[rad/s² | m/s²], the discretisation's number. State: row 0, s [rad | m].
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import GainError
from ...model.robot import Robot
from ..acceleration import AccelerationLaw, factory, joint_gain, no_linearisation
from ..controller import exponent, nominal_robot
from ..registry import Law, register
from ._jit import small
from .setvalued import sign
from .smc import discretisation_number

DISCRETISATIONS = ("explicit", "implicit")
#: Default gains (docs/sliding_laws.md): k₁, k₂, γ₁, γ₂, K.
DEFAULT_K1, DEFAULT_K2, DEFAULT_G1, DEFAULT_G2, DEFAULT_K = 1.0, 2e-3, 2.0, 1.5, 200.0
#: The implicit selection's Newton iterations at most (it converges in a few).
ITERATIONS = 60


def _sig(x, g):
    """sig(x)^g = |x|^g sign(x) (0 at 0)."""
    m = abs(x) ** g
    return m if x > 0 else (-m if x < 0 else 0.0)


def _predicted(e, ed, a_eq, k, zeta, dt, k1, k2, g1, g2):
    """(ŝ_{k+1}, dŝ/dζ) of the backward-Euler prediction for a switching value ζ (module docstring)."""
    ed1 = ed + dt * (a_eq - k * zeta)
    e1 = e + dt * ed1
    s1 = e1 + k1 * sig(e1, g1) + k2 * sig(ed1, g2)
    slope = -dt * k * (dt * (1.0 + k1 * g1 * abs(e1) ** (g1 - 1.0)) + k2 * g2 * abs(ed1) ** (g2 - 1.0))
    return s1, slope


def _selection(e, ed, a_eq, k, dt, k1, k2, g1, g2):
    """ζ ∈ Sgn(ŝ_{k+1}(ζ)) in [−1, 1] (module docstring): Newton's method in its bracket."""
    s_hi, _ = predicted(e, ed, a_eq, k, 1.0, dt, k1, k2, g1, g2)
    if s_hi >= 0:
        return 1.0
    s_lo, _ = predicted(e, ed, a_eq, k, -1.0, dt, k1, k2, g1, g2)
    if s_lo <= 0:
        return -1.0
    lo, hi, zeta = -1.0, 1.0, 0.0
    for _ in range(ITERATIONS):
        s1, slope = predicted(e, ed, a_eq, k, zeta, dt, k1, k2, g1, g2)
        if s1 == 0:
            return zeta
        if s1 > 0:
            lo = zeta
        else:
            hi = zeta
        step = zeta - s1 / slope if slope < 0 else 0.5 * (lo + hi)
        if not (lo < step < hi):
            step = 0.5 * (lo + hi)
        if step == zeta or hi - lo <= 4e-16:
            return step
        zeta = step
    return zeta


def _step(e, v, vd, ad, params, state, dt, a):
    """The acceleration a (n,) of the law (module docstring); state[0] ← s."""
    for j in range(e.shape[0]):
        k1, k2, g1, g2, k, mode = params[0, j], params[1, j], params[2, j], params[3, j], params[4, j], params[5, j]
        ej = e[j]
        ed = v[j] - vd[j]
        s = ej + k1 * sig(ej, g1) + k2 * sig(ed, g2)
        a_eq = -sig(ed, 2.0 - g2) * (1.0 + k1 * g1 * abs(ej) ** (g1 - 1.0)) / (k2 * g2)
        zeta = selection(ej, ed, a_eq, k, dt, k1, k2, g1, g2) if mode == 1.0 else sign(s)
        state[0, j] = s
        a[j] = ad[j] + a_eq - k * zeta


sig = small(_sig)
predicted = small(_predicted)
selection = small(_selection)
step = small(_step)


class NonsingularFastTerminalController(AccelerationLaw):
    """Nonsingular fast terminal sliding mode control on the nominal model (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        k1: the fast term's gain k₁ > 0.
        k2: the terminal term's gain k₂ > 0.
        gamma1: γ₁ > γ₂.
        gamma2: γ₂ in (1, 2).
        k: switching gain K > 0 [rad/s² | m/s²].
        discretisation: ``"explicit"`` or ``"implicit"``.
        dt: sampling period [s].
    """

    FAMILY = "NFTSM"
    STEP = step

    def __init__(
        self,
        robot: Robot,
        k1: ArrayLike = DEFAULT_K1,
        k2: ArrayLike = DEFAULT_K2,
        gamma1: float = DEFAULT_G1,
        gamma2: float = DEFAULT_G2,
        k: ArrayLike = DEFAULT_K,
        discretisation: str = "implicit",
        dt: float = 1e-3,
    ) -> None:
        n = nominal_robot(robot).nv
        mode = discretisation_number(discretisation, DISCRETISATIONS)
        g2 = exponent("gamma2", gamma2, 1.0, 2.0)
        if g2 == 2.0:
            raise GainError("gamma2", gamma2, "an exponent in (1, 2), 2 excluded")
        g1 = exponent("gamma1", gamma1, g2, 1e3)
        self.discretisation = discretisation
        params = np.array(
            (joint_gain("k1", k1, n), joint_gain("k2", k2, n), np.full(n, g1), np.full(n, g2),
             joint_gain("k", k, n, unit="rad/s² | m/s²"), np.full(n, mode))
        )  # fmt: skip
        super().__init__(robot, dt, params, np.zeros((1, n)))


#: The NFTSM in the registry: the batch engines' form "acceleration".
LAW = Law(
    family="NFTSM",
    controller_type=NonsingularFastTerminalController,
    batch="acceleration",
    linearise=no_linearisation("the powers |ė|^(2−γ₂) and |ė|^γ₂ are not differentiable twice at ė = 0"),
)


register(
    "NFTSM",
    factory(NonsingularFastTerminalController, "NFTSM", "explicit", "NFTSM-implicit"),
    law=LAW,
    summary="nonsingular fast TSM, sign(s) sampled (Yang & Yang)",
)
register(
    "NFTSM-implicit",
    factory(NonsingularFastTerminalController, "NFTSM-implicit", "implicit"),
    law=LAW,
    summary="nonsingular fast TSM, implicit switching",
)
