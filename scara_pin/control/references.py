"""Joint references: what a controller tracks, from a task-space path or given in joint space.

:class:`JointReference` turns a task-space path (:mod:`scara_pin.control.paths`) into joint
references through the analytic inverse kinematics and the task Jacobian J(q)::

    q_d = IK(x_d),   q̇_d = J(q_d)⁻¹ ẋ_d,   q̈_d = J(q_d)⁻¹ (ẍ_d − J̇(q_d, q̇_d) q̇_d).

:class:`JointSine` is a joint-space sine (tests, benchmarks, excitation), :func:`hold` a
constant reference for regulation, and :class:`TabulatedReference` a reference evaluated once
on the controller's grid. Any callable t [s] → :class:`~scara_pin.control.controller.ReferencePoint`
or (q_d, q̇_d, q̈_d) is a reference too (:func:`reference_function`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_array, finite_result, is_vector, positive_scalar, real_array
from ..exceptions import InvalidInputError
from ..model.kinematics import Elbow, _elbow_sign, _task_jacobian_derivatives, _task_jacobians
from ..model.robot import Robot, as_robot
from ..model.scara_ik import ScaraKinematics, _check_not_singular
from .controller import ReferencePoint, reference_point
from .paths import TaskPath, _shape, _times, sample_count


@dataclass(frozen=True, kw_only=True, eq=False)
class JointReference:
    """Joint references (q_d, q̇_d, q̈_d) of a task-space path for the SCARA.

    ::

        q_d = IK(x_d),   q̇_d = J(q_d)⁻¹ ẋ_d,   q̈_d = J(q_d)⁻¹ (ẍ_d − J̇(q_d, q̇_d) q̇_d)

    with the analytic inverse kinematics on the chosen elbow branch and Pinocchio's task
    Jacobian and its derivative (:mod:`scara_pin.model.kinematics`). The geometry is read from the
    robot once, on construction. Calling the object with a scalar time costs ≈ 50 µs (a 1 kHz
    simulator's tick); with an array of N times it is vectorised except for the per-sample
    Jacobians.

    On construction the path is checked on [0, duration] every ``check_dt``: every sample must
    be reachable on the branch and away from the elbow singularity, so that a bad placement
    fails at once, naming the time. Calls outside the checked samples raise the same errors.

    Attributes:
        robot: the SCARA whose model defines IK and J (the controller's nominal robot).
        path: a :class:`~scara_pin.control.paths.TaskPath` (:class:`~scara_pin.control.paths.Circle`,
            :class:`~scara_pin.control.paths.Polyline`, :class:`~scara_pin.control.paths.Hold`, …).
        elbow: ``"right"`` (q2 > 0) or ``"left"`` (q2 < 0).
        check_dt: step [s] of the check on construction; ``None`` skips it.

    Raises:
        UnreachableTargetError: a sample of the path is outside the workspace (argument ``path``).
        SingularityError: a sample needs |q2| < :data:`~scara_pin.model.kinematics.ELBOW_SINGULARITY_THRESHOLD`.
        InvalidInputError: bad ``elbow`` or ``check_dt``, a path without ``evaluate`` and
            ``duration``, or a robot that is not a SCARA.
    """

    robot: Robot
    path: TaskPath
    elbow: Elbow = "right"
    check_dt: float | None = 1e-3
    _geometry: ScaraKinematics = field(init=False, repr=False)
    _sign: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        as_robot("robot", self.robot)
        object.__setattr__(self, "_sign", _elbow_sign(self.elbow))
        if not isinstance(self.path, TaskPath):
            raise InvalidInputError("path", self.path, "a path with evaluate(t) and duration (a TaskPath)")
        object.__setattr__(self, "_geometry", ScaraKinematics.from_robot(self.robot))
        if self.check_dt is not None:
            self.configuration(_check_times(self.check_dt, self.path.duration))

    def configuration(self, t: ArrayLike) -> np.ndarray:
        """q_d(t) only, shape (4,) or (N, 4) [rad, rad, rad, m].

        Args:
            t: a time [s], or times of shape (N,) [s].

        Raises:
            UnreachableTargetError: a sample is outside the workspace.
            SingularityError: a sample is too close to the elbow singularity.
        """
        tt, single = _times(t)
        x, _, _ = self.path.evaluate(tt)
        q = self._solve(tt, x)
        return q[0] if single else q

    def _solve(self, tt: np.ndarray, x: np.ndarray) -> np.ndarray:
        q = self._geometry.solve(x, self._sign, argument="path", times=tt)
        _check_not_singular(q, argument="path", values=x, times=tt)
        return q

    def __call__(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_d, q̇_d, q̈_d) at t [s]: each (4,) for a scalar t, (N, 4) for t of shape (N,).

        Units [rad, rad, rad, m], [rad/s, …, m/s], [rad/s², …, m/s²]. At the polyline's corner
        the right-hand limits (see :class:`~scara_pin.control.paths.Polyline`).
        """
        tt, single = _times(t)
        x, xd, xdd = self.path.evaluate(tt)
        q = self._solve(tt, x)
        if tt.size == 1:  # a simulator's tick: skip the batched machinery
            jac = _task_jacobians(self.robot, q)
            qd = np.linalg.solve(jac[0], xd[0])[None]
            jdot = _task_jacobian_derivatives(self.robot, q, qd)
            qdd = np.linalg.solve(jac[0], xdd[0] - jdot[0] @ qd[0])[None]
        else:  # a batch (the table, the fine times): the closed-form Jacobians, vectorised
            jac = self._geometry.jacobians(q)
            qd = np.linalg.solve(jac, xd[..., None])[..., 0]
            jdot = self._geometry.jacobian_derivatives(q, qd)
            rhs = xdd - np.einsum("nij,nj->ni", jdot, qd)
            qdd = np.linalg.solve(jac, rhs[..., None])[..., 0]
        return _shape(q, qd, qdd, single)


def _check_times(check_dt: object, duration: object) -> np.ndarray:
    """0, check_dt, 2 check_dt, … ≤ duration, and duration itself: the samples checked on construction."""
    duration = positive_scalar("path.duration", duration)
    dt = positive_scalar("check_dt", check_dt)
    if dt > duration:
        raise InvalidInputError(
            "check_dt", check_dt, f"a step ≤ the path's duration {duration:g} s", "it would check t = 0 only"
        )
    n = sample_count("check_dt", dt, duration)
    t = np.arange(n) * dt
    t = t[t <= duration * (1 + 1e-12)]
    if t[-1] < duration * (1 - 1e-12):  # the end of the path is checked too
        t = np.append(t, duration)
    return t


def _real(name: str, value: object, shape: tuple[int | None, ...]) -> np.ndarray:
    """A new finite float64 array of ``shape`` (strings, bools, complex refused), naming ``name``."""
    return as_array(name, real_array(name, value, f"a real array of shape {shape}"), shape)


@dataclass(frozen=True, kw_only=True, eq=False)
class JointSine:
    """A joint-space reference q_d(t) = centre + amplitude ∘ sin(ω t + phase).

    For any robot with nq = nv (regulation tests, excitation for identification, benchmarks).
    Then q̇_d = ω amplitude ∘ cos(ω t + phase) and q̈_d = −ω² amplitude ∘ sin(ω t + phase).

    Attributes:
        centre: (n,) [rad | m]; amplitude: (n,) [rad | m]; angular_velocity: ω > 0 [rad/s];
        phase: (n,) [rad] (default zeros).
    """

    centre: Any
    amplitude: Any
    angular_velocity: float = 2.0
    phase: Any = None

    def __post_init__(self) -> None:
        centre = _real("centre", self.centre, (None,))
        n = centre.shape[0]
        object.__setattr__(self, "centre", centre)
        object.__setattr__(self, "amplitude", _real("amplitude", self.amplitude, (n,)))
        phase = np.zeros(n) if self.phase is None else _real("phase", self.phase, (n,))
        object.__setattr__(self, "phase", phase)
        object.__setattr__(self, "angular_velocity", positive_scalar("angular_velocity", self.angular_velocity))

    def __call__(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_d, q̇_d, q̈_d) at t [s]: each (n,) for a scalar t, (N, n) for t of shape (N,).

        Raises:
            NonFiniteResultError: finite values whose products overflow float64 (ω t or
                amplitude·ω² near 1e300), naming ``t`` and the sine's parameters.
        """
        tt, single = _times(t)
        w = self.angular_velocity
        with np.errstate(over="ignore", invalid="ignore"):  # an overflow is named below, not warned
            arg = w * tt[:, None] + self.phase
            s, c = np.sin(arg), np.cos(arg)
            q, v, a = self.centre + self.amplitude * s, self.amplitude * w * c, -self.amplitude * w * w * s
        names = ("t", "centre", "amplitude", "angular_velocity", "phase")
        inputs = (tt, self.centre, self.amplitude, np.array([w]), self.phase)
        for out in (q, v, a):
            finite_result("JointSine", out, names, *inputs)
        return (q[0], v[0], a[0]) if single else (q, v, a)


def joint_reference(
    robot: Robot, path: TaskPath, t: ArrayLike, *, elbow: Elbow = "right"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q_d, q̇_d, q̈_d) of ``path`` at t [s], each (4,) or (N, 4); see :class:`JointReference`.

    A one-off convenience: it checks only the requested times. For repeated queries (a
    simulator's ticks) build a :class:`JointReference` once.

    Args:
        robot: the SCARA whose model defines IK and J.
        path: the task-space path (:class:`~scara_pin.control.paths.TaskPath`).
        t: a time [s], or times of shape (N,) [s].
        elbow: ``"right"`` (q2 > 0) or ``"left"`` (q2 < 0).
    """
    as_robot("robot", robot)
    return JointReference(robot=robot, path=path, elbow=elbow, check_dt=None)(t)


def hold(q: ArrayLike) -> Callable[[float], ReferencePoint]:
    """A constant reference at configuration q (zero velocity and acceleration), for regulation.

    Args:
        q: the configuration to hold, shape (nq,) [rad | m] (copied).

    Returns:
        t [s] → the same :class:`~scara_pin.control.controller.ReferencePoint` (q, 0, 0).
    """
    q = as_array("q", real_array("q", q, "a configuration, shape (nq,) [rad | m]"), (None,))
    zero = np.zeros_like(q)
    ref = ReferencePoint(q=q, v=zero, a=zero)
    return lambda t: ref


class TabulatedReference:
    """A reference evaluated once on the controller's grid t_k = k·dt and looked up by index.

    The simulator queries the reference at every tick; a path's joint reference costs tens of
    µs per scalar call but much less per sample on an array, so precomputing pays.

    Args:
        reference: a vectorised reference, t of shape (N,) [s] → (q_d, q̇_d, q̈_d) each (N, n)
            [rad | m, rad/s | m/s, rad/s² | m/s²], or an object with such an ``evaluate``.
        duration: last time [s].
        dt: the grid step [s] (the controller's period).

    Attributes:
        source: the reference the table was built from (vectorised), kept so that the plant's
            record between the ticks (:mod:`scara_pin.sim.dense`) can evaluate it there.
    """

    def __init__(self, reference: object, duration: float, dt: float) -> None:
        self.dt = positive_scalar("dt", dt)
        duration = positive_scalar("duration", duration, allow_zero=True)
        n = sample_count("dt", self.dt, duration) if duration > 0 else 1
        if abs((n - 1) * self.dt - duration) > 1e-9 * duration:
            raise InvalidInputError(
                "duration", duration, f"a whole number of steps dt = {self.dt:g} s (within 1e-9 relative)"
            )
        self.t = self.dt * np.arange(n)
        self.source = reference
        out = reference_function(reference)(self.t)
        expected = f"(q_d, q̇_d, q̈_d) of shapes (N, nq), (N, nv), (N, nv) for N = {n} times"
        try:
            q, v, a = out
        except (TypeError, ValueError):
            raise InvalidInputError("reference", reference, expected, f"it returned {type(out).__name__}") from None
        self.q, self.v, self.a = (
            np.atleast_2d(real_array(f"reference.{name}", x, expected)) for name, x in zip("qva", (q, v, a))
        )
        if not (self.q.shape[0] == self.v.shape[0] == self.a.shape[0] == n) or self.v.shape != self.a.shape:
            raise InvalidInputError("reference", reference, expected, f"shapes {self.q.shape}, {self.v.shape}")
        for name, x in zip("qva", (self.q, self.v, self.a)):
            as_array(f"reference.{name}", x, (n, x.shape[1]))  # finite, 2-D

    def __call__(self, t: float) -> ReferencePoint:
        """The tabulated (q_d, q̇_d, q̈_d) at the grid time t = k·dt.

        Args:
            t: a time of the grid [s], within 1e-9 relative of k·dt, 0 ≤ t ≤ duration.

        Raises:
            InvalidInputError: ``t`` is not a grid time.
        """
        k = int(round(t / self.dt))
        if abs(k * self.dt - t) > 1e-9 * max(1.0, abs(t)) or not 0 <= k < len(self.t):
            raise InvalidInputError("t", t, f"a grid time k·{self.dt:g} s in [0, {self.t[-1]:g}] s")
        return ReferencePoint(q=self.q[k], v=self.v[k], a=self.a[k])


def as_reference_point(value: object, nq: int, nv: int, t: float) -> ReferencePoint:
    """What ``reference(t)`` returned, checked (:func:`~scara_pin.control.controller.reference_point`).

    Called by the simulator every tick: a ReferencePoint (or tuple) of float64 arrays of the
    right shapes costs three finite sums; the argument names are only built for an error.

    Args:
        value: a :class:`~scara_pin.control.controller.ReferencePoint` or a (q_d, q̇_d, q̈_d)
            tuple [rad | m, rad/s | m/s, rad/s² | m/s²].
        nq: the expected length of q_d.
        nv: the expected length of q̇_d and q̈_d.
        t: the time [s] it was returned for, named in an error (``reference(0.5).q``).

    Returns:
        The reference point, arrays of shapes (nq,), (nv,), (nv,).

    Raises:
        InvalidInputError: not a reference point or a triple; a wrong shape or a non-finite entry.
    """
    if type(value) is ReferencePoint and is_vector(value.q, nq) and is_vector(value.v, nv) and is_vector(value.a, nv):
        return value
    return reference_point(f"reference({t:g})", value, nq, nv)


def reference_function(reference: object) -> Callable[[float], object]:
    """The callable t → reference of ``reference`` (itself, or its ``evaluate``).

    Args:
        reference: a callable t [s] → reference, or an object with ``evaluate(t)`` (a path).

    Raises:
        InvalidInputError: ``reference`` is neither.
    """
    if callable(reference):
        return reference
    evaluate = getattr(reference, "evaluate", None)
    if callable(evaluate):
        return evaluate
    raise InvalidInputError("reference", reference, "a callable t → (q_d, v_d, a_d) or an object with evaluate(t)")


__all__ = [
    "JointReference",
    "JointSine",
    "TabulatedReference",
    "as_reference_point",
    "hold",
    "joint_reference",
    "reference_function",
]
