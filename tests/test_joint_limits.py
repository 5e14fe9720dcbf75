"""Joint limits in the simulator (issue 13, item 5): RAISE (the default), HARD_STOP, IGNORE.

With zero torque the slide (joint 4, prismatic along z, limits ±0.1 m) falls with the constant
acceleration a4 = −M4 g / (M4 + Ia4) (joint 4 is decoupled from the vertical revolute joints):
the issue's "q4 falls to −3.4 m in 1 s" is ½ a4 (1 s)². RK4 is exact for a quadratic motion, so
the fall reaches the lower limit at t* = √(2 · 0.1 m / |a4|) to the last bits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numerics import ZeroTorque

import scara_pin as sp
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.references import JointSine, hold
from scara_pin.exceptions import JointLimitError
from scara_pin.model import TABLE1
from scara_pin.sim.disturbances import PositionKick
from scara_pin.sim.limits import JointLimits, position_limits
from scara_pin.sim.simulator import DEFAULT_SUBSTEPS, simulate

Q_MID = np.array([0.2, 1.5, 1.5, 0.0])
LOWER4 = -0.1  # urdf/scara.urdf, joint4 [m]


def _fall_acceleration(scara) -> float:
    a4 = float(sp.forward_dynamics(scara, Q_MID, np.zeros(4), np.zeros(4))[3])
    m4 = scara.model.inertias[4].mass
    assert a4 == pytest.approx(-m4 * 9.81 / (m4 + TABLE1["Ia4"]), rel=1e-12)
    return a4


def test_the_urdf_limits_are_read(scara):
    stops = position_limits(scara.model)
    assert [j[2] for j in stops.joints] == ["joint1", "joint2", "joint3", "joint4"]
    assert stops.lower == [-2.6, -2.6, -3.0, -0.1] and stops.upper == [2.6, 2.6, 3.0, 0.1]


def test_default_stops_at_the_limit_naming_joint_and_time(scara):
    """The issue's failure: zero torque, q4 fell to −3.4 m in 1 s against limits of ±0.1 m."""
    a4 = _fall_acceleration(scara)
    t_star = math.sqrt(2 * -LOWER4 / -a4)  # ≈ 0.172 s
    h = 1e-3 / DEFAULT_SUBSTEPS
    with pytest.raises(JointLimitError, match=r"^joint 'joint4' \(index 3\) left its lower limit at t = 0\.17") as info:
        simulate(scara.copy(), ZeroTorque(), hold(Q_MID), duration=1.0, max_error=math.inf)
    err = info.value
    assert isinstance(err, sp.SimulationDivergedError)  # code catching a failed run keeps catching it
    assert (err.joint, err.name, err.side, err.bound) == (3, "joint4", "lower", LOWER4)
    # found at the end of the first substep past t*
    assert t_star <= err.time < t_star + h + 1e-12
    assert err.value == pytest.approx(0.5 * a4 * err.time**2, rel=1e-9) and err.value < LOWER4


def test_hard_stop_holds_the_joint_on_the_limit_at_rest(scara):
    a4 = _fall_acceleration(scara)
    t_star = math.sqrt(2 * -LOWER4 / -a4)
    res = simulate(
        scara.copy(), ZeroTorque(), hold(Q_MID), duration=0.5, max_error=math.inf, joint_limits=JointLimits.HARD_STOP
    )
    before, after = res.t < t_star, res.t > t_star + 1e-3
    np.testing.assert_allclose(res.q[before, 3], 0.5 * a4 * res.t[before] ** 2, rtol=1e-9, atol=1e-15)
    assert np.all(res.q[after, 3] == LOWER4) and np.all(res.v[after, 3] == 0.0)  # inelastic: to the last bit
    assert np.all(res.q[:, 3] >= LOWER4)
    np.testing.assert_allclose(res.q[:, :3], np.broadcast_to(Q_MID[:3], (len(res.t), 3)), atol=1e-12)
    assert np.all(res.tau == 0.0)  # the stop's reaction is a projection, not a recorded torque
    assert res.meta["joint_limits"] == "hard-stop"


def test_hard_stop_keeps_the_velocity_away_from_the_stop(scara):
    """Thrown up at 2 m/s the slide stops at the upper limit (velocity into it zeroed), falls
    back with the free-fall acceleration, and comes to rest on the lower limit."""
    a4 = _fall_acceleration(scara)
    v0 = np.array([0.0, 0.0, 0.0, 2.0])
    res = simulate(
        scara.copy(),
        ZeroTorque(),
        hold(Q_MID),
        duration=0.6,
        v0=v0,
        max_error=math.inf,
        joint_limits=JointLimits.HARD_STOP,
    )
    q4, v4 = res.q[:, 3], res.v[:, 3]
    assert v0[3] ** 2 / (2 * -a4) > 0.25  # free, it would rise 0.3 m
    top = int(np.argmax(q4))
    # stopped at the upper limit between two ticks: at most one tick of free fall below it
    assert 0.1 - 0.5 * -a4 * 1e-3**2 <= q4[top] <= 0.1
    # from the stop on it falls freely (velocity 0 at the stop, then a4 per second) ...
    falling = slice(top + 1, top + 50)
    assert np.all(v4[falling] < 0)
    np.testing.assert_allclose(np.diff(v4[falling]), a4 * 1e-3, rtol=1e-9)
    # ... and comes to rest on the lower one
    assert q4[-1] == LOWER4 and v4[-1] == 0.0
    assert np.all((q4 >= LOWER4) & (q4 <= 0.1))


def test_ignore_is_the_old_free_fall(scara):
    a4 = _fall_acceleration(scara)
    res = simulate(
        scara.copy(), ZeroTorque(), hold(Q_MID), duration=1.0, max_error=math.inf, joint_limits=JointLimits.IGNORE
    )
    assert res.q[-1, 3] == pytest.approx(0.5 * a4, rel=1e-12) and res.q[-1, 3] < -3.3  # the issue's −3.4 m
    np.testing.assert_allclose(res.q[:, 3], 0.5 * a4 * res.t**2, rtol=1e-12, atol=1e-15)
    assert res.meta["joint_limits"] == "ignore"


def test_a_run_inside_the_limits_is_the_same_under_every_policy(scara):
    ref = JointSine(centre=Q_MID, amplitude=[0.05, -0.05, 0.05, 0.01], angular_velocity=2.0)
    runs = [
        simulate(scara.copy(), ComputedTorqueController(scara), ref, duration=0.5, q0=Q_MID + 1e-3, joint_limits=p)
        for p in JointLimits
    ]
    for other in runs[1:]:
        for name in ("q", "v", "tau"):
            np.testing.assert_array_equal(getattr(runs[0], name), getattr(other, name))
    assert runs[0].meta["joint_limits"] == "raise"


def test_a_start_beyond_the_limits_is_refused_unless_ignored(scara):
    q0 = Q_MID + np.array([0.0, 0.0, 0.0, 0.2])
    for policy in (JointLimits.RAISE, JointLimits.HARD_STOP):
        with pytest.raises(
            sp.InvalidInputError, match=r"^q0: expected a configuration within the joint limits.*'joint4' \(index 3\)"
        ):
            simulate(scara.copy(), ZeroTorque(), hold(Q_MID), duration=0.01, q0=q0, joint_limits=policy)
    with pytest.raises(sp.InvalidInputError, match=r"^reference\(0\)\.q: expected a configuration within"):
        simulate(scara.copy(), ZeroTorque(), hold(q0), duration=0.01)
    simulate(scara.copy(), ZeroTorque(), hold(q0), duration=0.01, joint_limits=JointLimits.IGNORE)


def test_a_kick_past_a_limit(scara):
    kick = [PositionKick(time=0.01, joint=2, delta=2.0)]  # q3: 1.5 rad + 2 rad > 3 rad
    ctc = ComputedTorqueController(scara)
    with pytest.raises(JointLimitError, match=r"^joint 'joint3' \(index 2\) left its upper limit at t = 0.01 s"):
        simulate(scara.copy(), ctc, hold(Q_MID), duration=0.05, kicks=kick, max_error=math.inf)
    res = simulate(
        scara.copy(),
        ctc,
        hold(Q_MID),
        duration=0.05,
        kicks=kick,
        max_error=math.inf,
        joint_limits=JointLimits.HARD_STOP,
    )
    assert res.q[10, 2] == 3.0


def test_the_policy_is_an_enum(scara):
    with pytest.raises(sp.InvalidInputError, match=r"^joint_limits: expected a JointLimits"):
        simulate(scara.copy(), ZeroTorque(), hold(Q_MID), duration=0.01, joint_limits="raise")


def test_joints_without_limits_are_skipped(example_robots):
    """Free-flyers and continuous joints have no position limit; a model without any has none."""
    solo = example_robots["solo12"].model
    stops = position_limits(solo)
    assert stops is None or all(solo.joints[solo.getJointId(j[2])].nq == 1 for j in stops.joints)
    assert stops is None or all(math.isinf(x) for x in stops.lower[:7])  # the free-flyer's q
