"""PositionKick and MeasurementNoise check their fields on construction, naming the field."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from scara_pin.exceptions import InvalidInputError
from scara_pin.sim.disturbances import MeasurementNoise, PositionKick

KICK = dict(time=0.3, joint=1, delta=0.08)


def test_valid_kick_is_stored_as_plain_numbers():
    kick = PositionKick(time=np.float64(0.3), joint=np.int64(2), delta=-0.08)
    assert (kick.time, kick.joint, kick.delta) == (0.3, 2, -0.08)
    assert type(kick.joint) is int and type(kick.time) is float
    assert PositionKick(time=0, joint=0, delta=0).time == 0.0


@pytest.mark.parametrize(
    "field, value, expected",
    [
        ("time", -0.1, "a finite time ≥ 0 [s]"),
        ("time", math.inf, "a finite time ≥ 0 [s]"),
        ("time", math.nan, "a finite time ≥ 0 [s]"),
        ("time", "0.3", "a finite time ≥ 0 [s]"),
        ("joint", -1, "a joint index, an integer ≥ 0"),
        ("joint", 1.0, "a joint index, an integer ≥ 0"),
        ("joint", True, "a joint index, an integer ≥ 0"),
        ("delta", math.nan, "a finite displacement"),
        ("delta", -math.inf, "a finite displacement"),
        ("delta", None, "a finite displacement"),
    ],
)
def test_bad_kick_names_the_field(field, value, expected):
    with pytest.raises(InvalidInputError, match=rf"^{field}: expected {re.escape(expected)}") as info:
        PositionKick(**{**KICK, field: value})
    assert info.value.argument == field
    assert info.value.value is value or (isinstance(value, float) and math.isnan(value))


def test_valid_noise_is_stored_as_plain_numbers():
    noise = MeasurementNoise(q_std=np.array([1e-5, 0, 0, 2e-5]), v_std=1e-4, seed=np.int64(7))
    assert noise.q_std == (1e-5, 0.0, 0.0, 2e-5) and noise.v_std == 1e-4 and noise.seed == 7
    assert type(noise.seed) is int and type(noise.v_std) is float
    assert MeasurementNoise() == MeasurementNoise(q_std=0, v_std=0.0, seed=0)


@pytest.mark.parametrize(
    "field, value, expected",
    [
        ("q_std", -1e-5, "a finite standard deviation ≥ 0, scalar or 1-D"),
        ("q_std", [1e-5, math.nan], "a finite standard deviation ≥ 0, scalar or 1-D"),
        ("v_std", math.inf, "a finite standard deviation ≥ 0, scalar or 1-D"),
        ("v_std", [[1e-4, 1e-4]], "a finite standard deviation ≥ 0, scalar or 1-D"),
        ("v_std", "loud", "a finite standard deviation ≥ 0, scalar or 1-D"),
        ("q_std", True, "a finite standard deviation ≥ 0, scalar or 1-D"),
        ("seed", -1, "a generator seed, an integer ≥ 0"),
        ("seed", 1.5, "a generator seed, an integer ≥ 0"),
        ("seed", None, "a generator seed, an integer ≥ 0"),
    ],
)
def test_bad_noise_names_the_field(field, value, expected):
    with pytest.raises(InvalidInputError, match=rf"^{field}: expected {re.escape(expected)}") as info:
        MeasurementNoise(**{field: value})
    assert info.value.argument == field


def test_bad_std_shape_is_in_the_message():
    with pytest.raises(InvalidInputError, match=r"\(shape \(1, 2\)\)$"):
        MeasurementNoise(v_std=[[1e-4, 1e-4]])


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        # issue 13, items 10 and 11: each listed case is named
        (dict(KICK, joint=1.5), "joint"),
        (dict(KICK, time=math.nan), "time"),
        (dict(KICK, time=10**400), "time"),
        (dict(KICK, joint=np.bool_(True)), "joint"),
        (dict(KICK, delta=1j), "delta"),
    ],
)
def test_the_issues_kicks_are_named(kwargs, argument):
    with pytest.raises(InvalidInputError, match=rf"^{argument}: expected") as info:
        PositionKick(**kwargs)
    assert info.value.argument == argument


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        (dict(q_std=-1e-3), "q_std"),
        (dict(v_std=[1e-3, -1e-3]), "v_std"),
        (dict(q_std=np.array([1e-3 + 1e-3j])), "q_std"),  # complex: named, no ComplexWarning
        (dict(q_std=np.array([True, False])), "q_std"),
        (dict(v_std=[[1e-3], [1e-3, 2e-3]]), "v_std"),  # ragged
        (dict(seed=-1), "seed"),
        (dict(seed=2.0), "seed"),
    ],
)
def test_the_issues_noise_is_named(kwargs, argument):
    with pytest.raises(InvalidInputError, match=rf"^{argument}: expected") as info:
        MeasurementNoise(**kwargs)
    assert info.value.argument == argument
