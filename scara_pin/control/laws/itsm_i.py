"""The integral terminal sliding surface in acceleration form, implicit ("ITSM-I").

The paper's TSM surface, s = ė + α e + Λ sig(e)^p (Eq. 5, :mod:`.tsm`), carries the terminal
power itself; its reaching law then needs φ'(e) = p |e|^(p−1), singular at e = 0, and it has
no integral: a constant disturbance δ (a payload) leaves an error of the reaching law's
balance. Here the power moves under an integral (the integral terminal sliding surfaces of the
literature, e.g. C.-S. Chiu, "Derivative and integral terminal sliding mode control for a class
of MIMO nonlinear systems", Automatica 48(2), 2012, 316–326), joint by joint, with e = q − q_d,
ė = q̇ − q̇_d, sig(x)^p = |x|^p sign(x)::

    s = ė + α e + β z,    ż = sig(e)^p,    z(0) = −(ė(0) + α e(0))/β  (so s(0) = 0)
    a = q̈_d − α ė − β sig(e)^p − K_l s_{k+1} − K ζ,      ζ_k ∈ Sgn(s_{k+1})

On the loop q̈ = a + δ: ṡ = δ − K_l s − K ζ. The sliding mode holds from the first tick (no
reaching phase), no negative power appears (the surface is nonsingular), and on it
ë + α ė + β sig(e)^p = 0: e → 0 in finite time for p < 1, and the integral z takes up the
offset s_k = T δ that the implicit step leaves under a constant δ (SMC-implicit's payload
error), so a payload is rejected. ζ is the implicit, set-valued selection of :mod:`.setvalued`
(Acary and Brogliato 2010), K_l s taken implicitly too: chatter-free at 1 ms when |δ| < K.

Parameters (rows of ``params``): α [1/s], β [1/s² · rad^(1−p) | 1/s² · m^(1−p)], p, K_l [1/s], K
[rad/s² | m/s²]. State: row 0, s; row 1, z [rad^p·s | m^p·s]; row 2, 1 once z(0) is set.
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...model.robot import Robot
from ..acceleration import AccelerationLaw, factory, joint_gain, no_linearisation
from ..controller import exponent, nominal_robot
from ..registry import Law, register
from ._jit import small
from .nftsm import sig
from .setvalued import landing, selection

#: Defaults (docs/sliding_laws.md): α [1/s], β, p, K_l [1/s], K [rad/s² | m/s²].
DEFAULT_ALPHA, DEFAULT_BETA, DEFAULT_P, DEFAULT_KL, DEFAULT_K = 200.0, 1e4, 1.0, 200.0, 50.0


def _step(e, v, vd, ad, params, state, dt, a):
    """The acceleration a (n,) of the law (module docstring); state ← s, z_{k+1}, the flag."""
    for j in range(e.shape[0]):
        alpha, beta, p, kl, k = params[0, j], params[1, j], params[2, j], params[3, j], params[4, j]
        ej = e[j]
        ed = v[j] - vd[j]
        if state[2, j] == 0.0:
            state[1, j] = -(ed + alpha * ej) / beta
            state[2, j] = 1.0
        s = ed + alpha * ej + beta * state[1, j]
        zeta = selection(s, dt * k)
        power = sig(ej, p)
        state[0, j] = s
        state[1, j] = state[1, j] + dt * power
        a[j] = ad[j] - alpha * ed - beta * power - kl * landing(s, dt * k, dt * kl, zeta) - k * zeta


step = small(_step)


class IntegralTerminalController(AccelerationLaw):
    """The integral terminal sliding surface with an implicit switching term (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        alpha: α > 0 [1/s], scalar or per joint.
        beta: β > 0, the integral's gain.
        p: the terminal exponent in (0, 1] (1: a linear integral).
        k_linear: K_l ≥ 0 [1/s].
        k: switching gain K > 0 [rad/s² | m/s²].
        dt: sampling period [s].
    """

    FAMILY = "ITSM-I"
    STEP = step

    def __init__(
        self,
        robot: Robot,
        alpha: ArrayLike = DEFAULT_ALPHA,
        beta: ArrayLike = DEFAULT_BETA,
        p: float = DEFAULT_P,
        k_linear: ArrayLike = DEFAULT_KL,
        k: ArrayLike = DEFAULT_K,
        dt: float = 1e-3,
    ) -> None:
        n = nominal_robot(robot).nv
        power = exponent("p", p, 0.0, 1.0)
        params = np.array(
            (joint_gain("alpha", alpha, n, unit="1/s"), joint_gain("beta", beta, n), np.full(n, power),
             joint_gain("k_linear", k_linear, n, allow_zero=True, unit="1/s"),
             joint_gain("k", k, n, unit="rad/s² | m/s²"))
        )  # fmt: skip
        super().__init__(robot, dt, params, np.zeros((3, n)))


#: ITSM-I in the registry: the batch engines' form "acceleration".
LAW = Law(
    family="ITSM-I",
    controller_type=IntegralTerminalController,
    batch="acceleration",
    linearise=no_linearisation("the integral state z is state the map (q, q̇) → τ lacks"),
)


register(
    "ITSM-I",
    factory(IntegralTerminalController, "ITSM-I"),
    law=LAW,
    summary="integral terminal sliding surface, implicit switching (chatter-free)",
)
