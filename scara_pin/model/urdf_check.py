"""check_urdf: a URDF's structure, limits and physical consistency, with errors naming the link."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import InvalidInputError, PhysicalConsistencyError, URDFError, URDFInertialError
from .parameters import check_rigid_body

if TYPE_CHECKING:
    import yourdfpy


def check_urdf(path: str | os.PathLike[str] | None = None, *, xml: str | None = None) -> yourdfpy.URDF:
    """Parse a URDF with yourdfpy and check it; return the ``yourdfpy.URDF``.

    Checks: well-formed XML with a ``<robot>``; every joint names an existing parent and child
    link; one root link and no loop; joint axes non-zero; revolute and prismatic joints have
    limits with lower ≤ upper and non-negative velocity and effort; every ``<inertial>`` is
    massless (mass 0 and inertia 0, a frame link) or has mass > 0 and an inertia at the centre
    of mass that is positive definite and obeys the triangle inequality.

    Args:
        path: the file. Exactly one of ``path`` and ``xml`` is given.
        xml: the URDF text.

    Returns:
        The parsed ``yourdfpy.URDF`` (no scene graph, no meshes loaded).

    Raises:
        URDFError: malformed file; the message names the link or joint and the fault.
        URDFInertialError: impossible inertial parameters of a link (both a URDFError and a
            PhysicalConsistencyError, see :mod:`scara_pin.exceptions`).
    """
    import yourdfpy
    from lxml import etree

    source = str(path) if path is not None else "<string>"
    if (path is None) == (xml is None):
        raise InvalidInputError("path", path, "exactly one of path and xml")
    try:
        if xml is None:
            if not Path(path).is_file():
                raise InvalidInputError("path", str(path), "an existing URDF file")
            tree = etree.parse(str(path))
        else:
            tree = etree.parse(io.BytesIO(xml.encode()))
    except etree.XMLSyntaxError as exc:
        raise URDFError(source, None, f"not well-formed XML: {exc}") from None
    root = tree.getroot()
    if root.tag != "robot":
        raise URDFError(source, None, f"the root element is <{root.tag}>, expected <robot>")
    try:
        data = io.BytesIO(etree.tostring(root))
        urdf = yourdfpy.URDF.load(data, build_scene_graph=False, build_collision_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises plain exceptions on bad attributes
        raise URDFError(source, None, f"yourdfpy cannot parse it: {type(exc).__name__}: {exc}") from None
    robot = urdf.robot
    names = [link.name for link in robot.links]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise URDFError(source, sorted(dup)[0], "link defined more than once")
    children = set()
    for joint in robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in names:
                raise URDFError(source, joint.name, f"joint's {role} link {link!r} is not defined")
        if joint.child in children:
            raise URDFError(source, joint.child, "link is the child of more than one joint (a loop)")
        children.add(joint.child)
        if joint.type in ("revolute", "prismatic", "continuous"):
            axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
            if not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0:
                raise URDFError(source, joint.name, f"joint axis must be a finite non-zero vector, got {axis.tolist()}")
        if joint.type in ("revolute", "prismatic"):
            lim = joint.limit
            if lim is None:
                raise URDFError(source, joint.name, f"{joint.type} joint needs a <limit> element")
            lo, hi = lim.lower, lim.upper
            if lo is None or hi is None or not lo <= hi:
                raise URDFError(
                    source, joint.name, f"joint limits must satisfy lower ≤ upper, got lower={lo}, upper={hi}"
                )
            for attr in ("velocity", "effort"):
                val = getattr(lim, attr)
                if val is not None and not val >= 0:
                    raise URDFError(source, joint.name, f"joint {attr} limit must be ≥ 0, got {val}")
    roots = [n for n in names if n not in children]
    if len(roots) != 1:
        raise URDFError(source, None, f"expected exactly one root link, found {roots}")
    for link in robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        i = np.asarray(inertial.inertia, dtype=float)
        mass = float(inertial.mass) if inertial.mass is not None else float("nan")
        rot = inertial.origin[:3, :3] if inertial.origin is not None else np.eye(3)
        try:
            check_rigid_body(link.name, mass, rot @ i @ rot.T, source=source, allow_massless=True)
        except PhysicalConsistencyError as exc:
            raise URDFInertialError(exc.source, exc.element, exc.fault, value=exc.value) from exc
    return urdf
