"""The paper's task-space paths and the joint references they define.

A path gives the desired pose x_d(t) = (x, y, z, φ) [m, m, m, rad] with its analytic velocity
ẋ_d [m/s, rad/s] and acceleration ẍ_d [m/s², rad/s²]: :class:`Circle` (the paper's circle,
radius 20 mm at 2 rad/s for 3 s), :class:`Polyline` (the straight line with a 55° change of
direction at 0.024 m/s for 3 s, the corner at 1.5 s) and :class:`Hold` (a fixed pose, for
regulation). All are frozen, keyword-only dataclasses, validated on construction; variants via
:func:`dataclasses.replace`. ``evaluate(t)`` takes a time [s] or an array (N,) of times and
returns (x, ẋ, ẍ), each of shape (4,) or (N, 4). A path is defined for every real t (the
circle keeps turning, the polyline runs on along its segments, the hold holds); ``duration`` is
the length of the run the paper simulates.

:class:`~scara_pin.control.references.JointReference` turns a path into joint references through the analytic inverse
kinematics and the task Jacobian J(q) (:mod:`scara_pin.model.kinematics`)::

    q_d = IK(x_d),   q̇_d = J(q_d)⁻¹ ẋ_d,   q̈_d = J(q_d)⁻¹ (ẍ_d − J̇(q_d, q̇_d) q̇_d).

Placement. The paper gives no centre, start point, height or orientation. Our paths lie around
:data:`WORKSPACE_CENTRE` = (0.4, 0, 0.07, 0): at the radius r = √(d2² − d3²) = 0.4 m the forearm
is perpendicular to the line from the base axis to the tool (q2 = ±arccos(−d3/d2) = ±126.9°),
so joint 1 moves the tool tangentially with lever r and joint 2 radially with lever d3: the
columns of the planar (x, y) block of J are orthogonal and its condition number is r/d3 = 4/3,
within 6 % of the best any configuration has (1.26 at q2 = ±134°), with a margin of 22° to the
q2 limit (15° at the optimum). On the base x axis the two elbow branches are mirror images with
the same margins (q1 = ∓36.9°, q3 = ∓90° for φ = 0); z = 0.07 m is the middle of the q4 stroke.
``docs/kinematics.md`` lists the conditioning and joint ranges along each path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_vector, positive_scalar, real_array, real_scalar
from ..exceptions import InvalidInputError, NonFiniteError, ShapeError

Pose = tuple[float, float, float, float]

#: Centre of the paper's paths (x, y, z, φ) [m, m, m, rad]: radius √(d2² − d3²) = 0.4 m on the
#: base x axis, where the columns of the planar Jacobian are orthogonal; mid-stroke; yaw 0.
WORKSPACE_CENTRE: Pose = (0.4, 0.0, 0.07, 0.0)

_PAPER_ANGLE = math.radians(55.0)  # the polyline's change of direction [rad]
_PAPER_SPEED = 0.024  # [m/s]
_PAPER_CORNER_TIME = 1.5  # [s]
#: Heading of the polyline's first segment [rad]: 90° − 55°/2, so that the path is symmetric
#: about the base x axis and its corner lies at :data:`WORKSPACE_CENTRE`.
_PAPER_HEADING = math.pi / 2 - _PAPER_ANGLE / 2
_PAPER_START: Pose = (
    WORKSPACE_CENTRE[0] - _PAPER_SPEED * _PAPER_CORNER_TIME * math.cos(_PAPER_HEADING),
    WORKSPACE_CENTRE[1] - _PAPER_SPEED * _PAPER_CORNER_TIME * math.sin(_PAPER_HEADING),
    WORKSPACE_CENTRE[2],
    WORKSPACE_CENTRE[3],
)


#: Most samples a path or a reference is evaluated at in one call (1e7 float64 (N, 4) arrays
#: take 320 MB each); beyond it the call is refused, naming the step.
MAX_SAMPLES = 10_000_000


def sample_count(name: str, dt: float, duration: float) -> int:
    """round(duration / dt) + 1, or InvalidInputError naming ``name`` beyond :data:`MAX_SAMPLES`.

    Args:
        name: the step's argument name for the error message.
        dt: the step, finite > 0 [s].
        duration: the span, finite > 0 [s].
    """
    periods = duration / dt
    if not periods < MAX_SAMPLES:
        raise InvalidInputError(
            name, dt, f"a step giving at most {MAX_SAMPLES:.0e} samples of {duration:g} s", f"{periods:.3g} samples"
        )
    return round(periods) + 1


def _times(t: ArrayLike) -> tuple[np.ndarray, bool]:
    """Times as a finite (N,) array [s], and whether a scalar was given."""
    arr = real_array("t", t, "a time [s] or an array of shape (N,)")
    if arr.ndim > 1:
        raise ShapeError("t", t, "a time [s] or an array of shape (N,)", f"shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError("t", t, "finite times [s]")
    return arr.reshape(-1), arr.ndim == 0


def _pose(name: str, value: object) -> Pose:
    """``value`` as a finite pose (x, y, z, φ) of floats [m, m, m, rad], checked as ``name``."""
    real = real_array(name, value, "an array of shape (4,)")  # strings, complex, bools: named errors
    return tuple(float(x) for x in as_vector(name, real, 4))  # type: ignore[return-value]


def _finite(name: str, value: object) -> float:
    """``value`` as a finite float, checked as ``name`` (strings, bools, complex refused)."""
    x = real_scalar(name, value, "a finite real number")
    if not math.isfinite(x):
        raise NonFiniteError(name, value, "finite entries")
    return x


def _shape(x: np.ndarray, xd: np.ndarray, xdd: np.ndarray, single: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, ẋ, ẍ) as given, shapes (N, 4), or their single rows (4,) when ``single``."""
    return (x[0], xd[0], xdd[0]) if single else (x, xd, xdd)


@runtime_checkable
class TaskPath(Protocol):
    """What :class:`~scara_pin.control.references.JointReference` needs of a path."""

    duration: float

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_d, ẋ_d, ẍ_d) at t [s], each (4,) for a scalar t or (N, 4) for t of shape (N,)."""
        ...


class _PathMethods:
    """Methods shared by the paths (each defines ``duration`` and ``evaluate``)."""

    duration: float

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover
        raise NotImplementedError

    def times(self, dt: float = 1e-3) -> np.ndarray:
        """Sample times 0, dt, 2 dt, … up to ``duration`` included, shape (N,) [s].

        N = round(duration / dt) + 1; the last time is (N − 1) dt (``duration`` when dt divides it).

        Args:
            dt: the step [s], e.g. the paper's 1 ms controller period.

        Raises:
            InvalidInputError: ``dt`` not a finite real > 0, or more than :data:`MAX_SAMPLES` times.
        """
        dt = positive_scalar("dt", dt)
        return np.arange(sample_count("dt", dt, self.duration)) * dt

    def sample(self, dt: float = 1e-3) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(t, x_d, ẋ_d, ẍ_d) on :meth:`times`, shapes (N,), (N, 4), (N, 4), (N, 4)."""
        t = self.times(dt)
        return (t, *self.evaluate(t))

    def start_pose(self, offset: float = 0.0) -> np.ndarray:
        """The pose at t = 0 [m, m, m, rad], moved ``offset`` [m] off the path, shape (4,).

        The displacement is horizontal and to the right of the direction of travel at t = 0
        (outward for a counter-clockwise circle); for a path at rest at t = 0 (a hold) it is
        along the base x axis. The scenarios start the robot about 0.1 mm off the path.

        Args:
            offset: distance from the path [m] (negative: to the left).
        """
        offset = _finite("offset", offset)
        x, xd, _ = self.evaluate(0.0)
        speed = math.hypot(xd[0], xd[1])
        n = np.array([xd[1], -xd[0]]) / speed if speed > 0 else np.array([1.0, 0.0])
        out = x.copy()
        out[:2] += offset * n
        return out


@dataclass(frozen=True, kw_only=True)
class Circle(_PathMethods):
    """A horizontal circle at constant angular velocity, the paper's path (a).

    With θ(t) = phase + ω t and the centre (cx, cy, z, φ)::

        x_d = (cx + R cos θ, cy + R sin θ, z, φ)
        ẋ_d = (−R ω sin θ, R ω cos θ, 0, 0)
        ẍ_d = (−R ω² cos θ, −R ω² sin θ, 0, 0)

    The tool keeps its height and yaw. The paper's 3 s at 2 rad/s cover 6 rad, 95 % of a turn.

    Attributes:
        centre: (cx, cy, z, φ) [m, m, m, rad], the centre, the height and the tool yaw; default
            :data:`WORKSPACE_CENTRE` (ours: the paper gives none).
        radius: R [m] > 0; the paper's 20 mm.
        angular_velocity: ω [rad/s] ≠ 0, positive counter-clockwise seen from above; the paper's 2.
        duration: length of the run [s] > 0; the paper's 3.
        phase: θ(0) [rad]; 0 starts on the +x side of the centre.
    """

    centre: Pose = WORKSPACE_CENTRE
    radius: float = 0.02
    angular_velocity: float = 2.0
    duration: float = 3.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _pose("centre", self.centre))
        object.__setattr__(self, "radius", positive_scalar("radius", self.radius))
        omega = _finite("angular_velocity", self.angular_velocity)
        if omega == 0:
            raise InvalidInputError("angular_velocity", omega, "a finite angular velocity ≠ 0 [rad/s]")
        object.__setattr__(self, "angular_velocity", omega)
        object.__setattr__(self, "duration", positive_scalar("duration", self.duration))
        object.__setattr__(self, "phase", _finite("phase", self.phase))

    @property
    def speed(self) -> float:
        """Tangential speed R |ω| [m/s]."""
        return self.radius * abs(self.angular_velocity)

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_d, ẋ_d, ẍ_d) at t [s] (scalar or (N,)); each (4,) or (N, 4) [m, rad; /s; /s²]."""
        tt, single = _times(t)
        r, w = self.radius, self.angular_velocity
        theta = self.phase + w * tt
        c, s = np.cos(theta), np.sin(theta)
        n = tt.size
        x = np.empty((n, 4))
        x[:, 0] = self.centre[0] + r * c
        x[:, 1] = self.centre[1] + r * s
        x[:, 2] = self.centre[2]
        x[:, 3] = self.centre[3]
        xd = np.zeros((n, 4))
        xd[:, 0] = -r * w * s
        xd[:, 1] = r * w * c
        xdd = np.zeros((n, 4))
        xdd[:, 0] = -r * w * w * c
        xdd[:, 1] = -r * w * w * s
        return _shape(x, xd, xdd, single)


@dataclass(frozen=True, kw_only=True)
class Polyline(_PathMethods):
    """Two horizontal straight segments at constant speed with a change of direction, path (b).

    With u1 = (cos h, sin h), u2 = (cos(h + α), sin(h + α)), speed v, corner time t_c and the
    corner c = x0 + v t_c u1 (z and φ those of the start x0)::

        t < t_c:  x_d = x0 + v t u1,          ẋ_d = v u1
        t ≥ t_c:  x_d = c + v (t − t_c) u2,   ẋ_d = v u2
        ẍ_d = 0 everywhere.

    The velocity jumps at the corner by |Δẋ| = 2 v sin(|α|/2): x_d is continuous, ẋ_d is
    right-continuous (at t = t_c it is already v u2), and the impulse v (u2 − u1) δ(t − t_c) is
    left out of ẍ_d. The joint references follow: q̇_d jumps at t_c and q̈_d = −J⁻¹ J̇ q̇_d on
    each segment, finite on both sides. Before 0 and after ``duration`` the first and second
    segments are extended.

    The default is the paper's path with our placement: the corner at :data:`WORKSPACE_CENTRE`,
    the path symmetric about the base x axis (h = 90° − α/2 = 62.5°).

    Attributes:
        start: x0 = (x, y, z, φ) at t = 0 [m, m, m, rad].
        speed: v [m/s] > 0; the paper's 0.024.
        heading: h, direction of the first segment [rad], from the base x axis, counter-clockwise.
        angle: α, the change of direction [rad], positive a left (counter-clockwise) turn,
            |α| < π; the paper's 55° (its "55° change of direction": the heading turns by 55°,
            so the segments meet at an interior angle of 125°).
        corner_time: t_c [s], 0 < t_c < duration; the paper's 1.5 (its corner figures span
            1400–1900 ms).
        duration: length of the run [s]; the paper's 3.
    """

    start: Pose = _PAPER_START
    speed: float = _PAPER_SPEED
    heading: float = _PAPER_HEADING
    angle: float = _PAPER_ANGLE
    corner_time: float = _PAPER_CORNER_TIME
    duration: float = 3.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _pose("start", self.start))
        object.__setattr__(self, "speed", positive_scalar("speed", self.speed))
        object.__setattr__(self, "heading", _finite("heading", self.heading))
        angle = _finite("angle", self.angle)
        if not abs(angle) < math.pi:
            raise InvalidInputError("angle", angle, "a change of direction with |angle| < π [rad]")
        object.__setattr__(self, "angle", angle)
        duration = positive_scalar("duration", self.duration)
        object.__setattr__(self, "duration", duration)
        tc = _finite("corner_time", self.corner_time)
        if not 0.0 < tc < duration:
            raise InvalidInputError("corner_time", tc, f"a time in (0, duration = {duration:g}) [s]")
        object.__setattr__(self, "corner_time", tc)

    @classmethod
    def with_corner_at(cls, corner: ArrayLike, **kwargs: Any) -> Polyline:
        """The polyline whose corner (reached at ``corner_time``) is the pose ``corner`` (4,).

        Args:
            corner: (x, y, z, φ) of the corner [m, m, m, rad].
            **kwargs: the other fields (``speed``, ``heading``, ``angle``, ``corner_time``,
                ``duration``); defaults as in the class.
        """
        c = np.array(_pose("corner", corner))
        proto = cls(**kwargs)
        c[:2] -= proto.speed * proto.corner_time * proto.directions[0]
        return cls(start=tuple(c), **kwargs)

    @property
    def directions(self) -> np.ndarray:
        """(u1, u2), the unit directions of the two segments in the xy plane, shape (2, 2)."""
        h, a = self.heading, self.heading + self.angle
        return np.array([[math.cos(h), math.sin(h)], [math.cos(a), math.sin(a)]])

    @property
    def corner(self) -> np.ndarray:
        """The corner pose x_d(t_c), shape (4,) [m, m, m, rad]."""
        c = np.array(self.start)
        c[:2] += self.speed * self.corner_time * self.directions[0]
        return c

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_d, ẋ_d, ẍ_d) at t [s] (scalar or (N,)); each (4,) or (N, 4) [m, rad; /s; /s²]."""
        tt, single = _times(t)
        u = self.speed * self.directions  # velocities of the two segments [m/s]
        before = (tt < self.corner_time)[:, None]
        n = tt.size
        x = np.empty((n, 4))
        x[:, 2:] = self.start[2:]
        first = np.asarray(self.start[:2]) + tt[:, None] * u[0]
        second = self.corner[:2] + (tt - self.corner_time)[:, None] * u[1]
        x[:, :2] = np.where(before, first, second)
        xd = np.zeros((n, 4))
        xd[:, :2] = np.where(before, u[0], u[1])
        return _shape(x, xd, np.zeros((n, 4)), single)


@dataclass(frozen=True, kw_only=True)
class Hold(_PathMethods):
    """A fixed pose, for regulation: x_d = pose, ẋ_d = ẍ_d = 0.

    Attributes:
        pose: (x, y, z, φ) [m, m, m, rad]; default :data:`WORKSPACE_CENTRE`.
        duration: length of the run [s] > 0 (the paper does not give it; ours 3 s).
    """

    pose: Pose = WORKSPACE_CENTRE
    duration: float = 3.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", _pose("pose", self.pose))
        object.__setattr__(self, "duration", positive_scalar("duration", self.duration))

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_d, ẋ_d, ẍ_d) at t [s] (scalar or (N,)); each (4,) or (N, 4)."""
        tt, single = _times(t)
        n = tt.size
        x = np.broadcast_to(np.asarray(self.pose), (n, 4)).copy()
        return _shape(x, np.zeros((n, 4)), np.zeros((n, 4)), single)


#: The paper's circle (20 mm, 2 rad/s, 3 s) around :data:`~scara_pin.control.paths.WORKSPACE_CENTRE`.
PAPER_CIRCLE = Circle()
#: The paper's line with a 55° change of direction (0.024 m/s, 3 s, corner at 1.5 s at
#: :data:`~scara_pin.control.paths.WORKSPACE_CENTRE`).
PAPER_POLYLINE = Polyline()
#: The regulation pose of the disturbance experiment: :data:`~scara_pin.control.paths.WORKSPACE_CENTRE`.
PAPER_HOLD = Hold()
