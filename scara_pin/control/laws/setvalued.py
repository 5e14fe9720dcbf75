"""The switching term's discretisations, shared by every acceleration-form sliding law.

A sliding law's switching term is u = g ζ with ζ ∈ Sgn(s), the set-valued sign (Sgn(0) =
[−1, 1]). On the nominal loop of an acceleration-form law (:mod:`scara_pin.control.acceleration`)
each joint's sliding variable obeys ṡ = −g ζ + …, so the tick's step is, joint by joint:

* **explicit** (the sign of the measured s_k, ζ = sign(s_k)): s_{k+1} = s_k − T g sign(s_k)
  overshoots the surface by up to T g every tick, the discrete-time chatter;
* **implicit** (backward Euler, Acary and Brogliato 2010, "Implicit Euler numerical scheme
  and chattering-free implementation of sliding mode systems", Systems & Control Letters
  59(5), 284–293): ζ_k ∈ Sgn(s_{k+1}) with s_{k+1} = s_k − T g ζ_k, whose one solution is

      ζ_k = clip(s_k / (T g), −1, 1)

  (the projection of s_k/(T g) on [−1, 1]): inside |s_k| ≤ T g the step lands on s = 0 and ζ
  is the equivalent control's share, outside it is the sign. A linear term −h s_{k+1} taken
  implicitly too leaves ζ the same (s_{k+1} (1 + T h) = s_k − T g ζ has the same sign as
  s_k − T g ζ), so :func:`landing` gives s_{k+1} for both.

The implicit TSM of the paper's surface (:mod:`scara_pin.control.laws.implicit`) solves the coupled problem of the
regressor's robust term with Newton's method; here the nominal model decouples the joints
and the solve is this closed form. :func:`selection` is written once and called by every
implicit acceleration-form law (``SMC-implicit``, ``NFTSM-implicit``, ``ISMC-implicit``,
``ITSM-I``, and the super-twisting's set-valued part).
"""

# ruff: noqa: ANN001, ANN202  (compiled arithmetic: numba types the arguments at the call)
from __future__ import annotations

from ._jit import small


def _sign(x):
    """sign(x): −1, 0 or 1 (0 for 0 and for NaN, which the executor's finiteness check catches)."""
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


def _selection(s, tg):
    """ζ ∈ Sgn(s − T g ζ): clip(s / (T g), −1, 1) for T g > 0; sign(s) for T g = 0 (module docstring)."""
    if tg > 0:
        z = s / tg
        return 1.0 if z > 1.0 else (-1.0 if z < -1.0 else z)
    return sign(s)


def _landing(s, tg, th, zeta):
    """s_{k+1} = (s_k − T g ζ)/(1 + T h) of the implicit step, ζ from :func:`selection` (0 inside the band)."""
    return (s - tg * zeta) / (1.0 + th)


def _saturation(x):
    """sat(x) = clip(x, −1, 1): the boundary layer's switching function (Slotine and Li 1991, §7.3)."""
    return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)


sign = small(_sign)
selection = small(_selection)
landing = small(_landing)
saturation = small(_saturation)
