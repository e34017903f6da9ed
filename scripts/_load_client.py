"""The load generator of ``scripts/load_test.py``: keep-alive connections and what they record.

:func:`run_load` sends a drawn mix of requests over concurrent HTTP/1.1 keep-alive connections
(:class:`Connection`, asyncio streams) and, when given a :class:`Recorder`, records each
request's latency [s] and status per endpoint.
"""

from __future__ import annotations

import asyncio
import contextlib
import random
import statistics
import time
from collections import Counter, defaultdict
from typing import Any

ENDPOINTS = ("translate", "check", "execute")


class Recorder:
    """Latencies [s] and outcomes per endpoint."""

    def __init__(self) -> None:
        self.latency: dict[str, list[float]] = defaultdict(list)
        self.status: dict[str, Counter] = defaultdict(Counter)
        self.errors: Counter = Counter()

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for endpoint in ENDPOINTS:
            samples = sorted(self.latency[endpoint])
            if not samples:
                continue
            out[endpoint] = {
                "requests": len(samples),
                "status": {str(k): v for k, v in sorted(self.status[endpoint].items())},
                "p50_ms": round(1000 * _quantile(samples, 0.50), 2),
                "p90_ms": round(1000 * _quantile(samples, 0.90), 2),
                "p99_ms": round(1000 * _quantile(samples, 0.99), 2),
                "max_ms": round(1000 * samples[-1], 2),
                "mean_ms": round(1000 * statistics.fmean(samples), 2),
            }
        return out


def _quantile(ordered: list[float], q: float) -> float:
    index = min(len(ordered) - 1, max(0, round(q * (len(ordered) - 1))))
    return ordered[index]


class Connection:
    """A minimal HTTP/1.1 keep-alive client connection (asyncio streams): a pure-Python client
    such as httpx tops out near 400 requests/s here, far below the server, and would measure
    itself; this one sends a POST and reads the status, headers and ``Content-Length`` body."""

    def __init__(self, host: str, port: int) -> None:
        self.host = host
        self.port = port
        self.reader: asyncio.StreamReader | None = None
        self.writer: asyncio.StreamWriter | None = None

    async def post(self, path: bytes, body: bytes) -> int:
        if self.writer is None:
            self.reader, self.writer = await asyncio.open_connection(self.host, self.port)
        assert self.reader is not None
        self.writer.write(
            b"POST %s HTTP/1.1\r\nHost: %s\r\nContent-Type: application/json\r\n"
            b"Content-Length: %d\r\n\r\n%s" % (path, self.host.encode(), len(body), body)
        )
        head = await self.reader.readuntil(b"\r\n\r\n")
        status = int(head[9:12])
        length = 0
        close = False
        for line in head.split(b"\r\n")[1:]:
            name, _, value = line.partition(b":")
            name = name.strip().lower()
            if name == b"content-length":
                length = int(value)
            elif name == b"connection" and value.strip().lower() == b"close":
                close = True
        await self.reader.readexactly(length)
        if close:
            await self.close()
        return status

    async def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            with contextlib.suppress(OSError):
                await self.writer.wait_closed()
        self.reader = self.writer = None


async def run_load(
    base: str,
    pool: dict[str, list[bytes]],
    count: int,
    connections: int,
    weights: list[float],
    rng: random.Random,
    deadline: float,
    recorder: Recorder | None,
) -> float:
    """Send ``count`` requests over ``connections`` connections; returns the wall time [s]."""
    host, port = base.removeprefix("http://").split(":")
    plan = [rng.choices(ENDPOINTS, weights)[0] for _ in range(count)]
    bodies = [rng.choice(pool[endpoint]) for endpoint in plan]
    paths = {endpoint: f"/v1/{endpoint}".encode() for endpoint in ENDPOINTS}
    next_index = 0

    async def worker() -> None:
        nonlocal next_index
        connection = Connection(host, int(port))
        try:
            while next_index < count and time.monotonic() < deadline:
                i = next_index
                next_index += 1
                endpoint = plan[i]
                started = time.perf_counter()
                try:
                    status: int | str = await asyncio.wait_for(
                        connection.post(paths[endpoint], bodies[i]), timeout=30
                    )
                except (
                    TimeoutError,
                    OSError,
                    asyncio.IncompleteReadError,
                    asyncio.LimitOverrunError,
                    ValueError,
                ) as error:
                    status = "error"
                    await connection.close()
                    if recorder is not None:
                        recorder.errors[type(error).__name__] += 1
                if recorder is not None:
                    recorder.latency[endpoint].append(time.perf_counter() - started)
                    recorder.status[endpoint][status] += 1
        finally:
            await connection.close()

    started = time.perf_counter()
    await asyncio.gather(*(worker() for _ in range(connections)))
    return time.perf_counter() - started
