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
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .._validation import as_vector, is_vector, real_array
from ..exceptions import InvalidInputError, ShapeError


def _finite(name: str, value: object, expected: str, *, nonnegative: bool) -> float:
    """``value`` as a float, or InvalidInputError unless it is a finite real (≥ 0 if asked)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise InvalidInputError(name, value, expected)
    try:
        x = float(value)
    except OverflowError:  # an integer beyond float64's range
        raise InvalidInputError(name, value, expected, "beyond float64's range") from None
    if not math.isfinite(x) or (nonnegative and x < 0):
        raise InvalidInputError(name, value, expected)
    return x


def _index(name: str, value: object, expected: str) -> int:
    """``value`` as an int, or InvalidInputError unless it is an integer ≥ 0 (bool refused)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral) or value < 0:
        raise InvalidInputError(name, value, expected)
    return int(value)


def _std(name: str, value: object) -> float | tuple[float, ...]:
    """A standard deviation: a finite scalar ≥ 0 (→ float) or a 1-D sequence of them (→ tuple)."""
    expected = "a finite standard deviation ≥ 0, scalar or 1-D"
    if isinstance(value, bool | np.bool_) or (
        isinstance(value, list | tuple) and any(isinstance(x, bool | np.bool_) for x in value)
    ):
        raise InvalidInputError(name, value, expected, "a bool is not a number here")
    arr = real_array(name, value, expected)  # strings, complex, bools, ragged input: named errors
    if arr.ndim > 1:
        raise InvalidInputError(name, value, expected, f"shape {arr.shape}")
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


# checks of the simulator's arguments, against the robot's nv (once per run)


def noise_std(name: str, value: float | tuple[float, ...], nv: int) -> np.ndarray:
    """A MeasurementNoise std (checked finite ≥ 0 by the class) broadcast to (nv,), or ShapeError."""
    arr = np.asarray(value, dtype=float)
    if arr.shape not in ((), (nv,)):
        raise ShapeError(name, value, f"a scalar or ({nv},) standard deviation", f"shape {arr.shape}")
    return np.broadcast_to(arr, (nv,)).copy()


def checked_kicks(kicks: object, nv: int) -> list[PositionKick]:
    """``kicks`` as a list of PositionKick with joints < nv, or InvalidInputError."""
    if isinstance(kicks, PositionKick):
        raise InvalidInputError("kicks", kicks, "a sequence of PositionKick", "got one kick: pass [kick]")
    try:
        out = list(kicks)  # type: ignore[call-overload]
    except TypeError:
        raise InvalidInputError("kicks", kicks, "a sequence of PositionKick") from None
    for kick in out:
        if not isinstance(kick, PositionKick):
            raise InvalidInputError("kicks", kick, "a sequence of PositionKick")
        if not 0 <= kick.joint < nv:
            raise InvalidInputError("kicks", kick, f"a joint index in [0, {nv})")
    return out


def checked_disturbance(torque_disturbance: Callable[[float], object], nv: int) -> Callable[[float], np.ndarray]:
    """τ_d(t) checked at every call: a finite float64 (nv,) costs one finite sum, else named errors."""

    def checked(t: float) -> np.ndarray:
        d = torque_disturbance(t)
        if is_vector(d, nv):
            return d
        return as_vector(f"torque_disturbance({t:g})", real_array(f"torque_disturbance({t:g})", d, f"({nv},)"), nv)

    return checked
