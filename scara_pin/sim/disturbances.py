"""What disturbs a run besides the plant's own parameters: position kicks and measurement noise.

The torque disturbance τ_d(t) of the paper's Eq. (1) is a callable passed to
:func:`~scara_pin.sim.simulate.simulate`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class PositionKick:
    """A joint disturbance as a sudden displacement of the plant's joint.

    Attributes:
        time: when it is applied (at the first controller tick with t ≥ time) [s].
        joint: joint index, 0-based.
        delta: displacement added to q[joint] [rad | m].
    """

    time: float
    joint: int
    delta: float


@dataclass(frozen=True, kw_only=True)
class MeasurementNoise:
    """White Gaussian noise added to what the controller measures (never to the plant).

    Attributes:
        q_std: standard deviation on q, scalar or (nv,) [rad | m].
        v_std: standard deviation on q̇, scalar or (nv,) [rad/s | m/s].
        seed: seed of the generator (runs repeat bit for bit).
    """

    q_std: float | Sequence[float] = 0.0
    v_std: float | Sequence[float] = 0.0
    seed: int = 0
