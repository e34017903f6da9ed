"""Executions and rank tests in worker processes: bounded in wall time, stoppable, queued.

Each running job has a process of its own (:mod:`.execution_worker`, started with ``spawn`` and
reused for later jobs). The event loop waits on the process' pipe, so it stays free. A job is
stopped by terminating its process — when it runs longer than the wall-time bound (answered
422 ``execution-timeout`` with how far it got) or when the request is cancelled (the client
hung up) — and the next job starts a fresh process. At most ``max_concurrent_executions`` jobs
run at once; at most ``max_queued_executions`` wait, and more are refused with 429.
The controller is used as it is: nothing inside it needs to cooperate.
"""

from __future__ import annotations

import contextlib
import importlib
import multiprocessing
import os
import time
from dataclasses import dataclass, field
from typing import Any

import anyio

from .errors import ExecutionTimedOut
from .settings import Settings
from .work_pool import WorkPool

_CONTEXT = multiprocessing.get_context("spawn")

#: [s] most time a worker process may take to start (imports, bundled robot and scene).
STARTUP_TIMEOUT = 120.0


class _Worker:
    """One worker process and the parent's end of its pipe."""

    def __init__(self, settings: Settings) -> None:
        from .execution_worker import serve

        self.conn, child = _CONTEXT.Pipe()
        self.process = _CONTEXT.Process(
            target=serve, args=(child, settings), name="symbolink-execution", daemon=True
        )
        self.process.start()
        child.close()

    def stop(self) -> None:
        """Terminate the process (SIGTERM, then SIGKILL) and close the pipe."""
        with contextlib.suppress(OSError, ValueError):
            self.conn.close()
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(1.0)
            if self.process.is_alive():
                self.process.kill()
                self.process.join(1.0)


class _ProgressSink:
    """Stands for the pipe in thread mode: records the worker's progress messages."""

    def __init__(self, progress: Progress) -> None:
        self.progress = progress

    def send(self, message: tuple[Any, ...]) -> None:
        _, _, name, reached, sim_time = message
        self.progress.steps.append({"name": name, "reached": reached, "time": sim_time})


@dataclass
class Progress:
    """How far a job got: the steps it finished (name, reached, simulated time [s])."""

    started: float = field(default_factory=time.monotonic)
    steps: list[dict[str, Any]] = field(default_factory=list)


class ExecutionPool:
    """Runs ``("execute", ...)`` and ``("rank", ...)`` jobs (see :mod:`.execution_worker`)."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.slots = WorkPool(
            settings.max_concurrent_executions,
            settings.max_queued_executions,
            what="execution workers",
        )
        self._idle: list[_Worker] = []
        self._runtime: Any = None  # execution_workers = "thread" only
        self.stopped = 0  # jobs stopped (time bound or client gone): their process was ended

    async def run(self, job: tuple[Any, ...]) -> tuple[Any, Any]:
        """The job's ``(payload, extra)``; raises its domain error, or
        :class:`ExecutionTimedOut` after ``execution_wall_timeout`` [s]."""
        self.slots.admit()
        self.slots.in_flight += 1
        try:
            async with self.slots.limiter:
                return await self._run_in_worker(job)
        finally:
            self.slots.in_flight -= 1
            self.slots.completed += 1

    async def _run_in_worker(self, job: tuple[Any, ...]) -> tuple[Any, Any]:
        if self.settings.execution_workers == "thread":
            return await self._run_in_thread(job)
        worker = self._idle.pop() if self._idle else await self._start_worker()
        progress = Progress()
        limit = self.settings.execution_wall_timeout
        finished = False
        try:
            with anyio.move_on_after(limit) as scope:
                worker.conn.send(job)
                while True:
                    message = await _receive(worker.conn)
                    if message[0] != "progress":
                        break
                    _, _, name, reached, sim_time = message
                    progress.steps.append({"name": name, "reached": reached, "time": sim_time})
            if scope.cancelled_caught:
                raise _timed_out(job, progress, limit)
            finished = True
        finally:
            if finished:
                self._idle.append(worker)
            else:  # timed out, cancelled (client gone) or the process died: end it
                self.stopped += 1
                with anyio.CancelScope(shield=True):  # also when the request was cancelled
                    await anyio.to_thread.run_sync(worker.stop)
        return _result(message)

    async def _start_worker(self) -> _Worker:
        """A new worker process, once it is ready (its start-up is not bounded by the jobs'
        wall time, but by :data:`STARTUP_TIMEOUT`)."""
        worker = _Worker(self.settings)
        ready = False
        try:
            with anyio.fail_after(STARTUP_TIMEOUT):
                ready = await _receive(worker.conn) == ("ready",)
        finally:
            if not ready:  # cancelled (client gone) or the process failed to start
                self.stopped += 1
                with anyio.CancelScope(shield=True):
                    await anyio.to_thread.run_sync(worker.stop)
        return worker

    async def _run_in_thread(self, job: tuple[Any, ...]) -> tuple[Any, Any]:
        """``execution_workers = "thread"``: the job in a thread of this process. A job over
        its wall time is answered as in a process but cannot be stopped: it runs on, unseen."""
        from .execution_worker import answer
        from .runtime import Runtime

        if self._runtime is None:
            self._runtime = Runtime(self.settings)
        progress = Progress()
        runtime = self._runtime
        limit = self.settings.execution_wall_timeout
        message: tuple[Any, ...] = ()

        def work() -> tuple[Any, ...]:
            return answer(job, runtime, _ProgressSink(progress))

        with anyio.move_on_after(limit) as scope:
            message = await anyio.to_thread.run_sync(work, abandon_on_cancel=True)
        if scope.cancelled_caught:
            self.stopped += 1
            raise _timed_out(job, progress, limit)
        return _result(message)

    async def close(self) -> None:
        """End every idle worker process."""
        workers, self._idle = self._idle, []
        for worker in workers:
            await anyio.to_thread.run_sync(worker.stop)


async def _receive(conn: Any) -> tuple[Any, ...]:
    """The next message from a worker's pipe, without blocking the event loop.

    The loop's reader may leave the descriptor non-blocking, and a large message (a recorded
    trajectory) arrives in several writes: so wait until it is readable, make it blocking again
    and read the whole message in a thread. A worker that died mid-message is an error.
    """
    await anyio.wait_readable(conn.fileno())
    os.set_blocking(conn.fileno(), True)
    try:
        return await anyio.to_thread.run_sync(conn.recv)
    except (EOFError, OSError) as error:
        raise RuntimeError(f"the execution worker stopped unexpectedly ({error!r})") from None


def _timed_out(job: tuple[Any, ...], progress: Progress, limit: float) -> ExecutionTimedOut:
    what = "execution" if job[0] == "execute" else "rank test"
    total = len(job[3]) if job[0] == "execute" else None
    done = len(progress.steps)
    so_far = f"; {done} of {total} steps had finished" if total is not None else ""
    return ExecutionTimedOut(
        f"the {what} took longer than {limit} s of wall time and was stopped{so_far} "
        "(the limit is set by SYMBOLINK_EXECUTION_WALL_TIMEOUT)",
        limit=limit,
        setting="SYMBOLINK_EXECUTION_WALL_TIMEOUT",
        elapsed=round(time.monotonic() - progress.started, 3),
        completed_steps=done,
        total_steps=total,
        steps=progress.steps,
    )


def _result(message: tuple[Any, ...]) -> tuple[Any, Any]:
    kind = message[0]
    if kind == "done":
        return message[1], message[2]
    if kind == "error":
        _, module, name, text, details = message
        error_class = getattr(importlib.import_module(module), name)
        error = error_class.__new__(error_class)  # its own __init__ may take other arguments
        Exception.__init__(error, text)
        error.message, error.details = text, details
        raise error
    raise RuntimeError(f"the execution worker failed: {message[1]}")
