"""A study's independent runs on worker processes, or in this one, each phase behind a progress bar.

The reproduction's studies (the paper's scenarios, the sweep over T, the real plant) are many
runs that share nothing. Each run is a :class:`Task`: a function of the package and its
arguments, pickled to a worker and its result pickled back. A :class:`Plan` is one phase: its
tasks and the function that makes the phase's result from theirs, in the tasks' order.
:func:`submit` hands a plan's tasks to an executor, the costliest first (so that the last to
finish are short and no worker waits long for the other), and returns at once;
:meth:`Running.gather` waits for them, advancing the phase's bar as each one finishes. Without
an executor nothing runs until :meth:`~Running.gather`, which runs the tasks here, in order.
:func:`run` is the two at once.

**The same numbers.** A task computes in a worker what it computes here: the same code on the
same inputs, and every run is deterministic (seeded, fixed-step), so the results are the same
bits whichever process ran them and in whatever order they finished
(tests/test_parallel.py compares). A :class:`~scara_pin.model.robot.Robot` does not cross
processes (its Pinocchio data is per thread): a task given ``nominal=None`` loads the SCARA
once in its process (:func:`scara`), and a plan built on another robot runs here only.

**Workers.** :func:`workers` makes a :class:`concurrent.futures.ProcessPoolExecutor` of
``"spawn"`` processes: fresh interpreters that share no state with this one (no forked locks or
threads). Each starts with this process's ``sys.path`` minus the working directory, so that it
imports the package and its dependencies from where they are installed, never a stray module of
the directory it was started from. It ignores SIGINT, which the parent handles (Ctrl-C at a
terminal signals every process of the group; the parent then lets the running tasks end and
cancels the others), and it exits within half a second of its parent's death, SIGKILL included.
A spawned process imports the caller's main script again, as multiprocessing does: a script
that starts workers guards its top level with ``if __name__ == "__main__"``. A law registered
by the caller reaches the workers with the tasks (:func:`scara_pin.control.registry.ensure`).

**Progress.** ``progress(total=n, desc=phase)`` is called once a phase is gathered and returns a
bar with ``update(n)`` and ``close()``; ``tqdm.tqdm`` is one. The library never prints: the
command line passes tqdm (:mod:`scara_pin.cli.reproduce`).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import functools
import logging
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar

from ..exceptions import InvalidInputError
from ..model.robot import Robot
from ..model.scara import load_real_scara, load_scara

log = logging.getLogger(__name__)

R = TypeVar("R")

#: Most worker processes :func:`workers` starts.
MAX_WORKERS = 64

#: What a spawned worker runs first (:func:`workers`), before it unpickles any function of the package.
#: A worker blocked on the task queue would outlive a parent killed by SIGKILL (its siblings hold
#: the queue's other end open), so it watches its parent and exits when the parent is gone.
_WORKER_START = """\
import os, signal, sys, threading, time
signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
sys.path[:] = {path!r}  # the parent's, without the working directory
def watch():
    while os.getppid() == {parent}:
        time.sleep(0.5)
    os._exit(1)  # the parent is gone, however it went
threading.Thread(target=watch, name="parent-watch", daemon=True).start()
"""


class Bar(Protocol):
    """A progress bar: what ``progress(total=n, desc=phase)`` returns (a ``tqdm.tqdm`` is one)."""

    def update(self, n: int = 1) -> object:
        """Advance by ``n`` finished tasks."""

    def close(self) -> object:
        """The phase is over."""


#: ``progress(total=n, desc=phase)`` → a :class:`Bar` (module docstring), e.g. ``tqdm.tqdm``.
Progress = Callable[..., Bar]


@dataclass(frozen=True)
class Task:
    """One independent run: ``fn(*args)`` in some process.

    Attributes:
        fn: a function defined at the top level of a module (pickled by its name).
        args: its arguments (pickled; no :class:`~scara_pin.model.robot.Robot`).
        cost: a relative estimate of its run time (simulated ticks, say): the order of submission.
    """

    fn: Callable[..., Any]
    args: tuple = ()
    cost: float = 1.0

    def __post_init__(self) -> None:
        if not callable(self.fn):
            raise InvalidInputError("fn", self.fn, "a function of a module's top level")
        if not isinstance(self.args, tuple):
            raise InvalidInputError("args", self.args, "a tuple of the function's arguments")


@dataclass(frozen=True)
class Plan(Generic[R]):
    """A phase of a study: its tasks and how their results make the phase's result.

    Attributes:
        phase: the phase's name, on its bar ("scenarios", "period sweep", "real plant").
        tasks: the independent runs.
        finish: the tasks' results, in the tasks' order → the phase's result.
        local: the tasks hold a robot of the caller's, so they run in this process only.
    """

    phase: str
    tasks: tuple[Task, ...]
    finish: Callable[[list[Any]], R]
    local: bool = False

    def __post_init__(self) -> None:
        if not (isinstance(self.tasks, tuple) and all(isinstance(t, Task) for t in self.tasks)):
            raise InvalidInputError("tasks", self.tasks, "a tuple of Task")
        if not callable(self.finish):
            raise InvalidInputError("finish", self.finish, "a callable: the tasks' results → the phase's result")


class Running(Generic[R]):
    """A plan handed to an executor (or waiting to run here): :meth:`gather` its result."""

    def __init__(self, plan: Plan[R], futures: list[concurrent.futures.Future] | None) -> None:
        self.plan = plan
        self._futures = futures

    def gather(self, progress: Progress | None = None) -> R:
        """Wait for every task (or run them here, in order) and return the phase's result.

        Args:
            progress: the phase's bar factory (module docstring), or None.

        Raises:
            Exception: the first task to fail, as it raised in its worker.
        """
        tasks = self.plan.tasks
        bar = progress(total=len(tasks), desc=self.plan.phase) if progress is not None else None
        try:
            if self._futures is None:
                results = []
                for task in tasks:
                    results.append(task.fn(*task.args))
                    if bar is not None:
                        bar.update(1)
            else:
                for future in concurrent.futures.as_completed(self._futures):
                    future.result()  # the first failure, at once
                    if bar is not None:
                        bar.update(1)
                results = [future.result() for future in self._futures]
        finally:
            if bar is not None:
                bar.close()
        return self.plan.finish(results)


def submit(plan: Plan[R], executor: concurrent.futures.Executor | None = None) -> Running[R]:
    """Hand ``plan``'s tasks to ``executor``, the costliest first; returns at once.

    Args:
        plan: the phase.
        executor: e.g. :func:`workers`; None: the tasks run here when gathered.

    Raises:
        InvalidInputError: a plan of the caller's robot (``plan.local``) given an executor
            (``argument`` "nominal").
    """
    if executor is None:
        return Running(plan, None)
    if plan.local:
        raise InvalidInputError(
            "nominal",
            "a Robot",
            "None when the runs go to worker processes",
            "a Robot is not sent between processes: each worker loads the SCARA itself",
        )
    order = sorted(range(len(plan.tasks)), key=lambda i: -plan.tasks[i].cost)  # stable: ties keep their order
    futures: list[concurrent.futures.Future | None] = [None] * len(plan.tasks)
    for i in order:
        futures[i] = executor.submit(plan.tasks[i].fn, *plan.tasks[i].args)
    log.info("%s: %d tasks submitted", plan.phase, len(plan.tasks))
    return Running(plan, futures)  # type: ignore[arg-type]  # every slot filled


def run(plan: Plan[R], executor: concurrent.futures.Executor | None = None, progress: Progress | None = None) -> R:
    """:func:`submit` then :meth:`Running.gather`: the phase's result."""
    return submit(plan, executor).gather(progress)


def check_workers(value: object) -> int:
    """The number of worker processes: an integer in [0, :data:`MAX_WORKERS`] (0: this process).

    Raises:
        InvalidInputError: anything else (``argument`` "workers").
    """
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_WORKERS:
        raise InvalidInputError("workers", value, f"an integer in [0, {MAX_WORKERS}] (0: in this process)")
    return value


def worker_path() -> list[str]:
    """The workers' ``sys.path``: this process's, as absolute paths, without the working directory."""
    here = os.path.abspath(os.getcwd())
    out = []
    for entry in sys.path:
        full = os.path.abspath(entry or here)
        if full != here and full not in out:
            out.append(full)
    return out


@contextlib.contextmanager
def workers(count: int) -> Iterator[concurrent.futures.ProcessPoolExecutor | None]:
    """``count`` spawned worker processes (module docstring), shut down on leaving; None for 0.

    On an exception (Ctrl-C included) the tasks not started are cancelled and the running ones
    end before the block is left; otherwise every submitted task ends first.

    Args:
        count: the number of processes (:func:`check_workers`); 0 yields None (run here).

    Yields:
        The executor, or None.
    """
    count = check_workers(count)
    if count == 0:
        yield None
        return
    executor = concurrent.futures.ProcessPoolExecutor(
        max_workers=count,
        mp_context=multiprocessing.get_context("spawn"),
        # exec, a built-in, not a function of this package: a worker unpickles its initializer
        # before it runs it, and unpickling a function of the package would import the package
        # through the path being fixed
        initializer=exec,
        initargs=(_WORKER_START.format(path=worker_path(), parent=os.getpid()), {}),
    )
    log.info("started %d worker processes", count)
    try:
        yield executor
    except BaseException:
        executor.shutdown(wait=True, cancel_futures=True)
        raise
    executor.shutdown(wait=True)


@functools.cache
def scara(real: bool = False) -> Robot:
    """This process's SCARA for tasks given ``nominal=None``, loaded once: the paper's, or the real one.

    Args:
        real: :func:`~scara_pin.model.scara.load_real_scara` (with joint friction) instead of
            :func:`~scara_pin.model.scara.load_scara`.
    """
    return load_real_scara() if real else load_scara()


__all__ = [
    "MAX_WORKERS",
    "Bar",
    "Plan",
    "Progress",
    "Running",
    "Task",
    "check_workers",
    "run",
    "scara",
    "submit",
    "worker_path",
    "workers",
]
