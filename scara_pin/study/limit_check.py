"""The stability limits checked by simulation: regulation at the hold just below and above T*.

:func:`~scara_pin.study.sampled_loop.stability_limit` predicts, from the linearised loop, that
regulation at the workspace centre decays at periods below T* and does not above it. Here the
prediction meets the simulator: a regulation run (:func:`regulation_run`) starts q* + offset at
rest on the nominal plant and reports the largest joint error and |s| over its last quarter;
:func:`check_limit` runs it at (1 − margin) T* and (1 + margin) T*. Above T* the loop can grow
until it diverges, or settle into a limit cycle: for the explicit TSM (T* = 0) at every T, for
the ITSM in a cycle of size ~ s* (:mod:`~scara_pin.study.sampled_loop`), which can lie below
the round-off of q, so |s| is reported too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import real_scalar
from ..control.controller import Controller, ReferencePoint
from ..control.references import hold
from ..exceptions import ImplicitSolverError, InvalidInputError, SimulationDivergedError
from ..model.robot import Robot, as_robot
from ..sim.simulator import simulate
from .sampled_loop import ControllerFactory, StabilityLimit, hold_reference


def _positive(name: str, value: object, unit: str) -> float:
    x = real_scalar(name, value, f"a finite number > 0 {unit}")
    if not (math.isfinite(x) and x > 0):
        raise InvalidInputError(name, value, f"a finite number > 0 {unit}")
    return x


@dataclass(frozen=True, kw_only=True)
class RegulationRun:
    """One regulation run at the hold from a small offset, for :func:`check_limit`.

    Attributes:
        period: T [s]; ticks: periods simulated.
        offset: the initial offset of the joint error [rad | m].
        last: max |q − q*| over the last quarter of the ticks, per joint (nv,) [rad | m].
        sliding: max |s| over the last quarter, per joint (nv,) [rad/s | m/s] (NaN for a law
            without a sliding variable): a cycle below the position's round-off shows here.
        stopped_at: the time the run stopped [s], or None when it ran to the end.
        reason: why it stopped (the diverged state, or the implicit step's failure), or "".
    """

    period: float
    ticks: int
    offset: float
    last: np.ndarray
    sliding: np.ndarray
    stopped_at: float | None
    reason: str = ""

    @property
    def growing(self) -> bool:
        """True when it stopped, or the error did not decay below its start (last quarter ≥ offset)."""
        return self.stopped_at is not None or bool(self.last.max() >= self.offset)


class TimedController:
    """A controller that remembers the time of its last tick, to date a failure of its step.

    Args:
        controller: the controller it calls (its ``name``, ``reset`` and ``sliding_variable`` too).

    Attributes:
        time: the time of the last :meth:`compute` call [s].
    """

    def __init__(self, controller: Controller) -> None:
        self.controller = controller
        self.name = controller.name
        self.time = 0.0

    @property
    def sliding_variable(self) -> np.ndarray | None:
        """The controller's last sliding variable (nv,) [rad/s | m/s], or None."""
        return getattr(self.controller, "sliding_variable", None)

    def reset(self) -> None:
        """Reset the controller."""
        self.controller.reset()

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """The controller's τ (nv,) [N·m | N]; remembers ``t`` [s]."""
        self.time = t
        return self.controller.compute(t, q, v, reference)


def regulation_run(
    factory: ControllerFactory,
    nominal: Robot,
    period: float,
    *,
    ticks: int = 400,
    offset: float = 1e-6,
    joint: int | None = None,
) -> RegulationRun:
    """Regulation at the hold from q* + offset (one joint, or all), q̇ = 0, for ``ticks`` periods.

    A run that diverges (:class:`~scara_pin.exceptions.SimulationDivergedError`) or whose
    implicit step fails (:class:`~scara_pin.exceptions.ImplicitSolverError`) is returned with
    the time it stopped and why, not raised.

    Args:
        factory: (nominal, dt) → the controller.
        nominal: the nominal SCARA, also the plant.
        period: T [s].
        ticks: periods simulated, ≥ 8.
        offset: the initial offset [rad | m].
        joint: the joint offset (0-based), or None for every joint.
    """
    as_robot("nominal", nominal)
    period = _positive("period", period, "[s]")
    if isinstance(ticks, bool) or not isinstance(ticks, int) or ticks < 8:
        raise InvalidInputError("ticks", ticks, "an integer ≥ 8")
    ref = hold_reference(nominal)
    quarter = ticks // 4
    offset = _positive("offset", offset, "[rad | m]")
    dq = np.full(nominal.nv, offset) if joint is None else np.eye(nominal.nv)[joint] * offset
    clock = TimedController(factory(nominal, period))
    inf = np.full(nominal.nv, math.inf)
    try:
        res = simulate(
            nominal, clock, hold(ref.q), duration=ticks * period, q0=ref.q + dq, v0=np.zeros(nominal.nv), dt=period
        )
    except SimulationDivergedError as exc:
        return RegulationRun(
            period=period, ticks=ticks, offset=offset, last=inf, sliding=inf, stopped_at=exc.time, reason=str(exc)
        )
    except ImplicitSolverError as exc:
        return RegulationRun(
            period=period, ticks=ticks, offset=offset, last=inf, sliding=inf, stopped_at=clock.time, reason=str(exc)
        )
    last = np.abs(res.joint_error[-quarter:]).max(axis=0)
    sliding = np.full(nominal.nv, math.nan) if res.sliding is None else np.abs(res.sliding[-quarter:]).max(axis=0)
    return RegulationRun(period=period, ticks=ticks, offset=offset, last=last, sliding=sliding, stopped_at=None)


def check_limit(
    factory: ControllerFactory,
    nominal: Robot,
    limit: StabilityLimit,
    *,
    margin: float = 0.05,
    ticks: int = 400,
    offset: float = 1e-6,
) -> tuple[RegulationRun, RegulationRun] | None:
    """Regulation runs at (1 − margin) T* and (1 + margin) T*, offset on the unstable mode's joint.

    The prediction is that the first decays and the second grows (or diverges, or settles in a
    cycle that does not decay); :attr:`RegulationRun.growing` says which happened.

    Args:
        factory: (nominal, dt) → the controller.
        nominal: the nominal SCARA, also the plant.
        limit: the controller's :class:`StabilityLimit` (bounded, T* > 0).
        margin: the relative distance from T*, in (0, 1).
        ticks: periods of each run.
        offset: the initial offset [rad | m].

    Returns:
        (below, above), or None when T* = 0 or unbounded (nothing to bracket).
    """
    as_robot("nominal", nominal)
    margin = real_scalar("margin", margin, "a relative margin in (0, 1)")
    if not 0 < margin < 1:
        raise InvalidInputError("margin", margin, "a relative margin in (0, 1)")
    if limit.period == 0 or not limit.bounded:
        return None
    below, above = ((1 - margin) * limit.period, (1 + margin) * limit.period)
    kw = {"ticks": ticks, "offset": offset, "joint": limit.joint}
    return regulation_run(factory, nominal, below, **kw), regulation_run(factory, nominal, above, **kw)


__all__ = ["RegulationRun", "TimedController", "check_limit", "regulation_run"]
