"""The paper's performance numbers, each defined precisely.

All take a :class:`~scara_pin.sim.results.SimulationResult` (or its arrays) and return floats in SI
units. The Cartesian tracking error is e(t) = ‖x(t) − x_ref(t)‖ [m], the distance between the
plant's tool and the reference's tool position (forward kinematics of q_d), at the
controller's samples.

Every argument is checked on entry: a result that is not a
:class:`~scara_pin.sim.results.SimulationResult`, a window that is not a (start, stop) pair of
finite times with start ≤ stop, a joint that is not an index, a time or a tolerance that is not
a finite real raise :class:`~scara_pin.exceptions.InvalidInputError` naming the argument.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import real_scalar
from ..exceptions import InvalidInputError
from .results import SimulationResult

#: Windows read off the paper's figures [s].
TRANSIENT_WINDOW = (0.0, 0.25)  # Figs. 4, 7, 10, 12: 0–250 ms
STATIONARY_WINDOW = (0.5, 3.0)  # Figs. 5, 8, 11, 13: 500–3000 ms
CORNER_WINDOW = (1.4, 1.9)  # Figs. 6, 9: 1400–1900 ms


def _result(result: object) -> SimulationResult:
    if not isinstance(result, SimulationResult):
        raise InvalidInputError("result", result, "a SimulationResult")
    return result


def _time(name: str, value: object) -> float:
    x = real_scalar(name, value, "a finite time [s]")
    if not math.isfinite(x):
        raise InvalidInputError(name, value, "a finite time [s]")
    return x


def _pair(window: object) -> tuple[float, float]:
    """``window`` as (start, stop), finite times with start ≤ stop [s]."""
    expected = "a (start, stop) pair of finite times [s], start ≤ stop"
    try:
        start, stop = window  # type: ignore[misc]
    except (TypeError, ValueError):
        raise InvalidInputError("window", window, expected) from None
    if isinstance(window, str | bytes | dict | set):
        raise InvalidInputError("window", window, expected)
    start, stop = real_scalar("window", start, expected), real_scalar("window", stop, expected)
    if not (math.isfinite(start) and math.isfinite(stop) and start <= stop):
        raise InvalidInputError("window", window, expected)
    return start, stop


def _tolerance(value: object) -> float:
    x = real_scalar("tolerance", value, "a finite tolerance ≥ 0")
    if not (math.isfinite(x) and x >= 0):
        raise InvalidInputError("tolerance", value, "a finite tolerance ≥ 0")
    return x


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
    return float(_window(_result(result).t, result.task_error, *_pair(window), "transient error").max())


def stationary_error(result: SimulationResult, window: tuple[float, float] = STATIONARY_WINDOW) -> float:
    """Largest Cartesian error once the transient is over (default 0.5 s to 3 s) [m].

    max_{t ∈ [0.5 s, 3 s]} ‖x(t) − x_ref(t)‖: the level the paper's "stationary response"
    figures (500–3000 ms) show.
    """
    return float(_window(_result(result).t, result.task_error, *_pair(window), "stationary error").max())


def corner_error(result: SimulationResult, window: tuple[float, float] = CORNER_WINDOW) -> float:
    """Largest Cartesian error around the path's corner (default 1.4 s to 1.9 s) [m]."""
    return float(_window(_result(result).t, result.task_error, *_pair(window), "corner error").max())


def _joint_index(result: SimulationResult, joint: int) -> int:
    nv = _result(result).joint_error.shape[1]
    if isinstance(joint, bool | np.bool_) or not (isinstance(joint, int | np.integer) and 0 <= joint < nv):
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
    start, stop = _pair((start, result.t[-1] if stop is None else stop))
    e = _window(result.t, result.joint_error[:, joint], start, stop, "peak-to-peak")
    return float(e.max() - e.min())


def settling_time(result: SimulationResult, tolerance: float, *, start: float = 0.0) -> float:
    """First time after ``start`` from which the Cartesian error stays below ``tolerance`` [s].

    Returns ``inf`` if the error is above the tolerance at the last sample.
    """
    return _stays_below(_result(result).t, result.task_error, _tolerance(tolerance), _time("start", start))


def recovery_time(result: SimulationResult, joint: int, *, start: float, tolerance: float) -> float:
    """Time from ``start`` until one joint's error |q_j − q_d,j| stays below ``tolerance`` [s].

    Returns ``inf`` if the error is above the tolerance at the last sample.
    """
    joint = _joint_index(result, joint)
    start = _time("start", start)
    return _stays_below(result.t, np.abs(result.joint_error[:, joint]), _tolerance(tolerance), start) - start
