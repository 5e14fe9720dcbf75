"""Scenarios: frozen, validated configurations; ρ's choices are an Enum, not strings."""

from __future__ import annotations

import math

import pytest

from scara_pin.control.terminal_sliding import PAPER_RHO
from scara_pin.exceptions import InvalidInputError
from scara_pin.study.scenarios import (
    PLUS_35,
    RhoChoice,
    Scenario,
    make_controller,
    make_plant,
    paper_scenarios,
    parameter_error_norm,
    with_changes,
)


def test_rho_choices_pick_the_paper_value_or_the_bound(scara):
    base = Scenario(experiment="uncertainty", controller="TSM", plant_fractions=PLUS_35)
    assert base.rho is RhoChoice.PAPER
    assert make_controller(scara, base).rho == PAPER_RHO
    bound = with_changes(base, rho=RhoChoice.BOUND)
    expected = parameter_error_norm(scara, make_plant(scara, bound))
    assert expected > 0 and make_controller(scara, bound).rho == pytest.approx(expected, rel=1e-15)
    assert make_controller(scara, with_changes(base, rho=0.01)).rho == 0.01


def test_paper_scenarios_use_no_string_sentinels():
    rhos = {sc.rho for sc in paper_scenarios()}
    assert RhoChoice.BOUND in rhos and RhoChoice.PAPER in rhos
    assert all(isinstance(r, RhoChoice) or (isinstance(r, float) and r >= 0) for r in rhos)


@pytest.mark.parametrize(
    "changes, message",
    [
        (
            dict(rho="bound"),
            r"^rho: expected a finite number ≥ 0 or one of RhoChoice.PAPER, RhoChoice.BOUND, got 'bound'",
        ),
        (dict(rho=None), r"^rho: expected a finite number ≥ 0 or one of"),
        (dict(rho=-0.1), r"^rho: expected a finite number ≥ 0"),
        (dict(rho=math.inf), r"^rho: expected a finite number ≥ 0"),
        (dict(elbow="up"), r"^elbow: expected 'left' or 'right', got 'up'"),
        (dict(duration=0.0), r"^duration: expected a finite time > 0 \[s\]"),
        (dict(dt=math.nan), r"^dt: expected a finite time > 0 \[s\]"),
        (dict(experiment="spiral"), r"^experiment: expected one of"),
        (dict(controller="PID"), r"^controller: expected one of the registered laws \[.*'CTC', .*'GFTSM', "),
    ],
)
def test_bad_scenarios_are_refused(changes, message):
    with pytest.raises(InvalidInputError, match=message):
        Scenario(**{"experiment": "circle", "controller": "TSM", **changes})


def test_scenario_is_frozen():
    sc = Scenario(experiment="circle", controller="CTC")
    with pytest.raises(AttributeError):
        sc.rho = RhoChoice.BOUND  # type: ignore[misc]
