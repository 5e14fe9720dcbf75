"""Plants for the uncertainty study: other base parameters, payloads, physical validity."""

from __future__ import annotations

import numpy as np
import pytest
from numerics import random_state, rng

import scara_pin as sp
from scara_pin.exceptions import NotAScaraError, PhysicalConsistencyError
from scara_pin.model.parameters import TABLE1, Payload, fit_free_choices, perturb
from scara_pin.model.scara import load_scara_from_xml, scara_base_parameters
from scara_pin.model.scara_urdf import scara_urdf_xml
from scara_pin.sim.plants import MAX_PLANTS, MAX_TRIES, perturbed_plant, random_plants, scara_plant


def _valid(robot):
    for j in range(1, robot.model.njoints):
        inertia = robot.model.inertias[j]
        eig = np.linalg.eigvalsh(inertia.inertia)
        assert inertia.mass > 0 and eig[0] > 0 and eig[2] <= eig[0] + eig[1] + 1e-15


@pytest.mark.parametrize("sign", [+1.0, -1.0])
@pytest.mark.parametrize("name", list(TABLE1))
def test_each_parameter_off_by_35_percent(scara, name, sign):
    fractions = {name: 0.35 * sign}
    b = perturb(dict(scara.parameters), fractions)
    # a rigid SCARA needs (MX3R² + MY3R²)/(ZZ3R − ZZ4) < M3 < ZZ2R/d3² − M4
    zz4 = 0.5 * b["M4"] * 0.015**2
    if (b["MX3R"] ** 2 + b["MY3R"] ** 2) / (b["ZZ3R"] - zz4) >= b["ZZ2R"] / 0.09 - b["M4"]:
        with pytest.raises(PhysicalConsistencyError, match="no mass M3 realises"):
            perturbed_plant(scara, fractions)
        assert (name, sign) in {("ZZ2R", -1.0), ("ZZ3R", -1.0), ("MX3R", 1.0)}
        return
    plant = perturbed_plant(scara, fractions)
    expected = perturb(dict(scara.parameters), fractions)
    assert plant.parameters == pytest.approx(expected, rel=1e-12, abs=1e-15)
    _valid(plant)
    assert plant.model is not scara.model  # the nominal robot is untouched
    assert scara.parameters[name] == TABLE1[name]


def test_plants_differ_only_through_base_parameters(scara):
    """Two plants with equal base parameters (built with different free choices) have equal torques."""
    target = perturb(dict(scara.parameters), {"ZZ1R": 0.2, "MX3R": -0.2, "MY3R": -0.3})
    a = scara_plant(scara, target)
    xml = scara_urdf_xml(target, fit_free_choices(target))
    b = load_scara_from_xml(xml, armature=scara.model.armature)
    gen = rng(40)
    for _ in range(5):
        q, v, acc = random_state(scara, gen)
        np.testing.assert_allclose(sp.inverse_dynamics(a, q, v, acc), sp.inverse_dynamics(b, q, v, acc), rtol=1e-10)


def test_payload_changes_the_groups_it_should(scara):
    m = 0.5
    plant = scara_plant(scara, payload=Payload(mass=m, radius=0.0))
    p, n = plant.parameters, scara.parameters
    assert p["M4"] == pytest.approx(n["M4"] + m)
    assert p["ZZ1R"] == pytest.approx(n["ZZ1R"] + 0.25 * m)  # d2² m
    assert p["ZZ2R"] == pytest.approx(n["ZZ2R"] + 0.09 * m)  # d3² m
    assert p["MX2R"] == pytest.approx(n["MX2R"] + 0.3 * m)  # d3 m
    for key in ("ZZ3R", "MX3R", "MY3R", "Ia4"):  # a point mass on the axis of joint 3
        assert p[key] == pytest.approx(n[key], abs=1e-15)
    assert sp.gravity(plant, np.zeros(4))[3] == pytest.approx((n["M4"] + m) * 9.81)


def test_offset_payload_adds_first_moments(scara):
    plant = scara_plant(scara, payload=Payload(mass=0.2, offset=(0.05, 0.0, 0.0), radius=0.01))
    assert plant.parameters["MX3R"] == pytest.approx(scara.parameters["MX3R"] + 0.2 * 0.05)
    assert plant.parameters["ZZ3R"] == pytest.approx(scara.parameters["ZZ3R"] + 0.2 * (0.05**2 + 0.4 * 0.01**2))


def test_bad_payload():
    with pytest.raises(sp.InvalidInputError, match="^mass: expected a payload mass > 0 kg"):
        Payload(mass=-1.0)
    with pytest.raises(sp.InvalidInputError, match="^offset: expected three finite coordinates"):
        Payload(mass=1.0, offset=(0.0, np.nan, 0.0))


def test_random_plants_are_valid_and_reproducible(scara):
    a = random_plants(scara, 8, seed=3)
    b = random_plants(scara, 8, seed=3)
    for (fa, pa), (fb, pb) in zip(a, b):
        assert fa == fb and pa.parameters == pb.parameters
        assert all(abs(f) <= 0.35 for f in fa.values())
        _valid(pa)
    with pytest.raises(sp.InvalidInputError, match="^fractions: expected one of"):
        perturb(dict(scara.parameters), {"ZZ9R": 0.1})


def test_plant_parameters_follow_the_plant_model(scara):
    plant = perturbed_plant(scara, {"ZZ1R": 0.2})
    assert plant.parameters_fn is scara_base_parameters
    plant.model.armature[1] = 0.01  # an in-place edit shows at the next access
    assert plant.parameters["Ia2"] == 0.01 and scara.parameters["Ia2"] == 0.0


def test_plant_of_another_robot_is_refused(example_robots):
    with pytest.raises(NotAScaraError, match="not a SCARA"):
        scara_plant(example_robots["ur5"], {"ZZ1R": 3.0})


def test_random_plants_refuses_a_count_it_could_never_finish(scara):
    """A count of 10**400 (what a fuzzer passes) is an error naming it, not a run that never ends."""
    for name, value in (("count", 10**400), ("count", MAX_PLANTS + 1), ("max_tries", MAX_TRIES + 1)):
        kwargs = {"count": 2, name: value}
        with pytest.raises(sp.InvalidInputError, match=rf"^{name}: expected an integer in \[") as info:
            random_plants(scara, **kwargs)
        assert info.value.argument == name
