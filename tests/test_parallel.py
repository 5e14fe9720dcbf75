"""The reproduction's runs on worker processes: the same bits as in one process, a bar on every phase,
and workers that import the installed package, not the working directory's (scara_pin.study.parallel)."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import scara_pin as sp
from scara_pin.study import parallel, real_plant, reproduction, sampling
from scara_pin.study.scenarios import paper_scenarios, run_scenario
from scara_pin.study.tables import Record

#: Short scenarios (1 s each): an explicit, an implicit and an adaptive law, and a kick.
FEW = ("disturbance/main/CTC", "disturbance/main/ITSM-tuned", "disturbance/joint-2/ATSM")


@pytest.fixture(scope="module")
def pool():
    with parallel.workers(2) as executor:
        yield executor


def _arrays_equal(a, b, where):
    for field in dataclasses.fields(a):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), (where, field.name)
        elif field.name == "fine":
            assert (x is None) == (y is None), where
            if x is not None:
                _arrays_equal(x, y, f"{where}.fine")
        else:
            assert x == y, (where, field.name)


@pytest.mark.slow
def test_scenarios_on_workers_are_the_serial_bits(pool):
    scenarios = [sc for sc in paper_scenarios() if sc.name in FEW]
    serial = reproduction.run_all(scenarios)
    spread = reproduction.run_all(scenarios, executor=pool)
    assert [r.scenario for r in spread] == scenarios  # in order, whichever finished first
    for a, b in zip(serial, spread):
        _arrays_equal(a.result, b.result, a.scenario.name)
        assert (a.scores, a.tick_scores) == (b.scores, b.tick_scores)
    assert reproduction.results_json_text(spread) == reproduction.results_json_text(serial)


def _ctc(robot, dt):
    return sp.control.build("CTC", robot, dt=dt)


@pytest.mark.slow
def test_the_period_study_on_workers_is_the_serial_one(pool):
    options = dict(controllers={"CTC": _ctc}, periods=(1e-3, 2e-3), duration=0.6, window=(0.5, 0.6))
    serial = sampling.period_study(**options)
    spread = sampling.period_study(**options, executor=pool)
    assert sampling.as_json(*spread) == sampling.as_json(*serial)
    assert sampling.markdown_table(*spread) == sampling.markdown_table(*serial)


@pytest.mark.slow
def test_the_real_plant_on_workers_and_from_known_runs_is_the_simulated_one(pool):
    """The delayed runs (one stops, one is compensated) on workers; the ideal and saturated runs
    from the scenario's record, as simulated: the same RealRuns."""
    options = dict(effects=("none", "saturation", "delay"), setups=("circle",), controllers=("CTC",))
    simulated = real_plant.run_real_plant(**options)
    (main,) = [sc for sc in paper_scenarios() if sc.name == "circle/main/CTC"]
    known = reproduction.run_all([main])
    assert real_plant.inside_limits(known[0].result, sp.load_scara())
    plan = real_plant.real_plant_plan(**options, known=known)
    assert [task.args[:4] for task in plan.tasks] == [("circle", "delay", "CTC", g) for g in ("paper", "compensated")]
    assert parallel.run(plan, pool) == simulated


def test_a_saturated_run_that_clips_is_run_again(scara):
    (main,) = [sc for sc in paper_scenarios() if sc.name == "circle/main/CTC"]
    result = run_scenario(dataclasses.replace(main, duration=0.01), scara)
    clipped = Record(scenario=main, result=dataclasses.replace(result, tau=1e3 * result.tau), scores={})
    assert real_plant.inside_limits(result, scara) and not real_plant.inside_limits(clipped.result, scara)
    options = dict(effects=("saturation",), setups=("circle",), controllers=("CTC",))
    plan = real_plant.real_plant_plan(**options, known=[clipped])
    assert [task.args[:4] for task in plan.tasks] == [("circle", "saturation", "CTC", "paper")]


class _Bars:
    """A progress factory that records every bar: (desc, total, updates, closed)."""

    def __init__(self):
        self.bars = []

    def __call__(self, *, total, desc):
        bar = {"desc": desc, "total": total, "updates": 0, "closed": False}
        self.bars.append(bar)

        class Bar:
            def update(self, n=1):
                bar["updates"] += n

            def close(self):
                bar["closed"] = True

        return Bar()


@pytest.mark.slow
def test_every_phase_reports_its_progress(tmp_path):
    """Scenarios, then each study's phase: a bar each, advanced once a task, closed; the figures'
    bar is the command line's (test_cli_and_api)."""
    scenarios = [sc for sc in paper_scenarios() if sc.name in FEW[:1]]
    studies = [
        reproduction.Study(
            plan=lambda records: sampling.period_plan(
                controllers={"CTC": _ctc}, periods=(2e-3,), duration=0.6, window=(0.5, 0.6)
            ),
            write=lambda result, out, *, written: [],
        ),
        reproduction.Study(
            plan=lambda records: real_plant.real_plant_plan(("none",), ("circle",), ("CTC",), known=records),
            write=lambda runs, out, *, written: [],
        ),
    ]
    bars = _Bars()
    reproduction.reproduce(tmp_path / "out", progress=bars, scenarios=scenarios, studies=studies)
    assert bars.bars == [
        {"desc": "scenarios", "total": 1, "updates": 1, "closed": True},
        {"desc": "period sweep", "total": 2, "updates": 2, "closed": True},  # the run and the stability limit
        {"desc": "real plant", "total": 1, "updates": 1, "closed": True},  # not a scenario run: run
    ]


def test_the_figures_bar_counts_the_figures(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    from scara_pin.cli import reproduce as command
    from scara_pin.viz import paper_figures

    monkeypatch.setattr(paper_figures, "write_figures", lambda records, out, *, written: [written(out)])
    seen = []

    class Bar:
        def __init__(self, *, total, desc, unit):
            seen.append((desc, total, unit))

        def update(self, n=1):
            seen.append(n)

        def close(self):
            seen.append("closed")

    assert command._figures_with_bar(Bar)([], tmp_path, written=seen.append) == [None]
    assert seen == [("figures", 12, "file"), tmp_path, 1, "closed"]  # 12 paper figures, none between the ticks


def test_workers_import_the_installed_package_not_the_working_directory(tmp_path, monkeypatch):
    """A decoy `scara_pin` in the working directory, first on sys.path: the workers never see it."""
    decoy = tmp_path / "scara_pin"
    decoy.mkdir()
    (decoy / "__init__.py").write_text("raise ImportError('the working directory was imported')\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(sys, "path", ["", *sys.path])
    assert str(tmp_path) not in parallel.worker_path() and "" not in parallel.worker_path()
    with parallel.workers(1) as executor:
        path = executor.submit(eval, "__import__('sys').path").result()
        where = executor.submit(eval, "__import__('scara_pin').__file__").result()
        cwd = executor.submit(eval, "__import__('os').getcwd()").result()
    assert cwd == str(tmp_path) and str(tmp_path) not in path and "" not in path
    assert where == sp.__file__


def test_bad_workers_and_a_robot_sent_to_workers_are_refused(tmp_path, scara):
    for bad in (-1, 1.5, True, "2", parallel.MAX_WORKERS + 1):
        with pytest.raises(sp.InvalidInputError, match=r"^workers: expected an integer in \[0, 64\]"):
            reproduction.reproduce(tmp_path / "out", scenarios=[], workers=bad)
    plan = reproduction.scenario_plan(paper_scenarios()[:1], nominal=scara)
    with pytest.raises(sp.InvalidInputError, match=r"^nominal: expected None when the runs go to worker processes"):
        parallel.submit(plan, object())  # refused before anything is submitted


def test_workers_die_with_a_parent_killed_by_sigkill(tmp_path):
    """A parent SIGKILLed while its workers wait on the task queue: they exit on their own, soon."""
    script = (
        "import multiprocessing, sys, time\n"
        "from scara_pin.study import parallel\n"
        "with parallel.workers(2) as executor:\n"
        "    list(executor.map(time.sleep, [0.1, 0.1]))\n"
        "    print(*[p.pid for p in multiprocessing.active_children()], flush=True)\n"
        "    time.sleep(60)\n"
    )
    process = subprocess.Popen([sys.executable, "-c", script], cwd=tmp_path, stdout=subprocess.PIPE, text=True)
    children = [int(pid) for pid in process.stdout.readline().split()]
    process.kill()
    process.wait(timeout=10)
    process.stdout.close()
    assert len(children) >= 2  # the workers (and multiprocessing's resource tracker)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(pid) for pid in children):
        time.sleep(0.1)
    assert not any(_alive(pid) for pid in children)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as stat:  # a zombie (exited, not yet reaped by init) is gone
        return stat.read().split(") ", 1)[1][0] != "Z"


def test_tasks_plans_and_studies_are_checked_on_construction():
    with pytest.raises(sp.InvalidInputError, match=r"^fn: "):
        parallel.Task(fn=None)
    with pytest.raises(sp.InvalidInputError, match=r"^args: "):
        parallel.Task(fn=print, args=[1])
    with pytest.raises(sp.InvalidInputError, match=r"^tasks: "):
        parallel.Plan("p", [parallel.Task(print)], list)
    with pytest.raises(sp.InvalidInputError, match=r"^write: "):
        reproduction.Study(plan=lambda records: None, write="files")
