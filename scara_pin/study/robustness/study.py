"""The robustness study: many plants, payloads and noise seeds, several controllers, on Dask.

:func:`run_study` splits the runs into chunks (:attr:`~scara_pin.study.robustness.options.Settings.chunks`),
runs each chunk as one Dask task (Dask costs 0.2–1 ms a task, so a task is many runs) on a
:class:`distributed.LocalCluster` of ``workers`` processes, one thread each, or on the cluster
behind ``scheduler``; ``workers=0`` runs the chunks in this process without Dask. A worker
returns its rows to the client, which writes them as one Parquet file per chunk,
``chunks/chunk-<first run>.parquet``, atomically, through the output manifest
(:mod:`scara_pin._outputs`): the workers need no shared file system.

**Resume.** The manifest keeps the settings (:class:`~scara_pin.study.robustness.options.Settings`)
and each finished chunk's SHA-256 and size. A restart with the same ``out`` and the same settings
keeps the chunk files that are listed and whole, and runs the others; other settings are
refused, naming the first that differs. The report is written last, then the manifest is
marked complete. Rows, seeding and schema: :mod:`scara_pin.study.robustness.runs` and
docs/robustness.md.

**Faults** (docs/limits.md, "A study's faults"). A chunk's rows are a function of (settings,
its runs) alone, so a chunk run twice, or by another worker, gives the same bytes. A worker
that dies is Dask's to handle: the scheduler hands its chunks to the other workers and the
nanny starts a new one; the client never sees it. What Dask cannot mend stops the study with a
:class:`~scara_pin.exceptions.StudyInterruptedError` that names what was lost and how many
chunks are kept: a lost scheduler (its address), a chunk whose task killed every worker that
ran it (Dask's ``KilledWorker``), a file that could not be written (a full disk). Every chunk the
manifest lists stays whole (atomic writes), and the same call resumes.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import errno
import hashlib
import io
import logging
import math
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ... import _json as strict_json
from ... import _outputs
from ..._optional import require
from ...batch import numba_engine
from ...control import registry
from ...exceptions import InvalidInputError, StudyInterruptedError
from ...model.scara import load_scara
from ...sim.actuators import TorqueLimit
from ...sim.results import SimulationResult
from ..scenarios import make_controller, run_scenario, with_changes
from .batched import batched_laws, implicit_laws, warm_up
from .options import Settings
from .runs import COLUMNS, METRICS, base_scenario, measurement_noise, run_chunk, run_plant

if TYPE_CHECKING:
    import distributed
    import pyarrow as pa

#: Runs whose plants are drawn in the client before any task starts, so that a spread with no
#: realisable plant is refused at once rather than by a worker.
PREFLIGHT = 16
#: Most local worker processes.
MAX_WORKERS = 256
#: Seconds to wait for a scheduler before calling it unreachable.
CONNECT_TIMEOUT = 5.0
#: The settings key that marks a robustness study's manifest.
STUDY = "robustness"
#: Dask's reason for the futures it cancels when their client loses its scheduler.
_SCHEDULER_LOST = "scheduler-connection-lost"

#: A chunk runner: (settings, run indices) → rows with the keys of ``COLUMNS``.
Runner = Callable[[Settings, Sequence[int]], list[dict[str, object]]]


@dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` did.

    Attributes:
        out: the output directory.
        settings: the study's settings.
        computed: chunks run by this call.
        kept: chunks found finished in ``out`` and not run again.
        rows: the number of rows (runs × controllers) in the directory.
        report: files written by the ``report`` callback.
    """

    out: Path
    settings: Settings
    computed: int
    kept: int
    rows: int
    report: tuple[Path, ...] = ()


def chunk_name(runs: range) -> str:
    """The Parquet file of a chunk, relative to the output directory."""
    return f"chunks/chunk-{runs.start:07d}.parquet"


def _schema() -> pa.Schema:
    pa = require("pyarrow", STUDY, purpose="the robustness study's Parquet files")
    ints = {"seed", "run", "draws", "noise_seed"}
    strings = {"controller", "scenario", "status", "error"}
    fields = [(c, pa.int64() if c in ints else pa.string() if c in strings else pa.float64()) for c in COLUMNS]
    return pa.schema(fields)


def _parquet(rows: list[dict[str, object]]) -> bytes:
    """The rows as one Parquet file's bytes (the schema of docs/robustness.md)."""
    pa = require("pyarrow", STUDY, purpose="the robustness study's Parquet files")
    pq = require("pyarrow.parquet", STUDY, purpose="the robustness study's Parquet files")
    table = pa.Table.from_pylist(rows, schema=_schema())
    buffer = io.BytesIO()
    pq.write_table(table, buffer)
    return buffer.getvalue()


def _known(name: object) -> object:
    """The catalogue name of a registered law or alias; anything else as given (Settings refuses it by name)."""
    try:
        return registry.resolve(name)
    except InvalidInputError:
        return name


def _settings(runs: int, controllers: Sequence[str], **fields: Any) -> Settings:
    if isinstance(controllers, str):
        raise InvalidInputError("controllers", controllers, "a sequence of controller names, e.g. ['CTC', 'TSM']")
    names = tuple(_known(c) for c in controllers)
    return Settings(runs=runs, controllers=names, **fields)


def _refuse_other_settings(directory: Path, settings: dict[str, object]) -> dict[str, dict[str, object]]:
    """The finished chunks of an earlier run of the same study in ``directory`` (name → manifest entry).

    Raises:
        InvalidInputError: the directory holds another study, or this one with other settings.
    """
    report = _outputs.verify(directory)
    if report.manifest is None:
        return {}
    old = report.manifest.get("settings")
    if not isinstance(old, dict) or old.get("study") != STUDY:
        expected = "a new directory or one of a robustness study"
        raise InvalidInputError("out", str(directory), expected, "it holds another run")
    for key in sorted(set(old) | set(settings)):
        if old.get(key) != settings.get(key):
            raise InvalidInputError(
                key,
                settings.get(key),
                f"{old.get(key)!r}, the setting of the study in {directory} (or another out directory)",
                "a restart must repeat the study's settings",
            )
    kept = {}
    for rel, entry in report.manifest["files"].items():
        path = directory / rel
        if rel.startswith("chunks/") and path.is_file() and path.stat().st_size == entry["size"]:
            if hashlib.sha256(path.read_bytes()).hexdigest() == entry["sha256"]:
                kept[rel] = dict(entry)
    return kept


def _task(runner: Runner, settings: Settings, runs: list[int]) -> bytes:
    """One Dask task: a chunk's rows, as Parquet bytes (small to send back)."""
    return _parquet(runner(settings, runs))


def _one_thread(settings: Settings) -> None:
    """One numba thread in a Dask worker, since the workers are the parallelism."""
    if settings.engine == "numba":
        require("numba", "fast", purpose="the batched simulator's compiled engine").set_num_threads(1)


def _worker_task(runner: Runner, settings: Settings, runs: list[int], after: object = (), laws: tuple = ()) -> bytes:
    """:func:`_task` on a Dask worker (``after``: the warm-ups' results, which it waits for).

    ``laws``: the registry entries of the study's controllers, registered in the worker's
    process if it lacks them (a user's own law, registered in the parent only).
    """
    registry.ensure(laws)
    _one_thread(settings)
    return _task(runner, settings, runs)


def _warm_task(settings: Settings, part: str) -> None:
    """:func:`~scara_pin.study.robustness.batched.warm_up` on a Dask worker."""
    _one_thread(settings)
    warm_up(settings, part)


def _warm_ups(client: object, settings: Settings, runner: Runner, nominal: object) -> list:
    """Futures compiling the kernel and the implicit step on two different workers, before any chunk.

    Numba's cache is shared by the workers of one machine: from a cold cache each worker would
    compile both, one after the other (about 70 s). Here one compiles the kernel (about 44 s)
    while another compiles the implicit step (about 26 s), the chunks wait for both, then
    every worker loads the two from the cache (under a second). None for another engine or
    runner; from a warm cache the warm-ups only load.
    """
    if runner is not run_chunk or settings.engine != "numba":
        return []
    parts = ("kernel", "implicit") if implicit_laws(settings, nominal) else ("kernel",)
    workers = sorted(client.scheduler_info().get("workers", {}))
    futures = []
    for i, part in enumerate(parts):
        where = {"workers": [workers[i % len(workers)]], "allow_other_workers": True} if workers else {}
        futures.append(client.submit(_warm_task, settings, part, pure=False, **where))
    return futures


def preflight(settings: Settings, nominal: object) -> None:
    """Refuse, before any task, a controller the settings' engine does not run (named ``engine``).

    Raises:
        InvalidInputError: argument ``engine`` (a law the engine does not batch), or
            MissingDependencyError: numba missing for ``engine="numba"``.
    """
    if settings.engine == "simulate":
        return
    if settings.engine == "numba":
        require("numba", "fast", purpose="the batched simulator's compiled engine (engine='numba')")
    for name in settings.controllers:
        if registry.entry(name).law.batch is None:
            expected = f"'simulate' for controller {name}"
            raise InvalidInputError("engine", settings.engine, expected, "its law has no batch form")
    for name, law in batched_laws(settings, nominal).items():
        if settings.engine == "numba":
            try:
                numba_engine.check_law(law, False)
            except InvalidInputError:
                expected = f"'numpy' or 'simulate' for controller {name}"
                raise InvalidInputError("engine", settings.engine, expected, "numba does not run its law") from None


def _client(workers: int, scheduler: str | None, timeout: float) -> tuple[Any, Any]:
    """(client, cluster or None): a LocalCluster of ``workers`` processes, or the scheduler's."""
    distributed = require("distributed", STUDY, purpose="the robustness study on Dask")
    if scheduler is not None:
        try:
            return distributed.Client(scheduler, timeout=timeout), None
        except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError for a malformed address
            raise InvalidInputError(
                "scheduler",
                scheduler,
                "the address of a running Dask scheduler, e.g. tcp://host:8786",
                f"unreachable within {timeout:g} s: {type(exc).__name__}: {exc}",
            ) from None
    cluster = distributed.LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    )
    return distributed.Client(cluster), cluster


class _Stop:
    """Makes a study's :class:`~scara_pin.exceptions.StudyInterruptedError`: what is kept so far, of how many.

    ``kept`` counts the chunks the manifest on disk lists: those found at the start until
    :attr:`manifest` is set, then the manifest's.
    """

    def __init__(self, directory: Path, kept: int, total: int) -> None:
        self.directory = directory
        self.manifest: _outputs.Manifest | None = None
        self._kept = kept
        self.total = total

    def __call__(self, lost: str, path: str, remedy: str) -> StudyInterruptedError:
        """The error for ``lost`` (in words), at ``path``, with what to do (``remedy``)."""
        kept = self._kept if self.manifest is None else sum(rel.startswith("chunks/") for rel in self.manifest.files)
        return StudyInterruptedError(str(self.directory), lost, path, kept, self.total, remedy)

    @contextlib.contextmanager
    def writing(self, chunk: str | None = None) -> Iterator[None]:
        """Writes to the output directory; an :class:`OSError` (a full disk) becomes the study's error.

        ``chunk``: the chunk being recorded. If its file was written but the manifest could not
        be, it is taken off the manifest's list too: it was never listed on disk, and a resume
        runs it again.
        """
        try:
            yield
        except OSError as exc:
            if chunk is not None and self.manifest is not None:
                self.manifest.files.pop(chunk, None)
            path = str(exc.filename) if exc.filename is not None else str(self.directory)
            if exc.errno in (errno.ENOSPC, errno.EFBIG, errno.EDQUOT):
                remedy = "free space on its disk (or raise the quota or the file-size limit)"
            else:
                remedy = f"make {self.directory} writable"
            raise self(f"could not write {path} ({exc.strerror or exc})", path, remedy) from exc


def _gathered(
    client: distributed.Client, futures: dict[Any, range], address: str, stop: _Stop
) -> Iterator[tuple[range, bytes]]:
    """(chunk, Parquet bytes) of each task as it ends; what Dask could not mend raises the study's error.

    The futures are waited for on ``client``'s event loop. :func:`distributed.as_completed`
    takes the loop of the default client otherwise, which is the caller's when the study runs
    inside ``with Client(...)``: then a chunk whose result a dying worker held (Dask recomputes
    it) raised "Event ... bound to a different event loop" (found by the killed-worker test).

    A worker that dies is not seen here: the scheduler runs its tasks again elsewhere. Seen
    here, as :class:`~scara_pin.exceptions.StudyInterruptedError`: the scheduler lost (Dask
    cancels every future of a client that loses its scheduler; or, when the scheduler dies while
    a result is being fetched, the fetch's connection is reset: ``CommClosedError``, seen twice
    in 2026-12-22's runs of ``tests/test_study_faults.py`` under load), and a task that killed
    ``allowed-failures`` + 1 workers in turn (Dask's ``KilledWorker``). A task's own exception
    is raised as it is.
    """
    distributed = require("distributed", STUDY, purpose="the robustness study on Dask")
    for future in distributed.as_completed(futures, loop=client.loop):
        chunk = futures[future]
        try:
            data = future.result()
        except concurrent.futures.CancelledError as exc:
            reason = getattr(exc, "reason", "cancelled")
            if reason != _SCHEDULER_LOST:
                lost = f"Dask cancelled the task of {chunk_name(chunk)} ({reason})"
                raise stop(lost, address, "find why in the scheduler's logs") from exc
            lost = f"its Dask scheduler {address} went away (Dask: {reason})"
            remedy = "start a scheduler and its workers again (or run without one, on a LocalCluster)"
            raise stop(lost, address, remedy) from exc
        except distributed.comm.CommClosedError as exc:  # the gather's connection reset as the scheduler died
            lost = f"its Dask scheduler {address} went away while a result was fetched (Dask: {exc})"
            remedy = "start a scheduler and its workers again (or run without one, on a LocalCluster)"
            raise stop(lost, address, remedy) from exc
        except distributed.KilledWorker as exc:
            name = chunk_name(chunk)
            lost = (
                f"each of the {exc.allowed_failures + 1} Dask workers that ran {name} (runs {chunk.start} to "
                f"{chunk.stop - 1}) died running it"
            )
            remedy = "find why in the workers' logs (memory, a crash in compiled code)"
            raise stop(lost, name, remedy) from exc
        yield chunk, data


def run_study(
    out: str | os.PathLike[str],
    *,
    runs: int,
    spread: float = 0.35,
    payload: tuple[float, float] = (0.0, 0.0),
    noise: tuple[float, float] = (0.0, 0.0),
    controllers: Sequence[str] = ("CTC", "TSM", "ITSM", "ATSM"),
    scenario: str = "circle",
    duration: float | None = None,
    seed: int = 0,
    chunk_size: int | None = None,
    max_redraws: int = 100,
    friction: tuple[float, float] = (0.0, 0.0),
    saturate: bool = False,
    engine: str = "numba",
    workers: int = 2,
    scheduler: str | None = None,
    progress: Callable[..., Iterable] | None = None,
    report: Callable[..., Sequence[Path]] | None = None,
    runner: Runner = run_chunk,
    timeout: float = CONNECT_TIMEOUT,
) -> StudyResult:
    """Run (or resume) a robustness study into ``out`` (module docstring).

    Args:
        out: the output directory; a restart with the same one resumes.
        runs: number of plants.
        spread: base parameters uniform within nominal · (1 ± spread), in [0, 1).
        payload: (low, high) point mass at the tool [kg].
        noise: (q_std, v_std) measurement noise [rad, rad/s].
        controllers: names (``"CTC"``, ``"TSM"``, ``"ITSM"``, ``"ITSM-tuned"``, ``"ATSM"``,
            or the command line's lower-case ones).
        scenario: ``"circle"``, ``"polyline"`` or ``"disturbance"``.
        duration: simulated time [s] (default the scenario's).
        seed: the study's seed.
        chunk_size: runs per task and per Parquet file (None: 250 batched, 25 with ``simulate``).
        max_redraws: draws per run before the spread is refused.
        friction: (low, high) scale of the real SCARA's joint friction, drawn per run.
        saturate: clip the torque to the drives' effort limits.
        engine: ``"numba"`` (the batched simulator compiled, the extra ``fast``), ``"numpy"``
            (batched) or ``"simulate"`` (Pinocchio, run by run); a setting, since the rows of
            the batched engines equal ``simulate``'s to rounding only.
        workers: local worker processes (0: in this process, without Dask); ignored with
            ``scheduler``.
        scheduler: a Dask scheduler's address (``tcp://host:8786``), or None for a LocalCluster.
        progress: wraps the iterable of finished chunks, called as ``progress(it, total=n)``
            (e.g. ``tqdm``); each chunk it yields is written and listed in the manifest before
            the next is asked for.
        report: called last as ``report(table, out, written=manifest.add)``, returns the files
            it wrote (:func:`scara_pin.viz.robustness_report.write_report`).
        runner: what runs one chunk (default :func:`~scara_pin.study.robustness.runs.run_chunk`,
            which runs the settings' ``engine``), or another callable with its interface.
        timeout: seconds to wait for ``scheduler`` [s].

    Returns:
        A :class:`StudyResult`.

    Raises:
        InvalidInputError: a setting out of range (named), a spread with no realisable plant
            (``spread``, naming the parameter), other settings than those in ``out`` (named),
            an unreachable scheduler (``scheduler``, naming the address).
        MissingDependencyError: dask or pyarrow missing (the ``robustness`` extra).
        StudyInterruptedError: the study stopped before its end, keeping what it finished: its
            scheduler went away (naming the address), a chunk's task killed every worker that
            ran it (naming the chunk), or a file could not be written (naming the file; a full
            disk). The same call resumes it.
    """
    settings = _settings(
        runs,
        controllers,
        spread=spread,
        payload=payload,
        noise=noise,
        scenario=scenario,
        duration=duration,
        seed=seed,
        chunk_size=chunk_size,
        max_redraws=max_redraws,
        friction=friction,
        saturate=saturate,
        engine=engine,
    )
    if isinstance(workers, bool) or not isinstance(workers, int) or not 0 <= workers <= MAX_WORKERS:
        raise InvalidInputError("workers", workers, f"an integer in [0, {MAX_WORKERS}]")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise InvalidInputError("scheduler", scheduler, "a Dask scheduler's address, e.g. tcp://host:8786")
    if not (isinstance(timeout, int | float) and math.isfinite(timeout) and timeout > 0):
        raise InvalidInputError("timeout", timeout, "a time > 0 [s]")
    _schema()  # the extra is there before any work
    nominal = load_scara()
    for run in range(min(settings.runs, PREFLIGHT)):
        run_plant(settings, run, nominal)
    if runner is run_chunk:
        preflight(settings, nominal)
    directory = Path(out)
    if directory.exists() and not directory.is_dir():
        raise InvalidInputError("out", str(directory), "a directory to write (or to resume)", "it is a file")
    recorded = {"study": STUDY, **settings.as_dict()}
    strict_json.check(recorded, "settings")
    kept = _refuse_other_settings(directory, recorded) if (directory / _outputs.MANIFEST).is_file() else {}
    client = cluster = None
    todo = [c for c in settings.chunks if chunk_name(c) not in kept]
    if todo and (scheduler is not None or workers > 0):
        client, cluster = _client(workers, scheduler, timeout)
    stop = _Stop(directory, len(kept), len(settings.chunks))
    try:
        with stop.writing():
            manifest = stop.manifest = _outputs.begin(directory, recorded, keep=kept)
            (directory / "chunks").mkdir(exist_ok=True)
        if client is None:
            done: Iterable = ((c, _task(runner, settings, list(c))) for c in todo)
        else:
            warm = _warm_ups(client, settings, runner, nominal)
            laws = registry.entries(settings.controllers)
            futures = {client.submit(_worker_task, runner, settings, list(c), warm, laws, pure=False): c for c in todo}
            done = _gathered(client, futures, scheduler or cluster.scheduler_address, stop)
        for chunk, data in progress(done, total=len(todo)) if progress is not None else done:
            with stop.writing(chunk_name(chunk)):
                manifest.write(chunk_name(chunk), data)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    table = load_results(directory)
    with stop.writing():
        written = tuple(report(table, directory, written=manifest.add)) if report is not None else ()
        manifest.finish()
    return StudyResult(directory, settings, len(todo), len(kept), table.num_rows, written)


def load_settings(out: str | os.PathLike[str]) -> Settings:
    """The settings of the study in ``out``, from its manifest."""
    report = _outputs.verify(out)
    data = report.manifest.get("settings") if report.manifest is not None else None
    if not isinstance(data, dict) or data.get("study") != STUDY:
        detail = report.problems[0] if report.problems else ""
        raise InvalidInputError("out", str(out), "the output directory of a robustness study", detail)
    fields = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items() if k != "study"}
    return Settings(**fields)


def load_results(out: str | os.PathLike[str]) -> pa.Table:
    """Every row of the study in ``out`` (a :class:`pyarrow.Table`), sorted by run, then controller order."""
    pa = require("pyarrow", STUDY, purpose="reading the robustness study")
    pq = require("pyarrow.parquet", STUDY, purpose="reading the robustness study")
    paths = sorted((Path(out) / "chunks").glob("chunk-*.parquet"))
    if not paths:
        return pa.Table.from_pylist([], schema=_schema())
    return pa.concat_tables([pq.read_table(p, schema=_schema()) for p in paths])


def rerun(out: str | os.PathLike[str], run: int, controller: str) -> SimulationResult:
    """Run one plant of the study in ``out`` again, alone: its plant, payload and noise from (seed, run).

    Args:
        out: the study's output directory (its manifest holds the settings).
        run: the run index.
        controller: one of the study's controllers.

    Returns:
        The run's :class:`~scara_pin.sim.results.SimulationResult`;
        :func:`~scara_pin.study.robustness.runs.score` of it gives the row's metrics: the same
        numbers for ``engine="simulate"``, the same to rounding for the batched engines
        (docs/batched.md: 1e-10 rad on the trajectory).
    """
    settings = load_settings(out)
    if isinstance(run, bool) or not isinstance(run, int) or not 0 <= run < settings.runs:
        raise InvalidInputError("run", run, f"a run index in [0, {settings.runs})")
    name = _known(controller)
    if name not in settings.controllers:
        raise InvalidInputError("controller", controller, f"one of the study's {list(settings.controllers)}")
    nominal = load_scara()
    plant = run_plant(settings, run, nominal).robot
    sc = with_changes(base_scenario(settings), controller=name)
    noise = measurement_noise(settings, run)
    limit = TorqueLimit.MODEL if settings.saturate else None
    ctrl = make_controller(nominal, sc, plant)
    return run_scenario(sc, nominal, controller=ctrl, plant=plant, noise=noise, torque_limit=limit)


__all__ = [
    "CONNECT_TIMEOUT",
    "MAX_WORKERS",
    "METRICS",
    "PREFLIGHT",
    "Runner",
    "StudyResult",
    "chunk_name",
    "load_results",
    "load_settings",
    "rerun",
    "run_study",
]
