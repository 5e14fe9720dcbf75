"""The batched simulator against the single-run one: kernels, trajectories, metrics, divergence, inputs."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numerics import assert_engines_agree, paper_circle

from scara_pin.batch import dynamics as bd
from scara_pin.batch.control import BatchedTerminalSliding, batched_controller
from scara_pin.batch.simulate import BatchPlants, simulate_batch
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.exceptions import InvalidInputError
from scara_pin.model.parameters import Payload
from scara_pin.model.scara import load_real_scara
from scara_pin.model.scara_regressor import regressor, theta
from scara_pin.sim import metrics, random_plants, scara_plant, simulate

DURATION = 0.3
WINDOWS = {"transient": (0.0, 0.25), "late": (0.1, 0.3), "point": (0.2, 0.2)}


@pytest.fixture(scope="module")
def circle(scara):
    """The paper's circle: its tabulated reference over DURATION and its (offset) initial state."""
    return paper_circle(scara, DURATION)


@pytest.fixture(scope="module")
def plants(scara):
    """Four plants: three random ±35 % draws and the real SCARA (friction) with a 0.5 kg payload."""
    out = [p for _, p in random_plants(scara, 3, seed=7)]
    out.append(scara_plant(load_real_scara(), payload=Payload(mass=0.5, offset=(0.0, 0.0, -0.05))))
    return out


def _states(rng: np.random.Generator, b: int) -> tuple[np.ndarray, ...]:
    return tuple(rng.uniform(-2, 2, (4, b)) for _ in range(4))


def test_kernels_equal_the_scalar_regressor_term_by_term(scara) -> None:
    rng = np.random.default_rng(3)
    b = 16
    q, v, vr, ar = _states(rng, b)
    th = theta(scara.parameters)[:, None] * rng.uniform(0.6, 1.4, (11, b))
    y = bd.batch_regressor(q, v, vr, ar)
    m = bd.mass_matrix(q, th)
    h = bd.bias(q, v, th)
    zero = np.zeros(4)
    for i in range(b):
        qi, vi, ti = q[:, i], v[:, i], th[:, i]
        np.testing.assert_allclose(y[:, :, i], regressor(qi, vi, vr[:, i], ar[:, i]), rtol=0, atol=1e-12)
        g = regressor(qi, zero, zero, zero) @ ti
        cols = np.column_stack([regressor(qi, zero, zero, np.eye(4)[j]) @ ti - g for j in range(4)])
        mi = np.array([[m[0][i], m[1][i], m[2][i], 0], [m[1][i], m[3][i], m[4][i], 0]])
        mi = np.vstack([mi, [[m[2][i], m[4][i], m[5][i], 0], [0, 0, 0, m[6][i]]]])
        np.testing.assert_allclose(mi, cols, rtol=0, atol=1e-12)
        np.testing.assert_allclose(h[:, i], regressor(qi, vi, vi, zero) @ ti, rtol=0, atol=1e-12)
    tau = bd.inverse_dynamics(q, v, ar, th)
    np.testing.assert_allclose(bd.forward_dynamics(q, v, tau, th), ar, rtol=0, atol=1e-11)


def test_forward_dynamics_equal_pinocchio_aba(plants) -> None:
    rng = np.random.default_rng(4)
    q, v, tau, _ = _states(rng, 8)
    for plant in plants:
        th = theta(plant.parameters)[:, None]
        qdd = bd.forward_dynamics(q, v, tau, th)
        for i in range(q.shape[1]):
            ref = pin.aba(plant.model, plant.data, q[:, i], v[:, i], tau[:, i])
            np.testing.assert_allclose(qdd[:, i], ref, rtol=1e-12, atol=1e-11)


def test_batched_ctc_equals_simulate_trajectories_and_metrics(scara, circle, plants) -> None:
    table, q0, v0 = circle
    ctrl = ComputedTorqueController(scara)
    batch = simulate_batch(
        BatchPlants.from_robots(plants), ctrl, table, duration=DURATION, nominal=scara, q0=q0, v0=v0,
        windows=WINDOWS, record=True,
    )  # fmt: skip
    assert not batch.diverged.any()
    spread = np.ptp(batch.q_ticks[-1], axis=0)
    assert spread.max() > 1e-6  # the plants differ: the comparison is not of one trajectory four times
    for i, plant in enumerate(plants):
        run = simulate(plant, ctrl, table, duration=DURATION, q0=q0, v0=v0)
        np.testing.assert_allclose(batch.q_ticks[:, i], run.q, rtol=0, atol=1e-10)
        np.testing.assert_allclose(batch.q_final[i], run.q[-1], rtol=0, atol=1e-10)
        for name, window in WINDOWS.items():
            cont = metrics.stationary_error(run.fine, window)
            tick = metrics.stationary_error(run, window, signal="ticks")
            assert batch.continuous[name][i] == pytest.approx(cont, rel=0, abs=1e-12)
            assert batch.ticks[name][i] == pytest.approx(tick, rel=0, abs=1e-12)
            assert batch.continuous[name][i] >= batch.ticks[name][i]
        joint = np.abs(run.fine.joint_error).max(axis=0)
        np.testing.assert_allclose(batch.max_joint_error[i], joint, rtol=0, atol=1e-12)


def _tsm_variants(scara) -> list[TerminalSlidingController]:
    th0 = theta(scara.parameters)
    return [
        TerminalSlidingController(scara, regressor=regressor, theta0=th0),
        TerminalSlidingController(scara, regressor=regressor, theta0=th0, robust_columns=("M4", "Ia4")),
        TerminalSlidingController(scara, regressor=regressor, theta0=th0, boundary_layer=5.0, alpha=3.0, k_linear=2.0),
        TerminalSlidingController(scara, p=1.0, r=1.0, rho=0.0),
        TerminalSlidingController(scara, regressor=regressor, theta0=th0, epsilon=0.0),
    ]


def test_batched_tsm_single_tick_equals_the_controller(scara) -> None:
    rng = np.random.default_rng(5)
    b = 32
    q = rng.uniform(-1, 1, (4, b))
    v = rng.uniform(-1, 1, (4, b))
    # errors both inside and outside the ε band, and one joint exactly on the reference
    qd = q + rng.choice([-1.0, 1.0], (4, b)) * 10.0 ** rng.uniform(-6, -1, (4, b))
    qd[:, 0] = q[:, 0]
    vd, ad = rng.uniform(-1, 1, (4, b)), rng.uniform(-5, 5, (4, b))
    vd[:, 0] = v[:, 0]
    for ctrl in _tsm_variants(scara):
        law = batched_controller(ctrl)
        assert isinstance(law, BatchedTerminalSliding)
        law.reset(b)
        tau = law.torque(q, v, qd, vd, ad)
        for i in range(b):
            point = type("R", (), {})()
            point.q, point.v, point.a = qd[:, i].copy(), vd[:, i].copy(), ad[:, i].copy()
            ref = ctrl.compute(0.0, q[:, i].copy(), v[:, i].copy(), point)
            np.testing.assert_allclose(tau[:, i], ref, rtol=0, atol=1e-12 * max(1.0, np.abs(ref).max()))
            np.testing.assert_allclose(law.sliding_variable[:, i], ctrl.sliding_variable, rtol=0, atol=1e-12)


def test_one_diverging_plant_leaves_the_others_alone(scara, circle, plants) -> None:
    table, q0, v0 = circle
    ctrl = ComputedTorqueController(scara)
    good = BatchPlants.from_robots(plants[:2])
    bad_theta = good.theta[:, :1].copy()
    bad_theta[9] = bad_theta[10] = 0.0  # no mass on joint 4: q̈4 = τ/0, a non-finite state after one tick
    # plants 0 and 3 the good ones, 1 the massless joint 4, 2 starting beyond max_error on joint 2
    four = BatchPlants.from_arrays(np.hstack([good.theta[:, :1], bad_theta, good.theta]).T)
    starts = np.stack([q0, q0, q0 + [0.0, 0.0, 0.2, 0.0], q0])
    options = dict(duration=DURATION, nominal=scara, v0=v0, windows=WINDOWS, max_error=0.1)
    out = simulate_batch(four, ctrl, table, q0=starts, **options)
    ref = simulate_batch(good, ctrl, table, q0=q0, **options)
    assert out.diverged.tolist() == [False, True, True, False]
    assert out.divergence_reason[1] == "non-finite plant state" and out.divergence_joint[1] == 3
    assert out.divergence_time[1] == pytest.approx(table.dt)
    assert out.divergence_reason[2] == "joint error beyond max_error" and out.divergence_joint[2] == 2
    assert out.divergence_time[2] == 0.0
    assert np.isnan(out.continuous["late"][1:3]).all() and np.isnan(out.max_joint_error[1:3]).all()
    for name in WINDOWS:  # the survivors: the same bits as a batch without the failed plants
        np.testing.assert_array_equal(out.continuous[name][[0, 3]], ref.continuous[name])
        np.testing.assert_array_equal(out.ticks[name][[0, 3]], ref.ticks[name])
    np.testing.assert_array_equal(out.q_final[[0, 3]], ref.q_final)
    assert np.isnan(out.divergence_time[[0, 3]]).all() and (out.divergence_joint[[0, 3]] == -1).all()


@pytest.mark.parametrize(
    ("change", "argument"),
    [
        (dict(plants="plants"), "plants"),
        (dict(controller="ctc"), "controller"),
        (dict(nominal=None), "nominal"),
        (dict(q0=np.zeros(3)), "q0"),
        (dict(v0=np.full((2, 4), np.nan)), "v0"),
        (dict(duration=0.0105), "duration"),
        (dict(windows={"late": (1.0, 2.0)}), "windows['late']"),
        (dict(windows={"bad": (0.2, 0.1)}), "windows['bad']"),
        (dict(windows={}), "windows"),
        (dict(fine_points=0), "fine_points"),
        (dict(max_error=-1.0), "max_error"),
        (dict(substeps=0), "substeps"),
    ],
)
def test_bad_input_is_named(scara, circle, plants, change, argument) -> None:
    table, q0, v0 = circle
    args = dict(
        plants=BatchPlants.from_robots(plants[:2]), controller=ComputedTorqueController(scara), reference=table,
        duration=0.01, nominal=scara, q0=q0, v0=v0, windows={"all": (0.0, 0.01)},
    )  # fmt: skip
    args.update(change)
    with pytest.raises(InvalidInputError) as info:
        simulate_batch(args.pop("plants"), args.pop("controller"), args.pop("reference"), **args)
    assert info.value.argument == argument


def test_numba_engine_equals_simulate_and_the_numpy_engine(scara, circle, plants) -> None:
    pytest.importorskip("numba")
    table, q0, v0 = circle
    ctrl = ComputedTorqueController(scara)
    batch = BatchPlants.from_robots(plants)
    options = dict(duration=DURATION, nominal=scara, q0=q0, v0=v0, windows=WINDOWS)
    fast = simulate_batch(batch, ctrl, table, engine="numba", **options)
    slow = simulate_batch(batch, ctrl, table, **options)
    assert not fast.diverged.any()
    for i, plant in enumerate(plants):
        run = simulate(plant, ctrl, table, duration=DURATION, q0=q0, v0=v0)
        np.testing.assert_allclose(fast.q_final[i], run.q[-1], rtol=0, atol=1e-10)
        np.testing.assert_allclose(fast.v_final[i], run.v[-1], rtol=0, atol=1e-9)
        for name, window in WINDOWS.items():
            assert fast.continuous[name][i] == pytest.approx(metrics.stationary_error(run.fine, window), abs=1e-12)
    assert_engines_agree(fast, slow, WINDOWS)


def test_numba_engine_records_divergence_as_the_numpy_engine(scara, circle, plants) -> None:
    pytest.importorskip("numba")
    table, q0, v0 = circle
    good = BatchPlants.from_robots(plants[:2])
    bad = good.theta[:, :1].copy()
    bad[9] = bad[10] = 0.0
    four = BatchPlants.from_arrays(np.hstack([good.theta[:, :1], bad, good.theta]).T)
    starts = np.stack([q0, q0, q0 + [0.0, 0.0, 0.2, 0.0], q0])
    options = dict(duration=DURATION, nominal=scara, q0=starts, v0=v0, windows=WINDOWS, max_error=0.1)
    ctrl = ComputedTorqueController(scara)
    fast = simulate_batch(four, ctrl, table, engine="numba", **options)
    slow = simulate_batch(four, ctrl, table, **options)
    assert fast.diverged.tolist() == slow.diverged.tolist() == [False, True, True, False]
    assert fast.divergence_reason.tolist() == slow.divergence_reason.tolist()
    assert fast.divergence_joint.tolist() == slow.divergence_joint.tolist()
    np.testing.assert_array_equal(fast.divergence_time, slow.divergence_time)
    assert np.isnan(fast.q_final[1:3]).all() and np.isnan(fast.continuous["late"][1:3]).all()


def test_numba_tsm_equals_the_numpy_engine_and_simulate_over_a_short_run(scara, circle, plants) -> None:
    """Whole TSM runs diverge from each other through the limit cycle (1e-13 → 2e-6 rad in 1 s); 50 ms do not."""
    pytest.importorskip("numba")
    table, q0, v0 = circle
    batch = BatchPlants.from_robots(plants)
    options = dict(duration=0.05, nominal=scara, q0=q0, v0=v0, windows={"all": (0.0, 0.05)})
    for ctrl in _tsm_variants(scara)[:3]:
        fast = simulate_batch(batch, ctrl, table, engine="numba", **options)
        slow = simulate_batch(batch, ctrl, table, **options)
        assert not fast.diverged.any() and not slow.diverged.any()
        np.testing.assert_allclose(fast.q_final, slow.q_final, rtol=0, atol=1e-10)
        np.testing.assert_allclose(fast.continuous["all"], slow.continuous["all"], rtol=0, atol=1e-12)
        run = simulate(plants[0], ctrl, table, duration=0.05, q0=q0, v0=v0)
        np.testing.assert_allclose(fast.q_final[0], run.q[-1], rtol=0, atol=1e-10)


def test_engine_choices_are_checked(scara, circle, plants) -> None:
    table, q0, v0 = circle
    batch = BatchPlants.from_robots(plants[:1])
    options = dict(duration=0.01, nominal=scara, q0=q0, v0=v0, windows={"all": (0.0, 0.01)})
    ctc = ComputedTorqueController(scara)
    with pytest.raises(InvalidInputError) as info:
        simulate_batch(batch, ctc, table, engine="fortran", **options)
    assert info.value.argument == "engine"
    full_k = np.diag([100.0, 50.0, 20.0, 100.0]) + 1.0  # a non-diagonal K: the numpy engine only
    with pytest.raises(InvalidInputError) as info:
        simulate_batch(batch, TerminalSlidingController(scara, k=full_k, rho=0.0), table, engine="numba", **options)
    assert info.value.argument == "engine"
    with pytest.raises(InvalidInputError) as info:
        simulate_batch(batch, ctc, table, engine="numba", record=True, **options)
    assert info.value.argument == "record"


@pytest.mark.parametrize(
    "gains",
    [
        {"ki": 2e6},
        {"kp": np.diag([1.2e5, 1.4e5, 1.5e5, 1.2e5]) + 50.0, "kv": 300.0, "ki": np.diag([1e6, 2e6, 1e6, 5e5])},
    ],
    ids=["integral", "full-gains"],
)
def test_numba_runs_ctc_with_integral_action_and_full_gains_as_simulate(scara, circle, plants, gains) -> None:
    """The kernel runs CTC's one arithmetic (control.laws.ctc), integral state per plant included."""
    table, q0, v0 = circle
    ctrl = ComputedTorqueController(scara, **gains)
    batch = BatchPlants.from_robots(plants)
    fast = simulate_batch(
        batch, ctrl, table, duration=DURATION, nominal=scara, q0=q0, v0=v0, windows=WINDOWS, engine="numba"
    )
    slow = simulate_batch(batch, ctrl, table, duration=DURATION, nominal=scara, q0=q0, v0=v0, windows=WINDOWS)
    assert_engines_agree(fast, slow, WINDOWS)
    for i, plant in enumerate(plants):
        one = simulate(plant, ctrl, table, duration=DURATION, q0=q0, v0=v0)
        np.testing.assert_allclose(fast.q_final[i], one.q[-1], rtol=0, atol=1e-10)


def test_bad_plants_are_named(scara) -> None:
    th = theta(scara.parameters)
    with pytest.raises(InvalidInputError, match="theta"):
        BatchPlants.from_arrays(th)  # (11,), not (B, 11)
    with pytest.raises(InvalidInputError, match="coulomb"):
        BatchPlants.from_arrays(th[None], coulomb=-np.ones((1, 4)))
    with pytest.raises(InvalidInputError, match="viscous"):
        BatchPlants.from_arrays(th[None], viscous=np.ones((2, 4)))
    with pytest.raises(InvalidInputError, match="robots"):
        BatchPlants.from_robots(scara)
    with pytest.raises(InvalidInputError, match="controller"):
        batched_controller(TerminalSlidingController(scara, regressor=lambda *a: np.zeros((4, 11)), theta0=th))
