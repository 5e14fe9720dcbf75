"""Task-space paths (circle, polyline, hold) and their joint references, on random seeded times."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numerics import derivative, rng

import scara_pin as sp
from scara_pin.control.paths import (
    PAPER_CIRCLE,
    PAPER_HOLD,
    PAPER_POLYLINE,
    WORKSPACE_CENTRE,
    Circle,
    Hold,
    Polyline,
    TaskPath,
)
from scara_pin.control.references import JointReference, joint_reference
from scara_pin.exceptions import (
    NonFiniteError,
    ShapeError,
    SingularityError,
    SingularityWarning,
    UnreachableTargetError,
)
from scara_pin.model.kinematics import ELBOW_SINGULARITY_THRESHOLD, forward_kinematics, task_jacobian
from scara_pin.model.scara import scara_geometry
from scara_pin.model.scara_ik import inverse_kinematics

N_TIMES = 20
PATHS = {"circle": PAPER_CIRCLE, "polyline": PAPER_POLYLINE, "hold": PAPER_HOLD}
ELBOWS = ["right", "left"]


def _random_paths(gen, n=4):
    """Random variants of each path near the workspace centre (all reachable on both branches)."""
    out = []
    for _ in range(n):
        centre = np.array(WORKSPACE_CENTRE) + np.array([0.05, 0.05, 0.05, 1.0]) * gen.uniform(-1, 1, 4)
        out.append(
            Circle(
                centre=centre,
                radius=gen.uniform(0.005, 0.05),
                angular_velocity=gen.choice([-1, 1]) * gen.uniform(0.5, 5.0),
                duration=gen.uniform(1.0, 4.0),
                phase=gen.uniform(-np.pi, np.pi),
            )
        )
        duration = gen.uniform(1.0, 4.0)
        out.append(
            Polyline.with_corner_at(
                centre,
                speed=gen.uniform(0.005, 0.03),
                heading=gen.uniform(-np.pi, np.pi),
                angle=gen.uniform(-3.0, 3.0),
                corner_time=gen.uniform(0.2, 0.8) * duration,
                duration=duration,
            )
        )
        out.append(Hold(pose=centre, duration=duration))
    return out


def _times_away_from_corners(path, gen, n=N_TIMES, margin=1e-3):
    t = gen.uniform(-0.2 * path.duration, 1.2 * path.duration, n)
    if isinstance(path, Polyline):
        t = t[np.abs(t - path.corner_time) > margin]
    return t


# ---------------------------------------------------------------------------------------------
# Paths
# ---------------------------------------------------------------------------------------------


def test_path_derivatives_match_finite_differences():
    gen = rng(200)
    for path in list(PATHS.values()) + _random_paths(gen):
        for t in _times_away_from_corners(path, gen):
            x, xd, xdd = path.evaluate(t)
            np.testing.assert_allclose(derivative(lambda s: path.evaluate(s)[0], t, h=1e-5), xd, atol=1e-9)
            np.testing.assert_allclose(derivative(lambda s: path.evaluate(s)[1], t, h=1e-5), xdd, atol=1e-8)


def test_scalar_and_array_times_agree():
    gen = rng(201)
    for path in list(PATHS.values()) + _random_paths(gen, n=2):
        t = gen.uniform(0, path.duration, 7)
        batch = path.evaluate(t)
        for k, ti in enumerate(t):
            single = path.evaluate(float(ti))
            for a, b in zip(single, batch):
                assert a.shape == (4,) and b.shape == (7, 4)
                np.testing.assert_array_equal(a, b[k])


def test_paths_are_task_paths_with_time_major_samples():
    for path in PATHS.values():
        assert isinstance(path, TaskPath)
        t, x, xd, xdd = path.sample(1e-3)
        n = round(path.duration / 1e-3) + 1
        assert t.shape == (n,) and x.shape == xd.shape == xdd.shape == (n, 4)
        np.testing.assert_allclose(t[-1], path.duration, rtol=1e-12)
        np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-9)


def test_circle_geometry():
    gen = rng(202)
    for circle in [PAPER_CIRCLE] + [p for p in _random_paths(gen) if isinstance(p, Circle)]:
        t = gen.uniform(0, circle.duration, N_TIMES)
        x, xd, xdd = circle.evaluate(t)
        centre = np.array(circle.centre)
        np.testing.assert_allclose(np.linalg.norm(x[:, :2] - centre[:2], axis=1), circle.radius, rtol=1e-12)
        np.testing.assert_allclose(x[:, 2:], np.broadcast_to(centre[2:], (t.size, 2)), rtol=0, atol=0)
        np.testing.assert_allclose(np.linalg.norm(xd[:, :2], axis=1), circle.speed, rtol=1e-12)
        # centripetal: ẍ = −ω² (x − c), and the turn is counter-clockwise for ω > 0
        np.testing.assert_allclose(xdd[:, :2], -(circle.angular_velocity**2) * (x[:, :2] - centre[:2]), atol=1e-15)
        cross = (x[:, 0] - centre[0]) * xd[:, 1] - (x[:, 1] - centre[1]) * xd[:, 0]
        assert np.all(np.sign(cross) == np.sign(circle.angular_velocity))


def test_paper_circle_is_the_papers():
    assert (PAPER_CIRCLE.radius, PAPER_CIRCLE.angular_velocity, PAPER_CIRCLE.duration) == (0.02, 2.0, 3.0)
    assert Circle() == PAPER_CIRCLE and PAPER_CIRCLE.centre == WORKSPACE_CENTRE


def test_start_pose_is_offset_off_the_path():
    gen = rng(203)
    for path in list(PATHS.values()) + _random_paths(gen, n=2):
        offset = gen.uniform(-2e-4, 2e-4)
        start = path.start_pose(offset)
        x0, xd0, _ = path.evaluate(0.0)
        np.testing.assert_array_equal(path.start_pose(), x0)
        np.testing.assert_allclose(np.linalg.norm(start[:2] - x0[:2]), abs(offset), rtol=1e-9)
        np.testing.assert_array_equal(start[2:], x0[2:])
        if np.any(xd0 != 0):
            assert np.dot(start[:2] - x0[:2], xd0[:2]) == pytest.approx(0.0, abs=1e-15)
            cross = xd0[0] * (start[1] - x0[1]) - xd0[1] * (start[0] - x0[0])
            assert np.sign(cross) == -np.sign(offset)  # to the right of travel for offset > 0
        if isinstance(path, Circle):
            r = np.linalg.norm(start[:2] - np.array(path.centre[:2]))
            np.testing.assert_allclose(r, path.radius + offset * np.sign(path.angular_velocity), rtol=1e-9)


def _signed_turn(u, w):
    return math.atan2(u[0] * w[1] - u[1] * w[0], u[0] * w[0] + u[1] * w[1])


def test_polyline_corner_at_the_stated_time_and_angle():
    """Found from samples at 1 ms: the velocity direction changes once, at t_c, by the angle."""
    gen = rng(204)
    for line in [PAPER_POLYLINE] + [p for p in _random_paths(gen) if isinstance(p, Polyline)]:
        t, x, xd, xdd = line.sample(1e-3)
        jumps = np.flatnonzero(np.linalg.norm(np.diff(xd, axis=0), axis=1) > 1e-12)
        assert jumps.size == 1
        k = jumps[0] + 1  # first sample on the second segment
        assert t[k - 1] < line.corner_time <= t[k]
        assert _signed_turn(xd[k - 1], xd[k]) == pytest.approx(line.angle, abs=1e-12)
        np.testing.assert_allclose(np.linalg.norm(xd[:, :2], axis=1), line.speed, rtol=1e-12)
        np.testing.assert_array_equal(xdd, 0.0)
        # continuity of x, right-continuity of ẋ, and the corner where it is said to be
        eps = 1e-9
        before, at = line.evaluate(line.corner_time - eps), line.evaluate(line.corner_time)
        np.testing.assert_allclose(before[0], at[0], atol=2 * eps * line.speed)
        np.testing.assert_allclose(at[0], line.corner, atol=1e-15)
        np.testing.assert_array_equal(at[1][:2], line.speed * line.directions[1])
        np.testing.assert_array_equal(before[1][:2], line.speed * line.directions[0])
        jump = np.linalg.norm(at[1] - before[1])
        assert jump == pytest.approx(2 * line.speed * math.sin(abs(line.angle) / 2), rel=1e-12)


def test_paper_polyline_is_the_papers_and_cornered_at_the_centre():
    line = PAPER_POLYLINE
    assert line.angle == pytest.approx(math.radians(55.0), abs=1e-15)
    assert (line.speed, line.corner_time, line.duration) == (0.024, 1.5, 3.0)
    np.testing.assert_allclose(line.corner, WORKSPACE_CENTRE, atol=1e-15)
    end = line.evaluate(line.duration)[0]
    np.testing.assert_allclose([end[0], -end[1]], line.start[:2], atol=1e-15)  # symmetric about the x axis
    assert Polyline() == line


def test_hold_holds():
    x, xd, xdd = PAPER_HOLD.evaluate(np.linspace(-1, 5, 9))
    np.testing.assert_array_equal(x, np.broadcast_to(WORKSPACE_CENTRE, (9, 4)))
    np.testing.assert_array_equal(xd, 0.0)
    np.testing.assert_array_equal(xdd, 0.0)


def test_paths_are_frozen_keyword_only_and_validated_on_replace():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PAPER_CIRCLE.radius = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        Circle(WORKSPACE_CENTRE)  # type: ignore[misc]
    assert dataclasses.replace(PAPER_CIRCLE, radius=0.03).radius == 0.03
    with pytest.raises(sp.InvalidInputError, match="radius: expected a finite number > 0"):
        dataclasses.replace(PAPER_CIRCLE, radius=-0.01)


@pytest.mark.parametrize(
    ("factory", "error", "match"),
    [
        (lambda: Circle(radius=0.0), sp.InvalidInputError, "radius: expected a finite number > 0"),
        (lambda: Circle(angular_velocity=0.0), sp.InvalidInputError, "angular_velocity: expected a finite"),
        (lambda: Circle(centre=(0.4, 0.0, 0.07)), ShapeError, r"centre: expected an array of shape \(4,\)"),
        (lambda: Circle(centre=(0.4, np.nan, 0.07, 0)), NonFiniteError, "centre: expected finite"),
        (lambda: Circle(duration=-1.0), sp.InvalidInputError, "duration: expected a finite number > 0"),
        (lambda: Circle(phase=np.inf), NonFiniteError, "phase: expected finite"),
        (lambda: Polyline(speed=0.0), sp.InvalidInputError, "speed: expected a finite number > 0"),
        (lambda: Polyline(angle=math.pi), sp.InvalidInputError, r"angle: expected a change of direction"),
        (lambda: Polyline(corner_time=3.0), sp.InvalidInputError, r"corner_time: expected a time in \(0, duration"),
        (lambda: Polyline(corner_time=0.0), sp.InvalidInputError, "corner_time"),
        (lambda: Polyline(start=np.zeros((2, 2))), ShapeError, "start: expected"),
        (lambda: Polyline(heading=np.nan), NonFiniteError, "heading: expected finite"),
        (lambda: Hold(pose=[1, 2]), ShapeError, "pose: expected"),
        (lambda: Hold(duration=0), sp.InvalidInputError, "duration"),
    ],
)
def test_bad_path_parameters_name_the_argument(factory, error, match):
    with pytest.raises(error, match=match):
        factory()


def test_bad_times_name_the_argument():
    with pytest.raises(ShapeError, match=r"t: expected a time \[s\] or an array of shape \(N,\)"):
        PAPER_CIRCLE.evaluate(np.zeros((2, 2)))
    with pytest.raises(NonFiniteError, match="t: expected finite times"):
        PAPER_POLYLINE.evaluate([0.0, np.nan])
    with pytest.raises(sp.InvalidInputError, match="dt: expected a finite number > 0"):
        PAPER_HOLD.sample(0.0)
    with pytest.raises(NonFiniteError, match="offset: expected finite"):
        PAPER_CIRCLE.start_pose(np.nan)


# ---------------------------------------------------------------------------------------------
# Joint references
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def references(scara):
    return {
        (name, elbow): JointReference(robot=scara, path=path, elbow=elbow)
        for name, path in PATHS.items()
        for elbow in ELBOWS
    }


@pytest.mark.parametrize("elbow", ELBOWS)
@pytest.mark.parametrize("name", list(PATHS))
def test_joint_reference_is_ik_of_the_path(scara, references, name, elbow):
    ref, path = references[name, elbow], PATHS[name]
    t = _times_away_from_corners(path, rng(210))
    q, qd, qdd = ref(t)
    x, xd, _ = path.evaluate(t)
    np.testing.assert_allclose(q, inverse_kinematics(scara, x, elbow=elbow), atol=1e-15)
    np.testing.assert_allclose(forward_kinematics(scara, q), x, atol=1e-12)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", task_jacobian(scara, q), qd), xd, atol=1e-14)
    assert np.all(np.sign(q[:, 1]) == (1 if elbow == "right" else -1))
    np.testing.assert_array_equal(ref.configuration(t), q)


@pytest.mark.parametrize("elbow", ELBOWS)
@pytest.mark.parametrize("name", list(PATHS))
def test_joint_reference_derivatives_match_finite_differences_of_ik(scara, references, name, elbow):
    """q̇_d against central differences of IK(x_d(t)), q̈_d against central differences of q̇_d."""
    ref, path = references[name, elbow], PATHS[name]
    for t in _times_away_from_corners(path, rng(211)):
        _, qd, qdd = ref(t)
        ik = lambda s: inverse_kinematics(scara, path.evaluate(s)[0], elbow=elbow)  # noqa: E731
        np.testing.assert_allclose(derivative(ik, t, h=1e-5), qd, atol=1e-9)
        np.testing.assert_allclose(derivative(lambda s: ref(s)[1], t, h=1e-5), qdd, atol=1e-8)


def test_joint_references_of_random_paths_match_finite_differences(scara):
    gen = rng(212)
    for path in _random_paths(gen, n=3):
        for elbow in ELBOWS:
            ref = JointReference(robot=scara, path=path, elbow=elbow)
            for t in _times_away_from_corners(path, gen, n=5):
                _, qd, qdd = ref(t)
                np.testing.assert_allclose(derivative(lambda s: ref(s)[0], t, h=1e-5), qd, atol=1e-8)
                np.testing.assert_allclose(derivative(lambda s: ref(s)[1], t, h=1e-5), qdd, atol=1e-7)


def test_scalar_and_array_references_agree(references):
    gen = rng(213)
    for (name, _elbow), ref in references.items():
        t = gen.uniform(0, PATHS[name].duration, 5)
        batch = ref(t)
        for k, ti in enumerate(t):
            for a, b in zip(ref(float(ti)), batch):
                assert a.shape == (4,)
                np.testing.assert_allclose(a, b[k], rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("elbow", ELBOWS)
def test_joint_velocity_jumps_at_the_corner(scara, references, elbow):
    """q̇_d is right-continuous at t_c: J q̇_d gives the second segment's velocity from t_c on."""
    ref, line = references["polyline", elbow], PAPER_POLYLINE
    eps = 1e-9
    (q_before, qd_before, qdd_before), (q_at, qd_at, qdd_at) = ref(line.corner_time - eps), ref(line.corner_time)
    np.testing.assert_allclose(q_before, q_at, atol=1e-8)
    np.testing.assert_allclose(task_jacobian(scara, q_before) @ qd_before, ref.path.evaluate(0.0)[1], atol=1e-14)
    np.testing.assert_allclose(task_jacobian(scara, q_at) @ qd_at, ref.path.evaluate(line.duration)[1], atol=1e-14)
    assert np.linalg.norm(qd_at - qd_before) > 0.1 * np.linalg.norm(qd_at)
    assert np.all(np.isfinite(qdd_before)) and np.all(np.isfinite(qdd_at))


def test_joint_reference_function_is_the_class(scara, references):
    t = np.linspace(0, 3, 11)
    for (name, elbow), ref in references.items():
        for a, b in zip(joint_reference(scara, PATHS[name], t, elbow=elbow), ref(t)):
            np.testing.assert_array_equal(a, b)


def test_an_unreachable_path_fails_on_construction_naming_the_time(scara):
    d2, d3 = scara_geometry(scara)
    outer = d2 + d3
    circle = Circle(centre=(outer, 0.0, WORKSPACE_CENTRE[2], 0.0), radius=0.05)  # half of it beyond the reach
    with pytest.raises(UnreachableTargetError, match=r"path: expected a reachable target \(outer reach.*at t = "):
        JointReference(robot=scara, path=circle)


def test_a_path_through_the_singularity_fails_on_construction(scara):
    q = np.array([0.2, 0.5 * ELBOW_SINGULARITY_THRESHOLD, 0.1, 0.0])
    with pytest.warns(SingularityWarning):  # the same pose through inverse_kinematics only warns
        inverse_kinematics(scara, forward_kinematics(scara, q))
    hold = Hold(pose=forward_kinematics(scara, q))
    with pytest.raises(SingularityError, match=r"path: expected a target with \|q2\| ≥ 0\.1 rad.*at t = 0 s"):
        JointReference(robot=scara, path=hold)


def test_joint_reference_checks_its_arguments(scara, example_robots):
    with pytest.raises(sp.InvalidInputError, match="elbow: expected"):
        JointReference(robot=scara, path=PAPER_CIRCLE, elbow="down")  # type: ignore[arg-type]
    with pytest.raises(sp.InvalidInputError, match="path: expected a path with evaluate"):
        JointReference(robot=scara, path=object())  # type: ignore[arg-type]
    with pytest.raises(sp.InvalidInputError, match="check_dt: expected a finite number > 0"):
        JointReference(robot=scara, path=PAPER_CIRCLE, check_dt=-1.0)
    with pytest.raises(sp.InvalidInputError, match="SCARA"):
        JointReference(robot=example_robots["ur5"], path=PAPER_CIRCLE)
    ref = JointReference(robot=scara, path=PAPER_CIRCLE, check_dt=None)
    with pytest.raises(NonFiniteError, match="t: expected finite"):
        ref(np.nan)


# ---------------------------------------------------------------------------------------------
# The placement of the paper's paths
# ---------------------------------------------------------------------------------------------


def _best_planar_condition(d2, d3):
    """min over q2 of cond of the planar (x, y) × (q1, q2) Jacobian, by a fine scan."""
    q2 = np.linspace(1e-3, np.pi - 1e-3, 200001)
    s, c = np.sin(q2), np.cos(q2)
    blocks = np.stack([np.stack([-d3 * s, -d3 * s], -1), np.stack([d2 + d3 * c, d3 * c], -1)], -2)
    return np.linalg.cond(blocks).min()


@pytest.mark.parametrize("elbow", ELBOWS)
@pytest.mark.parametrize("name", list(PATHS))
def test_paper_paths_are_well_conditioned_and_inside_the_limits(scara, references, name, elbow):
    """Along each path: the planar Jacobian within 15 % of the best conditioning any pose has;
    the revolute joints at least 0.3 rad from their limits (beyond the paper's 0.25–0.4 rad
    peak-to-peak disturbance response), the slide a quarter of its stroke; |q2| far above the
    singularity threshold."""
    d2, d3 = scara_geometry(scara)
    q, _, _ = references[name, elbow](PATHS[name].times())
    cond = np.linalg.cond(task_jacobian(scara, q)[:, :2, :2])
    assert cond.max() <= 1.15 * _best_planar_condition(d2, d3)
    lo, hi = scara.model.lowerPositionLimit, scara.model.upperPositionLimit
    margin = np.minimum(q - lo, hi - q)
    assert margin[:, :3].min() >= 0.3
    assert margin[:, 3].min() >= 0.25 * (hi[3] - lo[3])
    assert np.abs(q[:, 1]).min() > 10 * ELBOW_SINGULARITY_THRESHOLD


def test_joint_sine_derivatives_and_errors():

    ref = sp.JointSine(centre=[0.1, 0.2, 0.3], amplitude=[0.05, -0.02, 0.01], angular_velocity=3.0, phase=[0, 1, 2])
    for t in (0.0, 0.37, 1.9):
        q, v, a = ref(t)
        np.testing.assert_allclose(derivative(lambda s: ref(s)[0], t), v, rtol=1e-7, atol=1e-10)
        np.testing.assert_allclose(derivative(lambda s: ref(s)[1], t), a, rtol=1e-7, atol=1e-10)
    qs, vs, accs = ref(np.array([0.0, 0.37, 1.9]))
    assert qs.shape == vs.shape == accs.shape == (3, 3)
    np.testing.assert_allclose(qs[1], ref(0.37)[0])
    with pytest.raises(ShapeError, match=r"^amplitude: expected an array of shape \(3,\)"):
        sp.JointSine(centre=[0, 0, 0], amplitude=[1, 1])
    with pytest.raises(sp.InvalidInputError, match=r"^angular_velocity: expected a finite number > 0"):
        sp.JointSine(centre=[0], amplitude=[1], angular_velocity=0.0)


def test_check_dt_longer_than_the_path_is_refused(scara):
    """Issue 13, item 11: JointReference(check_dt=10) checked only t = 0."""
    with pytest.raises(sp.InvalidInputError, match=r"^check_dt: expected a step ≤ the path's duration 3 s, got 10"):
        JointReference(robot=scara, path=PAPER_CIRCLE, check_dt=10)
    with pytest.raises(sp.InvalidInputError, match=r"^check_dt: expected a real number, got '1e-3'"):
        JointReference(robot=scara, path=PAPER_CIRCLE, check_dt="1e-3")


def test_the_check_includes_the_end_of_the_path():
    from scara_pin.control.references import _check_times

    t = _check_times(0.7, 3.0)
    np.testing.assert_allclose(t, [0.0, 0.7, 1.4, 2.1, 2.8, 3.0])
    assert len(_check_times(1e-3, 3.0)) == 3001 and _check_times(1e-3, 3.0)[-1] == pytest.approx(3.0)


def test_a_path_unreachable_only_at_its_end_is_caught(scara):
    """A path that leaves the workspace in its last 0.1 s, checked every 0.7 s: the end is checked."""

    class Escape:
        duration = 3.0

        def evaluate(self, t):
            tt = np.atleast_1d(np.asarray(t, dtype=float))
            x = np.tile(np.asarray(WORKSPACE_CENTRE), (len(tt), 1))
            x[tt >= 2.9, 0] = 5.0  # far beyond the outer reach
            zero = np.zeros_like(x)
            return (x[0], zero[0], zero[0]) if np.ndim(t) == 0 else (x, zero, zero)

    assert isinstance(Escape(), TaskPath)
    with pytest.raises(UnreachableTargetError, match="t = 3"):
        JointReference(robot=scara, path=Escape(), check_dt=0.7)


def test_tabulated_reference_checks_its_grid_and_its_reference(scara):
    ref = JointReference(robot=scara, path=PAPER_CIRCLE, elbow="left")
    with pytest.raises(sp.InvalidInputError, match=r"^duration: expected a whole number of steps dt = 0.001 s"):
        sp.TabulatedReference(ref, 0.0105, 1e-3)
    with pytest.raises(sp.InvalidInputError, match=r"^dt: expected a step giving at most 1e\+07 samples"):
        sp.TabulatedReference(ref, 1e300, 1e-3)
    with pytest.raises(sp.InvalidInputError, match=r"^reference: expected \(q_d, q̇_d, q̈_d\) of shapes"):
        sp.TabulatedReference(lambda t: t, 0.01, 1e-3)
    with pytest.raises(sp.InvalidInputError, match=r"^reference.v: expected \(q_d, q̇_d, q̈_d\).*string"):
        sp.TabulatedReference(lambda t: (np.zeros((len(t), 4)), "v", np.zeros((len(t), 4))), 0.01, 1e-3)
    with pytest.raises(NonFiniteError, match=r"^reference.a: expected finite entries"):
        sp.TabulatedReference(lambda t: (np.zeros((len(t), 4)),) * 2 + (np.full((len(t), 4), np.nan),), 0.01, 1e-3)


def test_hold_and_path_scalars_are_strict():
    from scara_pin.control.references import hold

    with pytest.raises(sp.InvalidInputError, match=r"^q: expected a configuration"):
        hold("0.1")
    with pytest.raises(NonFiniteError, match=r"^q: expected finite entries"):
        hold([0.0, np.nan])
    with pytest.raises(sp.InvalidInputError, match=r"^radius: expected a real number, got '0.02'"):
        Circle(radius="0.02")
    with pytest.raises(sp.InvalidInputError, match=r"^phase: expected a finite real number, got True"):
        Circle(phase=True)
    with pytest.raises(sp.InvalidInputError, match=r"^centre: expected an array of shape \(4,\).*complex"):
        Circle(centre=(0.4 + 1j, 0.0, 0.07, 0.0))
    with pytest.raises(sp.InvalidInputError, match=r"^dt: expected a step giving at most 1e\+07 samples"):
        PAPER_CIRCLE.times(1e-12)
