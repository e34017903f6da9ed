"""A bounded pool of worker threads for parsing, translating, checking and encoding.

The event loop only does I/O: every piece of CPU work of a request runs here, at most
``threads`` at once; at most ``max_queued`` more wait, and a request beyond that is refused at
once with 429 (:class:`ServiceBusy`) instead of queueing without bound. ``/healthz``, ``/readyz``
and ``/metrics`` never enter the pool, so they answer whatever it is doing.

The hop: an ``asyncio.Semaphore`` of ``threads`` slots on the loop, a ``queue.SimpleQueue``
(C) of jobs that the ``threads`` worker threads block on, and the hand-back: a finished job's
outcome is appended to a deque, and the loop is woken (``call_soon_threadsafe``) only when no
wake-up is pending already, so the jobs that finish before the loop runs are handed back by
one wake-up (one write to the loop's self-pipe, one callback) that resolves their requests'
futures. A ``ThreadPoolExecutor``, used before, made a ``concurrent.futures.Future`` (with its
``Condition``) per job and one wake-up of the loop per job; ``anyio.to_thread`` before that
cost about 150 µs of CPU per request in its cancel scopes and limiter. Work is handed to a
thread only when a slot is free, by the event loop: a thread that finishes does not take the
next request's work itself, so busy threads never keep the loop from the GIL between two jobs
(with an executor's own queue they did: ``/healthz`` under load went from ~15 to ~45 ms
median). A request that is cancelled (its client hung up) stops waiting at once, but its work
keeps its slot and its place in the bound until the thread has finished it, so hanging up
cannot pile work up behind the bound.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections import deque
from collections.abc import Callable
from queue import SimpleQueue
from typing import Any, TypeVar

import anyio

from .errors import ServiceBusy

T = TypeVar("T")

#: A thread's signal to stop (put once per thread by ``close``).
_STOP = None


class _HandBack:
    """Outcomes of finished jobs for one event loop, handed back by one wake-up at a time.

    ``deliver`` runs in a worker thread: it appends the outcome, and asks the loop to
    ``drain`` unless a drain is pending already. ``drain`` (on the loop) clears the pending
    flag first, then takes every outcome there is, so an outcome appended while it runs is
    either taken by it or has asked for the next drain.
    """

    def __init__(self, loop: asyncio.AbstractEventLoop, slots: int, finish: Callable) -> None:
        self.loop = loop
        self.slots = asyncio.Semaphore(slots)
        self._finish = finish
        self._outcomes: deque[tuple[asyncio.Future, bool, Any]] = deque()
        self._pending = False

    def deliver(self, waiter: asyncio.Future, ok: bool, value: Any) -> None:
        self._outcomes.append((waiter, ok, value))
        if not self._pending:
            self._pending = True
            with contextlib.suppress(RuntimeError):  # the loop is closed (shut down)
                self.loop.call_soon_threadsafe(self.drain)

    def drain(self) -> None:
        self._pending = False
        outcomes = self._outcomes
        while outcomes:
            self._finish(self.slots, *outcomes.popleft())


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
        self._jobs: SimpleQueue | None = None
        self._lock = threading.Lock()
        self._hand_back: _HandBack | None = None

    @property
    def limiter(self) -> anyio.CapacityLimiter:
        """Made on first use, inside the event loop (for callers that hold a slot themselves,
        such as the execution pool)."""
        if self._limiter is None:
            self._limiter = anyio.CapacityLimiter(self.threads)
        return self._limiter

    def _start(self) -> SimpleQueue:
        """The job queue, with its ``threads`` worker threads started on first use."""
        with self._lock:
            if self._jobs is None:
                self._jobs = SimpleQueue()
                for i in range(self.threads):
                    thread = threading.Thread(
                        target=_serve, args=(self._jobs,), name=f"symbolink_{i}", daemon=True
                    )
                    thread.start()
            return self._jobs

    def admit(self) -> None:
        """Raise :class:`ServiceBusy` (429) when every worker is busy and the queue is full."""
        if self.in_flight >= self.threads + self.max_queued:
            raise ServiceBusy(
                f"all {self.threads} {self.what} are busy and {self.max_queued} requests wait; "
                "retry later",
                running=self.threads,
                queued=self.max_queued,
            )

    def _hand_back_of(self, loop: asyncio.AbstractEventLoop) -> _HandBack:
        """The hand-back and the ``threads`` slots of the running loop (an app served again
        by a new loop, as tests do, gets new ones)."""
        if self._hand_back is None or self._hand_back.loop is not loop:
            self._hand_back = _HandBack(loop, self.threads, self._finished)
        return self._hand_back

    async def run(self, work: Callable[[], T]) -> T:
        """``work()`` in a worker thread, once a worker is free."""
        self.admit()
        self.in_flight += 1
        hand_back = self._hand_back_of(asyncio.get_running_loop())
        try:
            await hand_back.slots.acquire()
        except BaseException:  # cancelled while waiting: nothing ran
            self.in_flight -= 1
            raise
        waiter = hand_back.loop.create_future()
        self.running += 1
        self._start().put((work, waiter, hand_back))
        return await waiter

    def _finished(
        self, slots: asyncio.Semaphore, waiter: asyncio.Future, ok: bool, value: Any
    ) -> None:
        """One job's end, on the loop's thread (even if nobody waits any more)."""
        slots.release()
        self.running -= 1
        self.in_flight -= 1
        self.completed += 1
        if not waiter.done():  # not cancelled: hand the result (or error) to the request
            if ok:
                waiter.set_result(value)
            elif value is None:  # dropped by close()
                waiter.cancel()
            else:
                waiter.set_exception(value)

    def close(self) -> None:
        """Stop the threads once their work is done (queued work is dropped)."""
        with self._lock:
            jobs, self._jobs = self._jobs, None
        if jobs is None:
            return
        with contextlib.suppress(Exception):
            while True:  # jobs no thread has taken yet: their requests are cancelled
                job = jobs.get_nowait()
                if job is not _STOP:
                    _, waiter, hand_back = job
                    hand_back.deliver(waiter, False, None)
        for _ in range(self.threads):
            jobs.put(_STOP)


def _serve(jobs: SimpleQueue) -> None:
    """A worker thread: run jobs until told to stop; hand back each outcome to its loop."""
    while (job := jobs.get()) is not _STOP:
        work, waiter, hand_back = job
        try:
            value, ok = work(), True
        except BaseException as error:  # handed to the request, as the executor did
            value, ok = error, False
        hand_back.deliver(waiter, ok, value)
        del job, work, waiter, value  # nothing of a finished job stays alive in the thread
