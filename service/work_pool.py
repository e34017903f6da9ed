"""A bounded pool of worker threads for parsing, translating, checking and encoding.

The event loop only does I/O: every piece of CPU work of a request runs here, at most
``threads`` at once; at most ``max_queued`` more wait, and a request beyond that is refused at
once with 429 (:class:`ServiceBusy`) instead of queueing without bound. ``/healthz``, ``/readyz``
and ``/metrics`` never enter the pool, so they answer whatever it is doing.
"""

from __future__ import annotations

from collections.abc import Callable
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
        self.in_flight = 0  # running + waiting
        self.completed = 0
        self._limiter: anyio.CapacityLimiter | None = None

    @property
    def limiter(self) -> anyio.CapacityLimiter:
        """Made on first use, inside the event loop."""
        if self._limiter is None:
            self._limiter = anyio.CapacityLimiter(self.threads)
        return self._limiter

    def admit(self) -> None:
        """Raise :class:`ServiceBusy` (429) when every worker is busy and the queue is full."""
        if self.in_flight >= self.threads + self.max_queued:
            raise ServiceBusy(
                f"all {self.threads} {self.what} are busy and {self.max_queued} requests wait; "
                "retry later",
                running=self.threads,
                queued=self.max_queued,
            )

    async def run(self, work: Callable[[], T]) -> T:
        """``work()`` in a worker thread, once a worker is free."""
        self.admit()
        self.in_flight += 1
        try:
            return await anyio.to_thread.run_sync(work, limiter=self.limiter)
        finally:
            self.in_flight -= 1
            self.completed += 1
