"""Gao's discrete-time reaching law in acceleration form ("GAO").

W. Gao, Y. Wang and A. Homaifa, "Discrete-time variable structure control systems", IEEE
Trans. Industrial Electronics 42(2), 1995, 117–122: the sliding variable is asked to follow

    s_{k+1} − s_k = −q T s_k − ε T sign(s_k),      q > 0, ε > 0, 1 − q T > 0

which a discrete law enforces by construction. On the nominal loop of an acceleration-form law
(q̈ = a) with e = q − q_d, ė = q̇ − q̇_d, s = ė + λ e, the Euler step of ṡ = a − q̈_d + λ ė gives
the law, joint by joint::

    a = q̈_d − λ ė − q s − ε sign(s)

The reaching law is explicit by definition (it is written on s_k): it enters a quasi-sliding
band about s = 0 of half-width ε T/(2 − q T) (Gao et al., Sec. III) and zig-zags in it every
tick; its "implicit twin" is SMC-implicit with K_d = q, K = ε.

Parameters (rows of ``params``): λ [1/s], q [1/s], ε [rad/s² | m/s²]. State: row 0, s.
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import GainError
from ...model.robot import Robot
from ..acceleration import AccelerationLaw, factory, joint_gain, no_linearisation, sampling_period
from ..controller import nominal_robot
from ..registry import Law, register
from ._jit import small
from .setvalued import sign

#: Default λ [1/s], q [1/s] and ε [rad/s² | m/s²].
DEFAULT_LAMBDA, DEFAULT_Q, DEFAULT_EPSILON = 200.0, 200.0, 5.0


def _step(e, v, vd, ad, params, state, dt, a):
    """The acceleration a (n,) of the law (module docstring); state[0] ← s."""
    for j in range(e.shape[0]):
        lam, q, eps = params[0, j], params[1, j], params[2, j]
        ed = v[j] - vd[j]
        s = ed + lam * e[j]
        state[0, j] = s
        a[j] = ad[j] - lam * ed - q * s - eps * sign(s)


step = small(_step)


class GaoReachingController(AccelerationLaw):
    """Gao's discrete reaching law on the nominal model (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        lam: surface slope λ > 0 [1/s].
        q: the reaching law's rate q > 0 [1/s], with q T < 1.
        epsilon: its switching gain ε > 0 [rad/s² | m/s²].
        dt: sampling period T [s].

    Raises:
        GainError: a gain of the wrong shape or sign, or q T ≥ 1 (Gao's condition 1 − q T > 0).
    """

    FAMILY = "GAO"
    STEP = step

    def __init__(
        self,
        robot: Robot,
        lam: ArrayLike = DEFAULT_LAMBDA,
        q: ArrayLike = DEFAULT_Q,
        epsilon: ArrayLike = DEFAULT_EPSILON,
        dt: float = 1e-3,
    ) -> None:
        n = nominal_robot(robot).nv
        rate = joint_gain("q", q, n, unit="1/s")
        period = sampling_period(dt)
        if np.any(rate * period >= 1.0):
            j = int(np.argmax(rate * period >= 1.0))
            raise GainError("q", q, f"q T < 1 (Gao's 1 − q T > 0), q < {1 / period:g} 1/s at T = {period:g} s",
                            f"joint {j}: {rate[j]:g}")  # fmt: skip
        params = np.array((joint_gain("lam", lam, n, unit="1/s"), rate, joint_gain("epsilon", epsilon, n)))
        super().__init__(robot, period, params, np.zeros((1, n)))


#: Gao's reaching law in the registry: the batch engines' form "acceleration".
LAW = Law(
    family="GAO",
    controller_type=GaoReachingController,
    batch="acceleration",
    linearise=no_linearisation("sign(s) is discontinuous at s = 0"),
)


register("GAO", factory(GaoReachingController, "GAO"), law=LAW, summary="Gao's discrete-time reaching law")
