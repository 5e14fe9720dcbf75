"""The paper's performance numbers, each defined precisely.

All take a :class:`~scara_pin.sim.results.SimulationResult` (or its arrays) and return floats in SI
units. The Cartesian tracking error is e(t) = ‖x(t) − x_ref(t)‖ [m], the distance between the
plant's tool and the reference's tool position (forward kinematics of q_d), at the
controller's samples.
"""

from __future__ import annotations

import numpy as np

from ..exceptions import InvalidInputError
from .results import SimulationResult

#: Windows read off the paper's figures [s].
TRANSIENT_WINDOW = (0.0, 0.25)  # Figs. 4, 7, 10, 12: 0–250 ms
STATIONARY_WINDOW = (0.5, 3.0)  # Figs. 5, 8, 11, 13: 500–3000 ms
CORNER_WINDOW = (1.4, 1.9)  # Figs. 6, 9: 1400–1900 ms


def _window(t: np.ndarray, values: np.ndarray, start: float, stop: float, what: str) -> np.ndarray:
    keep = (t >= start - 1e-12) & (t <= stop + 1e-12)
    if not np.any(keep):
        raise InvalidInputError(
            "window", (start, stop), f"a window overlapping the run [{t[0]:g}, {t[-1]:g}] s", f"for the {what}"
        )
    return values[keep]


def transient_error(result: SimulationResult, window: tuple[float, float] = TRANSIENT_WINDOW) -> float:
    """Largest Cartesian error over the transient window (default the first 250 ms) [m].

    max_{t ∈ [0, 0.25 s]} ‖x(t) − x_ref(t)‖.
    """
    return float(_window(result.t, result.task_error, *window, "transient error").max())


def stationary_error(result: SimulationResult, window: tuple[float, float] = STATIONARY_WINDOW) -> float:
    """Largest Cartesian error once the transient is over (default 0.5 s to 3 s) [m].

    max_{t ∈ [0.5 s, 3 s]} ‖x(t) − x_ref(t)‖: the level the paper's "stationary response"
    figures (500–3000 ms) show.
    """
    return float(_window(result.t, result.task_error, *window, "stationary error").max())


def corner_error(result: SimulationResult, window: tuple[float, float] = CORNER_WINDOW) -> float:
    """Largest Cartesian error around the path's corner (default 1.4 s to 1.9 s) [m]."""
    return float(_window(result.t, result.task_error, *window, "corner error").max())


def _joint_index(result: SimulationResult, joint: int) -> int:
    nv = result.joint_error.shape[1]
    if not (isinstance(joint, int | np.integer) and 0 <= joint < nv):
        raise InvalidInputError("joint", joint, f"a joint index in [0, {nv})")
    return int(joint)


def _stays_below(t: np.ndarray, e: np.ndarray, tolerance: float, start: float) -> float:
    """First time ≥ start from which e stays ≤ tolerance [s]; inf if above at the last sample."""
    above = np.flatnonzero((e > tolerance) & (t >= start - 1e-12))
    if above.size == 0:
        return float(max(start, t[0]))
    last = above[-1]
    return float("inf") if last == len(t) - 1 else float(t[last + 1])


def peak_to_peak_joint_error(result: SimulationResult, joint: int, start: float, stop: float | None = None) -> float:
    """Peak-to-peak error of one joint from ``start`` on [rad | m].

    max_t (q_j − q_d,j) − min_t (q_j − q_d,j) over t ∈ [start, stop] (stop default: the end).
    For the disturbance experiment, start = the disturbance time (0.3 s).
    """
    joint = _joint_index(result, joint)
    e = _window(result.t, result.joint_error[:, joint], start, result.t[-1] if stop is None else stop, "peak-to-peak")
    return float(e.max() - e.min())


def settling_time(result: SimulationResult, tolerance: float, *, start: float = 0.0) -> float:
    """First time after ``start`` from which the Cartesian error stays below ``tolerance`` [s].

    Returns ``inf`` if the error is above the tolerance at the last sample.
    """
    return _stays_below(result.t, result.task_error, tolerance, start)


def recovery_time(result: SimulationResult, joint: int, *, start: float, tolerance: float) -> float:
    """Time from ``start`` until one joint's error |q_j − q_d,j| stays below ``tolerance`` [s].

    Returns ``inf`` if the error is above the tolerance at the last sample.
    """
    joint = _joint_index(result, joint)
    return _stays_below(result.t, np.abs(result.joint_error[:, joint]), tolerance, start) - start
