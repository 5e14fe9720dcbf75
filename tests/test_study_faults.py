"""Faults in a robustness study (issue 25, item 6): a killed worker, a lost scheduler, a full disk.

One study (200 plants in 20 chunks, 0.1 s of the circle, two controllers, payload and noise) is
run undisturbed in this process once. Each fault strikes at a deterministic point: right after
the first chunk is recorded (run_study asks its ``progress`` iterable for the next chunk only
once the last one is in the manifest). The disturbed study's rows are then compared bit for
bit with the undisturbed ones. The tests' own waits have deadlines that fail naming what they waited for.
Marked ``exhaustive``, at the end: the issue's 2,000-plant killed worker, and a chunk that
kills every worker on a real cluster (here Dask's KilledWorker is faked).
"""

from __future__ import annotations

import contextlib
import errno
import json
import logging
import os
import select
import signal
import subprocess
import sys
import time
import types

import pytest

dask = pytest.importorskip("dask")
distributed = pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from test_robustness import STUDY, _rows  # noqa: E402

from scara_pin import _outputs  # noqa: E402
from scara_pin._outputs import verify  # noqa: E402
from scara_pin.exceptions import StudyInterruptedError  # noqa: E402
from scara_pin.study import robustness  # noqa: E402
from scara_pin.study.robustness import study as robustness_study  # noqa: E402
from scara_pin.study.robustness.runs import run_chunk  # noqa: E402

#: test_robustness's study (payload, noise, CTC and TSM), with more plants and shorter runs.
FAULTS = {**STUDY, "runs": 200, "chunk_size": 10, "duration": 0.1, "seed": 11}
CHUNKS = 20
#: The most seconds any one wait of these tests may take (a Dask start-up on a loaded machine is ~5 s).
DEADLINE = 120.0


@pytest.fixture(scope="module")
def undisturbed(tmp_path_factory):
    out = tmp_path_factory.mktemp("undisturbed")
    result = robustness.run_study(out, workers=0, **FAULTS)
    assert (result.computed, result.rows) == (CHUNKS, 2 * FAULTS["runs"])
    return _rows(out)


def _after_first_chunk(action):
    """A ``progress`` hook that calls ``action()`` once, when the first chunk is in the manifest."""

    def progress(chunks, total):
        for i, item in enumerate(chunks):
            yield item  # run_study records this chunk before it asks for the next
            if i == 0:
                action()

    return progress


@contextlib.contextmanager
def _cluster(workers):
    with (
        distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield cluster, client


def _kill_a_busy_worker(client):
    """SIGKILL a worker process while it runs a chunk's task; returns its address."""
    deadline = time.monotonic() + DEADLINE
    while time.monotonic() < deadline:
        running = client.run(lambda dask_worker: [str(ts.key) for ts in dask_worker.state.executing])
        busy = [address for address, keys in running.items() if any(k.startswith("_worker_task") for k in keys)]
        if busy:
            os.kill(client.run(os.getpid, workers=busy[:1])[busy[0]], signal.SIGKILL)
            return busy[0]
        states = client.run_on_scheduler(lambda dask_scheduler: {ts.state for ts in dask_scheduler.tasks.values()})
        assert states & {"waiting", "queued", "processing"}, f"every chunk ended before a worker was killed: {states}"
        time.sleep(0.01)
    raise AssertionError(f"no worker ran a chunk within {DEADLINE} s")


def _study_with_a_killed_worker(out, settings):
    """The study on a 2-worker LocalCluster, a worker SIGKILLed mid-chunk; (result, its address, the workers after)."""
    killed = []
    with _cluster(2) as (cluster, client):
        progress = _after_first_chunk(lambda: killed.append(_kill_a_busy_worker(client)))
        result = robustness.run_study(out, scheduler=cluster.scheduler_address, progress=progress, **settings)
        after = set(client.scheduler_info()["workers"])
    assert len(killed) == 1
    return result, killed[0], after


def test_a_killed_worker_loses_nothing_and_changes_no_bit(undisturbed, tmp_path):
    result, killed, after = _study_with_a_killed_worker(tmp_path, FAULTS)
    assert killed not in after  # it died; the scheduler gave its chunk to a worker that lives
    assert (result.computed, result.kept) == (CHUNKS, 0)
    assert _rows(tmp_path) == undisturbed and verify(tmp_path).ok


def test_a_chunk_that_killed_its_workers_is_named(monkeypatch, tmp_path):
    """Dask's KilledWorker becomes the study's error, naming the chunk (on a real cluster: the exhaustive test)."""

    class Dead:
        def result(self):
            raise distributed.KilledWorker("_worker_task-1", types.SimpleNamespace(address="tcp://127.0.0.1:1"), 3)

    monkeypatch.setattr(distributed, "as_completed", lambda futures, loop: iter(futures))
    stop = robustness_study._Stop(tmp_path, 5, CHUNKS)
    chunks = robustness_study._gathered(types.SimpleNamespace(loop=None), {Dead(): range(40, 50)}, "tcp://x:1", stop)
    with pytest.raises(StudyInterruptedError) as info:
        list(chunks)
    name = "chunks/chunk-0000040.parquet"
    assert (info.value.path, info.value.kept, info.value.total) == (name, 5, CHUNKS)
    assert f"each of the 4 Dask workers that ran {name} (runs 40 to 49) died running it" in str(info.value)
    assert f"5 of its {CHUNKS} chunks are finished and kept" in str(info.value)


#: A scheduler and one worker in a child process of their own, to be killed (a LocalCluster's
#: scheduler and nannies live in its process; the worker is that process's child).
_CLUSTER = """
import logging, time
import distributed
if __name__ == "__main__":
    cluster = distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.CRITICAL
    )
    print(cluster.scheduler_address, flush=True)
    while True:
        time.sleep(1)
"""


def test_a_lost_scheduler_is_named_and_a_restart_resumes(undisturbed, tmp_path):
    out, log = tmp_path / "study", tmp_path / "cluster.log"
    with (
        log.open("w") as stderr,
        subprocess.Popen(
            [sys.executable, "-c", _CLUSTER],
            stdout=subprocess.PIPE,
            stderr=stderr,
            text=True,
            start_new_session=True,  # its worker is in its process group, killed with it at the end
        ) as child,
    ):
        try:
            ready, _, _ = select.select([child.stdout], [], [], DEADLINE)
            address = child.stdout.readline().strip() if ready else ""
            assert address.startswith("tcp://"), f"no scheduler within {DEADLINE} s: {log.read_text()}"
            progress = _after_first_chunk(lambda: os.kill(child.pid, signal.SIGKILL))
            started = time.monotonic()
            with pytest.raises(StudyInterruptedError) as info:
                robustness.run_study(out, scheduler=address, progress=progress, timeout=2.0, **FAULTS)
            assert time.monotonic() - started < DEADLINE
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(child.pid, signal.SIGKILL)
    message = str(info.value)
    assert info.value.path == address and f"its Dask scheduler {address} went away" in message
    assert "start a scheduler and its workers again" in message and f"into {out} again" in message
    listed = [rel for rel in verify(out).manifest["files"] if rel.startswith("chunks/")]
    assert info.value.kept == len(listed) >= 1 and info.value.total == CHUNKS
    result = robustness.run_study(out, workers=0, **FAULTS)  # the restart, here without Dask
    assert (result.computed, result.kept) == (CHUNKS - len(listed), len(listed))
    assert _rows(out) == undisturbed and verify(out).ok


#: The study in a child whose disk is full once the first chunk is recorded: a file-size limit of
#: 0 bytes (RLIMIT_FSIZE), SIGXFSZ ignored so that a write raises EFBIG rather than killing it.
_FULL_DISK = """
import json, resource, signal, sys
from scara_pin.exceptions import StudyInterruptedError
from scara_pin.study import robustness
out, settings = sys.argv[1], {k: tuple(v) if isinstance(v, list) else v for k, v in json.loads(sys.argv[2]).items()}
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
def progress(chunks, total):
    for i, item in enumerate(chunks):
        yield item
        if i == 0:
            resource.setrlimit(resource.RLIMIT_FSIZE, (0, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
try:
    robustness.run_study(out, workers=0, progress=progress, **settings)
except StudyInterruptedError as exc:
    fields = {k: getattr(exc, k) for k in ("out", "path", "kept", "total")}
    print(json.dumps({**fields, "message": str(exc), "errno": exc.__cause__.errno}))
"""


def test_a_full_disk_loses_no_finished_chunk_and_a_rerun_resumes(undisturbed, tmp_path):
    out = tmp_path / "study"
    child = subprocess.run(
        [sys.executable, "-c", _FULL_DISK, str(out), json.dumps(FAULTS)],
        capture_output=True,
        text=True,
        timeout=DEADLINE,
    )
    assert child.returncode == 0 and child.stdout, child.stderr
    error = json.loads(child.stdout)
    chunk = out / "chunks" / "chunk-0000010.parquet"  # the second chunk, the first write on the full disk
    assert (error["errno"], error["path"], error["kept"], error["total"]) == (errno.EFBIG, str(chunk), 1, CHUNKS)
    assert f"could not write {chunk} (File too large)" in error["message"]
    assert "free space on its disk" in error["message"] and f"into {out} again" in error["message"]
    report = verify(out)
    assert report.problems == (f"{out / _outputs.MANIFEST}: incomplete (the run was interrupted, or is still running)",)
    assert list(report.manifest["files"]) == ["chunks/chunk-0000000.parquet"]  # whole, and nothing half-written
    result = robustness.run_study(out, workers=0, **FAULTS)  # the space is back
    assert (result.computed, result.kept) == (CHUNKS - 1, 1)
    assert _rows(out) == undisturbed and verify(out).ok


def test_a_chunk_written_but_not_listed_is_run_again(undisturbed, tmp_path, monkeypatch):
    """The disk fills between a chunk's file and the manifest that lists it: the chunk is not counted as kept."""
    real = _outputs.write_file
    second = tmp_path / "chunks" / "chunk-0000010.parquet"

    def write_file(path, data):
        if path.name == _outputs.MANIFEST and second.exists():
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, data)

    monkeypatch.setattr(_outputs, "write_file", write_file)
    with pytest.raises(StudyInterruptedError) as info:
        robustness.run_study(tmp_path, workers=0, **FAULTS)
    manifest = str(tmp_path / _outputs.MANIFEST)
    assert (info.value.path, info.value.kept) == (manifest, 1)
    assert f"could not write {manifest} (No space left on device)" in str(info.value)
    assert list(verify(tmp_path).manifest["files"]) == ["chunks/chunk-0000000.parquet"]
    monkeypatch.undo()
    result = robustness.run_study(tmp_path, workers=0, **FAULTS)
    assert (result.computed, result.kept) == (CHUNKS - 1, 1)
    assert _rows(tmp_path) == undisturbed and verify(tmp_path).ok


@pytest.mark.exhaustive
def test_a_killed_worker_in_a_2000_plant_study(tmp_path):
    """The issue's size: 2,000 plants in 20 chunks, 0.55 s of the circle; the same checks as the small test."""
    settings = {**FAULTS, "runs": 2000, "chunk_size": 100, "duration": 0.55}
    robustness.run_study(tmp_path / "undisturbed", workers=0, **settings)
    result, killed, after = _study_with_a_killed_worker(tmp_path / "killed", settings)
    assert killed not in after and (result.computed, result.kept) == (20, 0)
    assert _rows(tmp_path / "killed") == _rows(tmp_path / "undisturbed") and verify(tmp_path / "killed").ok


@pytest.mark.exhaustive
def test_a_chunk_that_kills_every_worker_is_named_and_the_rest_is_kept(undisturbed, tmp_path):
    """Dask's KilledWorker is the study's error, naming the chunk.

    After one death (allowed-failures 0), and with one task at a time on the worker
    (worker-saturation 1.0): Dask blames every task assigned to a dying worker, not only the
    one it was running.
    """

    def runner(settings, runs):
        if runs[0] == 40:
            os.kill(os.getpid(), signal.SIGKILL)
        return run_chunk(settings, runs)

    one_at_a_time = {"distributed.scheduler.allowed-failures": 0, "distributed.scheduler.worker-saturation": 1.0}
    with dask.config.set(one_at_a_time), _cluster(1) as (cluster, _):
        with pytest.raises(StudyInterruptedError) as info:
            robustness.run_study(tmp_path, scheduler=cluster.scheduler_address, runner=runner, **FAULTS)
    name = "chunks/chunk-0000040.parquet"
    assert info.value.path == name and f"{name} (runs 40 to 49) died running it" in str(info.value)
    assert "workers' logs" in str(info.value) and f"run the same study into {tmp_path} again" in str(info.value)
    listed = [rel for rel in verify(tmp_path).manifest["files"] if rel.startswith("chunks/")]
    assert info.value.kept == len(listed) and name not in listed and info.value.total == CHUNKS
    result = robustness.run_study(tmp_path, workers=0, **FAULTS)
    assert (result.computed, result.kept) == (CHUNKS - len(listed), len(listed))
    assert _rows(tmp_path) == undisturbed and verify(tmp_path).ok
