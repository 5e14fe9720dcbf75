"""Task space of the SCARA: forward kinematics, task Jacobian and its derivative, analytic IK.

Task coordinates are the *pose* x = (x, y, z, φ) [m, m, m, rad]: the position of the tool frame
(``robot.tool_frame_id``) in the world frame, and its yaw φ, the rotation of the tool frame
about the vertical z axis. For the SCARA of :mod:`scara_pin.model.scara_urdf` (all joint axes
vertical, the tool on the axis of joint 3)::

    x = d2 cos q1 + d3 cos(q1 + q2)          y = d2 sin q1 + d3 sin(q1 + q2)
    z = z0 + q4                              φ = q1 + q2 + q3

with d2 = 0.5 m, d3 = 0.3 m and z0 = 0.07 m the tool height at q4 = 0. Forward kinematics and
the Jacobians come from Pinocchio's frames and work for any robot; the inverse kinematics is
analytic and reads its geometry (d2, d3, the heights, the tool offset, the joint limits) from
the model, so it follows a modified URDF.

The task Jacobian J(q) = ∂(x, y, z, φ)/∂q, shape (4, nv), holds the linear rows and the z
angular row of Pinocchio's frame Jacobian in ``LOCAL_WORLD_ALIGNED``; its time derivative
J̇(q, q̇) gives the task acceleration ẍ = J q̈ + J̇ q̇. For the SCARA::

    J = [[-d2 s1 - d3 s12, -d3 s12, 0, 0],
         [ d2 c1 + d3 c12,  d3 c12, 0, 0],
         [ 0,               0,      0, 1],
         [ 1,               1,      1, 0]],        det J = −d2 d3 sin q2,

singular only at q2 = 0 (arm stretched, tool on the outer reach d2 + d3) and q2 = ±π (arm
folded; outside the joint limit |q2| ≤ 2.6 rad).

Elbow branches. A reachable position has two solutions, mirror images about the line from the
base axis to the tool: ``elbow="right"`` is q2 > 0 and ``elbow="left"`` is q2 < 0. Seen from
above (z up), a ``"right"`` arm bends counter-clockwise at the elbow and looks like a human
right arm reaching forward, its elbow to the right of the base–tool line (the right/left naming
of SCARA controllers, e.g. Schneider's ``ET_ArmConfiguration``).

Singularity. :data:`ELBOW_SINGULARITY_THRESHOLD` = 0.1 rad: a target that needs |q2| below it
is reachable (the inverse kinematics returns it) but
:func:`~scara_pin.model.scara_ik.inverse_kinematics` warns with
:class:`~scara_pin.exceptions.SingularityWarning`, because there the planar part of J has a
condition number above ≈ 49 and joint rates blow up as 1/sin q2; the joint references of
:mod:`scara_pin.control.references`, which invert J, raise
:class:`~scara_pin.exceptions.SingularityError` instead.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array, finite_result, real_array
from ..exceptions import InvalidInputError, ShapeError
from .robot import Robot, as_robot

#: The elbow branch of the inverse kinematics: ``"right"`` is q2 > 0, ``"left"`` is q2 < 0.
Elbow = Literal["right", "left"]

#: |q2| [rad] below which a configuration counts as near the stretched-arm singularity q2 = 0:
#: the planar Jacobian's condition number exceeds ≈ 49 there (≈ 4.9 / |q2| for small q2).
ELBOW_SINGULARITY_THRESHOLD = 0.1

#: Indices of the task rows (x, y, z, ω_z) in Pinocchio's 6-row frame Jacobian.
TASK_ROWS = (0, 1, 2, 5)

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_REACH_RTOL = 1e-12  # relative slack on cos q2 = ±1 (targets exactly on a reach circle)


def _elbow_sign(elbow: object) -> int:
    """+1 for ``"right"`` (q2 > 0), −1 for ``"left"`` (q2 < 0).

    Raises:
        InvalidInputError: ``elbow`` is neither.
    """
    if isinstance(elbow, str) and elbow in ("right", "left"):
        return 1 if elbow == "right" else -1
    raise InvalidInputError("elbow", elbow, "'right' (q2 > 0) or 'left' (q2 < 0)")


def _rows(name: str, value: ArrayLike, size: int) -> tuple[np.ndarray, bool]:
    """``value`` as a finite (N, size) array, and whether it was a single (size,) vector."""
    arr = real_array(name, value, f"a real array of shape ({size},) or (N, {size})")
    if arr.ndim == 1 and arr.shape[0] == size:
        return as_array(name, arr, (size,))[None, :], True
    if arr.ndim == 2 and arr.shape[1] == size:
        return as_array(name, arr, (None, size)), False
    raise ShapeError(name, value, f"an array of shape ({size},) or (N, {size})", f"shape {arr.shape}")


# --------------------------------------------------------------------------------------------
# Forward kinematics and Jacobians (Pinocchio, any robot)
# --------------------------------------------------------------------------------------------


def _pose_of_frame(robot: Robot) -> np.ndarray:
    """Tool pose (x, y, z, φ) [m, m, m, rad] from ``robot.data.oMf``, frames already updated."""
    m = robot.data.oMf[robot.tool_frame_id]
    p, r = m.translation, m.rotation
    return np.array([p[0], p[1], p[2], math.atan2(r[1, 0], r[0, 0])])


def forward_kinematics(robot: Robot, q: ArrayLike) -> np.ndarray:
    """Tool pose (x, y, z, φ) [m, m, m, rad] from Pinocchio's frame placement.

    φ = atan2(R₂₁, R₁₁) is the yaw of the tool frame's rotation R, in (−π, π]; for the SCARA it
    is q1 + q2 + q3 wrapped into that interval.

    Args:
        robot: the robot; its frame ``robot.tool_frame_id`` is the tool.
        q: configuration, shape (nq,) or (N, nq) [rad | m].

    Returns:
        The pose, shape (4,) for a single configuration, (N, 4) for N of them.

    Raises:
        ShapeError, NonFiniteError: ``q`` has the wrong shape or non-finite entries.
    """
    as_robot("robot", robot)
    qs, single = _rows("q", q, robot.model.nq)
    model, data, fid = robot.model, robot.data, robot.tool_frame_id
    out = np.empty((qs.shape[0], 4))
    for i, qi in enumerate(qs):
        pin.forwardKinematics(model, data, qi)
        pin.updateFramePlacement(model, data, fid)
        out[i] = _pose_of_frame(robot)
    finite_result("forward_kinematics", out, ("q",), qs)
    return out[0] if single else out


def task_jacobian(robot: Robot, q: ArrayLike) -> np.ndarray:
    """Task Jacobian J(q) = ∂(x, y, z, φ)/∂q, shape (4, nv) [m/rad, m/m; 1].

    The rows are the linear (x, y, z) and the z-angular rows of Pinocchio's frame Jacobian of
    the tool in ``LOCAL_WORLD_ALIGNED`` (``computeFrameJacobian``), so that ẋ = J(q) q̇ with
    ẋ = (ẋ, ẏ, ż, ω_z) [m/s, m/s, m/s, rad/s]. ω_z, the tool's angular velocity about the
    world z axis, is φ̇ whenever the tool's z axis stays vertical (the SCARA); for another robot
    the last row is ω_z, not the derivative of the yaw. For the SCARA see the module docstring.

    Args:
        robot: the robot.
        q: configuration, shape (nq,) or (N, nq) [rad | m].

    Returns:
        J, shape (4, nv), or (N, 4, nv) for N configurations.

    Raises:
        ShapeError, NonFiniteError: bad ``q``.
    """
    as_robot("robot", robot)
    qs, single = _rows("q", q, robot.model.nq)
    out = finite_result("task_jacobian", _task_jacobians(robot, qs), ("q",), qs)
    return out[0] if single else out


def _task_jacobians(robot: Robot, qs: np.ndarray) -> np.ndarray:
    """Task Jacobians of checked configurations (N, nq), shape (N, 4, nv)."""
    model, data, fid = robot.model, robot.data, robot.tool_frame_id
    out = np.empty((qs.shape[0], 4, model.nv))
    for i, qi in enumerate(qs):
        out[i] = pin.computeFrameJacobian(model, data, qi, fid, _LWA)[TASK_ROWS, :]
    return out


def task_jacobian_derivative(robot: Robot, q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """Time derivative J̇(q, q̇) of the task Jacobian, shape (4, nv) [m/rad/s, 1/s].

    From Pinocchio's ``computeJointJacobiansTimeVariation`` and
    ``getFrameJacobianTimeVariation`` in ``LOCAL_WORLD_ALIGNED``, rows (x, y, z, ω_z); it gives
    the task acceleration ẍ = J(q) q̈ + J̇(q, q̇) q̇ [m/s², rad/s²]. For the SCARA, with
    q̇12 = q̇1 + q̇2::

        J̇ = [[-d2 c1 q̇1 - d3 c12 q̇12, -d3 c12 q̇12, 0, 0],
             [-d2 s1 q̇1 - d3 s12 q̇12, -d3 s12 q̇12, 0, 0],
             [0, 0, 0, 0], [0, 0, 0, 0]].

    Args:
        robot: the robot.
        q: configuration, shape (nq,) or (N, nq) [rad | m].
        v: joint velocity, shape (nv,) or (N, nv) [rad/s | m/s], as many rows as ``q``.

    Returns:
        J̇, shape (4, nv), or (N, 4, nv).

    Raises:
        ShapeError, NonFiniteError: bad ``q`` or ``v``, or different numbers of rows.
    """
    as_robot("robot", robot)
    qs, single = _rows("q", q, robot.model.nq)
    vs, single_v = _rows("v", v, robot.model.nv)
    if qs.shape[0] != vs.shape[0] or single != single_v:
        raise ShapeError("v", v, f"as many rows as q ({qs.shape[0]})", f"shape {np.shape(v)}")
    out = finite_result("task_jacobian_derivative", _task_jacobian_derivatives(robot, qs, vs), ("q", "v"), qs, vs)
    return out[0] if single else out


def _task_jacobian_derivatives(robot: Robot, qs: np.ndarray, vs: np.ndarray) -> np.ndarray:
    """J̇ of checked configurations (N, nq) and velocities (N, nv), shape (N, 4, nv)."""
    model, data, fid = robot.model, robot.data, robot.tool_frame_id
    out = np.empty((qs.shape[0], 4, model.nv))
    for i, (qi, vi) in enumerate(zip(qs, vs)):
        pin.computeJointJacobiansTimeVariation(model, data, qi, vi)
        out[i] = pin.getFrameJacobianTimeVariation(model, data, fid, _LWA)[TASK_ROWS, :]
    return out
