"""SimulationResult: the raw, time-major arrays of one run, with save and load.

:meth:`SimulationResult.save` writes atomically (a temporary name renamed into place); a file
saved into a run's output directory is recorded in its manifest by the run
(:mod:`scara_pin._outputs`). :meth:`SimulationResult.load` checks that manifest when the file
has one beside it: a file of an incomplete run, not listed, or with another hash is refused.

Loading an untrusted file
-------------------------
A file without a manifest is read as untrusted: :meth:`SimulationResult.load` accepts only
what :meth:`~SimulationResult.save` could have written, and refuses anything else with a
:class:`~scara_pin.exceptions.ResultFileError` naming the file and the field.

- **Before anything is decompressed**, from the zip's directory and each member's ``.npy``
  header: the members are those save writes, each once (a zip may hold one name twice, and
  readers disagree on which they read); each is a float64 array (``_meta`` a text); its header's
  shape agrees with its size in the archive; and the members take at most ``max_bytes`` once
  decompressed, by default the smaller of :data:`MAX_LOAD_BYTES` and
  max(:data:`INFLATION_FLOOR`, :data:`MAX_INFLATION` × the file's size). A 472 kB file that
  inflated to 400 MB (a zip bomb) is refused unread; a result saved by save inflates 1.5-1.8
  times when the robot moves and up to about 65 times when it is at rest (constant arrays;
  measured on the SCARA), so the default refuses none of them, and ``max_bytes`` reads a file
  known to be larger.
- **Then, against each other**: t is (N,), finite, strictly increasing by dt (within 1e-6
  relative); dt is finite and > 0; substeps an integer ≥ 1 (float64 holds it exactly, so
  ≤ 2⁵³); q and q_ref are (N, nq), v, τ, q̇_ref, q̈_ref and s are (N, nv) with 1 ≤ nv ≤ nq, x and
  x_ref (N, 3), every entry finite; ``meta`` is a mapping of plain data at most
  :data:`MAX_META_DEPTH` deep and :data:`MAX_META_BYTES` long, whose ``dt`` and ``substeps``,
  when present, are those of the file. The record between the ticks has all its arrays, a finite
  rate m/dt with m a whole number ≥ 1, (N − 1)·m + 1 samples spaced dt/m, the ticks among them
  (``fine_t[::m] == t``), and the run's ``meta["output_rate"]`` when that is a number.

:func:`check_meta` is the same check of ``meta`` for the writers: :meth:`SimulationResult.save`
and :func:`~scara_pin.sim.simulator.simulate` refuse, at once and by name, a meta that load
would refuse (not a mapping, NaN, a set, an object, too deep or too long).
"""

from __future__ import annotations

import dataclasses
import math
import os
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _json as strict_json
from .. import _outputs
from ..exceptions import InvalidInputError, ResultFileError

_ARRAYS = ("t", "q", "v", "tau", "q_ref", "v_ref", "a_ref", "x", "x_ref", "sliding")
_FINE = tuple(n for n in _ARRAYS if n != "sliding")
#: The members save writes (np.savez names each array ``<name>.npy``).
_MEMBERS = frozenset(
    [f"{n}.npy" for n in _ARRAYS] + [f"fine_{n}.npy" for n in _FINE] + ["_scalars.npy", "_meta.npy", "_fine_rate.npy"]
)

#: Most bytes the members of a result file may take decompressed, by default [bytes]: what
#: :func:`~scara_pin.sim.simulator.simulate` may record (its ``MAX_OUTPUT_BYTES`` is this).
MAX_LOAD_BYTES = 4 * 2**30
#: Most a result file may inflate, decompressed over compressed, by default (above the floor).
MAX_INFLATION = 200
#: Decompressed size always allowed by default, whatever the ratio [bytes].
INFLATION_FLOOR = 64 * 2**20
#: Most bytes of a result's ``meta`` as strict JSON (UTF-8).
MAX_META_BYTES = 4 * 2**20
#: Deepest nesting of a result's ``meta`` (a mapping is level 1).
MAX_META_DEPTH = 32

_CHUNK = 1 << 20  # bytes read at a time from a zip member
_STEP_RTOL = 1e-6  # relative tolerance on the time steps dt and dt/m
_PLAIN = "plain data strict JSON holds (dict, list, str, int, float, bool, None)"


def check_meta(meta: object, name: str = "meta") -> dict[str, Any]:
    """``meta`` as a dict, if it is one save can write and load can read; else the error, by name.

    A mapping with string keys whose values are plain data (dicts, lists, tuples, str, int,
    finite float, bool, None), at most :data:`MAX_META_DEPTH` levels deep (a cycle is too deep)
    and :data:`MAX_META_BYTES` long as strict JSON. Walked with an explicit stack: no recursion.

    Args:
        meta: the candidate.
        name: the argument's name for the error.

    Returns:
        ``dict(meta)`` (a shallow copy).

    Raises:
        InvalidInputError: ``argument`` is the path of the offending value, e.g. ``meta['a'][2]``.
    """
    if not isinstance(meta, Mapping):
        raise InvalidInputError(name, meta, f"a mapping (dict) of {_PLAIN}", f"a {type(meta).__name__}")
    stack: list[tuple[object, str, int]] = [(meta, name, 1)]
    while stack:
        obj, where, depth = stack.pop()
        if depth > MAX_META_DEPTH:
            raise InvalidInputError(where, type(obj).__name__, f"{_PLAIN}, nested at most {MAX_META_DEPTH} deep")
        if isinstance(obj, Mapping):
            for key, value in obj.items():
                if not isinstance(key, str):
                    raise InvalidInputError(where, key, "string keys (a JSON object's keys are strings)")
                stack.append((value, f"{where}[{key!r}]", depth + 1))
        elif isinstance(obj, list | tuple):
            stack.extend((value, f"{where}[{i}]", depth + 1) for i, value in enumerate(obj))
        elif isinstance(obj, float):
            if not math.isfinite(obj):
                raise InvalidInputError(where, obj, "a finite number, or None with the reason beside it (strict JSON)")
        elif not (obj is None or isinstance(obj, str | int)):  # bool is an int
            raise InvalidInputError(where, obj, _PLAIN, f"a {type(obj).__name__}")
    size = len(strict_json.dumps(dict(meta), name=name).encode("utf-8"))
    if size > MAX_META_BYTES:
        raise InvalidInputError(name, f"{size} bytes of JSON", f"at most {MAX_META_BYTES} bytes as strict JSON")
    return dict(meta)


@dataclass(frozen=True, kw_only=True, eq=False)
class SimulationResult:
    """One simulation, sampled at the controller's ticks (k = 0 … N−1, t_k = k·dt).

    Attributes:
        t: times, shape (N,) [s].
        q: plant configuration, (N, nq) [rad | m].
        v: plant velocity, (N, nv) [rad/s | m/s].
        tau: torque applied over [t_k, t_k+1) (after saturation), (N, nv) [N·m | N].
        q_ref, v_ref, a_ref: the joint reference, (N, nq), (N, nv), (N, nv).
        x: tool position of the plant, (N, 3) [m].
        x_ref: tool position of the reference, (N, 3) [m] (forward kinematics of q_ref).
        sliding: the controller's sliding variable s, (N, nv), or None if it has none.
        dt: controller sampling period [s]; substeps: plant RK4 steps per period.
        meta: plain data describing the run (controller, plant, options).
        fine: the plant between the ticks, or None (the default; :func:`~scara_pin.sim.simulator.simulate`
            with ``output_rate``): a SimulationResult on t_fine = j·dt/m (m points a tick, the
            ticks included) with q, v, the held τ, x and the reference at those times
            (:mod:`scara_pin.sim.dense`); its ``sliding`` and ``fine`` are None, its ``meta``
            the run's plus ``record = "fine"`` and ``output_rate`` [Hz].
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray
    v_ref: np.ndarray
    a_ref: np.ndarray
    x: np.ndarray
    x_ref: np.ndarray
    sliding: np.ndarray | None = None
    dt: float = 1e-3
    substeps: int = 1
    meta: dict[str, Any] = field(default_factory=dict)
    fine: SimulationResult | None = None

    @property
    def joint_error(self) -> np.ndarray:
        """Joint error q − q_ref, (N, nv) [rad | m] (plain difference: valid for nq = nv robots)."""
        return self.q - self.q_ref

    @property
    def task_error(self) -> np.ndarray:
        """Cartesian tracking error ‖x − x_ref‖, (N,) [m]."""
        return np.linalg.norm(self.x - self.x_ref, axis=1)

    @property
    def x_desired(self) -> np.ndarray:
        """Alias of ``x_ref`` (the desired tool path), (N, 3) [m]."""
        return self.x_ref

    def window(self, start: float, stop: float) -> SimulationResult:
        """The samples with start ≤ t ≤ stop [s]."""
        keep = (self.t >= start - 1e-12) & (self.t <= stop + 1e-12)
        kw = {name: (None if getattr(self, name) is None else getattr(self, name)[keep]) for name in _ARRAYS}
        return dataclasses.replace(self, **kw, fine=None if self.fine is None else self.fine.window(start, stop))

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write to a ``.npz`` file (arrays, plus meta as strict JSON), atomically; returns the path.

        ``".npz"`` is appended to ``path`` unless it ends so (as :func:`numpy.savez` does). The
        file is written to a temporary name and renamed into place: a crash or a full disk leaves
        the old file or the new one, never a truncated one.

        Args:
            path: the file to write.

        Raises:
            InvalidInputError: ``meta`` is one :meth:`load` would refuse (:func:`check_meta`: a
                NaN, a value JSON cannot hold, too deep or too long; the message gives its key);
                nothing is written.
            OSError: the file cannot be written (``filename`` names it); nothing is written.
        """
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        arrays = {n: getattr(self, n) for n in _ARRAYS if getattr(self, n) is not None}
        if self.fine is not None:  # the record between the ticks, as fine_t, fine_q, …
            arrays.update({f"fine_{n}": getattr(self.fine, n) for n in _ARRAYS if n != "sliding"})
            arrays["_fine_rate"] = np.array(float(self.fine.meta["output_rate"]))
        meta = np.array(strict_json.dumps(check_meta(self.meta), name="meta"))
        scalars = np.array([self.dt, self.substeps], dtype=float)
        _outputs.write_file(path, lambda handle: np.savez_compressed(handle, **arrays, _scalars=scalars, _meta=meta))
        return path

    @classmethod
    def load(
        cls, path: str | os.PathLike[str], *, verify: bool = True, max_bytes: int | None = None
    ) -> SimulationResult:
        """Read a file written by :meth:`save`, as an untrusted file (module docstring).

        Args:
            path: the ``.npz`` file.
            verify: if the file lies in an output directory (a ``manifest.json`` beside it),
                refuse it unless that run is complete and lists the file with its SHA-256
                (:func:`scara_pin._outputs.check_file`). Every file, with a manifest or not, is
                then checked for consistency. ``False`` skips the manifest (a run still going).
            max_bytes: the most bytes its arrays may take decompressed; default the smaller of
                :data:`MAX_LOAD_BYTES` and max(:data:`INFLATION_FLOOR`, :data:`MAX_INFLATION` ×
                the file's size). Pass a larger bound for a file you trust to be larger.

        Raises:
            ResultFileError: an :class:`~scara_pin.exceptions.InvalidInputError` of ``path``
                naming the field: the file is missing, a directory, unreadable, not a zip
                archive, holds a member twice or one save does not write, would inflate beyond
                ``max_bytes``, or its arrays, scalars and meta are not what save writes
                (module docstring).
            InvalidInputError: ``path`` is not a path, or the manifest does not vouch for it.
        """
        if not isinstance(path, str | os.PathLike) or not isinstance(os.fspath(path), str):
            raise InvalidInputError("path", path, "a path (str or os.PathLike) to a .npz file")
        if max_bytes is not None and (isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 0):
            raise InvalidInputError("max_bytes", max_bytes, "None or an integer ≥ 0 [bytes]")
        source = os.fspath(path)
        if verify:
            _outputs.check_file(source)
        members = _read_members(source, max_bytes)
        return _assemble(cls, source, members)


def _read_members(source: str, max_bytes: int | None) -> dict[str, np.ndarray]:
    """The arrays of a result file by name (``"t"``, ``"_meta"``, …), bounded before decompression."""
    try:
        if not os.path.isfile(source):
            what = "a directory, not a file" if os.path.isdir(source) else "no such file"
            raise ResultFileError(source, None, what)
        size = os.stat(source).st_size
        with open(source, "rb") as handle, zipfile.ZipFile(handle) as archive:
            infos = archive.infolist()
            seen: set[str] = set()
            for info in infos:
                if info.filename in seen:
                    raise ResultFileError(
                        source, info.filename, "stored twice in the archive (readers differ on which copy they read)"
                    )
                seen.add(info.filename)
                if info.filename not in _MEMBERS:
                    raise ResultFileError(source, info.filename, "a member SimulationResult.save does not write")
            total = sum(info.file_size for info in infos)
            bound = (
                max_bytes if max_bytes is not None else min(MAX_LOAD_BYTES, max(INFLATION_FLOOR, MAX_INFLATION * size))
            )
            if total > bound:
                raise ResultFileError(
                    source,
                    None,
                    f"its members take {total} bytes decompressed ({total / max(size, 1):.0f} times the file's "
                    f"{size} bytes), more than the bound {bound} bytes (max_bytes; default min(MAX_LOAD_BYTES = "
                    f"{MAX_LOAD_BYTES}, max({INFLATION_FLOOR}, {MAX_INFLATION} × the file's size))); nothing was "
                    "decompressed; pass max_bytes to read a file you trust",
                )
            return {info.filename[: -len(".npy")]: _read_member(source, archive, info) for info in infos}
    except (OSError, EOFError, zipfile.BadZipFile, zlib.error, NotImplementedError) as exc:
        raise ResultFileError(source, None, f"not a readable .npz archive ({type(exc).__name__}: {exc})") from None


def _read_member(source: str, archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """One ``.npy`` member: its header checked against its size in the zip, then read in chunks."""
    field = info.filename[: -len(".npy")]
    with archive.open(info) as member:
        try:
            version = np.lib.format.read_magic(member)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(member)
            elif version == (2, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(member)
            else:
                raise ValueError(f"npy format version {version}, expected 1.0 or 2.0")
        except ValueError as exc:
            raise ResultFileError(source, field, f"not a .npy array ({exc})") from None
        if field == "_meta":
            if dtype.kind != "U" or shape != ():
                raise ResultFileError(source, field, f"a {dtype} array of shape {shape}, expected one text")
        elif dtype.str != "<f8":
            raise ResultFileError(source, field, f"dtype {dtype}, expected float64 (<f8)")
        nbytes = math.prod(shape) * dtype.itemsize
        if member.tell() + nbytes != info.file_size:
            raise ResultFileError(
                source,
                field,
                f"its header says shape {shape} ({nbytes} bytes), the archive holds {info.file_size - member.tell()}",
            )
        buffer = bytearray(nbytes)
        view, filled = memoryview(buffer), 0
        while filled < nbytes:
            got = member.readinto(view[filled : filled + _CHUNK])
            if not got:
                raise ResultFileError(source, field, f"truncated after {filled} of {nbytes} bytes")
            filled += got
    return np.frombuffer(buffer, dtype=dtype).reshape(shape, order="F" if fortran else "C")


def _assemble(cls: type[SimulationResult], source: str, members: dict[str, np.ndarray]) -> SimulationResult:
    """The result of checked members, each checked against the others (module docstring)."""
    for name in (*_FINE, "_scalars", "_meta"):
        if name not in members:
            raise ResultFileError(source, name, "missing")
    scalars = members["_scalars"]
    if scalars.shape != (2,):
        raise ResultFileError(source, "_scalars", f"shape {scalars.shape}, expected (2,): dt and substeps")
    dt, substeps = (float(x) for x in scalars)
    if not (math.isfinite(dt) and dt > 0):
        raise ResultFileError(source, "dt", f"{dt!r}, expected a finite period > 0 [s]")
    if not (math.isfinite(substeps) and substeps == int(substeps) and 1 <= substeps <= 2**53):
        raise ResultFileError(
            source, "substeps", f"{substeps!r}, expected an integer ≥ 1 (at most 2⁵³, which float64 holds exactly)"
        )
    try:
        meta = _outputs.read_json(str(members["_meta"][()]), max_bytes=MAX_META_BYTES, max_depth=MAX_META_DEPTH)
    except ValueError as exc:
        raise ResultFileError(source, "meta", f"not strict JSON within the bounds ({exc})") from None
    try:
        meta = check_meta(meta)
    except InvalidInputError as exc:
        fault = f"{exc.expected} ({exc.detail})" if exc.detail else exc.expected
        raise ResultFileError(source, exc.argument, fault) from None
    for key, value in (("dt", dt), ("substeps", substeps)):
        if key in meta and meta[key] != value:
            raise ResultFileError(source, f"meta[{key!r}]", f"{meta[key]!r}, but the file's {key} is {value!r}")
    t = members["t"]
    _check_time(source, "t", t, dt, None)
    arrays = _check_columns(source, "", members, len(t))
    kw = dict(dt=dt, substeps=int(substeps))
    fine_names = [n for n in _FINE if f"fine_{n}" in members]
    if not fine_names:
        if "_fine_rate" in members:
            raise ResultFileError(source, "_fine_rate", "a rate without the fine_* arrays it describes")
        return cls(**arrays, **kw, meta=meta, fine=None)
    if len(fine_names) != len(_FINE) or "_fine_rate" not in members:
        missing = [f"fine_{n}" for n in _FINE if n not in fine_names] + [n for n in ("_fine_rate",) if n not in members]
        raise ResultFileError(source, missing[0], f"missing, beside {len(fine_names)} other fine_* arrays")
    rate = members["_fine_rate"]
    if rate.shape != () or not (math.isfinite(float(rate)) and float(rate) > 0):
        raise ResultFileError(source, "_fine_rate", f"{rate!r}, expected one finite rate > 0 [Hz]")
    rate = float(rate)
    m = round(rate * dt)
    if m < 1 or abs(m - rate * dt) > 1e-9 * m:
        raise ResultFileError(
            source, "_fine_rate", f"{rate!r} Hz, expected a whole multiple ≥ 1 of 1/dt = {1 / dt:.12g} Hz"
        )
    recorded = meta.get("output_rate")
    if isinstance(recorded, int | float) and not isinstance(recorded, bool) and abs(recorded - rate) > 1e-12 * rate:
        raise ResultFileError(source, "meta['output_rate']", f"{recorded!r}, but the fine record's rate is {rate!r}")
    fine_t = members["fine_t"]
    _check_time(source, "fine_t", fine_t, dt / m, (len(t) - 1) * m + 1)
    if not np.array_equal(fine_t[::m], t):
        raise ResultFileError(
            source, "fine_t", f"its every {m}th sample is not t (the ticks are among the fine samples)"
        )
    fine = _check_columns(source, "fine_", members, len(fine_t), like=arrays)
    fine_result = cls(**fine, **kw, meta=dict(meta, record="fine", output_rate=rate))
    return cls(**arrays, **kw, meta=meta, fine=fine_result)


def _check_time(source: str, name: str, t: np.ndarray, step: float, length: int | None) -> None:
    """Times ``t`` of shape (length,) (any length ≥ 1 when None), finite, increasing by ``step`` (within _STEP_RTOL)."""
    if t.ndim != 1 or len(t) < 1 or (length is not None and len(t) != length):
        want = f"({length},)" if length is not None else "(N,) with N ≥ 1"
        raise ResultFileError(source, name, f"shape {t.shape}, expected {want}")
    if not np.isfinite(t).all():
        raise ResultFileError(source, name, f"a non-finite entry at index {int(np.flatnonzero(~np.isfinite(t))[0])}")
    steps = np.diff(t)
    off = np.abs(steps - step) > _STEP_RTOL * step
    if off.any():
        i = int(np.flatnonzero(off)[0])
        raise ResultFileError(
            source, name, f"t[{i + 1}] − t[{i}] = {float(steps[i])!r}, expected the step {step!r} [s] (increasing)"
        )


def _check_columns(
    source: str, prefix: str, members: dict[str, np.ndarray], n: int, like: dict[str, np.ndarray] | None = None
) -> dict[str, np.ndarray]:
    """The arrays (t and the rest) of the ticks or of the fine record, shapes and finiteness checked.

    q and q_ref are (n, nq), v, τ, q̇_ref, q̈_ref and s (n, nv) with 1 ≤ nv ≤ nq, x and x_ref
    (n, 3); with ``like`` (the ticks' arrays) the column counts must be theirs.
    """
    names = _FINE if like is not None else _ARRAYS
    out = {name: members.get(prefix + name) for name in names}
    q, v = out["q"], out["v"]
    nq = q.shape[1] if q.ndim == 2 else 0
    nv = v.shape[1] if v.ndim == 2 else 0
    if like is not None:
        nq, nv = like["q"].shape[1], like["v"].shape[1]
    if not 1 <= nv <= nq:
        raise ResultFileError(
            source,
            prefix + ("q" if nq < 1 else "v"),
            f"shapes q {q.shape}, v {v.shape}: expected (N, nq), (N, nv), 1 ≤ nv ≤ nq",
        )
    cols = {"t": None, "q": nq, "q_ref": nq, "x": 3, "x_ref": 3}
    for name, arr in out.items():
        if arr is None:
            continue  # sliding, which save writes only when the controller has one
        want = (n,) if cols.get(name, nv) is None else (n, cols.get(name, nv))
        if arr.shape != want:
            raise ResultFileError(source, prefix + name, f"shape {arr.shape}, expected {want}")
        if not (math.isfinite(float(arr.sum())) or np.isfinite(arr).all()):
            bad = np.argwhere(~np.isfinite(arr))[0]
            raise ResultFileError(source, prefix + name, f"a non-finite entry at index {tuple(int(i) for i in bad)}")
    return out
