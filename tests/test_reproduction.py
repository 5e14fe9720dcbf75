"""The reproduction: every scenario runs and stays finite, the README's table is a fresh run's,
and the figures and results files are written."""

from __future__ import annotations

import json

import numpy as np
import pytest

import scara_pin as sp
from scara_pin._outputs import verify
from scara_pin.control.references import TabulatedReference
from scara_pin.study.reproduction import readme_table, render_table, reproduce
from scara_pin.study.scenarios import COMPARED, PAPER_RESULTS, paper_scenarios
from scara_pin.study.tables import render_controllers_table
from scara_pin.viz.paper_figures import write_figures


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    """Every scenario, in this process: the suite's other process has the second core (`make test`
    runs pytest on two), and on worker processes the numbers are the same (tests/test_parallel.py)."""
    out = tmp_path_factory.mktemp("results")
    return out, reproduce(out, figures=write_figures, workers=0)


def test_every_scenario_runs_and_stays_finite(reproduction):
    _, report = reproduction
    names = [rec.scenario.name for rec in report["records"]]
    assert len(names) == len(set(names)) == len(paper_scenarios())
    for rec in report["records"]:
        res = rec.result
        for name in ("q", "v", "tau", "x"):
            assert np.all(np.isfinite(getattr(res, name))), (rec.scenario.name, name)
        assert set(rec.scores) == set(PAPER_RESULTS[rec.scenario.experiment])
        assert all(np.isfinite(v) and v >= 0 for v in rec.scores.values())


def test_every_experiment_runs_every_compared_controller_in_its_main_reading(reproduction):
    _, report = reproduction
    main = {(r.scenario.experiment, r.scenario.controller) for r in report["records"] if r.scenario.variant == "main"}
    assert main == {(e, c) for e in PAPER_RESULTS for c in COMPARED}
    assert {"CTC", "TSM", "ITSM", "ATSM"} <= set(COMPARED)


def test_every_run_is_scored_between_and_at_the_ticks(reproduction):
    _, report = reproduction
    for rec in report["records"]:
        assert rec.result.fine is not None and rec.result.meta["output_rate"] == 10_000.0
        assert set(rec.tick_scores) == set(rec.scores)
        for metric, value in rec.scores.items():  # a max over the fine record includes the ticks'
            assert value >= rec.tick_scores[metric] * (1 - 1e-12), (rec.scenario.name, metric)


def test_readme_controllers_table_equals_a_fresh_run(reproduction, repo):
    _, report = reproduction
    assert readme_table((repo / "README.md").read_text(), "controllers_table") == report["controllers_table"], (
        "README's controllers table is stale: run `scara-pin reproduce --update-readme README.md`"
    )


def test_readme_table_equals_a_fresh_run(reproduction, repo):
    _, report = reproduction
    assert readme_table((repo / "README.md").read_text()) == report["table"], (
        "README's reproduction table is stale: run `scara-pin reproduce --update-readme README.md`"
    )


def test_files_are_written(reproduction):
    out, report = reproduction
    text = (out / "results.md").read_text()
    assert render_table(report["records"]) in text
    assert text.endswith(render_controllers_table(report["records"]))  # every variant, not the README's few
    data = json.loads((out / "results.json").read_text())
    assert len(data["runs"]) == len(report["records"]) and data["paper"] == json.loads(json.dumps(PAPER_RESULTS))
    figures = sorted(p.name for p in out.glob("fig*.png"))
    assert [int(n[3:5]) for n in figures] == list(range(4, 16))
    for path in out.glob("fig*.png"):
        assert path.stat().st_size > 10_000


def test_the_directory_carries_a_complete_manifest(reproduction):
    """Written first as incomplete, last as complete, with every file's hash (tests/test_outputs.py
    kills and fills the disk midway)."""
    out, report = reproduction
    check = verify(out)
    assert check.ok, check.problems
    manifest = check.manifest
    assert manifest["status"] == "complete" and manifest["settings"]["scenarios"] == [s.name for s in paper_scenarios()]
    assert set(manifest["files"]) == {p.name for p in report["files"]} - {"manifest.json"}
    assert report["files"][-1] == out / "manifest.json"


def test_tabulated_reference_matches_the_function(scara):
    from scara_pin.control.paths import PAPER_CIRCLE
    from scara_pin.control.references import JointReference

    ref = JointReference(robot=scara, path=PAPER_CIRCLE, elbow="left")
    table = TabulatedReference(ref, 0.5, 1e-3)
    for t in (0.0, 0.123, 0.5):
        point = table(t)
        for got, expected in zip((point.q, point.v, point.a), ref(t)):
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)
    with pytest.raises(sp.InvalidInputError, match=r"^t: expected a grid time"):
        table(0.0005)
    with pytest.raises(sp.InvalidInputError, match=r"^t: expected a grid time"):
        table(0.6)
