"""What disturbs a run besides the plant's own parameters: position kicks and measurement noise.

The torque disturbance τ_d(t) of the paper's Eq. (1) is a callable passed to
:func:`~scara_pin.sim.simulator.simulate`. Both classes check their fields on construction
(:class:`~scara_pin.exceptions.InvalidInputError` naming the field) and store them as plain
Python numbers, so a simulation never re-checks them; the joint index against the robot's nv
is checked by :func:`~scara_pin.sim.simulator.simulate`, which knows the robot.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidInputError


def _finite(name: str, value: object, expected: str, *, nonnegative: bool) -> float:
    """``value`` as a float, or InvalidInputError unless it is a finite real (≥ 0 if asked)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInputError(name, value, expected)
    x = float(value)
    if not math.isfinite(x) or (nonnegative and x < 0):
        raise InvalidInputError(name, value, expected)
    return x


def _index(name: str, value: object, expected: str) -> int:
    """``value`` as an int, or InvalidInputError unless it is an integer ≥ 0 (bool refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise InvalidInputError(name, value, expected)
    return int(value)


def _std(name: str, value: object) -> float | tuple[float, ...]:
    """A standard deviation: a finite scalar ≥ 0 (→ float) or a 1-D sequence of them (→ tuple)."""
    expected = "a finite standard deviation ≥ 0, scalar or 1-D"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(name, value, expected, str(exc)) from None
    if arr.ndim > 1:
        raise InvalidInputError(name, value, expected, f"shape {arr.shape}")
    if isinstance(value, bool) or (arr.ndim == 1 and any(isinstance(x, bool) for x in value)):
        raise InvalidInputError(name, value, expected, "a bool is not a number here")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise InvalidInputError(name, value, expected)
    return float(arr) if arr.ndim == 0 else tuple(float(x) for x in arr)


@dataclass(frozen=True, kw_only=True)
class PositionKick:
    """A joint disturbance as a sudden displacement of the plant's joint.

    Attributes:
        time: when it is applied (at the first controller tick with t ≥ time) [s], finite ≥ 0.
        joint: joint index, 0-based, an integer ≥ 0 (< nv, checked by the simulation).
        delta: displacement added to q[joint] [rad | m], finite.

    Raises:
        InvalidInputError: a field out of range; the message names it.
    """

    time: float
    joint: int
    delta: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _finite("time", self.time, "a finite time ≥ 0 [s]", nonnegative=True))
        object.__setattr__(self, "joint", _index("joint", self.joint, "a joint index, an integer ≥ 0"))
        object.__setattr__(
            self, "delta", _finite("delta", self.delta, "a finite displacement [rad | m]", nonnegative=False)
        )


@dataclass(frozen=True, kw_only=True)
class MeasurementNoise:
    """White Gaussian noise added to what the controller measures (never to the plant).

    Attributes:
        q_std: standard deviation on q, scalar or (nv,) [rad | m], finite ≥ 0.
        v_std: standard deviation on q̇, scalar or (nv,) [rad/s | m/s], finite ≥ 0.
        seed: seed of the generator (runs repeat bit for bit), an integer ≥ 0.

    A sequence is stored as a tuple of floats, a scalar as a float; the simulation broadcasts
    it to (nv,).

    Raises:
        InvalidInputError: a field out of range or of the wrong shape; the message names it.
    """

    q_std: float | Sequence[float] = 0.0
    v_std: float | Sequence[float] = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q_std", _std("q_std", self.q_std))
        object.__setattr__(self, "v_std", _std("v_std", self.v_std))
        object.__setattr__(self, "seed", _index("seed", self.seed, "a generator seed, an integer ≥ 0"))
