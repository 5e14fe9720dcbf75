"""The batched implicit TSM (ITSM) against the single-run controller and ``simulate``, on both engines."""

from __future__ import annotations

import dataclasses
import importlib.util

import numpy as np
import pytest
from numerics import circle_scenario

from scara_pin.batch import dynamics as bd
from scara_pin.batch import numba_engine
from scara_pin.batch.control import batched_controller
from scara_pin.batch.implicit import BatchedImplicitSliding
from scara_pin.batch.simulate import BatchPlants, simulate_batch
from scara_pin.control.implicit_sliding import ImplicitTerminalSlidingController
from scara_pin.control.laws import implicit
from scara_pin.exceptions import ImplicitSolverError, InvalidInputError
from scara_pin.model.parameters import Payload
from scara_pin.model.scara import load_real_scara
from scara_pin.model.scara_regressor import regressor, theta
from scara_pin.sim import metrics, random_plants, scara_plant, simulate
from scara_pin.study.scenarios import make_controller

DURATION = 0.5  # long enough to matter: the transient and the start of tracking on the circle
WINDOWS = {"transient": (0.0, 0.25), "late": (0.25, 0.5)}
NAMES = ("ITSM", "ITSM-tuned")


@pytest.fixture(scope="module")
def circle(scara):
    """The paper's circle over DURATION, its offset initial state, and the scenario."""
    return circle_scenario(scara, DURATION, "ITSM")


@pytest.fixture(scope="module")
def plants(scara):
    """Three ±35 % draws (joint 4's mass as nominal: it stays on its reference, Y_c's row 4 is zero
    in ITSM-tuned) and the real SCARA with friction and a 0.5 kg payload (joint 4 moves)."""
    out = [p for _, p in random_plants(scara, 3, seed=7)]
    out.append(scara_plant(load_real_scara(), payload=Payload(mass=0.5, offset=(0.0, 0.0, -0.05))))
    return out


@pytest.fixture(scope="module")
def controllers(scara, circle):
    sc = circle[3]
    return {name: make_controller(scara, dataclasses.replace(sc, controller=name)) for name in NAMES}


@pytest.fixture(scope="module")
def single_runs(circle, plants, controllers):
    """simulate (Pinocchio, the single-run controller) of every plant under each controller."""
    table, q0, v0, _ = circle
    return {
        name: [simulate(p, ctrl, table, duration=DURATION, q0=q0, v0=v0) for p in plants]
        for name, ctrl in controllers.items()
    }


def _options(scara, circle) -> dict:
    _, q0, v0, _ = circle
    return dict(duration=DURATION, nominal=scara, q0=q0, v0=v0, windows=WINDOWS)


def _check_metrics(batch, runs) -> None:
    for i, run in enumerate(runs):
        for name, window in WINDOWS.items():
            cont = metrics.stationary_error(run.fine, window)
            tick = metrics.stationary_error(run, window, signal="ticks")
            assert batch.continuous[name][i] == pytest.approx(cont, rel=0, abs=1e-12)
            assert batch.ticks[name][i] == pytest.approx(tick, rel=0, abs=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_numpy_engine_trajectories_equal_simulate(scara, circle, plants, controllers, single_runs, name) -> None:
    table = circle[0]
    batch = simulate_batch(BatchPlants.from_robots(plants), controllers[name], table, record=True,
                           **_options(scara, circle))  # fmt: skip
    assert not batch.diverged.any()
    assert batch.controller == name
    assert np.ptp(batch.q_ticks[-1], axis=0).max() > 1e-7  # the plants differ
    assert np.abs(batch.q_ticks[-1, 3, 3] - table.q[-1][3]) > 1e-6  # the payload plant's joint 4 moves
    for i, run in enumerate(single_runs[name]):
        np.testing.assert_allclose(batch.q_ticks[:, i], run.q, rtol=0, atol=1e-10)
        np.testing.assert_allclose(batch.v_final[i], run.v[-1], rtol=0, atol=1e-9)
    _check_metrics(batch, single_runs[name])


@pytest.mark.parametrize("name", NAMES)
def test_numba_engine_equals_simulate_and_the_numpy_engine(scara, circle, plants, controllers, single_runs, name):
    pytest.importorskip("numba")
    table = circle[0]
    batch = BatchPlants.from_robots(plants)
    fast = simulate_batch(batch, controllers[name], table, engine="numba", **_options(scara, circle))
    slow = simulate_batch(batch, controllers[name], table, **_options(scara, circle))
    assert not fast.diverged.any()
    for i, run in enumerate(single_runs[name]):
        np.testing.assert_allclose(fast.q_final[i], run.q[-1], rtol=0, atol=1e-10)
        np.testing.assert_allclose(fast.v_final[i], run.v[-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.q_final, slow.q_final, rtol=0, atol=1e-10)
    np.testing.assert_allclose(fast.max_joint_error, slow.max_joint_error, rtol=0, atol=1e-12)
    _check_metrics(fast, single_runs[name])


def _variants(scara) -> list[ImplicitTerminalSlidingController]:
    th0 = theta(scara.parameters)
    kw = dict(regressor=regressor, theta0=th0)
    return [
        ImplicitTerminalSlidingController(scara, **kw),
        ImplicitTerminalSlidingController(
            scara,
            k=[1000.0, 500.0, 200.0, 1000.0],
            lam=120.0,
            robust_columns=("ZZ1R", "ZZ2R", "ZZ3R", "MX2R", "Ia4"),
            **kw,
        ),  # fmt: skip
        ImplicitTerminalSlidingController(scara, alpha=3.0, k_linear=[2.0, 1.0, 1.0, 2.0], rho=0.5, **kw),
        ImplicitTerminalSlidingController(scara, p=1.0, r=1.0, rho=0.0),  # no regressor: the nominal model
    ]


def _states(seed: int, b: int) -> tuple[np.ndarray, ...]:
    """Measured states and references: errors inside and outside the ε band, one plant exactly on
    its reference (s = 0), one with joint 4 on its reference at rest (Y_c's row 4 can be zero)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1, 1, (4, b))
    v = rng.uniform(-1, 1, (4, b))
    qd = q + rng.choice([-1.0, 1.0], (4, b)) * 10.0 ** rng.uniform(-7, -1, (4, b))
    vd = v + rng.choice([-1.0, 1.0], (4, b)) * 10.0 ** rng.uniform(-7, 0, (4, b))
    ad = rng.uniform(-5, 5, (4, b))
    qd[:, 0], vd[:, 0] = q[:, 0], v[:, 0]
    qd[3, 1], vd[3, 1], v[3, 1], ad[3, 1] = q[3, 1], 0.0, 0.0, 0.0
    return q, v, qd, vd, ad


def _single(ctrl, q, v, qd, vd, ad, i) -> np.ndarray:
    point = type("R", (), {})()
    point.q, point.v, point.a = qd[:, i].copy(), vd[:, i].copy(), ad[:, i].copy()
    ctrl.reset()  # a fresh step (no warm start from the last call's σ), as each plant's first tick
    return ctrl.compute(0.0, q[:, i].copy(), v[:, i].copy(), point)


def test_single_ticks_equal_the_controller_numpy_and_numba(scara) -> None:
    """τ = Y θ0 + M̂ (σ − s)/T from identical states: σ to the solver's tolerance, then × M̂/T."""
    b = 24
    q, v, qd, vd, ad = _states(8, b)
    for ctrl in _variants(scara):
        law = batched_controller(ctrl)
        assert isinstance(law, BatchedImplicitSliding)
        law.reset(b)
        tau = law.torque(q, v, qd, vd, ad)
        assert not law.unconverged.any()
        s, v_r, a_r = law.references(q, v, qd, vd, ad)
        params = numba_engine.implicit_parameters(law)
        mm = bd.mass_matrix(q, law.theta_model)
        y = bd.batch_regressor(q, v, v_r, a_r)
        y0 = np.einsum("ikb,kb->ib", y, np.broadcast_to(law.theta0, (11, b)))
        for i in range(b):
            ref = _single(ctrl, q, v, qd, vd, ad, i)
            scale = max(1.0, np.abs(ref).max())
            np.testing.assert_allclose(tau[:, i], ref, rtol=0, atol=1e-9 * scale)
            np.testing.assert_allclose(law.predicted[:, i], ctrl.predicted, rtol=0, atol=1e-12)
            # the compiled step as the kernel's C function calls it: M̂ from its entries, the kernel's parameters
            out = y0[:, i].copy()
            e = [float(np.broadcast_to(x, (b,))[i]) for x in mm]
            m4 = np.array([[e[0], e[1], e[2], 0], [e[1], e[3], e[4], 0], [e[2], e[4], e[5], 0], [0, 0, 0, e[6]]])
            ok, *_ = implicit.implicit_torque(m4, s[:, i].copy(), y[:, :, i].copy(), params[1:], out,
                                              implicit.workspace(4, 11), 4, 11)  # fmt: skip
            assert ok
            np.testing.assert_allclose(out, ref, rtol=0, atol=1e-9 * scale)


def test_a_step_that_does_not_converge_is_that_plants_divergence(scara, circle) -> None:
    """A one-iteration budget: the plant started on its reference stays on the sliding set (σ = 0 in
    closed form, no iteration), the one started off it needs Newton and fails at t = 0."""
    table, q0, v0, _ = circle
    ctrl = ImplicitTerminalSlidingController(scara, regressor=regressor, theta0=theta(scara.parameters),
                                             max_iterations=1)  # fmt: skip
    good = BatchPlants.from_robots([scara.copy(name="plant")])
    two = BatchPlants.from_arrays(np.hstack([good.theta, good.theta]).T)
    starts = np.stack([table.q[0], q0])
    velocities = np.stack([table.v[0], v0])
    options = dict(duration=0.1, nominal=scara, windows={"all": (0.0, 0.1)})
    engines = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") is not None else [])
    alone = simulate_batch(good, ctrl, table, q0=table.q[0], v0=table.v[0], **options)
    assert not alone.diverged.any()
    for engine in engines:
        out = simulate_batch(two, ctrl, table, q0=starts, v0=velocities, engine=engine, **options)
        assert out.diverged.tolist() == [False, True]
        assert out.divergence_reason[1] == "implicit step did not converge"
        assert out.divergence_time[1] == 0.0 and out.divergence_joint[1] == -1
        assert np.isnan(out.continuous["all"][1]) and np.isnan(out.q_final[1]).all()
        np.testing.assert_allclose(out.q_final[0], alone.q_final[0], rtol=0, atol=1e-12)
    with pytest.raises(ImplicitSolverError):  # the single-run controller raises there
        simulate(scara.copy(name="plant"), ctrl, table, duration=0.1, q0=q0, v0=v0)


def test_check_law_and_the_batched_form_are_checked(scara) -> None:
    law = batched_controller(_variants(scara)[2])  # K_l and α: numba runs every ITSM variant
    numba_engine.check_law(law, False)
    with pytest.raises(InvalidInputError) as info:
        numba_engine.check_law(law, True)
    assert info.value.argument == "record"
    with pytest.raises(InvalidInputError) as info:
        numba_engine.check_law(object(), False)
    assert info.value.argument == "engine"
    other = ImplicitTerminalSlidingController(scara, regressor=lambda *a: np.zeros((4, 11)), theta0=np.ones(11))
    with pytest.raises(InvalidInputError) as info:
        batched_controller(other)
    assert info.value.argument == "controller"
