"""The super-twisting algorithm in acceleration form, explicit and implicit ("STA", "STA-implicit").

Levant's super-twisting algorithm (A. Levant, "Sliding order and sliding accuracy in sliding
mode control", Int. J. Control 58(6), 1993, 1247–1263) on the nominal model, joint by joint,
with e = q − q_d, ė = q̇ − q̇_d::

    s = ė + λ e,    u = −k₁ |s|^½ sign(s) + z,    ż = −k₂ sign(s),    a = q̈_d − λ ė + u

so that on the nominal loop ṡ = u + δ for a matched acceleration error δ. The control is
continuous (the discontinuity is integrated in z), and s = ṡ = 0 is reached in finite time
when |δ̇| ≤ L and the gains satisfy the sufficient conditions stated by Levant (A. Levant,
"Robust exact differentiation via sliding mode technique", Automatica 34(3), 1998, 379–384,
condition (7))::

    k₂ > L,     k₁² ≥ 4 L (k₂ + L) / (k₂ − L)

which :class:`SuperTwistingController` checks for the ``perturbation_rate`` L it is given
(an error names the gain that violates them).

Discretisations:

* ``"explicit"`` ("STA"): u_k = −k₁ |s_k|^½ sign(s_k) + z_k, z_{k+1} = z_k − T k₂ sign(s_k);
  at T = 1 ms the sign in z and the sampled root chatter (docs/sliding_laws.md).
* ``"implicit"`` ("STA-implicit"): the backward-Euler discretisation of the differential
  inclusion, the scheme of B. Brogliato, A. Polyakov and D. Efimov, "The implicit
  discretization of the super-twisting sliding-mode control algorithm", IEEE Transactions on
  Automatic Control, 2020 (their fully implicit scheme; R. Seeber and B. Andritsch, Automatica
  173, 2025, 112027, propose a "proper" variant with the zero-order hold taken into account)::

      s_{k+1} = s_k + T (−k₁ |s_{k+1}|^½ ζ + z_{k+1}),   z_{k+1} = z_k − T k₂ ζ,   ζ ∈ Sgn(s_{k+1})

  With w = s_k + T z_k: if |w| ≤ T² k₂ then s_{k+1} = 0 and ζ = w/(T² k₂) (the shared
  selection of :mod:`.setvalued`); otherwise ζ = sign(w) and r = |s_{k+1}|^½ is the positive
  root of r² + T k₁ r − (|w| − T² k₂) = 0. The applied u_k = −k₁ r ζ + z_{k+1} = (s_{k+1} − s_k)/T.

Parameters (rows of ``params``): λ [1/s], k₁ [(rad/s)^½/s | (m/s)^½/s], k₂ [rad/s³ | m/s³],
the discretisation's number. State: row 0, s [rad/s | m/s]; row 1, z [rad/s² | m/s²].
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import GainError
from ...model.robot import Robot
from ..acceleration import AccelerationLaw, factory, joint_gain, no_linearisation
from ..controller import nominal_robot, nonnegative
from ..registry import Law, register
from ._jit import small
from .setvalued import selection, sign
from .smc import discretisation_number

DISCRETISATIONS = ("explicit", "implicit")
#: The default bound L on |δ̇| the gains are designed for [rad/s³ | m/s³], and the defaults
#: k₂ = 1.1 L, k₁ = 10 √L, which meet Levant's conditions (k₁² = 100 L ≥ 84 L).
DEFAULT_RATE = 1000.0
DEFAULT_LAMBDA = 200.0
DEFAULT_K2 = 1.1 * DEFAULT_RATE
DEFAULT_K1 = 10.0 * math.sqrt(DEFAULT_RATE)


def _step(e, v, vd, ad, params, state, dt, a):
    """The acceleration a (n,) of the law (module docstring); state[0] ← s, state[1] ← z_{k+1}."""
    for j in range(e.shape[0]):
        lam, k1, k2, mode = params[0, j], params[1, j], params[2, j], params[3, j]
        ed = v[j] - vd[j]
        s = ed + lam * e[j]
        z = state[1, j]
        if mode == 1.0:
            w = s + dt * z
            band = dt * dt * k2
            zeta = selection(w, band)
            r = 0.0
            if abs(w) > band:
                c = dt * k1
                r = 0.5 * (math.sqrt(c * c + 4.0 * (abs(w) - band)) - c)
            z_next = z - dt * k2 * zeta
            u = z_next - k1 * r * zeta
        else:
            zeta = sign(s)
            u = z - k1 * math.sqrt(abs(s)) * zeta
            z_next = z - dt * k2 * zeta
        state[0, j] = s
        state[1, j] = z_next
        a[j] = ad[j] - lam * ed + u


step = small(_step)


def levant_conditions(k1: np.ndarray, k2: np.ndarray, rate: float) -> None:
    """GainError naming ``k2`` or ``k1`` unless k₂ > L and k₁² ≥ 4 L (k₂ + L)/(k₂ − L) on every joint."""
    if rate == 0:
        return
    low = k2 <= rate
    if np.any(low):
        j = int(np.argmax(low))
        raise GainError("k2", k2, f"k2 > L = {rate:g} (Levant 1998, condition (7))", f"joint {j}: {k2[j]:g}")
    need = 4.0 * rate * (k2 + rate) / (k2 - rate)
    short = k1 * k1 < need
    if np.any(short):
        j = int(np.argmax(short))
        raise GainError(
            "k1", k1, f"k1² ≥ 4 L (k2 + L)/(k2 − L), k1 ≥ {math.sqrt(need[j]):.6g} on joint {j}", f"{k1[j]:g}"
        )


def levant_rate(k1: float, k2: float) -> float:
    """The largest bound L on |δ̇| [rad/s³ | m/s³] that gains k₁, k₂ > 0 cover by Levant's conditions.

    k₁² ≥ 4 L (k₂ + L)/(k₂ − L) is 4 L² + (4 k₂ + k₁²) L − k₁² k₂ ≤ 0, whose positive root is
    below k₂ (so k₂ > L holds too): L* = (√((4 k₂ + k₁²)² + 16 k₁² k₂) − 4 k₂ − k₁²)/8, computed
    in the form without cancellation, 2 k₁² k₂ / (√(…) + 4 k₂ + k₁²).
    """
    b = 4.0 * k2 + k1 * k1
    return 2.0 * k1 * k1 * k2 / (math.sqrt(b * b + 16.0 * k1 * k1 * k2) + b)


class SuperTwistingController(AccelerationLaw):
    """The super-twisting algorithm on the nominal model (module docstring).

    Args:
        robot: the controller's nominal Robot (never the plant).
        lam: surface slope λ > 0 [1/s].
        k1: the root term's gain k₁ > 0.
        k2: the integral term's gain k₂ > 0 [rad/s³ | m/s³].
        perturbation_rate: the bound L ≥ 0 on |δ̇| the gains must cover [rad/s³ | m/s³]; 0
            checks nothing beyond positive gains.
        discretisation: ``"explicit"`` or ``"implicit"``.
        dt: sampling period [s].

    Raises:
        GainError: a gain of the wrong shape or sign, or k₁, k₂ outside Levant's conditions for L.
    """

    FAMILY = "STA"
    STEP = step

    def __init__(
        self,
        robot: Robot,
        lam: ArrayLike = DEFAULT_LAMBDA,
        k1: ArrayLike = DEFAULT_K1,
        k2: ArrayLike = DEFAULT_K2,
        perturbation_rate: float = DEFAULT_RATE,
        discretisation: str = "implicit",
        dt: float = 1e-3,
    ) -> None:
        n = nominal_robot(robot).nv
        mode = discretisation_number(discretisation, DISCRETISATIONS)
        g1, g2 = joint_gain("k1", k1, n), joint_gain("k2", k2, n, unit="rad/s³ | m/s³")
        self.perturbation_rate = nonnegative("perturbation_rate", perturbation_rate)
        levant_conditions(g1, g2, self.perturbation_rate)
        self.discretisation = discretisation
        params = np.array((joint_gain("lam", lam, n, unit="1/s"), g1, g2, np.full(n, mode)))
        super().__init__(robot, dt, params, np.zeros((2, n)))


#: The super-twisting law in the registry: the batch engines' form "acceleration".
LAW = Law(
    family="STA",
    controller_type=SuperTwistingController,
    batch="acceleration",
    linearise=no_linearisation("the integral state z and the root |s|^½ (not differentiable at s = 0)"),
)


register(
    "STA",
    factory(SuperTwistingController, "STA", "explicit", "STA-implicit"),
    law=LAW,
    summary="super-twisting algorithm, explicit (Levant)",
)
register(
    "STA-implicit",
    factory(SuperTwistingController, "STA-implicit", "implicit"),
    law=LAW,
    summary="super-twisting, implicit (Brogliato–Polyakov–Efimov)",
)
