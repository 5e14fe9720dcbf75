"""Saved results are read as untrusted files (issue 25, item 3).

Without a manifest beside it, ``SimulationResult.load`` read any ``.npz``: 19 tampered files
loaded silently (q shorter than t, NaN q, decreasing t, dt = 0, substeps = 2.7, …), a 472 kB
file inflated to 400 MB, a duplicated zip member was taken silently, and a directory, a missing
file, None, a corrupt archive, a meta that is not a mapping and a 100,000-deep JSON raised raw
errors. Each is now a ResultFileError naming the file and the field.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import warnings
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scara_pin import _outputs
from scara_pin.exceptions import InvalidInputError, ResultFileError
from scara_pin.sim import results
from scara_pin.sim.results import SimulationResult, check_meta

SETTINGS = settings(
    max_examples=40, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow]
)


def make_result(n=5, nq=4, nv=4, *, dt=1e-3, substeps=2, m=None, sliding=True, seed=0, meta=None):
    """A result as simulate makes it: t = dt·k, random finite arrays, a fine record of m points a tick."""
    gen = np.random.default_rng(seed)

    def arrays(t):
        k = len(t)
        return dict(
            t=t, q=gen.standard_normal((k, nq)), v=gen.standard_normal((k, nv)), tau=gen.standard_normal((k, nv)),
            q_ref=gen.standard_normal((k, nq)), v_ref=gen.standard_normal((k, nv)), a_ref=gen.standard_normal((k, nv)),
            x=gen.standard_normal((k, 3)), x_ref=gen.standard_normal((k, 3)),
        )  # fmt: skip

    t = dt * np.arange(n)
    meta = {"dt": dt, "substeps": substeps, "controller": "CTC"} if meta is None else meta
    fine = None
    if m is not None:
        t_fine = np.append((t[:-1, None] + (dt / m) * np.arange(m)).ravel(), t[-1])
        fine = SimulationResult(**arrays(t_fine), dt=dt, substeps=substeps, meta=dict(meta, output_rate=m / dt))
        meta = dict(meta, output_rate=m / dt)
    s = gen.standard_normal((n, nv)) if sliding else None
    return SimulationResult(**arrays(t), sliding=s, dt=dt, substeps=substeps, meta=meta, fine=fine)


def members(path):
    """The arrays of a saved file by name, as np.load reads them."""
    with np.load(path, allow_pickle=False) as data:
        return {name: data[name] for name in data.files}


def write(path, arrays, *, extra=()):
    """An .npz of ``arrays`` (and raw (name, bytes) members), as a tamperer writes it."""
    np.savez_compressed(path, **arrays)
    if extra:
        with warnings.catch_warnings(), zipfile.ZipFile(path, "a") as archive:
            warnings.filterwarnings("ignore", "Duplicate name", UserWarning)  # the point of some tests
            for name, data in extra:
                archive.writestr(name, data)
    return path


def npy(arr):
    buffer = io.BytesIO()
    np.save(buffer, arr)
    return buffer.getvalue()


def assert_same(a, b):
    for name in results._ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None and y is None) or np.array_equal(x, y), name
    assert (a.dt, a.substeps, a.meta) == (b.dt, b.substeps, b.meta)


# --- what save writes, load reads bit for bit ----------------------------------------------------

JSON_LEAF = st.none() | st.booleans() | st.integers(-(10**6), 10**6) | st.floats(allow_nan=False, allow_infinity=False)
JSON = st.recursive(
    JSON_LEAF | st.text(max_size=5),
    lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=4), c, max_size=3),
    max_leaves=12,
)
USER_KEYS = st.text(max_size=4).filter(lambda k: k not in ("dt", "substeps", "output_rate"))


@SETTINGS
@given(
    n=st.integers(1, 6), nq=st.integers(1, 5), extra_q=st.integers(0, 1), m=st.sampled_from([None, 1, 3]),
    sliding=st.booleans(), dt=st.sampled_from([1e-3, 2e-4, 0.01, 1 / 3]), substeps=st.integers(1, 40),
    user=st.dictionaries(USER_KEYS, JSON, max_size=3),
)  # fmt: skip
def test_what_save_writes_load_reads_bit_for_bit(tmp_path_factory, n, nq, extra_q, m, sliding, dt, substeps, user):
    nv = nq
    res = make_result(n, nq + extra_q, nv, dt=dt, substeps=substeps, m=m, sliding=sliding, meta=None)
    res = dataclasses.replace(res, meta={**res.meta, **user})
    if res.fine is not None:
        res = dataclasses.replace(res, fine=dataclasses.replace(res.fine, meta=dict(res.meta, record="fine")))
    path = res.save(tmp_path_factory.mktemp("r") / "run")
    back = SimulationResult.load(path)
    assert_same(res, back)
    assert (back.fine is None) == (m is None)
    if m is not None:
        assert_same(res.fine, back.fine)


def test_a_window_of_a_result_saves_and_loads(tmp_path):
    """window() keeps t's step: a result starting at t = 2 ms is still one save could write."""
    res = make_result(10, m=2).window(2e-3, 6e-3)
    assert_same(res, SimulationResult.load(res.save(tmp_path / "w")))


# --- each tampered field named -------------------------------------------------------------------

Z = np.zeros((3, 4))
NAN_Q, INF_TAU = Z.copy(), Z.copy()
NAN_Q[1, 2], INF_TAU[2, 0] = np.nan, np.inf

#: the issue's 19 silent loads and their kin: change → (field, words of the fault)
TAMPERED = {
    "q shorter than t": (dict(q=Z[:2]), "q", "shape (2, 4), expected (3, 4)"),
    "q with 3 columns": (dict(q=Z[:, :3], q_ref=Z[:, :3]), "v", "1 ≤ nv ≤ nq"),
    "q_ref with 3 columns": (dict(q_ref=Z[:, :3]), "q_ref", "shape (3, 3), expected (3, 4)"),
    "x 1-D": (dict(x=np.zeros(3)), "x", "shape (3,), expected (3, 3)"),
    "NaN q": (dict(q=NAN_Q), "q", "a non-finite entry at index (1, 2)"),
    "inf tau": (dict(tau=INF_TAU), "tau", "a non-finite entry at index (2, 0)"),
    "string q": (dict(q=np.full((3, 4), "a")), "q", "dtype <U1, expected float64"),
    "complex q": (dict(q=Z + 1j), "q", "dtype complex128, expected float64"),
    "integer q": (dict(q=np.zeros((3, 4), dtype=np.int64)), "q", "dtype int64, expected float64"),
    "big-endian q": (dict(q=Z.astype(">f8")), "q", "dtype >f8, expected float64"),
    "decreasing t": (dict(t=np.array([2e-3, 1e-3, 0.0])), "t", "t[1] − t[0] = -0.001"),
    "t off the dt grid": (dict(t=np.array([0.0, 1e-3, 3e-3])), "t", "t[2] − t[1] = 0.002"),
    "NaN t": (dict(t=np.array([0.0, np.nan, 2e-3])), "t", "a non-finite entry at index 1"),
    "2-D t": (dict(t=np.zeros((3, 1))), "t", "shape (3, 1), expected (N,)"),
    "dt 0": (dict(_scalars=np.array([0.0, 2.0])), "dt", "0.0, expected a finite period > 0"),
    "dt NaN": (dict(_scalars=np.array([np.nan, 2.0])), "dt", "nan, expected a finite period > 0"),
    "dt negative": (dict(_scalars=np.array([-1e-3, 2.0])), "dt", "-0.001, expected a finite period > 0"),
    "dt not t's step": (dict(_scalars=np.array([2e-3, 2.0])), "meta['dt']", "0.001, but the file's dt is 0.002"),
    "substeps 0": (dict(_scalars=np.array([1e-3, 0.0])), "substeps", "0.0, expected an integer ≥ 1"),
    "substeps 2.7": (dict(_scalars=np.array([1e-3, 2.7])), "substeps", "2.7, expected an integer ≥ 1"),
    "substeps 1e300": (dict(_scalars=np.array([1e-3, 1e300])), "substeps", "1e+300, expected an integer ≥ 1"),
    "substeps not meta's": (dict(_scalars=np.array([1e-3, 3.0])), "meta['substeps']", "2, but the file's substeps"),
    "scalars short": (dict(_scalars=np.array([1e-3])), "_scalars", "shape (1,), expected (2,)"),
    "meta a list": (dict(_meta=np.array("[1, 2]")), "meta", "a mapping (dict)"),
    "meta a number": (dict(_meta=np.array("5")), "meta", "a mapping (dict)"),
    "meta 100,000 deep": (dict(_meta=np.array("[" * 100_000 + "]" * 100_000)), "meta", "nested more than 32"),
    "meta NaN": (dict(_meta=np.array('{"a": NaN}')), "meta", "not strict JSON"),
    "meta not JSON": (dict(_meta=np.array("{")), "meta", "not strict JSON"),
    "meta too long": (
        dict(_meta=np.array(json.dumps({"a": "x" * (4 * 2**20)}))),
        "meta",
        "more than the bound 4194304",
    ),
    "meta an array": (dict(_meta=np.array(["{}", "{}"])), "_meta", "expected one text"),
    "meta not text": (dict(_meta=np.array(1.0)), "_meta", "expected one text"),
    "no q": (dict(q=None), "q", "missing"),
    "no meta": (dict(_meta=None), "_meta", "missing"),
}


def base_arrays():
    return dict(
        t=np.array([0.0, 1e-3, 2e-3]), q=Z, v=Z, tau=Z, q_ref=Z, v_ref=Z, a_ref=Z, x=Z[:, :3], x_ref=Z[:, :3],
        _scalars=np.array([1e-3, 2.0]), _meta=np.array(json.dumps({"dt": 1e-3, "substeps": 2})),
    )  # fmt: skip


@pytest.mark.parametrize("case", TAMPERED)
def test_a_tampered_file_is_refused_naming_the_file_and_the_field(tmp_path, case):
    change, field, words = TAMPERED[case]
    arrays = {k: v for k, v in {**base_arrays(), **change}.items() if v is not None}
    path = write(tmp_path / "tampered.npz", arrays)
    with pytest.raises(ResultFileError) as info:
        SimulationResult.load(path)
    err = info.value
    assert (err.path, err.field) == (str(path), field), str(err)
    assert words in err.fault, str(err)
    assert str(err).startswith(f"path: expected a .npz file written by SimulationResult.save, got '{path}' ({field}")
    assert isinstance(err, InvalidInputError)


def test_the_untampered_base_loads(tmp_path):
    """The control of the table above: the same file, unchanged, is accepted."""
    back = SimulationResult.load(write(tmp_path / "base.npz", base_arrays()))
    assert back.q.shape == (3, 4) and back.substeps == 2 and back.meta == {"dt": 1e-3, "substeps": 2}


FINE_TAMPERED = {
    "fine_t short": (lambda a: a.update(fine_t=a["fine_t"][:-1]), "fine_t", "shape (8,), expected (9,)"),
    "fine_q short": (lambda a: a.update(fine_q=a["fine_q"][:-1]), "fine_q", "shape (8, 4), expected (9, 4)"),
    "fine_t off the ticks": (lambda a: a["fine_t"].__setitem__(4, a["fine_t"][4] + 1e-12), "fine_t", "not t"),
    "NaN fine rate": (lambda a: a.update(_fine_rate=np.array(np.nan)), "_fine_rate", "expected one finite rate"),
    "fine rate off 1/dt": (lambda a: a.update(_fine_rate=np.array(4100.0)), "_fine_rate", "a whole multiple"),
    "fine rate not meta's": (lambda a: a.update(_fine_rate=np.array(2000.0), fine_t=a["fine_t"][::2], **{f"fine_{n}": a[f"fine_{n}"][::2] for n in results._FINE if n != "t"}), "meta['output_rate']", "but the fine record's rate is 2000.0"),  # noqa: E501
    "NaN fine_x": (lambda a: a["fine_x"].__setitem__((3, 1), np.nan), "fine_x", "non-finite entry at index (3, 1)"),
    "no fine_v": (lambda a: a.pop("fine_v"), "fine_v", "missing"),
    "no fine rate": (lambda a: a.pop("_fine_rate"), "_fine_rate", "missing"),
    "a rate without fine": (lambda a: [a.pop(f"fine_{n}") for n in results._FINE], "_fine_rate", "without the fine_*"),
}  # fmt: skip


@pytest.mark.parametrize("case", FINE_TAMPERED)
def test_a_tampered_fine_record_is_refused_by_name(tmp_path, case):
    change, field, words = FINE_TAMPERED[case]
    arrays = members(make_result(3, m=4).save(tmp_path / "good"))
    arrays["fine_t"] = arrays["fine_t"].copy()
    arrays["fine_x"] = arrays["fine_x"].copy()
    change(arrays)
    with pytest.raises(ResultFileError) as info:
        SimulationResult.load(write(tmp_path / "tampered.npz", arrays))
    assert info.value.field == field and words in info.value.fault, str(info.value)


# --- the archive itself: members, sizes, and what is not a file ---------------------------------


def test_a_duplicated_member_is_refused(tmp_path):
    """Python's zipfile reads the last copy of a name, other readers the first."""
    path = write(tmp_path / "dup.npz", base_arrays(), extra=[("q.npy", npy(np.ones((3, 4))))])
    assert [i.filename for i in zipfile.ZipFile(path).infolist()].count("q.npy") == 2
    with pytest.raises(ResultFileError, match=r"\(q.npy: stored twice in the archive"):
        SimulationResult.load(path)


def test_a_member_save_does_not_write_is_refused(tmp_path):
    path = write(tmp_path / "extra.npz", base_arrays(), extra=[("payload.npy", npy(np.ones(3)))])
    with pytest.raises(ResultFileError, match=r"\(payload.npy: a member SimulationResult.save does not write\)"):
        SimulationResult.load(path)


def bomb(path, megabytes):
    """A result whose q inflates to ``megabytes`` MiB of zeros from a file of about 1/1000 of it."""
    arrays = base_arrays()
    arrays.pop("q")
    np.savez_compressed(path, **arrays)
    rows = megabytes * 2**20 // 32
    with zipfile.ZipFile(path, "a", compression=zipfile.ZIP_DEFLATED) as archive:
        with archive.open("q.npy", "w", force_zip64=True) as member:
            header = io.BytesIO()
            np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (rows, 4)})
            member.write(header.getvalue())
            zeros = bytes(2**20)
            for _ in range(megabytes):
                member.write(zeros)
    return path


def test_a_zip_bomb_is_refused_before_decompression(tmp_path, monkeypatch):
    path = bomb(tmp_path / "bomb.npz", 72)  # 72 MiB from about 75 kB: over the 64 MiB floor and 200 ×
    size = path.stat().st_size
    assert results.MAX_INFLATION * size < results.INFLATION_FLOOR < 72 * 2**20
    opened = []
    monkeypatch.setattr(results, "_read_member", lambda *a: opened.append(a) or np.zeros(0))
    with pytest.raises(ResultFileError) as info:
        SimulationResult.load(path)
    assert opened == []  # nothing decompressed
    assert info.value.field is None
    assert f"more than the bound {max(results.INFLATION_FLOOR, results.MAX_INFLATION * size)} bytes" in info.value.fault
    assert "pass max_bytes to read a file you trust" in info.value.fault


def test_max_bytes_is_the_bound_when_given(tmp_path):
    path = make_result(50).save(tmp_path / "r")
    total = sum(i.file_size for i in zipfile.ZipFile(path).infolist())
    assert SimulationResult.load(path, max_bytes=total).t.shape == (50,)
    with pytest.raises(ResultFileError, match=f"more than the bound {total - 1} bytes"):
        SimulationResult.load(path, max_bytes=total - 1)
    for bad in (-1, 1.5, True, "1e9"):
        with pytest.raises(InvalidInputError, match="^max_bytes: expected None or an integer ≥ 0"):
            SimulationResult.load(path, max_bytes=bad)


def test_a_header_that_lies_about_its_shape_allocates_nothing(tmp_path):
    """A header claiming 10¹² rows over 96 bytes of data: refused from the header, before any array."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (10**12, 4)})
    arrays = base_arrays()
    arrays.pop("q")
    path = write(tmp_path / "liar.npz", arrays, extra=[("q.npy", header.getvalue() + bytes(96))])
    with pytest.raises(
        ResultFileError, match=r"q: its header says shape \(1000000000000, 4\) \(32000000000000 bytes\)"
    ):
        SimulationResult.load(path)


def test_a_result_saved_by_save_inflates_within_the_default_ratio(tmp_path, scara):
    """The default bound refuses none of save's files: a run at rest compresses most (≈ 65×; moving, ≈ 1.7×)."""
    import scara_pin as sp
    from scara_pin.control.references import hold

    res = sp.simulate(scara, sp.ComputedTorqueController(scara), hold(np.array([0.2, 1.5, 1.5, 0.0])), duration=0.5)
    path = res.save(tmp_path / "rest")
    ratio = sum(i.file_size for i in zipfile.ZipFile(path).infolist()) / path.stat().st_size
    assert 20 < ratio < results.MAX_INFLATION / 2
    assert_same(res, SimulationResult.load(path))


def file(path, data):
    path.write_bytes(data)
    return path


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda p: p, "a directory, not a file"),
        (lambda p: p / "missing.npz", "no such file"),
        (lambda p: file(p / "corrupt.npz", b"PK\x03\x04" + bytes(100)), "not a readable .npz"),
        (lambda p: file(p / "text.npz", b"hello"), "not a readable .npz archive (BadZipFile"),
    ],
    ids=["directory", "missing", "corrupt", "text"],
)  # fmt: skip
def test_what_is_not_a_result_file_is_named(tmp_path, make, words):
    path = make(tmp_path)
    with pytest.raises(
        ResultFileError, match=f"^path: expected a .npz file written by SimulationResult.save, got '{path}'"
    ) as info:  # noqa: E501
        SimulationResult.load(path)
    assert words in info.value.fault


def test_a_corrupt_member_is_named(tmp_path):
    """A flipped byte inside a member's data fails its CRC: the archive is named, not a raw BadZipFile."""
    path = write(tmp_path / "r.npz", base_arrays())
    data = bytearray(path.read_bytes())
    start = data.index(b"q.npy") + 40  # inside q's compressed data
    data[start] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ResultFileError):
        SimulationResult.load(path)


@pytest.mark.parametrize("bad", [None, 5, b"run.npz", ["run.npz"]])
def test_a_path_that_is_not_a_path_is_named(bad):
    with pytest.raises(InvalidInputError, match=r"^path: expected a path \(str or os.PathLike\) to a .npz file"):
        SimulationResult.load(bad)


# --- meta, for the writers and the reader ---------------------------------------------------------


@pytest.mark.parametrize(
    ("meta", "argument", "words"),
    [
        (5, "meta", "a mapping (dict)"),
        ([("a", 1)], "meta", "a mapping (dict)"),
        ({"a": math.nan}, "meta['a']", "a finite number"),
        ({"a": [1, {"b": -math.inf}]}, "meta['a'][1]['b']", "a finite number"),
        ({"a": {1, 2}}, "meta['a']", "(a set)"),
        ({"a": object()}, "meta['a']", "(a object)"),
        ({"a": np.int64(3)}, "meta['a']", "(a int64)"),
        ({1: "a"}, "meta", "string keys"),
        ({"a": "x" * (4 * 2**20)}, "meta", "at most 4194304 bytes"),
    ],
)
def test_check_meta_names_what_strict_json_cannot_hold(meta, argument, words):
    with pytest.raises(InvalidInputError) as info:
        check_meta(meta)
    assert info.value.argument == argument and words in str(info.value), str(info.value)


def test_check_meta_bounds_depth_without_recursion():
    deep = {}
    node = deep
    for _ in range(100_000):
        node["a"] = {}
        node = node["a"]
    with pytest.raises(InvalidInputError, match=f"nested at most {results.MAX_META_DEPTH} deep"):
        check_meta(deep)
    cycle = {}
    cycle["self"] = cycle  # a cycle is infinitely deep
    with pytest.raises(InvalidInputError, match="nested at most"):
        check_meta(cycle)
    shallow = {"a": [[[1.0]]]}
    assert check_meta(shallow) == shallow


def test_save_refuses_a_meta_load_would_refuse(tmp_path):
    res = dataclasses.replace(make_result(2), meta={"a": {1, 2}})
    with pytest.raises(InvalidInputError, match=r"^meta\['a'\]"):
        res.save(tmp_path / "r")
    assert list(tmp_path.iterdir()) == []


# --- the manifest path ----------------------------------------------------------------------------


def test_a_deep_or_huge_manifest_is_unreadable_not_a_crash(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    path = make_result(2).save(out / "r")
    (out / _outputs.MANIFEST).write_text("[" * 100_000 + "]" * 100_000)
    report = _outputs.verify(out)
    assert report.status == "unreadable" and "nested more than 64" in report.problems[0]
    with pytest.raises(InvalidInputError, match=r"nested more than 64"):
        SimulationResult.load(path)
    with (out / _outputs.MANIFEST).open("wb") as f:
        f.truncate(_outputs.MAX_MANIFEST_BYTES + 1)  # sparse: nothing written
    assert f"more than the bound {_outputs.MAX_MANIFEST_BYTES}" in _outputs.verify(out).problems[0]
    assert SimulationResult.load(path, verify=False).t.shape == (2,)


@pytest.mark.parametrize(("text", "words"), [("[" * 65 + "]" * 65, "nested more than 64"), ('{"a": "[[[["}', None)])
def test_read_json_scans_brackets_outside_strings(text, words):
    if words is None:
        assert _outputs.read_json(text, max_bytes=100) == {"a": "[[[["}
    else:
        with pytest.raises(ValueError, match=words):
            _outputs.read_json(text, max_bytes=1000)
    with pytest.raises(ValueError, match="more than the bound 5"):
        _outputs.read_json(text, max_bytes=5)
