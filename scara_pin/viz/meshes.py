"""The robot's visual geometry, with its mesh files kept inside the robot's own directories.

The viewer reads every mesh a URDF names and sends its bytes to the scene, which a live server
serves to any page that connects and which an exported page embeds. A URDF can name any file:
``/home/me/secret.obj``, ``file:///...``, ``../../x.stl`` or ``package://../../..``. So a mesh
is read only if it resolves (symbolic links followed, :func:`os.path.realpath`) inside the
URDF's own directory or one of the robot's ``package_dirs``; any other is refused with an
:class:`~scara_pin.exceptions.UnsafeMeshError` naming the file, before anything reads it,
unless the caller opts in with ``allow_outside=True``.

Pinocchio (``pin.buildGeomFromUrdf``) resolves the names: ``package://rest`` in each package
directory, an absolute path as itself, a relative one against the URDF's directory or a package
directory. It has no policy on where they may point, so this module checks twice: the names
the URDF writes, before Pinocchio reads the files (every place such a name can resolve to
must be inside), and the paths Pinocchio actually resolved (it also searches
``ROS_PACKAGE_PATH``), before any byte reaches the scene. A mesh Pinocchio cannot load raises a
:class:`~scara_pin.exceptions.MeshError` instead of the mesh loader's own exception.
"""

from __future__ import annotations

import os

import pinocchio as pin
from lxml import etree

from ..exceptions import MeshError, UnsafeMeshError
from ..model.robot import Robot, as_robot

_PACKAGE, _FILE = "package://", "file://"


def allowed_dirs(robot: Robot) -> tuple[str, ...]:
    """Where the robot's meshes may be: its URDF's directory and its package directories.

    Args:
        robot: the robot (from a URDF file).

    Returns:
        The directories, symbolic links resolved, without repeats.
    """
    as_robot("robot", robot)
    dirs = [os.path.dirname(os.path.abspath(robot.source)), *robot.package_dirs]
    return tuple(dict.fromkeys(os.path.realpath(d) for d in dirs))


def mesh_names(urdf: str) -> list[str]:
    """The ``filename`` of every ``<mesh>`` of a ``<visual>`` in a URDF file, as written.

    Args:
        urdf: the URDF file (already checked by :func:`scara_pin.load_urdf`).

    Returns:
        The names, in document order.
    """
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
    root = etree.parse(urdf, parser).getroot()
    return [str(m.get("filename", "")) for m in root.iterfind(".//visual//mesh")]


def candidates(name: str, urdf: str, package_dirs: tuple[str, ...]) -> list[str]:
    """Every file a mesh name can resolve to (symbolic links followed), as Pinocchio looks.

    Args:
        name: the mesh's filename as the URDF writes it.
        urdf: the URDF file.
        package_dirs: the robot's package directories.

    Returns:
        The existing candidates, or all of them if none exists.
    """
    here = os.path.dirname(os.path.abspath(urdf))
    if name.startswith(_PACKAGE):
        rest = name[len(_PACKAGE) :]
        paths = [os.path.join(d, rest) for d in package_dirs] or [os.path.join(here, rest)]
    else:
        path = name[len(_FILE) :] if name.startswith(_FILE) else name
        paths = [path] if os.path.isabs(path) else [os.path.join(d, path) for d in (here, *package_dirs)]
    resolved = [os.path.realpath(p) for p in paths]
    return [p for p in resolved if os.path.exists(p)] or resolved


def _inside(path: str, dirs: tuple[str, ...]) -> bool:
    return any(os.path.commonpath([path, d]) == d for d in dirs)


def check_mesh_names(robot: Robot) -> None:
    """Refuse any ``<visual>`` mesh of the robot's URDF that can resolve outside :func:`allowed_dirs`.

    Args:
        robot: the robot (from a URDF file).

    Raises:
        UnsafeMeshError: a mesh resolves outside; the message names it and where it resolves.
    """
    as_robot("robot", robot)
    dirs = allowed_dirs(robot)
    for name in mesh_names(robot.source):
        for path in candidates(name, robot.source, robot.package_dirs):
            if not _inside(path, dirs):
                raise UnsafeMeshError(robot.source, name, path, dirs)


def visual_model(robot: Robot, *, allow_outside: bool = False) -> pin.GeometryModel:
    """The robot's visual geometry (``pin.buildGeomFromUrdf``), its meshes checked first.

    Args:
        robot: the robot (from a URDF file).
        allow_outside: read meshes wherever they resolve (the explicit opt-in).

    Returns:
        The visual ``pin.GeometryModel``.

    Raises:
        UnsafeMeshError: a mesh resolves outside :func:`allowed_dirs` (unless ``allow_outside``).
        MeshError: Pinocchio cannot load a mesh (missing file, unknown format).
    """
    as_robot("robot", robot)
    if not allow_outside:
        check_mesh_names(robot)
    try:
        model = pin.buildGeomFromUrdf(
            robot.model, robot.source, pin.GeometryType.VISUAL, package_dirs=list(robot.package_dirs)
        )
    except (ValueError, RuntimeError) as exc:
        reason = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        named = [n for n in mesh_names(robot.source) if n in reason]  # the loader names the file
        name = named[0] if named else ""
        raise MeshError(robot.source, name or robot.source, "visual meshes that Pinocchio can load", reason) from None
    if not allow_outside:
        dirs = allowed_dirs(robot)
        for geometry in model.geometryObjects:
            path = geometry.meshPath
            if os.path.isabs(path) and not _inside(os.path.realpath(path), dirs):
                raise UnsafeMeshError(robot.source, path, os.path.realpath(path), dirs)
    return model


__all__ = ["allowed_dirs", "candidates", "check_mesh_names", "mesh_names", "visual_model"]
