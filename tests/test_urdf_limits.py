"""Large, deep, looped, mimic and massless URDFs: refused with a named error before Pinocchio sees them.

Issue 13, items 4, 6 and 10: a 4000-link chain crashed the process inside Pinocchio's parser;
check_urdf was quadratic; self-joints and detached cycles passed "no loop"; <mimic> joints
were ignored; a moving link without mass passed and forward dynamics returned NaN;
``<inertial>`` without ``<inertia>`` and ``load_urdf(None)`` raised unnamed exceptions.
"""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import scara_pin as sp
from scara_pin.exceptions import (
    URDFError,
    URDFInertialError,
    URDFLimitError,
    URDFLoopError,
    URDFMasslessBodyError,
    URDFMimicError,
)
from scara_pin.model import check_urdf
from scara_pin.model import urdf_check as uc
from scara_pin.model.scara_urdf import scara_urdf_xml

INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'


def joint(name, parent, child, kind="revolute", extra=""):
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind in ("revolute", "prismatic") else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>{limit}{extra}</joint>'
    )


def chain(n, *, inertial=INERTIAL):
    """A chain of n links (l0 the massless base) and n − 1 revolute joints."""
    parts = ['<robot name="chain">', '<link name="l0"/>']
    for i in range(1, n):
        parts += [f'<link name="l{i}">{inertial}</link>', joint(f"j{i}", f"l{i - 1}", f"l{i}")]
    return "\n".join([*parts, "</robot>"])


def robot(*body):
    return "\n".join(['<robot name="r">', *body, "</robot>"])


def write(tmp_path, text, name="robot.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


# --- 4. size and depth limits --------------------------------------------------------------


def test_the_limits_are_stated_and_well_below_the_crash():
    """Pinocchio's parser crashed near 3,700 levels (8 MB stack), 500 (1 MB thread stack)."""
    assert uc.MAX_DEPTH <= 256 and uc.MAX_LINKS == uc.MAX_JOINTS == 5000 and uc.MAX_FILE_BYTES == 50 * 2**20


def test_a_4000_link_chain_is_refused_before_pinocchio_parses_it(tmp_path):
    path = write(tmp_path, chain(4000))
    with pytest.raises(URDFLimitError, match=r"depth: expected at most 256, got 257 \(Pinocchio's URDF parser") as info:
        sp.load_urdf(path)
    assert (info.value.quantity, info.value.count, info.value.limit) == ("depth", 257, uc.MAX_DEPTH)
    assert isinstance(info.value, URDFError)
    with pytest.raises(URDFLimitError, match="depth"):
        sp.load_urdf(path, check=False)  # the limits hold without the other checks


def test_the_deepest_allowed_chain_loads():
    text = chain(uc.MAX_DEPTH + 1)  # MAX_DEPTH joints from the root
    check_urdf(xml=text)
    with pytest.raises(URDFLimitError, match="depth"):
        check_urdf(xml=chain(uc.MAX_DEPTH + 2))


def test_too_many_links_or_joints_are_refused():
    links = "\n".join(f'<link name="l{i}"/>' for i in range(uc.MAX_LINKS + 1))
    with pytest.raises(URDFLimitError, match=r"links: expected at most 5000, got 5001"):
        check_urdf(xml=robot(links))
    joints = "\n".join(joint(f"j{i}", "a", "b") for i in range(uc.MAX_JOINTS + 1))
    with pytest.raises(URDFLimitError, match=r"joints: expected at most 5000, got 5001"):
        check_urdf(xml=robot('<link name="a"/><link name="b"/>', joints))


def test_a_wide_tree_of_many_links_loads():
    """The count limit is not the depth limit: 2000 links two levels deep load."""
    parts = ['<link name="base"/>']
    for i in range(1000):
        parts += [f'<link name="a{i}">{INERTIAL}</link>', joint(f"ja{i}", "base", f"a{i}")]
        parts += [f'<link name="b{i}">{INERTIAL}</link>', joint(f"jb{i}", f"a{i}", f"b{i}")]
    assert check_urdf(xml=robot(*parts)).robot.name == "r"


def test_a_file_over_the_size_limit_is_refused_unread(tmp_path):
    path = tmp_path / "big.urdf"
    with path.open("wb") as f:
        f.write(b'<robot name="r"><link name="a"/><!--')
        f.truncate(uc.MAX_FILE_BYTES + 1)  # sparse: no 50 MB written
    with pytest.raises(URDFLimitError, match=r"bytes: expected at most 52428800, got 52428801"):
        sp.load_urdf(path)


def test_a_deep_chain_crashes_pinocchio_in_a_subprocess_only():
    """The reason for the depth limit, measured where a crash cannot take the test run down.

    Pinocchio itself (not scara-pin) on a 1200-link chain in a thread with a 1 MB stack: the
    child process dies of a signal (a segmentation fault) instead of raising.
    """
    code = textwrap.dedent(
        f"""
        import resource, threading, pinocchio as pin
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # no core file
        xml = {chain(1200)!r}
        threading.stack_size(1024 * 1024)
        t = threading.Thread(target=lambda: pin.buildModelFromXML(xml))
        t.start(); t.join()
        print("loaded")
        """
    )
    proc = subprocess.run([sys.executable, "-"], input=code, capture_output=True, text=True, timeout=120)
    assert proc.returncode < 0 and "loaded" not in proc.stdout


# --- 4. check_urdf is linear: no timed test here (make bench shows the ratio) -----------------


def test_check_urdf_uses_no_quadratic_list_membership():
    """The old check called names.count(n) for every link and tested `link in names` (a list)."""
    import inspect

    src = inspect.getsource(uc)
    assert ".count(" not in src and "in names" not in src


# --- 6. every loop caught ------------------------------------------------------------------


def test_a_joint_from_a_link_to_itself_is_a_loop():
    text = robot('<link name="a"/>', f'<link name="b">{INERTIAL}</link>', joint("j", "a", "b"), joint("self", "b", "b"))
    with pytest.raises(URDFLoopError, match=r"'self': joint connects link 'b' to itself \(a loop\)"):
        check_urdf(xml=text)


def test_a_detached_cycle_is_a_loop():
    text = robot(
        '<link name="a"/>',
        *(f'<link name="{n}">{INERTIAL}</link>' for n in "bcd"),
        joint("j", "a", "b"),
        joint("cd", "c", "d"),
        joint("dc", "d", "c"),
    )
    with pytest.raises(URDFLoopError, match=r"'c': links \['c', 'd'\] are not reachable from the root link 'a'"):
        check_urdf(xml=text)


def test_a_cycle_through_every_link_has_no_root():
    text = robot(*(f'<link name="{n}">{INERTIAL}</link>' for n in "ab"), joint("ab", "a", "b"), joint("ba", "b", "a"))
    with pytest.raises(URDFLoopError, match=r"expected exactly one root link, found \[\]"):
        check_urdf(xml=text)


def test_a_link_with_two_parents_is_a_loop():
    text = scara_urdf_xml().replace('<parent link="link2"/>', '<parent link="link1"/>', 1)
    text = text.replace('<child link="link3"/>', '<child link="link2"/>', 1)
    with pytest.raises(URDFLoopError, match="link is the child of more than one joint"):
        check_urdf(xml=text)


def test_two_roots_are_refused():
    with pytest.raises(URDFError, match=r"expected exactly one root link, found \['a', 'b'\]"):
        check_urdf(xml=robot('<link name="a"/>', '<link name="b"/>'))


def test_duplicate_joint_names_are_refused():
    text = robot(
        '<link name="a"/>',
        *(f'<link name="{n}">{INERTIAL}</link>' for n in "bc"),
        joint("j", "a", "b"),
        joint("j", "b", "c"),
    )
    with pytest.raises(URDFError, match="'j': joint defined more than once"):
        check_urdf(xml=text)


# --- 6. mimic joints -------------------------------------------------------------------------


def _mimic(target):
    return robot(
        '<link name="a"/>',
        *(f'<link name="{n}">{INERTIAL}</link>' for n in "bc"),
        joint("j1", "a", "b"),
        joint("j2", "b", "c", extra=f'<mimic joint="{target}" multiplier="2" offset="0.1"/>'),
    )


def test_a_mimic_naming_a_missing_joint_is_always_refused(tmp_path):
    path = write(tmp_path, _mimic("nope"))
    for kwargs in ({}, {"mimic": True}, {"check": False, "mimic": True}):
        with pytest.raises(
            URDFMimicError, match=r"'j2': joint mimics 'nope', which is not a joint of the file"
        ) as info:
            sp.load_urdf(path, **kwargs)
        assert info.value.element == "j2" and info.value.mimicked == "nope"


def test_a_mimic_joint_is_refused_unless_asked_for(tmp_path):
    path = write(tmp_path, _mimic("j1"))
    with pytest.raises(URDFMimicError, match=r"'j2': joint mimics 'j1': <mimic> joints are refused unless mimic=True"):
        sp.load_urdf(path)


def test_mimic_true_loads_pinocchio_mimic_joints(tmp_path):
    """nv counts the primary joint only; M is 1 × 1; Pinocchio's ABA refuses such a model."""
    rob = sp.load_urdf(write(tmp_path, _mimic("j1")), mimic=True)
    assert (rob.nq, rob.nv) == (1, 1) and rob.model.joints[2].shortname() == "JointModelMimic"
    assert rob.joint_names == ["j1"]
    m = sp.mass_matrix(rob, np.zeros(1))
    assert m.shape == (1, 1) and m[0, 0] > 0
    with pytest.raises(sp.InvalidInputError, match="^robot: expected a model Pinocchio's ABA supports"):
        sp.forward_dynamics(rob, np.zeros(1), np.zeros(1), np.zeros(1))


def test_panda_loads_with_its_mimic_finger():
    panda = sp.load_example_robot("panda")
    assert panda.nv == 8  # 7 arm joints and finger 1; finger 2 mimics finger 1


# --- 6. moving bodies without mass -----------------------------------------------------------


@pytest.mark.parametrize(
    "inertial",
    ["", '<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'],
    ids=["no-inertial", "mass-0"],
)
def test_a_moving_link_without_mass_is_refused_naming_it(tmp_path, inertial):
    text = scara_urdf_xml()
    start = text.index('<link name="link3">')
    end = text.index("</link>", start)
    body = text[start:end]
    new = body[: body.index("<inertial>")] + inertial + body[body.index("</inertial>") + len("</inertial>") :]
    text = text[:start] + new + text[end:]
    with pytest.raises(
        URDFMasslessBodyError, match=r"'link3': the body moved by joint 'joint3' .* has no mass"
    ) as info:
        sp.load_urdf(write(tmp_path, text))
    assert info.value.element == "link3" and info.value.joint == "joint3"
    assert isinstance(info.value, URDFInertialError)


def test_massless_links_fixed_to_a_body_with_mass_are_allowed(example_robots):
    """UR5's ee_link and tool0 are massless frame links on fixed joints; their body has mass."""
    ur5 = example_robots["ur5"]
    assert np.all(np.isfinite(sp.forward_dynamics(ur5, np.zeros(6), np.zeros(6), np.zeros(6))))


def test_a_massless_link_with_a_massive_link_fixed_below_is_one_body():
    text = robot(
        '<link name="a"/>',
        '<link name="b"/>',
        f'<link name="c">{INERTIAL}</link>',
        joint("j", "a", "b"),
        joint("f", "b", "c", kind="fixed"),
    )
    check_urdf(xml=text)
    with pytest.raises(URDFMasslessBodyError, match=r"'b': .* \(this link and the links fixed to it \['c'\]\)"):
        check_urdf(xml=text.replace(INERTIAL, ""))


def test_a_massless_free_flyer_base_is_refused(tmp_path):
    path = write(tmp_path, chain(3))  # l0, the root, has no <inertial>: fine for a fixed base
    sp.load_urdf(path)
    with pytest.raises(URDFMasslessBodyError, match=r"'l0': the body moved by joint 'root_joint'"):
        sp.load_urdf(path, floating_base=True)


# --- 10. named errors instead of raw exceptions ----------------------------------------------


def test_inertial_without_inertia_is_named(tmp_path):
    text = scara_urdf_xml()
    m = re.compile(r"<inertia [^>]*/>").search(text, text.index('<link name="link2">'))
    text = text[: m.start()] + text[m.end() :]
    with pytest.raises(URDFInertialError, match=r"'link2': <inertial> has no <inertia"):
        sp.load_urdf(write(tmp_path, text))


@pytest.mark.parametrize("bad", [None, 3, b"robot.urdf", ["a"]])
def test_load_urdf_of_a_non_path_is_named(bad):
    with pytest.raises(sp.InvalidInputError, match=r"^path: expected a path \(str or os.PathLike\) to a URDF file"):
        sp.load_urdf(bad)


def test_check_urdf_of_non_text_is_named():
    with pytest.raises(sp.InvalidInputError, match="^xml: expected the URDF text, a str, got 'bytes'"):
        check_urdf(xml=b"<robot/>")
    with pytest.raises(sp.InvalidInputError, match="^path: expected exactly one of path and xml"):
        check_urdf()


def test_a_directory_is_not_a_urdf_file(tmp_path):
    with pytest.raises(sp.InvalidInputError, match="^path: expected an existing URDF file"):
        sp.load_urdf(tmp_path)


def test_errors_are_scara_pin_errors():
    for cls in (URDFLimitError, URDFLoopError, URDFMimicError, URDFMasslessBodyError):
        assert issubclass(cls, URDFError) and issubclass(cls, sp.ScaraPinError)
