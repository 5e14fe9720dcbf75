"""Malformed or physically inconsistent URDFs give errors that name the link and the fault."""

from __future__ import annotations

import re

import pytest

import scara_pin as sp
from scara_pin.exceptions import PhysicalConsistencyError, URDFError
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
    with pytest.raises(PhysicalConsistencyError, match=r"'link2': mass must be finite and > 0 kg, got -1.0"):
        sp.load_urdf(_write(tmp_path, text))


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
    with pytest.raises(sp.InvalidInputError, match="^robot: expected a SCARA chain"):
        sp.scara_base_parameters(example_robots["ur5"])


def test_load_urdf_loads_the_scara_like_load_scara(repo, scara):
    robot = sp.load_urdf(repo / "urdf" / "scara.urdf", tool_frame="tool", armature=scara.model.armature)
    assert sp.scara_base_parameters(robot) == scara.parameters
