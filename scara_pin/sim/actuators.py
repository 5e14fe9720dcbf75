"""What the drives do with the controller's torque: saturation and a transport delay.

:func:`~scara_pin.sim.simulator.simulate` applies the controller's output τ_k through this
path, built once per run:

1. **Saturation** (``torque_limit``): τ clipped element-wise to ±τ_max. :attr:`TorqueLimit.MODEL`
   reads τ_max from the plant's ``model.effortLimit`` (the URDF's ``<limit effort>``; for the
   SCARA a stated choice, docs/model.md), or τ_max is an (nv,) array [N·m | N].
2. **Delay** (``delay_ticks`` = d ≥ 0 controller periods): the torque computed from the
   measurement at t_k is applied over [t_{k+d}, t_{k+d+1}). With d = 1 (a controller that
   computes during one period and writes its output at the next tick, the common case on a
   real drive) τ_k acts one period late. The first d periods, before any delayed output has
   arrived, hold the first computed torque τ_0 (as if the controller had been running at the
   initial state): a plant starting at rest in equilibrium stays there.

The result's ``tau`` is the torque *applied* over each period (after saturation and delay);
``meta`` names both options (``torque_limit`` as a list or None, ``delay_ticks``).
"""

from __future__ import annotations

import enum
import numbers
from collections import deque

import numpy as np

from .._validation import as_vector, real_array
from ..exceptions import InvalidInputError
from ..model.robot import Robot, as_robot


class TorqueLimit(enum.Enum):
    """Named torque limits of :func:`~scara_pin.sim.simulator.simulate` (besides None and an (nv,) array)."""

    #: The plant's effort limits (``model.effortLimit``, from the URDF).
    MODEL = "model"


def torque_limit(plant: Robot, limit: object) -> np.ndarray | None:
    """``torque_limit`` as (nv,) limits > 0 [N·m | N], or None (no saturation).

    Raises:
        InvalidInputError: a string, a wrong shape, or a limit ≤ 0, naming ``torque_limit``.
    """
    as_robot("plant", plant)
    if limit is None:
        return None
    if limit is TorqueLimit.MODEL:
        out = np.asarray(plant.model.effortLimit, dtype=float).copy()
    elif isinstance(limit, str | TorqueLimit):
        raise InvalidInputError(
            "torque_limit",
            limit,
            "None, TorqueLimit.MODEL or an (nv,) array [N·m | N]",
            "strings are not accepted: the URDF limits are TorqueLimit.MODEL",
        )
    else:
        out = as_vector("torque_limit", real_array("torque_limit", limit, "(nv,) [N·m | N]"), plant.nv)
    if not np.all(out > 0):
        raise InvalidInputError("torque_limit", out, "positive limits [N·m | N]")
    return out


def delay_ticks(value: object) -> int:
    """``delay_ticks`` as an int ≥ 0 [controller periods], or InvalidInputError naming it."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral) or value < 0:
        raise InvalidInputError("delay_ticks", value, "an integer ≥ 0 [controller periods]")
    return int(value)


class DelayLine:
    """A first-in first-out line of d torques: :meth:`push` τ_k, get back τ_{k−d} (τ_0 for k < d).

    Args:
        ticks: the delay d ≥ 1 [controller periods].
    """

    def __init__(self, ticks: int) -> None:
        self.ticks = ticks
        self._line: deque[np.ndarray] | None = None

    def push(self, tau: np.ndarray) -> np.ndarray:
        """Queue τ_k (computed at t_k) and return the torque to apply over [t_k, t_{k+1})."""
        if self._line is None:  # the first tick: τ_0 fills the line
            self._line = deque([tau] * self.ticks)
        self._line.append(tau)
        return self._line.popleft()
