"""The batched simulator's measurement noise, torque limits, settling times and torque record against ``simulate``."""

from __future__ import annotations

import numpy as np
import pytest
from numerics import paper_circle

from scara_pin.batch.simulate import BatchNoise, BatchPlants, simulate_batch
from scara_pin.control.adaptive_sliding import AdaptiveTerminalSlidingController
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.exceptions import InvalidInputError
from scara_pin.model.scara_regressor import regressor, theta
from scara_pin.sim import MeasurementNoise, metrics, random_plants, simulate

DURATION = 0.3
WINDOWS = {"transient": (0.0, 0.25)}
ENGINES = ["numpy", pytest.param("numba", marks=pytest.mark.filterwarnings("ignore::DeprecationWarning"))]


@pytest.fixture(scope="module")
def circle(scara):
    """The paper's circle over DURATION, tabulated, and its offset initial state."""
    return paper_circle(scara, DURATION)


@pytest.fixture(scope="module")
def plants(scara):
    """Three ±35 % plants."""
    return [p for _, p in random_plants(scara, 3, seed=11)]


def _controllers(scara):
    th0 = theta(scara.parameters)
    tsm = TerminalSlidingController(scara, regressor=regressor, theta0=th0)
    atsm = AdaptiveTerminalSlidingController(scara, regressor=regressor, theta0=th0)
    return {"CTC": ComputedTorqueController(scara), "TSM": tsm, "ATSM": atsm}


def _engine(engine: str) -> None:
    if engine == "numba":
        pytest.importorskip("numba")


def test_noise_samples_are_simulates_draws() -> None:
    noise = BatchNoise.from_std(1e-4, (1e-3, 2e-3, 3e-3, 4e-3), [5, 6])
    z = noise.samples(7)
    for b, seed in enumerate((5, 6)):
        gen = np.random.default_rng(seed)
        for k in range(7):
            np.testing.assert_array_equal(z[b, k, :4], 1e-4 * gen.standard_normal(4))
            np.testing.assert_array_equal(z[b, k, 4:], noise.v_std * gen.standard_normal(4))


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("law", ["CTC", "TSM", "ATSM"])
def test_noise_limits_and_torque_record_equal_simulate(scara, circle, plants, law, engine) -> None:
    _engine(engine)
    table, q0, v0 = circle
    ctrl = _controllers(scara)[law]
    seeds = [101, 202, 303]
    free = simulate(plants[0], ctrl, table, duration=DURATION, q0=q0, v0=v0)
    limit = 0.6 * np.abs(free.tau).max(axis=0)  # low enough that the transient saturates the arm,
    limit[3] = 1e3  # not the prismatic joint, which would drop
    noise = BatchNoise.from_std(2e-5, 1e-3, seeds)
    start = 0.1
    out = simulate_batch(
        BatchPlants.from_robots(plants), ctrl, table, duration=DURATION, nominal=scara, q0=q0, v0=v0, windows=WINDOWS,
        noise=noise, torque_limit=limit, torque_from=start, engine=engine,
    )  # fmt: skip
    assert not out.diverged.any()
    saturated = False
    for i, plant in enumerate(plants):
        run = simulate(
            plant, ctrl, table, duration=DURATION, q0=q0, v0=v0, torque_limit=limit,
            noise=MeasurementNoise(q_std=2e-5, v_std=1e-3, seed=seeds[i]),
        )  # fmt: skip
        np.testing.assert_allclose(out.q_final[i], run.q[-1], rtol=0, atol=1e-10)
        keep = run.t >= start - 1e-12
        np.testing.assert_allclose(out.tau_ticks[:, i], run.tau[keep], rtol=0, atol=1e-7)
        saturated |= bool(np.any(np.isclose(np.abs(run.tau), limit)))
    assert saturated, "the limits never bit: the test would not see a missing clip"
    assert np.all(np.abs(out.tau_ticks) <= limit)


@pytest.mark.parametrize("engine", ENGINES)
def test_settling_times_equal_simulates(scara, circle, plants, engine) -> None:
    _engine(engine)
    table, q0, v0 = circle
    ctrl = ComputedTorqueController(scara)
    found = set()
    for tol in (1e-3, 1e-4, 1e-9):
        out = simulate_batch(
            BatchPlants.from_robots(plants), ctrl, table, duration=DURATION, nominal=scara, q0=q0, v0=v0,
            windows=WINDOWS, settle_tolerance=tol, engine=engine,
        )  # fmt: skip
        for i, plant in enumerate(plants):
            run = simulate(plant, ctrl, table, duration=DURATION, q0=q0, v0=v0)
            expected = metrics.settling_time(run.fine, tol)
            assert out.settling_time[i] == expected
            found.add("never" if np.isinf(expected) else "settled")
    assert found == {"never", "settled"}


def test_a_diverged_plant_has_nan_settling_and_torques(scara, circle, plants) -> None:
    table, q0, v0 = circle
    starts = np.repeat(q0[None], len(plants), axis=0)
    starts[0, 0] += 0.1  # beyond max_error at once: plant 0 diverges at t = 0, the others run
    out = simulate_batch(
        BatchPlants.from_robots(plants), ComputedTorqueController(scara), table, duration=DURATION,
        nominal=scara, q0=starts, v0=v0, windows=WINDOWS, max_error=0.05, settle_tolerance=1e-4, torque_from=0.0,
    )  # fmt: skip
    assert out.diverged.tolist() == [True, False, False]
    assert np.all(np.isfinite(out.settling_time[1:])) and np.all(np.isfinite(out.tau_ticks[:, 1:]))
    assert np.all(np.isnan(out.settling_time[out.diverged]))
    assert np.all(np.isnan(out.tau_ticks[:, out.diverged]))


@pytest.mark.parametrize(
    ("change", "argument"),
    [
        ({"noise": "loud"}, "noise"),
        ({"noise": BatchNoise.from_std(0.0, 0.0, [1])}, "noise"),
        ({"torque_from": 5.0}, "torque_from"),
        ({"torque_from": float("nan")}, "torque_from"),
        ({"settle_tolerance": 0.0}, "settle_tolerance"),
        ({"settle_tolerance": float("inf")}, "settle_tolerance"),
        ({"torque_limit": [1.0, 1.0, -1.0, 1.0]}, "torque_limit"),
    ],
)
def test_bad_extras_are_named(scara, circle, plants, change, argument) -> None:
    table, q0, v0 = circle
    with pytest.raises(InvalidInputError) as info:
        simulate_batch(
            BatchPlants.from_robots(plants), ComputedTorqueController(scara), table, duration=DURATION,
            nominal=scara, windows=WINDOWS, **change,
        )  # fmt: skip
    assert info.value.argument == argument


@pytest.mark.parametrize(
    ("args", "argument"),
    [
        ((-1.0, 0.0, [1]), "q_std"),
        ((0.0, float("nan"), [1]), "v_std"),
        ((0.0, (1.0, 2.0), [1]), "v_std"),
        ((0.0, 0.0, []), "seeds"),
        ((0.0, 0.0, [1, -2]), "seeds[1]"),
        ((0.0, 0.0, [1.5]), "seeds[0]"),
    ],
)
def test_bad_noise_is_named(args, argument) -> None:
    with pytest.raises(InvalidInputError) as info:
        BatchNoise.from_std(*args)
    assert info.value.argument == argument


def test_a_kernel_cache_compiled_from_other_sources_is_flushed(tmp_path) -> None:
    pytest.importorskip("numba")
    from scara_pin.batch import numba_engine
    from scara_pin.control.laws import _jit as laws_jit

    class Cache:
        _cache_path = str(tmp_path)

    class Dispatcher:
        _cache = Cache()

    # every _numba_* function's index goes (numba checks a function against its own file only)
    engine = ["_numba_kernels.run-223.py311.nbi", "_numba_newton.solve-34.py311.nbi", "_numba_implicit_c.x-9.py311.nbi"]
    for name in [*engine, "other.f-1.py311.nbi", "_numba_kernels.run-223.py311.1.nbc"]:
        (tmp_path / name).write_text("")
    stamp = tmp_path / numba_engine._STAMP
    stamp.write_text("compiled from older sources\n")
    numba_engine.refresh_cache(Dispatcher)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [numba_engine._STAMP, "other.f-1.py311.nbi", "_numba_kernels.run-223.py311.1.nbc"]
    )
    assert stamp.read_text().strip() == numba_engine.sources_digest()
    laws_jit._refreshed.discard((str(tmp_path), numba_engine._STAMP))
    (tmp_path / engine[0]).write_text("")
    numba_engine.refresh_cache(Dispatcher)  # the same sources: the cache is kept
    assert (tmp_path / engine[0]).is_file()


def test_the_kernels_digest_follows_the_law_modules(monkeypatch, tmp_path) -> None:
    """The kernel inlines control.laws: editing a law file must flush the kernel's cache too."""
    from scara_pin.batch import numba_engine
    from scara_pin.control.laws import _jit as laws_jit

    base = numba_engine.sources_digest()
    copies = []
    for path in laws_jit.sources():
        copy = tmp_path / path.name
        copy.write_bytes(path.read_bytes())
        copies.append(copy)
    assert {p.name for p in copies} >= {"tsm.py", "ctc.py", "atsm.py", "implicit.py", "_newton.py"}
    monkeypatch.setattr(laws_jit, "sources", lambda: copies)
    assert numba_engine.sources_digest() == base
    copies[-1].write_text(copies[-1].read_text() + "\n# an edit\n")
    assert numba_engine.sources_digest() != base
