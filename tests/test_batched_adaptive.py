"""The batched adaptive TSM (ATSM) against the single-run controller and simulate, on both engines."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numerics import assert_engines_agree, circle_scenario

from scara_pin.batch.adaptive import BatchedAdaptiveSliding
from scara_pin.batch.control import batched_controller
from scara_pin.batch.simulate import BatchPlants, simulate_batch
from scara_pin.control.adaptive_sliding import AdaptiveTerminalSlidingController
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.controller import ReferencePoint
from scara_pin.control.terminal_sliding import PAPER_R
from scara_pin.exceptions import InvalidInputError
from scara_pin.model.parameters import Payload
from scara_pin.model.scara import load_real_scara
from scara_pin.model.scara_regressor import regressor, theta
from scara_pin.sim import metrics, random_plants, scara_plant, simulate
from scara_pin.study import eq15
from scara_pin.study.scenarios import make_controller

DURATION = 1.0  # long enough for θ̂ to move by up to ~50 % of θ0 on these plants
WINDOWS = {"transient": (0.0, 0.25), "late": (0.5, 1.0)}
# θ̂ integrates a thousand rounded updates: the engines agree with the controller to this
# relative error (measured on these plants: 2.2e-15 numpy, 4.1e-15 numba; 1.0e-13 numba on the
# fourth draw of random_plants(seed=7)), and exactly on the frozen Ia2, Ia3 (θ0 = 0, box {0})
THETA_RTOL = 1e-12


@pytest.fixture(scope="module")
def circle(scara):
    """The paper's circle (its CTC scenario's path, elbow and offset start) over DURATION."""
    return circle_scenario(scara, DURATION, "CTC")


@pytest.fixture(scope="module")
def study_atsm(scara, circle):
    """The study's ATSM: make_controller's, with its defaults (r = 1, ρ = 0, Γ = 1e4 diag(θ0²))."""
    ctrl = make_controller(scara, dataclasses.replace(circle[3], controller="ATSM"))
    assert type(ctrl) is AdaptiveTerminalSlidingController
    return ctrl


@pytest.fixture(scope="module")
def plants(scara):
    """Four plants: three ±35 % draws of every base parameter and the real SCARA (friction) + 0.5 kg."""
    out = [p for _, p in random_plants(scara, 3, seed=7)]
    out.append(scara_plant(load_real_scara(), payload=Payload(mass=0.5, offset=(0.0, 0.0, -0.05))))
    return out


@pytest.fixture(scope="module")
def single_runs(plants, study_atsm, circle):
    """simulate (Pinocchio) of each plant under the study's ATSM, with the controller's final θ̂."""
    table, q0, v0, _ = circle
    out = []
    for plant in plants:
        run = simulate(plant, study_atsm, table, duration=DURATION, q0=q0, v0=v0)
        out.append((run, study_atsm.theta_hat))
    return out


VARIANTS = (
    {},  # the study's defaults
    dict(r=PAPER_R, rho=0.05, boundary_layer=1.0),
    dict(rho=0.05, robust_columns=("M4", "Ia4"), alpha=3.0, k_linear=2.0),
    dict(gamma=5e-3, bound=0.05, epsilon=0.0),  # a narrow box that binds, the pure power
)


def _atsm(scara, **options) -> AdaptiveTerminalSlidingController:
    return AdaptiveTerminalSlidingController(scara, regressor=regressor, theta0=theta(scara.parameters), **options)


def test_batched_controller_builds_the_adaptive_law(scara, study_atsm) -> None:
    law = batched_controller(study_atsm)
    assert isinstance(law, BatchedAdaptiveSliding) and law.name == "ATSM"
    law.reset(3)
    assert law.theta_hat.shape == (11, 3)
    np.testing.assert_array_equal(law.theta_hat, np.repeat(study_atsm.theta0[:, None], 3, axis=1))


def test_ticks_equal_the_controller_plant_by_plant(scara) -> None:
    """Torque, s and θ̂ over 6 ticks of random states: B batched plants against B controllers."""
    rng = np.random.default_rng(11)
    b, ticks = 8, 6
    for options in VARIANTS:
        singles = [_atsm(scara, **options) for _ in range(b)]  # plant i's controller, its own θ̂
        law = batched_controller(singles[0])
        law.reset(b)
        for _ in range(ticks):
            q, v = rng.uniform(-1, 1, (4, b)), rng.uniform(-1, 1, (4, b))
            qd = q + rng.choice([-1.0, 1.0], (4, b)) * 10.0 ** rng.uniform(-6, -1, (4, b))  # in and out of ε
            vd, ad = rng.uniform(-1, 1, (4, b)), rng.uniform(-5, 5, (4, b))
            tau = law.torque(q, v, qd, vd, ad)
            for i, ctrl in enumerate(singles):
                point = ReferencePoint(q=qd[:, i].copy(), v=vd[:, i].copy(), a=ad[:, i].copy())
                ref = ctrl.compute(0.0, q[:, i].copy(), v[:, i].copy(), point)
                np.testing.assert_allclose(tau[:, i], ref, rtol=0, atol=1e-12 * max(1.0, np.abs(ref).max()))
                np.testing.assert_allclose(law.sliding_variable[:, i], ctrl.sliding_variable, rtol=0, atol=1e-12)
                np.testing.assert_allclose(law.theta_hat[:, i], ctrl.theta_hat, rtol=1e-13, atol=1e-16)
        theta0 = singles[0].theta0[:, None]
        assert np.abs(law.theta_hat - theta0).max() > 1e-6  # the update is exercised, not θ0 carried along
        if "bound" in options:  # the narrow box clips (beyond Ia2, Ia3, whose box is always {0})
            assert np.delete((law.theta_hat == law.lower) | (law.theta_hat == law.upper), [7, 8], axis=0).any()


def test_numpy_engine_trajectories_equal_simulate(scara, circle, plants, study_atsm, single_runs) -> None:
    table, q0, v0, _ = circle
    batch = simulate_batch(
        BatchPlants.from_robots(plants), study_atsm, table, duration=DURATION, nominal=scara, q0=q0, v0=v0,
        windows=WINDOWS, record=True,
    )  # fmt: skip
    assert batch.controller == "ATSM" and not batch.diverged.any()
    assert np.ptp(batch.q_ticks[-1], axis=0).max() > 1e-6  # four different trajectories
    assert np.ptp(batch.theta_hat, axis=0).max() > 1e-2  # and four different estimates
    for i, (run, hat) in enumerate(single_runs):
        np.testing.assert_allclose(batch.q_ticks[:, i], run.q, rtol=0, atol=1e-10)
        np.testing.assert_allclose(batch.v_final[i], run.v[-1], rtol=0, atol=1e-9)
        np.testing.assert_allclose(batch.theta_hat[i], hat, rtol=THETA_RTOL, atol=0)
        assert np.abs(hat - study_atsm.theta0).max() > 0.1  # θ̂ moved [kg·m²]: the adaptation mattered
        for name, window in WINDOWS.items():
            assert batch.continuous[name][i] == pytest.approx(metrics.stationary_error(run.fine, window), abs=1e-12)
            tick = metrics.stationary_error(run, window, signal="ticks")
            assert batch.ticks[name][i] == pytest.approx(tick, abs=1e-12)


def test_numba_engine_equals_simulate_and_the_numpy_engine(scara, circle, plants, study_atsm, single_runs) -> None:
    pytest.importorskip("numba")
    table, q0, v0, _ = circle
    batch = BatchPlants.from_robots(plants)
    options = dict(duration=DURATION, nominal=scara, q0=q0, v0=v0, windows=WINDOWS)
    fast = simulate_batch(batch, study_atsm, table, engine="numba", **options)
    slow = simulate_batch(batch, study_atsm, table, **options)
    assert fast.controller == "ATSM" and not fast.diverged.any()
    for i, (run, hat) in enumerate(single_runs):
        np.testing.assert_allclose(fast.q_final[i], run.q[-1], rtol=0, atol=1e-10)
        np.testing.assert_allclose(fast.v_final[i], run.v[-1], rtol=0, atol=1e-9)
        np.testing.assert_allclose(fast.theta_hat[i], hat, rtol=THETA_RTOL, atol=0)
        for name, window in WINDOWS.items():
            assert fast.continuous[name][i] == pytest.approx(metrics.stationary_error(run.fine, window), abs=1e-12)
    assert_engines_agree(fast, slow, WINDOWS)
    np.testing.assert_allclose(fast.theta_hat, slow.theta_hat, rtol=THETA_RTOL, atol=0)


def test_numba_variants_equal_the_numpy_engine(scara, circle, plants) -> None:
    """ρ > 0 around θ̂, robust columns, α and K_l, r = 9/11, a binding box: 0.1 s (r = 9/11 chatters)."""
    pytest.importorskip("numba")
    table, q0, v0, _ = circle
    batch = BatchPlants.from_robots(plants)
    options = dict(duration=0.1, nominal=scara, q0=q0, v0=v0, windows={"all": (0.0, 0.1)})
    for ctrl in (_atsm(scara, **options) for options in VARIANTS[1:]):
        fast = simulate_batch(batch, ctrl, table, engine="numba", **options)
        slow = simulate_batch(batch, ctrl, table, **options)
        assert not fast.diverged.any() and not slow.diverged.any()
        np.testing.assert_allclose(fast.q_final, slow.q_final, rtol=0, atol=1e-10)
        np.testing.assert_allclose(fast.continuous["all"], slow.continuous["all"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(fast.theta_hat, slow.theta_hat, rtol=THETA_RTOL, atol=0)
        run = simulate(plants[0], ctrl, table, duration=0.1, q0=q0, v0=v0)
        np.testing.assert_allclose(fast.q_final[0], run.q[-1], rtol=0, atol=1e-10)
        np.testing.assert_allclose(fast.theta_hat[0], ctrl.theta_hat, rtol=THETA_RTOL, atol=0)


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_divergence_is_per_plant(scara, circle, plants, study_atsm, engine) -> None:
    if engine == "numba":
        pytest.importorskip("numba")
    table, q0, v0, _ = circle
    good = BatchPlants.from_robots(plants[:2])
    bad = good.theta[:, :1].copy()
    bad[9] = bad[10] = 0.0  # no mass on joint 4: a non-finite state after one tick
    four = BatchPlants.from_arrays(np.hstack([good.theta[:, :1], bad, good.theta]).T)
    starts = np.stack([q0, q0, q0 + [0.0, 0.0, 0.2, 0.0], q0])  # plant 2 starts beyond max_error
    options = dict(duration=0.2, nominal=scara, v0=v0, windows={"all": (0.0, 0.2)}, max_error=0.1, engine=engine)
    out = simulate_batch(four, study_atsm, table, q0=starts, **options)
    ref = simulate_batch(good, study_atsm, table, q0=q0, **options)
    assert out.diverged.tolist() == [False, True, True, False]
    assert out.divergence_reason[1] == "non-finite plant state" and out.divergence_joint[1] == 3
    assert out.divergence_reason[2] == "joint error beyond max_error" and out.divergence_time[2] == 0.0
    assert np.isnan(out.theta_hat[1:3]).all() and np.isfinite(out.theta_hat[[0, 3]]).all()
    # the survivors: the same bits as a batch without the failed plants, θ̂ included
    np.testing.assert_array_equal(out.theta_hat[[0, 3]], ref.theta_hat)
    np.testing.assert_array_equal(out.q_final[[0, 3]], ref.q_final)
    np.testing.assert_array_equal(out.continuous["all"][[0, 3]], ref.continuous["all"])


def test_other_laws_carry_no_estimate(scara, circle, plants) -> None:
    table, q0, v0, _ = circle
    out = simulate_batch(
        BatchPlants.from_robots(plants[:1]), ComputedTorqueController(scara), table, duration=0.01, nominal=scara,
        q0=q0, v0=v0, windows={"all": (0.0, 0.01)},
    )  # fmt: skip
    assert out.theta_hat is None


def test_what_numba_does_not_run_is_named(scara, circle, plants) -> None:
    table, q0, v0, _ = circle
    batch = BatchPlants.from_robots(plants[:1])
    options = dict(duration=0.01, nominal=scara, q0=q0, v0=v0, windows={"all": (0.0, 0.01)})
    th0 = theta(scara.parameters)
    full = np.full((4, 4), 0.5) + np.eye(4)  # a non-diagonal K_l: the numpy engine runs it
    ctrl = AdaptiveTerminalSlidingController(scara, regressor=regressor, theta0=th0, k_linear=full)
    with pytest.raises(InvalidInputError) as info:
        simulate_batch(batch, ctrl, table, engine="numba", **options)
    assert info.value.argument == "engine"
    assert np.isfinite(simulate_batch(batch, ctrl, table, **options).theta_hat).all()
    with pytest.raises(InvalidInputError) as info:
        simulate_batch(batch, AdaptiveTerminalSlidingController(scara, regressor=regressor, theta0=th0), table,
                       engine="numba", record=True, **options)  # fmt: skip
    assert info.value.argument == "record"
    printed = AdaptiveTerminalSlidingController(
        scara, regressor=eq15.regressor_as_printed, theta0=eq15.theta_as_printed(scara.parameters)
    )
    with pytest.raises(InvalidInputError) as info:  # not the closed form's regressor: no batched form
        batched_controller(printed)
    assert info.value.argument == "controller"
