"""Computed torque control with a disturbance observer, in acceleration form ("DOB-CTC").

The practitioner's robust baseline: the paper's computed-torque law on the nominal model with a
nominal-model disturbance observer (K. Ohnishi, M. Shibata and T. Murakami, "Motion control
for advanced mechatronics", IEEE/ASME Trans. Mechatronics 1(1), 1996, 56–67; W.-H. Chen,
"Disturbance observer based control for nonlinear systems", IEEE/ASME Trans. Mechatronics
9(4), 2004, 706–710). The plant, seen through the nominal model, is q̈ = a + δ with δ the
lumped matched disturbance (model error, payload, friction) in acceleration units; joint by
joint, with e = q − q_d, ė = q̇ − q̇_d::

    a₀ = q̈_d − K_v ė − K_p e,     δ̂ = ω (q̇ − ξ),     a = a₀ − δ̂,     ξ̇ = a + δ̂ = a₀

so that d/dt (q̇ − ξ) = δ − δ̂ and δ̂ is δ through the first-order low-pass ω/(s + ω). ξ
starts at the first measured q̇ (δ̂ = 0), and advances by forward Euler: ξ_{k+1} = ξ_k + T a₀,k.
The discrete observer's pole is 1 − ω T: ω T < 1 is required (no ringing).

Parameters (rows of ``params``): K_p [1/s²], K_v [1/s], ω [rad/s]. State: row 0, δ̂ [rad/s² |
m/s²]; row 1, ξ [rad/s | m/s]; row 2, 1 once ξ is set (the first tick after a reset).
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import GainError
from ...model.robot import Robot
from ..acceleration import AccelerationLaw, factory, joint_gain, no_linearisation, sampling_period
from ..computed_torque import default_gains
from ..controller import nominal_robot
from ..registry import Law, register
from ._jit import small

#: Default observer bandwidth ω [rad/s]: ω T = 0.05 at 1 ms; 200 rad/s and above lose the 0.5 kg
#: payload (docs/sliding_laws.md).
DEFAULT_OMEGA = 50.0


def _step(e, v, vd, ad, params, state, dt, a):
    """The acceleration a (n,) of the law (module docstring); state ← δ̂, ξ_{k+1}, the flag."""
    for j in range(e.shape[0]):
        kp, kv, omega = params[0, j], params[1, j], params[2, j]
        if state[2, j] == 0.0:
            state[1, j] = v[j]
            state[2, j] = 1.0
        ed = v[j] - vd[j]
        a0 = ad[j] - kv * ed - kp * e[j]
        d_hat = omega * (v[j] - state[1, j])
        state[0, j] = d_hat
        state[1, j] = state[1, j] + dt * a0
        a[j] = a0 - d_hat


step = small(_step)


class DisturbanceObserverController(AccelerationLaw):
    """Computed torque with a nominal-model disturbance observer (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        kp: proportional gain K_p > 0 [1/s²], scalar or per joint; default the paper's Table 2
            on the SCARA (its joint 1's on another robot).
        kv: derivative gain K_v > 0 [1/s], the same way.
        omega: the observer's bandwidth ω > 0 [rad/s], ω T < 1.
        dt: sampling period T [s].
    """

    FAMILY = "DOB-CTC"
    STEP = step
    SLIDING = False

    def __init__(
        self,
        robot: Robot,
        kp: ArrayLike | None = None,
        kv: ArrayLike | None = None,
        omega: ArrayLike = DEFAULT_OMEGA,
        dt: float = 1e-3,
    ) -> None:
        n = nominal_robot(robot).nv
        kp0, kv0 = default_gains(n)
        w = joint_gain("omega", omega, n, unit="rad/s")
        period = sampling_period(dt)
        if np.any(w * period >= 1.0):
            raise GainError("omega", omega, f"ω T < 1: ω < {1 / period:g} rad/s at T = {period:g} s")
        params = np.array(
            (joint_gain("kp", kp0 if kp is None else kp, n, unit="1/s²"),
             joint_gain("kv", kv0 if kv is None else kv, n, unit="1/s"), w)
        )  # fmt: skip
        super().__init__(robot, period, params, np.zeros((3, n)))


#: DOB-CTC in the registry: the batch engines' form "acceleration".
LAW = Law(
    family="DOB-CTC",
    controller_type=DisturbanceObserverController,
    batch="acceleration",
    linearise=no_linearisation("the observer's state ξ is state the map (q, q̇) → τ lacks"),
)


register(
    "DOB-CTC",
    factory(DisturbanceObserverController, "DOB-CTC"),
    law=LAW,
    summary="computed torque with a disturbance observer (the robust baseline)",
)
