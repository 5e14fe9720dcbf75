"""Integral sliding mode control in acceleration form, explicit and implicit ("ISMC", "ISMC-implicit").

Utkin and Shi's integral sliding mode (V. Utkin and J. Shi, "Integral sliding mode in systems
operating under uncertainty conditions", Proc. 35th IEEE CDC, 1996, 4591–4596) around the
nominal computed-torque loop, joint by joint, with e = q − q_d, ė = q̇ − q̇_d::

    a₀ = q̈_d − K_v ė − K_p e                        (the nominal law, the paper's CTC form)
    s  = ė − ė(0) + z,    ż = K_v ė + K_p e,  z(0) = 0
    a  = a₀ − K ζ

On the loop q̈ = a + δ: ṡ = δ − K ζ, and s(0) = 0, so the sliding mode holds from the first
instant (no reaching phase) when |δ| < K, and on it the equivalent control K ζ_eq = δ cancels
the matched error: the loop behaves as the nominal ë + K_v ė + K_p e = 0, a constant δ
(a payload) included.

Discretisations: ``"explicit"`` ("ISMC"), ζ = sign(s_k); ``"implicit"`` ("ISMC-implicit"),
ζ_k ∈ Sgn(s_{k+1}), s_{k+1} = s_k − T K ζ_k: ζ = clip(s_k/(T K), −1, 1) (:mod:`.setvalued`).
z advances by forward Euler after the tick's command: z_{k+1} = z_k + T (K_v ė_k + K_p e_k).

Parameters (rows of ``params``): K_p [1/s²], K_v [1/s], K [rad/s² | m/s²], the discretisation's
number. State: row 0, s [rad/s | m/s]; row 1, z [rad/s | m/s]; row 2, ė(0); row 3, 1 once ė(0)
is taken (the first tick after a reset).
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...model.robot import Robot
from ..acceleration import AccelerationLaw, factory, joint_gain, no_linearisation
from ..controller import nominal_robot
from ..registry import Law, register
from ._jit import small
from .setvalued import selection, sign
from .smc import discretisation_number

DISCRETISATIONS = ("explicit", "implicit")
#: Default nominal gains K_p [1/s²], K_v [1/s] (critically damped at 200 rad/s) and K [rad/s² | m/s²]
#: (above the 0.5 kg payload's δ on joint 4: with K = 20 the payload plant kept 3.5e-4 m).
DEFAULT_KP, DEFAULT_KV, DEFAULT_K = 40000.0, 400.0, 100.0


def _step(e, v, vd, ad, params, state, dt, a):
    """The acceleration a (n,) of the law (module docstring); state ← s, z_{k+1}, ė(0), the flag."""
    for j in range(e.shape[0]):
        kp, kv, k, mode = params[0, j], params[1, j], params[2, j], params[3, j]
        ed = v[j] - vd[j]
        if state[3, j] == 0.0:
            state[1, j] = 0.0
            state[2, j] = ed
            state[3, j] = 1.0
        s = ed - state[2, j] + state[1, j]
        zeta = selection(s, dt * k) if mode == 1.0 else sign(s)
        state[0, j] = s
        state[1, j] = state[1, j] + dt * (kv * ed + kp * e[j])
        a[j] = ad[j] - kv * ed - kp * e[j] - k * zeta


step = small(_step)


class IntegralSlidingController(AccelerationLaw):
    """Integral sliding mode control on the nominal model (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        kp: the nominal loop's proportional gain K_p > 0 [1/s²], scalar or per joint.
        kv: its derivative gain K_v > 0 [1/s].
        k: switching gain K > 0 [rad/s² | m/s²].
        discretisation: ``"explicit"`` or ``"implicit"``.
        dt: sampling period [s].
    """

    FAMILY = "ISMC"
    STEP = step

    def __init__(
        self,
        robot: Robot,
        kp: ArrayLike = DEFAULT_KP,
        kv: ArrayLike = DEFAULT_KV,
        k: ArrayLike = DEFAULT_K,
        discretisation: str = "implicit",
        dt: float = 1e-3,
    ) -> None:
        n = nominal_robot(robot).nv
        mode = discretisation_number(discretisation, DISCRETISATIONS)
        self.discretisation = discretisation
        params = np.array(
            (joint_gain("kp", kp, n, unit="1/s²"), joint_gain("kv", kv, n, unit="1/s"),
             joint_gain("k", k, n, unit="rad/s² | m/s²"), np.full(n, mode))
        )  # fmt: skip
        super().__init__(robot, dt, params, np.zeros((4, n)))


#: Integral SMC in the registry: the batch engines' form "acceleration".
LAW = Law(
    family="ISMC",
    controller_type=IntegralSlidingController,
    batch="acceleration",
    linearise=no_linearisation("the integral state z and the initial ė(0) are state the map (q, q̇) → τ lacks"),
)


register(
    "ISMC",
    factory(IntegralSlidingController, "ISMC", "explicit", "ISMC-implicit"),
    law=LAW,
    summary="integral sliding mode, sign(s) sampled (Utkin & Shi)",
)
register(
    "ISMC-implicit",
    factory(IntegralSlidingController, "ISMC-implicit", "implicit"),
    law=LAW,
    summary="integral sliding mode, implicit switching",
)
