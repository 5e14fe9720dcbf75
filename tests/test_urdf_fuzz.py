"""A URDF mutator: every mutant loads or is refused with a ScaraPinError, and never crashes (issue 25, item 7).

The mutants start from the packaged SCARA, a small tree, a deep chain or a wide star, and apply
a few of these mutations: an element under a prefix or a default namespace; a DTD with
entities (internal, external, undefined) or an entity or character reference in an attribute; a
duplicated or a deleted element; an attribute set to junk (NaN, 1e309, text, an empty string);
a comment, processing instruction or CDATA section; a byte-order mark or another declared
encoding; a link renamed so a joint's parent or child is missing, a self-loop, a cycle; the
text cut short; an invalid UTF-8 byte or an encoded lone surrogate. Each batch of mutants is
written to disk and loaded by ``load_urdf`` in one ``python -I`` child (tests/fuzzing.py): its
exit status must be 0 (no signal 11, no abort) and every mutant must have loaded or raised a
:class:`~scara_pin.exceptions.ScaraPinError`, never another exception.
"""

from __future__ import annotations

import re

from fuzzing import fuzz_settings, run_in_child
from hypothesis import given
from hypothesis import strategies as st

from scara_pin.model.scara import packaged_urdf_path
from scara_pin.model.urdf_check import MAX_DEPTH, MAX_DOF

SCARA = packaged_urdf_path().read_text()
INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'


def _joint(name: str, parent: str, child: str) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )


def tree(parents: list[int]) -> str:
    """A robot whose link i + 1 hangs below link parents[i] (each parent index ≤ i)."""
    body = ['<link name="l0"/>']
    for i, p in enumerate(parents, start=1):
        body += [f'<link name="l{i}">{INERTIAL}</link>', _joint(f"j{i}", f"l{p}", f"l{i}")]
    return '<robot name="r">\n' + "\n".join(body) + "\n</robot>"


#: Sizes at and around the limits: a chain as deep as MAX_DEPTH and one past it, a star as wide
#: as MAX_DOF and one past it, and far past both.
DEEP = [MAX_DEPTH - 1, MAX_DEPTH, MAX_DEPTH + 1, 600]
WIDE = [MAX_DOF, MAX_DOF + 1, 700]
BASES = st.one_of(
    st.just(SCARA),
    st.lists(st.integers(0, 6), min_size=1, max_size=8).map(lambda ps: tree([min(p, i) for i, p in enumerate(ps)])),
    st.sampled_from(DEEP).map(lambda n: tree(list(range(n)))),
    st.sampled_from(WIDE).map(lambda n: tree([0] * n)),
)

TAGS = ["robot", "link", "joint", "inertial", "mass", "inertia", "origin", "parent", "child", "axis", "limit", "mimic"]
JUNK = [
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e309",
    "-1e309",
    "",
    " ",
    "a b",
    "1 2",
    "1 2 3 4",
    "é",
    "&amp;",
    "&#65;",
    "x" * 300,
]


def _elements(text: str) -> list[re.Match]:
    return list(re.finditer(r"<(?P<tag>[A-Za-z_][\w.:-]*)(?P<attrs>[^<>]*?)(?P<end>/?)>", text))


@st.composite
def mutation(draw, text: str) -> str:
    """``text`` with one mutation (module docstring)."""
    found = _elements(text)
    kind = draw(
        st.sampled_from(
            ["prefix", "default_ns", "dtd", "reference", "duplicate", "delete", "attribute", "insert", "head",
             "rename", "truncate", "bytes", "mimic"]
        )
    )  # fmt: skip
    at = draw(st.integers(0, max(len(found) - 1, 0)))
    m = found[at] if found else None
    if kind == "prefix" and m:
        declare = draw(st.booleans())
        tag = m["tag"]
        close = f"</{tag}>"
        end = text.find(close, m.end())
        new = text[: m.start()] + f"<p:{tag}{m['attrs']}{m['end']}>" + text[m.end() :]
        if not m["end"] and end >= 0:
            shift = len(new) - len(text)
            new = new[: end + shift] + f"</p:{tag}>" + new[end + shift + len(close) :]
        return new.replace("<robot ", '<robot xmlns:p="urn:p" ', 1) if declare else new
    if kind == "default_ns" and m:
        uri = draw(st.sampled_from(["urn:x", "", "http://www.ros.org", "&amp;"]))
        return text[: m.start()] + f'<{m["tag"]} xmlns="{uri}"{m["attrs"]}{m["end"]}>' + text[m.end() :]
    if kind == "dtd":
        entity = draw(
            st.sampled_from(
                ['<!ENTITY e "l1">', '<!ENTITY e SYSTEM "file:///etc/passwd">', '<!ENTITY e "&e;">',
                 '<!ENTITY a "aaaaaaaaaa"><!ENTITY e "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">', ""]
            )
        )  # fmt: skip
        return f"<!DOCTYPE robot [{entity}]>\n" + text.replace('name="l1"', 'name="&e;"', 1)
    if kind == "reference" and m:
        ref = draw(st.sampled_from(["&amp;", "&lt;", "&#9;", "&#10;", "&#x41;", "&#0;", "&undefined;", "&#xD800;"]))
        return text.replace('name="', f'name="{ref}', draw(st.integers(1, 3)))
    if kind == "duplicate" and m:
        close = text.find(f"</{m['tag']}>", m.end())
        end = m.end() if m["end"] or close < 0 else close + len(m["tag"]) + 3
        return text[:end] + text[m.start() : end] + text[end:]
    if kind == "delete" and m:
        close = text.find(f"</{m['tag']}>", m.end())
        end = m.end() if m["end"] or close < 0 else close + len(m["tag"]) + 3
        return text[: m.start()] + text[end:]
    if kind == "attribute":
        attrs = list(re.finditer(r'(\w+)="([^"]*)"', text))
        if attrs:
            a = attrs[draw(st.integers(0, len(attrs) - 1))]
            return text[: a.start(2)] + draw(st.sampled_from(JUNK)) + text[a.end(2) :]
    if kind == "insert":
        junk = draw(st.sampled_from(["<!-- c -->", "<?pi x?>", "<![CDATA[<link name='x'/>]]>", "<x:y/>", "<link/>"]))
        pos = draw(st.integers(0, len(text)))
        return text[:pos] + junk + text[pos:]
    if kind == "head":
        head = draw(
            st.sampled_from(
                ["\ufeff", '<?xml version="1.0" encoding="latin-1"?>\n', '<?xml version="1.1"?>\n', "  \n", "x"]
            )
        )
        return head + text
    if kind == "rename":
        names = re.findall(r'link="([^"]+)"', text)
        if names:
            old = draw(st.sampled_from(names))
            new = draw(st.sampled_from(["missing", "l0", old]))  # a missing link, a loop to the root, a self-loop
            return text.replace(
                f'child link="{old}"' if draw(st.booleans()) else f'parent link="{old}"', f'child link="{new}"', 1
            )
    if kind == "truncate":
        return text[: draw(st.integers(0, len(text)))]
    if kind == "bytes":
        pos = draw(st.integers(0, len(text)))
        return text[:pos] + draw(st.sampled_from(["\udcff", "\ud800", "\x00", "\x01"])) + text[pos:]
    if kind == "mimic" and m:
        return text.replace("</joint>", '<mimic joint="j1" multiplier="2"/></joint>', 1)
    return text


@st.composite
def mutant(draw) -> bytes:
    """A base file with one to four mutations, as the bytes written to disk."""
    text = draw(BASES)
    for _ in range(draw(st.integers(1, 4))):
        text = draw(mutation(text))
    return text.encode("utf-8", "surrogatepass")  # a lone surrogate becomes its (invalid) UTF-8 bytes


#: Mutants a child loads at once: one interpreter start (≈ 0.7 s) for many files.
BATCH = 40


@fuzz_settings(3)
@given(batch=st.lists(mutant(), min_size=BATCH, max_size=BATCH))
def test_every_mutant_loads_or_is_refused_by_name_in_a_child(tmp_path_factory, batch):
    folder = tmp_path_factory.mktemp("mutants")
    paths = []
    for i, data in enumerate(batch):
        path = folder / f"m{i}.urdf"
        path.write_bytes(data)
        paths.append(path)
    code, outcomes = run_in_child([(p, "sp.load_urdf(path)", None) for p in paths])
    assert code == 0, (code, paths[len(outcomes)] if len(outcomes) < len(paths) else None)
    assert len(outcomes) == len(paths)
    raw = [(p.read_bytes()[:300], o) for p, o in zip(paths, outcomes) if "raw" in o]
    assert not raw, raw
