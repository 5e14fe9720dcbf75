"""What makes a plant differ from the nominal SCARA: scaled base parameters and a payload.

:func:`perturb` scales base parameters by relative fractions (the paper's ±35 % experiment);
:class:`Payload` is a sphere carried by the tool. :mod:`scara_pin.sim.plants` builds rigid-body
plants from both (and refuses parameter sets no rigid body realises).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

from ..exceptions import InvalidInputError


@dataclass(frozen=True, kw_only=True)
class Payload:
    """A solid sphere carried by the tool.

    Attributes:
        mass: [kg], > 0.
        offset: centre of the sphere in the tool frame, (3,) [m].
        radius: [m], ≥ 0 (0: a point mass).
    """

    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.02

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise InvalidInputError("mass", self.mass, "a payload mass > 0 kg")
        if not (math.isfinite(self.radius) and self.radius >= 0):
            raise InvalidInputError("radius", self.radius, "a radius ≥ 0 m")
        if len(self.offset) != 3 or not all(math.isfinite(x) for x in self.offset):
            raise InvalidInputError("offset", self.offset, "three finite coordinates [m]")


def perturb(base: Mapping[str, float], fractions: Mapping[str, float]) -> dict[str, float]:
    """Base parameters with some scaled: value · (1 + fraction) (e.g. {"ZZ1R": 0.35}).

    Args:
        base: base parameters by name [SI units of each].
        fractions: relative changes by name, each a real number in (−1, 1e6] (a parameter a
            million times its nominal value is no plausible plant, and squares of larger ones
            overflow the realisability check).

    Raises:
        InvalidInputError: a name not in ``base``, or a fraction not real or out of range.
    """
    out = dict(base)
    for key, frac in fractions.items():
        if key not in out:
            raise InvalidInputError("fractions", key, f"one of {list(out)}")
        if (
            isinstance(frac, bool)
            or not isinstance(frac, numbers.Real)
            or not (math.isfinite(frac) and -1 < frac <= 1e6)
        ):
            raise InvalidInputError(f"fractions[{key!r}]", frac, "a real fraction in (−1, 1e6]")
        out[key] = out[key] * (1.0 + frac)
    return out
