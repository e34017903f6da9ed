"""A bounded pool of worker threads for parsing, translating, checking and encoding.

The event loop only does I/O: every piece of CPU work of a request runs here, at most
``threads`` at once; at most ``max_queued`` more wait, and a request beyond that is refused at
once with 429 (:class:`ServiceBusy`) instead of queueing without bound. ``/healthz``, ``/readyz``
and ``/metrics`` never enter the pool, so they answer whatever it is doing.

The hop is the standard library's: a :class:`~concurrent.futures.ThreadPoolExecutor` and
``loop.run_in_executor``, a few µs of the loop's time per request (``anyio.to_thread``, used
before, cost about 150 µs of CPU per request in its cancel scopes and limiter). A request that
is cancelled (its client hung up) stops waiting at once, but its work keeps its place in the
bound until the thread has finished it, so hanging up cannot pile work up behind the bound.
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
        self.completed = 0
        self._limiter: anyio.CapacityLimiter | None = None
        self._executor: ThreadPoolExecutor | None = None
        self._lock = threading.Lock()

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

    def _finished(self, _: Future) -> None:
        self.in_flight -= 1
        self.completed += 1

    async def run(self, work: Callable[[], T]) -> T:
        """``work()`` in a worker thread, once a worker is free."""
        self.admit()
        loop = asyncio.get_running_loop()
        future = self.executor.submit(work)
        self.in_flight += 1
        # counted down on the loop's thread when the work is done, even if nobody waits for it
        future.add_done_callback(lambda done: _call_soon(loop, self._finished, done))
        return await asyncio.wrap_future(future)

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
