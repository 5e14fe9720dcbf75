"""Forward and inverse kinematics, the task Jacobian and its derivative, on random seeded states."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pinocchio as pin
import pytest
from numerics import derivative, jacobian_fd, random_configuration, random_state, rng

import scara_pin as sp
from scara_pin.exceptions import NonFiniteError, ShapeError, SingularityWarning, UnreachableTargetError
from scara_pin.model.kinematics import (
    ELBOW_SINGULARITY_THRESHOLD,
    forward_kinematics,
    task_jacobian,
    task_jacobian_derivative,
)
from scara_pin.model.scara import scara_geometry
from scara_pin.model.scara_ik import ScaraKinematics, inverse_kinematics

N_STATES = 30


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _regular_configurations(robot, gen, n=N_STATES, factor=1.5):
    """Random configurations inside the limits with |q2| ≥ factor × the singularity threshold."""
    out = []
    while len(out) < n:
        q = random_configuration(robot, gen)
        if abs(q[1]) >= factor * ELBOW_SINGULARITY_THRESHOLD:
            out.append(q)
    return np.array(out)


def _assert_same_pose(a, b, atol=1e-12):
    np.testing.assert_allclose(a[..., :3], b[..., :3], rtol=0, atol=atol)
    np.testing.assert_allclose(_wrap(a[..., 3] - b[..., 3]), 0, atol=atol)


def _unwrapped_fk(robot, q0):
    """FK with φ unwrapped around its value at q0 (so finite differences never cross ±π)."""
    phi0 = forward_kinematics(robot, q0)[3]

    def f(q):
        x = forward_kinematics(robot, q)
        x[3] = phi0 + _wrap(x[3] - phi0)
        return x

    return f


# ---------------------------------------------------------------------------------------------
# Forward kinematics
# ---------------------------------------------------------------------------------------------


def test_forward_kinematics_is_the_closed_form(scara):
    d2, d3 = scara_geometry(scara)
    z0 = forward_kinematics(scara, np.zeros(4))[2]
    for q in _regular_configurations(scara, rng(100)):
        q1, q12 = q[0], q[0] + q[1]
        x, y = d2 * math.cos(q1) + d3 * math.cos(q12), d2 * math.sin(q1) + d3 * math.sin(q12)
        expected = [x, y, z0 + q[3], q[0] + q[1] + q[2]]
        _assert_same_pose(forward_kinematics(scara, q), np.array(expected), atol=1e-14)


def test_forward_kinematics_of_a_batch_is_row_by_row(scara):
    qs = _regular_configurations(scara, rng(101), n=7)
    batch = forward_kinematics(scara, qs)
    assert batch.shape == (7, 4)
    for q, x in zip(qs, batch):
        np.testing.assert_array_equal(forward_kinematics(scara, q), x)
    assert np.all((batch[:, 3] > -np.pi) & (batch[:, 3] <= np.pi))


# ---------------------------------------------------------------------------------------------
# Inverse kinematics
# ---------------------------------------------------------------------------------------------


def test_ik_after_fk_is_the_identity_on_both_branches(scara):
    qs = _regular_configurations(scara, rng(102))
    assert np.any(qs[:, 1] > 0) and np.any(qs[:, 1] < 0)
    for q in qs:
        elbow = "right" if q[1] > 0 else "left"
        np.testing.assert_allclose(inverse_kinematics(scara, forward_kinematics(scara, q), elbow=elbow), q, atol=1e-10)


def test_ik_of_a_batch_is_row_by_row(scara):
    qs = _regular_configurations(scara, rng(103), n=10)
    qs[:, 1] = np.abs(qs[:, 1])
    poses = forward_kinematics(scara, qs)
    batch = inverse_kinematics(scara, poses, elbow="right")
    assert batch.shape == (10, 4)
    np.testing.assert_allclose(batch, qs, atol=1e-10)
    for pose, q in zip(poses, batch):
        np.testing.assert_allclose(inverse_kinematics(scara, pose, elbow="right"), q, atol=1e-15)


def _random_poses(scara, gen, n):
    """Poses drawn in task space: radius between the reaches, any heading, z in the stroke, φ in ±3π."""
    d2, d3 = scara_geometry(scara)
    z0 = forward_kinematics(scara, np.zeros(4))[2]
    lo, hi = scara.model.lowerPositionLimit[3], scara.model.upperPositionLimit[3]
    r = gen.uniform(abs(d2 - d3), d2 + d3, n)
    heading = gen.uniform(-np.pi, np.pi, n)
    return np.column_stack(
        [r * np.cos(heading), r * np.sin(heading), z0 + gen.uniform(lo, hi, n), gen.uniform(-3 * np.pi, 3 * np.pi, n)]
    )


@pytest.mark.parametrize("elbow", ["right", "left"])
def test_fk_after_ik_is_the_identity_on_random_reachable_poses(scara, elbow):
    reached = 0
    for pose in _random_poses(scara, rng(104), 200):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", SingularityWarning)
                q = inverse_kinematics(scara, pose, elbow=elbow)
        except (UnreachableTargetError, SingularityWarning):  # outside, or nearly stretched
            continue
        reached += 1
        assert (q[1] > 0) == (elbow == "right")
        lo, hi = scara.model.lowerPositionLimit, scara.model.upperPositionLimit
        assert np.all((lo <= q) & (q <= hi))
        _assert_same_pose(forward_kinematics(scara, q), pose, atol=1e-12)
    assert reached >= 60, f"only {reached} of 200 random poses reached"


def test_both_branches_reach_the_same_pose_mirrored(scara):
    """The two solutions are mirror images about the base–tool line: q2 ↔ −q2, q1 + q2/… symmetric."""
    gen = rng(105)
    for q in _regular_configurations(scara, gen, n=15, factor=3.0):
        pose = forward_kinematics(scara, q)
        try:
            right = inverse_kinematics(scara, pose, elbow="right")
            left = inverse_kinematics(scara, pose, elbow="left")
        except UnreachableTargetError:
            continue
        np.testing.assert_allclose(right[1], -left[1], atol=1e-12)
        heading = math.atan2(pose[1], pose[0])
        np.testing.assert_allclose(_wrap(right[0] - heading), -_wrap(left[0] - heading), atol=1e-12)
        _assert_same_pose(forward_kinematics(scara, right), forward_kinematics(scara, left))


def test_ik_reads_the_tool_offset_and_base_from_the_model(scara):
    """A tool frame offset (a, b, h) and turned by ψ in the joint-4 frame: IK ∘ FK still the identity."""
    model = scara.model.copy()
    gen = rng(106)
    a, b, h = (0.04 * gen.standard_normal(3)).tolist()
    psi = gen.uniform(-np.pi, np.pi)
    placement = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, psi), np.array([a, b, h]))
    fid = model.addFrame(pin.Frame("offset_tool", 4, placement, pin.FrameType.OP_FRAME))
    robot = sp.Robot(name="offset", model=model, tool_frame="offset_tool", tool_frame_id=fid, source="test")
    geom = ScaraKinematics.from_robot(robot)
    assert geom.tool_xy == pytest.approx((a, b)) and geom.tool_yaw == pytest.approx(psi)
    for q in _regular_configurations(robot, gen, n=15, factor=2.0):
        pose = forward_kinematics(robot, q)
        elbow = "right" if q[1] > 0 else "left"
        np.testing.assert_allclose(inverse_kinematics(robot, pose, elbow=elbow), q, atol=1e-10)


def _offset_tool_robot(scara, gen):
    """The SCARA with a tool frame offset (a, b, h) and turned by ψ in the joint-4 frame."""
    model = scara.model.copy()
    a, b, h = (0.04 * gen.standard_normal(3)).tolist()
    placement = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, gen.uniform(-np.pi, np.pi)), np.array([a, b, h]))
    fid = model.addFrame(pin.Frame("offset_tool", 4, placement, pin.FrameType.OP_FRAME))
    return sp.Robot(name="offset", model=model, tool_frame="offset_tool", tool_frame_id=fid, source="test")


@pytest.mark.parametrize("offset", [False, True], ids=["tool-on-axis", "tool-offset"])
def test_closed_form_kinematics_equal_pinocchios(scara, offset):
    """ScaraKinematics.positions / jacobians / jacobian_derivatives (the simulator's records and
    fine reference) = Pinocchio's, to rounding."""
    gen = rng(107)
    robot = _offset_tool_robot(scara, gen) if offset else scara
    geom = ScaraKinematics.from_robot(robot)
    qs = np.array([random_configuration(robot, gen) for _ in range(40)])
    vs = gen.standard_normal((40, 4)) * 3.0
    jac, jdot = geom.jacobians(qs), geom.jacobian_derivatives(qs, vs)
    np.testing.assert_allclose(jac, task_jacobian(robot, qs), rtol=0, atol=1e-14)
    np.testing.assert_allclose(jdot, task_jacobian_derivative(robot, qs, vs), rtol=0, atol=1e-13)
    assert np.abs(jdot).max() > 0.1  # the test sees the velocity terms
    fk = np.array([forward_kinematics(robot, q)[:3] for q in qs])
    np.testing.assert_allclose(geom.positions(qs), fk, rtol=0, atol=1e-15)


def test_ik_rejects_a_tilted_tool_frame(scara):
    model = scara.model.copy()
    placement = pin.SE3(pin.utils.rpyToMatrix(0.3, 0.0, 0.0), np.zeros(3))
    fid = model.addFrame(pin.Frame("tilted", 4, placement, pin.FrameType.OP_FRAME))
    robot = sp.Robot(name="t", model=model, tool_frame="tilted", tool_frame_id=fid, source="x")
    with pytest.raises(sp.InvalidInputError, match="z axis is vertical"):
        inverse_kinematics(robot, forward_kinematics(robot, np.array([0.1, 1.0, 0.2, 0.0])))


def test_ik_rejects_a_robot_that_is_not_a_scara(example_robots):
    with pytest.raises(sp.InvalidInputError, match="SCARA"):
        inverse_kinematics(example_robots["ur5"], np.zeros(4))


# ---------------------------------------------------------------------------------------------
# Workspace and singularity errors
# ---------------------------------------------------------------------------------------------


def _pose_at(scara, radius, heading=0.0, dz=0.0, phi=0.0):
    z0 = forward_kinematics(scara, np.zeros(4))[2]
    return np.array([radius * math.cos(heading), radius * math.sin(heading), z0 + dz, phi])


@pytest.mark.parametrize("elbow", ["right", "left"])
def test_beyond_the_outer_reach_is_unreachable(scara, elbow):
    d2, d3 = scara_geometry(scara)
    pose = _pose_at(scara, 1.01 * (d2 + d3), heading=0.3)
    with pytest.raises(UnreachableTargetError, match=r"outer reach d2 \+ d3 = 0\.8\b.*0\.808 m") as err:
        inverse_kinematics(scara, pose, elbow=elbow)
    assert err.value.bound.startswith("outer reach") and err.value.limit == pytest.approx(d2 + d3)
    assert err.value.argument == "pose"
    np.testing.assert_array_equal(err.value.value, pose)


@pytest.mark.parametrize("elbow", ["right", "left"])
def test_inside_the_inner_reach_is_unreachable(scara, elbow):
    d2, d3 = scara_geometry(scara)
    with pytest.raises(UnreachableTargetError, match=r"inner reach \|d2 - d3\| = 0\.2\b") as err:
        inverse_kinematics(scara, _pose_at(scara, 0.5 * abs(d2 - d3), heading=-1.0), elbow=elbow)
    assert err.value.limit == pytest.approx(abs(d2 - d3))


@pytest.mark.parametrize(("elbow", "side"), [("right", "upper"), ("left", "lower")])
def test_inside_the_q2_limit_is_unreachable(scara, elbow, side):
    d2, d3 = scara_geometry(scara)
    q2_max = scara.model.upperPositionLimit[1]
    r_min = math.sqrt(d2**2 + d3**2 + 2 * d2 * d3 * math.cos(q2_max))
    radius = 0.5 * (abs(d2 - d3) + r_min)
    with pytest.raises(UnreachableTargetError, match=f"q2 {side} limit") as err:
        inverse_kinematics(scara, _pose_at(scara, radius, heading=0.5), elbow=elbow)
    assert f"inside the {r_min:.10g} m" in str(err.value)


@pytest.mark.parametrize(("elbow", "side"), [("right", "upper"), ("left", "lower")])
def test_behind_the_base_the_q1_limit_bites(scara, elbow, side):
    d2, d3 = scara_geometry(scara)
    q1_max = scara.model.upperPositionLimit[0]
    radius = 0.95 * (d2 + d3)
    c2 = (radius**2 - d2**2 - d3**2) / (2 * d2 * d3)
    offset = math.atan2(d3 * math.sqrt(1 - c2 * c2), d2 + d3 * c2)
    assert math.pi - offset > q1_max  # the test's premise: straight behind the base needs |q1| > limit
    with pytest.raises(UnreachableTargetError, match=f"q1 {side} limit.*other elbow branch"):
        inverse_kinematics(scara, _pose_at(scara, radius, heading=math.pi), elbow=elbow)


@pytest.mark.parametrize("elbow", ["right", "left"])
def test_a_yaw_out_of_the_q3_range_is_unreachable(scara, elbow):
    q = np.array([0.2, 1.0 if elbow == "right" else -1.0, 0.0, 0.0])
    pose = forward_kinematics(scara, q)
    pose[3] += math.pi  # q3 = ±π, outside ±3.0 rad
    with pytest.raises(UnreachableTargetError, match=r"q3 (lower|upper) limit.*φ - q1 - q2"):
        inverse_kinematics(scara, pose, elbow=elbow)


@pytest.mark.parametrize(("dz_sign", "side"), [(1.0, "upper"), (-1.0, "lower")])
def test_a_height_out_of_the_stroke_is_unreachable(scara, dz_sign, side):
    stroke = scara.model.upperPositionLimit[3] - scara.model.lowerPositionLimit[3]
    pose = _pose_at(scara, 0.5, dz=dz_sign * stroke)
    with pytest.raises(UnreachableTargetError, match=f"q4 {side} limit.*z must lie in") as err:
        inverse_kinematics(scara, pose)
    assert err.value.limit == getattr(scara.model, f"{side}PositionLimit")[3]


def test_a_batch_error_names_the_first_failing_sample(scara):
    d2, d3 = scara_geometry(scara)
    poses = np.array([_pose_at(scara, 0.5), _pose_at(scara, 0.6), _pose_at(scara, 1.1 * (d2 + d3))])
    with pytest.raises(UnreachableTargetError, match="at sample 2"):
        inverse_kinematics(scara, poses)


@pytest.mark.parametrize("elbow", ["right", "left"])
def test_near_the_stretched_arm_ik_warns(scara, elbow):
    sign = 1.0 if elbow == "right" else -1.0
    q = np.array([0.3, sign * 0.5 * ELBOW_SINGULARITY_THRESHOLD, -0.2, 0.01])
    with pytest.warns(SingularityWarning, match=r"elbow singularity \(q2 = 0, arm stretched"):
        solution = inverse_kinematics(scara, forward_kinematics(scara, q), elbow=elbow)
    np.testing.assert_allclose(solution, q, atol=1e-9)


def test_on_the_outer_reach_ik_warns_and_returns_the_stretched_arm(scara):
    d2, d3 = scara_geometry(scara)
    with pytest.warns(SingularityWarning, match=r"q2 = 0 rad"):
        q = inverse_kinematics(scara, _pose_at(scara, d2 + d3, heading=0.4))
    np.testing.assert_allclose(q[:2], [0.4, 0.0], atol=1e-7)


def test_just_outside_the_threshold_there_is_no_warning(scara):
    q = np.array([0.3, 1.01 * ELBOW_SINGULARITY_THRESHOLD, -0.2, 0.01])
    inverse_kinematics(scara, forward_kinematics(scara, q))  # warnings are errors in the suite


# ---------------------------------------------------------------------------------------------
# Input checks
# ---------------------------------------------------------------------------------------------


def test_bad_inputs_name_the_argument(scara):
    with pytest.raises(ShapeError, match=r"pose: expected an array of shape \(4,\) or \(N, 4\)"):
        inverse_kinematics(scara, np.zeros(3))
    with pytest.raises(NonFiniteError, match="pose: expected finite entries"):
        inverse_kinematics(scara, [0.5, np.nan, 0.07, 0.0])
    with pytest.raises(sp.InvalidInputError, match=r"elbow: expected 'right' \(q2 > 0\) or 'left'"):
        inverse_kinematics(scara, _pose_at(scara, 0.5), elbow="up")
    with pytest.raises(ShapeError, match="q: expected"):
        forward_kinematics(scara, np.zeros(5))
    with pytest.raises(ShapeError, match="q: expected"):
        task_jacobian(scara, np.zeros((2, 3, 4)))
    with pytest.raises(NonFiniteError, match="q: expected finite"):
        task_jacobian(scara, [0.0, np.inf, 0.0, 0.0])
    with pytest.raises(NonFiniteError, match="v: expected finite"):
        task_jacobian_derivative(scara, np.zeros(4), [0.0, 0.0, np.nan, 0.0])
    with pytest.raises(ShapeError, match=r"v: expected as many rows as q \(3\)"):
        task_jacobian_derivative(scara, np.zeros((3, 4)), np.zeros((2, 4)))
    with pytest.raises(sp.InvalidInputError, match="pose: expected a real array"):
        inverse_kinematics(scara, "abcd")


# ---------------------------------------------------------------------------------------------
# Jacobians
# ---------------------------------------------------------------------------------------------


@pytest.fixture(params=["scara", "ur5"])
def robot(request, scara, example_robots):
    return scara if request.param == "scara" else example_robots["ur5"]


def _rotation(robot, q):
    pin.framesForwardKinematics(robot.model, robot.data, q)
    return robot.data.oMf[robot.tool_frame_id].rotation.copy()


def test_task_jacobian_matches_finite_differences(robot):
    """Position rows against FD of FK; the last row against ω_z = (∂R/∂q_i Rᵀ)₂₁, and for the
    SCARA (tool z axis vertical) also against FD of the yaw φ."""
    gen = rng(110)
    for _ in range(N_STATES):
        q = random_configuration(robot, gen)
        jac = task_jacobian(robot, q)
        assert jac.shape == (4, robot.nv)
        fd = jacobian_fd(_unwrapped_fk(robot, q), q)
        np.testing.assert_allclose(jac[:3], fd[:3], atol=1e-8)
        rot = _rotation(robot, q)
        d_rot = jacobian_fd(lambda qq: _rotation(robot, qq), q)  # (3, 3, nv)
        omega_z = np.einsum("ijk,lj->ilk", d_rot, rot)[1, 0]
        np.testing.assert_allclose(jac[3], omega_z, atol=1e-8)
        if robot.name == "scara":
            np.testing.assert_allclose(jac[3], fd[3], atol=1e-8)


def test_task_jacobian_derivative_matches_finite_differences(robot):
    gen = rng(111)
    for _ in range(N_STATES):
        q, v, _ = random_state(robot, gen)
        expected = derivative(lambda t: task_jacobian(robot, q + t * v), h=1e-6)
        np.testing.assert_allclose(task_jacobian_derivative(robot, q, v), expected, atol=1e-7)


def test_task_acceleration_is_j_qdd_plus_jdot_qd(scara):
    """ẍ = J q̈ + J̇ q̇ along q(t) = q + t q̇ + ½ t² q̈ (second central difference of FK)."""
    gen = rng(112)
    h = 1e-4
    for q, v, a in (random_state(scara, gen) for _ in range(N_STATES)):
        f = _unwrapped_fk(scara, q)
        path = lambda t: f(q + t * v + 0.5 * t * t * a)  # noqa: E731
        xdd = (path(h) - 2 * path(0.0) + path(-h)) / (h * h)
        expected = task_jacobian(scara, q) @ a + task_jacobian_derivative(scara, q, v) @ v
        np.testing.assert_allclose(xdd, expected, atol=1e-6)


def test_jacobian_batches_are_row_by_row(scara):
    gen = rng(113)
    states = [random_state(scara, gen) for _ in range(5)]
    qs, vs = np.array([s[0] for s in states]), np.array([s[1] for s in states])
    jac, jdot = task_jacobian(scara, qs), task_jacobian_derivative(scara, qs, vs)
    assert jac.shape == jdot.shape == (5, 4, 4)
    for i in range(5):
        np.testing.assert_array_equal(jac[i], task_jacobian(scara, qs[i]))
        np.testing.assert_array_equal(jdot[i], task_jacobian_derivative(scara, qs[i], vs[i]))


def test_jacobian_determinant_vanishes_only_with_sin_q2(scara):
    """det J = −d2 d3 sin q2: the SCARA's only singularity in its limits is the stretched arm."""
    d2, d3 = scara_geometry(scara)
    for q in (random_configuration(scara, rng(114)) for _ in range(N_STATES)):
        np.testing.assert_allclose(np.linalg.det(task_jacobian(scara, q)), -d2 * d3 * math.sin(q[1]), atol=1e-14)


def test_huge_finite_inputs_give_named_errors_or_finite_results(scara):
    """Issue 13, item 11: finite inputs near 1e154 (or 1e308) never give inf or NaN silently."""
    for big in (1e154, 1e308):
        pose = np.array([big, big, 0.2, 0.0])
        with pytest.raises(sp.ScaraPinError):
            inverse_kinematics(scara, pose)
        q = np.array([big, big, big, big])
        for value in (forward_kinematics(scara, q), sp.model.task_jacobian(scara, q)):
            assert np.all(np.isfinite(value))
