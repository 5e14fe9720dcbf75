"""Every knob of simulate is bounded, and a run beyond a bound is refused before it starts (issue 25, item 4).

``substeps=10**7`` on a one-tick run hung (over a minute), ``delay_ticks=10**9`` raised
SystemError from ``deque``, ``meta=5`` raised TypeError, and a meta holding NaN, an object or a
set was accepted and failed only when the result was saved. Each is now refused at once, by
name, with the bound in the message; the bounds are constants of scara_pin.sim.simulator.
"""

from __future__ import annotations

import math
import time
import tracemalloc

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scara_pin.batch import simulate as batch_simulate
from scara_pin.batch.simulate import BatchPlants, simulate_batch
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.controller import ReferencePoint
from scara_pin.control.references import hold
from scara_pin.exceptions import InvalidInputError, RunLimitError
from scara_pin.model.dynamics import gravity
from scara_pin.sim import simulator
from scara_pin.sim.dense import MAX_FINE_SAMPLES
from scara_pin.sim.elastic import simulate_elastic
from scara_pin.sim.plants import random_plants
from scara_pin.sim.results import SimulationResult
from scara_pin.sim.simulator import MAX_OUTPUT_BYTES, MAX_SUBSTEPS, MAX_TICKS, MAX_WORK, output_bytes, simulate

Q0 = np.array([0.2, 1.5, 1.5, 0.0])


class Spy:
    """A controller that records whether the run started (reset) and holds gravity."""

    name = "spy"

    def __init__(self, robot):
        self.robot = robot
        self.calls = 0

    def reset(self):
        self.calls += 1

    def compute(self, t, q, v, reference: ReferencePoint):
        return gravity(self.robot, q)


@pytest.fixture
def run(scara):
    """simulate on the SCARA at rest, returning (result or error, whether the run started, seconds)."""

    def go(**kw):
        spy = Spy(scara)
        kw = {"duration": 1e-3, "q0": Q0, "v0": np.zeros(4), **kw}
        start = time.perf_counter()
        try:
            out = simulate(scara, spy, hold(Q0), **kw)
        except InvalidInputError as exc:
            out = exc
        return out, spy.calls > 0, time.perf_counter() - start

    return go


# --- the cases ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kw", "argument", "words"),
    [
        (dict(substeps=10**7), "substeps", f"substeps at most {MAX_SUBSTEPS}, got 10000000"),
        (dict(delay_ticks=10**9, duration=0.01), "delay_ticks", "delay ticks at most 10, got 1000000000"),
        (dict(duration=1e5), "duration", f"ticks at most {MAX_TICKS}, got 100000.0 (ticks 100000000;"),
        (dict(duration=1e4, substeps=10), "duration, substeps", f"work at most {MAX_WORK}"),
        (
            dict(duration=50.0, substeps=1000, output_rate=1e4),
            "output_rate",
            f"output bytes at most {MAX_OUTPUT_BYTES}",
        ),
        (dict(meta=5), "meta", "a mapping (dict)"),
        (dict(meta={"a": math.nan}), "meta['a']", "a finite number"),
        (dict(meta={"a": object()}), "meta['a']", "(a object)"),
        (dict(meta={"a": {1, 2}}), "meta['a']", "(a set)"),
        (dict(meta={"a": [np.float32(1)]}), "meta['a'][0]", "(a float32)"),
    ],
    ids=[
        "substeps",
        "delay",
        "ticks",
        "work",
        "output-rate",
        "meta-int",
        "meta-nan",
        "meta-object",
        "meta-set",
        "meta-f32",
    ],
)
def test_a_run_beyond_a_bound_is_refused_at_once_by_name(run, kw, argument, words):
    out, started, seconds = run(**kw)
    assert isinstance(out, InvalidInputError), out
    assert out.argument == argument and words in str(out), str(out)
    assert not started and seconds < 1.0  # refused before the controller was reset, and at once
    if isinstance(out, RunLimitError):
        assert out.count > out.limit and f"at most {out.limit}, got" in str(out)


def test_the_bounds_themselves_are_allowed(run):
    """At each bound the run goes: MAX_SUBSTEPS substeps, a delay of the whole run."""
    res, started, _ = run(substeps=MAX_SUBSTEPS, output_rate=None)
    assert started and res.substeps == MAX_SUBSTEPS and np.allclose(res.q, Q0, atol=1e-9)
    res, _, _ = run(delay_ticks=10, duration=0.01)
    assert res.meta["delay_ticks"] == 10
    res, _, _ = run(meta={"a": [1.5, None, {"b": "c"}], "n": 3}, duration=2e-3)
    assert res.meta["a"] == [1.5, None, {"b": "c"}] and res.meta["n"] == 3


# --- the bounds as properties, with small bounds so that the runs are quick ------------------------


@settings(max_examples=25, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])  # fmt: skip # noqa: E501
@given(ticks=st.integers(1, 12), substeps=st.integers(1, 6))
def test_work_is_refused_exactly_above_its_bound(run, monkeypatch, ticks, substeps):
    monkeypatch.setattr(simulator, "MAX_WORK", 100)
    out, started, _ = run(duration=ticks * 1e-3, substeps=substeps, output_rate=None)
    work = ticks * substeps * 4
    assert started == (work <= 100)
    if work > 100:
        assert isinstance(out, RunLimitError) and (out.quantity, out.count, out.limit) == ("work", work, 100)


@settings(max_examples=25, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])  # fmt: skip # noqa: E501
@given(ticks=st.integers(1, 20), m=st.sampled_from([None, 1, 4, 10]), substeps=st.integers(1, 4), bound=st.integers(2_000, 40_000))  # fmt: skip # noqa: E501
def test_output_memory_is_refused_exactly_above_its_bound(run, monkeypatch, ticks, m, substeps, bound):
    monkeypatch.setattr(simulator, "MAX_OUTPUT_BYTES", bound)
    rate = None if m is None else m * 1e3
    out, started, _ = run(duration=ticks * 1e-3, substeps=substeps, output_rate=rate)
    need = output_bytes(ticks, 4, 4, substeps, m)
    assert started == (need <= bound), out
    if need > bound:
        ticks_fit = output_bytes(ticks, 4, 4, substeps, None) <= bound
        assert out.argument == ("output_rate" if m is not None and ticks_fit else "duration")
        assert (out.quantity, out.count, out.limit) == ("output bytes", need, bound)


def test_auto_output_records_the_ticks_only_rather_than_exceed_the_memory_bound(run, monkeypatch):
    ticks_only = output_bytes(20, 4, 4, 2, None)
    monkeypatch.setattr(simulator, "MAX_OUTPUT_BYTES", ticks_only)
    res, started, _ = run(duration=0.02)
    assert started and res.fine is None and "beyond" in res.meta["fine"]
    monkeypatch.setattr(simulator, "MAX_OUTPUT_BYTES", output_bytes(20, 4, 4, 2, 10))
    assert run(duration=0.02)[0].fine is not None


def test_output_bytes_counts_the_records_and_bounds_the_peak(scara):
    """The estimate holds the result's arrays; the run's peak is within 3 times it (tracemalloc)."""
    kw = dict(duration=0.2, q0=Q0, v0=np.zeros(4), substeps=4)
    simulate(scara, Spy(scara), hold(Q0), **kw)  # warm (imports, caches)
    tracemalloc.start()
    try:
        res = simulate(scara, Spy(scara), hold(Q0), **kw)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()

    def held(r: SimulationResult) -> int:
        return sum(getattr(r, n).nbytes for n in ("t", "q", "v", "tau", "q_ref", "v_ref", "a_ref", "x", "x_ref"))

    estimate = output_bytes(200, 4, 4, 4, 10)
    assert held(res) + held(res.fine) <= estimate <= 3 * (held(res) + held(res.fine))
    assert peak <= 3 * estimate


# --- the friends: simulate_elastic ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kw", "argument", "words"),
    [
        (dict(fine=10**6), "fine", f"substeps at most {MAX_SUBSTEPS}"),
        (dict(duration=1e5), "duration", f"ticks at most {MAX_TICKS}"),
        (dict(duration=1e4, fine=100), "duration, fine", f"work at most {MAX_WORK}"),
    ],
)
def test_simulate_elastic_has_simulate_s_bounds(scara, kw, argument, words):
    spy = Spy(scara)
    start = time.perf_counter()
    with pytest.raises(RunLimitError) as info:
        simulate_elastic(scara, spy, hold(Q0), q0=Q0, **{"duration": 1e-3, **kw})
    assert info.value.argument == argument and words in str(info.value)
    assert spy.calls == 0 and time.perf_counter() - start < 1.0


def test_every_bound_is_stated_in_the_docstrings():
    for name in ("MAX_TICKS", "MAX_SUBSTEPS", "MAX_WORK", "MAX_OUTPUT_BYTES"):
        assert f":data:`{name}`" in simulator.__doc__ and name in simulate.__doc__ + simulator.__doc__


# --- the batch engine's knobs (scara_pin.batch.simulate) --------------------------------------------


@pytest.fixture(scope="module")
def batch_case(scara):
    """Three random plants, CTC, a hold: what simulate_batch takes."""
    plants = BatchPlants.from_robots([p for _, p in random_plants(scara, 3, seed=2)])
    return plants, ComputedTorqueController(scara), hold(Q0)


def _batch(scara, batch_case, **kw):
    """20 ticks of the hold on the three plants (the numpy engine), with ``kw``."""
    plants, ctrl, ref = batch_case
    return simulate_batch(plants, ctrl, ref, duration=0.02, nominal=scara, q0=Q0, windows={"all": (0.0, 0.02)}, **kw)


@pytest.mark.parametrize(
    ("change", "argument", "quantity"),
    [
        (dict(substeps=MAX_SUBSTEPS + 1), "substeps", "substeps"),
        (dict(fine_points=10**7), "fine_points", "fine points"),
    ],
)
def test_the_batch_refuses_substeps_and_fine_points_beyond_their_bounds(scara, batch_case, change, argument, quantity):
    start = time.perf_counter()
    with pytest.raises(RunLimitError) as info:
        _batch(scara, batch_case, **change)
    assert (info.value.argument, info.value.quantity) == (argument, quantity)
    assert time.perf_counter() - start < 1.0, "refused before it ran"


@settings(max_examples=20, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])  # fmt: skip # noqa: E501
@given(substeps=st.integers(1, 4), bound=st.integers(100, 300))
def test_the_batch_work_is_refused_exactly_above_its_bound(scara, batch_case, monkeypatch, substeps, bound):
    monkeypatch.setattr(batch_simulate, "MAX_BATCH_WORK", bound)
    work = 3 * 20 * substeps  # 3 plants, 20 ticks
    if work <= bound:
        assert not _batch(scara, batch_case, substeps=substeps).diverged.any()
        return
    with pytest.raises(RunLimitError) as info:
        _batch(scara, batch_case, substeps=substeps)
    assert (info.value.quantity, info.value.count, info.value.limit) == ("work", work, bound)
    assert info.value.argument == "plants, duration, substeps"


@settings(max_examples=20, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])  # fmt: skip # noqa: E501
@given(m=st.sampled_from([1, 4, 10]), torque=st.booleans(), record=st.booleans(), slack=st.integers(-1, 1))
def test_the_batch_memory_is_refused_exactly_above_its_bound(scara, batch_case, monkeypatch, m, torque, record, slack):
    need = batch_simulate.batch_bytes(3, 20, m, (False, torque, record))
    monkeypatch.setattr(batch_simulate, "MAX_BATCH_BYTES", need + slack)
    kw = dict(fine_points=m, record=record, torque_from=0.0 if torque else None)
    if slack >= 0:
        out = _batch(scara, batch_case, **kw)
        assert not out.diverged.any()
        if record:  # what batch_bytes counts for the record is what the result holds
            assert out.q_ticks.nbytes == 8 * 4 * 21 * 3
        return
    with pytest.raises(RunLimitError) as info:
        _batch(scara, batch_case, **kw)
    assert (info.value.quantity, info.value.count, info.value.limit) == ("bytes", need, need - 1)


def test_a_studys_chunk_is_well_inside_the_batch_bounds():
    """The study's default chunk (250 plants, 3 s at 1 ms, 2 substeps, 10 fine points, noise and torques kept)."""
    assert 250 * 3000 * 2 < batch_simulate.MAX_BATCH_WORK / 1000
    assert batch_simulate.batch_bytes(250, 3000, 10, (True, True, False)) < batch_simulate.MAX_BATCH_BYTES / 40


def test_more_fine_samples_than_their_bound_is_a_run_limit(run):
    """dense.MAX_FINE_SAMPLES is a resource bound like the others: RunLimitError naming output_rate."""
    out, started, _ = run(duration=10.0, output_rate=1e7)  # 10,000 ticks × 10,000 fine points
    assert not started and isinstance(out, RunLimitError)
    asked = (out.argument, out.quantity, out.count, out.limit)
    assert asked == ("output_rate", "fine samples", 10**8 + 1, MAX_FINE_SAMPLES)
