"""A demo motion for the viewer: smooth, periodic, within the joint limits, with tool paths.

``scara-pin view`` shows it; the tests use it as a stand-in for a simulation result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._validation import positive_scalar
from ..model.robot import Robot, as_robot
from ..model.scara import load_scara
from .limits import check_playback
from .motion import tool_path


@dataclass(frozen=True, kw_only=True, eq=False)
class DemoResult:
    """A stand-in for a simulation result (the attributes :func:`~scara_pin.viz.viewer.show_result` reads).

    Attributes:
        t: times, (N,) [s].
        q: "executed" joint trajectory, (N, nq): ``q_desired`` plus an error decaying from 25 %
            of each joint's amplitude with a 0.4 s time constant [rad | m].
        q_desired: the smooth periodic motion of :func:`demo_motion`, (N, nq) [rad | m].
        x_desired: tool path of ``q_desired``, (N, 3) [m].
        x: tool path of ``q``, (N, 3) [m].
    """

    t: np.ndarray
    q: np.ndarray
    q_desired: np.ndarray
    x_desired: np.ndarray
    x: np.ndarray


def demo_motion(robot: Robot, *, duration: float = 4.0, rate: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """A smooth periodic joint motion within the joint limits, for demos and tests.

    Every joint with one coordinate (revolute, prismatic) follows
    q_j(t) = c_j + a_j sin(2π k_j t / T + φ_j), with c_j the middle of its limits, a_j = 35 %
    of their half-range (at most 1 rad or 1 m; 0.5 if unbounded), k_j = 1, 2, 1, 2, ... and
    φ_j = j π / 3; other joints (free-flyer, spherical) stay at the neutral configuration. The
    motion has period T = ``duration``, so that a looped animation has no jump.

    Args:
        robot: the robot.
        duration: the period T [s], at most :data:`~scara_pin.viz.limits.MAX_PLAYBACK` (600 s).
        rate: samples per second [1/s]; N = round(T · rate) + 1 samples, t from 0 to T.

    Returns:
        ``(t, q)``: t (N,) [s] and q (N, nq) [rad | m].
    """
    as_robot("robot", robot)
    duration = check_playback("duration", positive_scalar("duration", duration))
    rate = positive_scalar("rate", rate)
    model = robot.model
    n = max(2, int(round(duration * rate)) + 1)
    t = np.linspace(0.0, duration, n)
    q = np.tile(pin.neutral(model), (n, 1))
    j = 0
    for jid in range(1, model.njoints):
        if model.nqs[jid] != 1 or model.nvs[jid] != 1:
            continue
        iq = model.idx_qs[jid]
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        if np.isfinite(lo) and np.isfinite(hi) and hi - lo < 1e6:
            centre, amplitude = 0.5 * (lo + hi), min(0.35 * 0.5 * (hi - lo), 1.0)
        else:
            centre, amplitude = q[0, iq], 0.5
        k = 1 + j % 2
        q[:, iq] = centre + amplitude * np.sin(2 * np.pi * k * t / duration + j * np.pi / 3)
        j += 1
    return t, q


def demo_result(robot: Robot | None = None, *, duration: float = 4.0, rate: float = 50.0) -> DemoResult:
    """A result-like motion for the viewer before simulations exist (see :class:`DemoResult`).

    Args:
        robot: the robot (default :func:`scara_pin.load_scara`).
        duration: period of the desired motion [s].
        rate: samples per second [1/s].
    """
    as_robot("robot", robot, optional=True)
    if robot is None:
        robot = load_scara()
    t, q_desired = demo_motion(robot, duration=duration, rate=rate)
    amplitude = 0.5 * (q_desired.max(axis=0) - q_desired.min(axis=0))
    q = q_desired + 0.25 * amplitude * np.exp(-t / 0.4)[:, None]
    return DemoResult(t=t, q=q, q_desired=q_desired, x_desired=tool_path(robot, q_desired), x=tool_path(robot, q))


__all__ = ["DemoResult", "demo_motion", "demo_result"]
