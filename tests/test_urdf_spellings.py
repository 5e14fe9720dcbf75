"""A URDF's spelling cannot hide it from the check (issue 25, item 1).

Pinocchio reads a URDF through urdfdom and TinyXML2, which know no namespaces, no DTD and no
entities; the check read it with lxml, which knows all three. A link under a default
namespace (``<link xmlns="urn:x">``) was invisible to the check and read by Pinocchio, so a
300-link chain loaded past the depth limit, a 5,000-level one, a hidden cycle and a 700-level
chain in a thread with a 1 MB stack killed the process (signal 11), and a namespaced
``<mimic>`` passed the mimic refusal. The crafted files are loaded in a child process
(``python -I``, so nothing is imported from the working directory): a crash is its exit status,
not this test run's.
"""

from __future__ import annotations

import re
import threading

import pinocchio as pin
import pytest
from fuzzing import run_in_child
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import scara_pin as sp
from scara_pin.exceptions import (
    InvalidInputError,
    URDFError,
    URDFLimitError,
    URDFMasslessBodyError,
)
from scara_pin.model import check_urdf
from scara_pin.model import urdf_check as uc

INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'
HIDDEN = ' xmlns="urn:hidden"'  # a default namespace: lxml files the element under it, TinyXML2 does not


def joint(name, parent, child, *, kind="revolute", ns="", extra=""):
    body = '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind != "fixed" else ""
    return (
        f'<joint{ns} name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0.1 0 0"/>{body}{extra}</joint>'
    )


def link(name, *, ns=""):
    return f'<link{ns} name="{name}">{INERTIAL}</link>'


def robot(*body, head='<robot name="r">'):
    return "\n".join([head, *body, "</robot>"])


def chain(n, *, ns="", kinds=("revolute",)):
    """l0 and n − 1 links below it, each joint's type cycling through ``kinds``."""
    parts = ['<link name="l0"/>']
    for i in range(1, n):
        parts += [link(f"l{i}", ns=ns), joint(f"j{i}", f"l{i - 1}", f"l{i}", kind=kinds[i % len(kinds)], ns=ns)]
    return robot(*parts)


def hidden_cycle():
    """l0 → l1 → l2 → l1: the joint back to l1 under a default namespace, named so that
    urdfdom gives l1 the parent l0 (its joints are kept in a map by name) and Pinocchio's
    recursive walk goes round the cycle for ever."""
    return robot(
        '<link name="l0"/>', link("l1"), link("l2"), joint("z", "l0", "l1"), joint("b", "l1", "l2"),
        joint("a", "l2", "l1", ns=HIDDEN),
    )  # fmt: skip


HIDDEN_MIMIC = robot(
    '<link name="l0"/>', link("l1"), link("l2"), joint("j1", "l0", "l1"),
    joint("j2", "l1", "l2", extra=f'<mimic{HIDDEN} joint="j1" multiplier="2"/>'),
)  # fmt: skip
STAR = robot('<link name="l0"/>', *(link(f"l{i}") + joint(f"j{i}", "l0", f"l{i}") for i in range(1, 4999)))
#: 256 levels (MAX_DEPTH), 128 degrees of freedom (MAX_DOF): the deepest tree that loads.
DEEPEST = chain(uc.MAX_DEPTH + 1, kinds=("revolute", "fixed"))

LOAD = "sp.load_urdf(path)"
#: name: (text, call, thread stack [kB] or None, expected outcome: error class and words, or nv)
CRAFTED = {
    "300-deep": (chain(301, ns=HIDDEN), LOAD, None, ("URDFLimitError", "depth: expected at most 256, got 257")),
    "5000-deep": (chain(5000, ns=HIDDEN), LOAD, None, ("URDFLimitError", "depth: expected at most 256")),
    "cycle": (hidden_cycle(), LOAD, None, ("URDFLoopError", "'l1': link is the child of more than one joint")),
    "mimic": (HIDDEN_MIMIC, LOAD, None, ("URDFMimicError", "'j2': joint mimics 'j1'")),
    "700-deep-in-a-1-MB-thread": (chain(701, ns=HIDDEN), LOAD, 1024, ("URDFLimitError", "depth")),
    "cycle-check-false": (hidden_cycle(), "sp.load_urdf(path, check=False)", None, ("URDFLoopError", "'l1'")),
    # a pin.Data takes about 64·nv³ bytes: 4,998 degrees of freedom would be 8 TB
    "4999-star": (
        STAR,
        "sp.load_urdf(path, check=False).data",
        None,
        ("URDFLimitError", f"degrees of freedom: expected at most {uc.MAX_DOF}, got 4998"),
    ),
    # Pinocchio parses in a thread of its own (PARSER_STACK_BYTES): a caller with 256 kB is enough
    "deepest-in-a-256-kB-thread": (DEEPEST, LOAD, 256, 128),
}


@pytest.fixture(scope="module")
def crafted(tmp_path_factory):
    """The outcome of each CRAFTED file, all loaded in one child process."""
    directory = tmp_path_factory.mktemp("crafted")
    cases = []
    for i, (text, call, stack, _) in enumerate(CRAFTED.values()):
        path = directory / f"crafted{i}.urdf"
        path.write_text(text)
        cases.append((path, call, stack))
    status, outcomes = run_in_child(cases)
    assert status == 0, f"the child died (status {status}) after {len(outcomes)} of {len(cases)} files"
    return dict(zip(CRAFTED, outcomes))


# --- the crashes of the issue, in a child process ------------------------------------------------


@pytest.mark.parametrize("name", CRAFTED)
def test_a_crafted_file_gets_the_named_error_in_a_child_process_that_lives(crafted, name):
    expected, outcome = CRAFTED[name][3], crafted[name]
    if isinstance(expected, int):
        assert outcome == {"ok": expected}
    else:
        assert outcome["error"] == expected[0] and expected[1] in outcome["message"], outcome


def test_pinocchio_alone_crashes_on_the_deepest_tree_in_a_512_kB_thread(tmp_path):
    """The reason for the parser's own thread: the file load_urdf loads from a 256 kB thread."""
    path = tmp_path / "deepest.urdf"
    path.write_text(DEEPEST)
    status, outcomes = run_in_child([(path, "__import__('pinocchio').buildModelFromUrdf(path)", 512)])
    assert status < 0 and outcomes == []


def test_the_dof_limit_counts_a_free_flyer_base(tmp_path):
    path = tmp_path / "r.urdf"
    base = ('<link name="l0"/>', link("l0"))  # the free flyer moves l0: it needs a mass
    path.write_text(chain(uc.MAX_DOF - 5).replace(*base))  # MAX_DOF − 6 revolute joints, and 6 of the free flyer
    assert sp.load_urdf(path, floating_base=True).nv == uc.MAX_DOF
    path.write_text(chain(uc.MAX_DOF - 4).replace(*base))
    with pytest.raises(
        URDFLimitError, match=f"degrees of freedom: expected at most {uc.MAX_DOF}, got {uc.MAX_DOF + 1}"
    ):
        sp.load_urdf(path, floating_base=True)


# --- every spelling Pinocchio reads, the check reads ---------------------------------------------


def test_a_default_namespace_on_the_root_is_read_as_pinocchio_reads_it(tmp_path):
    """``<robot xmlns="…">`` was refused ("root element <{…}robot>") though Pinocchio loads it."""
    text = chain(4).replace('<robot name="r">', '<robot name="r" xmlns="http://www.ros.org">')
    assert pin.buildModelFromXML(text).nv == 3
    path = tmp_path / "r.urdf"
    path.write_text(text)
    assert sp.load_urdf(path).nv == 3
    assert {ln.name for ln in check_urdf(xml=text).robot.links} == {"l0", "l1", "l2", "l3"}


def test_prefixed_elements_are_invisible_to_both_parsers():
    """urdfdom asks TinyXML2 for "link", never "x:link": a prefixed element is not part of the robot."""
    text = robot(
        '<link name="l0"/>', link("l1"), joint("j1", "l0", "l1"),
        '<x:link name="l2"/>', '<x:joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/></x:joint>',
        head='<robot name="r" xmlns:x="urn:x">',
    )  # fmt: skip
    assert pin.buildModelFromXML(text).names.tolist() == ["universe", "j1"]
    assert [ln.name for ln in check_urdf(xml=text).robot.links] == ["l0", "l1"]


def test_a_massless_link_under_a_namespace_is_still_refused():
    text = robot('<link name="l0"/>', f'<link{HIDDEN} name="l1"/>', joint("j1", "l0", "l1"))
    with pytest.raises(URDFMasslessBodyError, match="'l1'"):
        check_urdf(xml=text)


def test_the_model_is_built_from_the_checked_document(tmp_path):
    """Of two <mass> in one inertial both parsers take the first; the model has the mass checked."""
    text = chain(2).replace('<mass value="1"/>', '<mass value="2.5"/><mass value="-7"/>')
    path = tmp_path / "r.urdf"
    path.write_text(text)
    assert sp.load_urdf(path).model.inertias[1].mass == 2.5
    assert uc.checked_xml(path).count("<mass ") == 1 or "-7" in uc.checked_xml(path)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (
            '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY l "<link name=\'l1\'/>">]>'
            + robot('<link name="l0"/>', "&l;"),
            "a <!DOCTYPE>",
        ),
        (
            '<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
            '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">]>'
            + robot('<link name="&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;"/>'),
            "a <!DOCTYPE>",
        ),
        (robot('<link name="l0"/>', "&undefined;"), "not well-formed XML: Entity 'undefined' not defined"),
        (
            robot('<link name="l0"/>', '<xi:include href="more.urdf"/>', head='<robot name="r" xmlns:xi="http://www.w3.org/2001/XInclude">'),
            "an XInclude <include>",
        ),
        (
            robot('<link name="l0"/>', '<xacro:include filename="arm.xacro"/>', head='<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">'),
            "a xacro element",
        ),
        (robot('<link name="l0"/>', '<link name="l\t1"/>'), "line 3: an attribute value holds a literal tab"),
        (robot('<link name="l0"/>', '<link name="l1\n"/>'), "literal tab, newline or carriage return"),
        (robot('<link name="l0">' + "<a>" * 70 + "</a>" * 70 + "</link>"), "XML nesting: expected at most 64, got 65"),
        ("<x:robot name='r' xmlns:x='urn:x'><link name='l0'/></x:robot>", "the root element is <x:robot>, expected"),
        (robot('<link name="l0"/>') + "<robot name='second'/>", "not well-formed XML"),
    ],
    ids=[
        "entity", "billion-laughs", "undefined-entity", "xinclude", "xacro", "tab", "newline", "nesting",
        "prefixed-root", "two-roots",
    ],
)  # fmt: skip
def test_what_the_two_parsers_would_read_differently_is_refused_by_name(tmp_path, text, words):
    with pytest.raises(URDFError) as info:
        check_urdf(xml=text)
    assert words in str(info.value)
    path = tmp_path / "r.urdf"
    path.write_text(text)
    with pytest.raises(URDFError, match="^" + str(path)):
        sp.load_urdf(path, check=False)  # the parsing checks hold without the others


def test_a_character_reference_to_a_tab_is_the_same_in_both_parsers(tmp_path):
    """XML keeps ``&#9;`` a tab and so does TinyXML2: only a literal tab is refused."""
    text = robot('<link name="l0"/>', link("a&#9;b"), joint("j", "l0", "a&#9;b"))
    path = tmp_path / "r.urdf"
    path.write_text(text)
    robot_ = sp.load_urdf(path)
    assert "a\tb" in [f.name for f in robot_.model.frames]
    assert pin.buildModelFromUrdf(str(path)).nv == robot_.nv == 1


@pytest.mark.parametrize(
    ("raw", "words"),
    [
        (
            '<?xml version="1.0" encoding="ISO-8859-1"?><robot name="caf\xe9"><link name="l0"/></robot>'.encode(
                "latin-1"
            ),
            "not UTF-8 (byte 59)",
        ),
        ('<robot name="r"><link name="l0"/></robot>'.encode("utf-16"), "not UTF-8 (byte 0)"),
    ],
    ids=["latin-1", "utf-16"],
)  # fmt: skip
def test_a_file_that_is_not_utf8_is_refused(tmp_path, raw, words):
    path = tmp_path / "r.urdf"
    path.write_bytes(raw)
    with pytest.raises(URDFError, match=re.escape(words)):
        sp.load_urdf(path)


def test_utf8_with_a_bom_and_a_declaration_loads(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_bytes(
        b"\xef\xbb\xbf" + b'<?xml version="1.0" encoding="UTF-8"?>\n' + chain(3).replace("l2", "l\u00e9").encode()
    )
    assert sp.load_urdf(path).model.names.tolist() == ["universe", "j1", "j2"]


def test_a_comment_over_lxml_s_10_mb_text_limit_but_under_the_size_limit_loads(tmp_path):
    """Refused as "Comment too big" before: lxml's own 10 MB limit was stricter than ours."""
    path = tmp_path / "r.urdf"
    path.write_text(chain(3).replace("</robot>", "<!--" + "x" * 11_000_000 + "--></robot>"))
    assert sp.load_urdf(path, check=False).nv == 2


def test_bad_paths_and_texts_are_named():
    with pytest.raises(InvalidInputError, match="^path: expected a readable URDF file"):
        sp.load_urdf("/" + "a" * 4096)  # ENAMETOOLONG was a raw OSError
    with pytest.raises(InvalidInputError, match="^path: expected an existing URDF file"):
        sp.load_urdf("robot\0.urdf")
    with pytest.raises(InvalidInputError, match="^xml: expected text that UTF-8 can encode"):
        check_urdf(xml=robot('<link name="\ud800"/>'))  # a lone surrogate was a UnicodeEncodeError


def test_load_scara_from_xml_builds_from_the_checked_text():
    """The text route had the same hole: check_urdf(xml) then Pinocchio on the original text."""
    with pytest.raises(URDFLimitError, match="depth"):
        sp.model.scara.load_scara_from_xml(chain(300, ns=HIDDEN))


def test_the_parser_thread_returns_pinocchio_s_error_to_the_caller(tmp_path):
    """An error in the parser's thread reaches the caller's thread as a URDFError."""
    path = tmp_path / "r.urdf"
    path.write_text(chain(2).replace('type="revolute"', 'type="screw"'))
    with pytest.raises(URDFError, match="Pinocchio cannot build a model from it"):
        sp.load_urdf(path, check=False)
    assert not any(t.name == "scara-pin-urdf-parser" for t in threading.enumerate())


# --- a property: on random spellings the check and Pinocchio see the same robot ------------------

#: How each element is written; "shadowed" adds a prefixed decoy with other values (a joint to
#: the root, a negative mass) that neither parser reads; "prefixed" hides the element itself.
SPELLINGS = st.sampled_from(["plain", "default-ns", "default-ns", "commented", "shadowed", "shadowed", "prefixed"])


def _spell(element: str, spelling: str, i: int) -> str:
    tag = element[1 : element.index(" ")]
    if spelling == "default-ns":
        return element.replace(f"<{tag} ", f'<{tag} xmlns="urn:n{i}" ', 1)
    if spelling == "prefixed":
        return element.replace(f"<{tag} ", f"<p:{tag} ", 1).replace(f"</{tag}>", f"</p:{tag}>")
    if spelling == "commented":
        return f"<!-- {i} -->{element}<!-- -->"
    if spelling == "shadowed":
        decoy = element.replace('parent link="', 'parent link="x').replace('<mass value="1"/>', '<mass value="-1"/>')
        return element + _spell(decoy, "prefixed", i)
    return element


@settings(
    max_examples=100, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(st.integers(2, 12).flatmap(lambda n: st.tuples(st.just(n), st.lists(SPELLINGS, min_size=2 * n, max_size=2 * n))))
def test_on_any_spelling_the_check_and_pinocchio_read_the_same_robot(case):
    """Loaded in-process: the trees are a few levels deep, far from any crash.

    Whatever the check accepts, Pinocchio, reading the *original* text, builds the model the
    checked document gives (joint names, parents, masses); what the check refuses with a tree
    or mass error, it refuses because those elements are really part of the robot.
    """
    n, spellings = case
    parts = ['<link name="l0"/>']
    for i in range(1, n):
        parts += [
            _spell(link(f"l{i}"), spellings[2 * i - 2], 2 * i),
            _spell(joint(f"j{i}", f"l{(i - 1) // 2}", f"l{i}"), spellings[2 * i - 1], 2 * i + 1),
        ]
    text = robot(*parts, head='<robot name="r" xmlns:p="urn:p">')
    try:
        checked = uc.checked_xml(xml=text)
    except URDFError as exc:
        event(type(exc).__name__)
        with pytest.raises((ValueError, RuntimeError)):  # a prefixed link or joint: urdfdom misses it too
            pin.buildModelFromXML(text)
        return
    event("loaded")
    theirs, ours = pin.buildModelFromXML(text), pin.buildModelFromXML(checked)
    assert theirs.names.tolist() == ours.names.tolist()
    assert theirs.parents.tolist() == ours.parents.tolist()
    assert [theirs.inertias[j].mass for j in range(theirs.njoints)] == [
        ours.inertias[j].mass for j in range(ours.njoints)
    ]
