"""A walk along the boundary of the SCARA's workspace, on both elbows (issue 25, item 5).

Four circles about the base axis bound what the inverse kinematics reaches or warns about:

- the outer reach d2 + d3, where the arm is stretched (q2 = 0, the elbow singularity);
- the circle where |q2| is the singularity threshold: inside the band between it and the outer
  reach IK warns (SingularityWarning) and the joint references refuse (SingularityError);
- the circle the q2 limit leaves free, r(|q2| = 2.6 rad) ≈ 0.288 m: nearer the base the
  elbow would have to fold beyond its limit;
- the inner reach |d2 − d3|, where the folded arm (q2 = ±π) puts the wrist.

On each, exactly at, just inside and just outside (1e-9 and 1e-6 relative), and in the rounding
band (1e-15 relative), the answer is the documented one: a configuration whose forward
kinematics hits the target, with or without the warning, or the named error with its bound.
The walk found that a target exactly on the circle the q2 limit leaves free was refused for
0.15 % of headings (q2 one ulp beyond 2.6): the IK now sets a joint within LIMIT_SLACK of its
limit onto it.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scara_pin.control.paths import Hold
from scara_pin.control.references import JointReference
from scara_pin.exceptions import SingularityError, SingularityWarning, UnreachableTargetError
from scara_pin.model.kinematics import ELBOW_SINGULARITY_THRESHOLD, forward_kinematics
from scara_pin.model.scara_ik import LIMIT_SLACK, ScaraKinematics, inverse_kinematics

SIGN = {"right": 1, "left": -1}


@pytest.fixture(scope="module")
def geometry(scara):
    return ScaraKinematics.from_robot(scara)


def circles(g: ScaraKinematics) -> dict[str, float]:
    return {
        "outer": g.d2 + g.d3,
        "threshold": g.inner_radius(ELBOW_SINGULARITY_THRESHOLD),
        "q2-limit": g.inner_radius(g.upper[1]),
        "inner": abs(g.d2 - g.d3),
    }


def target(g: ScaraKinematics, radius: float, heading: float, elbow: str, z: float, q3: float) -> np.ndarray:
    """The pose at ``radius`` [m] and ``heading`` [rad] from the base axis whose yaw makes q3 ≈ ``q3``.

    The yaw is q1 + q2 + q3 of the exact solution (clipped onto the reach), so that the q3
    limit stays out of the way of the circle being walked.
    """
    c2 = (radius * radius - g.d2**2 - g.d3**2) / (2 * g.d2 * g.d3)
    q2 = SIGN[elbow] * math.acos(max(-1.0, min(1.0, c2)))
    q1 = heading - math.atan2(g.d3 * math.sin(q2), g.d2 + g.d3 * math.cos(q2))
    return np.array([radius * math.cos(heading), radius * math.sin(heading), z, q1 + q2 + q3])


def outcome(robot, pose, elbow):
    """('ok', q, warned) or ('refused', error, None)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            q = inverse_kinematics(robot, pose, elbow=elbow)
        except UnreachableTargetError as exc:
            return "refused", exc, None
    return "ok", q, any(issubclass(w.category, SingularityWarning) for w in caught)


def assert_hits(robot, q, pose, tol=1e-12):
    reached = forward_kinematics(robot, q)
    assert np.abs(reached[:3] - pose[:3]).max() <= tol
    assert abs(math.remainder(reached[3] - pose[3], 2 * math.pi)) <= tol


#: (circle, relative offset of the radius): (outcome, warns, error bound for each elbow or None)
#: outward is + (a larger radius); 1e-15 is the rounding band, 1e-9 and 1e-6 just off the circle.
EXPECTED = {
    ("outer", 0.0): ("ok", True, None),
    ("outer", +1e-15): ("ok", True, None),  # within the reach's 1e-12 slack on cos q2: the stretched arm
    ("outer", -1e-15): ("ok", True, None),
    ("outer", -1e-9): ("ok", True, None),
    ("outer", -1e-6): ("ok", True, None),  # q2 ≈ 3e-3 rad, still in the singular band
    ("outer", +1e-9): ("refused", None, ("outer reach d2 + d3 =", "outer reach d2 + d3 =")),
    ("outer", +1e-6): ("refused", None, ("outer reach d2 + d3 =", "outer reach d2 + d3 =")),
    ("threshold", +1e-6): ("ok", True, None),  # nearer the outer reach: |q2| < the threshold
    ("threshold", -1e-6): ("ok", False, None),
    ("q2-limit", 0.0): ("ok", False, None),
    ("q2-limit", -1e-15): ("ok", False, None),  # one ulp beyond 2.6 is on the limit (LIMIT_SLACK)
    ("q2-limit", +1e-15): ("ok", False, None),
    ("q2-limit", +1e-9): ("ok", False, None),
    ("q2-limit", +1e-6): ("ok", False, None),
    ("q2-limit", -1e-9): ("refused", None, ("q2 upper limit", "q2 lower limit")),
    ("q2-limit", -1e-6): ("refused", None, ("q2 upper limit", "q2 lower limit")),
    ("inner", 0.0): ("refused", None, ("q2 upper limit", "q2 lower limit")),  # q2 = ±π is beyond ±2.6
    ("inner", +1e-6): ("refused", None, ("q2 upper limit", "q2 lower limit")),
    ("inner", -1e-15): ("refused", None, ("q2 upper limit", "q2 lower limit")),  # cos q2 = −1 within slack
    ("inner", -1e-9): ("refused", None, ("inner reach |d2 - d3| =", "inner reach |d2 - d3| =")),
    ("inner", -1e-6): ("refused", None, ("inner reach |d2 - d3| =", "inner reach |d2 - d3| =")),
}


@settings(max_examples=40, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip # noqa: E501
@given(
    heading=st.floats(-1.0, 1.0),
    z=st.floats(-0.03, 0.17),  # z0 + q4 with q4 in [−0.1, 0.1], z0 = 0.07 m
    q3=st.floats(-1.0, 1.0),
    elbow=st.sampled_from(["right", "left"]),
)
def test_the_workspace_boundary_on_both_elbows(scara, geometry, heading, z, q3, elbow):
    radii = circles(geometry)
    for (circle, offset), (expected, warns, bounds) in EXPECTED.items():
        radius = radii[circle] * (1.0 + offset)
        pose = target(geometry, radius, heading, elbow, z, q3)
        kind, value, warned = outcome(scara, pose, elbow)
        where = f"{circle} {offset:+g} {elbow} heading {heading!r}"
        assert kind == expected, f"{where}: {value}"
        if kind == "ok":
            assert warned == warns, where
            assert_hits(scara, value, pose)
            assert SIGN[elbow] * value[1] >= 0, where  # the branch asked for (q2 = ±0 on the reach)
            assert np.all(value >= geometry.lower) and np.all(value <= geometry.upper), where
        else:
            bound = bounds[0 if elbow == "right" else 1]
            assert value.bound == bound, f"{where}: {value}"
            limit = {"outer": radii["outer"], "inner": radii["inner"]}.get(circle, None)
            if circle == "q2-limit":
                assert f"inside the {radii['q2-limit']:.10g} m that the q2 limit allows" in str(value)
            else:
                assert value.limit == pytest.approx(limit if bound.endswith("=") else SIGN[elbow] * 2.6, abs=1e-15)


def test_on_the_q2_limit_circle_the_elbow_is_exactly_at_its_limit(scara, geometry):
    """The bug the walk found, over 2,001 headings: refused for 3 of them before the slack."""
    radius = circles(geometry)["q2-limit"]
    for elbow in ("right", "left"):
        poses = np.array([target(geometry, radius, h, elbow, 0.05, 0.0) for h in np.linspace(-1.0, 1.0, 2001)])
        q = inverse_kinematics(scara, poses, elbow=elbow)  # one call: no sample refused
        assert np.all(np.abs(q[:, 1] - SIGN[elbow] * 2.6) <= 1e-9)
        assert np.max(np.abs(q[:, 1])) <= 2.6  # set onto the limit, never beyond it
    assert LIMIT_SLACK == 1e-12


def test_a_batch_agrees_with_the_single_targets(scara, geometry):
    """The batch route (numpy) and the single route (math) accept the same targets, with the same q."""
    radii = circles(geometry)
    gen = np.random.default_rng(25)
    for elbow in ("right", "left"):
        poses = [
            target(geometry, radii[c] * (1 + off), gen.uniform(-1, 1), elbow, 0.05, gen.uniform(-1, 1))
            for (c, off), (kind, _, _) in EXPECTED.items()
            if kind == "ok"
        ]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SingularityWarning)
            batch = inverse_kinematics(scara, np.array(poses), elbow=elbow)
            single = np.array([inverse_kinematics(scara, p, elbow=elbow) for p in poses])
        np.testing.assert_allclose(batch, single, rtol=0, atol=1e-12)


def test_the_two_elbows_mirror_each_other_on_the_boundary(scara, geometry):
    radii = circles(geometry)
    for radius in (radii["q2-limit"] * (1 + 1e-6), radii["threshold"] * (1 - 1e-6)):  # no warning on either
        pose = target(geometry, radius, 0.3, "right", 0.05, 0.0)
        right = inverse_kinematics(scara, pose, elbow="right")
        left = inverse_kinematics(scara, pose, elbow="left")
        assert right[1] == pytest.approx(-left[1], abs=1e-12)
        assert_hits(scara, left, pose)


@pytest.mark.parametrize("elbow", ["right", "left"])
def test_joint_references_refuse_the_singular_band_and_beyond(scara, geometry, elbow):
    """A held target: SingularityError in the band, UnreachableTargetError beyond, none just outside it."""
    radii = circles(geometry)
    for radius, error in (
        (radii["outer"], SingularityError),
        (radii["threshold"] * (1 + 1e-6), SingularityError),
        (radii["outer"] * (1 + 1e-9), UnreachableTargetError),
        (radii["q2-limit"] * (1 - 1e-9), UnreachableTargetError),
    ):
        pose = target(geometry, radius, 0.2, elbow, 0.05, 0.0)
        with pytest.raises(error, match=r"^path: expected") as info:
            JointReference(robot=scara, path=Hold(pose=tuple(pose), duration=0.01), elbow=elbow)
        if error is SingularityError:
            assert "elbow singularity" in str(info.value)
    for radius in (radii["threshold"] * (1 - 1e-6), radii["q2-limit"]):
        pose = target(geometry, radius, 0.2, elbow, 0.05, 0.0)
        ref = JointReference(robot=scara, path=Hold(pose=tuple(pose), duration=0.01), elbow=elbow)
        q, v, a = ref(0.005)
        assert_hits(scara, q, pose)
        assert np.all(v == 0) or np.abs(v).max() < 1e-9
