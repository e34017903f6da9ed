"""The load generators of ``bench/http_service.py``: wrk (required for its figures) and, with
``--allow-httpx``, an asyncio + httpx fallback run in its own process (its figures are the
generator's, about 100 req/s for any endpoint here); plus the server's CPU time per request from
``/proc``. Run as ``python bench/_load_generators.py --generate URL METHOD BODY SECONDS
CONNECTIONS`` it is that fallback process (one JSON line). The leading underscore keeps
``bench/collect.py`` from running it as a benchmark.
"""

from __future__ import annotations

import asyncio
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CONNECTIONS = 32
WARMUP = 1  # [s]

WRK_SCRIPT = """
wrk.method = "{method}"
{body}
wrk.headers["Content-Type"] = "application/json"
done = function(summary, latency, requests)
  local errors = summary.errors.connect + summary.errors.read + summary.errors.write
               + summary.errors.status + summary.errors.timeout
  io.write(string.format(
    'JSON {{"requests": %d, "duration_us": %d, "p50_us": %d, "p99_us": %d, "errors": %d}}\\n',
    summary.requests, summary.duration, latency:percentile(50), latency:percentile(99), errors))
end
"""


def run_wrk(
    url: str, method: str, body: str | None, duration: int, connections: int = CONNECTIONS
) -> dict[str, float]:
    with tempfile.NamedTemporaryFile("w", suffix=".lua", delete=False) as script:
        body_line = f"wrk.body = {json.dumps(body)}" if body is not None else ""
        script.write(WRK_SCRIPT.format(method=method, body=body_line))
    try:
        threads = min(2, os.cpu_count() or 1)
        out = subprocess.run(
            ["wrk", f"-t{threads}", f"-c{connections}", f"-d{duration}s", "-s", script.name, url],
            capture_output=True,
            text=True,
            timeout=duration + 30,
            check=True,
        ).stdout
    finally:
        os.unlink(script.name)
    line = next(line for line in out.splitlines() if line.startswith("JSON "))
    figures = json.loads(line[5:])
    return {
        "rps": figures["requests"] / (figures["duration_us"] / 1e6),
        "p50_ms": figures["p50_us"] / 1000.0,
        "p99_ms": figures["p99_us"] / 1000.0,
        "errors": figures["errors"],
    }


async def _httpx_load(
    url: str, method: str, body: str | None, duration: float, connections: int
) -> dict:
    import httpx

    latencies: list[float] = []
    errors = 0
    limits = httpx.Limits(max_connections=connections, max_keepalive_connections=connections)
    headers = {"content-type": "application/json"}
    content = body.encode() if body is not None else None
    async with httpx.AsyncClient(limits=limits, timeout=10.0) as client:
        end = time.perf_counter() + duration

        async def worker() -> None:
            nonlocal errors
            while time.perf_counter() < end:
                start = time.perf_counter()
                response = await client.request(method, url, content=content, headers=headers)
                latencies.append(time.perf_counter() - start)
                if response.status_code >= 400:
                    errors += 1

        started = time.perf_counter()
        await asyncio.gather(*(worker() for _ in range(connections)))
        elapsed = time.perf_counter() - started
    latencies.sort()

    def pct(p: float) -> float:
        return latencies[min(len(latencies) - 1, int(p / 100 * len(latencies)))] * 1000

    return {"rps": len(latencies) / elapsed, "p50_ms": pct(50), "p99_ms": pct(99), "errors": errors}


def run_httpx(
    url: str, method: str, body: str | None, duration: int, connections: int = CONNECTIONS
) -> dict[str, float]:
    """The fallback generator, in its own process (so it does not share the server's CPU)."""
    out = subprocess.run(
        [
            sys.executable,
            __file__,
            "--generate",
            url,
            method,
            body or "",
            str(duration),
            str(connections),
        ],
        capture_output=True,
        text=True,
        timeout=duration + 60,
        check=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def process_cpu_s(pid: int) -> float | None:
    """User + system CPU time [s] of process ``pid`` (all its threads); None off Linux."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure(
    url: str,
    method: str,
    body: str | None,
    duration: int,
    pid: int | None = None,
    connections: int = CONNECTIONS,
) -> dict[str, float]:
    """Load ``url`` for ``duration`` [s] after a warm-up; with ``pid`` (a 1-worker server) also
    the server's CPU time per answered request, ``cpu_us``."""
    generator = run_wrk if shutil.which("wrk") else run_httpx
    generator(url, method, body, WARMUP, connections)
    before = process_cpu_s(pid) if pid is not None else None
    figures = generator(url, method, body, duration, connections)
    after = process_cpu_s(pid) if pid is not None else None
    if before is not None and after is not None and figures["rps"] > 0:
        figures["cpu_us"] = (after - before) / (figures["rps"] * duration) * 1e6
    return figures


if __name__ == "__main__":
    if len(sys.argv) == 7 and sys.argv[1] == "--generate":
        _, _, target, verb, payload, seconds, connections = sys.argv
        load = _httpx_load(target, verb, payload or None, float(seconds), int(connections))
        print(json.dumps(asyncio.run(load)))
        sys.exit(0)
    sys.exit("usage: _load_generators.py --generate URL METHOD BODY SECONDS CONNECTIONS")
