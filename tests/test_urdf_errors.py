"""Malformed or physically inconsistent URDFs give errors that name the link and the fault."""

from __future__ import annotations

import re

import pytest

import scara_pin as sp
from scara_pin.exceptions import NotAScaraError, PhysicalConsistencyError, URDFError, URDFInertialError
from scara_pin.model import check_urdf
from scara_pin.model.scara_urdf import scara_urdf_xml


def _write(tmp_path, text):
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    return path


def _replace_inertia(text, link, new):
    """Replace the <inertia .../> of one link."""
    start = text.index(f'<link name="{link}">')
    m = re.compile(r"<inertia [^>]*/>").search(text, start)
    return text[: m.start()] + new + text[m.end() :]


def test_committed_urdf_passes_the_checks(repo):
    check_urdf(repo / "urdf" / "scara.urdf")


def test_not_xml(tmp_path):
    with pytest.raises(URDFError, match="not well-formed XML"):
        sp.load_urdf(_write(tmp_path, "<robot name='x'><link name='a'></robot>"))


def test_wrong_root(tmp_path):
    with pytest.raises(URDFError, match="root element is <sdf>"):
        sp.load_urdf(_write(tmp_path, "<sdf/>"))


def test_missing_file(tmp_path):
    with pytest.raises(sp.InvalidInputError, match="^path: expected an existing URDF file"):
        sp.load_urdf(tmp_path / "nope.urdf")


def test_undefined_child_link(tmp_path):
    text = scara_urdf_xml().replace('<child link="link3"/>', '<child link="link9"/>')
    with pytest.raises(URDFError, match=r"'joint3': joint's child link 'link9' is not defined"):
        sp.load_urdf(_write(tmp_path, text))


def test_negative_mass_names_the_link(tmp_path):
    text = scara_urdf_xml()
    start = text.index('<link name="link2">')
    text = text[:start] + re.sub(r'<mass value="[^"]*"/>', '<mass value="-1.0"/>', text[start:], count=1)
    with pytest.raises(URDFError, match=r"'link2': mass must be finite and > 0 kg, got -1.0") as info:
        sp.load_urdf(_write(tmp_path, text))
    assert isinstance(info.value, URDFInertialError) and isinstance(info.value, PhysicalConsistencyError)
    assert info.value.element == "link2" and info.value.value == -1.0
    assert isinstance(info.value.__cause__, PhysicalConsistencyError)


def test_indefinite_inertia_names_the_link(tmp_path):
    text = _replace_inertia(
        scara_urdf_xml(), "link3", '<inertia ixx="0.01" ixy="0" ixz="0" iyy="-0.01" iyz="0" izz="0.01"/>'
    )
    with pytest.raises(
        PhysicalConsistencyError, match=r"'link3': inertia at the centre of mass is not positive definite"
    ):
        sp.load_urdf(_write(tmp_path, text))


def test_triangle_inequality_names_the_link(tmp_path):
    text = _replace_inertia(
        scara_urdf_xml(), "link1", '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="1.0"/>'
    )
    with pytest.raises(
        PhysicalConsistencyError, match=r"'link1': principal inertias .* violate the triangle inequality"
    ):
        sp.load_urdf(_write(tmp_path, text))


def test_inverted_limits_name_the_joint(tmp_path):
    text = scara_urdf_xml().replace('lower="-0.1" upper="0.1"', 'lower="0.1" upper="-0.1"')
    with pytest.raises(URDFError, match=r"'joint4': joint limits must satisfy lower ≤ upper"):
        sp.load_urdf(_write(tmp_path, text))


def test_unknown_tool_frame(repo):
    with pytest.raises(sp.InvalidInputError, match="^tool_frame: expected a frame of the model"):
        sp.load_urdf(repo / "urdf" / "scara.urdf", tool_frame="gripper")


def test_not_a_scara(example_robots):
    with pytest.raises(NotAScaraError, match=r"^robot: expected a SCARA chain .*\(not a SCARA: joints \(") as info:
        sp.scara_base_parameters(example_robots["ur5"])
    assert isinstance(info.value, sp.InvalidInputError) and info.value.robot == "ur5"


def test_rotated_joint_frame_is_not_a_scara(tmp_path):
    text = scara_urdf_xml().replace(
        '<origin xyz="0.3 0 -0.06" rpy="0 0 0"/>', '<origin xyz="0.3 0 -0.06" rpy="0.1 0 0"/>'
    )
    with pytest.raises(NotAScaraError, match=r"not a SCARA: joint 3 is rotated"):
        sp.load_scara(_write(tmp_path, text))


def test_exception_tree():
    """A URDF's impossible inertial is both a bad file and an impossible body; an impossible
    parameter set alone is not a URDF error; not-a-SCARA is a bad argument."""
    assert issubclass(URDFInertialError, URDFError) and issubclass(URDFInertialError, PhysicalConsistencyError)
    assert not issubclass(PhysicalConsistencyError, URDFError)
    assert not issubclass(URDFError, PhysicalConsistencyError)
    assert issubclass(NotAScaraError, sp.InvalidInputError)
    for cls in (URDFError, PhysicalConsistencyError, NotAScaraError):
        assert issubclass(cls, sp.ScaraPinError) and issubclass(cls, ValueError)


def test_impossible_parameter_set_is_not_a_urdf_error():
    from scara_pin.model.parameters import scara_link_inertias

    with pytest.raises(PhysicalConsistencyError) as info:
        scara_link_inertias({"ZZ2R": 0.02})
    assert not isinstance(info.value, URDFError)
    assert info.value.source == "<parameters>" and info.value.element == "link2" and info.value.value < 0


def test_load_urdf_loads_the_scara_like_load_scara(repo, scara):
    robot = sp.load_urdf(repo / "urdf" / "scara.urdf", tool_frame="tool", armature=scara.model.armature)
    assert sp.scara_base_parameters(robot) == scara.parameters
