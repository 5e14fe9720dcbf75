"""Sliding mode control in acceleration form: explicit, implicit and boundary-layer ("SMC", "SMC-implicit", "SMC-BL").

Slotine's sliding mode control (J.-J. E. Slotine and W. Li, *Applied Nonlinear Control*,
Prentice Hall 1991, §7.1–7.3) on the nominal model, joint by joint, with e = q − q_d and
ė = q̇ − q̇_d::

    s = ė + λ e,      a = q̈_d − λ ė − K_d s − K ζ,      τ = M̂ a + Ĉ q̇ + Ĝ

(:mod:`scara_pin.control.acceleration`). On the nominal loop ṡ = −K_d s − K ζ + δ for a
matched acceleration error δ; |δ| < K is the sliding condition. The switching term ζ:

* ``"explicit"``, "SMC": ζ = sign(s_k), the textbook law sampled; it chatters by up to T K in s;
* ``"implicit"``, "SMC-implicit": ζ_k ∈ Sgn(s_{k+1}), the backward-Euler step of Acary and
  Brogliato 2010 (:mod:`.setvalued`), with the linear term taken implicitly too: ζ =
  clip(s_k/(T K), −1, 1) and K_d s_{k+1}, s_{k+1} = (s_k − T K ζ)/(1 + T K_d);
* ``"boundary-layer"``, "SMC-BL": ζ = sat(s/φ), Slotine's boundary layer of width φ.

Parameters (per joint, rows of ``params``): λ [1/s], K [rad/s² | m/s²], K_d [1/s], φ [rad/s |
m/s], the discretisation's number. State: row 0, s [rad/s | m/s].
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import InvalidInputError
from ...model.robot import Robot
from ..acceleration import AccelerationLaw, factory, joint_gain, memoryless_linearisation, no_linearisation
from ..controller import nominal_robot
from ..registry import Law, register
from ._jit import small
from .setvalued import landing, saturation, selection, sign

#: The discretisations of the switching term, by their number in ``params``.
DISCRETISATIONS = ("explicit", "implicit", "boundary-layer")
#: Default surface slope λ [1/s], switching gain K [rad/s² | m/s²], linear gain K_d [1/s] and
#: boundary layer φ [rad/s | m/s] (docs/sliding_laws.md gives how they were chosen).
DEFAULT_LAMBDA, DEFAULT_K, DEFAULT_KD, DEFAULT_PHI = 200.0, 20.0, 200.0, 0.05


def _step(e, v, vd, ad, params, state, dt, a):
    """The acceleration a (n,) of the law (module docstring); state[0] ← s."""
    for j in range(e.shape[0]):
        lam, k, kd, phi, mode = params[0, j], params[1, j], params[2, j], params[3, j], params[4, j]
        ed = v[j] - vd[j]
        s = ed + lam * e[j]
        if mode == 1.0:
            zeta = selection(s, dt * k)
            linear = landing(s, dt * k, dt * kd, zeta)
        elif mode == 2.0:
            zeta = saturation(s / phi)
            linear = s
        else:
            zeta = sign(s)
            linear = s
        state[0, j] = s
        a[j] = ad[j] - lam * ed - kd * linear - k * zeta


step = small(_step)


def discretisation_number(value: object, choices: tuple[str, ...]) -> float:
    """The index of ``value`` in ``choices``, as the float the step reads; InvalidInputError otherwise."""
    if not isinstance(value, str) or value not in choices:
        raise InvalidInputError("discretisation", value, f"one of {list(choices)}")
    return float(choices.index(value))


class SlidingModeController(AccelerationLaw):
    """Sliding mode control on the nominal model (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        lam: surface slope λ > 0 [1/s], scalar or per joint.
        k: switching gain K > 0 [rad/s² | m/s²].
        kd: linear reaching gain K_d ≥ 0 [1/s].
        phi: boundary layer φ > 0 [rad/s | m/s] (used by ``"boundary-layer"``).
        discretisation: ``"explicit"``, ``"implicit"`` or ``"boundary-layer"``.
        dt: sampling period [s].
    """

    FAMILY = "SMC"
    STEP = step

    def __init__(
        self,
        robot: Robot,
        lam: ArrayLike = DEFAULT_LAMBDA,
        k: ArrayLike = DEFAULT_K,
        kd: ArrayLike = DEFAULT_KD,
        phi: ArrayLike = DEFAULT_PHI,
        discretisation: str = "implicit",
        dt: float = 1e-3,
    ) -> None:
        n = nominal_robot(robot).nv
        mode = discretisation_number(discretisation, DISCRETISATIONS)
        rows = (
            joint_gain("lam", lam, n, unit="1/s"),
            joint_gain("k", k, n, unit="rad/s² | m/s²"),
            joint_gain("kd", kd, n, allow_zero=True, unit="1/s"),
            joint_gain("phi", phi, n, unit="rad/s | m/s"),
            np.full(n, mode),
        )
        self.discretisation = discretisation
        super().__init__(robot, dt, np.array(rows), np.zeros((1, n)))


def _linearise(controller: SlidingModeController, nominal: Robot) -> tuple:
    if controller.discretisation == "explicit":
        return no_linearisation("sign(s) is discontinuous at s = 0")(controller, nominal)
    return memoryless_linearisation(controller, nominal)  # sat(s/φ), clip(s/(T K)): linear at s = 0


#: The sliding mode law in the registry: the batch engines' form "acceleration".
LAW = Law(family="SMC", controller_type=SlidingModeController, batch="acceleration", linearise=_linearise)


register(
    "SMC",
    factory(SlidingModeController, "SMC", "explicit", "SMC-implicit"),
    law=LAW,
    summary="sliding mode control, sign(s) sampled (Slotine)",
)
register(
    "SMC-implicit",
    factory(SlidingModeController, "SMC-implicit", "implicit"),
    law=LAW,
    summary="sliding mode control, implicit switching (Acary, Brogliato)",
)
register(
    "SMC-BL",
    factory(SlidingModeController, "SMC-BL", "boundary-layer"),
    law=LAW,
    summary="sliding mode control with a boundary layer (Slotine)",
)
