"""check_urdf: a URDF's size, structure, limits and physical consistency, with errors naming the link.

Limits
------
A file is refused, with a :class:`~scara_pin.exceptions.URDFLimitError`, before Pinocchio or
yourdfpy sees it, when it has more than :data:`MAX_FILE_BYTES` bytes, :data:`MAX_XML_DEPTH`
levels of XML nesting, :data:`MAX_LINKS` links, :data:`MAX_JOINTS` joints, or a chain deeper
than :data:`MAX_DEPTH` joints from the root; a model with more than :data:`MAX_DOF` degrees of
freedom is refused before its first ``pin.Data``.

- Depth: Pinocchio's URDF parser (urdfdom, then Pinocchio's tree walk) recurses once per link
  along a chain, about 2.2 kB of C stack a level. A chain of 3,500 links loads and one of
  3,800 crashes the whole process (a segmentation fault, no Python exception) with the 8 MB
  stack of Linux's main thread; in a thread with a 1 MB stack the crash comes near 500 links,
  with 2 MB near 950. 256 stays below all three, and above any real robot (a humanoid is about
  15 joints deep, a 100-segment snake 100). The caller's stack does not matter:
  :func:`~scara_pin.model.robot.load_urdf` runs Pinocchio's parser in a thread of its own with
  :data:`~scara_pin.model.robot.PARSER_STACK_BYTES` (8 MB) of stack, so 256 levels load even
  from a thread with 256 kB (Pinocchio alone crashes on them with 512 kB).
- Count: the recursion follows depth, not count (a 20,000-link star loads), so the count
  bounds time and memory only: 5,000 links take about 0.5 s to check and load.
- Degrees of freedom: :func:`~scara_pin.model.robot.load_urdf` refuses a model with more than
  :data:`MAX_DOF` (nv, a free-flyer base counted) once Pinocchio has built it, before any
  ``pin.Data`` exists: a Data holds second-order derivative tensors of nv³ entries, about
  64·nv³ bytes (measured: 140 MB at nv = 128, 1.1 GB at 256, 21 GB at 700), one per thread
  that uses the robot. A 4,999-link star of revolute joints passed every other limit and
  then failed with a MemoryError (or worse, the kernel's OOM killer) at its first Data.
- Size: 50 MB bounds what lxml reads into memory before anything is counted (a comment or a
  text of any length under it is read: lxml's own 10 MB limit on one text is lifted).

Parsing: what Pinocchio's parser sees
-------------------------------------
Pinocchio reads a URDF through urdfdom, which parses it with TinyXML2 and looks its elements up
by name (``FirstChildElement("link")``, ``Attribute("name")``). TinyXML2 knows no XML
namespaces, no DTD and no entities but the five predefined ones and character references, reads
UTF-8 only, keeps tabs and newlines inside attribute values, and nests at most 500 elements.
lxml, which the check uses, resolves namespaces, expands a DTD's entities and turns those tabs
into spaces: a file can spell itself so that the two see different robots (an element under a
default namespace, ``<link xmlns="urn:x">``, was invisible to the check and read by Pinocchio).
So the check first builds the document TinyXML2 sees, or refuses the file:

- an element whose name carries a prefix (``<x:link>``) is invisible to urdfdom, which asks for
  unprefixed names only: it is dropped with everything inside it, as are prefixed attributes;
- an unprefixed element is read by its local name, whatever default namespace it is in
  (``<robot xmlns="…">`` is a robot, as Pinocchio reads it);
- refused (:class:`~scara_pin.exceptions.URDFError`): a ``<!DOCTYPE>`` (a DTD and its
  entities), bytes that are not UTF-8, an XInclude or xacro element (includes and macros
  Pinocchio would not expand: run xacro first), a literal tab, newline or carriage return
  inside an attribute value (TinyXML2 keeps it where XML makes it a space, so a name could
  match in one parser and not in the other); an XML nesting deeper than :data:`MAX_XML_DEPTH`
  (:class:`~scara_pin.exceptions.URDFLimitError`).

Every check below runs on that document, and :func:`~scara_pin.model.robot.load_urdf` gives
Pinocchio that same document (:func:`checked_xml`), not the file: the model is built from
exactly what was checked, in every spelling.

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
import re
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
#: Most degrees of freedom (nv) of a loaded model: a ``pin.Data`` takes about 64·nv³ bytes
#: (140 MB at 128; see the module docstring), checked by load_urdf on the built model.
MAX_DOF = 128
#: Most joints from the root to any link. Pinocchio's parser recurses once per level and
#: crashes the process near 3,700 levels (8 MB stack) or 500 (1 MB thread stack).
MAX_DEPTH = 256

#: Deepest nesting of XML elements (a URDF needs about 6: robot, link, visual, geometry,
#: mesh). TinyXML2 recurses once per level while parsing and stops at 500.
MAX_XML_DEPTH = 64

#: Namespaces of includes and macros that Pinocchio's parser does not expand (refused).
_INCLUDE_NAMESPACES = {
    "http://www.w3.org/2001/XInclude": "an XInclude <include>",
    "http://www.w3.org/2003/XInclude": "an XInclude <include>",
    "http://www.ros.org/wiki/xacro": "a xacro element (macros and includes: run xacro first)",
    "http://ros.org/wiki/xacro": "a xacro element (macros and includes: run xacro first)",
}
#: Markup in a well-formed document without a DTD: comments, CDATA, processing instructions,
#: start tags (with their attribute values, quoted) and end tags. Text holds no "<".
_MARKUP = re.compile(
    r"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>|</[^>]*>|<([^>\"']*(?:(?:\"[^\"]*\"|'[^']*')[^>\"']*)*)>", re.S
)
_QUOTED = re.compile(r"\"[^\"]*\"|'[^']*'")
#: A quoted value after "=" holding a tab, newline or carriage return: every attribute value is
#: one (XML's Eq is S? "=" S?), so a text without a match has none (the exact scan is skipped).
_WHITESPACE_HINT = re.compile(r"=\s*(?:\"[^\"]*[\t\n\r]|'[^']*[\t\n\r])")

_DEPTH_REASON = (
    "Pinocchio's URDF parser recurses once per level of the tree and crashes the process "
    "near 3,700 levels with an 8 MB stack, near 500 in a thread with a 1 MB stack"
)
_COUNT_REASON = "the limit bounds the time and memory of checking and loading a URDF"


def _dof_reason(nv: int) -> str:
    return f"a pin.Data of the model would take about 64·nv³ = {64 * nv**3 / 1e9:.3g} GB"


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    parent: str
    child: str


@dataclass(frozen=True)
class _Tree:
    """The checked tree: its root, each link's parent joint, each link's child joints, its nv."""

    root: str
    parent_joint: dict[str, _Joint]
    child_joints: dict[str, list[_Joint]]
    dof: int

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

    Checks, in order (module docstring): size limit, UTF-8, no DTD; well-formed XML; the
    document as Pinocchio's parser sees it (namespaces, literal whitespace in attributes,
    includes, XML nesting), with a ``<robot>`` root; link, joint and depth limits; the joints
    form one tree (unique names, defined links, one parent per link, no joint from a link to
    itself, one root, every link reachable); no ``<mimic>`` (with ``mimic``: none naming a
    missing joint); joint axes non-zero; revolute and prismatic joints have limits with
    lower ≤ upper and non-negative velocity and effort; every ``<inertial>`` has a ``<mass>``
    and an ``<inertia>`` and is massless (mass 0 and inertia 0, a frame link) or has mass > 0
    and an inertia at the centre of mass that is positive definite and obeys the triangle
    inequality; every body moved by a joint that is not fixed (its link and the links fixed to
    it) has mass > 0. Linear in the size of the file.

    Args:
        path: the file. Exactly one of ``path`` and ``xml`` is given.
        xml: the URDF text.
        mimic: accept ``<mimic>`` joints that name a joint of the file (to be loaded as
            Pinocchio's mimic joints, see the module docstring).

    Returns:
        The parsed ``yourdfpy.URDF`` (no scene graph, no meshes loaded) of the document
        Pinocchio's parser sees.

    Raises:
        InvalidInputError: ``path`` is not a path to an existing, readable file, ``xml`` is not
            text UTF-8 can encode.
        URDFLimitError: the file is larger, wider or deeper than the limits (module docstring).
        URDFLoopError: the joints do not form one tree.
        URDFMimicError: a ``<mimic>`` joint (without ``mimic``), or one naming a missing joint.
        URDFMasslessBodyError: a moving body without mass.
        URDFError: malformed file, or one the two parsers would read differently; the message
            names the link, joint or line and the fault.
        URDFInertialError: impossible inertial parameters of a link (both a URDFError and a
            PhysicalConsistencyError, see :mod:`scara_pin.exceptions`).
    """
    return _checked(path, xml, mimic, full=True)[0]


def check_urdf_limits(path: str | os.PathLike[str], *, mimic: bool = False) -> None:
    """Only the parsing, the limits and the tree structure of :func:`check_urdf` (lxml, no yourdfpy).

    What :func:`~scara_pin.model.robot.load_urdf` runs with ``check=False``: enough that
    Pinocchio's parser cannot crash the process on the file's size, depth or spelling.

    Args:
        path: the URDF file.
        mimic: accept ``<mimic>`` joints that name a joint of the file.

    Raises:
        InvalidInputError, URDFLimitError, URDFLoopError, URDFMimicError, URDFError: as
            :func:`check_urdf`.
    """
    _checked(path, None, mimic, full=False)


def checked_xml(
    path: str | os.PathLike[str] | None = None,
    *,
    xml: str | None = None,
    mimic: bool = False,
    full: bool = True,
    floating_base: bool = False,
) -> str:
    """The checked document of a URDF, as the text to give Pinocchio's parser.

    :func:`check_urdf` (``full``) or :func:`check_urdf_limits`, then the document as
    TinyXML2 sees it (module docstring), serialised: no namespace, no prefixed element, no
    comment, every attribute value escaped. Pinocchio builds from it exactly the tree
    that was checked. The loader's limit :data:`MAX_DOF` is checked here too, on the degrees of
    freedom the joints' types give (before Pinocchio builds a model of thousands of joints only
    for it to be refused).

    Args:
        path: the URDF file. Exactly one of ``path`` and ``xml`` is given.
        xml: the URDF text.
        mimic: accept ``<mimic>`` joints that name a joint of the file.
        full: all the checks of :func:`check_urdf`; False for those of :func:`check_urdf_limits`.
        floating_base: a free-flyer root joint will be added (6 more degrees of freedom).

    Returns:
        The XML text (a ``<robot>`` document).

    Raises:
        URDFLimitError: also for more than :data:`MAX_DOF` degrees of freedom.
        URDFError, InvalidInputError: as :func:`check_urdf`.
    """
    return _checked(path, xml, mimic, full=full, base_dof=6 if floating_base else 0)[1]


def _checked(
    path: object, xml: object, mimic: bool, *, full: bool, base_dof: int | None = None
) -> tuple[yourdfpy.URDF | None, str]:
    """(the yourdfpy URDF or None, the checked document's text); with ``base_dof``, MAX_DOF too."""
    from lxml import etree

    source, root = _read(path, xml)
    tree = _check_tree(source, root, mimic)
    if base_dof is not None and tree.dof + base_dof > MAX_DOF:
        nv = tree.dof + base_dof
        raise URDFLimitError(source, "degrees of freedom", nv, MAX_DOF, _dof_reason(nv))
    text = etree.tostring(root, encoding="unicode")
    if not full:
        return None, text
    import yourdfpy

    try:
        data = io.BytesIO(text.encode("utf-8"))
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
    return urdf, text


def _read(path: object, xml: object) -> tuple[str, etree._Element]:
    """(source, root) of a file or a text: the document TinyXML2 sees (module docstring), a ``<robot>``."""
    from lxml import etree

    source, raw = _raw_bytes(path, xml)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise URDFError(
            source, None, f"not UTF-8 (byte {exc.start}): Pinocchio's parser (TinyXML2) reads UTF-8 only"
        ) from None
    if _has_doctype(text):
        raise URDFError(
            source,
            None,
            "a <!DOCTYPE> (a DTD, entities): Pinocchio's parser (TinyXML2) neither reads a DTD nor expands "
            "its entities, so the two parsers would see different files; refused",
        )
    parser = etree.XMLParser(
        encoding="utf-8",  # what TinyXML2 reads, whatever the declaration says
        resolve_entities=False,
        load_dtd=False,
        no_network=True,
        huge_tree=True,  # a text or comment over 10 MB, under MAX_FILE_BYTES, is read (nesting: MAX_XML_DEPTH)
        remove_comments=True,
        remove_pis=True,
    )
    try:
        root = etree.fromstring(raw, parser)
    except etree.XMLSyntaxError as exc:
        raise URDFError(source, None, f"not well-formed XML: {exc}") from None
    _refuse_literal_whitespace_in_attributes(source, text)
    normal = _as_tinyxml_sees_it(source, root)
    if normal is None or normal.tag != "robot":
        tag = root.tag if root.prefix is None else f"{root.prefix}:{etree.QName(root).localname}"
        raise URDFError(source, None, f"the root element is <{tag}>, expected <robot>")
    return source, normal


def _raw_bytes(path: object, xml: object) -> tuple[str, bytes]:
    """(source, the bytes) of a file or a text, at most MAX_FILE_BYTES of them."""
    if (path is None) == (xml is None):
        raise InvalidInputError("path", path, "exactly one of path and xml")
    if xml is not None:
        if not isinstance(xml, str):
            raise InvalidInputError("xml", type(xml).__name__, "the URDF text, a str")
        try:
            raw = xml.encode("utf-8")
        except UnicodeEncodeError as exc:
            raise InvalidInputError(
                "xml",
                xml[max(0, exc.start - 20) : exc.end + 20],
                "text that UTF-8 can encode",
                f"{exc.reason} at index {exc.start}",
            ) from None
        if len(raw) > MAX_FILE_BYTES:
            raise URDFLimitError(
                "<string>", "bytes", len(raw), MAX_FILE_BYTES, "the limit bounds what is read into memory"
            )
        return "<string>", raw
    if not isinstance(path, str | os.PathLike):
        raise InvalidInputError("path", path, "a path (str or os.PathLike) to a URDF file")
    source = os.fspath(path)
    if not isinstance(source, str):
        raise InvalidInputError("path", str(path), "a path as text (str), not bytes")
    try:
        is_file = Path(source).is_file()
        if is_file:
            size = os.stat(source).st_size
            if size <= MAX_FILE_BYTES:
                with open(source, "rb") as handle:
                    raw = handle.read(MAX_FILE_BYTES + 1)  # a file growing meanwhile is still bounded
    except (OSError, ValueError) as exc:  # a name too long, a NUL in it, no permission
        why = getattr(exc, "strerror", None) or str(exc)  # not str(OSError): it repeats the name in full
        raise InvalidInputError("path", source, "a readable URDF file", f"{type(exc).__name__}: {why}") from None
    if not is_file:
        raise InvalidInputError("path", source, "an existing URDF file")
    if size > MAX_FILE_BYTES:
        raise URDFLimitError(source, "bytes", size, MAX_FILE_BYTES, "the limit bounds what is read into memory")
    if len(raw) > MAX_FILE_BYTES:
        raise URDFLimitError(source, "bytes", len(raw), MAX_FILE_BYTES, "the limit bounds what is read into memory")
    return source, raw


def _has_doctype(text: str) -> bool:
    """Whether the prolog (before the root element) holds a ``<!DOCTYPE``; linear."""
    i, n = (1 if text.startswith("\ufeff") else 0), len(text)
    while i < n:
        if text[i] in " \t\r\n":
            i += 1
        elif text.startswith("<?", i):
            end = text.find("?>", i + 2)
            i = n if end < 0 else end + 2
        elif text.startswith("<!--", i):
            end = text.find("-->", i + 4)
            i = n if end < 0 else end + 3
        else:
            return text.startswith("<!DOCTYPE", i)
    return False


def _refuse_literal_whitespace_in_attributes(source: str, text: str) -> None:
    """URDFError at the first attribute value holding a literal tab, newline or carriage return.

    XML turns each into a space (lxml's view); TinyXML2 keeps them (Pinocchio's), so a link
    name could match a joint's reference in one parser and not in the other. ``text`` is a
    well-formed document without a DTD (lxml parsed it), so :data:`_MARKUP` splits it exactly.
    """
    if not _WHITESPACE_HINT.search(text):
        return
    for match in _MARKUP.finditer(text):
        tag = match.group(1)
        if not tag:
            continue
        for quoted in _QUOTED.finditer(tag):
            if any(c in quoted.group() for c in "\t\n\r"):
                line = len(text[: match.start() + quoted.start()].split("\n"))
                raise URDFError(
                    source,
                    None,
                    f"line {line}: an attribute value holds a literal tab, newline or carriage return, which XML "
                    "reads as a space and Pinocchio's parser (TinyXML2) keeps; write a space (or &#9; &#10;)",
                )


def _as_tinyxml_sees_it(source: str, root: etree._Element) -> etree._Element | None:
    """The document as TinyXML2 and urdfdom see it (module docstring), made in place; None if the root has a prefix.

    Elements with a prefix are removed with their content (urdfdom asks for unprefixed names),
    unprefixed ones keep their local name and lose prefixed attributes. One walk finds the depth,
    the includes and the elements to change, then they are changed (a walk does not survive a
    removal); lxml's XPath ``namespace-uri()`` took seconds on 10,000 namespace declarations.

    Raises:
        URDFLimitError: XML nesting deeper than :data:`MAX_XML_DEPTH`.
        URDFError: an XInclude or xacro element.
    """
    from lxml import etree

    depth = 0
    hidden, renamed = [], []
    for event, element in etree.iterwalk(root, events=("start", "end")):
        if event == "end":
            depth -= 1
            continue
        depth += 1
        if depth > MAX_XML_DEPTH:
            raise URDFLimitError(
                source,
                "XML nesting",
                depth,
                MAX_XML_DEPTH,
                f"line {element.sourceline}; Pinocchio's XML parser (TinyXML2) recurses once per level",
            )
        if element.tag[0] == "{":
            what = _INCLUDE_NAMESPACES.get(etree.QName(element).namespace)
            if what is not None:
                raise URDFError(
                    source,
                    None,
                    f"line {element.sourceline}: {what}, which Pinocchio's parser does not expand; refused",
                )
            (hidden if element.prefix is not None else renamed).append(element)
        elif any(key[0] == "{" for key in element.attrib):
            renamed.append(element)
    if root.prefix is not None:
        return None
    for element in hidden:  # a prefix: invisible to urdfdom, and so is everything inside it
        parent = element.getparent()
        if parent is not None:
            parent.remove(element)
    for element in renamed:  # a default namespace: invisible to TinyXML2
        element.tag = etree.QName(element).localname
        for key in [k for k in element.attrib if k[0] == "{"]:
            del element.attrib[key]
    etree.cleanup_namespaces(root)
    return root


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
    mimics = {name for name, element in joints.items() if mimic and element.find("mimic") is not None}
    dof = sum(_JOINT_DOF.get(joint.type, 0) for joint in parent_joint.values() if joint.name not in mimics)
    tree = _Tree(roots[0], parent_joint, child_joints, dof)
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
#: Velocity dimensions of each URDF joint type in Pinocchio (a mimic joint loaded as one adds none).
_JOINT_DOF = {"revolute": 1, "prismatic": 1, "continuous": 1, "planar": 3, "floating": 6}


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
