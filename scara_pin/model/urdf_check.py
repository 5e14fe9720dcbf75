"""check_urdf: a URDF's size, structure, limits and physical consistency, with errors naming the link.

Limits
------
A file is refused, with a :class:`~scara_pin.exceptions.URDFLimitError`, before Pinocchio or
yourdfpy sees it, when it has more than :data:`MAX_FILE_BYTES` bytes, :data:`MAX_LINKS` links,
:data:`MAX_JOINTS` joints, or a chain deeper than :data:`MAX_DEPTH` joints from the root.

- Depth: Pinocchio's URDF parser (urdfdom, then Pinocchio's tree walk) recurses once per link
  along a chain, about 2.2 kB of C stack a level. A chain of 3,500 links loads and one of
  3,800 crashes the whole process (a segmentation fault, no Python exception) with the 8 MB
  stack of Linux's main thread; in a thread with a 1 MB stack the crash comes near 500 links,
  with 2 MB near 950. 256 stays below all three, and above any real robot (a humanoid is about
  15 joints deep, a 100-segment snake 100).
- Count: the recursion follows depth, not count (a 20,000-link star loads), so the count
  bounds time and memory only: 5,000 links take about 0.5 s to check and load.
- Size: 50 MB bounds what lxml reads into memory before anything is counted.

Structure
---------
The joints must form one tree: link and joint names unique, every joint's parent and child
defined, each link the child of at most one joint and of no joint whose parent is itself, one
root, every link reachable from it (a cycle detached from the tree has no root of its own and
would be dropped by Pinocchio without a word); a :class:`~scara_pin.exceptions.URDFLoopError`
otherwise. Every check is one pass over the links or joints with dicts and sets, so the
checking time is linear in the file's size (``benchmarks/bench_urdf.py`` shows the ratio).

Mimic joints
------------
A ``<mimic>`` joint naming a joint the file lacks is always refused
(:class:`~scara_pin.exceptions.URDFMimicError`). Others are refused too unless the caller
passes ``mimic=True``: Pinocchio 4.1 ignores the tag by default (the joint becomes an
independent degree of freedom, silently), and with ``buildModelFromUrdf(..., mimic=True)``
builds a ``JointModelMimic``, whose velocity is the primary joint's times the multiplier: nv
counts only the primary joints, and Pinocchio's ABA (forward dynamics, the simulator) and its
joint-torque regressor refuse such a model ("This algorithm does not support Joint Mimic
type"); M, RNEA, C and G work.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import (
    InvalidInputError,
    PhysicalConsistencyError,
    URDFError,
    URDFInertialError,
    URDFLimitError,
    URDFLoopError,
    URDFMasslessBodyError,
    URDFMimicError,
)
from .parameters import check_rigid_body

if TYPE_CHECKING:
    import yourdfpy
    from lxml import etree

#: Largest URDF file (or text, UTF-8 encoded) [bytes]: bounds what is read before counting.
MAX_FILE_BYTES = 50 * 1024 * 1024
#: Most ``<link>`` elements in a URDF (bounds the time and memory of checking and loading).
MAX_LINKS = 5000
#: Most ``<joint>`` elements in a URDF.
MAX_JOINTS = 5000
#: Most joints from the root to any link. Pinocchio's parser recurses once per level and
#: crashes the process near 3,700 levels (8 MB stack) or 500 (1 MB thread stack).
MAX_DEPTH = 256

_DEPTH_REASON = (
    "Pinocchio's URDF parser recurses once per level of the tree and crashes the process "
    "near 3,700 levels with an 8 MB stack, near 500 in a thread with a 1 MB stack"
)
_COUNT_REASON = "the limit bounds the time and memory of checking and loading a URDF"


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    parent: str
    child: str


@dataclass(frozen=True)
class _Tree:
    """The checked tree: its root, each link's parent joint, each link's child joints."""

    root: str
    parent_joint: dict[str, _Joint]
    child_joints: dict[str, list[_Joint]]

    def breadth_first(self) -> Iterator[str]:
        """The links, the root first, each after its parent."""
        queue = [self.root]
        for link in queue:  # the list grows while it is walked: one pass, linear
            yield link
            queue.extend(j.child for j in self.child_joints.get(link, ()))


def check_urdf(
    path: str | os.PathLike[str] | None = None, *, xml: str | None = None, mimic: bool = False
) -> yourdfpy.URDF:
    """Parse a URDF with yourdfpy and check it; return the ``yourdfpy.URDF``.

    Checks, in order (module docstring): size and depth limits; well-formed XML with a
    ``<robot>``; the joints form one tree (unique names, defined links, one parent per link,
    no joint from a link to itself, one root, every link reachable); no ``<mimic>`` (with
    ``mimic``: none naming a missing joint); joint axes
    non-zero; revolute and prismatic joints have limits with lower ≤ upper and non-negative
    velocity and effort; every ``<inertial>`` has a ``<mass>`` and an ``<inertia>`` and is
    massless (mass 0 and inertia 0, a frame link) or has mass > 0 and an inertia at the centre
    of mass that is positive definite and obeys the triangle inequality; every body moved by
    a joint that is not fixed (its link and the links fixed to it) has mass > 0. Linear in the
    number of links.

    Args:
        path: the file. Exactly one of ``path`` and ``xml`` is given.
        xml: the URDF text.
        mimic: accept ``<mimic>`` joints that name a joint of the file (to be loaded as
            Pinocchio's mimic joints, see the module docstring).

    Returns:
        The parsed ``yourdfpy.URDF`` (no scene graph, no meshes loaded).

    Raises:
        InvalidInputError: ``path`` is not a path to an existing file, ``xml`` is not text.
        URDFLimitError: the file is larger or deeper than the limits (module docstring).
        URDFLoopError: the joints do not form one tree.
        URDFMimicError: a ``<mimic>`` joint (without ``mimic``), or one naming a missing joint.
        URDFMasslessBodyError: a moving body without mass.
        URDFError: malformed file; the message names the link or joint and the fault.
        URDFInertialError: impossible inertial parameters of a link (both a URDFError and a
            PhysicalConsistencyError, see :mod:`scara_pin.exceptions`).
    """
    import yourdfpy
    from lxml import etree

    source, root = _read(path, xml)
    tree = _check_tree(source, root, mimic)
    try:
        data = io.BytesIO(etree.tostring(root))
        urdf = yourdfpy.URDF.load(data, build_scene_graph=False, build_collision_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises plain exceptions on bad attributes
        raise URDFError(source, None, f"yourdfpy cannot parse it: {type(exc).__name__}: {exc}") from None
    robot = urdf.robot
    for joint in robot.joints:
        _check_joint(source, joint)
    masses = {}
    for link in robot.links:
        masses[link.name] = _check_inertial(source, link)
    _check_moving_bodies_have_mass(source, tree, masses)
    return urdf


def check_urdf_limits(path: str | os.PathLike[str], *, mimic: bool = False) -> None:
    """Only the limits and the tree structure of :func:`check_urdf` (lxml, no yourdfpy).

    What :func:`~scara_pin.model.robot.load_urdf` runs with ``check=False``: enough that
    Pinocchio's parser cannot crash the process on the file's size or depth.

    Args:
        path: the URDF file.
        mimic: accept ``<mimic>`` joints that name a joint of the file.

    Raises:
        InvalidInputError, URDFLimitError, URDFLoopError, URDFMimicError, URDFError: as
            :func:`check_urdf`.
    """
    source, root = _read(path, None)
    _check_tree(source, root, mimic)


def _read(path: object, xml: object) -> tuple[str, etree._Element]:
    """(source, root element) of a file or a text, size-checked, with a ``<robot>`` root."""
    from lxml import etree

    if (path is None) == (xml is None):
        raise InvalidInputError("path", path, "exactly one of path and xml")
    if path is not None:
        if not isinstance(path, str | os.PathLike):
            raise InvalidInputError("path", path, "a path (str or os.PathLike) to a URDF file")
        source = os.fspath(path)
        if not isinstance(source, str) or not Path(source).is_file():
            raise InvalidInputError("path", str(path), "an existing URDF file")
        try:
            size = os.stat(source).st_size
        except OSError as exc:
            raise InvalidInputError("path", source, "a readable URDF file", str(exc)) from None
    else:
        if not isinstance(xml, str):
            raise InvalidInputError("xml", type(xml).__name__, "the URDF text, a str")
        source = "<string>"
        size = len(xml.encode())
    if size > MAX_FILE_BYTES:
        raise URDFLimitError(source, "bytes", size, MAX_FILE_BYTES, "the limit bounds what is read into memory")
    try:
        if xml is None:
            doc = etree.parse(source)
        else:
            doc = etree.parse(io.BytesIO(xml.encode()))
    except etree.XMLSyntaxError as exc:
        raise URDFError(source, None, f"not well-formed XML: {exc}") from None
    except OSError as exc:
        raise InvalidInputError("path", source, "a readable URDF file", str(exc)) from None
    root = doc.getroot()
    if root.tag != "robot":
        raise URDFError(source, None, f"the root element is <{root.tag}>, expected <robot>")
    return source, root


def _name(source: str, element: etree._Element, what: str) -> str:
    name = element.get("name")
    if not name:
        raise URDFError(source, None, f"a <{what}> without a name attribute (line {element.sourceline})")
    return name


def _link_of(source: str, joint: str, element: etree._Element, role: str) -> str:
    sub = element.find(role)
    link = sub.get("link") if sub is not None else None
    if not link:
        raise URDFError(source, joint, f'joint needs a <{role} link="…"/> element')
    return link


def _check_tree(source: str, root: etree._Element, mimic: bool) -> _Tree:
    """Counts, names, the tree and its depth, and mimic joints, from the XML alone (linear)."""
    link_elements = root.findall("link")
    joint_elements = root.findall("joint")
    if len(link_elements) > MAX_LINKS:
        raise URDFLimitError(source, "links", len(link_elements), MAX_LINKS, _COUNT_REASON)
    if len(joint_elements) > MAX_JOINTS:
        raise URDFLimitError(source, "joints", len(joint_elements), MAX_JOINTS, _COUNT_REASON)
    links: set[str] = set()
    for element in link_elements:
        name = _name(source, element, "link")
        if name in links:
            raise URDFError(source, name, "link defined more than once")
        links.add(name)
    joints: dict[str, etree._Element] = {}
    parent_joint: dict[str, _Joint] = {}
    child_joints: dict[str, list[_Joint]] = {}
    for element in joint_elements:
        name = _name(source, element, "joint")
        if name in joints:
            raise URDFError(source, name, "joint defined more than once")
        joints[name] = element
        joint = _Joint(
            name,
            element.get("type", ""),
            _link_of(source, name, element, "parent"),
            _link_of(source, name, element, "child"),
        )
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise URDFError(source, name, f"joint's {role} link {link!r} is not defined")
        if joint.parent == joint.child:
            raise URDFLoopError(source, name, f"joint connects link {joint.child!r} to itself (a loop)")
        if joint.child in parent_joint:
            raise URDFLoopError(source, joint.child, "link is the child of more than one joint (a loop)")
        parent_joint[joint.child] = joint
        child_joints.setdefault(joint.parent, []).append(joint)
    roots = [n for n in links if n not in parent_joint]
    if len(roots) != 1:
        cls = URDFLoopError if not roots else URDFError
        raise cls(source, None, f"expected exactly one root link, found {sorted(roots)}")
    tree = _Tree(roots[0], parent_joint, child_joints)
    depth = {tree.root: 0}
    for link in tree.breadth_first():
        for joint in child_joints.get(link, ()):
            d = depth[joint.child] = depth[link] + 1
            if d > MAX_DEPTH:
                raise URDFLimitError(source, "depth", d, MAX_DEPTH, _DEPTH_REASON)
    if len(depth) != len(links):
        detached = sorted(links - depth.keys())
        raise URDFLoopError(
            source,
            detached[0],
            f"links {detached[:5]}{' …' if len(detached) > 5 else ''} are not reachable from the root link "
            f"{tree.root!r}: they form a cycle detached from the tree (Pinocchio would drop them)",
        )
    for name, element in joints.items():
        tag = element.find("mimic")
        if tag is not None:
            target = tag.get("joint")
            if target not in joints or target == name:
                what = "itself" if target == name else "not a joint of the file"
                raise URDFMimicError(source, name, target, f"joint mimics {target!r}, which is {what}")
            if not mimic:
                raise URDFMimicError(
                    source,
                    name,
                    target,
                    f"joint mimics {target!r}: <mimic> joints are refused unless mimic=True, which loads them as "
                    "Pinocchio's mimic joints (nv counts only the primary joints; Pinocchio 4.1 has no forward "
                    "dynamics or torque regressor for them)",
                )
    return tree


_MOVING_TYPES = ("revolute", "prismatic", "continuous")


def _check_joint(source: str, joint: yourdfpy.Joint) -> None:
    """Axis and limits of one joint."""
    if joint.type in _MOVING_TYPES:
        axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
        if not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0:
            raise URDFError(source, joint.name, f"joint axis must be a finite non-zero vector, got {axis.tolist()}")
    if joint.type in ("revolute", "prismatic"):
        lim = joint.limit
        if lim is None:
            raise URDFError(source, joint.name, f"{joint.type} joint needs a <limit> element")
        lo, hi = lim.lower, lim.upper
        if lo is None or hi is None or not lo <= hi:
            raise URDFError(source, joint.name, f"joint limits must satisfy lower ≤ upper, got lower={lo}, upper={hi}")
        for attr in ("velocity", "effort"):
            val = getattr(lim, attr)
            if val is not None and not val >= 0:
                raise URDFError(source, joint.name, f"joint {attr} limit must be ≥ 0, got {val}")


def _check_inertial(source: str, link: yourdfpy.Link) -> float:
    """Check a link's ``<inertial>``; return its mass [kg] (0 without one)."""
    inertial = link.inertial
    if inertial is None:
        return 0.0
    if inertial.mass is None:
        raise URDFInertialError(source, link.name, '<inertial> has no <mass value="…"/>')
    if inertial.inertia is None:
        raise URDFInertialError(source, link.name, "<inertial> has no <inertia ixx=… izz=…/>")
    i = np.asarray(inertial.inertia, dtype=float)
    mass = float(inertial.mass)
    rot = inertial.origin[:3, :3] if inertial.origin is not None else np.eye(3)
    try:
        check_rigid_body(link.name, mass, rot @ i @ rot.T, source=source, allow_massless=True)
    except PhysicalConsistencyError as exc:
        raise URDFInertialError(exc.source, exc.element, exc.fault, value=exc.value) from exc
    return mass


def _check_moving_bodies_have_mass(source: str, tree: _Tree, masses: dict[str, float]) -> None:
    """Every body moved by a joint that is not fixed has mass > 0.

    A body is what Pinocchio merges: the link a moving joint carries and every link attached
    below it by fixed joints. The root's body is the fixed base (no joint moves it here; a
    free-flyer base is checked by :func:`~scara_pin.model.robot.load_urdf`).
    """
    head: dict[str, str] = {}
    body_mass: dict[str, float] = {}
    members: dict[str, list[str]] = {}
    for link in tree.breadth_first():
        joint = tree.parent_joint.get(link)
        h = link if joint is None or joint.type != "fixed" else head[joint.parent]
        head[link] = h
        body_mass[h] = body_mass.get(h, 0.0) + masses.get(link, 0.0)
        members.setdefault(h, []).append(link)
    for h, mass in body_mass.items():
        joint = tree.parent_joint.get(h)
        if joint is not None and not mass > 0:
            raise URDFMasslessBodyError(source, h, joint.name, tuple(members[h]))
