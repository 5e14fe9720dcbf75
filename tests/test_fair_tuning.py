"""The fair tuning (study/fair_tuning.py, docs/tuning.md): its search space, its penalties, its
budget and seeding, its command, and the stored tuned sets against a rerun of their first trials."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scara_pin.cli import main
from scara_pin.control import gains
from scara_pin.exceptions import InvalidInputError
from scara_pin.study import fair_tuning as ft

pytest.importorskip("cma")
pytest.importorskip("numba")


@pytest.fixture(scope="module")
def small():
    """Eight training plants, 1 s a path: enough to see chatter and constraints, cheap."""
    return ft.training_set(plants=8, duration=1.0)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(sorted(ft.SPACES)), st.floats(0.0, 1.0))
def test_a_unit_coordinate_maps_into_the_bounds_and_back(name, u) -> None:
    for p in ft.SPACES[name].parameters:
        x = p.value(u)
        scalar = x if p.scale is None else x[0] / p.scale[0]
        assert p.low * (1 - 1e-12) <= scalar <= p.high * (1 + 1e-12)
        assert p.unit(scalar) == pytest.approx(u, abs=1e-9)


def test_every_space_starts_inside_its_bounds_and_builds() -> None:
    from scara_pin.control import build
    from scara_pin.model.scara import load_scara

    robot = load_scara()
    for name, space in ft.SPACES.items():
        for p, x in zip(space.parameters, space.start, strict=True):
            assert p.low <= x <= p.high, (name, p.name)
        build(name, robot, **space.overrides(space.start_unit()))  # the law accepts its own start


def test_the_penalties_see_chatter_and_divergence(small) -> None:
    explicit = ft.evaluate(small, "SMC", {})
    implicit = ft.evaluate(small, "SMC-implicit", {})
    assert explicit["paths"]["circle"]["flips"] > 0.5 and explicit["penalty"] > 0
    assert implicit["paths"]["circle"]["flips"] <= 1e-3
    assert implicit["objective"] < explicit["objective"]
    refused = ft.evaluate(small, "GAO", {"q": 5000.0})  # q T ≥ 1: the law refuses it, an infeasible point
    assert math.isinf(refused["objective"]) and "q" in refused["refused"]


def test_a_tuning_keeps_its_budget_and_its_seed(small) -> None:
    first = ft.tune("SMC-implicit", trials=5, training=small, seed=3)
    again = ft.tune("smc-implicit", trials=5, training=small, seed=3)
    other = ft.tune("SMC-implicit", trials=5, training=small, seed=4)
    assert len(first.trials) == 5 and first.name == "SMC-implicit"
    assert [t["objective"] for t in first.trials] == [t["objective"] for t in again.trials]
    assert [t["unit"] for t in first.trials] != [t["unit"] for t in other.trials]
    best = min(first.trials, key=lambda t: (t["penalty"], t["objective"]))
    assert first.overrides == best["overrides"]
    assert first.as_dict()["command"].startswith("scara-pin tune SMC-implicit --trials 5 --plants 8")


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda tr: ft.tune("PID", training=tr), "name"),
        (lambda tr: ft.tune("SMC", training=tr), "name"),  # the explicit twin is not tuned: it chatters
        (lambda tr: ft.tune("SMC-implicit", trials=0, training=tr), "trials"),
        (lambda tr: ft.training_set(plants=0), "plants"),
        (lambda tr: ft.TrainingSet(None, tr.plants, tr.paths, {}, tr.limits), "nominal"),
    ],
)
def test_bad_tuning_input_is_refused_by_name(small, call, argument) -> None:
    with pytest.raises(InvalidInputError) as info:
        call(small)
    assert info.value.argument == argument


def test_the_command_writes_the_record(tmp_path, capsys) -> None:
    assert main(["tune", "CTC-I", "--trials", "2", "--plants", "3", "--out", str(tmp_path), "--quiet"]) == 0
    record = json.loads((tmp_path / "CTC-I.json").read_text())
    assert len(record["trials"]) == 2 and record["budget"]["plants"] == 3
    assert record["command"] == "scara-pin tune CTC-I --trials 2 --plants 3 --seed 20261222"
    assert "CTC-I:" in capsys.readouterr().out
    assert main(["tune", "CTC-I", "--all", "--out", str(tmp_path)]) == 2  # a name and --all: refused
    assert main(["tune", "CTC-I", "--trials", "0"]) == 2


#: The stored sets rerun in ``make test`` (the two baselines the comparison is made against); the
#: others in the exhaustive tier (each rerun is a 256-plant training set and three trials of
#: 1.5e6 plant-ticks).
QUICK = frozenset({"DOB-CTC", "CTC-I"})


@pytest.mark.parametrize(
    "name", [n if n in QUICK else pytest.param(n, marks=pytest.mark.exhaustive) for n in sorted(gains.TUNED)]
)
def test_a_stored_tuned_set_reruns_to_its_first_trials(name) -> None:
    """The first trials of the stored tuning, rerun with its seed and budget: the same objectives."""
    stored = gains.TUNED[name]
    training = _full_training(stored["plants"], stored["seed"])
    rerun = ft.tune(name, trials=len(stored["first"]), training=training, seed=stored["seed"])
    got = [t["objective"] for t in rerun.trials]
    np.testing.assert_allclose(got, stored["first"], rtol=1e-9, atol=1e-9)


def test_the_tuned_sets_are_records_of_the_stated_procedure_and_none_is_a_default_yet(scara) -> None:
    """Every stored set builds; the factories' defaults stay the hand-set ones (gains.APPLIED is empty)."""
    from scara_pin.control import build

    assert set(gains.TUNED) == set(ft.SPACES)
    assert gains.APPLIED <= {n for n, r in gains.TUNED.items() if r["feasible"]}
    for name, stored in gains.TUNED.items():
        assert (
            stored["command"]
            == f"scara-pin tune {name} --trials {stored['trials']} --plants {stored['plants']} --seed {stored['seed']}"
        )
        overrides = dict(stored["overrides"])
        controller = build(name, scara, **overrides)
        assert controller.name == name
        assert gains.tuned(name) == ({} if name not in gains.APPLIED else overrides)


_TRAINING: dict[tuple[int, int], ft.TrainingSet] = {}


def _full_training(plants: int, seed: int) -> ft.TrainingSet:
    key = (plants, seed)
    if key not in _TRAINING:
        _TRAINING[key] = ft.training_set(plants=plants, seed=seed)
    return _TRAINING[key]
