"""Analytic inverse kinematics of the SCARA, with the elbow branch and the singularity check.

The geometry (d2, d3, the heights, the tool offset, the joint limits) is read from the model
(:class:`ScaraKinematics`), so the inverse follows a modified URDF. A target exactly on a
boundary of the workspace is reached: on a reach circle cos q2 = ±1 is allowed a relative
slack of 1e-12, and a joint within :data:`LIMIT_SLACK` (relative, at least 1e-12 rad or m) of
its limit is set onto it, so that the rounding of x² + y² or of atan2 does not refuse it (a
target exactly on the circle the q2 limit leaves free was refused for 0.15 % of the
headings: q2 came out one ulp beyond 2.6). Elbow branches:
``elbow="right"`` is q2 > 0 and ``elbow="left"`` is q2 < 0; near q2 = 0 (below
:data:`~scara_pin.model.kinematics.ELBOW_SINGULARITY_THRESHOLD`) :func:`inverse_kinematics`
warns with :class:`~scara_pin.exceptions.SingularityWarning`. Conventions:
:mod:`scara_pin.model.kinematics` and docs/kinematics.md.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import finite_result
from ..exceptions import InvalidInputError, SingularityError, SingularityWarning, UnreachableTargetError
from .kinematics import _REACH_RTOL, ELBOW_SINGULARITY_THRESHOLD, Elbow, _elbow_sign, _rows
from .robot import Robot, as_robot
from .scara import scara_geometry

#: Relative slack on the joint limits (and at least 1e-12 rad or m): a joint this close beyond
#: its limit is set onto it (rounding), one further is beyond it (module docstring).
LIMIT_SLACK = 1e-12


@dataclass(frozen=True)
class ScaraKinematics:
    """The SCARA geometry the analytic inverse kinematics needs, read from a model.

    With all joint frames unrotated, a tool frame turned only about z and the tool at
    (a, b, ·) in the frame of joint 4, the pose is::

        (x, y) = base_xy + d2 (c1, s1) + d3 (c12, s12) + Rz(q123) (a, b)
        z = z0 + q4,   φ = q1 + q2 + q3 + tool_yaw.

    Attributes:
        d2: distance from the axis of joint 1 to that of joint 2 [m].
        d3: distance from the axis of joint 2 to that of joint 3 [m].
        base_xy: where the axis of joint 1 crosses the world xy plane [m].
        tool_xy: (a, b), the tool's offset from the axis of joint 3 in the joint-4 frame [m].
        tool_yaw: the tool frame's yaw relative to the joint-4 frame [rad].
        z0: the tool height at q4 = 0 [m].
        lower, upper: joint limits, shape (4,) [rad, rad, rad, m].
    """

    d2: float
    d3: float
    base_xy: tuple[float, float]
    tool_xy: tuple[float, float]
    tool_yaw: float
    z0: float
    lower: tuple[float, float, float, float]
    upper: tuple[float, float, float, float]

    @classmethod
    def from_robot(cls, robot: Robot) -> ScaraKinematics:
        """Read the geometry from ``robot.model`` and its tool frame.

        Raises:
            InvalidInputError: the model is not a SCARA chain (see
                :func:`scara_pin.model.scara.scara_geometry`), or the tool frame is not attached to
                joint 4 or is tilted (its z axis not vertical).
        """
        d2, d3 = scara_geometry(robot)
        model = robot.model
        frame = model.frames[robot.tool_frame_id]
        if frame.parentJoint != 4:
            raise InvalidInputError(
                "robot",
                robot.name,
                "a tool frame attached to joint 4 (the prismatic joint)",
                f"frame {frame.name!r} is on joint {frame.parentJoint}",
            )
        rot = frame.placement.rotation
        if abs(rot[2, 2] - 1.0) > 1e-12:
            raise InvalidInputError(
                "robot", robot.name, "a tool frame whose z axis is vertical", f"frame {frame.name!r} is tilted"
            )
        heights = sum(float(model.jointPlacements[j].translation[2]) for j in range(1, 5))
        t1, tf = model.jointPlacements[1].translation, frame.placement.translation
        return cls(
            d2=d2,
            d3=d3,
            base_xy=(float(t1[0]), float(t1[1])),
            tool_xy=(float(tf[0]), float(tf[1])),
            tool_yaw=math.atan2(rot[1, 0], rot[0, 0]),
            z0=heights + float(tf[2]),
            lower=tuple(float(x) for x in model.lowerPositionLimit),
            upper=tuple(float(x) for x in model.upperPositionLimit),
        )

    def inner_radius(self, q2_limit: float) -> float:
        """Radius [m] of the circle the axis of joint 3 traces at |q2| = ``q2_limit`` [rad]."""
        return math.sqrt(self.d2**2 + self.d3**2 + 2 * self.d2 * self.d3 * math.cos(q2_limit))

    def solve(
        self, poses: np.ndarray, sign: int, *, argument: str = "pose", times: np.ndarray | None = None
    ) -> np.ndarray:
        """Vectorised analytic IK of poses (N, 4) on branch ``sign``; returns q (N, 4).

        Every sample is checked against the workspace; the first failing sample raises.

        Args:
            poses: targets, shape (N, 4) [m, m, m, rad], finite.
            sign: +1 (elbow right, q2 ≥ 0) or −1 (elbow left, q2 ≤ 0).
            argument: the argument name used in error messages.
            times: the time of each sample [s], only for error messages.

        Raises:
            UnreachableTargetError: a target beyond a reach or a joint limit.
        """
        if poses.shape[0] == 1:
            q = self._solve_one(poses[0], sign)
            if q is not None:
                return q[None]
        d2, d3 = self.d2, self.d3
        phi_j = poses[:, 3] - self.tool_yaw  # q1 + q2 + q3
        a, b = self.tool_xy
        px = poses[:, 0] - self.base_xy[0]
        py = poses[:, 1] - self.base_xy[1]
        if a or b:
            c, s = np.cos(phi_j), np.sin(phi_j)
            px, py = px - (c * a - s * b), py - (s * a + c * b)
        r2 = px * px + py * py
        c2 = (r2 - d2 * d2 - d3 * d3) / (2.0 * d2 * d3)
        q = np.empty((poses.shape[0], 4))
        q[:, 1] = sign * np.arccos(np.clip(c2, -1.0, 1.0))
        s2 = np.sin(q[:, 1])
        heading = np.arctan2(py, px)
        elbow_offset = np.arctan2(d3 * s2, d2 + d3 * np.cos(q[:, 1]))
        q[:, 0] = _wrap(heading - elbow_offset)
        q[:, 2] = _wrap(phi_j - q[:, 0] - q[:, 1])
        q[:, 3] = poses[:, 2] - self.z0
        lo, hi = np.array(self.lower), np.array(self.upper)
        q = np.where((q < lo) & (q >= lo - _slack(lo)), lo, q)  # on a limit but for rounding: onto it
        q = np.where((q > hi) & (q <= hi + _slack(hi)), hi, q)
        bad = (np.abs(c2) > 1.0 + _REACH_RTOL) | np.any((q < lo) | (q > hi), axis=1)
        if np.any(bad):
            self._explain(poses, sign, q, np.sqrt(r2), c2, heading + elbow_offset, argument, times)
        return q

    def positions(self, q: np.ndarray) -> np.ndarray:
        """Tool positions in closed form at checked configurations (N, 4), shape (N, 3) [m].

        (x, y) = base_xy + d2 u(q1) + d3 u(q12) + Rz(q123)(a, b), z = z0 + q4 (class
        docstring); equal to Pinocchio's forward kinematics to rounding
        (tests/test_kinematics.py), and vectorised for the simulator's records.
        """
        a, b = self.tool_xy
        t1, t12 = q[:, 0], q[:, 0] + q[:, 1]
        t123 = t12 + q[:, 2]
        c, s = np.cos(t123), np.sin(t123)
        out = np.empty((q.shape[0], 3))
        out[:, 0] = self.base_xy[0] + self.d2 * np.cos(t1) + self.d3 * np.cos(t12) + (c * a - s * b)
        out[:, 1] = self.base_xy[1] + self.d2 * np.sin(t1) + self.d3 * np.sin(t12) + (s * a + c * b)
        out[:, 2] = self.z0 + q[:, 3]
        return out

    def jacobians(self, q: np.ndarray) -> np.ndarray:
        """Task Jacobians in closed form at checked configurations (N, 4), shape (N, 4, 4).

        Rows (x, y, z, φ) as :func:`~scara_pin.model.kinematics.task_jacobian` [m/rad, m/m,
        rad/rad]: with u(θ) = (cos θ, sin θ), u⊥ = (−sin θ, cos θ) and w = Rz(q123)(a, b) the
        tool offset, column j of the xy rows is Σ_{i ≥ j} of d2 u⊥(q1), d3 u⊥(q12), w⊥. Equal
        to Pinocchio's ``computeFrameJacobian`` to rounding (tests/test_kinematics.py), and
        vectorised: the fine reference of the simulator calls it on every fine time.
        """
        cols = self._columns(q)
        out = np.zeros((q.shape[0], 4, 4))
        out[:, :2, 0] = cols[0] + cols[1] + cols[2]
        out[:, :2, 1] = cols[1] + cols[2]
        out[:, :2, 2] = cols[2]
        out[:, 2, 3] = 1.0
        out[:, 3, :3] = 1.0
        return out

    def jacobian_derivatives(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """J̇(q, q̇) in closed form at checked (N, 4) configurations and velocities, (N, 4, 4).

        d/dt u⊥(θ) = −u(θ) θ̇, so column j of the xy rows is −Σ_{i ≥ j} of d2 u(q1) q̇1,
        d3 u(q12) q̇12, w q̇123 [m/rad/s]; the z and φ rows are zero. Equal to Pinocchio's
        ``getFrameJacobianTimeVariation`` to rounding (tests/test_kinematics.py).
        """
        rates = (v[:, 0], v[:, 0] + v[:, 1], v[:, 0] + v[:, 1] + v[:, 2])
        # u = −u⊥⊥: rotate each column of _columns back by −90°, times the angle's rate
        terms = [np.stack((c[:, 1], -c[:, 0]), axis=1) * -rate[:, None] for c, rate in zip(self._columns(q), rates)]
        out = np.zeros((q.shape[0], 4, 4))
        out[:, :2, 0] = terms[0] + terms[1] + terms[2]
        out[:, :2, 1] = terms[1] + terms[2]
        out[:, :2, 2] = terms[2]
        return out

    def _columns(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """d2 u⊥(q1), d3 u⊥(q12), Rz(q123)(a, b)⊥, each (N, 2) [m]."""
        a, b = self.tool_xy
        t1, t12 = q[:, 0], q[:, 0] + q[:, 1]
        t123 = t12 + q[:, 2]
        c, s = np.cos(t123), np.sin(t123)
        w = np.stack((c * a - s * b, s * a + c * b), axis=1)
        return (
            self.d2 * np.stack((-np.sin(t1), np.cos(t1)), axis=1),
            self.d3 * np.stack((-np.sin(t12), np.cos(t12)), axis=1),
            np.stack((-w[:, 1], w[:, 0]), axis=1),
        )

    def _solve_one(self, pose: np.ndarray, sign: int) -> np.ndarray | None:
        """The same for one pose with scalar maths (≈ 10× faster); None if it fails a check."""
        d2, d3 = self.d2, self.d3
        x, y, z, phi = (float(v) for v in pose)
        phi_j = phi - self.tool_yaw
        px, py = x - self.base_xy[0], y - self.base_xy[1]
        a, b = self.tool_xy
        if a or b:
            c, s = math.cos(phi_j), math.sin(phi_j)
            px, py = px - (c * a - s * b), py - (s * a + c * b)
        c2 = (px * px + py * py - d2 * d2 - d3 * d3) / (2.0 * d2 * d3)
        if abs(c2) > 1.0 + _REACH_RTOL:
            return None
        q2 = sign * math.acos(min(1.0, max(-1.0, c2)))
        q1 = _wrap_scalar(math.atan2(py, px) - math.atan2(d3 * math.sin(q2), d2 + d3 * math.cos(q2)))
        q = [q1, q2, _wrap_scalar(phi_j - q1 - q2), z - self.z0]
        for i, (v, lo, hi) in enumerate(zip(q, self.lower, self.upper)):
            if v < lo:
                if v < lo - _slack(lo):
                    return None
                q[i] = lo  # on the limit but for rounding
            elif v > hi:
                if v > hi + _slack(hi):
                    return None
                q[i] = hi
        return np.array(q)

    def _explain(
        self,
        poses: np.ndarray,
        sign: int,
        q: np.ndarray,
        r: np.ndarray,
        c2: np.ndarray,
        q1_other: np.ndarray,
        argument: str,
        times: np.ndarray | None,
    ) -> None:
        """Raise the :class:`UnreachableTargetError` of the first failing sample and check."""
        d2, d3, lo, hi = self.d2, self.d3, self.lower, self.upper
        q1, q2, q3, q4 = q.T
        q1_other = _wrap(q1_other)

        def fail(mask: np.ndarray, bound: str, limit: float, detail: Callable[[int], str]) -> None:
            if np.any(mask):
                i = int(np.argmax(mask))
                at = ""
                if times is not None:
                    at = f" at t = {times[i]:.6g} s"
                elif poses.shape[0] > 1:
                    at = f" at sample {i}"
                raise UnreachableTargetError(argument, poses[i], bound, limit, detail(i) + at)

        def radius(i: int) -> str:
            return f"the axis of joint 3 would be {r[i]:.10g} m from the axis of joint 1"

        def inside(i: int) -> str:
            return (
                f"needs q2 = {q2[i]:.10g} rad: radius {r[i]:.10g} m is inside the "
                f"{self.inner_radius(hi[1] if sign > 0 else lo[1]):.10g} m that the q2 limit allows"
            )

        def q1_detail(i: int) -> str:
            return f"needs q1 = {q1[i]:.6g} rad; the other elbow branch would need q1 = {q1_other[i]:.6g} rad"

        def q3_detail(i: int) -> str:
            return f"needs q3 = φ - q1 - q2 = {q3[i]:.6g} rad"

        def q4_detail(i: int) -> str:
            return f"needs q4 = {q4[i]:.6g} m; z must lie in [{self.z0 + lo[3]:.6g}, {self.z0 + hi[3]:.6g}] m"

        fail(c2 > 1.0 + _REACH_RTOL, "outer reach d2 + d3 =", d2 + d3, radius)
        fail(c2 < -1.0 - _REACH_RTOL, "inner reach |d2 - d3| =", abs(d2 - d3), radius)
        fail(q2 > hi[1], "q2 upper limit", hi[1], inside)
        fail(q2 < lo[1], "q2 lower limit", lo[1], inside)
        fail(q1 < lo[0], "q1 lower limit", lo[0], q1_detail)
        fail(q1 > hi[0], "q1 upper limit", hi[0], q1_detail)
        fail(q3 < lo[2], "q3 lower limit", lo[2], q3_detail)
        fail(q3 > hi[2], "q3 upper limit", hi[2], q3_detail)
        fail(q4 < lo[3], "q4 lower limit", lo[3], q4_detail)
        fail(q4 > hi[3], "q4 upper limit", hi[3], q4_detail)
        raise AssertionError("unreachable: _explain found no failing check")  # pragma: no cover


def _slack(limit: float | np.ndarray) -> float | np.ndarray:
    """How far beyond ``limit`` [rad | m] a joint is still on it: :data:`LIMIT_SLACK` relative, ≥ 1e-12."""
    return LIMIT_SLACK * np.maximum(1.0, np.abs(limit))


def _wrap_scalar(angle: float) -> float:
    """An angle wrapped into [−π, π) [rad], as :func:`_wrap`."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angle(s) wrapped into [−π, π) [rad]."""
    return np.remainder(angle + np.pi, 2.0 * np.pi) - np.pi


def _near_singular(q2: np.ndarray, threshold: float = ELBOW_SINGULARITY_THRESHOLD) -> np.ndarray:
    """Mask of elbow angles q2 [rad] with |sin q2| < sin(threshold): near q2 = 0 or ±π."""
    return np.abs(np.sin(q2)) < math.sin(threshold)


def _singularity_message(q2: float, threshold: float = ELBOW_SINGULARITY_THRESHOLD) -> str:
    """Words for a configuration whose elbow angle q2 [rad] is within ``threshold`` of a singularity."""
    return (
        f"q2 = {q2:.6g} rad is within {threshold:g} rad of the elbow singularity (q2 = 0, arm stretched; "
        f"det J = −d2 d3 sin q2 = 0), joint rates grow as 1/sin q2"
    )


def inverse_kinematics(robot: Robot, pose: ArrayLike, *, elbow: Elbow = "right") -> np.ndarray:
    """Analytic inverse kinematics of the SCARA: the configuration that puts the tool at ``pose``.

    With (px, py) the target's axis of joint 3 relative to the base axis (the tool position
    less its offset, if any) and r² = px² + py²::

        cos q2 = (r² − d2² − d3²) / (2 d2 d3),   q2 = ± arccos(cos q2)   (+: elbow "right")
        q1 = atan2(py, px) − atan2(d3 sin q2, d2 + d3 cos q2)
        q3 = φ − q1 − q2                          (wrapped into [−π, π))
        q4 = z − z0

    d2, d3, z0, the tool offset and the joint limits are read from ``robot.model`` (see
    :class:`ScaraKinematics`). φ may be any real: it is taken modulo 2π.

    Args:
        robot: a SCARA (four joints RZ, RZ, RZ, PZ; see :func:`scara_pin.model.scara.scara_geometry`).
        pose: target (x, y, z, φ), shape (4,) or (N, 4) [m, m, m, rad].
        elbow: ``"right"`` for q2 > 0, ``"left"`` for q2 < 0 (see the module docstring).

    Returns:
        q, shape (4,) or (N, 4) [rad, rad, rad, m], inside the joint limits.

    Raises:
        UnreachableTargetError: the target is outside the workspace; the error names the pose,
            the bound (``"outer reach d2 + d3 ="``, ``"inner reach |d2 - d3| ="``,
            ``"q1 lower limit"`` … ``"q4 upper limit"``) and its value, and the radius or joint
            value the target needs. For N poses, the first failing sample.
        ShapeError, NonFiniteError: bad ``pose``.
        InvalidInputError: bad ``elbow``, or ``robot`` is not a SCARA.

    Warns:
        SingularityWarning: a solution has |q2| < :data:`~scara_pin.model.kinematics.ELBOW_SINGULARITY_THRESHOLD` (arm
            nearly stretched): the pose is reached, but J is nearly singular there.
    """
    as_robot("robot", robot)
    sign = _elbow_sign(elbow)
    poses, single = _rows("pose", pose, 4)
    geom = ScaraKinematics.from_robot(robot)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported, named
        q = finite_result("inverse_kinematics", geom.solve(poses, sign), ("pose",), poses)
    near = _near_singular(q[:, 1])
    if np.any(near):
        i = int(np.argmax(near))
        where = f" (sample {i}, {int(near.sum())} of {near.size} samples)" if not single else ""
        warnings.warn(
            SingularityWarning(f"pose {poses[i].tolist()}{where}: {_singularity_message(q[i, 1])}"), stacklevel=2
        )
    return q[0] if single else q


def _check_not_singular(q: np.ndarray, *, argument: str, values: np.ndarray, times: np.ndarray | None = None) -> None:
    """Raise :class:`SingularityError` if a configuration of ``q`` (N, 4) has |q2| near 0 or π.

    Args:
        q: configurations, shape (N, 4).
        argument: the argument to name in the error.
        values: the value per sample to show in the error (e.g. the target poses), shape (N, ...).
        times: the time of each sample [s], for the message.
    """
    near = _near_singular(q[:, 1])
    if np.any(near):
        i = int(np.argmax(near))
        at = f" at t = {times[i]:.6g} s" if times is not None else ""
        raise SingularityError(
            argument,
            values[i],
            f"a target with |q2| ≥ {ELBOW_SINGULARITY_THRESHOLD:g} rad (away from the elbow singularity)",
            _singularity_message(float(q[i, 1])) + at,
        )


__all__ = ["ScaraKinematics", "inverse_kinematics"]
