"""A bounded pool of worker threads for parsing, translating, checking and encoding.

The event loop only does I/O: every piece of CPU work of a request runs here, at most
``threads`` at once; at most ``max_queued`` more wait, and a request beyond that is refused at
once with 429 (:class:`ServiceBusy`) instead of queueing without bound. ``/healthz``, ``/readyz``
and ``/metrics`` never enter the pool, so they answer whatever it is doing.

The hop is the standard library's: a :class:`~concurrent.futures.ThreadPoolExecutor` and an
``asyncio.Semaphore`` of ``threads`` slots, with one hand-back to the loop per job (a
``call_soon_threadsafe`` that resolves the request's future; ``asyncio.wrap_future`` made a
second one). ``anyio.to_thread``, used before, cost about 150 µs of CPU per request in its
cancel scopes and limiter. Work is handed to a thread only when a slot is free, by the event
loop: a thread that finishes does not take the next request's work itself, so busy threads
never keep the loop from the GIL between two jobs (with the executor's own queue they did:
``/healthz`` under load went from ~15 to ~45 ms median). A request that is cancelled (its
client hung up) stops waiting at once, but its work keeps its slot and its place in the bound
until the thread has finished it, so hanging up cannot pile work up behind the bound.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TypeVar

import anyio

from .errors import ServiceBusy

T = TypeVar("T")


class WorkPool:
    """``threads`` workers and a queue of ``max_queued``; counts what it ran (``completed``)."""

    def __init__(self, threads: int, max_queued: int, what: str = "worker threads") -> None:
        self.threads = threads
        self.max_queued = max_queued
        self.what = what
        self.in_flight = 0  # running + waiting (also work whose request was cancelled)
        self.running = 0  # handed to a thread, not finished (at most ``threads``)
        self.completed = 0
        self._limiter: anyio.CapacityLimiter | None = None
        self._executor: ThreadPoolExecutor | None = None
        self._lock = threading.Lock()
        self._slots: asyncio.Semaphore | None = None
        self._slots_loop: asyncio.AbstractEventLoop | None = None

    @property
    def limiter(self) -> anyio.CapacityLimiter:
        """Made on first use, inside the event loop (for callers that hold a slot themselves,
        such as the execution pool)."""
        if self._limiter is None:
            self._limiter = anyio.CapacityLimiter(self.threads)
        return self._limiter

    @property
    def executor(self) -> ThreadPoolExecutor:
        """The ``threads`` worker threads, started on first use."""
        with self._lock:
            if self._executor is None:
                self._executor = ThreadPoolExecutor(self.threads, thread_name_prefix="symbolink")
            return self._executor

    def admit(self) -> None:
        """Raise :class:`ServiceBusy` (429) when every worker is busy and the queue is full."""
        if self.in_flight >= self.threads + self.max_queued:
            raise ServiceBusy(
                f"all {self.threads} {self.what} are busy and {self.max_queued} requests wait; "
                "retry later",
                running=self.threads,
                queued=self.max_queued,
            )

    def _slots_of(self, loop: asyncio.AbstractEventLoop) -> asyncio.Semaphore:
        """The ``threads`` slots, for the running loop (an app served again by a new loop, as
        tests do, gets new ones)."""
        if self._slots is None or self._slots_loop is not loop:
            self._slots, self._slots_loop = asyncio.Semaphore(self.threads), loop
        return self._slots

    async def run(self, work: Callable[[], T]) -> T:
        """``work()`` in a worker thread, once a worker is free."""
        self.admit()
        self.in_flight += 1
        loop = asyncio.get_running_loop()
        slots = self._slots_of(loop)
        try:
            await slots.acquire()
        except BaseException:  # cancelled while waiting: nothing ran
            self.in_flight -= 1
            raise
        future = self.executor.submit(work)
        self.running += 1
        waiter = loop.create_future()

        def finished(done: Future) -> None:  # on the loop's thread, even if nobody waits any more
            slots.release()
            self.running -= 1
            self.in_flight -= 1
            self.completed += 1
            if not waiter.done():  # not cancelled: hand the result (or error) to the request
                if done.cancelled():  # dropped by close()
                    waiter.cancel()
                elif (error := done.exception()) is not None:
                    waiter.set_exception(error)
                else:
                    waiter.set_result(done.result())

        # One hand-back to the loop per job (asyncio.wrap_future would add a second one).
        future.add_done_callback(lambda done: _call_soon(loop, finished, done))
        return await waiter

    def close(self) -> None:
        """Stop the threads once their work is done (queued work is dropped)."""
        with self._lock:
            executor, self._executor = self._executor, None
        if executor is not None:
            executor.shutdown(wait=False, cancel_futures=True)


def _call_soon(loop: asyncio.AbstractEventLoop, callback: Callable[[Future], None], done: Future):
    """``callback(done)`` on ``loop``'s thread; nothing once the loop is closed (shut down)."""
    with contextlib.suppress(RuntimeError):
        loop.call_soon_threadsafe(callback, done)
