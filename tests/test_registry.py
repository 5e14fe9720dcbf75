"""The law registry (issue 21, item 2): laws found by name, a user's own law in every executor.

A toy law defined here, outside the package (a PD in acceleration through the nominal model's
inverse dynamics), is registered the way a user would and then runs in ``simulate`` and in
``run_study`` (in this process and on a Dask worker, which gets its entry with the tasks); the
batch engines refuse it by name, since it has no batch form.
"""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

from scara_pin.batch.control import batched_controller
from scara_pin.control import registry
from scara_pin.control.controller import ReferencePoint, memoryless
from scara_pin.control.gains import ITSM_TUNED
from scara_pin.control.implicit_sliding import ImplicitTerminalSlidingController
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.exceptions import InvalidInputError
from scara_pin.model import scara_regressor as sr
from scara_pin.sim import simulate
from scara_pin.sim.metrics import stationary_error
from scara_pin.study import sampled_loop as sl
from scara_pin.study.robustness.options import parse_controllers
from scara_pin.study.scenarios import CONTROLLERS, Scenario, make_controller, run_scenario


class FeedforwardPD:
    """τ = RNEA(q, q̇, q̈_d + K_p (q_d − q) + K_d (q̇_d − q̇)) on the nominal model: the toy law."""

    def __init__(self, robot, kp=400.0, kd=40.0):
        self.robot, self.kp, self.kd = robot, float(kp), float(kd)
        self.name = "Toy-PD"
        self.sliding_variable = None

    def reset(self):
        pass

    def compute(self, t, q, v, reference):
        a = reference.a + self.kp * (reference.q - q) + self.kd * (reference.v - v)
        return pin.rnea(self.robot.model, self.robot.data, q, v, a)


class LinearisedPD(FeedforwardPD):
    """The same law, registered with its linearisation (its own, smooth, law)."""


def _toy(nominal, *, dt=1e-3, kp=400.0, kd=40.0):
    return FeedforwardPD(nominal, kp=kp, kd=kd)


def _linearised(nominal, *, dt=1e-3, kp=400.0, kd=40.0):
    return LinearisedPD(nominal, kp=kp, kd=kd)


TOY = registry.register("Toy-PD", _toy, law=registry.Law(family="Toy-PD", controller_type=FeedforwardPD))
registry.register(
    "Toy-PD-linear",
    _linearised,
    law=registry.Law(
        family="Toy-PD-linear", controller_type=LinearisedPD, linearise=lambda c, nominal: (memoryless(c), "its own")
    ),
)


def _states(robot, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = pin.randomConfiguration(robot.model, -np.ones(4), np.ones(4))
        v, a, qd = rng.normal(size=4), rng.normal(size=4), q + 0.01 * rng.normal(size=4)
        yield q, v, ReferencePoint(q=qd, v=v + 0.1 * rng.normal(size=4), a=a)


def test_the_catalogue_holds_every_built_in_law_sorted():
    names = registry.catalogue()
    assert set(CONTROLLERS) <= set(names) and {"Toy-PD", "Toy-PD-linear"} <= set(names)
    assert list(names) == sorted(names, key=str.lower)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_build_gives_a_controller_of_the_entrys_law(scara, name):
    ctrl = registry.build(name, scara, dt=2e-3)
    assert ctrl.name == name
    assert registry.law_of(ctrl) is registry.entry(name).law
    assert getattr(ctrl, "dt", 2e-3) == 2e-3
    assert make_controller(scara, Scenario(experiment="circle", controller=name, dt=2e-3)).name == name


def test_built_laws_compute_what_their_classes_compute(scara):
    tuned = registry.build("ITSM-tuned", scara)
    direct = ImplicitTerminalSlidingController(
        scara, regressor=sr.regressor, theta0=sr.theta(scara.parameters), **ITSM_TUNED
    )
    gftsm = registry.build("GFTSM", scara, k_linear=3.0)
    by_hand = TerminalSlidingController(
        scara, regressor=sr.regressor, theta0=sr.theta(scara.parameters), alpha=20.0, k_linear=3.0
    )
    for q, v, ref in _states(scara, 20, seed=3):
        for a, b in ((tuned, direct), (gftsm, by_hand)):
            a.reset()
            b.reset()
            np.testing.assert_array_equal(a.compute(0.0, q, v, ref), b.compute(0.0, q, v, ref))


def test_unknown_names_overrides_and_robots_are_refused(scara):
    with pytest.raises(InvalidInputError) as info:
        registry.build("PID", scara)
    assert info.value.argument == "controller" and "'CTC'" in str(info.value) and "Toy-PD" in str(info.value)
    with pytest.raises(InvalidInputError) as info:
        registry.build("CTC", scara, kq=1.0)
    assert info.value.argument == "kq" and "'kp'" in info.value.expected
    with pytest.raises(InvalidInputError) as info:
        registry.build("TSM", "scara")
    assert info.value.argument == "nominal"  # build(name, nominal): the argument by its name
    with pytest.raises(InvalidInputError) as info:
        registry.entry(None)
    assert info.value.argument == "controller"


def test_names_and_aliases_match_in_any_case(scara):
    assert registry.resolve("ctc") == "CTC" and registry.resolve("Implicit") == "ITSM"
    assert registry.resolve("ADAPTIVE") == "ATSM" and registry.resolve("itsm-TUNED") == "ITSM-tuned"
    assert parse_controllers("toy-pd, ctc ,adaptive") == ("Toy-PD", "CTC", "ATSM")
    with pytest.raises(InvalidInputError) as info:
        parse_controllers("ctc,pid")
    assert info.value.argument == "--controllers" and "Toy-PD" in info.value.expected


def test_a_name_is_registered_once_unless_replaced():
    with pytest.raises(InvalidInputError) as info:
        registry.register("toy-pd", _toy, law=TOY.law)
    assert info.value.argument == "name" and "Toy-PD" in str(info.value)
    with pytest.raises(InvalidInputError) as info:  # one class, one law
        registry.register("Toy-other", _toy, law=registry.Law(family="other", controller_type=FeedforwardPD))
    assert info.value.argument == "law"
    again = registry.register("Toy-PD", _toy, law=TOY.law, summary="again", replace=True)
    assert registry.entry("Toy-PD") is again and "Toy-PD" in registry.catalogue()
    with pytest.raises(InvalidInputError) as info:
        registry.Law(family="", controller_type=FeedforwardPD)
    assert info.value.argument == "family"


def test_a_subclass_is_not_its_parents_law(scara):
    class Mine(TerminalSlidingController):
        pass

    assert registry.law_of(Mine(scara, rho=0.0)) is None
    assert registry.law_of(TerminalSlidingController(scara, rho=0.0)).family == "TSM"
    with pytest.raises(InvalidInputError) as info:
        batched_controller(Mine(scara, rho=0.0))
    assert info.value.argument == "controller" and "no registered law" in str(info.value)


def test_a_users_law_runs_in_simulate_and_tracks_the_circle(scara):
    scenario = Scenario(experiment="circle", controller="Toy-PD", duration=1.0)
    result = run_scenario(scenario, scara)
    assert result.meta["controller"] == "Toy-PD"
    assert np.isfinite(result.tau).all()
    # the feedforward is exact on the nominal plant: the 0.1 mm start offset decays
    assert stationary_error(result, (0.5, 1.0)) < 1e-5


def test_a_users_law_without_batch_form_is_refused_by_the_batch_engines(scara, tmp_path):
    with pytest.raises(InvalidInputError) as info:
        batched_controller(registry.build("Toy-PD", scara))
    assert info.value.argument == "controller" and "simulate" in info.value.expected
    robustness = pytest.importorskip("scara_pin.study.robustness")
    for engine in ("numba", "numpy"):
        with pytest.raises(InvalidInputError) as info:
            robustness.run_study(tmp_path / engine, runs=2, controllers=("Toy-PD",), duration=0.1, engine=engine)
        assert info.value.argument == "engine" and "'simulate' for controller Toy-PD" in info.value.expected


def test_a_users_law_runs_in_run_study_here_and_on_a_worker(tmp_path):
    robustness = pytest.importorskip("scara_pin.study.robustness")
    study = dict(runs=2, spread=0.2, controllers=("toy-pd", "CTC"), duration=0.6, engine="simulate", chunk_size=1)
    here = robustness.run_study(tmp_path / "here", workers=0, **study)
    worker = robustness.run_study(tmp_path / "worker", workers=1, **study)
    assert here.settings.controllers == ("Toy-PD", "CTC") and here.rows == worker.rows == 4
    rows = robustness.load_results(tmp_path / "here").to_pylist()
    np.testing.assert_equal(rows, robustness.load_results(tmp_path / "worker").to_pylist())  # NaN == NaN
    toy = [r for r in rows if r["controller"] == "Toy-PD"]
    assert len(toy) == 2 and all(r["status"] == "ok" for r in toy)
    assert all(0 < r["stationary_error_m"] < 1e-3 for r in toy)


def test_the_sampled_loop_takes_each_laws_own_linearisation(scara):
    unstated = registry.build("Toy-PD", scara)
    law, how = sl.linearised_law(unstated, scara)
    assert law is None and "states no linearisation" in how
    assert sl.tick_jacobian(unstated, scara, 1e-3) is None
    stated = registry.build("Toy-PD-linear", scara)
    jac = sl.tick_jacobian(stated, scara, 1e-3)
    assert jac.shape == (8, 8) and max(abs(np.linalg.eigvals(jac))) < 1  # a PD at 1 kHz is stable
    with pytest.raises(InvalidInputError) as info:
        sl.linearised_law(object(), scara)
    assert info.value.argument == "controller"


def test_simulate_runs_a_built_law_without_the_registry_knowing_the_plant(scara):
    ctrl = registry.build("Toy-PD", scara)
    plant = scara.copy(name="plant")
    q0 = pin.neutral(scara.model) + 0.01

    def hold(t):
        return ReferencePoint(q=q0.copy(), v=np.zeros(4), a=np.zeros(4))

    out = simulate(plant, ctrl, hold, duration=0.3, q0=q0 + 1e-3)
    assert np.abs(out.q[-1] - q0).max() < np.abs(out.q[0] - q0).max()


def test_the_cli_lists_the_registry(capsys):
    from scara_pin import cli

    assert cli.main(["laws", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert set(CONTROLLERS) <= set(rows) and rows["Toy-PD"]["batch"] is None
    assert rows["ITSM-tuned"]["family"] == "ITSM" and rows["ITSM"]["aliases"] == ["implicit"]
    assert rows["Toy-PD-linear"]["linearised"] and not rows["Toy-PD"]["linearised"]
    assert cli.main(["laws"]) == 0
    table = capsys.readouterr().out
    assert "Toy-PD" in table and "simulate only" in table and "CTC" in table


def test_a_closed_pipe_ends_the_cli_quietly(monkeypatch, capsys):
    """``scara-pin laws | head``: the reader gone, the CLI stops with 141 and no error message."""
    import io
    import os
    import sys

    from scara_pin import cli

    read, write = os.pipe()

    class Closed(io.TextIOBase):
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

        def fileno(self):
            return write

    monkeypatch.setattr(sys, "stdout", Closed())
    try:
        assert cli.main(["laws"]) == 141
    finally:
        os.close(read)
        os.close(write)
    assert "error" not in capsys.readouterr().err
