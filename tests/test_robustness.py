"""The robustness study (issue 12, items 2, 3 and 5): rows that depend on (seed, run) alone, resume, refusals.

Short runs (the circle cut to 0.55 s, two controllers, four plants with payload and noise) keep
the file to seconds; the Dask tests start real LocalClusters (one and two worker processes).
"""

from __future__ import annotations

import contextlib
import io
import math

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from scara_pin import cli
from scara_pin._outputs import verify
from scara_pin.exceptions import InvalidInputError, SimulationDivergedError
from scara_pin.model.scara import load_scara
from scara_pin.study import robustness
from scara_pin.study.robustness import batched as robustness_batched
from scara_pin.study.robustness import runs as robustness_runs
from scara_pin.study.robustness import study as robustness_study
from scara_pin.study.robustness.options import Settings
from scara_pin.study.robustness.runs import PARAMETERS, run_chunk

STUDY = dict(
    runs=4,
    spread=0.35,
    payload=(0.0, 0.5),
    noise=(1e-6, 1e-4),
    controllers=("ctc", "tsm"),
    duration=0.55,
    seed=7,
)


def _rows(out):
    """The rows, NaN replaced by a marker so that equal rows compare equal."""
    return [
        {k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()}
        for row in robustness.load_results(out).to_pylist()
    ]


@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    out = tmp_path_factory.mktemp("baseline")
    result = robustness.run_study(out, workers=0, chunk_size=2, **STUDY)
    assert (result.computed, result.kept, result.rows) == (2, 0, 8)
    return out, _rows(out)


def test_rows_are_what_the_schema_says(baseline):
    out, rows = baseline
    assert [(r["run"], r["controller"]) for r in rows] == [(i, c) for i in range(4) for c in ("CTC", "TSM")]
    assert all(r["status"] == "ok" and r["error"] == "" for r in rows)
    assert all(0 <= r["payload_kg"] <= 0.5 and r["draws"] >= 1 for r in rows)
    assert all(abs(r[f"frac_{p}"]) <= 0.35 for r in rows for p in PARAMETERS)
    assert all(r["stationary_error_m"] > 0 and r["transient_error_m"] > 0 for r in rows)
    # every controller of a run sees the same plant and the same noise
    for a, b in zip(rows[::2], rows[1::2]):
        assert {k: a[k] for k in a if k.startswith("frac_") or k in ("payload_kg", "noise_seed")} == {
            k: b[k] for k in b if k.startswith("frac_") or k in ("payload_kg", "noise_seed")
        }
    assert len({r["noise_seed"] for r in rows}) == 4
    assert verify(out).ok


def test_rows_do_not_depend_on_chunks_or_workers(baseline, tmp_path):
    _, rows = baseline
    robustness.run_study(tmp_path / "c3", workers=0, chunk_size=3, **STUDY)
    assert _rows(tmp_path / "c3") == rows
    robustness.run_study(tmp_path / "local1", workers=1, chunk_size=1, **STUDY)
    assert _rows(tmp_path / "local1") == rows
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=50
    ) as cluster:
        robustness.run_study(tmp_path / "cluster2", scheduler=cluster.scheduler_address, chunk_size=1, **STUDY)
    assert _rows(tmp_path / "cluster2") == rows


def test_the_chunk_runner_is_the_batched_kernels_interface(baseline):
    _, rows = baseline
    settings = Settings(**{**STUDY, "controllers": ("CTC", "TSM")})
    alone = run_chunk(settings, [2])  # run 2 by itself, outside its chunk
    assert [{k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()} for r in alone] == [
        r for r in rows if r["run"] == 2
    ]


def _interrupting(after):
    calls = []

    def runner(settings, runs):
        if len(calls) == after:
            raise KeyboardInterrupt
        calls.append(list(runs))
        return run_chunk(settings, runs)

    return runner, calls


def test_a_killed_study_resumes_to_the_uninterrupted_rows(baseline, tmp_path):
    _, rows = baseline
    out = tmp_path / "killed"
    runner, calls = _interrupting(after=2)
    with pytest.raises(KeyboardInterrupt):
        robustness.run_study(out, workers=0, chunk_size=1, runner=runner, **STUDY)
    assert calls == [[0], [1]] and not verify(out).ok
    resumed, again = _interrupting(after=99)
    result = robustness.run_study(out, workers=0, chunk_size=1, runner=resumed, **STUDY)
    assert (result.computed, result.kept) == (2, 2) and again == [[2], [3]]
    assert _rows(out) == rows and verify(out).ok
    # a chunk file lost, another altered: exactly those are run again
    (out / "chunks" / "chunk-0000001.parquet").unlink()
    (out / "chunks" / "chunk-0000003.parquet").write_bytes(b"not parquet")
    third, calls3 = _interrupting(after=99)
    result = robustness.run_study(out, workers=0, chunk_size=1, runner=third, **STUDY)
    assert sorted(calls3) == [[1], [3]] and (result.computed, result.kept) == (2, 2)
    assert _rows(out) == rows and verify(out).ok


@pytest.mark.parametrize(
    ("change", "argument"),
    [({"seed": 8}, "seed"), ({"spread": 0.3}, "spread"), ({"chunk_size": 1}, "chunk_size"), ({"runs": 5}, "runs")],
)
def test_a_restart_with_other_settings_is_refused_naming_the_setting(baseline, change, argument):
    out, _ = baseline
    with pytest.raises(InvalidInputError) as info:
        robustness.run_study(out, workers=0, **{"chunk_size": 2, **STUDY, **change})
    assert info.value.argument == argument and str(out) in str(info.value)


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """The baseline's study on the ``simulate`` engine."""
    out = tmp_path_factory.mktemp("simulated")
    robustness.run_study(out, workers=0, engine="simulate", **STUDY)
    return out, _rows(out)


def test_the_batched_rows_equal_simulates_to_rounding(baseline, simulated):
    """CTC's rows to 1e-9 relative; the explicit TSM's only where its limit cycle lets them (docs/batched.md)."""
    pytest.importorskip("numba")
    (_, batched), (_, simulated_rows) = baseline, simulated
    assert len(batched) == len(simulated_rows)
    for a, b in zip(batched, simulated_rows, strict=True):
        for name in (*robustness_runs.COLUMNS[:6], *(f"frac_{p}" for p in PARAMETERS), "payload_kg", "noise_seed"):
            assert a[name] == b[name], name
        assert a["status"] == b["status"] == "ok"
        if a["controller"] != "CTC":
            continue
        for name in robustness_runs.METRICS:
            if b[name] == "nan":
                assert a[name] == "nan", name
            else:
                assert a[name] == pytest.approx(b[name], rel=1e-9, abs=1e-15), name


def test_the_numpy_engine_gives_the_numba_engines_rows(baseline, tmp_path):
    _, rows = baseline
    robustness.run_study(tmp_path, workers=0, engine="numpy", **STUDY)
    for a, b in zip(_rows(tmp_path), rows, strict=True):
        for name, value in a.items():
            if isinstance(value, float) and a["controller"] == "CTC":
                assert value == pytest.approx(b[name], rel=1e-10, abs=1e-15), name
            elif not isinstance(value, float):
                assert value == b[name], name


def test_a_batched_divergence_is_that_plants_rows(monkeypatch, tmp_path):
    real = robustness_batched.simulate_batch
    culprit = robustness_runs.noise_seed(Settings(runs=4, seed=7), 1)

    def simulate_batch(plants, controller, reference, *, q0, noise, **options):
        starts = np.repeat(np.asarray(q0)[None], plants.size, axis=0)
        starts[list(noise.seeds).index(culprit), 0] += 2.0  # run 1 starts beyond max_error
        return real(plants, controller, reference, q0=starts, noise=noise, **options)

    monkeypatch.setattr(robustness_batched, "simulate_batch", simulate_batch)
    robustness.run_study(tmp_path, workers=0, chunk_size=4, **STUDY)
    rows = _rows(tmp_path)
    bad = [r for r in rows if r["status"] != "ok"]
    assert [(r["run"], r["controller"], r["status"]) for r in bad] == [(1, "CTC", "diverged"), (1, "TSM", "diverged")]
    assert all("joint error beyond max_error at t = 0 s, joint 0" in r["error"] for r in bad)
    assert all(r["stationary_error_m"] == r["settling_time_s"] == r["effort"] == "nan" for r in bad)
    assert all(r["transient_error_m"] != "nan" for r in rows if r["status"] == "ok")


def test_a_diverging_plant_is_a_row_not_the_end_of_the_study(monkeypatch, tmp_path):
    real = robustness_runs.run_scenario

    def run_scenario(scenario, nominal, *, controller, plant, noise, torque_limit):
        if scenario.controller == "TSM" and noise.seed == robustness_runs.noise_seed(Settings(runs=4, seed=7), 1):
            raise SimulationDivergedError(0.2, 1, 3.0, "error beyond max_error")
        return real(scenario, nominal, controller=controller, plant=plant, noise=noise, torque_limit=torque_limit)

    monkeypatch.setattr(robustness_runs, "run_scenario", run_scenario)
    robustness.run_study(tmp_path, workers=0, engine="simulate", **STUDY)
    rows = _rows(tmp_path)
    bad = [r for r in rows if r["status"] != "ok"]
    assert [(r["run"], r["controller"], r["status"]) for r in bad] == [(1, "TSM", "diverged")]
    assert "simulation diverged at t = 0.2 s" in bad[0]["error"] and bad[0]["stationary_error_m"] == "nan"
    assert verify(tmp_path).ok


def test_rerun_gives_the_rows_metrics(simulated):
    out, rows = simulated
    result = robustness.rerun(out, 3, "tsm")
    settings = robustness.load_settings(out)
    scenario = robustness_runs.with_changes(robustness_runs.base_scenario(settings), controller="TSM")
    (row,) = [r for r in rows if (r["run"], r["controller"]) == (3, "TSM")]
    for name, value in robustness_runs.score(scenario, result).items():
        assert row[name] == ("nan" if math.isnan(value) else value), name


@pytest.mark.parametrize(
    ("change", "argument"),
    [
        ({"runs": 0}, "runs"),
        ({"spread": 1.0}, "spread"),
        ({"payload": (0.5, 0.1)}, "payload"),
        ({"payload": (-1.0, 0.1)}, "payload"),
        ({"noise": (math.nan, 0.0)}, "noise"),
        ({"controllers": ("ctc", "pid")}, "controllers"),
        ({"controllers": ("ctc", "CTC")}, "controllers"),
        ({"scenario": "square"}, "scenario"),
        ({"chunk_size": 0}, "chunk_size"),
        ({"workers": -1}, "workers"),
        ({"seed": -3}, "seed"),
        ({"duration": 0.0}, "duration"),
        ({"friction": (1.0, 0.5)}, "friction"),
        ({"friction": (0.0, 11.0)}, "friction"),
        ({"saturate": 1}, "saturate"),
        ({"engine": "cuda"}, "engine"),
        ({"engine": "numba", "scenario": "disturbance"}, "engine"),
        # ("itsm", engine "numba") was refused here while the ITSM had no batched form; every study
        # controller has one now (docs/batched.md), so no controller option reaches that refusal
    ],
)
def test_bad_options_are_named(tmp_path, change, argument):
    with pytest.raises(InvalidInputError) as info:
        robustness.run_study(tmp_path / "x", **{**STUDY, "workers": 0, **change})
    assert info.value.argument == argument
    assert not (tmp_path / "x").exists()


def test_an_out_that_is_a_file_is_refused_by_name(tmp_path):
    (tmp_path / "x").write_text("not a study")
    with pytest.raises(InvalidInputError) as info:
        robustness.run_study(tmp_path / "x", workers=0, **STUDY)
    assert info.value.argument == "out" and (tmp_path / "x").read_text() == "not a study"


def test_an_unreachable_scheduler_is_named(tmp_path):
    address = "tcp://127.0.0.1:9"
    with pytest.raises(InvalidInputError) as info:
        robustness.run_study(tmp_path / "x", scheduler=address, timeout=1.0, **STUDY)
    assert info.value.argument == "scheduler" and address in str(info.value)
    assert not (tmp_path / "x").exists()


def test_a_spread_without_realisable_plants_is_refused_naming_the_parameter(tmp_path):
    with pytest.raises(InvalidInputError) as info:
        robustness.run_study(tmp_path / "x", **{**STUDY, "spread": 0.99, "max_redraws": 2, "workers": 0})
    assert info.value.argument == "spread" and "max_redraws = 2" in str(info.value)
    assert any(f"{p} alone at" in str(info.value) for p in PARAMETERS), str(info.value)


def _cli(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(args)
    return code, out.getvalue(), err.getvalue()


def test_the_command_line_runs_a_study_and_names_bad_options(tmp_path):
    args = ["robustness", "--runs", "2", "--duration", "0.55", "--controllers", "ctc,tsm", "--payload", "0:0.5"]
    args += ["--noise", "1e-6", "1e-4", "--workers", "0", "--quiet", "--seed", "7", "--out", str(tmp_path / "o")]
    code, out, err = _cli(args)
    assert (code, err) == (0, ""), err
    assert "4 rows; 1 chunks run" in out and verify(tmp_path / "o").ok
    assert (tmp_path / "o" / "report.png").stat().st_size > 0
    assert "| CTC | 2 | 2 | 0 |" in (tmp_path / "o" / "report.md").read_text()
    for bad, flag in [
        (["--payload", "a:b"], "--payload"),
        (["--controllers", "ctc,pid"], "--controllers"),
        (["--runs", "0"], "--runs"),
        (["--chunk-size", "0"], "--chunk-size"),
        (["--spread", "nan"], "--spread"),
        (["--friction", "x"], "--friction"),
        (["--scenario", "disturbance"], "--engine"),
        (["--seed", "7", "--noise", "0", "0"], "noise"),  # a restart with other settings
    ]:
        code, out, err = _cli(args + bad)
        assert code == 2 and err.count("\n") == 1 and flag in err, (bad, err)


def test_the_warm_ups_compile_kernel_and_implicit_step_on_two_workers():
    pytest.importorskip("numba")
    distributed = pytest.importorskip("distributed")
    with_itsm = Settings(**{**STUDY, "controllers": ("CTC", "ITSM-tuned")})
    without = Settings(**{**STUDY, "controllers": ("CTC", "TSM")})
    nominal = load_scara()
    assert robustness_batched.implicit_laws(with_itsm, nominal)
    assert not robustness_batched.implicit_laws(without, nominal)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=50
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        futures = robustness_study._warm_ups(client, with_itsm, run_chunk, nominal)
        assert [f.result() for f in futures] == [None, None]
        where = client.who_has(futures)
        assert len({w for f in futures for w in where[f.key]}) == 2  # one part a worker
        assert len(robustness_study._warm_ups(client, without, run_chunk, nominal)) == 1  # no implicit step to compile
        assert robustness_study._warm_ups(client, with_itsm, lambda settings, runs: [], nominal) == []  # another runner
    numpy_engine = Settings(**{**STUDY, "controllers": ("CTC", "ITSM"), "engine": "numpy"})
    assert robustness_study._warm_ups(None, numpy_engine, run_chunk, nominal) == []


def test_a_warm_up_of_another_part_is_refused():
    settings = Settings(**{**STUDY, "controllers": ("CTC", "TSM")})
    with pytest.raises(InvalidInputError) as info:
        robustness_batched.warm_up(settings, "everything")
    assert info.value.argument == "part"
