"""The crafted-file corpus (tests/corpus/, issue 25, item 7): each file's load, in a child, as expected.

One file for each class of hostile input of issue 25 (namespaces, hidden cycles and mimics,
DTDs and entities, includes, encodings, lone surrogates, broken XML, impossible inertials,
broken trees, tampered saved results), written by tests/corpus/make_corpus.py;
tests/corpus/expected.json gives each file's outcome: it loads, or it raises that
:class:`~scara_pin.exceptions.ScaraPinError` subclass. All are loaded in one ``python -I``
child (tests/fuzzing.py), whose exit status must be 0.
"""

from __future__ import annotations

import json
from pathlib import Path

from fuzzing import run_in_child

from scara_pin import exceptions

CORPUS = Path(__file__).resolve().parent / "corpus"
EXPECTED = json.loads((CORPUS / "expected.json").read_text())
LOAD = {".urdf": "sp.load_urdf(path)", ".npz": "sp.SimulationResult.load(path)"}


def test_the_corpus_is_what_make_corpus_writes():
    files = {p.name for p in CORPUS.iterdir() if p.suffix in LOAD}
    assert files == set(EXPECTED)
    for outcome in set(EXPECTED.values()) - {"loads"}:
        assert issubclass(getattr(exceptions, outcome), exceptions.ScaraPinError), outcome


def test_every_crafted_file_loads_or_raises_its_named_error_in_a_child():
    names = sorted(EXPECTED)
    code, outcomes = run_in_child([(CORPUS / n, LOAD[Path(n).suffix], None) for n in names])
    assert code == 0, (code, names[len(outcomes)] if len(outcomes) < len(names) else None)
    got = {
        n: ("loads" if "ok" in o else o.get("error", f"raw {o.get('raw')}: {o.get('message')}"))
        for n, o in zip(names, outcomes)
    }
    wrong = {n: (EXPECTED[n], got[n]) for n in names if got[n] != EXPECTED[n]}
    assert not wrong, wrong
