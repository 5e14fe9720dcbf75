"""The SCARA model: URDF generation, structure, base parameters (Table 1), free choices."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from numerics import random_configuration, random_state, rng

import scara_pin as sp
from scara_pin.exceptions import NotAScaraError, PhysicalConsistencyError
from scara_pin.model.parameters import (
    BASE_PARAMETER_NAMES,
    EXTRA_BASE,
    NOMINAL_BASE,
    TABLE1,
    replace_free,
    scara_link_inertias,
)
from scara_pin.model.scara import load_scara_from_xml, scara_geometry
from scara_pin.model.scara_urdf import scara_urdf_xml


def test_committed_urdf_equals_generator(repo):
    assert (repo / "urdf" / "scara.urdf").read_text() == scara_urdf_xml()


def test_joint_structure(scara):
    m = scara.model
    assert [m.joints[i].shortname() for i in range(1, m.njoints)] == [
        "JointModelRZ",
        "JointModelRZ",
        "JointModelRZ",
        "JointModelPZ",
    ]
    assert scara.joint_names == ["joint1", "joint2", "joint3", "joint4"]
    # revolute, not continuous: finite limits, realistic velocity and effort limits
    assert np.all(np.isfinite(m.lowerPositionLimit)) and np.all(m.lowerPositionLimit < m.upperPositionLimit)
    assert np.all(m.velocityLimit > 0) and np.all(m.effortLimit > 0)


def _tool(robot, q):
    pin.framesForwardKinematics(robot.model, robot.data, np.asarray(q, float))
    return robot.data.oMf[robot.tool_frame_id].translation.copy()


def test_tool_at_q0_stretched_along_x(scara):
    p = _tool(scara, np.zeros(4))
    assert np.hypot(p[0], p[1]) == pytest.approx(0.8, abs=1e-12)
    assert p[1] == pytest.approx(0.0, abs=1e-12) and p[0] > 0


def test_geometry_d2_d3(scara):
    d2, d3 = scara_geometry(scara)
    assert (d2, d3) == (0.5, 0.3)
    gen = rng(1)
    for _ in range(20):
        q = random_configuration(scara, gen)
        p = _tool(scara, q)
        expected = [0.5 * np.cos(q[0]) + 0.3 * np.cos(q[0] + q[1]), 0.5 * np.sin(q[0]) + 0.3 * np.sin(q[0] + q[1])]
        np.testing.assert_allclose(p[:2], expected, atol=1e-12)


def test_q4_positive_moves_tool_up(scara):
    z0 = _tool(scara, [0.3, -0.4, 0.2, 0.0])[2]
    z1 = _tool(scara, [0.3, -0.4, 0.2, 0.05])[2]
    assert z1 - z0 == pytest.approx(0.05, abs=1e-12)


def test_pinocchio_tool_equals_yourdfpy(scara, repo):
    urdf = yourdfpy.URDF.load(str(repo / "urdf" / "scara.urdf"), load_meshes=False)
    gen = rng(2)
    for _ in range(25):
        q = random_configuration(scara, gen)
        urdf.update_cfg(dict(zip(scara.joint_names, q)))
        expected = urdf.get_transform("tool", "base_link")
        pin.framesForwardKinematics(scara.model, scara.data, q)
        pose = scara.data.oMf[scara.tool_frame_id]
        np.testing.assert_allclose(pose.translation, expected[:3, 3], atol=1e-12)
        np.testing.assert_allclose(pose.rotation, expected[:3, :3], atol=1e-12)


def test_base_parameters_equal_table1(scara):
    base = sp.scara_base_parameters(scara)
    assert tuple(base) == BASE_PARAMETER_NAMES
    for name, value in TABLE1.items():
        assert base[name] == pytest.approx(value, rel=1e-12, abs=1e-15), name
    for name, value in EXTRA_BASE.items():
        assert base[name] == pytest.approx(value, rel=1e-12, abs=1e-15), name
    assert dict(scara.parameters) == base


def test_regressor_columns_are_the_base_parameters():
    """The closed-form regressor's columns name exactly the eleven base parameters (once an
    import-time assert in scara_regressor)."""
    from scara_pin.model import scara_regressor as sr

    assert sorted(sr.COLUMNS) == sorted(BASE_PARAMETER_NAMES) and len(set(sr.COLUMNS)) == len(sr.COLUMNS)


def test_armature_set_by_loader(scara):
    np.testing.assert_array_equal(scara.model.armature, [0.0, 0.0, 0.0, NOMINAL_BASE["Ia4"]])


def test_every_link_is_physically_valid(scara):
    for j in range(1, scara.model.njoints):
        inertia = scara.model.inertias[j]
        assert inertia.mass > 0
        eig = np.linalg.eigvalsh(inertia.inertia)
        assert eig[0] > 0
        assert eig[2] <= eig[0] + eig[1]


@pytest.mark.parametrize(
    "free",
    [
        dict(m2=2.0),
        dict(m3=0.58, m2=2.0),
        dict(m1=3.0, c1_xy=(0.1, 0.05)),
        dict(com_z=(0.1, 0.2, -0.3, -0.05)),
        dict(xx_fraction=0.5, yy_fraction=0.6),
        dict(tool_radius=0.03, tool_length=0.1),
    ],
)
def test_free_choices_do_not_change_the_dynamics(scara, free):
    """Whatever the free standard parameters, equal base parameters give equal torques: the
    grouping of scara_pin.model.parameters is complete."""
    other = load_scara_from_xml(scara_urdf_xml(free=replace_free(**free)), armature=scara.model.armature)
    assert other.parameters == pytest.approx(scara.parameters, rel=1e-12, abs=1e-15)
    gen = rng(3)
    for _ in range(10):
        q, v, a = random_state(scara, gen)
        np.testing.assert_allclose(
            sp.inverse_dynamics(other, q, v, a), sp.inverse_dynamics(scara, q, v, a), rtol=1e-10, atol=1e-12
        )


@pytest.mark.parametrize("name", BASE_PARAMETER_NAMES)
def test_each_base_parameter_changes_the_dynamics(scara, name):
    """Each base parameter is identifiable: changing it alone changes some torque."""
    base = dict(NOMINAL_BASE)
    base[name] += 0.01
    links, arm = scara_link_inertias(base)
    other = load_scara_from_xml(scara_urdf_xml(base), armature=arm)
    assert other.parameters[name] == pytest.approx(base[name], rel=1e-12)
    gen = rng(4)
    diffs = []
    for _ in range(5):
        q, v, a = random_state(scara, gen)
        diffs.append(np.abs(sp.inverse_dynamics(other, q, v, a) - sp.inverse_dynamics(scara, q, v, a)).max())
    assert max(diffs) > 1e-4


def test_table1_bounds_the_distal_mass():
    """M3 + M4 < 0.7 kg (ZZ2 > 0) and, with link 4 on the axis, M3 > 0.05 / (ZZ3R - ZZ4) ≈ 0.5 kg."""
    with pytest.raises(PhysicalConsistencyError, match="link3"):
        scara_link_inertias(free=replace_free(m3=0.49))
    with pytest.raises(PhysicalConsistencyError, match="link2"):
        scara_link_inertias(free=replace_free(m3=0.61))  # m34 = 0.71 > 0.7
    scara_link_inertias(free=replace_free(m3=0.51))
    scara_link_inertias(free=replace_free(m3=0.59, m2=3.0))  # a heavier link 2 holds MX2 = 0.035 kg·m


def test_gravity_acts_on_joint4_only(scara):
    gen = rng(5)
    for _ in range(10):
        q = random_configuration(scara, gen)
        np.testing.assert_allclose(sp.gravity(scara, q), [0, 0, 0, NOMINAL_BASE["M4"] * 9.81], atol=1e-12)


def test_parameters_are_read_only(scara):
    with pytest.raises(TypeError):
        scara.parameters["M4"] = 1.0  # type: ignore[index]
    with pytest.raises(AttributeError):
        scara.parameters = {}  # type: ignore[misc]


def test_parameters_follow_in_place_edits_of_the_model(scara):
    """Never stale: derived from model.inertias and model.armature at every access."""
    robot = scara.copy(name="edited")
    before = dict(robot.parameters)
    robot.model.armature[3] = 0.06
    link4 = robot.model.inertias[4]
    robot.model.inertias[4] = pin.Inertia(2 * link4.mass, link4.lever, link4.inertia)
    after = robot.parameters
    assert after["Ia4"] == 0.06 and after["M4"] == pytest.approx(2 * before["M4"], rel=1e-12)
    assert dict(after) == sp.scara_base_parameters(robot)
    assert dict(scara.parameters) == before  # the copy has its own model


def test_parameters_of_a_plain_urdf_robot_are_empty(repo):
    robot = sp.load_urdf(repo / "urdf" / "scara.urdf", tool_frame="tool")
    assert dict(robot.parameters) == {}
    assert dict(robot.copy().parameters) == {}


def test_load_scara_of_another_robot_says_not_a_scara():
    from example_robot_data.robots_loader import ROBOTS

    ur5 = ROBOTS["ur5"]().df_path
    with pytest.raises(sp.InvalidInputError, match=r"^robot: expected a SCARA chain .*not a SCARA: joints") as info:
        sp.load_scara(ur5)
    assert isinstance(info.value, NotAScaraError)
    assert info.value.robot == "scara" and "JointModelRY" in info.value.found
